"""FIR taps of every rule: exactness, independent slow implementations, peer oracles."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.polynomial import legendre
from oracles import causal_kernel
from scipy import signal

from jacobidiff import CausalJacobi, CentralJacobi
from jacobidiff.moments import exactness_degree, moment_defects

exps = st.floats(min_value=-0.99, max_value=60.0, allow_nan=False)


def _random_poly_check(taps: np.ndarray, fs: float, order: int, lag: float, degree: int,
                       rng: np.random.Generator) -> float:
    """Apply taps to a random polynomial of degree <= `degree`; relative error of x^(n)."""
    ntaps = taps.size
    k = np.arange(ntaps)
    span = max(ntaps - 1, 1)
    z = 2.0 * k / span - 1.0  # window coordinate of tap k (newest sample at z = -1)
    coef = rng.standard_normal(degree + 1)
    values = legendre.legval(z, coef)
    zstar = 2.0 * lag / span - 1.0
    true = (-2.0 * fs / span) ** order * legendre.legval(zstar, legendre.legder(coef, order))
    est = float(taps @ values)
    scale = float(np.abs(taps) @ np.abs(values)) + abs(true)
    return abs(est - true) / scale


@settings(max_examples=60)
@given(order=st.integers(0, 4), kappa=exps, mu=exps, q=st.integers(0, 8),
       optimal=st.booleans(), xi=st.floats(0.0, 1.0), extra=st.integers(0, 100_000),
       seed=st.integers(0, 2**32 - 1))
def test_exact_rule_reproduces_polynomial_derivatives(order: int, kappa: float, mu: float,
                                                      q: int, optimal: bool, xi: float,
                                                      extra: int, seed: int) -> None:
    degree = order + q + (1 if optimal else 0)
    n_int = min(max(degree, 1) + extra, 100_000)  # from the minimum window up to 1e5 intervals
    d = CausalJacobi(order=order, kappa=kappa, mu=mu, q=q, N=n_int,
                     xi="optimal" if optimal else xi)
    fs = 1000.0
    f = d.fir(fs, rule="exact")
    assert f.exactness_degree == d.exactness_degree >= degree
    rng = np.random.default_rng(seed)
    rel = _random_poly_check(f.taps, fs, order, f.lag_samples, d.exactness_degree, rng)
    assert rel <= 1e-9
    assert np.max(moment_defects(f.taps, fs, order, f.lag_samples, d.exactness_degree)) <= 1e-9


def test_exact_rule_for_kappa_mu_zero_is_savitzky_golay() -> None:
    for n_int, order, q in [(20, 1, 2), (30, 2, 3), (50, 0, 4)]:
        f = CentralJacobi(order=order, kappa=0.0, mu=0.0, q=q, N=n_int).fir(100.0, rule="exact")
        deg = f.exactness_degree
        assert deg is not None
        sg = signal.savgol_coeffs(n_int + 1, deg, deriv=order, delta=0.01, use="dot")
        assert np.allclose(f.taps[::-1], sg, rtol=1e-10, atol=1e-10 * np.abs(sg).max())
    f = CausalJacobi(order=1, kappa=0.0, mu=0.0, q=2, N=24, xi=0.0).fir(100.0, rule="exact")
    sg = signal.savgol_coeffs(25, 3, deriv=1, delta=0.01, pos=24, use="dot")
    assert np.allclose(f.taps[::-1], sg, rtol=1e-10, atol=1e-10 * np.abs(sg).max())


def _slow_taps(d: CausalJacobi, n_int: int, fs: float, rule: str) -> np.ndarray:
    """Independent implementation: 40-digit kernel sampled with the textbook weights."""
    n, T = d.order, n_int / fs
    xi = d.xi_value
    if rule == "midpoint":
        pos = [(mp.mpf(k) + mp.mpf(1) / 2) / n_int for k in range(n_int)]
        w = [mp.mpf(1) / n_int] * n_int
    else:
        pos = [mp.mpf(k) / n_int for k in range(n_int + 1)]
        if rule == "trapezoidal":
            w = [mp.mpf(1) / n_int] * (n_int + 1)
            w[0] = w[-1] = mp.mpf(1) / (2 * n_int)
        else:  # simpson
            w = [mp.mpf(2 if k % 2 == 0 else 4) / (3 * n_int) for k in range(n_int + 1)]
            w[0] = w[-1] = mp.mpf(1) / (3 * n_int)
    return np.array([float((-mp.mpf(T)) ** (-n) * wk * causal_kernel(n, d.kappa, d.mu, d.q, xi, p))
                     for wk, p in zip(w, pos, strict=True)])


@pytest.mark.parametrize("rule", ["trapezoidal", "midpoint", "simpson"])
@pytest.mark.parametrize(("n", "kappa", "mu", "q", "n_int"),
                         [(2, 2.0, 2.0, 1, 54), (1, 0.94, 0.0, 2, 40), (0, 3.5, 1.0, 0, 16)])
def test_sampled_rules_match_slow_implementation(rule: str, n: int, kappa: float, mu: float,
                                                 q: int, n_int: int) -> None:
    d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, N=n_int)
    f = d.fir(1000.0, rule=rule)
    ref = _slow_taps(d, n_int, 1000.0, rule)
    assert np.allclose(f.taps, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    expected_delay = d.xi_value * n_int / 1000.0 - (0.5e-3 if rule == "midpoint" else 0.0)
    assert f.delay == pytest.approx(expected_delay, rel=1e-14)


@pytest.mark.parametrize(("kappa", "mu"), [(-0.5, 1.0), (0.94, -0.3), (2.0, 2.0)])
def test_product_rule_against_mpmath_quadrature(kappa: float, mu: float) -> None:
    n, q, n_int, fs = 1, 1, 12, 100.0
    d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, N=n_int, xi=0.4)
    f = d.fir(fs, rule="product")
    T = n_int / fs
    ref = []
    for k in range(n_int + 1):
        def hat(tau: mp.mpf, k: int = k) -> mp.mpf:
            return max(mp.mpf(0), 1 - abs(tau * n_int - k))
        pieces = [max(0, k - 1) / n_int, k / n_int, min(n_int, k + 1) / n_int]
        pieces = sorted(set(pieces))
        val = mp.quad(lambda t: causal_kernel(n, kappa, mu, q, 0.4, t) * hat(t), pieces)
        ref.append(float((-T) ** (-n) * val))
    ref_arr = np.array(ref)
    assert np.all(np.isfinite(f.taps))
    assert np.allclose(f.taps, ref_arr, rtol=1e-10, atol=1e-10 * np.abs(ref_arr).max())


def test_product_rule_integrates_linear_signals_exactly() -> None:
    # the interpolant of a linear signal is the signal: the product rule is then the
    # continuous estimate, exact for n = 1 whatever the (singular) weight
    d = CausalJacobi(order=1, kappa=-0.6, mu=-0.4, q=0, N=7, xi=0.5)
    f = d.fir(10.0, rule="product")
    x = 3.0 - 2.0 * np.arange(8) / 10.0
    assert f.apply(x)[-1] == pytest.approx(-2.0, rel=1e-12)


def test_trapezoidal_bias_of_the_source_and_its_removal_by_exact_taps() -> None:
    """SPEC §4: at 100 Hz, κ = μ = 2, q = 2, n = 2, N = 28 trapezoidal taps do not sum to 0."""
    d = CentralJacobi(order=2, kappa=2.0, mu=2.0, q=2, N=28)
    trap, exact = d.fir(100.0, "trapezoidal"), d.fir(100.0, "exact")

    def normalized(f, f_hz: float) -> float:  # type: ignore[no-untyped-def]
        return float(abs(f.response(f_hz)) / (2 * np.pi * f_hz) ** 2)

    assert 40.0 < normalized(trap, 0.01) < 70.0  # "about 54" near 0 Hz
    assert normalized(trap, 0.001) > 50 * normalized(trap, 0.01)  # diverges: sum(h) != 0
    for f_hz in (0.001, 0.01, 0.1):
        assert normalized(exact, f_hz) == pytest.approx(1.0, rel=1e-6)
    assert trap.exactness_degree == -1 and exact.exactness_degree == 5


@settings(max_examples=30)
@given(order=st.integers(0, 3), q=st.integers(0, 4), n_int=st.integers(12, 400),
       k=st.floats(0.0, 10.0), m=st.floats(0.0, 10.0))
def test_reported_exactness_degree_is_what_the_taps_do(order: int, q: int, n_int: int,
                                                       k: float, m: float) -> None:
    d = CausalJacobi(order=order, kappa=k, mu=m, q=q, N=n_int)
    assume(n_int >= d.exactness_degree + 1)
    for rule in ("trapezoidal", "product", "exact"):
        f = d.fir(1.0, rule=rule)
        deg = f.exactness_degree
        assert deg is not None and deg <= d.exactness_degree + 1
        assert deg == exactness_degree(f.taps, 1.0, order, f.lag_samples,
                                       max_degree=d.exactness_degree + 1)
        if deg >= 0:
            assert np.max(moment_defects(f.taps, 1.0, order, f.lag_samples, deg)) <= 1e-9




@pytest.mark.parametrize(("n", "kappa", "mu", "q"), [(1, 2.0, 2.0, 1), (2, 3.0, 1.0, 0)])
@pytest.mark.parametrize("rule", ["trapezoidal", "midpoint"])
def test_taps_agree_with_algdiff(n: int, kappa: float, mu: float, q: int, rule: str) -> None:
    AlgDiff = pytest.importorskip("AlgDiff.algebraicDifferentiator",
                                  reason="AlgDiff is a benchmark/test-only extra")
    n_int, fs = 50, 1000.0
    d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, N=n_int)
    # AlgDiff's mapping: alpha = kappa + n, beta = mu + n, N = q, corr=False; its optimal
    # theta corresponds to our optimal xi (theta = 1 - 2 xi).
    with np.errstate(all="ignore"):
        diff = AlgDiff.AlgebraicDifferentiator(ts=1 / fs, alpha=kappa + n, beta=mu + n, N=q,
                                               T=n_int / fs, display=False, corr=False)
        method = "mid-point" if rule == "midpoint" else "trapezoidal"
        ref = np.asarray(diff.discretize(n, method=method)[n][method], dtype=float)
    ours = d.fir(fs, rule=rule).taps
    assert ref.shape == ours.shape
    assert np.allclose(ours, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


@pytest.mark.parametrize(("cls", "params"), [
    (CausalJacobi, {"order": 1, "kappa": 3.0, "mu": 0.5, "q": 1}),
    (CentralJacobi, {"order": 1, "kappa": 3.0, "mu": 0.5, "q": 2}),
    (CausalJacobi, {"order": 2, "kappa": 0.5, "mu": 4.0, "q": 2, "xi": 0.0}),
], ids=["causal-k3-m0.5", "central-k3-m0.5", "causal-k0.5-m4-xi0"])
def test_exact_rule_converges_to_the_continuous_kernel_for_asymmetric_weights(
        cls: type, params: dict[str, float]) -> None:
    # The exact rule is exact for any positive weight, so exactness cannot tell kappa from
    # mu. Tied to the kernel instead: its taps approach the trapezoidal and product taps of
    # the continuous kernel as 1/N, and its response approaches the continuous response.
    # Building the fit weights with kappa and mu swapped leaves differences of order 1.
    from jacobidiff.continuous import continuous_complex

    def rel(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.linalg.norm(a - b) / np.linalg.norm(b))

    diffs: dict[str, list[float]] = {"trapezoidal": [], "product": [], "response": []}
    for n_int in (200, 2000):
        d = cls(**params, N=n_int)
        exact = d.fir(1000.0, "exact")
        for rule in ("trapezoidal", "product"):
            diffs[rule].append(rel(exact.taps, d.fir(1000.0, rule).taps))
        f = np.linspace(0.1, 3.0, 30) * 1000.0 / n_int  # the pass band and the transition
        diffs["response"].append(rel(exact.response(f), continuous_complex(d, f, fs=1000.0)))
    for rule in ("trapezoidal", "product"):
        small, large = diffs[rule]
        assert small < 0.1
        assert 8.0 < small / large < 12.5, f"{rule}: {small:.3e} -> {large:.3e} is not 1/N"
    assert diffs["response"][0] < 0.02
    assert diffs["response"][1] < diffs["response"][0] / 10


def _mp_monomial_defects(taps: np.ndarray, fs: float, order: int, lag: float,
                         degree: int) -> list[float]:
    """``|sum_k h_k s_k^m - n! [m == n]| / (sum_k |h_k s_k^m| + n! [m == n])`` in 50 digits.

    ``s_k = (lag - k) Ts`` is the time of sample ``k`` relative to the estimated instant: the
    moment conditions written with plain monomials, independent of the Legendre code.
    """
    with mp.workdps(50):
        h = [mp.mpf(float(v)) for v in taps]
        s = [(mp.mpf(lag) - k) / mp.mpf(fs) for k in range(len(h))]
        out = []
        for m in range(degree + 1):
            target = mp.factorial(order) if m == order else mp.mpf(0)
            terms = [hk * sk ** m for hk, sk in zip(h, s, strict=True)]
            total = mp.fsum(terms)
            scale = mp.fsum(abs(t) for t in terms) + abs(target)
            out.append(float(abs(total - target) / scale))
        return out


@settings(max_examples=15, deadline=None)
@given(order=st.integers(0, 3), kappa=st.floats(-0.5, 8.0), mu=st.floats(-0.5, 8.0),
       q=st.integers(0, 5), central=st.booleans(), extra=st.integers(0, 60))
def test_exact_rule_exactness_degree_checked_in_extended_precision(
        order: int, kappa: float, mu: float, q: int, central: bool, extra: int) -> None:
    if central:
        d: CausalJacobi | CentralJacobi = CentralJacobi(
            order=order, kappa=kappa, mu=mu, q=q, N=2 * ((order + q + 3) // 2 + extra))
    else:
        d = CausalJacobi(order=order, kappa=kappa, mu=mu, q=q, N=order + q + 2 + extra)
    f = d.fir(100.0, rule="exact")
    declared = f.exactness_degree
    assert declared is not None and declared == d.exactness_degree
    defects = _mp_monomial_defects(f.taps, f.fs, f.order, f.lag_samples, declared)
    assert max(defects) <= 1e-9, defects
