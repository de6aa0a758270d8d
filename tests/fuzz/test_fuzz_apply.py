"""Fuzz ``apply``, ``stream`` and the comparators' ``apply`` with hostile signals: wrong
dtypes and shapes, empty and scalar input, NaN and inf, values up to 1e308, bad axes and
edge modes. Only ValueError / TypeError may escape; finite input must give finite
estimates wherever an estimate is defined."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from _wild import EXPECTED, budget, junk, mostly
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter, SavitzkyGolay
from modfunc import SMF


@functools.cache
def _filters() -> tuple[Any, ...]:
    return (
        CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, N=20).fir(1000.0, "trapezoidal"),
        CausalJacobi(order=2, kappa=12.0, mu=0.5, q=4, N=40).fir(1000.0, "exact"),
        CentralJacobi(order=1, kappa=0.5, mu=3.0, q=2, N=30).fir(100.0, "product"),
        CentralJacobi(order=3, kappa=2.0, mu=2.0, q=6, N=60).fir(1000.0, "exact"),
        SMF(l=6, T=0.02).fir(2, 1000.0, normalized=True),
        SavitzkyGolay(order=1, window_length=11, polyorder=3).realize(fs=1000.0),
    )


MAGNITUDES = st.sampled_from([1.0, 1e-300, 1e16, 1e150, 1e300, 1.7e308])


def _signals() -> st.SearchStrategy[Any]:
    finite = st.tuples(st.integers(0, 2), st.integers(0, 150), MAGNITUDES,
                       st.integers(0, 2**32 - 1)).map(_smooth)
    raw = hnp.arrays(dtype=st.sampled_from([np.float64, np.float32, np.int64, np.bool_,
                                            np.complex128]),
                     shape=hnp.array_shapes(min_dims=0, max_dims=3, max_side=40))
    other = st.one_of(junk(), st.just(np.array(["a", "b"])), st.just(np.array([None, 1.0])),
                      st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=60))
    return st.one_of(finite, finite, raw, other)


def _smooth(spec: tuple[int, int, float, int]) -> np.ndarray:
    ndim, n, scale, seed = spec
    rng = np.random.default_rng(seed)
    x = scale * np.sin(np.arange(n) / 9.0 + rng.uniform(0, 6))
    if ndim == 0 and n:
        return x
    return x[:, None] * np.ones(ndim + 1) if ndim else x


def _is_finite_real(x: Any) -> bool:
    arr = np.asarray(x) if not isinstance(x, (str, bytes)) else np.array([])
    return (arr.dtype.kind in "fiub" and arr.size > 0 and bool(np.all(np.isfinite(arr))))


@settings(max_examples=budget(80), deadline=None)
@given(which=st.integers(0, 5), x=_signals(), axis=mostly(st.sampled_from([-1, 0])),
       edges=mostly(st.sampled_from(["nan", "shrink", "trim"])))
def test_apply_raises_only_value_or_type_errors(which: int, x: Any, axis: Any,
                                                edges: Any) -> None:
    f = _filters()[which]
    try:
        out = f.apply(x, axis=axis, edges=edges)
    except EXPECTED:
        return
    if not _is_finite_real(x):
        return
    y = out.y if edges == "trim" else out
    y = np.asarray(y)
    if edges == "nan":
        y = y[~np.isnan(y)]
    assert np.all(np.isfinite(y)), f"finite input gave non-finite estimates with {f.name}"


@settings(max_examples=budget(60), deadline=None)
@given(which=st.integers(0, 4), chunks=st.lists(_signals(), min_size=1, max_size=5),
       axis=mostly(st.sampled_from([-1, 0])))
def test_stream_raises_only_value_or_type_errors(which: int, chunks: list[Any],
                                                 axis: Any) -> None:
    f: FIRFilter = _filters()[which]
    try:
        s = f.stream(axis=axis)
    except EXPECTED:
        return
    for chunk in chunks:
        try:
            out = s.push(chunk)
        except EXPECTED:
            continue
        if _is_finite_real(chunk):
            y = np.asarray(out)
            assert np.all(np.isfinite(y[~np.isnan(y)])), "finite chunk gave non-finite output"
    try:
        s.finish()
    except EXPECTED:
        pass
