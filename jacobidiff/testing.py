"""Property-testing utilities for FIR differentiators: hypothesis strategies and checkers.

Use them to test your own taps the way this package tests its own::

    from hypothesis import given
    from jacobidiff.testing import assert_polynomial_exactness, realized_filters

    @given(realized_filters())
    def test_my_pipeline_keeps_exactness(f):
        assert_polynomial_exactness(f.taps, fs=f.fs, order=f.order,
                                    lag=f.lag_samples, degree=f.exactness_degree)

Tolerance model: a moment condition computed in floating point carries a rounding error
of about ``eps * ntaps`` relative to ``sum |h_k| + |target|``, so the default ``tol=1e-9``
separates rounding (about 1e-14 for 1e5 taps) from a true defect of a non-exact
discretization (typically 1e-6 to 1e-2).

Independence: the checkers do not use the package's own moment code
(:mod:`jacobidiff.moments`). They build the Legendre polynomials and their derivatives from
the textbook recurrences (Bonnet's ``(m+1) P_(m+1) = (2m+1) z P_m - m P_(m-1)`` and
``P_(m+1)^(j) = P_(m-1)^(j) + (2m+1) P_m^(j-1)``) in extended precision (``longdouble``),
and the targets from the chain rule ``d^n/dt^n P_m(z(t)) = (dz/dt)^n P_m^(n)(z)``.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
from hypothesis import strategies as st
from numpy.typing import ArrayLike, NDArray

from .bounds import error_bounds
from .designs import CausalJacobi, CentralJacobi
from .filters import FIRFilter

__all__ = [
    "assert_bounds_hold",
    "assert_moment_conditions",
    "assert_polynomial_exactness",
    "assert_stream_equals_batch",
    "assert_symmetric",
    "causal_designs",
    "central_designs",
    "chunkings",
    "realized_filters",
]


# --- strategies ------------------------------------------------------------------------
def _exponents(low: float, high: float) -> st.SearchStrategy[float]:
    return st.floats(min_value=low, max_value=high, allow_nan=False, allow_infinity=False)


def causal_designs(*, orders: Sequence[int] = (0, 1, 2, 3, 4), max_q: int = 6,
                   exponents: tuple[float, float] = (-0.9, 20.0),
                   max_intervals: int = 2000) -> st.SearchStrategy[CausalJacobi]:
    """Valid :class:`~jacobidiff.CausalJacobi` designs given as ``N`` sampling intervals.

    ``N`` ranges from the shortest window that the exactness degree allows to
    ``max_intervals``; ``xi`` is ``"optimal"`` or a float in [0, 1].
    """
    @st.composite
    def build(draw: Any) -> CausalJacobi:
        order = draw(st.sampled_from(list(orders)))
        q = draw(st.integers(0, max_q))
        optimal = draw(st.booleans())
        xi: float | str = "optimal" if optimal else draw(st.floats(0.0, 1.0))
        degree = order + q + (1 if optimal else 0)
        n_int = draw(st.integers(max(degree, 1), max(max_intervals, degree + 1)))
        return CausalJacobi(order=order, kappa=draw(_exponents(*exponents)),
                            mu=draw(_exponents(*exponents)), q=q, N=n_int,
                            xi=xi)  # type: ignore[arg-type]

    return build()


def central_designs(*, orders: Sequence[int] = (0, 1, 2, 3, 4), max_q: int = 6,
                    exponents: tuple[float, float] = (-0.9, 20.0),
                    max_intervals: int = 2000) -> st.SearchStrategy[CentralJacobi]:
    """Valid :class:`~jacobidiff.CentralJacobi` designs (even ``N``)."""
    @st.composite
    def build(draw: Any) -> CentralJacobi:
        order = draw(st.sampled_from(list(orders)))
        q = draw(st.integers(0, max_q))
        half = draw(st.integers(max((order + q + 2) // 2, 1), max(max_intervals // 2, 1)))
        return CentralJacobi(order=order, kappa=draw(_exponents(*exponents)),
                             mu=draw(_exponents(*exponents)), q=q, N=2 * half)

    return build()


def realized_filters(*, rules: Sequence[str] = ("exact",), fs: float = 1000.0,
                     **design_options: Any) -> st.SearchStrategy[FIRFilter]:
    """Filters realized from causal or central designs with one of ``rules``.

    Rules that sample the kernel at the window ends are only drawn for non-negative
    exponents; ``"simpson"`` only for even ``N``.
    """
    @st.composite
    def build(draw: Any) -> FIRFilter:
        central = draw(st.booleans())
        design: CausalJacobi | CentralJacobi = draw(
            central_designs(**design_options) if central else causal_designs(**design_options))
        allowed = [r for r in rules
                   if not (r in ("trapezoidal", "simpson") and min(design.kappa, design.mu) < 0)
                   and not (r == "simpson" and (design.N or 0) % 2)
                   and not (r == "midpoint" and central)]
        if not allowed:
            allowed = ["exact"]
        return design.fir(fs, rule=draw(st.sampled_from(allowed)))

    return build()


def chunkings(length: int, *, max_chunks: int = 8) -> st.SearchStrategy[list[int]]:
    """Sorted cut points that split ``length`` samples into at most ``max_chunks`` chunks."""
    return st.lists(st.integers(0, length), max_size=max_chunks - 1).map(sorted)


# --- independent moments -----------------------------------------------------------------
def _legendre_derivatives(z: NDArray[np.longdouble], degree: int,
                          derivative: int) -> NDArray[np.longdouble]:
    """``P_m^(j)(z)`` for ``m = 0 .. degree`` (rows), ``j = derivative``, by recurrences."""
    table = np.zeros((derivative + 1, degree + 1, z.size), dtype=np.longdouble)
    table[0, 0] = 1
    if degree >= 1:
        table[0, 1] = z
    for m in range(1, degree):
        table[0, m + 1] = ((2 * m + 1) * z * table[0, m] - m * table[0, m - 1]) / (m + 1)
    for j in range(1, derivative + 1):
        if degree >= 1:
            table[j, 1] = 1 if j == 1 else 0
        for m in range(1, degree):
            table[j, m + 1] = table[j, m - 1] + (2 * m + 1) * table[j - 1, m]
    return np.asarray(table[derivative])


def _window_z(ntaps: int) -> NDArray[np.longdouble]:
    """Tap ``k`` at ``z = 2 k / (ntaps - 1) - 1`` (``z = -1``: the newest sample)."""
    k = np.arange(ntaps, dtype=np.longdouble)
    return np.asarray(2 * k / max(ntaps - 1, 1) - 1 if ntaps > 1 else k * 0)


def _targets(order: int, degree: int, lag: float, ntaps: int,
             fs: float) -> NDArray[np.longdouble]:
    """``d^n/dt^n P_m(z(t))`` at the estimated instant, ``z(t) = 2 (t_0 - t) fs / K - 1``."""
    span = max(ntaps - 1, 1)
    zstar = np.array([2 * np.longdouble(lag) / span - 1], dtype=np.longdouble)
    dz_dt = -2 * np.longdouble(fs) / span
    return np.asarray(dz_dt ** order * _legendre_derivatives(zstar, degree, order)[:, 0])


def _defects(taps: ArrayLike, fs: float, order: int, lag: float,
             degree: int) -> NDArray[np.float64]:
    """``|sum_k h_k P_m(z_k) - target_m| / (sum_k |h_k| + |target_m|)``, ``m = 0 .. degree``."""
    h = np.asarray(taps, dtype=np.longdouble)
    basis = _legendre_derivatives(_window_z(h.size), degree, 0)  # (degree + 1, ntaps)
    target = _targets(order, degree, lag, h.size, fs)
    got = basis @ h
    scale = np.sum(np.abs(h)) + np.abs(target)
    return np.asarray(np.abs(got - target) / np.where(scale > 0, scale, 1), dtype=np.float64)


# --- checkers ----------------------------------------------------------------------------
def assert_moment_conditions(taps: ArrayLike, *, fs: float, order: int, lag: float,
                             degree: int, tol: float = 1e-9) -> None:
    """Assert the discrete moment conditions ``0 .. degree`` hold to relative ``tol``.

    Parameters
    ----------
    taps : array_like
        Coefficients in scipy ``lfilter`` order (``taps[0]`` on the newest sample).
    fs : float
        Sampling rate in Hz.
    order : int
        Derivative order the taps estimate.
    lag : float
        Position of the estimated instant in samples before the newest sample of the window
        (``FIRFilter.lag_samples``: ``lead + delay * fs``).
    degree : int
        Polynomial degree the taps claim to reproduce.
    tol : float, default 1e-9
        Relative tolerance (see the module's tolerance model).
    """
    defects = _defects(taps, fs, order, lag, degree)
    worst = int(np.argmax(defects))
    if defects[worst] > tol:
        raise AssertionError(
            f"moment condition of degree {worst} fails: relative defect {defects[worst]:.3e} "
            f"> tol {tol:g} (taps exact only up to degree "
            f"{int(np.flatnonzero(defects > tol)[0]) - 1})")


def assert_polynomial_exactness(taps: ArrayLike, *, fs: float, order: int, lag: float,
                                degree: int, tol: float = 1e-9, trials: int = 5,
                                seed: int = 0) -> None:
    """Assert the taps give the exact ``order``-th derivative of random polynomials.

    Polynomials of degree ``degree`` with random Legendre coefficients on the window are
    sampled, filtered, and compared with their analytic derivative at the estimated
    instant; the error is measured relative to ``sum_k |h_k x_k| + |x^(n)|``.
    """
    h = np.asarray(taps, dtype=float)
    rng = np.random.default_rng(seed)
    basis = _legendre_derivatives(_window_z(h.size), degree, 0).T  # (ntaps, degree + 1)
    target = _targets(order, degree, lag, h.size, fs)
    for _ in range(trials):
        coef = rng.standard_normal(degree + 1)
        values = np.asarray(basis @ coef, dtype=np.float64)
        est, true = float(h @ values), float(target @ coef)
        scale = float(np.abs(h) @ np.abs(values)) + abs(true)
        if abs(est - true) > tol * scale:
            raise AssertionError(f"degree-{degree} polynomial: estimate {est!r} vs exact "
                                 f"{true!r} (relative error {abs(est - true) / scale:.3e})")


def assert_symmetric(fir: FIRFilter, *, tol: float = 1e-12) -> None:
    """Assert a central filter with ``kappa = mu`` is (anti)symmetric: ``h[N-k] = (-1)^n h[k]``."""
    h = fir.taps
    mirrored = (-1.0) ** fir.order * h[::-1]
    err = float(np.max(np.abs(h - mirrored)))
    if err > tol * float(np.max(np.abs(h))):
        raise AssertionError(f"taps are not {'anti' if fir.order % 2 else ''}symmetric: "
                             f"max |h - (-1)^n h[::-1]| = {err:.3e}")


def assert_stream_equals_batch(fir: FIRFilter, x: ArrayLike, cuts: Sequence[int], *,
                               axis: int = -1, rtol: float = 1e-10) -> None:
    """Assert that pushing ``x`` in chunks (split at ``cuts``) equals ``fir.apply(x)``."""
    arr = np.asarray(x, dtype=float)
    batch = fir.apply(arr, axis=axis)
    s = fir.stream(axis=axis)
    bounds = [0, *sorted(cuts), arr.shape[axis]]
    parts = [s.push(np.take(arr, range(a, b), axis=axis)) for a, b in
             itertools.pairwise(bounds)]
    streamed = np.concatenate([*parts, s.finish()], axis=axis)
    if streamed.shape != batch.shape or not np.array_equal(np.isnan(streamed), np.isnan(batch)):
        raise AssertionError("stream output differs from batch output in shape or NaN pattern")
    ok = np.isfinite(batch)
    if ok.any():
        scale = float(np.max(np.abs(batch[ok])))
        err = float(np.max(np.abs(streamed[ok] - batch[ok])))
        if err > rtol * max(scale, 1e-300):
            raise AssertionError(f"stream differs from batch by {err:.3e} (scale {scale:.3e})")


def assert_bounds_hold(fir: FIRFilter, *, delta: float, M: float, seed: int = 0,
                       trials: int = 20) -> None:
    """Assert realized errors never exceed the error bounds (SPEC §6).

    The signal is a random polynomial of degree ``d + 1`` scaled so that
    ``|x^(d+1)| = M`` plus uniform noise in ``[-delta, delta]``; the error of each trial
    must not exceed ``bounded_noise(delta) + truncation(M)`` (plus rounding).
    """
    bounds = error_bounds(fir)
    d = bounds.exactness_degree
    if d < fir.order:
        raise AssertionError(f"the taps are exact only to degree {d} < order {fir.order}: "
                             "no truncation bound to check")
    rng = np.random.default_rng(seed)
    ts = 1.0 / fir.fs
    u = (fir.lag_samples - np.arange(fir.ntaps)) * ts  # tap times relative to the instant
    import math

    for _ in range(trials):
        low = rng.standard_normal(d + 1)
        # x(t) = sum_j low_j u^j + M u^(d+1)/(d+1)!  ->  x^(d+1) = M everywhere
        x = np.polynomial.polynomial.polyval(u, low) + M * u ** (d + 1) / math.factorial(d + 1)
        true = math.factorial(fir.order) * low[fir.order] if fir.order <= d else 0.0
        noise = rng.uniform(-delta, delta, fir.ntaps)
        est = float(fir.taps @ (x + noise))
        bound = bounds.bounded_noise(delta) + bounds.truncation(M)
        slack = 1e-9 * (float(np.abs(fir.taps) @ np.abs(x + noise)) + abs(true))
        if abs(est - true) > bound + slack:
            raise AssertionError(f"error {abs(est - true):.6e} exceeds the bound {bound:.6e}")
