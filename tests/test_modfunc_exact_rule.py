"""modfunc's rule="exact": moment-corrected window quadrature."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

from modfunc import FMF, HMF, JMF, SMF, Bank, NormalizedJMF
from modfunc.base import EXACT_DEGREE

FAMILIES = [SMF(10, 0.1), JMF(10, 12, 0.1), NormalizedJMF(15, 1, 0.1), NormalizedJMF(10, 2, 0.1),
            HMF(2, 10, 0.1), FMF(3, 10, 0.2, 0.1)]


def _quad(fn, k: int, x) -> complex:  # type: ignore[no-untyped-def]
    """QUADPACK value of ∫_0^T g^(k)(t) x(t) dt, real and imaginary parts separately."""
    grid = np.linspace(0.0, fn.T, 2001)
    size = float(np.max(np.abs(fn.derivative(k, grid) * x(grid)))) * fn.T

    def part(take):  # type: ignore[no-untyped-def]
        return integrate.quad(lambda t: float(take(fn.derivative(k, np.array([t]))[0] * x(t))),
                              0.0, fn.T, epsabs=1e-13 * size, epsrel=1e-12, limit=400)[0]
    return part(np.real) + (1j * part(np.imag) if fn.is_complex else 0.0)


@pytest.mark.parametrize("fn", FAMILIES, ids=lambda f: type(f).__name__)
@pytest.mark.parametrize("k", [0, 1, 2])
def test_exact_weights_integrate_polynomials_exactly(fn, k: int) -> None:  # type: ignore[no-untyped-def]
    fs = 100.0  # 11 samples per window: where the trapezoidal sums are inaccurate
    w = fn.samples(k, fs, "exact")
    t = np.arange(w.size) / fs
    rng = np.random.default_rng(k)
    for degree in (0, 3, EXACT_DEGREE):
        p = np.polynomial.Polynomial(rng.standard_normal(degree + 1), domain=[0, fn.T])
        ref = _quad(fn, k, p)
        scale = float(np.abs(w) @ np.abs(p(t)))
        assert abs(w @ p(t) - ref) <= 1e-10 * scale


@pytest.mark.parametrize("fn", FAMILIES[:4], ids=lambda f: type(f).__name__)
def test_exact_rule_beats_trapezoidal_on_smooth_signals(fn) -> None:  # type: ignore[no-untyped-def]
    x = lambda t: np.sin(7.0 * t) + np.exp(-3.0 * t)  # noqa: E731
    ref = _quad(fn, 1, x)
    t = np.arange(11) / 100.0
    err_trap = abs(fn.samples(1, 100.0, "trapezoidal") @ x(t) - ref)
    err_exact = abs(fn.samples(1, 100.0, "exact") @ x(t) - ref)
    assert err_exact < 1e-3 * err_trap


def test_bank_exact_rule_sliding_and_intervals_agree() -> None:
    bank = Bank([SMF(10, 0.1), NormalizedJMF(12, 1, 0.1)])
    fs = 100.0
    x = np.sin(np.arange(300) / fs * 3.0)
    sliding = bank.integrals(x, fs, 1, rule="exact")
    starts = np.array([0, 17, 150])
    iv = np.column_stack([starts, starts + 10]) / fs
    by_interval = bank.integrals(x, fs, 1, intervals=iv, rule="exact")
    assert np.allclose(by_interval, sliding[starts], rtol=1e-12, atol=1e-14)
    # intervals of another length rescale the functions, still exactly corrected
    iv2 = np.array([[0.0, 0.2], [0.5, 0.7]])
    got = bank.integrals(x, fs, 1, intervals=iv2, rule="exact")
    for j, fn in enumerate(bank._functions):
        w = fn.with_window(0.2).samples(1, fs, "exact")
        for r, (a, _b) in enumerate(iv2):
            i0 = round(a * fs)
            assert got[r, j] == pytest.approx(w @ x[i0:i0 + 21], rel=1e-12, abs=1e-14)


def test_bank_exact_rule_equals_direct_quadrature_of_the_continuous_functions() -> None:
    # independent of the package's closed forms and moment correction: g^(k) by sympy,
    # integrated against a polynomial signal by adaptive quadrature (scipy.integrate.quad)
    import sympy as sp
    from scipy.integrate import quad

    fs, T = 100.0, 0.1
    t = sp.symbols("t", real=True)
    u = t / T
    shapes = [sp.sin(sp.pi * u) ** 10, (-1) ** 13 * u ** 12 * (1 - u) ** 13]
    bank = Bank([SMF(10, T), NormalizedJMF(12, 1, T)])
    coef = np.array([0.3, -1.2, 0.8, 2.0, -0.5, 0.25])  # degree 5 <= EXACT_DEGREE

    def x(tt: float) -> float:
        return float(np.polynomial.polynomial.polyval(tt, coef))

    samples = np.polynomial.polynomial.polyval(np.arange(300) / fs, coef)
    for k in (0, 1, 2):
        derivs = [sp.lambdify(t, sp.diff(g, t, k), "math") for g in shapes]
        sliding = bank.integrals(samples, fs, k, rule="exact")
        intervals = np.array([[0.0, 0.1], [0.17, 0.27], [0.5, 0.7], [1.0, 1.3]])
        by_interval = bank.integrals(samples, fs, k, intervals=intervals, rule="exact")
        for j, dg in enumerate(derivs):
            for start in (0, 17, 150):
                ta = start / fs
                want = quad(lambda tt, dg=dg, ta=ta: dg(tt - ta) * x(tt), ta, ta + T,
                            epsabs=1e-13, epsrel=1e-10, limit=200)[0]
                assert sliding[start, j] == pytest.approx(want, rel=1e-9, abs=1e-12)
            for r, (ta, tb) in enumerate(intervals):
                width = tb - ta
                # the bank rescales each function to the interval: g_width(t) = phi(t/width)
                scaled = sp.lambdify(t, sp.diff(shapes[j].subs(t, t * T / width), t, k), "math")
                want = quad(lambda tt, g=scaled, ta=ta: g(tt - ta) * x(tt), ta, tb,
                            epsabs=1e-13, epsrel=1e-10, limit=200)[0]
                assert by_interval[r, j] == pytest.approx(want, rel=1e-9, abs=1e-12)
