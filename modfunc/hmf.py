"""Hartley modulating functions (HMF) (source §2.2.1)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jacobidiff import _validation as check

from .base import MAX_MODULATING_ORDER, ModulatingFunction, window_length
from .smf import exp_sine_power_derivative

#: Largest ``|l|`` (harmonic index) of an HMF: beyond it the harmonics cannot be sampled
#: on any practical window anyway.
MAX_HARMONIC = 10**6


@dataclass(frozen=True)
class HMF(ModulatingFunction):
    """Hartley modulating function ``g(t) = sum_{j=0..n} (-1)^j C(n, j) cas((n + l - j) w0 t)``.

    ``w0 = 2 pi / T`` (resolving frequency), ``cas(x) = cos x + sin x``.

    Parameters
    ----------
    n : int
        Modulating order, integer, ``0 <= n <= 100``.
    l : int
        Integer shift of the harmonics, ``|l| <= 10**6``; the harmonics used are
        ``l, l + 1, .., l + n`` times ``1/T``.
    T : float
        Window length in seconds, finite and ``> 0``.

    Notes
    -----
    ``sum_j (-1)^j C(n, j) e^{j (n + l - j) w0 t} = e^{j l w0 t} (e^{j w0 t} - 1)^n`` and
    ``cas x = Re((1 - j) e^{j x})`` give ``g = Re[(1 - j) (2j)^n e^{j (2l + n) pi t / T}]
    sin(pi t / T)^n``, the form evaluated here; hence the modulating order is exactly
    ``n``. ``integral g = 0`` unless ``-n <= l <= 0`` (a zero harmonic), so for ``l > 0`` the
    normalized filter does not exist and the centroid is reported as ``T/2``.

    Examples
    --------
    >>> from modfunc import HMF
    >>> g = HMF(n=2, l=10, T=0.1)
    >>> g.order, g.integral()
    (2, 0.0)
    """

    n: int
    l: int  # noqa: E741 (the source\'s name)
    T: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "n", check.integer("n", self.n, low=0,
                                                    high=MAX_MODULATING_ORDER))
        object.__setattr__(self, "l", check.integer("l", self.l, low=-MAX_HARMONIC,
                                                    high=MAX_HARMONIC))
        object.__setattr__(self, "T", window_length(self.T))

    @property
    def order(self) -> int:
        """Modulating order ``n``."""
        return self.n

    @property
    def _homogeneity(self) -> float:
        return 0.0

    def _shape_derivative(self, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[Any]:
        amp = (1 - 1j) * (2j) ** self.n
        z = exp_sine_power_derivative(self.n, (2 * self.l + self.n) * np.pi, k, u, v)
        return np.real(amp * z)

    def _shape_moments(self) -> tuple[complex, complex]:
        # integral_0^1 cas(2 pi m u) du = [m == 0]; integral_0^1 u cas(2 pi m u) du
        # = 1/2 if m == 0 else -1/(2 pi m)
        mass, first = 0.0, 0.0
        for j in range(self.n + 1):
            c = (-1) ** j * math.comb(self.n, j)
            m = self.n + self.l - j
            if m == 0:
                mass += c
                first += 0.5 * c
            else:
                first -= c / (2 * np.pi * m)
        return float(mass), float(first)

    @property
    def label(self) -> str:
        return f"HMF n={self.n} l={self.l} T={self.T:g}s"
