"""Filters applied to dask arrays, chunk by chunk, with the same numbers as in memory.

Importing this module (``import jacobidiff`` does) registers dask arrays with
:meth:`jacobidiff.FIRFilter.apply` and the comparators' ``apply``: a dask array in gives a
dask array out, lazily (nothing is computed until ``.compute()``, ``.store()``, ...). dask
itself is imported only when a dask array is filtered, so ``import jacobidiff`` does not pay
for it.

How the time axis is cut (SPEC §13). An FIR filter of ``ntaps`` taps with ``lead`` future
samples computes ``y[i] = sum_k h[k] x[i + lead - k]``: every time chunk is extended by the
``ntaps - 1 - lead`` samples behind it and the ``lead`` samples ahead of it
(``dask.array.overlap.overlap(..., boundary="none")``), filtered with the in-memory
:meth:`~jacobidiff.FIRFilter.apply`, and cut back to its own samples. Nothing is shared
along the other axes, which are processed in parallel. The boundary samples of every
``edges`` mode (``"nan"``, ``"shrink"``, ``"trim"``, and the nested edges of
:meth:`~jacobidiff.FIRFilter.with_edges`) depend only on the first and last complete
windows; the first and last chunks are made at least one window long, so they hold them and
the in-memory boundary logic runs there unchanged. Chunks shorter than the overlap are
merged with a neighbour (the smallest rechunk that works); the others are kept.

A filter without taps (the zero-phase Butterworth comparator, an IIR filter) cannot be cut
along time exactly: its output depends on the whole record. It is applied with the time
axis rechunked to a single chunk (exact, but one chunk holds a whole record of the other
axes' chunk), the other axes staying chunked.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any

import numpy as np

from .filters import (
    EDGE_MODES,
    ArrayAdapter,
    Filter,
    FIRFilter,
    TrimmedEstimate,
    register_array_adapter,
)

if TYPE_CHECKING:
    import dask.array as da

__all__ = ["apply_chunked", "is_dask_array", "time_chunks"]


def is_dask_array(x: Any) -> bool:
    """Whether ``x`` is a ``dask.array.Array`` (never imports dask)."""
    module = sys.modules.get("dask.array")
    return module is not None and isinstance(x, module.Array)


def time_chunks(chunks: tuple[int, ...], *, overlap: int, end: int) -> tuple[int, ...]:
    """The chunk sizes along time after the smallest merge that makes filtering possible.

    Every chunk must be at least ``overlap`` samples long (a chunk lends its neighbours
    ``overlap`` samples), and the first and last at least ``end`` samples (they must hold
    the first and last complete windows). Chunks are merged with their neighbours, never
    split; a record shorter than ``2 * end`` becomes one chunk.

    Parameters
    ----------
    chunks : tuple of int
        Chunk sizes along the time axis (``dask.array.Array.chunks[axis]``).
    overlap : int
        Largest number of samples a chunk needs from one neighbour.
    end : int
        Smallest length of the first and last chunks.

    Examples
    --------
    >>> time_chunks((3, 10, 2, 10, 4), overlap=3, end=5)
    (13, 16)
    >>> time_chunks((4, 4), overlap=2, end=5)
    (8,)
    """
    sizes = [int(c) for c in chunks if c > 0]
    if sum(sizes) < 2 * end or len(sizes) <= 1:
        return (sum(sizes),) if sizes else tuple(chunks)
    merged: list[int] = []
    for size in sizes:
        need = end if len(merged) == 1 else overlap
        if merged and merged[-1] < need:
            merged[-1] += size
        else:
            merged.append(size)
    while len(merged) > 1 and merged[-1] < max(end, overlap):
        tail = merged.pop()
        merged[-1] += tail
    return tuple(merged)


def _block_filter(block: np.ndarray, *, filt: FIRFilter, axis: int, edges: str,
                  behind: int, ahead: int, nblocks: int,
                  block_id: tuple[int, ...] | None = None) -> np.ndarray:
    """In-memory filtering of one extended block, cut back to the block's own samples."""
    index = 0 if block_id is None else block_id[axis]
    first, last = index == 0, index == nblocks - 1
    mode = "shrink" if edges == "shrink" and (first or last) else "nan"
    y = np.asarray(filt.apply(block, axis=axis, edges=mode))  # type: ignore[arg-type]
    start = 0 if first else behind
    stop = y.shape[axis] - (0 if last else ahead)
    keep = [slice(None)] * y.ndim
    keep[axis] = slice(start, stop)
    return y[tuple(keep)]


def _output_dtype(filt: Filter, x: da.Array) -> np.dtype[Any]:
    taps = getattr(filt, "taps", None)
    complex_out = np.iscomplexobj(np.empty(0, dtype=x.dtype)) or (
        taps is not None and np.iscomplexobj(taps))
    return np.dtype(np.complex128 if complex_out else np.float64)


def _checked(x: da.Array, axis: Any) -> int:
    """The time axis as a non-negative int, after the checks the in-memory path makes."""
    import numbers

    if x.dtype == object or not (np.issubdtype(x.dtype, np.number) or x.dtype == bool):
        raise TypeError(f"x must be an array of real numbers, got dtype {x.dtype}")
    if x.ndim == 0:
        raise ValueError("x must have at least one dimension, got a scalar")
    if isinstance(axis, bool) or not isinstance(axis, numbers.Integral):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    if not -x.ndim <= axis < x.ndim:
        raise ValueError(f"axis must be in [{-x.ndim}, {x.ndim - 1}] for a {x.ndim}-D x, "
                         f"got {axis}")
    axis = int(axis) % x.ndim
    if any(np.isnan(c) for c in x.chunks[axis]):
        raise ValueError(f"x has unknown chunk sizes along the time axis {axis}; call "
                         "x.compute_chunk_sizes() first")
    if x.shape[axis] < 1:
        raise ValueError(f"x needs at least 1 samples along axis {axis}, got 0")
    return axis


def apply_chunked(filt: Filter, x: da.Array, axis: int = -1, edges: str = "nan") -> Any:
    """``filt.apply(x, axis, edges)`` for a dask array ``x``, lazily.

    This is what :meth:`jacobidiff.FIRFilter.apply` (and the comparators' ``apply``) run
    for a dask array; call it directly only to be explicit.

    Parameters
    ----------
    filt : Filter
        An :class:`~jacobidiff.FIRFilter` (chunked along time with the overlap it needs) or
        any other filter of the project (applied on a single time chunk).
    x : dask.array.Array
        Samples at ``filt.fs``; any chunking.
    axis : int, default -1
        Time axis.
    edges : {"nan", "shrink", "trim"}, default "nan"
        As in :meth:`jacobidiff.FIRFilter.apply`.

    Returns
    -------
    dask.array.Array or TrimmedEstimate
        The same values as the in-memory ``apply`` (to rounding), as a dask array chunked
        like ``x`` except where chunks had to be merged. For ``"trim"``, a
        :class:`~jacobidiff.TrimmedEstimate` whose ``y``, ``t`` and ``samples`` are dask
        arrays.

    Examples
    --------
    >>> import dask.array as da
    >>> import numpy as np
    >>> from jacobidiff import design
    >>> f = design(order=1, cutoff=8.0, fs=100.0, kind="central", kappa=2, mu=2, q=2).filter
    >>> x = da.sin(2 * np.pi * 3 * da.arange(2000, chunks=500) / 100.0)
    >>> y = f.apply(x, edges="shrink")       # lazy: nothing computed yet
    >>> y.chunks[0]
    (500, 500, 500, 500)
    >>> bool(np.allclose(y.compute(), f.apply(x.compute(), edges="shrink"), atol=1e-9))
    True
    """
    import dask.array as da

    if edges not in EDGE_MODES:
        raise ValueError(f"edges must be one of {', '.join(map(repr, EDGE_MODES))}; got "
                         f"{edges!r}")
    axis = _checked(x, axis)
    if not isinstance(filt, FIRFilter):
        return _apply_whole_time(filt, x, axis, edges)
    length = x.shape[axis]
    behind, ahead = filt.ntaps - 1 - filt.lead, filt.lead
    if edges == "shrink" and length < filt.ntaps:
        raise ValueError(f"edges='shrink' needs at least {filt.ntaps} samples along axis "
                         f"{axis}, got {length}")
    chunks = time_chunks(x.chunks[axis], overlap=max(behind, ahead), end=filt.ntaps)
    if chunks != x.chunks[axis]:
        x = x.rechunk({axis: chunks})
    dtype = _output_dtype(filt, x)
    extended = x if len(chunks) == 1 else da.overlap.overlap(
        x, depth={axis: (behind, ahead)}, boundary="none")
    y = da.map_blocks(_block_filter, extended, filt=filt, axis=axis,
                      edges="shrink" if edges == "shrink" else "nan", behind=behind,
                      ahead=ahead, nblocks=len(chunks), chunks=x.chunks, dtype=dtype,
                      meta=np.empty((0,) * x.ndim, dtype=dtype))
    if edges != "trim":
        return y
    first = filt.ntaps - 1 - filt.lead
    stop = max(first, length - filt.lead)
    keep = [slice(None)] * x.ndim
    keep[axis] = slice(first, stop)
    samples = da.arange(first, stop, dtype=np.intp)
    return TrimmedEstimate(t=samples / filt.fs - filt.delay, y=y[tuple(keep)],
                           samples=samples)


def _whole_block(block: np.ndarray, *, filt: Filter, axis: int, edges: str) -> np.ndarray:
    return np.asarray(filt.apply(block, axis=axis, edges=edges))  # type: ignore[arg-type]


def _apply_whole_time(filt: Filter, x: da.Array, axis: int, edges: str) -> Any:
    """A filter that needs the whole record: one chunk along time, the others kept."""
    import dask.array as da

    x = x.rechunk({axis: -1})
    dtype = _output_dtype(filt, x)
    y = da.map_blocks(_whole_block, x, filt=filt, axis=axis,
                      edges="nan" if edges == "trim" else edges, dtype=dtype,
                      meta=np.empty((0,) * x.ndim, dtype=dtype))
    if edges != "trim":
        return y
    # which samples survive depends only on the record length: ask the filter on zeros
    probe = filt.apply(np.zeros(x.shape[axis]), axis=0, edges="trim")
    samples = np.asarray(probe.samples)
    keep: list[Any] = [slice(None)] * x.ndim
    contiguous = samples.size == 0 or bool(np.all(np.diff(samples) == 1))
    keep[axis] = slice(samples[0], samples[-1] + 1) if samples.size and contiguous else samples
    return TrimmedEstimate(t=da.from_array(np.asarray(probe.t)), y=y[tuple(keep)],
                           samples=da.from_array(samples))


register_array_adapter(ArrayAdapter(accepts=is_dask_array, apply=apply_chunked))
