"""Stateful, chunk-by-chunk application of FIR taps (real-time use).

A stream keeps the last ``ntaps - 1`` samples and returns, for each pushed chunk, the
outputs that are now determined; concatenated, they equal ``FIRFilter.apply`` of the whole
signal (to rounding).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._convolution import valid_convolve

if TYPE_CHECKING:
    from .filters import FIRFilter


class FIRStream:
    """Stateful chunk-by-chunk application of a :class:`FIRFilter`.

    Concatenating the outputs of :meth:`push` and of :meth:`finish` along the time axis
    gives ``filter.apply(x)`` for the concatenated input (to rounding). A filter with
    ``lead`` future samples holds back its last ``lead`` outputs until :meth:`finish`.
    """

    def __init__(self, fir: FIRFilter, axis: int = -1) -> None:
        self._fir = fir
        self._axis = axis
        self._buffer: NDArray | None = None  # last K samples, time on the last axis
        self._seen = 0

    @property
    def samples_seen(self) -> int:
        """Number of input samples pushed so far."""
        return self._seen

    def push(self, chunk: ArrayLike) -> NDArray:
        """Filter the next samples; returns the outputs that are now determined."""
        arr = np.moveaxis(check.signal("chunk", chunk, axis=self._axis, min_length=0), self._axis,
                          -1)
        fir = self._fir
        k = fir.ntaps - 1
        if self._buffer is None:
            self._buffer = np.zeros((*arr.shape[:-1], 0), dtype=arr.dtype)
        elif self._buffer.shape[:-1] != arr.shape[:-1]:
            raise ValueError(f"chunk shape {arr.shape} does not match earlier chunks "
                             f"(other axes {self._buffer.shape[:-1]})")
        joined = np.concatenate([self._buffer, arr], axis=-1)
        m = arr.shape[-1]
        n0 = self._seen
        # causal outputs c[j] for j = n0 .. n0+m-1: complete once j >= k
        c = np.full((*arr.shape[:-1], m), np.nan,
                    dtype=np.result_type(arr.dtype, fir.taps.dtype, np.float64))
        valid = valid_convolve(joined, fir.taps, -1)
        if valid.shape[-1]:
            c[..., m - valid.shape[-1]:] = valid
        self._buffer = joined[..., max(0, joined.shape[-1] - k):]
        self._seen += m
        skip = max(0, min(m, fir.lead - n0))  # c[j] answers y[j - lead]; j < lead has no slot
        return np.moveaxis(c[..., skip:], -1, self._axis)

    def finish(self) -> NDArray:
        """Return the held-back outputs (NaN: their windows reach past the signal's end)."""
        fir = self._fir
        shape = (() if self._buffer is None else self._buffer.shape[:-1])
        count = min(fir.lead, self._seen)
        dtype = np.result_type(fir.taps.dtype, np.float64)
        return np.moveaxis(np.full((*shape, count), np.nan, dtype=dtype), -1, self._axis)
