"""Jacobi (polynomial-type) modulating functions: JMF and the normalized family (2.9)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import special

from jacobidiff import _validation as check

from .base import (
    MAX_EXPONENT,
    ModulatingFunction,
    falling,
    positive_power,
    power_sum,
    shape_exponent,
    window_length,
)
from .smf import modulating_order_of_power


def beta_shape_derivative(a: float, b: float, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``d^k/du^k [u^a (1 - u)^b]`` by Leibniz' rule (finite, exact expansion).

    ``sum_i C(k, i) a(a-1)..(a-i+1) u^(a-i) (-1)^(k-i) b(b-1)..(b-k+i+1) v^(b-k+i)``
    with ``v = 1 - u``; terms with a zero coefficient (integer exponents) are dropped.
    """
    coef = [math.comb(k, i) * falling(a, i) * falling(b, k - i) * (-1.0) ** (k - i)
            for i in range(k + 1)]
    # split the window at 1/2 so each end's limit is handled by power_sum on its own base
    low = u <= 0.5
    out = np.empty(np.shape(u))
    ul, vl, uh, vh = u[low], v[low], u[~low], v[~low]
    out[low] = power_sum([(c, a - i, positive_power(vl, b - k + i))
                          for i, c in enumerate(coef)], ul)
    out[~low] = power_sum([(c, b - k + i, positive_power(uh, a - i))
                           for i, c in enumerate(coef)], vh)
    return out


@dataclass(frozen=True)
class JMF(ModulatingFunction):
    """Jacobi modulating function ``g(t) = t^l1 (T - t)^l2`` on ``[0, T]``.

    Parameters
    ----------
    l1 : float
        Exponent at the oldest end (``t = 0``), real, ``0 <= l1 <= 1000``.
    l2 : float
        Exponent at the newest end (``t = T``), real, ``0 <= l2 <= 1000``.
    T : float
        Window length in seconds, finite and ``> 0``. Values ``g ~ T^(l1 + l2)`` must
        stay within the float64 range, else evaluation raises ``ValueError``.

    Notes
    -----
    The source writes ``t^l1 (t - T)^l2``, which is not real for non-integer ``l2`` on
    ``(0, T)``; this class uses ``(T - t)^l2 >= 0`` (for integer ``l2`` the source's
    function is ``(-1)^l2`` times this one). ``g_T(t) = T^(l1 + l2) phi(t / T)``, so the
    scale grows with the window. Modulating order: **K = floor(min(l1, l2))** (same rule
    as :class:`~modfunc.SMF` at each end). Centroid ``T (l1 + 1) / (l1 + l2 + 2)``.

    With ``l1 = mu + n`` and ``l2 = kappa + n``, ``(-1)^n g^(n) / integral g`` is the
    continuous causal Jacobi differentiator of order ``n`` with ``q = 0`` (Rodrigues'
    formula), ``mu`` weighting the oldest and ``kappa`` the newest end.

    Examples
    --------
    >>> from modfunc import JMF
    >>> g = JMF(l1=10, l2=12, T=0.1)
    >>> g.order, round(g.centroid, 6)
    (10, 0.045833)
    """

    l1: float
    l2: float
    T: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "l1", shape_exponent("l1", self.l1))
        object.__setattr__(self, "l2", shape_exponent("l2", self.l2))
        object.__setattr__(self, "T", window_length(self.T))

    @property
    def order(self) -> int:
        """Modulating order ``K = floor(min(l1, l2))``."""
        return modulating_order_of_power(min(self.l1, self.l2))

    @property
    def _homogeneity(self) -> float:
        return self.l1 + self.l2

    def _shape_derivative(self, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[Any]:
        return beta_shape_derivative(self.l1, self.l2, k, u, v)

    def _shape_moments(self) -> tuple[complex, complex]:
        mass = float(np.exp(special.betaln(self.l1 + 1, self.l2 + 1)))
        return mass, mass * (self.l1 + 1) / (self.l1 + self.l2 + 2)

    @property
    def label(self) -> str:
        return f"JMF l1={self.l1:g} l2={self.l2:g} T={self.T:g}s"


@dataclass(frozen=True)
class NormalizedJMF(ModulatingFunction):
    """The normalized Jacobi modulating functions of the source's (2.9).

    On the data window ``[t - T, t]`` the source uses, with ``v`` the integration variable,
    ``g(v) = ((v - t + T) / T)^l ((v - t) / T)^(l + k)``, ``k = 0, 1, 2``, ``l = 10 .. 20``.
    In this package's window time ``s = v - (t - T) in [0, T]`` that is

        g(s) = (s / T)^l ((s - T) / T)^(l + k) = (-1)^(l + k) u^l (1 - u)^(l + k),  u = s/T,

    kept with the source's sign. It does not scale with ``T`` (values in ``[-1, 1]``).

    Parameters
    ----------
    l : int
        Exponent, ``0 <= l <= 1000`` (integer: ``(s - T)^(l + k)`` is real only for
        integer powers).
    k : int
        Extra power at the newest end, ``0 <= k <= 1000 - l`` (the source uses 0, 1, 2).
    T : float
        Window length in seconds, finite and ``> 0``.

    Notes
    -----
    Modulating order ``K = l``. Centroid ``T (l + 1) / (2 l + k + 2)``.

    Examples
    --------
    >>> from modfunc import NormalizedJMF
    >>> g = NormalizedJMF(l=10, k=1, T=0.1)
    >>> g.order, float(g(0.05)) == -(0.5 ** 21)
    (10, True)
    """

    l: int  # noqa: E741 (the source\'s name)
    k: int
    T: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "l", check.integer("l", self.l, low=0, high=int(MAX_EXPONENT)))
        object.__setattr__(self, "k", check.integer("k", self.k, low=0,
                                                    high=int(MAX_EXPONENT) - self.l))
        object.__setattr__(self, "T", window_length(self.T))

    @property
    def order(self) -> int:
        """Modulating order ``K = l``."""
        return self.l

    @property
    def sign(self) -> float:
        """``(-1)^(l + k)``, the sign of ``g`` inside the window."""
        return -1.0 if (self.l + self.k) % 2 else 1.0

    @property
    def _homogeneity(self) -> float:
        return 0.0

    def _shape_derivative(self, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[Any]:
        return self.sign * beta_shape_derivative(self.l, self.l + self.k, k, u, v)

    def _shape_moments(self) -> tuple[complex, complex]:
        a, b = self.l, self.l + self.k
        mass = self.sign * float(np.exp(special.betaln(a + 1, b + 1)))
        return mass, mass * (a + 1) / (a + b + 2)

    @property
    def label(self) -> str:
        return f"JMF(2.9) l={self.l} k={self.k} T={self.T:g}s"
