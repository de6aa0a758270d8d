"""Quadrature rules that turn a continuous Jacobi kernel into FIR taps (SPEC §4).

All rules work in window coordinates: ``tau in [0, 1]`` with ``tau = 0`` the newest
sample. A kernel is described by :class:`KernelSpec`: the weight exponents
``(kappa, mu)`` and the polynomial part ``p(tau)`` (``Q(tau) = w(tau) p(tau)``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg, special

from .moments import legendre_design, legendre_targets
from .polynomials import log_weight

RULES: tuple[str, ...] = ("trapezoidal", "midpoint", "simpson", "product", "exact")

#: Relative floor of the fit weights (see :func:`fit_weights`).
WEIGHT_FLOOR = 1e-10


@dataclass(frozen=True)
class KernelSpec:
    """Continuous kernel ``Q(tau) = (1 - tau)^mu tau^kappa p(tau)`` on ``[0, 1]``.

    ``log_poly_terms(tau)`` returns ``(log_scale, values)`` with ``p(tau) =
    sum_i exp(log_scale[i] + log w(tau)) * values[i]`` so that huge constants and tiny
    weights are combined in log space.
    """

    kappa: float
    mu: float
    log_scale: NDArray[np.float64]
    poly_terms: Callable[[NDArray[np.float64]], NDArray[np.float64]]

    def __call__(self, tau: ArrayLike) -> NDArray[np.float64]:
        """Kernel values ``Q(tau)``."""
        t = np.asarray(tau, dtype=float)
        return _log_combined(self, t, log_weight(t, self.mu, self.kappa))


def tap_positions(n_intervals: int, rule: str) -> NDArray[np.float64]:
    """Window positions ``tau_k`` (0 = newest) of the samples each tap multiplies."""
    if rule == "midpoint":
        return (np.arange(n_intervals) + 0.5) / n_intervals
    return np.arange(n_intervals + 1) / n_intervals


def fit_weights(positions: NDArray[np.float64], half_width: float, mu: float,
                kappa: float) -> NDArray[np.float64]:
    """Sample weights of the kernel's weight ``(1 - tau)^mu tau^kappa``, scaled to max 1.

    ``w(tau_k)`` at interior positions; at a window end (``tau = 0`` or ``1``), where
    ``w`` vanishes or is singular, its mean over the half cell ``[0, hw]`` (or
    ``[1 - hw, 1]``), from the incomplete beta function. So the weights are finite and
    positive for every ``kappa, mu > -1``, and all equal for ``kappa = mu = 0`` (then the
    weighted fit is the Savitzky–Golay filter). Weights below ``WEIGHT_FLOOR`` of the
    peak are raised to it, which keeps the fit well conditioned for large exponents.
    """
    lw = log_weight(positions, mu, kappa)
    lw[positions == 0.0] = _log_end_mean(kappa, mu, half_width)
    lw[positions == 1.0] = _log_end_mean(mu, kappa, half_width)
    # Floor at WEIGHT_FLOOR of the peak: below it a sample's weight no longer matters to the
    # fit, but a larger dynamic range would make the weighted basis ill-conditioned.
    return np.asarray(np.maximum(np.exp(lw - lw.max()), WEIGHT_FLOOR))


@functools.lru_cache(maxsize=4096)
def _log_end_mean(a: float, b: float, hw: float) -> float:
    """``log((1/hw) integral_0^hw u^a (1 - u)^b du)`` without under- or overflow.

    ``integral = hw^(a+1) integral_0^1 s^a (1 - hw s)^b ds``; the last integral by
    Gauss–Jacobi quadrature with weight ``s^a`` (its integrand is smooth).
    """
    x, w = special.roots_jacobi(_GAUSS_NODES, 0.0, a)
    s = (x + 1) / 2
    terms = np.log(w) + b * np.log1p(-hw * s) - (a + 1) * np.log(2.0)
    return float(a * np.log(hw) + special.logsumexp(terms))


class WeightedFit:
    """Weighted least-squares polynomial fit on a window: its taps and estimates at any instant.

    The fit of degree ``degree`` to ``ntaps = weights.size`` samples with sample weights
    ``weights`` (``weights[0]`` on the newest sample) defines, for any ``lag`` (samples
    before the newest sample), the estimate of the ``order``-th derivative at that
    instant. Its taps satisfy the discrete moment conditions up to ``degree`` exactly;
    among all taps that do, they are the closest to any kernel of the form
    ``weights * polynomial`` in the ``1/weights``-weighted norm. Computed through a QR
    factorization of the weighted Legendre design (never a raw Vandermonde solve), with one
    step of iterative refinement: strongly varying weights (large exponents on a short
    window) make the weighted basis ill-conditioned.

    Parameters
    ----------
    weights : ndarray
        Positive sample weights, newest sample first.
    order : int
        Derivative order.
    degree : int
        Degree of the fitted polynomial (the exactness degree), ``<= weights.size - 1``.
    fs : float
        Sampling rate in Hz.
    """

    def __init__(self, weights: NDArray[np.float64], order: int, degree: int,
                 fs: float) -> None:
        self.order, self.degree, self.fs = order, degree, fs
        self.ntaps = weights.size
        self._sw = np.sqrt(weights)

    @cached_property
    def _design(self) -> NDArray[np.float64]:
        return legendre_design(self.ntaps, self.degree)

    @cached_property
    def _qr(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        # computed on first use: filters realized with other rules only need it for edges
        q, r = linalg.qr(self._design * self._sw[:, None], mode="economic", check_finite=False)
        return q, r

    def _targets(self, lags: ArrayLike) -> NDArray[np.float64]:
        return legendre_targets(self.order, self.degree, lags, self.ntaps, self.fs)

    def taps(self, lags: ArrayLike) -> NDArray[np.float64]:
        """Taps (shape ``(len(lags), ntaps)``) estimating the derivative at each lag."""
        rhs = self._targets(lags).T  # (degree+1, nlags)
        q, r = self._qr
        qw = q * self._sw[:, None]

        def solve(target: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.asarray(qw @ linalg.solve_triangular(r, target, trans="T",
                                                           check_finite=False))

        taps = solve(rhs)
        taps += solve(rhs - self._design.T @ taps)  # iterative refinement of the moments
        return np.asarray(taps.T)

    def estimate(self, windows: NDArray[np.float64], lags: ArrayLike) -> NDArray[np.float64]:
        """Fit each window (last axis: ``ntaps`` samples, newest first); estimates at ``lags``.

        Costs ``O(ntaps * degree)`` per window whatever the number of lags, so boundary
        estimates of long filters never form a ``lags x ntaps`` tap matrix. The windows are
        scaled by a power of two (exact) so that samples near the float64 limit do not
        overflow inside the fit; estimates beyond that limit raise ``ValueError``.
        """
        q, r = self._qr
        peak = float(np.max(np.abs(windows), initial=0.0))
        exponent = int(np.frexp(peak)[1]) if peak > 0 else 0
        windows = np.ldexp(windows, -exponent)

        def fit(values: NDArray[np.float64]) -> NDArray[np.float64]:
            proj = (values * self._sw) @ q
            flat = proj.reshape(-1, proj.shape[-1]).T
            return np.asarray(linalg.solve_triangular(r, flat, check_finite=False).T
                              .reshape(proj.shape))

        coef = fit(windows)
        coef += fit(windows - coef @ self._design.T)  # iterative refinement of the fit
        scaled = coef @ self._targets(lags).T
        top = float(np.max(np.abs(scaled), initial=0.0))
        if top > 0 and int(np.frexp(top)[1]) + exponent > 1024:
            raise ValueError(f"boundary estimates reach about 2^{int(np.frexp(top)[1]) + exponent}"
                             f", beyond the float64 range (samples up to {peak:.3g}): rescale x")
        return np.asarray(np.ldexp(scaled, exponent))


def weighted_fit_taps(weights: NDArray[np.float64], order: int, degree: int,
                      lags: ArrayLike, fs: float) -> NDArray[np.float64]:
    """Taps of :class:`WeightedFit` at each lag, shape ``(len(lags), ntaps)``."""
    return WeightedFit(weights, order, degree, fs).taps(lags)


def newton_cotes_weights(n_intervals: int, rule: str) -> NDArray[np.float64]:
    """Weights ``c_k`` of ``integral_0^1 f ≈ sum_k c_k f(tau_k)`` for the sampled rules."""
    if rule == "trapezoidal":
        c = np.ones(n_intervals + 1)
        c[[0, -1]] = 0.5
    elif rule == "simpson":
        c = np.ones(n_intervals + 1)
        c[1:-1:2], c[2:-1:2] = 4.0, 2.0
        c /= 3.0
    elif rule == "midpoint":
        c = np.ones(n_intervals)
    else:  # pragma: no cover - guarded by the caller
        raise ValueError(f"rule {rule!r} has no Newton-Cotes weights")
    return c / n_intervals


_GAUSS_NODES = 24


def product_integration_taps(kernel: KernelSpec, n_intervals: int) -> NDArray[np.float64]:
    """``h_k = integral_0^1 Q(tau) phi_k(tau) dtau`` with hat functions ``phi_k`` at ``k/N``.

    Exact integration of the weight against the piecewise-linear interpolant of the samples:
    interior cells by Gauss–Legendre, the two end cells by Gauss–Jacobi with the end's
    exponent, so singular weights (``-1 < kappa or mu < 0``) give finite taps.
    """
    n = n_intervals
    m = _GAUSS_NODES
    h = np.zeros(n + 1)
    if n == 1:
        x, wq = special.roots_jacobi(m, kernel.mu, kernel.kappa)
        tau = (x + 1) / 2
        poly = _log_combined(kernel, tau,
                             np.log(wq) - (kernel.mu + kernel.kappa + 1) * np.log(2.0))
        h[0], h[1] = np.sum(poly * (1 - tau)), np.sum(poly * tau)
        return h
    # interior cells [j, j+1]/N, j = 1 .. N-2, Gauss–Legendre
    x, wq = special.roots_legendre(m)
    u = (x + 1) / 2  # position inside a cell
    if n > 2:
        j = np.arange(1, n - 1)
        tau = (j[:, None] + u[None, :]) / n
        vals = kernel(tau) * (wq / 2 / n)[None, :]
        np.add.at(h, j, np.sum(vals * (1 - u)[None, :], axis=1))
        np.add.at(h, j + 1, np.sum(vals * u[None, :], axis=1))
    # first cell [0, 1/N]: weight tau^kappa handled by Gauss–Jacobi
    xj, wj = special.roots_jacobi(m, 0.0, kernel.kappa)
    uj = (xj + 1) / 2
    tau = uj / n
    vals = _log_combined(kernel, tau, kernel.mu * np.log1p(-tau) + np.log(wj)
                         - (kernel.kappa + 1) * np.log(2.0 * n))
    h[0] += np.sum(vals * (1 - uj))
    h[1] += np.sum(vals * uj)
    # last cell [(N-1)/N, 1]: weight (1 - tau)^mu
    xj, wj = special.roots_jacobi(m, kernel.mu, 0.0)
    uj = (xj + 1) / 2
    tau = (n - 1 + uj) / n
    vals = _log_combined(kernel, tau, kernel.kappa * np.log(tau) + np.log(wj)
                         - (kernel.mu + 1) * np.log(2.0 * n))
    h[n - 1] += np.sum(vals * (1 - uj))
    h[n] += np.sum(vals * uj)
    return h


def _log_combined(kernel: KernelSpec, tau: NDArray[np.float64],
                  log_factor: NDArray[np.float64]) -> NDArray[np.float64]:
    """``sum_i exp(log_scale[i] + log_factor) * values[i]``, every magnitude in log space.

    The constants (up to ``e^1400`` for exponents near 1000) and the weights (down to
    ``e^-1400``) only meet inside one ``exp``, so no intermediate over- or underflows.
    ``log_factor = +inf`` (a singular weight at an end) gives ``±inf`` where the
    polynomial term is non-zero.
    """
    vals = kernel.poly_terms(tau)  # shape (terms,) + tau.shape
    expo = kernel.log_scale.reshape((-1,) + (1,) * tau.ndim) + log_factor
    peak = float(np.max(np.abs(vals), initial=0.0))
    if np.max(expo, initial=-np.inf) + np.log(max(peak, 1e-300)) < 700.0:
        return np.asarray(np.sum(np.exp(expo) * vals, axis=0))  # nothing can overflow
    nonzero = vals != 0.0
    log_mag = np.log(np.abs(np.where(nonzero, vals, 1.0)))
    expo = expo + log_mag
    return np.asarray(np.sum(np.sign(vals) * np.exp(np.where(nonzero, expo, -np.inf)), axis=0))
