"""Exact-rule taps with extra linear constraints: exact zeros at given frequencies.

The ``exact`` rule (SPEC §4) chooses the taps ``h`` of smallest ``sum_k h_k^2 / w_k``
(``w_k`` the kernel's weight at tap ``k``) that satisfy the discrete moment conditions up to
the exactness degree. Harmonic disturbance rejection adds, for every rejected frequency
``f`` (``omega = 2 pi f / fs`` rad/sample), the two real conditions

    sum_k h_k cos(omega k) = 0,    sum_k h_k sin(omega k) = 0

(one at ``f = fs/2``, where the sine row vanishes), so that the response is exactly zero
there while every moment condition still holds. The solution is the weighted minimum-norm
solution ``h = W A^T (A W A^T)^{-1} b`` of all the conditions ``A h = b``, computed from the
small Gram matrix ``A W A^T`` (Cholesky, with two steps of iterative refinement), or, when
that is too ill-conditioned or singular, from the SVD of ``A sqrt(W)``. Moments are
expressed in the Legendre basis of :mod:`jacobidiff.moments`, never in monomials.

Without rejected frequencies the taps equal those of
:class:`jacobidiff.discretization.WeightedFit` (the ``exact`` rule) to rounding; the Gram
path is much faster for long windows, which is what the automatic search needs.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.polynomial import legendre
from numpy.typing import ArrayLike, NDArray
from scipy import linalg

from .moments import legendre_design as _legendre_design

#: Relative residual of the constraints above which the Gram solution is replaced by QR.
_REFINE_TOL = 1e-13


@functools.lru_cache(maxsize=32)
def legendre_design(ntaps: int, degree: int) -> NDArray[np.float64]:
    """:func:`jacobidiff.moments.legendre_design`, cached (read-only)."""
    out = _legendre_design(ntaps, degree)
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=256)
def _derivative_matrix(order: int, degree: int) -> NDArray[np.float64]:
    """``D[j, m]``: Legendre coefficient ``j`` of ``d^order/dz^order P_m``."""
    out = np.zeros((degree + 1, degree + 1))
    for m in range(order, degree + 1):
        c = np.zeros(m + 1)
        c[m] = 1.0
        d = legendre.legder(c, order)
        out[: d.size, m] = d
    out.setflags(write=False)
    return out


def moment_targets(order: int, degree: int, lag: float, ntaps: int,
                   fs: float) -> NDArray[np.float64]:
    """``d^n/dt^n P_m(z(t))`` at ``lag`` samples before the newest, ``m = 0 .. degree``.

    The same values as :func:`jacobidiff.moments.legendre_targets` (window coordinate
    ``z = 2 lag / (ntaps - 1) - 1``, ``dz/dt = -2 fs / (ntaps - 1)``).
    """
    span = max(ntaps - 1, 1)
    zstar = 2.0 * lag / span - 1.0
    scale = (-2.0 * fs / span) ** order
    basis = legendre.legvander(np.array([zstar]), degree)[0]
    return np.asarray(scale * (basis @ _derivative_matrix(order, degree)))


def rejection_rows(ntaps: int, omegas: ArrayLike) -> NDArray[np.float64]:
    """Rows ``cos(omega k)`` and ``sin(omega k)`` (``k`` = tap index) for each ``omega``.

    ``omega`` in rad/sample, in ``(0, pi]``; at ``pi`` only the cosine row is kept.
    """
    k = np.arange(ntaps)
    rows: list[NDArray[np.float64]] = []
    for w in np.atleast_1d(np.asarray(omegas, dtype=float)):
        rows.append(np.cos(w * k))
        if abs(w - np.pi) > 1e-12:
            rows.append(np.sin(w * k))
    return np.asarray(rows).reshape(-1, ntaps)


def constrained_taps(weights: NDArray[np.float64], order: int, degree: int, lag: float,
                     fs: float, reject_omegas: ArrayLike = ()) -> NDArray[np.float64]:
    """Exact-rule taps, optionally with exact zeros at ``reject_omegas`` (rad/sample).

    Parameters
    ----------
    weights : ndarray
        Positive tap weights ``w_k`` (newest sample first), e.g.
        :func:`jacobidiff.discretization.fit_weights`.
    order : int
        Derivative order ``n``.
    degree : int
        Exactness degree ``d`` (moment conditions ``m = 0 .. d``).
    lag : float
        Instant estimated, in samples before the newest sample.
    fs : float
        Sampling rate in Hz.
    reject_omegas : array_like, optional
        Frequencies (rad/sample, ``0 < omega <= pi``) where the response must vanish.

    Returns
    -------
    ndarray
        Taps, ``weights.size`` of them.

    Raises
    ------
    ValueError
        If there are more conditions than taps.

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff.rejection import constrained_taps
    >>> h = constrained_taps(np.ones(21), order=1, degree=2, lag=10.0, fs=100.0,
    ...                      reject_omegas=[2 * np.pi * 25 / 100])
    >>> bool(abs(np.sum(h * np.exp(-1j * np.pi / 2 * np.arange(21)))) < 1e-12)
    True
    >>> round(float(np.sum(h * (10.0 - np.arange(21)) / 100.0)), 12)  # first moment: 1
    1.0
    """
    w = np.asarray(weights, dtype=float)
    ntaps = w.size
    moments = legendre_design(ntaps, degree).T  # (degree + 1, ntaps)
    extra = rejection_rows(ntaps, reject_omegas)
    A = np.vstack([moments, extra]) if extra.size else moments
    if A.shape[0] > ntaps:
        raise ValueError(f"{A.shape[0]} conditions (degree {degree} moments and "
                         f"{extra.shape[0]} rejection rows) need at least as many taps; "
                         f"got {ntaps}")
    b = np.zeros(A.shape[0])
    b[: degree + 1] = moment_targets(order, degree, lag, ntaps, fs)
    taps = _gram_solution(A, w, b)
    if taps is None:
        taps = _qr_solution(A, w, b)
    return taps


def _residual(A: NDArray[np.float64], h: NDArray[np.float64],
              b: NDArray[np.float64]) -> float:
    scale = float(np.max(_matvec(np.abs(A), np.abs(h))) + np.max(np.abs(b)))
    return float(np.max(np.abs(_matvec(A, h) - b))) / max(scale, 1e-300)


def _matvec(A: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    # einsum, not BLAS: small threaded gemv calls can stall for milliseconds on a busy machine
    return np.asarray(np.einsum("ik,k...->i...", A, x))


def _gram_solution(A: NDArray[np.float64], w: NDArray[np.float64],
                   b: NDArray[np.float64]) -> NDArray[np.float64] | None:
    AW = A * w
    gram = np.einsum("ik,jk->ij", AW, A)
    try:
        factor = linalg.cho_factor(gram, check_finite=False)
    except linalg.LinAlgError:
        return None
    h = np.einsum("ik,i->k", AW, linalg.cho_solve(factor, b, check_finite=False))
    for _ in range(2):
        h = h + np.einsum("ik,i->k", AW, linalg.cho_solve(factor, b - _matvec(A, h),
                                                          check_finite=False))
    if not np.all(np.isfinite(h)) or _residual(A, h, b) > _REFINE_TOL:
        return None
    return np.asarray(h)


def _qr_solution(A: NDArray[np.float64], w: NDArray[np.float64],
                 b: NDArray[np.float64]) -> NDArray[np.float64]:
    # minimum-norm solution of (A sqrt(W)) g = b by SVD: also right when a rejection row
    # repeats what the moments already imply (e.g. fs/2 for an antisymmetric filter)
    sw = np.sqrt(w)
    g = linalg.lstsq(A * sw, b, check_finite=False)[0]
    h = sw * g
    h = h + sw * linalg.lstsq(A * sw, b - A @ h, check_finite=False)[0]
    return np.asarray(h)


def fit_taps(weights: NDArray[np.float64], order: int, degree: int, lags: ArrayLike,
             fs: float) -> NDArray[np.float64]:
    """Exact-rule taps (no rejection) for several ``lags`` at once, shape ``(len(lags), ntaps)``.

    The same taps as :meth:`jacobidiff.discretization.WeightedFit.taps` to rounding, from
    one Cholesky factorization of the Gram matrix (SVD fallback when it is singular).
    """
    w = np.asarray(weights, dtype=float)
    lag = np.atleast_1d(np.asarray(lags, dtype=float))
    A = legendre_design(w.size, degree).T
    rhs = np.stack([moment_targets(order, degree, v, w.size, fs) for v in lag], axis=-1)
    AW = A * w
    try:
        factor = linalg.cho_factor(np.einsum("ik,jk->ij", AW, A), check_finite=False)
        h = np.einsum("ik,ij->kj", AW, linalg.cho_solve(factor, rhs, check_finite=False))
        for _ in range(2):
            corr = linalg.cho_solve(factor, rhs - np.einsum("ik,kj->ij", A, h),
                                    check_finite=False)
            h = h + np.einsum("ik,ij->kj", AW, corr)
        ok = bool(np.all(np.isfinite(h)))
    except linalg.LinAlgError:
        ok = False
    if not ok:
        h = np.stack([_qr_solution(A, w, rhs[:, j]) for j in range(lag.size)], axis=-1)
    return np.asarray(h.T)


def batch_taps(weights: NDArray[np.float64], order: int, degree: int, lags: ArrayLike,
               fs: float) -> NDArray[np.float64]:
    """Exact-rule taps (no rejection) of several kernels of one degree at once.

    ``weights`` has shape ``(m, ntaps)`` (one row per kernel) and ``lags`` ``m`` values;
    returns ``(m, ntaps)`` taps, each row :func:`constrained_taps` of its weights and lag
    to rounding: one batched solve of the ``m`` Gram systems with two refinement steps,
    and :func:`constrained_taps` itself for any row whose constraint residual exceeds
    the same tolerance (or is not finite).
    """
    w = np.asarray(weights, dtype=float)
    lag = np.asarray(lags, dtype=float)
    ntaps = w.shape[1]
    A = legendre_design(ntaps, degree).T  # (degree + 1, ntaps)
    span = max(ntaps - 1, 1)
    zstar = 2.0 * lag / span - 1.0
    b = (-2.0 * fs / span) ** order * (legendre.legvander(zstar, degree)
                                       @ _derivative_matrix(order, degree))
    AW = A[None, :, :] * w[:, None, :]
    gram = AW @ A.T  # batched products (BLAS): rounding-level differences only

    def spread(c: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray((c[:, None, :] @ AW)[:, 0, :])

    try:
        h = spread(np.linalg.solve(gram, b[..., None])[..., 0])
        for _ in range(2):
            r = b - h @ A.T
            h = h + spread(np.linalg.solve(gram, r[..., None])[..., 0])
    except np.linalg.LinAlgError:
        h = np.full_like(w, np.nan)
    with np.errstate(invalid="ignore", over="ignore"):
        scale = np.max(np.abs(h) @ np.abs(A).T, axis=1) + np.max(np.abs(b), axis=1)
        resid = np.max(np.abs(h @ A.T - b), axis=1)
        bad = ~np.all(np.isfinite(h), axis=1) | ~(resid <= _REFINE_TOL * np.maximum(scale,
                                                                                    1e-300))
    for i in np.flatnonzero(bad):
        h[i] = constrained_taps(w[i], order, degree, float(lag[i]), fs)
    return np.asarray(h)
