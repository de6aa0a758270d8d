"""Shifted Jacobi polynomials on [0, 1] and the constants of the Jacobi differentiators.

Convention (SPEC §1): ``P_i^(mu, kappa)(tau)`` is orthogonal on ``[0, 1]`` for the weight
``(1 - tau)^mu tau^kappa`` and equals scipy's ``eval_jacobi(i, mu, kappa, 2 tau - 1)``.
Everything is evaluated by the three-term recurrence, and every ratio of Gamma
functions through ``gammaln``, so parameters up to a few hundred stay finite.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from . import _validation as check


def _check_ab(mu: float, kappa: float) -> tuple[float, float]:
    return (check.real("mu", mu, low=-1.0, low_open=True),
            check.real("kappa", kappa, low=-1.0, low_open=True))


def jacobi_table(degree: int, alpha: float, beta: float, x: ArrayLike) -> NDArray[np.float64]:
    """Standard Jacobi polynomials ``P_i^(alpha, beta)(x)``, ``i = 0..degree``, on [-1, 1].

    Returns an array of shape ``(degree + 1,) + shape(x)`` computed by the three-term
    recurrence (stable for ``x`` in [-1, 1]).
    """
    xs = np.asarray(x, dtype=float)
    out = np.empty((degree + 1, *xs.shape))
    out[0] = 1.0
    if degree >= 1:
        out[1] = (alpha + 1.0) + (alpha + beta + 2.0) * (xs - 1.0) / 2.0
    ab = alpha + beta
    for n in range(2, degree + 1):
        c = 2.0 * n + ab
        a1 = 2.0 * n * (n + ab) * (c - 2.0)
        a2 = (c - 1.0) * (alpha * alpha - beta * beta)
        a3 = (c - 1.0) * c * (c - 2.0)
        a4 = 2.0 * (n + alpha - 1.0) * (n + beta - 1.0) * c
        out[n] = ((a2 + a3 * xs) * out[n - 1] - a4 * out[n - 2]) / a1
    return out


def shifted_jacobi(i: int, mu: float, kappa: float, tau: ArrayLike) -> NDArray[np.float64]:
    """Shifted Jacobi polynomial ``P_i^(mu, kappa)(tau)`` on [0, 1] (SPEC (3.4)).

    Parameters
    ----------
    i : int
        Degree, ``i >= 0``.
    mu, kappa : float
        Exponents of the weight ``(1 - tau)^mu tau^kappa``; both ``> -1``.
    tau : array_like
        Points (normally in [0, 1]).
    """
    i = check.integer("i", i, low=0)
    mu, kappa = _check_ab(mu, kappa)
    t = np.asarray(tau, dtype=float)
    return jacobi_table(i, mu, kappa, 2.0 * t - 1.0)[i]


def log_norm_sq(i: int, mu: float, kappa: float) -> float:
    """``log ||P_i^(mu, kappa)||^2`` on [0, 1] with weight ``(1 - tau)^mu tau^kappa``."""
    return float(special.gammaln(mu + i + 1) + special.gammaln(kappa + i + 1)
                 - np.log(2 * i + mu + kappa + 1) - special.gammaln(mu + kappa + i + 1)
                 - special.gammaln(i + 1))


def shifted_jacobi_roots(degree: int, mu: float, kappa: float) -> NDArray[np.float64]:
    """Roots of ``P_degree^(mu, kappa)`` on (0, 1), ascending."""
    degree = check.integer("degree", degree, low=1)
    mu, kappa = _check_ab(mu, kappa)
    x, _ = special.roots_jacobi(degree, mu, kappa)
    return np.sort((np.asarray(x) + 1.0) / 2.0)


def log_weight(tau: ArrayLike, mu: float, kappa: float) -> NDArray[np.float64]:
    """``log((1 - tau)^mu tau^kappa)``: ``-inf`` where it vanishes, ``+inf`` where singular."""
    t = np.asarray(tau, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(t == 0.0, np.where(kappa > 0, -np.inf, np.where(kappa < 0, np.inf, 0.0)),
                     kappa * np.log(np.where(t > 0, t, 1.0)))
        b = np.where(t == 1.0, np.where(mu > 0, -np.inf, np.where(mu < 0, np.inf, 0.0)),
                     mu * np.log1p(-np.where(t < 1, t, 0.0)))
    return np.asarray(a + b)


def log_kernel_constant(n: int, i: int, mu: float, kappa: float) -> float:
    """``log C_i`` of the causal kernel (SPEC §2).

    ``C_i = (mu+kappa+2n+2i+1) Gamma(kappa+mu+2n+i+1) Gamma(n+i+1)
    / (Gamma(kappa+n+i+1) Gamma(mu+n+i+1))``.

    For ``i = 0`` the first two factors are merged into ``Gamma(kappa+mu+2n+2)``: with
    ``n = 0`` and ``kappa + mu < -1`` each of them is negative, their product is not.
    """
    if i == 0:
        return float(special.gammaln(kappa + mu + 2 * n + 2) + special.gammaln(n + 1)
                     - special.gammaln(kappa + n + 1) - special.gammaln(mu + n + 1))
    return float(np.log(mu + kappa + 2 * n + 2 * i + 1)
                 + special.gammaln(kappa + mu + 2 * n + i + 1) + special.gammaln(n + i + 1)
                 - special.gammaln(kappa + n + i + 1) - special.gammaln(mu + n + i + 1))
