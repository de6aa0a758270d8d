"""Filters on dask arrays (jacobidiff.chunked): the same numbers as in memory, lazily."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import (
    ButterworthDifference,
    CausalJacobi,
    CentralJacobi,
    FIRDifference,
    FIRFilter,
    SavitzkyGolay,
    TrimmedEstimate,
)
from jacobidiff.chunked import apply_chunked, is_dask_array, time_chunks

da = pytest.importorskip("dask.array", reason="dask is an optional extra ([dask])")
dask = pytest.importorskip("dask")

FS = 200.0


@pytest.fixture(autouse=True)
def _synchronous() -> Iterator[None]:
    # one thread: the tests check values and laziness, not speed
    with dask.config.set(scheduler="synchronous"):
        yield


@cache
def _filters() -> dict[str, FIRFilter]:
    short = CentralJacobi(1, 2.0, 2.0, 1, T=0.05).fir(FS, "exact")
    long = CentralJacobi(1, 1.0, 1.0, 4, T=0.6).fir(FS, "exact")  # > 96 taps: FFT path
    return {
        "causal": CausalJacobi(1, 2.0, 2.0, 1, T=0.05, xi="optimal").fir(FS, "exact"),
        "central": CentralJacobi(2, 2.0, 2.0, 2, T=0.1).fir(FS, "exact"),
        "long central": long,
        "nested edges": long.with_edges(short),
        "asymmetric SG": SavitzkyGolay(1, 15, 3, pos=10).realize(FS),
        "causal FIR diff (no edge kernels)": FIRDifference(1, 9, 30.0).realize(FS),
    }


def _chunks(length: int, cuts: list[int]) -> tuple[int, ...]:
    edges = [0, *sorted({c for c in cuts if 0 < c < length}), length]
    return tuple(int(d) for d in np.diff(edges))


def _assert_same(got: np.ndarray, want: np.ndarray) -> None:
    assert got.shape == want.shape
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    scale = 1.0 + np.nanmax(np.abs(want), initial=0.0)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * scale)


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(_filters())), edges=st.sampled_from(["nan", "shrink", "trim"]),
       length=st.integers(1, 600), cuts=st.lists(st.integers(1, 599), max_size=8),
       two_d=st.booleans(), time_first=st.booleans(), seed=st.integers(0, 2**16))
def test_dask_equals_numpy_for_every_edges_mode_and_chunking(
        name: str, edges: str, length: int, cuts: list[int], two_d: bool, time_first: bool,
        seed: int) -> None:
    f = _filters()[name]
    rng = np.random.default_rng(seed)
    chunks = _chunks(length, cuts)
    if two_d:
        shape, axis = ((length, 3), 0) if time_first else ((3, length), 1)
        block = (chunks, 2) if time_first else (2, chunks)
    else:
        shape, axis, block = (length,), 0, (chunks,)
    x = rng.standard_normal(shape)
    xd = da.from_array(x, chunks=block)
    if edges == "shrink" and (f.edge_fit is None or length < f.ntaps):
        with pytest.raises(ValueError, match="shrink"):
            f.apply(x, axis=axis, edges="shrink")
        with pytest.raises(ValueError, match="shrink"):
            f.apply(xd, axis=axis, edges="shrink").compute()
        return
    want = f.apply(x, axis=axis, edges=edges)
    got = f.apply(xd, axis=axis, edges=edges)
    if edges == "trim":
        assert isinstance(got, TrimmedEstimate) and is_dask_array(got.y)
        _assert_same(got.y.compute(), want.y)
        np.testing.assert_array_equal(got.samples.compute(), want.samples)
        np.testing.assert_allclose(got.t.compute(), want.t, rtol=1e-15, atol=1e-15)
    else:
        assert is_dask_array(got)
        _assert_same(got.compute(), want)


@pytest.mark.parametrize("edges", ["nan", "shrink", "trim"])
@pytest.mark.parametrize("name", sorted(_filters()))
def test_irregular_chunks_with_tiny_ones(name: str, edges: str) -> None:
    f = _filters()[name]
    x = np.random.default_rng(7).standard_normal((2, 900))
    xd = da.from_array(x, chunks=(1, (5, 200, 3, 1, 300, 390, 1)))
    if edges == "shrink" and f.edge_fit is None:
        with pytest.raises(ValueError, match="shrink"):
            f.apply(xd, axis=1, edges=edges).compute()
        return
    got, want = f.apply(xd, axis=1, edges=edges), f.apply(x, axis=1, edges=edges)
    if edges == "trim":
        got, want = got.y, want.y
    assert got.numblocks[1] > 1
    _assert_same(got.compute(), want)


def test_other_axes_stay_chunked_and_time_chunks_are_kept_when_long_enough() -> None:
    f = _filters()["central"]
    x = da.random.default_rng(0).standard_normal((6, 3000), chunks=(2, 1000))
    y = f.apply(x, axis=1, edges="shrink")
    assert y.chunks == x.chunks
    assert y.numblocks == (3, 3)  # channels filtered in parallel, independently


def test_nothing_is_computed_until_asked() -> None:
    calls = []

    def generate(block_id: tuple[int, ...] | None = None) -> np.ndarray:
        calls.append(block_id)
        return np.random.default_rng(block_id[1] if block_id else 0).standard_normal((2, 500))

    x = da.map_blocks(generate, chunks=((2, 2), (500,) * 4), dtype=float,
                      meta=np.empty((0, 0)))
    assert calls == []
    for name, f in _filters().items():
        edges = "nan" if f.edge_fit is None else "shrink"
        f.apply(x, axis=1, edges=edges)
        trimmed = f.apply(x, axis=1, edges="trim")
        assert calls == [], name
    y = _filters()["nested edges"].apply(x, axis=1, edges="shrink")
    assert calls == []
    assert np.isfinite(y.compute()).all()
    assert trimmed.y.shape[1] == trimmed.samples.shape[0]
    assert len(calls) == 8  # each generated block once per compute


def test_causal_and_central_on_a_polynomial_match_the_derivative_inside() -> None:
    t = np.arange(4000) / FS
    x = da.from_array(3 * t**2 - t, chunks=333)
    for name in ("causal", "central"):
        f = _filters()[name]
        got = f.apply(x, edges="trim")
        order = f.order
        tau = got.t.compute()
        want = (6 * tau - 1) if order == 1 else np.full_like(tau, 6.0)
        np.testing.assert_allclose(got.y.compute(), want, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize("zero_phase", [True, False])
@pytest.mark.parametrize("edges", ["nan", "shrink", "trim"])
def test_iir_comparators_run_on_one_time_chunk_exactly(zero_phase: bool, edges: str) -> None:
    f = ButterworthDifference(order=1, filter_order=4, cutoff=20.0,
                              zero_phase=zero_phase).realize(FS)
    x = np.random.default_rng(3).standard_normal((4, 900))
    xd = da.from_array(x, chunks=(2, 100))
    if edges == "shrink" and not zero_phase:
        with pytest.raises(ValueError, match="shrink"):
            f.apply(xd, axis=1, edges=edges)
        return
    got = f.apply(xd, axis=1, edges=edges)
    want = f.apply(x, axis=1, edges=edges)
    if edges == "trim":
        _assert_same(got.y.compute(), want.y)
        np.testing.assert_array_equal(got.samples.compute(), want.samples)
        got_y = got.y
    else:
        _assert_same(got.compute(), want)
        got_y = got
    assert got_y.chunks[0] == (2, 2)  # channels still chunked


@settings(max_examples=80, deadline=None)
@given(sizes=st.lists(st.integers(1, 50), min_size=1, max_size=12), overlap=st.integers(0, 20),
       extra=st.integers(0, 20))
def test_time_chunks_merge_only_as_needed(sizes: list[int], overlap: int, extra: int) -> None:
    end = max(overlap, 1) + extra
    got = time_chunks(tuple(sizes), overlap=overlap, end=end)
    assert sum(got) == sum(sizes)
    if len(got) > 1:
        assert got[0] >= end and got[-1] >= end
        assert min(got) >= overlap
    # boundaries of the result are boundaries of the input (merges, never splits)
    assert set(np.cumsum(got)) <= set(np.cumsum(sizes))
    if min(sizes) >= end:
        assert got == tuple(sizes)


def test_bad_input_is_refused_before_any_computation() -> None:
    f = _filters()["central"]
    with pytest.raises(TypeError, match="dtype"):
        f.apply(da.from_array(np.array(["a", "b"], dtype=object), chunks=1))
    with pytest.raises(ValueError, match="axis must be in"):
        f.apply(da.zeros((3, 100), chunks=50), axis=2)
    with pytest.raises(ValueError, match="edges must be one of"):
        f.apply(da.zeros(100, chunks=50), edges="zero")
    with pytest.raises(ValueError, match="needs at least 21 samples"):
        f.apply(da.zeros(20, chunks=5), edges="shrink")
    x = da.zeros(100, chunks=10)
    unknown = x[x > 1]
    with pytest.raises(ValueError, match="unknown chunk sizes"):
        f.apply(unknown)
    with pytest.raises(ValueError, match="finite"):
        f.apply(da.from_array(np.r_[np.zeros(50), np.nan, np.zeros(49)], chunks=25)).compute()


def test_apply_chunked_is_the_adapter_and_import_does_not_load_dask() -> None:
    f = _filters()["causal"]
    x = da.arange(300, chunks=70, dtype=float)
    _assert_same(apply_chunked(f, x).compute(), f.apply(np.arange(300.0)))
    assert not is_dask_array(np.zeros(3))
    import subprocess

    code = "import sys, jacobidiff; print('dask' in sys.modules, 'xarray' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["False", "False"]
