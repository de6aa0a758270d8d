"""Algebraic (Jacobi) numerical differentiators as exact FIR filters.

Conventions used throughout (see the documentation's *Concepts* page):

* taps follow scipy's ``lfilter`` order, ``h[0]`` multiplies the newest sample;
* ``y[i]`` of ``apply`` estimates ``x^(n)`` at ``t_i - delay`` (``delay`` in seconds);
* ``kappa`` weights the newest (future, for central filters) end of the window,
  ``mu`` the oldest (past) end.
"""

from .designs import CausalJacobi, CentralJacobi, optimal_xi
from .filters import Filter, FIRFilter, FIRStream, TrimmedEstimate
from .frequency import FrequencyResponse

__all__ = [
    "CausalJacobi",
    "CentralJacobi",
    "FIRFilter",
    "FIRStream",
    "Filter",
    "FrequencyResponse",
    "TrimmedEstimate",
    "optimal_xi",
]

__version__ = "0.1.0"
