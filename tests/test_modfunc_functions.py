"""Modulating functions: analytic derivatives, modulating order, moments, validation.

Oracles are independent of the package: each family's defining formula (as printed in
the source / SPEC §9) written with mpmath at 40 digits and differentiated numerically
by ``mpmath.diff``; integrals by ``mpmath.quad``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modfunc import FMF, HMF, JMF, SMF, ModulatingFunction, NormalizedJMF

mp.mp.dps = 40
MpFun = Callable[[mp.mpf], mp.mpc]


def definition(g: ModulatingFunction) -> MpFun:
    """The function as defined in the source, at high precision (no shared code)."""
    T = mp.mpf(g.T)
    if isinstance(g, SMF):
        return lambda t: mp.sin(mp.pi * t / T) ** g.l
    if isinstance(g, JMF):
        return lambda t: t ** g.l1 * (T - t) ** g.l2
    if isinstance(g, NormalizedJMF):
        # (2.9) with v - t + T = s and v - t = s - T
        return lambda t: (t / T) ** g.l * ((t - T) / T) ** (g.l + g.k)
    if isinstance(g, FMF):
        return lambda t: (mp.exp(-1j * mp.mpf(g.alpha) * g.l)
                          * (mp.exp(-2j * mp.pi * t / T) - 1) ** g.K)
    if isinstance(g, HMF):
        w0 = 2 * mp.pi / T

        def hmf(t: mp.mpf) -> mp.mpf:
            return mp.fsum((-1) ** j * mp.binomial(g.n, j)
                           * (mp.cos((g.n + g.l - j) * w0 * t) + mp.sin((g.n + g.l - j) * w0 * t))
                           for j in range(g.n + 1))
        return hmf
    raise AssertionError(type(g))


def scale(g: ModulatingFunction, k: int) -> float:
    """max |g^(k)| on a fine grid: the size against which rounding is judged."""
    values = np.abs(g.derivative(k, np.linspace(0, g.T, 2001)[1:-1]))
    return float(np.max(values[np.isfinite(values)]))


windows = st.sampled_from([0.05, 0.1, 0.37, 2.0])
functions = st.one_of(
    st.builds(SMF, l=st.floats(0.0, 14.0), T=windows),
    st.builds(SMF, l=st.integers(0, 14), T=windows),
    st.builds(JMF, l1=st.floats(0.0, 12.0), l2=st.floats(0.0, 12.0), T=windows),
    st.builds(JMF, l1=st.integers(0, 12), l2=st.integers(0, 12), T=windows),
    st.builds(NormalizedJMF, l=st.integers(0, 20), k=st.integers(0, 3), T=windows),
    st.builds(FMF, K=st.integers(0, 8), l=st.floats(-20, 20), alpha=st.floats(-3, 3), T=windows),
    st.builds(HMF, n=st.integers(0, 8), l=st.integers(-10, 10), T=windows),
)


@given(g=functions, k=st.integers(0, 5), u=st.floats(0.02, 0.98))
def test_derivatives_match_mpmath_differentiation(g: ModulatingFunction, k: int, u: float) -> None:
    t = u * g.T
    ours = complex(g.derivative(k, t))
    ref = complex(mp.diff(definition(g), mp.mpf(t), k))
    # 1e-9 relative; near a zero of g^(k) the rounding of t itself (and of the closed
    # form's terms) is judged against the function's size on the window.
    assert abs(ours - ref) <= 1e-9 * abs(ref) + 1e-12 * scale(g, k) + 1e-40


@pytest.mark.slow
@settings(max_examples=1000)
@given(g=functions, k=st.integers(0, 12), u=st.floats(0.02, 0.98))
def test_high_order_derivatives_match_mpmath(g: ModulatingFunction, k: int, u: float) -> None:
    """Long study: derivative orders up to 12 (the closed forms' coefficients grow fast)."""
    t = u * g.T
    with mp.workdps(50):
        ref = complex(mp.diff(definition(g), mp.mpf(t), k))
    ours = complex(g.derivative(k, t))
    assert abs(ours - ref) <= 1e-9 * abs(ref) + 1e-12 * scale(g, k) + 1e-40


@pytest.mark.parametrize("g", [SMF(10, 0.1), SMF(3.7, 0.2), JMF(10, 10, 0.1), JMF(2.5, 6, 1.0),
                               NormalizedJMF(12, 2, 0.1), FMF(3, 10, 0.4, 0.1),
                               HMF(3, 10, 0.1), HMF(2, -1, 0.1)])
def test_derivatives_near_the_ends_match_mpmath(g: ModulatingFunction) -> None:
    """Close to the ends the closed forms stay accurate (the zeros sit in explicit factors)."""
    for u in (1e-3, 1e-2, 0.99, 0.999):
        for k in range(min(g.order, 4) + 1):
            t = u * g.T
            ref = complex(mp.diff(definition(g), mp.mpf(t), k))
            ours = complex(g.derivative(k, t))
            assert abs(ours - ref) <= 1e-9 * abs(ref) + 1e-13 * scale(g, k), (u, k)


@pytest.mark.parametrize("g", [FMF(4, 2.5, 0.7, 0.3), HMF(4, 3, 0.3), HMF(3, -2, 0.3)])
def test_trigonometric_families_equal_their_printed_sums_to_high_order(
        g: ModulatingFunction) -> None:
    """Derivatives up to order 9 against the termwise-differentiated printed sums."""
    t = np.linspace(0, g.T, 37)
    w0 = 2 * np.pi / g.T
    for k in range(10):
        if isinstance(g, FMF):
            ref = sum(math.comb(g.K, j) * (-1) ** (g.K - j) * (-1j * j * w0) ** k
                      * np.exp(-1j * j * w0 * t) for j in range(g.K + 1))
            ref = ref * np.exp(-1j * g.alpha * g.l)
        else:
            assert isinstance(g, HMF)
            ref = 0
            for j in range(g.n + 1):
                m = (g.n + g.l - j) * w0
                # d^k cas(m t) = m^k [cos(m t + k pi/2) + sin(m t + k pi/2)]
                ref = ref + (-1) ** j * math.comb(g.n, j) * m ** k * (
                    np.cos(m * t + k * np.pi / 2) + np.sin(m * t + k * np.pi / 2))
        np.testing.assert_allclose(g.derivative(k, t), ref, rtol=0,
                                   atol=1e-11 * np.max(np.abs(ref)))


# --- modulating order -------------------------------------------------------------------
ORDER_CASES = [
    (SMF(10, 0.1), 10), (SMF(1, 0.1), 1), (SMF(2.5, 0.1), 2), (SMF(0.4, 0.1), 0),
    (JMF(10, 10, 0.1), 10), (JMF(3, 7.5, 0.5), 3), (JMF(6.2, 4.9, 0.5), 4),
    (NormalizedJMF(10, 2, 0.1), 10), (NormalizedJMF(15, 0, 1.0), 15),
    (FMF(2, 10, 0.0, 0.1), 2), (FMF(5, 1.5, 2.0, 0.2), 5),
    (HMF(2, 10, 0.1), 2), (HMF(4, -3, 0.2), 4),
]


@pytest.mark.parametrize(("g", "K"), ORDER_CASES)
def test_modulating_order_rule(g: ModulatingFunction, K: int) -> None:
    assert g.order == K
    ends = np.array([0.0, g.T])
    for i in range(K):  # g^(i)(0) = g^(i)(T) = 0 for i < K, to 1e-12 relative
        assert np.all(np.abs(g.derivative(i, ends)) <= 1e-12 * scale(g, i)), i


@pytest.mark.parametrize(("g", "K"), ORDER_CASES)
def test_modulating_order_is_tight(g: ModulatingFunction, K: int) -> None:
    """K + 1 fails: either g^(K) does not vanish at an end, or g^(K+1) is unbounded there."""
    ends = np.array([0.0, g.T])
    at_ends = np.abs(g.derivative(K, ends))
    if np.all(np.isfinite(at_ends)) and np.max(at_ends) > 1e-6 * scale(g, K):
        return  # g^(K)(end) != 0
    # non-integer exponent: g^(K+1) ~ t^(l - K - 1) blows up near one end (or both)
    near = np.abs(g.derivative(K + 1, np.array([1e-9, 1e-6, 1 - 1e-6, 1 - 1e-9]) * g.T))
    assert near[0] > 1.5 * near[1] or near[3] > 1.5 * near[2]
    assert np.isinf(g.derivative(K + 1, ends)).any()


def test_smf_integer_power_boundary_derivative_value() -> None:
    g = SMF(4, 0.2)
    # sin(pi t/T)^4 ~ (pi t/T)^4 near 0: g''''(0) = 4! (pi/T)^4, and the same at T
    np.testing.assert_allclose(g.derivative(4, [0.0, 0.2]), 24 * (np.pi / 0.2) ** 4, rtol=1e-12)


def test_non_integer_exponent_gives_unbounded_derivative_at_the_end() -> None:
    assert np.isinf(SMF(2.5, 0.1).derivative(3, 0.0))
    assert np.isinf(JMF(2.5, 4, 0.1).derivative(3, 0.0))
    assert np.isfinite(JMF(2.5, 4, 0.1).derivative(3, 0.1))


# --- moments and symmetry ---------------------------------------------------------------
@pytest.mark.parametrize("g", [SMF(10, 0.1), SMF(2.5, 0.3), JMF(10, 12, 0.1), JMF(2.5, 0.5, 2.0),
                               NormalizedJMF(10, 1, 0.1), FMF(2, 10, 0.3, 0.1),
                               FMF(3, 1, 0.0, 0.5), HMF(2, 10, 0.1), HMF(2, -1, 0.1),
                               HMF(3, 0, 0.4)])
def test_integral_and_centroid_against_quadrature(g: ModulatingFunction) -> None:
    f = definition(g)
    mass = complex(mp.quad(f, [0, g.T]))
    first = complex(mp.quad(lambda t: t * f(t), [0, g.T]))
    size = complex(mp.quad(lambda t: abs(f(t)), [0, g.T])).real
    assert abs(complex(g.integral()) - mass) <= 1e-12 * size
    expected = (first / mass).real if abs(mass) > 1e-12 * size else g.T / 2
    assert g.centroid == pytest.approx(expected, rel=1e-10, abs=1e-14)


def test_symmetric_families_are_symmetric() -> None:
    t = np.linspace(0, 0.1, 101)
    for g in (SMF(7.3, 0.1), JMF(4.5, 4.5, 0.1)):
        for k in range(4):
            np.testing.assert_allclose(g.derivative(k, t), (-1) ** k * g.derivative(k, t[::-1]),
                                       rtol=1e-12, atol=1e-12 * scale(g, k))


@pytest.mark.parametrize("g", [SMF(10, 0.1), JMF(3, 4, 0.1), NormalizedJMF(10, 2, 0.1),
                               FMF(2, 1, 0.5, 0.1), HMF(2, 3, 0.1)])
def test_with_window_keeps_the_shape(g: ModulatingFunction) -> None:
    """g_T(t) = T^p phi(t/T): derivatives scale as T^(p - k)."""
    h = g.with_window(0.25)
    assert type(h) is type(g) and h.T == 0.25 and h.order == g.order
    p = g.l1 + g.l2 if isinstance(g, JMF) else 0.0
    u = np.linspace(0, 1, 11)
    for k in range(3):
        np.testing.assert_allclose(h.derivative(k, 0.25 * u),
                                   (0.25 / g.T) ** (p - k) * g.derivative(k, g.T * u),
                                   rtol=1e-12, atol=1e-14 * scale(h, k))


def test_normalized_jmf_is_the_source_formula_and_a_scaled_jmf() -> None:
    g = NormalizedJMF(10, 1, 0.1)
    ref = JMF(10, 11, 0.1)
    t = np.linspace(0, 0.1, 21)
    np.testing.assert_allclose(g.derivative(2, t), -ref.derivative(2, t) / 0.1 ** 21, rtol=1e-12,
                               atol=1e-12 * scale(g, 2))
    assert g.sign == -1.0 and NormalizedJMF(10, 2, 0.1).sign == 1.0


def test_fmf_is_complex_and_others_real() -> None:
    t = np.linspace(0, 0.1, 5)
    assert np.iscomplexobj(FMF(2, 10, 0.1, 0.1)(t))
    for g in (SMF(3, 0.1), JMF(2, 2, 0.1), NormalizedJMF(3, 1, 0.1), HMF(2, 1, 0.1)):
        assert g(t).dtype == np.float64


# --- validation -----------------------------------------------------------------------
@pytest.mark.parametrize(("make", "exc", "words"), [
    (lambda: SMF(-1, 0.1), ValueError, "l must be in"),
    (lambda: SMF(2, 0.0), ValueError, "T must be in"),
    (lambda: SMF("2", 0.1), TypeError, "l must be a real"),  # type: ignore[arg-type]
    (lambda: JMF(1, -0.5, 0.1), ValueError, "l2 must be in"),
    (lambda: JMF(1, 1, float("nan")), ValueError, "T must be finite"),
    (lambda: NormalizedJMF(2.5, 0, 0.1), TypeError, "l must be an integer"),  # type: ignore[arg-type]
    (lambda: NormalizedJMF(2, -1, 0.1), ValueError, "k must be an integer in"),
    (lambda: FMF(-1, 1, 0, 0.1), ValueError, "K must be an integer in"),
    (lambda: HMF(2, 1.5, 0.1), TypeError, "l must be an integer"),  # type: ignore[arg-type]
])
def test_invalid_parameters_are_rejected(make: Callable[[], object], exc: type[Exception],
                                         words: str) -> None:
    with pytest.raises(exc, match=words):
        make()


def test_invalid_evaluation_arguments() -> None:
    g = SMF(4, 0.1)
    with pytest.raises(ValueError, match=r"t must lie in the window \[0, T\]"):
        g.derivative(1, [0.0, 0.2])
    with pytest.raises(ValueError, match="k must be an integer in"):
        g.derivative(-1, 0.05)
    with pytest.raises(TypeError, match="k must be an integer"):
        g.derivative(1.5, 0.05)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="t must be finite"):
        g.derivative(0, [np.nan])
