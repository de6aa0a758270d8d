"""Discrete moment (exactness) conditions of FIR differentiators.

A filter with taps ``h`` (scipy ``lfilter`` order, ``h[0]`` on the newest sample) that
estimates ``x^(n)`` at the instant ``lag`` samples before its newest sample is exact on
polynomials of degree ``<= d`` when

    sum_k h[k] (lag - k)^m Ts^m = n! [m == n],   m = 0 .. d.

Monomials are badly conditioned, so the conditions are checked in the equivalent
Legendre basis on the window mapped to ``z in [-1, 1]`` (``z = -1`` at the newest sample).
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre
from numpy.typing import ArrayLike, NDArray


def window_coordinates(ntaps: int) -> NDArray[np.float64]:
    """Return ``z_k = 2 k / (ntaps - 1) - 1`` for tap ``k`` (``z = -1``: newest sample)."""
    if ntaps < 2:
        return np.zeros(ntaps)
    return np.linspace(-1.0, 1.0, ntaps)


def legendre_targets(order: int, degree: int, lags: ArrayLike, ntaps: int,
                     fs: float) -> NDArray[np.float64]:
    """Values ``d^n/dt^n P_m(z(t))`` at each lag, shape ``(len(lags), degree + 1)``.

    ``z(t) = 2 (t_newest - t) fs / K - 1`` with ``K = ntaps - 1``, so ``dz/dt = -2 fs / K``.
    """
    lags = np.atleast_1d(np.asarray(lags, dtype=float))
    span = max(ntaps - 1, 1)
    zstar = 2.0 * lags / span - 1.0
    scale = (-2.0 * fs / span) ** order
    out = np.empty((lags.size, degree + 1))
    for m in range(degree + 1):
        c = np.zeros(m + 1)
        c[m] = 1.0
        out[:, m] = scale * legendre.legval(zstar, legendre.legder(c, order)) if order <= m else 0.0
    return out


def legendre_design(ntaps: int, degree: int) -> NDArray[np.float64]:
    """Matrix ``L[k, m] = P_m(z_k)``, shape ``(ntaps, degree + 1)``."""
    return np.asarray(legendre.legvander(window_coordinates(ntaps), degree), dtype=float)


def moment_defects(taps: ArrayLike, fs: float, order: int, lag: float,
                   degree: int) -> NDArray[np.float64]:
    """Relative defect of each moment condition ``m = 0 .. degree``.

    ``|sum_k h_k P_m(z_k) - target_m| / (sum_k |h_k| + |target_m|)``: zero for exact taps,
    of the order of machine precision for taps computed in floating point.
    """
    h = np.asarray(taps)
    L = legendre_design(h.size, degree)
    target = legendre_targets(order, degree, [lag], h.size, fs)[0]
    got = h @ L
    scale = np.sum(np.abs(h)) + np.abs(target)
    return np.asarray(np.abs(got - target) / np.where(scale > 0, scale, 1.0))


def exactness_degree(taps: ArrayLike, fs: float, order: int, lag: float, *,
                     tol: float = 1e-9, max_degree: int = 40) -> int:
    """Largest ``d`` such that the moment conditions ``0 .. d`` hold to ``tol`` (``-1``: none)."""
    h = np.asarray(taps)
    top = min(max_degree, h.size + order + 1)
    defects = moment_defects(h, fs, order, lag, top)
    bad = np.flatnonzero(defects > tol)
    return int(bad[0] - 1) if bad.size else top
