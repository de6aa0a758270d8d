"""Order reduction: integral g x^(k) = (-1)^k integral g^(k) x, continuous and discrete.

Continuous integrals by a tanh-sinh rule written here (checked against mpmath); discrete
sums from :meth:`ModulatingFunction.samples`, with the observed convergence rate of the
trapezoidal (and Simpson) rule checked against the Euler–Maclaurin prediction stated in
``docs/modfunc.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import mpmath as mp
import numpy as np
import pytest
from numpy.typing import NDArray

from modfunc import FMF, HMF, JMF, SMF, ModulatingFunction, NormalizedJMF

Signal = Callable[[NDArray[np.float64], int], NDArray[Any]]


def sinusoid(t: NDArray[np.float64], k: int) -> NDArray[np.float64]:
    """k-th derivative of sin(7 t + 0.4) + 0.3 cos(23 t)."""
    return (7.0 ** k * np.sin(7.0 * t + 0.4 + k * np.pi / 2)
            + 0.3 * 23.0 ** k * np.cos(23.0 * t + k * np.pi / 2))


COEF = np.array([0.7, -1.3, 2.1, 0.4, -0.9, 0.25, 0.6])  # degree 6


def polynomial(t: NDArray[np.float64], k: int) -> NDArray[Any]:
    return np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(COEF, k)) \
        if k <= 6 else np.zeros_like(t)


def tanh_sinh(T: float, step: float = 1 / 64) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Nodes and weights of the double-exponential (tanh-sinh) rule on [0, T].

    Written here, independent of the package; it converges geometrically for integrands
    analytic inside the interval, also with algebraic singularities at the ends (the
    non-integer exponents). Nodes never touch the ends.
    """
    s = np.arange(-4.0, 4.0 + step / 2, step)
    u = 0.5 * np.pi * np.sinh(s)
    frac = 1.0 / (1.0 + np.exp(2.0 * np.abs(u)))  # distance to the nearer end, as a fraction
    t = np.where(s < 0, T * frac, T * (1.0 - frac))
    w = T / 2 * step * 0.5 * np.pi * np.cosh(s) / np.cosh(u) ** 2
    keep = (frac > 0) & (w > 0)
    return t[keep], w[keep]


def quad(f: Callable[[NDArray[np.float64]], NDArray[Any]],
         T: float) -> tuple[complex, float]:
    """(integral, integral of |f|) on [0, T] of a vectorized integrand."""
    t, w = tanh_sinh(T)
    values = f(t)
    return complex(np.sum(w * values)), float(np.sum(w * np.abs(values)))


def test_tanh_sinh_oracle_against_mpmath() -> None:
    f = SMF(3.5, 1.0)
    ref = float(mp.quad(lambda t: mp.sin(mp.pi * t) ** 3.5 * mp.cos(3 * t), [0, 1]))
    got, _ = quad(lambda t: f(t) * np.cos(3 * t), 1.0)
    assert abs(got - ref) <= 1e-15


CASES = [SMF(10, 0.1), SMF(3.5, 1.0), JMF(10, 10, 0.1), JMF(4, 6.5, 2.0),
         NormalizedJMF(10, 2, 0.1), FMF(3, 10, 0.5, 1.0), HMF(3, 10, 1.0), HMF(4, -2, 0.5)]


@pytest.mark.parametrize("g", CASES, ids=lambda g: g.label)
@pytest.mark.parametrize("x", [sinusoid, polynomial], ids=["sinusoid", "polynomial"])
def test_continuous_order_reduction(g: ModulatingFunction, x: Signal) -> None:
    for k in range(min(g.order, 4) + 1):
        def moved(t: NDArray[np.float64], k: int = k) -> NDArray[Any]:
            return g(t) * x(t, k)

        def reduced(t: NDArray[np.float64], k: int = k) -> NDArray[Any]:
            return g.derivative(k, t) * x(t, 0)

        lhs, size_l = quad(moved, g.T)
        rhs, size_r = quad(reduced, g.T)
        # relative to the larger integrand: the rounding floor of either integral
        assert abs(lhs - (-1) ** k * rhs) <= 1e-10 * max(size_l, size_r), k


def test_order_reduction_fails_beyond_the_modulating_order() -> None:
    """Control: with k = K + 1 the boundary term g^(K)(T) x(T) - ... does not vanish."""
    g = JMF(2, 2, 1.0)  # K = 2, g'' = 2 at both ends
    lhs, size = quad(lambda t: g(t) * sinusoid(t, 3), 1.0)
    rhs, _ = quad(lambda t: g.derivative(3, t) * sinusoid(t, 0), 1.0)
    assert abs(lhs + rhs) > 1e-3 * size
    with pytest.raises(ValueError, match="exceeds the modulating order K=2"):
        g.fir(3, fs=100.0)


def predicted_rate(g: ModulatingFunction, k: int, rule: str = "trapezoidal") -> float:
    """Euler–Maclaurin order of the rule for integral g^(k) x, x smooth (docs/modfunc.md).

    ``f = g^(k) x`` behaves like ``t^e`` at an end with ``e = l - k`` (``l`` the end
    exponent: l for SMF, l1/l2 for JMF, K or n for FMF/HMF). Its first ``r = ceil(e)``
    derivatives vanish there, which removes the h^2 .. h^(2j) terms up to the first odd
    derivative that does not vanish: order ``r + 1`` (r odd) or ``r + 2`` (r even). A
    non-integer ``e`` adds a term of order ``e + 1`` (generalized Euler–Maclaurin).
    Simpson's rule is Richardson's extrapolation of the trapezoid: it removes only the
    ``h^2`` term.
    """
    if isinstance(g, SMF):
        ends = [float(g.l)]
    elif isinstance(g, JMF):
        ends = [g.l1, g.l2]
    else:
        ends = [float(g.order)]
    rates: list[float] = []
    for lend in ends:
        e = lend - k
        r = math.ceil(e)
        smooth = r + 1 if r % 2 else r + 2
        # Simpson = (4 T_h - T_2h) / 3 cancels the h^2 term and keeps all others
        rates.append(max(smooth, 4) if rule == "simpson" else smooth)
        if e != r:
            rates.append(e + 1)
    return float(min(rates))


RATE_CASES = [(JMF(3, 4, 1.0), 0), (JMF(3, 4, 1.0), 1), (JMF(3, 4, 1.0), 2), (JMF(3, 3, 1.0), 3),
              (SMF(3, 1.0), 1), (SMF(4, 1.0), 2), (SMF(2.5, 1.0), 1), (JMF(2.5, 3.5, 1.0), 2),
              (JMF(5.5, 3, 1.0), 1), (FMF(3, 1, 0.0, 1.0), 1), (HMF(3, 2, 1.0), 1),
              (HMF(2, 2, 1.0), 2)]


@pytest.mark.parametrize(("g", "k"), RATE_CASES, ids=lambda v: getattr(v, "label", str(v)))
def test_discrete_order_reduction_converges_at_the_predicted_rate(g: ModulatingFunction,
                                                                  k: int) -> None:
    exact, size = quad(lambda t: g(t) * sinusoid(t, k), g.T)
    errors = []
    n = 32
    while n <= 4096:  # refine until the error is small, but well above rounding
        fs = n / g.T
        t = np.arange(n + 1) / fs
        discrete = (-1) ** k * np.sum(g.samples(k, fs) * sinusoid(t, 0))
        errors.append(abs(discrete - exact))
        if errors[-1] < 1e-10 * size:
            break
        n *= 2
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert len(observed) >= 3
    assert observed[-1] == pytest.approx(predicted_rate(g, k), abs=0.15)
    assert np.all(np.diff(np.log(errors)) < 0)  # monotone decrease


def test_smooth_function_converges_to_rounding_level() -> None:
    """l = 10, k = 2 (the identification setting): r = 8, error ~ h^10, tiny already."""
    g = JMF(10, 10, 1.0)
    exact, size = quad(lambda t: g(t) * sinusoid(t, 2), 1.0)
    fs = 100.0
    t = np.arange(101) / fs
    assert abs(np.sum(g.samples(2, fs) * sinusoid(t, 0)) - exact) <= 1e-9 * size


@pytest.mark.parametrize(("g", "k", "top"), [(JMF(3, 4, 1.0), 2, 1024), (JMF(3, 4, 1.0), 1, 1024),
                                           (SMF(2.5, 1.0), 1, 8192)],
                         ids=lambda v: getattr(v, "label", str(v)))
def test_simpson_rule_rate(g: ModulatingFunction, k: int, top: int) -> None:
    """Simpson beats the trapezoid only where the trapezoid is second order.

    (The h^(e+1) term of a non-integer exponent is reached slowly: up to N = 8192.)
    """
    exact, size = quad(lambda t: g(t) * sinusoid(t, k), g.T)
    errors = []
    for n in (top // 8, top // 4, top // 2, top):
        t = np.arange(n + 1) / n
        errors.append(abs(np.sum(g.samples(k, float(n), "simpson") * sinusoid(t, 0))
                          * (-1) ** k - exact))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert rates[-1] == pytest.approx(predicted_rate(g, k, "simpson"), abs=0.15)
    assert errors[-1] > 1e-13 * size  # still above rounding: the rate is meaningful
    with pytest.raises(ValueError, match="even number of sampling intervals"):
        g.samples(1, 33.0, "simpson")
