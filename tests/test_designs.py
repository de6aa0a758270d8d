"""Continuous Jacobi kernels: values, exactness, central = shifted causal, delays, validation."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import causal_kernel, central_closed_form
from scipy import special

from jacobidiff import CausalJacobi, CentralJacobi, optimal_xi

exps = st.floats(min_value=-0.9, max_value=8.0, allow_nan=False)


def _estimate(kernel, n: int, T: float, poly: np.polynomial.Polynomial, t0: float) -> mp.mpf:
    """(-T)^-n ∫_0^1 Q(tau) x(t0 - T tau) dtau by mpmath quadrature."""
    coeffs = [mp.mpf(float(c)) for c in poly.coef]

    def x(t: mp.mpf) -> mp.mpf:
        return mp.fsum(c * t ** k for k, c in enumerate(coeffs))

    val = mp.quad(lambda tau: kernel(tau) * x(t0 - T * tau), [0, 0.25, 0.5, 0.75, 1])
    return (-T) ** (-n) * val


@settings(max_examples=25)
@given(n=st.integers(0, 3), kappa=exps, mu=exps, q=st.integers(0, 4),
       xi=st.floats(0.0, 1.0), tau=st.floats(0.01, 0.99))
def test_kernel_values_match_mpmath(n: int, kappa: float, mu: float, q: int, xi: float,
                                    tau: float) -> None:
    d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, T=1.0, xi=xi)
    ref = causal_kernel(n, kappa, mu, q, xi, tau)
    scale = max(abs(float(causal_kernel(n, kappa, mu, q, xi, t))) for t in (0.25, 0.5, 0.75))
    assert abs(d.kernel(tau) - float(ref)) <= 1e-11 * max(scale, abs(float(ref)))


def _quad_estimate(d: CausalJacobi, T: float, poly: np.polynomial.Polynomial,
                   t0: float) -> tuple[float, float]:
    """(-T)^-n ∫_0^1 Q(tau) x(t0 - T tau) dtau by Gauss–Jacobi quadrature (scipy's nodes).

    Q = w * p_kernel with w = (1-tau)^mu tau^kappa, so a 40-node Gauss–Jacobi rule is exact
    for these polynomial integrands. Returns the estimate and the sum of |terms| (its
    rounding scale).
    """
    x, w = special.roots_jacobi(40, d.mu, d.kappa)
    tau = (x + 1) / 2
    spec = d.kernel_spec
    p_kernel = np.exp(spec.log_scale) @ spec.poly_terms(tau)
    terms = w * p_kernel * poly(t0 - T * tau) / 2 ** (d.mu + d.kappa + 1)
    factor = (-T) ** (-d.order)
    return float(factor * terms.sum()), float(abs(factor) * np.abs(terms).sum())


@pytest.mark.parametrize(("n", "kappa", "mu", "q"), [(0, 0.94, 0.0, 1), (1, 2.0, 2.0, 2),
                                                     (2, 1.5, 3.0, 1), (2, 2.0, 2.0, 2),
                                                     (3, 0.5, 4.0, 3), (1, -0.5, 0.5, 2),
                                                     (4, 12.0, 12.0, 6)])
@pytest.mark.parametrize("optimal", [False, True])
def test_continuous_exactness_by_quadrature(n: int, kappa: float, mu: float, q: int,
                                            optimal: bool) -> None:
    rng = np.random.default_rng(n * 100 + q)
    T, t0 = 0.7, 1.3
    d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, T=T, xi="optimal" if optimal else 0.3)
    xi = d.xi_value
    degree = n + q + (1 if optimal else 0)
    assert d.exactness_degree == degree
    for deg in range(degree + 1):
        p = np.polynomial.Polynomial(rng.standard_normal(deg + 1))
        est, scale = _quad_estimate(d, T, p, t0)
        true = p.deriv(n)(t0 - T * xi) if deg >= n else 0.0
        assert abs(est - true) <= 1e-12 * max(scale, abs(true)), (deg, est - true, scale)
    # one degree more is not reproduced (so the test can fail): ((t - t*)/T)^(d+1) has a
    # zero n-th derivative at t* but a non-zero estimate
    p = np.polynomial.Polynomial.fromroots([t0 - T * xi] * (degree + 1)) / T ** (degree + 1)
    est, scale = _quad_estimate(d, T, p, t0)
    assert abs(est) > 1e-6 * scale


def test_one_exactness_case_at_high_precision() -> None:
    """The same fact with the independent 40-digit kernel and mpmath quadrature."""
    n, kappa, mu, q = 2, 1.5, 3.0, 1
    xi = optimal_xi(n, kappa, mu, q)
    kern = lambda tau: causal_kernel(n, kappa, mu, q, xi, tau)  # noqa: E731
    p = np.polynomial.Polynomial([0.3, -1.2, 0.7, 2.0, -0.4])  # degree n + q + 1
    est = _estimate(kern, n, 0.7, p, 1.3)
    assert float(est) == pytest.approx(p.deriv(n)(1.3 - 0.7 * xi), abs=1e-25)


@pytest.mark.parametrize(("n", "kappa", "mu", "q"), [(1, 3.0, 1.5, 2), (2, 0.5, 2.0, 1),
                                                     (0, 4.0, 0.0, 3), (2, 2.0, 2.0, 2)])
def test_central_kernel_equals_corrected_closed_form(n: int, kappa: float, mu: float,
                                                     q: int) -> None:
    # D x(t0) = h^-n ∫ O(s) x(t0 + h s) ds with s = 1 - 2 tau, so O(s) = (-2)^-n Q(tau) / 2.
    c = CentralJacobi(order=n, kappa=kappa, mu=mu, q=q, T=1.0)
    for s in np.linspace(-0.95, 0.95, 9):
        ref = float(central_closed_form(n, kappa, mu, q, s))
        got = c.kernel((1 - s) / 2) * (-2.0) ** (-n) / 2
        assert got == pytest.approx(ref, rel=1e-11, abs=1e-11 * abs(ref) + 1e-13)


@pytest.mark.parametrize(("kappa", "mu"), [(3.0, 1.0), (0.5, 2.5), (2.0, 2.0)])
def test_central_is_the_projection_and_exact(kappa: float, mu: float) -> None:
    """Central estimate at t0 from [t0-h, t0+h] is exact for degree n+q (κ ≠ μ included)."""
    n, q, T = 1, 2, 0.4
    c = CentralJacobi(order=n, kappa=kappa, mu=mu, q=q, T=T)
    rng = np.random.default_rng(7)
    kern = lambda tau: causal_kernel(n, kappa, mu, q, 0.5, tau)  # noqa: E731
    for deg in range(n + q + 1):
        p = np.polynomial.Polynomial(rng.standard_normal(deg + 1))
        t0 = 0.9
        est = _estimate(kern, n, T, p, t0 + T / 2)  # causal with xi=1/2, window shifted by h
        assert float(est) == pytest.approx(p.deriv(n)(t0) if deg >= n else 0.0, abs=1e-12)
    # cubic not reproduced when κ != μ (unlike κ = μ with even q, which gains a degree)
    p = np.polynomial.Polynomial([0.0, 0.0, 0.0, 0.0, 1.0])
    est = float(_estimate(kern, n, T, p, 0.9 + T / 2))
    if kappa == mu:
        assert c.exactness_degree == n + q + 1
        assert est == pytest.approx(p.deriv(n)(0.9), abs=1e-12)
    else:
        assert c.exactness_degree == n + q
        assert abs(est - p.deriv(n)(0.9)) > 1e-6


def test_source_delays_follow_the_errata() -> None:
    # §3.2.2: "q=2", T = 0.054 s, n = 2, κ = μ = 2 -> 0.0189 s is the optimal delay for q = 1
    d = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054)
    assert d.delay() == pytest.approx(0.0189, abs=5e-5)
    assert CausalJacobi(order=2, kappa=2.0, mu=2.0, q=2, T=0.054).delay() == pytest.approx(
        0.0140, abs=5e-5)
    # §3.4.2: κ = 0.94, μ = 0, orders 0/1/2 with T = 0.1/0.5/0.9 s
    # (the middle one is 0.1822 s; the source prints 0.183 s)
    for n, T, ref in [(0, 0.1, 0.035), (1, 0.5, 0.183), (2, 0.9, 0.339)]:
        got = CausalJacobi(order=n, kappa=0.94, mu=0.0, q=1, T=T).delay()
        assert got == pytest.approx(ref, abs=1e-3)
    # and as realized filters
    f = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0)
    assert f.delay == pytest.approx(0.018859, abs=1e-6)


def test_validation_messages_name_parameter_value_and_range() -> None:
    with pytest.raises(ValueError, match=r"kappa must be in \[-0.999999, 1000\], got -1.0"):
        CausalJacobi(order=1, kappa=-1.0, mu=0.0, q=1, T=0.1)
    with pytest.raises(ValueError, match=r"order must be an integer in \[0, 20\], got -1"):
        CausalJacobi(order=-1, kappa=1.0, mu=1.0, q=1, T=0.1)
    with pytest.raises(TypeError, match="q must be an integer"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1.5, T=0.1)
    with pytest.raises(ValueError, match=r"xi must be in \[0, 1\]"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, T=0.1, xi=1.5)
    with pytest.raises(ValueError, match="xi must be one of 'optimal'"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, T=0.1, xi="best")
    with pytest.raises(ValueError, match="exactly one of T"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1)
    with pytest.raises(ValueError, match="exactly one of T"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, T=0.1, N=100)
    with pytest.raises(ValueError, match=r"T=0.0545 s is not a whole number of sampling periods"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, T=0.0545).fir(1000.0)
    with pytest.raises(ValueError, match=r"window too short for exactness degree 4.*need N >= 4"):
        CausalJacobi(order=2, kappa=1.0, mu=1.0, q=1, N=3).fir(1000.0, rule="exact")
    with pytest.raises(ValueError, match=r"rule must be one of"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=30).fir(1000.0, rule="gauss")
    with pytest.raises(ValueError, match="singular"):
        CausalJacobi(order=1, kappa=-0.5, mu=1.0, q=1, N=30).fir(1000.0, rule="trapezoidal")
    with pytest.raises(ValueError, match="even N"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=31).fir(1000.0, rule="simpson")
    with pytest.raises(ValueError, match="even number of sampling intervals"):
        CentralJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=31).fir(1000.0)
    with pytest.raises(ValueError, match=r"fs must be in \(0, inf\)"):
        CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=30).fir(0.0)


def test_window_given_as_samples_or_seconds_is_the_same_filter() -> None:
    a = CausalJacobi(order=1, kappa=2.0, mu=1.0, q=2, T=0.05).fir(1000.0, rule="exact")
    b = CausalJacobi(order=1, kappa=2.0, mu=1.0, q=2, N=50).fir(1000.0, rule="exact")
    assert np.array_equal(a.taps, b.taps) and a.delay == b.delay


@settings(max_examples=20)
@given(n=st.integers(0, 4), k=st.floats(0.0, 200.0), m=st.floats(0.0, 200.0),
       q=st.integers(0, 10))
def test_large_parameters_stay_finite(n: int, k: float, m: float, q: int) -> None:
    d = CausalJacobi(order=n, kappa=k, mu=m, q=q, N=2000)
    assert np.all(np.isfinite(d.kernel(np.linspace(0, 1, 101))))
    f = d.fir(1.0, rule="exact")
    assert np.all(np.isfinite(f.taps)) and f.exactness_degree == n + q + 1
