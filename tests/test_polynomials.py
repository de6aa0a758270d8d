"""Shifted Jacobi polynomials, norms, roots and kernel constants against mpmath."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from oracles import kernel_constant, shifted_jacobi_sum
from scipy import special

from jacobidiff.polynomials import (
    jacobi_table,
    log_kernel_constant,
    log_norm_sq,
    shifted_jacobi,
    shifted_jacobi_roots,
)

params = st.floats(min_value=-0.99, max_value=200.0, allow_nan=False)


@given(i=st.integers(0, 14), mu=params, kappa=params,
       tau=st.floats(min_value=0.0, max_value=1.0))
def test_shifted_jacobi_matches_binomial_sum_at_high_precision(i: int, mu: float, kappa: float,
                                                               tau: float) -> None:
    ref = shifted_jacobi_sum(i, mu, kappa, tau)
    scale = shifted_jacobi_sum(i, mu, kappa, 1.0) if mu >= kappa else shifted_jacobi_sum(
        i, mu, kappa, 0.0)  # the max of |P_i| on [0, 1] sits at an end for these exponents
    got = shifted_jacobi(i, mu, kappa, tau)
    assert abs(got - float(ref)) <= 1e-12 * max(abs(float(scale)), 1.0)


def test_table_agrees_with_scipy_eval_jacobi() -> None:
    x = np.linspace(-1, 1, 41)
    for a, b in [(0.0, 0.0), (2.0, 3.0), (0.94, 0.0), (-0.5, 0.3), (150.0, 200.0)]:
        table = jacobi_table(12, a, b, x)
        ref = np.array([special.eval_jacobi(i, a, b, x) for i in range(13)])
        assert np.allclose(table, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())


@pytest.mark.parametrize(("i", "mu", "kappa"), [(0, 0.0, 0.0), (3, 2.0, 1.5), (6, 0.94, 0.0),
                                                (4, -0.5, 0.7), (5, 40.0, 60.0)])
def test_norm_by_quadrature(i: int, mu: float, kappa: float) -> None:
    f = lambda t: (1 - t) ** mu * t ** kappa * shifted_jacobi_sum(i, mu, kappa, t) ** 2  # noqa: E731
    ref = mp.quad(f, [0, 0.5, 1])
    assert log_norm_sq(i, mu, kappa) == pytest.approx(float(mp.log(ref)), rel=1e-12, abs=1e-12)


def test_orthogonality_by_quadrature() -> None:
    mu, kappa = 1.3, 0.4
    for i, j in [(0, 1), (2, 5), (3, 4)]:
        f = lambda t, i=i, j=j: ((1 - t) ** mu * t ** kappa  # noqa: E731
                                 * shifted_jacobi_sum(i, mu, kappa, t)
                                 * shifted_jacobi_sum(j, mu, kappa, t))
        assert abs(mp.quad(f, [0, 0.5, 1])) < 1e-14


@given(degree=st.integers(1, 11), mu=params, kappa=params)
def test_roots_are_in_unit_interval_and_are_roots(degree: int, mu: float, kappa: float) -> None:
    r = shifted_jacobi_roots(degree, mu, kappa)
    assert r.shape == (degree,)
    assert np.all((r > 0) & (r < 1)) and np.all(np.diff(r) > 0)
    # |P(r)| tiny relative to the size of the polynomial's terms near r
    for x in (r[0], r[-1]):
        val = shifted_jacobi_sum(degree, mu, kappa, x)
        deriv = mp.diff(lambda t: shifted_jacobi_sum(degree, mu, kappa, t), x)
        assert abs(val) <= 1e-9 * abs(deriv) * max(x * (1 - x), 1e-3)


@given(n=st.integers(0, 4), i=st.integers(0, 10), mu=params, kappa=params)
def test_log_kernel_constant(n: int, i: int, mu: float, kappa: float) -> None:
    ref = mp.log(kernel_constant(n, i, mu, kappa))
    got = log_kernel_constant(n, i, mu, kappa)
    assert np.isfinite(got)
    assert got == pytest.approx(float(ref), rel=1e-12, abs=1e-10)


def test_invalid_parameters_are_named() -> None:
    with pytest.raises(ValueError, match=r"mu must be in \(-1, inf\)"):
        shifted_jacobi(2, -1.0, 0.0, 0.5)
    with pytest.raises(ValueError, match="kappa"):
        shifted_jacobi_roots(2, 0.0, -3.0)
    with pytest.raises(ValueError, match="degree"):
        shifted_jacobi_roots(0, 0.0, 0.0)
