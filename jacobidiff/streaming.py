"""Stateful, sample-by-sample or chunk-by-chunk application of FIR taps (real-time use).

A stream keeps the last ``ntaps`` samples in a ring buffer stored twice (slot ``s`` and
slot ``s + ntaps`` hold the same sample, SPEC §12), so the current window is always one
contiguous slice: one output costs one slice and one ``np.dot``, without copies. Pushing a
Python scalar or a chunk of a few samples takes that path; a longer chunk goes through the
batched convolution of ``FIRFilter.apply``. However a
signal is cut, the concatenated outputs equal ``FIRFilter.apply`` of the whole signal (to
rounding).
"""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._convolution import valid_convolve

if TYPE_CHECKING:
    from .filters import FIRFilter

#: Chunks of at most this many samples go through the ring buffer sample by sample.
_LOOP_MAX_SAMPLES = 8

_NAN = float("nan")


class DoubledRing:
    """The last ``length`` samples of a multi-channel signal, readable as one window.

    Each sample is written twice, at slot ``s`` and ``s + length`` of a buffer of
    ``2 length`` rows (time on axis 0), so :attr:`window` (oldest sample first) is a
    contiguous view of the buffer, never a copy.

    Parameters
    ----------
    length : int
        Number of samples kept (the window length).
    shape : tuple of int
        Shape of one sample (``()`` for a scalar signal, ``(n_joints,)`` ...).
    dtype : numpy dtype, default float64

    Examples
    --------
    >>> ring = DoubledRing(3, (2,))
    >>> for k in range(5):
    ...     ring.append([k, 10 * k])
    >>> ring.window.tolist()
    [[2.0, 20.0], [3.0, 30.0], [4.0, 40.0]]
    >>> ring.replace_newest([4.5, 45.0])
    >>> ring.window[-1].tolist()
    [4.5, 45.0]
    """

    def __init__(self, length: int, shape: tuple[int, ...] = (), dtype: Any = np.float64
                 ) -> None:
        self.length = check.integer("length", length, low=1)
        self._buffer = np.zeros((2 * self.length, *shape), dtype=dtype)
        self._slot = 0  # slot of the oldest sample, where the next one is written

    @property
    def window(self) -> NDArray[Any]:
        """The last ``length`` samples, oldest first, shape ``(length, *shape)`` (a view)."""
        return self._buffer[self._slot:self._slot + self.length]

    def append(self, sample: ArrayLike) -> None:
        """Write the newest sample (the oldest one leaves the window)."""
        s = self._slot
        self._buffer[s] = sample
        self._buffer[s + self.length] = sample
        self._slot = s + 1 if s + 1 < self.length else 0

    def replace_newest(self, sample: ArrayLike) -> None:
        """Overwrite the newest sample (a measurement that arrives after its slot was
        written)."""
        s = self._slot - 1 if self._slot else self.length - 1
        self._buffer[s] = sample
        self._buffer[s + self.length] = sample

    def fill(self, sample: ArrayLike) -> None:
        """Set every sample of the window to ``sample`` (a signal at rest)."""
        self._buffer[...] = sample
        self._slot = 0


class FIRStream:
    """Stateful sample-by-sample or chunk-by-chunk application of a :class:`FIRFilter`.

    Obtained from :meth:`FIRFilter.stream`. A stream keeps the last ``ntaps`` samples;
    every :meth:`push` returns the outputs that the new samples determine.

    Parameters
    ----------
    fir : FIRFilter
        The filter.
    axis : int, default -1
        Time axis of the pushed chunks (the other axes are channels and must be the same
        for every chunk).

    Notes
    -----
    *Chunks* (arrays with at least one dimension, time on ``axis``): concatenating the
    outputs of the pushes and of :meth:`finish` along ``axis`` gives ``filter.apply(x)``
    of the concatenated input (to rounding): NaN until the window fills, and a filter with
    ``lead`` future samples holds back its last ``lead`` outputs until :meth:`finish`
    (which returns them as NaN: their windows reach past the end of the signal).

    *Scalars* (a Python or numpy number, or a 0-D array, on a single-channel stream):
    each push returns exactly one number, a ``float`` (``numpy.float64``; complex for
    complex taps or input). The push of sample ``j`` returns ``y[j - lead]`` where
    ``y = filter.apply(x)``, i.e. the estimate at ``t_j - lead / fs - delay``
    (``filter.lag_samples`` samples before the newest sample); it is NaN while the
    window is incomplete (``j < ntaps - 1``). For ``lead = 0`` this is the chunk
    convention; for ``lead > 0`` the first ``lead`` scalar results have no output sample
    (they are NaN, like every result before the window fills) and, dropping them, the
    scalar results followed by :meth:`finish` again give ``apply(x)``.

    Non-finite, non-numeric or wrongly shaped input raises ``ValueError`` / ``TypeError``
    (as :meth:`FIRFilter.apply` does) and leaves the stream unchanged.

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=4).fir(100.0, rule="exact")
    >>> s = f.stream()
    >>> [round(float(s.push(0.1 * k)), 12) for k in range(6)]   # exact on ramps: 0.1 * fs
    [nan, nan, nan, nan, 10.0, 10.0]
    >>> x = np.sin(np.arange(50) / 7.0)
    >>> s = f.stream()
    >>> y = np.concatenate([s.push(x[:3]), s.push(x[3:40]), s.push(x[40:]), s.finish()])
    >>> bool(np.allclose(y[4:], f.apply(x)[4:]))
    True
    """

    __slots__ = ("_axis", "_fast", "_fir", "_limit", "_n", "_pos", "_ring", "_rtaps", "_seen")
    _axis: int
    _fast: bool
    _fir: FIRFilter
    _limit: float
    _n: int
    _pos: int
    _ring: NDArray[Any] | None
    _rtaps: NDArray[Any]
    _seen: int

    def __init__(self, fir: FIRFilter, axis: int = -1) -> None:
        if isinstance(axis, bool) or not isinstance(axis, numbers.Integral):
            raise TypeError(f"axis must be an integer, got {axis!r}")
        if not -64 <= axis < 64:  # numpy arrays have at most 64 dimensions
            raise ValueError(f"axis must be in [-64, 63], got {axis}")
        self._fir = fir
        self._axis = int(axis)
        self._n = fir.ntaps
        self._rtaps = np.ascontiguousarray(fir.taps[::-1])  # oldest sample first
        # doubled ring (channels..., 2 ntaps), time last; allocated by the first push
        self._ring = None
        self._pos = 0      # slot of the oldest sample of the window (next write slot)
        self._seen = 0
        self._fast = False  # the ring is real and single-channel: scalars take the fast path
        # largest |sample| whose estimates cannot overflow (check.within_gain)
        self._limit = check.gain_limit(float(np.sum(np.abs(fir.taps))))

    @property
    def filter(self) -> FIRFilter:
        """The filter this stream applies."""
        return self._fir

    @property
    def samples_seen(self) -> int:
        """Number of input samples pushed so far."""
        return self._seen

    def reset(self) -> None:
        """Forget every pushed sample (the stream behaves as new)."""
        self._ring = None
        self._pos = 0
        self._seen = 0
        self._fast = False

    @overload
    def push(self, chunk: float) -> float: ...

    @overload
    def push(self, chunk: ArrayLike) -> Any: ...

    def push(self, chunk: ArrayLike) -> Any:
        """Filter the next sample or chunk; returns the outputs now determined.

        Parameters
        ----------
        chunk : float or array_like
            One sample of a single-channel stream (a number or a 0-D array), or a chunk
            with time on the stream's ``axis``.

        Returns
        -------
        float or ndarray
            For a scalar, one number (see the class notes for its alignment); for a
            chunk, an array with the chunk's channel axes and the determined outputs on
            ``axis``.
        """
        if isinstance(chunk, float) and self._fast:
            # fast path: a real number into a real single-channel stream
            ring: NDArray[Any] = self._ring  # set when _fast
            if not -self._limit <= chunk <= self._limit:  # NaN fails both comparisons
                raise ValueError(f"chunk must be finite with |chunk| <= {self._limit:.3g} "
                                 f"(the filter's float64 range), got {chunk!r}")
            n = self._n
            i = self._pos
            ring[i] = chunk
            ring[i + n] = chunk
            i += 1
            if i == n:
                i = 0
            self._pos = i
            self._seen += 1
            if self._seen < n:
                return _NAN
            return self._rtaps.dot(ring[i:i + n])
        if np.ndim(chunk) == 0:
            return self._push_scalar(chunk)
        return self._push_chunk(chunk)

    def _push_scalar(self, value: Any) -> Any:
        arr = np.asarray(value)
        if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number)
                                       or arr.dtype == bool):
            raise TypeError(f"chunk must be a real number or an array of numbers, got "
                            f"{value!r} ({type(value).__name__})")
        v = arr.item()
        if not np.isfinite(v):
            raise ValueError(f"chunk must be finite, got {v!r}")
        if abs(v) > self._limit:
            raise ValueError(f"chunk must satisfy |chunk| <= {self._limit:.3g} (the filter's "
                             f"float64 range), got {v!r}")
        if self._ring is not None and self._ring.ndim != 1:
            raise ValueError(f"a scalar push needs a single-channel stream; earlier chunks "
                             f"have channel shape {self._ring.shape[:-1]}")
        dtype = np.complex128 if np.iscomplexobj(arr) else np.float64
        self._ensure_ring((), dtype)
        # a complex ring (after a complex push) never takes the real fast path
        return self.push(float(v)) if self._fast else self._push_general(v)

    def _push_general(self, v: complex) -> Any:
        ring = self._ring
        assert ring is not None
        n, i = self._n, self._pos
        ring[i] = v
        ring[i + n] = v
        i = i + 1 if i + 1 < n else 0
        self._pos = i
        self._seen += 1
        if self._seen < n:
            return complex(_NAN, _NAN) if np.iscomplexobj(ring) else _NAN
        return self._rtaps.dot(ring[i:i + n])

    def _ensure_ring(self, channels: tuple[int, ...], dtype: Any) -> NDArray[Any]:
        """The ring for ``channels``; complex input upgrades a real ring."""
        if self._ring is None:
            ring_dtype = np.result_type(dtype, np.float64)
            self._ring = np.zeros((*channels, 2 * self._n), dtype=ring_dtype)
        elif self._ring.shape[:-1] != channels:
            raise ValueError(f"chunk channel shape {channels} does not match earlier chunks "
                             f"(other axes {self._ring.shape[:-1]})")
        elif np.dtype(dtype).kind == "c" and self._ring.dtype.kind != "c":
            self._ring = self._ring.astype(np.complex128)
        self._fast = self._ring.ndim == 1 and self._ring.dtype.kind == "f"
        return self._ring

    def _push_chunk(self, chunk: ArrayLike) -> NDArray[Any]:
        axis = self._axis
        if (self._fast and isinstance(chunk, np.ndarray) and chunk.ndim == 1
                and chunk.size <= _LOOP_MAX_SAMPLES and chunk.dtype == np.float64):
            # a few samples of a real single-channel signal: the scalar path, one by one
            values = chunk.tolist()
            limit = self._limit
            if all(-limit <= v <= limit for v in values):  # else the full check below raises
                n0 = self._seen
                c = np.array([self.push(v) for v in values], dtype=self._rtaps.dtype)
                skip = max(0, min(len(values), self._fir.lead - n0))
                return c[skip:] if skip else c
        arr: NDArray[Any]
        if (isinstance(chunk, np.ndarray) and chunk.dtype == np.float64
                and -chunk.ndim <= axis < chunk.ndim and (np.abs(chunk) <= self._limit).all()):
            arr = chunk  # finite and in range (NaN fails <=): skip the full checks
        else:
            arr = check.signal("chunk", chunk, axis=axis, min_length=0)
            check.within_gain("chunk", arr, float(np.sum(np.abs(self._fir.taps))))
        time_last = axis in (-1, arr.ndim - 1)
        if not time_last:
            arr = np.moveaxis(arr, axis, -1)
        channels, m = arr.shape[:-1], arr.shape[-1]
        if self._ring is not None and self._ring.shape[:-1] != channels:
            raise ValueError(f"chunk shape {arr.shape} does not match earlier chunks "
                             f"(other axes {self._ring.shape[:-1]})")
        ring = self._ensure_ring(channels, arr.dtype)
        fir, n, n0 = self._fir, self._n, self._seen
        k = n - 1
        out_dtype = np.result_type(ring.dtype, self._rtaps.dtype)
        if m <= _LOOP_MAX_SAMPLES:
            c = np.empty((*channels, m), dtype=out_dtype)
            rtaps, i = self._rtaps, self._pos
            for j in range(m):
                sample = arr[..., j]
                ring[..., i] = sample
                ring[..., i + n] = sample
                i = i + 1 if i + 1 < n else 0
                c[..., j] = ring[..., i:i + n] @ rtaps
            self._pos = i
        else:
            history = ring[..., self._pos + 1:self._pos + n]  # last K samples, oldest first
            joined = np.concatenate([history, arr], axis=-1)
            # the batch path's own convolution, so a chunk rounds as FIRFilter.apply does
            c = np.asarray(valid_convolve(joined, fir.taps, -1), dtype=out_dtype)
            self._store(arr)
        # causal outputs c[j], j = n0 .. n0 + m - 1, are complete once j >= K
        incomplete = min(m, max(0, k - n0))
        if incomplete:
            c[..., :incomplete] = np.nan
        self._seen += m
        skip = max(0, min(m, fir.lead - n0))  # c[j] answers y[j - lead]; j < lead has no slot
        if skip:
            c = c[..., skip:]
        return c if time_last else np.moveaxis(c, -1, axis)

    def _store(self, arr: NDArray[Any]) -> None:
        """Write the chunk's samples into the ring (only the last ``ntaps`` matter)."""
        ring = self._ring
        assert ring is not None
        n, m = self._n, arr.shape[-1]
        if m >= n:
            ring[..., :n] = arr[..., m - n:]
            ring[..., n:] = ring[..., :n]
            self._pos = 0
        elif m:
            slots = (self._pos + np.arange(m)) % n
            ring[..., slots] = arr
            ring[..., slots + n] = arr
            self._pos = (self._pos + m) % n

    def finish(self) -> NDArray[Any]:
        """Return the held-back outputs (NaN: their windows reach past the signal's end)."""
        fir = self._fir
        shape = () if self._ring is None else self._ring.shape[:-1]
        count = min(fir.lead, self._seen)
        dtype = np.result_type(fir.taps.dtype, np.float64)
        return np.moveaxis(np.full((*shape, count), np.nan, dtype=dtype), -1, self._axis)
