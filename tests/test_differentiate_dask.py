"""differentiate() of dask records: lazy, and the in-memory numbers when the excerpt holds all."""

from __future__ import annotations

import itertools
import sys
import threading
from functools import cache
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import Derivative, differentiate
from jacobidiff.bandwidth import estimate_band
from jacobidiff.differentiate import EXCERPT_SAMPLES
from jacobidiff.spectra import estimate_spectra
from jacobidiff.tuning import design

da = pytest.importorskip("dask.array", reason="dask is an optional extra ([dask])")

FS = 200.0
N = 700


def _record(n: int, channels: int = 0, seed: int = 0) -> np.ndarray:
    """Sines of 3 and 7 Hz plus white noise; ``(channels, n)`` when ``channels`` > 0."""
    t = np.arange(n) / FS
    rng = np.random.default_rng(seed)
    rows = [np.sin(2 * np.pi * 3 * t + c) + 0.3 * np.sin(2 * np.pi * 7 * t)
            + 0.01 * rng.normal(size=n) for c in range(max(channels, 1))]
    return np.stack(rows) if channels else rows[0]


@cache
def _in_memory(kind: str, two_d: bool, axis: int, band_given: bool) -> Derivative:
    x = _record(N, 3 if two_d else 0)
    if two_d and axis == 0:
        x = x.T.copy()
    return differentiate(x, FS, 1, cutoff=9.0 if band_given else None, kind=kind,  # type: ignore[arg-type]
                         axis=axis)


@st.composite
def _chunks(draw: Any, n: int) -> tuple[int, ...]:
    cuts = draw(st.lists(st.integers(1, n - 1), max_size=6, unique=True))
    edges = [0, *sorted(cuts), n]
    return tuple(b - a for a, b in itertools.pairwise(edges))


@settings(max_examples=12)
@given(kind=st.sampled_from(["central", "causal"]), two_d=st.booleans(),
       axis=st.sampled_from([0, -1]), band_given=st.booleans(), data=st.data())
def test_dask_equals_numpy_for_any_chunking(kind: str, two_d: bool, axis: int,
                                            band_given: bool, data: Any) -> None:
    want = _in_memory(kind, two_d, axis, band_given)
    x = _record(N, 3 if two_d else 0)
    if two_d and axis == 0:
        x = x.T.copy()
    time_axis = axis % x.ndim
    chunks: list[Any] = [data.draw(st.sampled_from([1, 2, 3]))] * x.ndim
    chunks[time_axis] = data.draw(_chunks(N))
    lazy = da.from_array(x, chunks=tuple(chunks))
    got = differentiate(lazy, FS, 1, cutoff=9.0 if band_given else None, kind=kind,  # type: ignore[arg-type]
                        axis=axis)
    assert isinstance(got.y, da.Array) and isinstance(got.t, da.Array)
    assert got.cutoff == want.cutoff and got.axis == want.axis
    assert got.filter.ntaps == want.filter.ntaps and got.filter.lead == want.filter.lead
    np.testing.assert_array_equal(got.filter.taps, want.filter.taps)
    scale = float(np.max(np.abs(want.y)))
    np.testing.assert_allclose(got.y.compute(), want.y, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(got.t.compute(), want.t, rtol=0, atol=1e-12)
    assert got.t.chunks[0] == got.y.chunks[time_axis]


class _Generator:
    """Blocks of a long record made on demand; remembers which blocks were made."""

    def __init__(self, n: int, chunk: int) -> None:
        self.n, self.chunk = n, chunk
        self.made: list[int] = []
        self._lock = threading.Lock()

    def block(self, block_info: dict[Any, Any] | None = None) -> np.ndarray:
        assert block_info is not None
        start, stop = block_info[None]["array-location"][0]
        with self._lock:
            self.made.append(block_info[None]["chunk-location"][0])
        return self.values(start, stop)

    def values(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        stop = self.n if stop is None else stop
        i = np.arange(start, stop)
        noise = np.sin(12.9898 * i) * 43758.5453 % 1.0 - 0.5  # reproducible per sample
        return np.sin(2 * np.pi * 3 * i / FS) + 0.02 * noise

    def array(self) -> Any:
        chunks = (self.chunk,) * (self.n // self.chunk)
        return da.map_blocks(self.block, chunks=(chunks,), dtype=np.float64,
                             meta=np.empty(0))


def test_nothing_beyond_the_excerpt_is_read_before_compute() -> None:
    chunk = 2 ** 16
    gen = _Generator(EXCERPT_SAMPLES + 2 * chunk, chunk)
    d = differentiate(gen.array(), FS, 1, cutoff=9.0)
    excerpt_blocks = set(range(EXCERPT_SAMPLES // chunk))
    assert set(gen.made) == excerpt_blocks  # the band and noise excerpt only
    gen.made.clear()
    assert isinstance(d.y, da.Array) and isinstance(d.t, da.Array)
    assert d.t.shape == (gen.n,) and not gen.made  # t is lazy too
    y = d.y.compute()
    assert set(gen.made) == set(range(gen.n // chunk))
    # the design is made for the whole length, from the excerpt's spectra
    x = gen.values()
    signal, noise = estimate_spectra(x[:EXCERPT_SAMPLES], FS, 9.0)
    want = design(1, 9.0, FS, "central", signal=signal, noise=noise, samples=gen.n)
    np.testing.assert_array_equal(d.filter.taps, want.filter_with_edges.taps)
    np.testing.assert_allclose(y, want.filter_with_edges.apply(x, edges="shrink"),
                               rtol=1e-12, atol=1e-12 * float(np.max(np.abs(y))))


def test_a_long_record_takes_its_band_from_the_excerpt() -> None:
    chunk = 2 ** 16
    gen = _Generator(EXCERPT_SAMPLES + chunk, chunk)
    d = differentiate(gen.array(), FS, 1, kind="causal")
    assert d.band is not None
    assert d.cutoff == estimate_band(gen.values(0, EXCERPT_SAMPLES), FS, 1).cutoff
    assert set(gen.made) == set(range(EXCERPT_SAMPLES // chunk))


def test_bad_dask_input_is_reported_before_anything_is_read() -> None:
    gen = _Generator(4 * 64, 64)
    x = gen.array()
    with pytest.raises(TypeError, match="x must be real"):
        differentiate(x.astype(np.complex128), FS)
    with pytest.raises(TypeError, match="dtype"):
        differentiate(da.from_array(np.array(["a"] * 20)), FS)
    with pytest.raises(ValueError, match="axis must be in"):
        differentiate(x, FS, axis=1)
    with pytest.raises(TypeError, match="axis must be an integer"):
        differentiate(x, FS, axis=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="at least 8 samples"):
        differentiate(x[:5], FS)
    with pytest.raises(ValueError, match="order"):
        differentiate(x, FS, order=7)
    with pytest.raises(ValueError, match="scalar"):
        differentiate(x[0], FS)
    assert not gen.made
    unknown = x[x > 2.0]  # unknown chunk sizes
    with pytest.raises(ValueError, match="unknown length"):
        differentiate(unknown, FS)


def test_non_finite_samples_are_reported_where_they_are_read(
        monkeypatch: pytest.MonkeyPatch) -> None:
    x = _record(N)
    in_excerpt = x.copy()
    in_excerpt[10] = np.nan
    with pytest.raises(ValueError, match="finite"):
        differentiate(da.from_array(in_excerpt, chunks=200), FS, cutoff=9.0)
    # beyond the excerpt (shortened to 400 samples so that a short record has a beyond)
    later = x.copy()
    later[-3] = np.inf
    # jacobidiff.differentiate is the function; the module is in sys.modules
    monkeypatch.setattr(sys.modules["jacobidiff.differentiate"], "EXCERPT_SAMPLES", 400)
    d = differentiate(da.from_array(later, chunks=200), FS, cutoff=9.0)
    with pytest.raises(ValueError, match="finite"):
        d.y.compute()
