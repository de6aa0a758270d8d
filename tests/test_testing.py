"""The property-testing utilities shipped to users work, and catch what they claim to."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter
from jacobidiff.testing import (
    assert_bounds_hold,
    assert_moment_conditions,
    assert_polynomial_exactness,
    assert_stream_equals_batch,
    assert_symmetric,
    causal_designs,
    central_designs,
    chunkings,
    realized_filters,
)


@settings(max_examples=30)
@given(realized_filters(rules=("exact",), max_intervals=300))
def test_exact_filters_pass_exactness_checks(f: FIRFilter) -> None:
    assert f.exactness_degree is not None
    assert_moment_conditions(f.taps, fs=f.fs, order=f.order, lag=f.lag_samples,
                             degree=f.exactness_degree)
    assert_polynomial_exactness(f.taps, fs=f.fs, order=f.order, lag=f.lag_samples,
                                degree=f.exactness_degree)


@settings(max_examples=20)
@given(central_designs(max_intervals=200, exponents=(0.0, 10.0)))
def test_central_designs_with_equal_exponents_are_symmetric(d: CentralJacobi) -> None:
    f = CentralJacobi(order=d.order, kappa=d.kappa, mu=d.kappa, q=d.q, N=d.N).fir(100.0, "exact")
    assert_symmetric(f)


@settings(max_examples=20)
@given(causal_designs(max_intervals=100), st.data())
def test_stream_checker_accepts_real_filters(d: CausalJacobi, data: st.DataObject) -> None:
    f = d.fir(100.0, rule="exact")
    x = np.random.default_rng(0).standard_normal(250)
    assert_stream_equals_batch(f, x, data.draw(chunkings(250)))


@settings(max_examples=20)
@given(realized_filters(rules=("exact", "product"), max_intervals=200, exponents=(0.0, 8.0)),
       st.floats(1e-3, 1.0), st.floats(1e-3, 10.0))
def test_error_bounds_hold(f: FIRFilter, delta: float, M: float) -> None:
    if f.exactness_degree is None or f.exactness_degree < f.order:
        return  # no truncation bound without exactness up to the derivative order
    assert_bounds_hold(f, delta=delta, M=M)


def test_checkers_reject_wrong_taps() -> None:
    good = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, N=40).fir(100.0, "exact")
    trap = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, N=40).fir(100.0, "trapezoidal")
    with pytest.raises(AssertionError, match="moment condition"):
        assert_moment_conditions(trap.taps, fs=100.0, order=1, lag=trap.lag_samples, degree=3)
    with pytest.raises(AssertionError, match="polynomial"):
        assert_polynomial_exactness(trap.taps, fs=100.0, order=1, lag=trap.lag_samples, degree=3)
    with pytest.raises(AssertionError, match="not antisymmetric"):
        assert_symmetric(good)
    broken = FIRFilter(good.taps * 1.01, fs=100.0, order=1, delay=good.delay)
    with pytest.raises(AssertionError, match="exceeds the bound"):
        assert_bounds_hold(FIRFilter(broken.taps, fs=100.0, order=1, delay=good.delay,
                                     exactness_degree=3), delta=1e-6, M=1e-6)


def test_checkers_do_not_use_the_package_moment_code() -> None:
    import ast
    import inspect

    import jacobidiff.testing as testing

    tree = ast.parse(inspect.getsource(testing))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {a.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                 for a in node.names}
    assert not {m for m in imported if m and m.endswith("moments")}
    assert "numpy.polynomial" not in imported


@settings(max_examples=20, deadline=None)
@given(realized_filters(rules=("exact", "trapezoidal", "product"), max_intervals=300))
def test_independent_defects_agree_with_the_package_moments(f: FIRFilter) -> None:
    from jacobidiff.moments import moment_defects
    from jacobidiff.testing import _defects

    degree = max(f.exactness_degree or 0, 0) + 1
    mine = _defects(f.taps, f.fs, f.order, f.lag_samples, degree)
    theirs = moment_defects(f.taps, f.fs, f.order, f.lag_samples, degree)
    np.testing.assert_allclose(mine, theirs, rtol=1e-6, atol=1e-13)
