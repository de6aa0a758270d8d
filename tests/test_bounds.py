"""Error bounds (SPEC §6): definitions, property tests that realized errors stay below them."""

from __future__ import annotations

import itertools
import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import causal_kernel

from jacobidiff import (
    ButterworthDifference,
    CausalJacobi,
    CentralJacobi,
    FIRFilter,
    SavitzkyGolay,
    continuous_bounds,
    error_bounds,
)
from jacobidiff.bounds import discretization_error, worst_case_bias


def test_definitions_on_the_taps() -> None:
    filt = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0, rule="exact")
    b = filt.error_bounds()
    h = filt.taps
    assert b.noise_l1 == pytest.approx(np.sum(np.abs(h)))
    assert b.noise_l2 == pytest.approx(np.sqrt(np.sum(h ** 2)))
    assert b.delay == filt.delay and b.exactness_degree == filt.exactness_degree == 4
    u = (filt.lag_samples - np.arange(h.size)) / 1000.0
    assert b.truncation(3.0) == pytest.approx(3.0 * np.sum(np.abs(h) * np.abs(u) ** 5) / 120)
    assert b.bounded_noise(0.5) == pytest.approx(0.5 * b.noise_l1)
    assert b.white_noise_std(0.2) == pytest.approx(0.2 * b.noise_l2)
    assert b.total(3.0, 0.5) == pytest.approx(b.truncation(3.0) + b.bounded_noise(0.5))


@st.composite
def filters(draw: st.DrawFn) -> FIRFilter:
    n = draw(st.integers(0, 3))
    q = draw(st.integers(0, 2))
    kappa = draw(st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.0]))
    mu = draw(st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.0]))
    central = draw(st.booleans())
    N = 2 * draw(st.integers(6, 30))
    cls = CentralJacobi if central else CausalJacobi
    return cls(order=n, kappa=kappa, mu=mu, q=q, N=N).fir(200.0, rule="exact")


@settings(max_examples=40)
@given(filters(), st.integers(0, 2**32 - 1), st.floats(0.0, 2.0))
def test_realized_error_never_exceeds_the_bound(filt: FIRFilter, seed: int, delta: float) -> None:
    # x = polynomial of degree d + 1 (so |x^(d+1)| = M exactly) plus noise |w| <= delta
    rng = np.random.default_rng(seed)
    b = filt.error_bounds()
    d = b.exactness_degree
    coef = rng.normal(size=d + 2)
    M = abs(coef[-1]) * math.factorial(d + 1)
    fs = filt.fs
    L = filt.ntaps + 40
    t = np.arange(L) / fs
    t0 = t[L // 2]
    poly = np.polynomial.Polynomial(coef)
    x = poly((t - t0) * 5.0)  # time scaled so the derivatives are of moderate size
    M *= 5.0 ** (d + 1)
    noise = rng.uniform(-delta, delta, size=L)
    y = filt.apply(x + noise)
    truth = poly.deriv(filt.order)((t - filt.delay - t0) * 5.0) * 5.0 ** filt.order
    ok = np.isfinite(y)
    err = np.abs(y[ok] - truth[ok])
    bound = b.truncation(M) + b.bounded_noise(delta)
    assert np.all(err <= bound * (1 + 1e-9) + 1e-9 * (np.max(np.abs(truth)) + b.noise_l1))


def test_truncation_bound_is_attained_by_a_sign_matched_signal() -> None:
    # the bound is sharp: a signal whose (d+1)-th derivative is +-M with the taps' sign pattern
    # attains it to first order; here the monomial u^(d+1) attains it when all h_k u_k^(d+1) have
    # one sign, as for a n = 0, q = 0 smoother with kappa = mu = 0 (box filter) at xi = 0
    filt = CausalJacobi(order=0, kappa=0.0, mu=0.0, q=0, N=10, xi=0.0).fir(100.0, rule="exact")
    b = filt.error_bounds()
    assert b.exactness_degree == 0
    u = (filt.lag_samples - np.arange(filt.ntaps)) / 100.0
    x = -np.abs(u)  # not smooth, but |x'| = 1 = M and the error equals sum |h| |u|
    est = float(np.sum(filt.taps * x))
    assert abs(est - 0.0) == pytest.approx(b.truncation(1.0))


def test_white_noise_std_statistically() -> None:
    filt = CentralJacobi(order=1, kappa=1.0, mu=1.0, q=2, N=40).fir(500.0, rule="exact")
    rng = np.random.default_rng(1)
    noise = rng.normal(scale=0.3, size=200_000)
    y = filt.apply(noise)
    std = np.nanstd(y)
    assert std == pytest.approx(filt.error_bounds().white_noise_std(0.3), rel=0.02)


def test_worst_case_bias_against_dense_grid_and_a_sinusoid() -> None:
    filt = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05).fir(1000.0, rule="exact")
    fmax = 20.0
    f = np.linspace(0.0, fmax, 200001)
    w = 2 * np.pi * f
    dense = np.max(np.abs(filt.response(f) - 1j * w * np.exp(-1j * w * filt.delay)))
    got = worst_case_bias(filt, fmax)
    assert got == pytest.approx(dense, rel=1e-6)
    assert filt.error_bounds().bias(fmax) == got
    # a unit sinusoid at 15 Hz: the steady-state error amplitude is below the bias bound
    t = np.arange(2000) / 1000.0
    y = filt.apply(np.sin(2 * np.pi * 15 * t))
    truth = 2 * np.pi * 15 * np.cos(2 * np.pi * 15 * (t - filt.delay))
    assert np.nanmax(np.abs(y - truth)) <= got * (1 + 1e-9)


def test_error_bounds_need_fir_taps() -> None:
    bw = ButterworthDifference(order=1, filter_order=4, cutoff=10.0).realize(100.0)
    with pytest.raises(TypeError, match="FIR taps"):
        error_bounds(bw)
    trap = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0, "trapezoidal")
    with pytest.raises(ValueError, match="not exact"):
        trap.error_bounds().truncation(1.0)
    with pytest.raises(ValueError, match="delta"):
        trap.error_bounds().bounded_noise(-1.0)
    with pytest.raises(TypeError, match="complex"):
        error_bounds(FIRFilter([1j, 1.0], fs=1.0, order=0, delay=0.0))


def test_comparators_have_bounds() -> None:
    sg = SavitzkyGolay(order=1, window_length=21, polyorder=3).realize(100.0)
    b = sg.error_bounds()
    assert b.exactness_degree == 4  # symmetric window: odd-degree fit is exact one degree more
    assert b.noise_l2 == pytest.approx(np.sqrt(np.sum(sg.taps ** 2)))


# --- continuous counterparts --------------------------------------------------------------------
def test_continuous_l1_matches_mpmath() -> None:
    n, kappa, mu, q, T = 1, 1.0, 2.0, 1, 0.1
    d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, T=T)
    c = continuous_bounds(d)
    xi = d.xi_value
    with mp.workdps(20):
        roots = [0.0, *sorted(float(r) for r in _roots(d)), 1.0]
        l1 = mp.fsum(mp.quad(lambda t: abs(causal_kernel(n, kappa, mu, q, xi, t)), [a, b])
                     for a, b in itertools.pairwise(roots))
    assert c.noise_l1 == pytest.approx(float(l1) / T ** n, rel=1e-8)
    assert c.delay == pytest.approx(T * xi) and c.exactness_degree == n + q + 1


def _roots(d: CausalJacobi) -> list[float]:
    g = np.linspace(1e-6, 1 - 1e-6, 20001)
    v = d.kernel(g)
    return [float(g[i]) for i in np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))]


def test_discrete_bounds_converge_to_the_continuous_ones() -> None:
    d = CentralJacobi(order=2, kappa=2.0, mu=2.0, q=2, T=0.2)
    c = continuous_bounds(d)
    for fs in (1000.0, 4000.0):
        b = d.fir(fs, rule="trapezoidal").error_bounds()
        assert b.noise_l1 == pytest.approx(c.noise_l1, rel=2e-3)
        assert b.noise_l2 == pytest.approx(c.white_noise_std(1.0, fs), rel=2e-3)
    exact = d.fir(4000.0, rule="exact").error_bounds()
    assert exact.truncation(1.0) == pytest.approx(c.truncation(1.0), rel=1e-2)
    assert math.isinf(continuous_bounds(CausalJacobi(order=0, kappa=-0.6, mu=1.0, q=0,
                                                     T=0.1)).q_l2)


def test_discretization_error_shrinks_with_fs() -> None:
    d = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05)
    errs = [discretization_error(d, d.fir(fs, rule="trapezoidal"), 30.0)
            for fs in (500.0, 1000.0, 2000.0)]
    assert errs[0] > 3 * errs[1] > 9 * errs[2]
    exact = [discretization_error(d, d.fir(fs, rule="exact"), 30.0) for fs in (500.0, 2000.0)]
    assert exact[1] < exact[0]


def test_error_bounds_discretization_error_method() -> None:
    d = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05)
    filt = d.fir(1000.0, rule="trapezoidal")
    assert filt.error_bounds().discretization_error(d, 30.0) == discretization_error(d, filt,
                                                                                     30.0)
