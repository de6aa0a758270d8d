"""Nested edges: a long filter whose boundary samples come from a shorter one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import Polynomial

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter

FS = 200.0


def _pair(order: int, q_long: int, q_short: int, k: float) -> tuple[FIRFilter, FIRFilter]:
    long = CentralJacobi(order, k, k, q_long, T=0.3).fir(FS, "exact")
    short = CentralJacobi(order, k, k, q_short, T=0.1).fir(FS, "exact")
    return long, short


@settings(max_examples=40)
@given(order=st.integers(0, 3), q_long=st.integers(2, 8), q_short=st.integers(0, 3),
       k=st.sampled_from([0.0, 1.0, 2.5]), seed=st.integers(0, 2**16))
def test_interior_from_the_long_filter_edges_from_the_short_one(
        order: int, q_long: int, q_short: int, k: float, seed: int) -> None:
    long, short = _pair(order, q_long, q_short, k)
    x = np.random.default_rng(seed).standard_normal(150)
    f = long.with_edges(short)
    got = f.apply(x, edges="shrink")
    half = (long.ntaps - 1) // 2
    np.testing.assert_array_equal(got[half:-half], long.apply(x)[half:-half])
    want = short.apply(x, edges="shrink")
    np.testing.assert_allclose(got[:half], want[:half], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(got[-half:], want[-half:], rtol=1e-12, atol=1e-9)


@settings(max_examples=30)
@given(order=st.integers(0, 2), q_long=st.integers(2, 6), q_short=st.integers(0, 2),
       coefs=st.lists(st.floats(-2, 2), min_size=1, max_size=4))
def test_exact_on_polynomials_at_every_sample(order: int, q_long: int, q_short: int,
                                              coefs: list[float]) -> None:
    long, short = _pair(order, q_long, q_short, 1.0)
    f = long.with_edges(short)
    degree = min(long.exactness_degree, short.exactness_degree)
    p = Polynomial(coefs[:degree + 1])
    t = np.arange(120) / FS
    got = f.apply(p(t), edges="shrink")
    want = p.deriv(order)(t) if order else p(t)
    scale = 1.0 + np.max(np.abs(want)) + FS**order * 1e-9
    np.testing.assert_allclose(got, want, atol=1e-7 * scale)


def test_any_axis_and_shape() -> None:
    long, short = _pair(1, 4, 2, 1.0)
    f = long.with_edges(short)
    x = np.random.default_rng(1).standard_normal((3, 100, 2))
    got = f.apply(x, axis=1, edges="shrink")
    for i in range(3):
        for j in range(2):
            np.testing.assert_allclose(got[i, :, j], f.apply(x[i, :, j], edges="shrink"),
                                       rtol=1e-12, atol=1e-12)


def test_reduces_the_whole_signal_error_of_a_long_filter() -> None:
    """Second derivative of a noisy sine: the long filter's own edge fit is far worse."""
    fs = 1000.0
    long = CentralJacobi(2, 1.0, 1.0, 20, T=0.3).fir(fs, "exact")
    short = CentralJacobi(2, 4.0, 4.0, 2, T=0.078).fir(fs, "exact")
    t = np.arange(2001) / fs
    x = np.sin(2 * np.pi * 4 * t) + 0.05 * np.random.default_rng(0).standard_normal(t.size)
    want = -(2 * np.pi * 4) ** 2 * np.sin(2 * np.pi * 4 * t)

    def rms(y: np.ndarray) -> float:
        return float(np.sqrt(np.mean((y - want) ** 2)))

    own = rms(long.apply(x, edges="shrink"))
    nested = rms(long.with_edges(short).apply(x, edges="shrink"))
    assert nested < 0.5 * own


def test_bad_input() -> None:
    long, short = _pair(1, 4, 2, 1.0)
    with pytest.raises(TypeError, match="inner must be an FIRFilter"):
        long.with_edges("short")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="derivative order 1, got 2"):
        long.with_edges(_pair(2, 4, 2, 1.0)[1])
    with pytest.raises(ValueError, match="must not be longer"):
        short.with_edges(long)
    with pytest.raises(ValueError, match="at 200 Hz"):
        long.with_edges(CentralJacobi(1, 1, 1, 2, T=0.1).fir(400.0))
    causal = CausalJacobi(1, 1, 1, 1, T=0.1).fir(FS)
    with pytest.raises(ValueError, match="zero delay"):
        CausalJacobi(1, 1, 1, 1, T=0.3).fir(FS).with_edges(causal)
    bare = FIRFilter(short.taps, FS, 1, 0.0, lead=short.lead)
    with pytest.raises(ValueError, match="no boundary kernels"):
        long.with_edges(bare)


@pytest.mark.slow
@pytest.mark.parametrize("order", [1, 2])
def test_accuracy_table_claim_whole_signal(order: int) -> None:
    """The ‡ row beats every peer and comparator on the whole signal (table seeds)."""
    import sys
    from pathlib import Path

    pytest.importorskip("pynumdiff")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    try:
        import accuracy_table as at
    finally:
        sys.path.pop(0)
    methods = at.ours(order, 25.0) + at.peers(order, 25.0)
    res = dict(zip((m.name for m in methods), at.evaluate(methods, order, 1, 8, 2.0),
                   strict=True))
    nested = next(v for k, v in res.items() if k.endswith("‡"))
    others = {k: v for k, v in res.items() if not k.startswith("central Jacobi")}
    assert nested[1] < min(v[1] for v in others.values()), others
