"""Modulating functions (SMF, JMF, FMF, HMF) as FIR filters and filter banks.

A modulating function ``g`` of order ``K`` on ``[0, T]`` turns a derivative into a
filter: ``integral g x^(k) = (-1)^k integral g^(k) x`` for ``k <= K``. Each family here
has closed-form derivatives of every order, a stated modulating order, and
:meth:`~modfunc.base.ModulatingFunction.fir` returning a :class:`jacobidiff.FIRFilter`
(time origin of ``g`` at the oldest sample of the window). :class:`Bank` computes the
matrices of window integrals that identification needs.
"""

from .bank import Bank
from .base import ModulatingFunction
from .fmf import FMF
from .hmf import HMF
from .jmf import JMF, NormalizedJMF
from .smf import SMF

__all__ = ["FMF", "HMF", "JMF", "SMF", "Bank", "ModulatingFunction", "NormalizedJMF"]
