"""Fourier modulating functions (FMF), complex valued (source §2.2.1)."""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jacobidiff import _validation as check

from .base import MAX_MODULATING_ORDER, ModulatingFunction, window_length
from .smf import exp_sine_power_derivative

#: Largest ``|alpha * l|`` (rad): beyond it the phase has no significant digit left.
MAX_PHASE = 1e12


@dataclass(frozen=True)
class FMF(ModulatingFunction):
    """Fourier modulating function ``g(t) = exp(-j alpha l) (exp(-j 2 pi t / T) - 1)^K``.

    Parameters
    ----------
    K : int
        Modulating order, integer, ``0 <= K <= 100``.
    l : float
        Index of the function (finite real); with ``alpha`` it only sets the constant
        phase ``exp(-j alpha l)``, ``|alpha l| <= 1e12`` rad.
    alpha : float
        Tuning parameter (finite real).
    T : float
        Window length in seconds, finite and ``> 0``.

    Notes
    -----
    Evaluated through ``exp(-j w t) - 1 = -2 j sin(pi t / T) exp(-j pi t / T)``
    (``w = 2 pi / T``), i.e. ``g = exp(-j alpha l) (-2j)^K exp(-j K pi t / T) sin(pi t/T)^K``,
    so the modulating order is exactly ``K``: ``g^(i)`` vanishes at both ends for
    ``i < K`` and ``g^(K)(0) = K! (-j w)^K exp(-j alpha l) != 0``. Its spectrum is made of
    the harmonics ``0, -1, .., -K`` of ``1/T`` (negative frequencies), so the FIR taps are
    complex and the response is two-sided (not symmetric in ``f``).
    ``integral g = (-1)^K T exp(-j alpha l)``; centroid ``T/2``.

    Examples
    --------
    >>> from modfunc import FMF
    >>> g = FMF(K=2, l=10, alpha=0.0, T=0.1)
    >>> g.order, g.is_complex
    (2, True)
    """

    K: int
    l: float  # noqa: E741 (the source\'s name)
    alpha: float
    T: float

    is_complex = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "K", check.integer("K", self.K, low=0,
                                                    high=MAX_MODULATING_ORDER))
        object.__setattr__(self, "l", check.real("l", self.l))
        object.__setattr__(self, "alpha", check.real("alpha", self.alpha))
        phase = self.alpha * self.l
        if not abs(phase) <= MAX_PHASE:
            raise ValueError(f"alpha * l must be in [-{MAX_PHASE:g}, {MAX_PHASE:g}] rad (the "
                             f"constant phase); got alpha={self.alpha!r}, l={self.l!r} "
                             f"(alpha * l = {phase!r})")
        object.__setattr__(self, "T", window_length(self.T))

    @property
    def order(self) -> int:
        """Modulating order ``K``."""
        return self.K

    @property
    def _homogeneity(self) -> float:
        return 0.0

    @property
    def _amplitude(self) -> complex:
        return cmath.exp(-1j * self.alpha * self.l) * (-2j) ** self.K

    def _shape_derivative(self, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[Any]:
        return self._amplitude * exp_sine_power_derivative(self.K, -self.K * np.pi, k, u, v)

    def _shape_moments(self) -> tuple[complex, complex]:
        # phi(u) = e^{-j alpha l} sum_j C(K, j) (-1)^(K-j) e^{-j 2 pi j u}
        c = cmath.exp(-1j * self.alpha * self.l)
        mass = c * (-1) ** self.K
        first = 0.5 * mass
        for j in range(1, self.K + 1):  # integral_0^1 u e^{-j 2 pi j u} du = j/(2 pi j)
            first += c * math.comb(self.K, j) * (-1) ** (self.K - j) * 1j / (2 * np.pi * j)
        return mass, first

    @property
    def label(self) -> str:
        return f"FMF K={self.K} l={self.l:g} α={self.alpha:g} T={self.T:g}s"
