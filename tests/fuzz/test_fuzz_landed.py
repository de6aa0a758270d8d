"""Fuzz the entries that landed during the hardening session: ``differentiate``,
``FIRFilter.export`` / ``quantize``, ``StreamBank`` and the xarray accessor. Same
invariants as the rest of the suite (see ``_wild``)."""

from __future__ import annotations

import functools
import tempfile
from typing import Any

import numpy as np
import pytest
from _wild import EXPECTED, budget, junk, mostly
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import CausalJacobi, CentralJacobi, differentiate
from jacobidiff.streambank import StreamBank


@functools.cache
def _filter() -> Any:
    return CentralJacobi(order=1, kappa=2.0, mu=2.0, q=2, N=20).fir(100.0, "exact")


SIGNALS = st.tuples(st.integers(0, 400), st.sampled_from([1.0, 1e-300, 1e16, 1e300]),
                    st.sampled_from([None, np.nan, np.inf])).map(
    lambda s: _signal(*s))


def _signal(n: int, scale: float, bad: float | None) -> np.ndarray:
    x = scale * np.sin(np.arange(n) / 7.0)
    if bad is not None and n:
        x[n // 2] = bad
    return x


#: differentiate() sums squares of the samples (Welch) and refuses |x| > 1e150 by name.
MODERATE_SIGNALS = st.tuples(st.integers(0, 400),
                             st.sampled_from([1.0, 1e-300, 1e16, 1e150, 1e300]),
                             st.sampled_from([None, np.nan, np.inf])).map(
    lambda s: _signal(*s))


@settings(max_examples=budget(12), deadline=None)
@given(x=mostly(MODERATE_SIGNALS), fs=mostly(st.sampled_from([100.0, 1000.0])),
       order=mostly(st.integers(0, 3)), cutoff=mostly(st.one_of(st.none(),
                                                                st.floats(1.0, 40.0))),
       kind=mostly(st.sampled_from(["central", "causal"])))
def test_differentiate_raises_only_value_or_type_errors(x: Any, fs: Any, order: Any,
                                                        cutoff: Any, kind: Any) -> None:
    try:
        d = differentiate(x, fs, order, cutoff=cutoff, kind=kind)
    except EXPECTED:
        return
    values = np.asarray(d.y if hasattr(d, "y") else d)
    assert np.all(np.isfinite(values[~np.isnan(values)]))


@settings(max_examples=budget(20), deadline=None)
@given(fmt=mostly(st.sampled_from(["c", "cmsis", "json", "npz", "csv"])),
       dtype=mostly(st.sampled_from(["double", "float32", "q15", "q31"])),
       name=mostly(st.sampled_from(["jd_filter", "x1", "bad name", "", "a" * 300])),
       block=mostly(st.integers(1, 256)), input_range=mostly(st.floats(1e-3, 1e3)))
def test_export_raises_only_value_or_type_errors(fmt: Any, dtype: Any, name: Any, block: Any,
                                                 input_range: Any) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        try:
            _filter().export(fmt, dtype=dtype, name=name, out_dir=tmp, block_size=block,
                             input_range=input_range)
        except (*EXPECTED, OSError):  # writing files: a name too long for the file system
            return


@settings(max_examples=budget(20), deadline=None)
@given(dtype=mostly(st.sampled_from(["float32", "q15", "q31"])),
       method=mostly(st.sampled_from(["round", "moment"])),
       input_range=mostly(st.floats(1e-3, 1e3)), shift=mostly(st.one_of(
           st.none(), st.integers(-40, 80))))
def test_quantize_raises_only_value_or_type_errors(dtype: Any, method: Any, input_range: Any,
                                                   shift: Any) -> None:
    try:
        q = _filter().quantize(dtype, method=method, input_range=input_range,
                               output_shift=shift)
    except EXPECTED:
        return
    assert q is not None


@settings(max_examples=budget(30), deadline=None)
# huge channel counts must be refused by max_elements before any allocation
@given(channels=mostly(st.sampled_from([(), 3, (2, 2)]),
                       wild=st.one_of(st.integers(-3, 1000), st.just(77916160),
                                      st.just((10**5, 10**5)), junk())),
       fractional=mostly(st.sampled_from(["error", "nearest", "linear"])),
       samples=st.lists(mostly(st.one_of(st.floats(-10, 10), st.just(np.ones(3)),
                                         st.just(np.ones((2, 2))))), max_size=8))
def test_stream_bank_raises_only_value_or_type_errors(channels: Any, fractional: Any,
                                                      samples: list[Any]) -> None:
    filters = [CausalJacobi(order=n, kappa=2.0, mu=2.0, q=1, N=20).fir(100.0, "exact")
               for n in (0, 1, 2)]
    try:
        bank = StreamBank(filters, channels=channels, fractional=fractional)
    except EXPECTED:
        return
    for sample in samples:
        try:
            out = bank.push(sample)
        except EXPECTED:
            continue
        assert out is not None


@settings(max_examples=budget(10), deadline=None)
@given(x=mostly(SIGNALS), step=mostly(st.sampled_from([0.01, 0.001])),
       jitter=st.booleans())
def test_xarray_accessor_raises_only_value_or_type_errors(x: Any, step: Any,
                                                          jitter: bool) -> None:
    xr = pytest.importorskip("xarray", reason="the xarray accessor needs xarray")
    import jacobidiff.xarray  # noqa: F401  (registers the .jd accessor)

    if not isinstance(x, np.ndarray) or not isinstance(step, float):
        return  # a DataArray needs an array and a numeric coordinate to exist at all
    t = np.arange(x.size) * step
    if jitter and x.size > 2:
        t[1] += 0.3 * step
    da = xr.DataArray(x, coords={"time": t}, dims="time")
    try:
        out = da.jd.apply(_filter())
    except EXPECTED:
        return
    values = np.asarray(out)
    assert np.all(np.isfinite(values[~np.isnan(values)]))
