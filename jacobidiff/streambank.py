"""Several FIR filters run on the same channels, one sample at a time, outputs aligned.

A control loop that needs, say, position, velocity and acceleration of 7 joints at every
sample pushes one vector of 7 numbers into a :class:`StreamBank` and gets back the three
estimates of every joint, all referring to the same instant. The filters are stacked into
one matrix over a shared doubled ring buffer (:class:`~jacobidiff.streaming.DoubledRing`,
SPEC §12), so one push costs one small
matrix product whatever the number of filters.

Alignment. Filter ``f`` (causal realization) estimates the instant ``lag_f = lead_f +
delay_f fs`` samples before the newest sample (:attr:`FIRFilter.lag_samples`). The bank
refers every output to the largest lag ``L* = max lag_f`` (the common delay, stated as
:attr:`StreamBank.delay`) by delaying each faster filter by ``L* - lag_f`` samples, folded
into its taps (zeros in front), so no filter is recomputed and the stacked product stays
one product. When ``L* - lag_f`` is not a whole number of samples, ``fractional`` says
what to do: refuse (``"error"``, the default), delay by the nearest whole number and
report the residual offset of that filter (``"nearest"``: the estimate is exact at its
own stated instant, :attr:`StreamBank.offsets`), or fold a linear interpolation between
the two neighbouring whole delays into the taps (``"linear"``, what
:func:`robid.models.processing.estimate_states` does to batch estimates: every output
then refers to the common instant, at the price of the exactness degree of the shifted
filter, see :attr:`StreamBank.aligned_filters`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from .filters import FIRFilter
from .streaming import DoubledRing

Fractional = Literal["error", "nearest", "linear"]
FRACTIONAL_MODES: tuple[str, ...] = ("error", "nearest", "linear")

_F64 = np.dtype(np.float64)

#: Lag differences within this many samples of a whole number count as whole.
_GRID_TOL = 1e-9


class AlignedEstimates(NamedTuple):
    """What one :meth:`StreamBank.push` returns.

    Attributes
    ----------
    t : float
        The instant (s) every estimate refers to: ``t_j - delay`` for the push of the
        sample taken at ``t_j = t0 + j / fs`` (plus ``offsets[f]`` for filter ``f`` when
        the bank was built with ``fractional="nearest"``).
    values : ndarray of shape ``(n_filters, *channels)``
        ``values[f]`` is filter ``f``'s estimate for every channel; NaN while that
        filter's (delayed) window is incomplete.
    """

    t: float
    values: NDArray[np.float64]


#: Default largest ring buffer of a bank (values), 800 MB of float64.
MAX_ELEMENTS = 10**8

class StreamBank:
    """Run several FIR filters on a multi-channel signal, one sample per :meth:`push`.

    Parameters
    ----------
    filters : sequence of FIRFilter
        Real-valued filters with one sampling rate (e.g. smoothing, first and second
        derivative of a position).
    channels : int or tuple of int, default ()
        Shape of one sample: ``7`` for seven joints, ``()`` for a single signal.
    fractional : {"error", "nearest", "linear"}, default "error"
        What to do when two filters' lags differ by a fraction of a sample (see the
        module notes): refuse, round the extra delay to whole samples and report the
        residual in :attr:`offsets`, or fold a linear interpolation into the taps.
    t0 : float, default 0.0
        Time stamp (s) of the first pushed sample; sample ``j`` is taken at
        ``t0 + j / fs``.
    max_elements : int, default 10**8
        Largest ring buffer (``2 x window x channels`` values) allocated; a larger bank
        raises ``ValueError`` before allocating.

    Notes
    -----
    Each filter is realized causally: the push of sample ``j`` returns, for filter
    ``f``, ``sum_k g_f[k] x[j - k]`` with ``g_f`` the filter's taps preceded by its
    ``shifts[f]`` zeros (for ``"linear"``, the taps convolved with ``[1 - a, a]`` after
    the zeros), i.e. ``filter.apply(x)[j - lead_f - shifts[f]]`` in the integer case.
    The cost per push is one ``(n_filters, ntaps) x (ntaps, channels)`` product plus a
    few microseconds of Python; see ``benchmarks/bench_streaming.py``.

    Examples
    --------
    Position, velocity and acceleration of 7 joints moving on a parabola, at 1 kHz:

    >>> import numpy as np
    >>> from jacobidiff import CentralJacobi, StreamBank
    >>> fs = 1000.0
    >>> fl = [CentralJacobi(n, 2.0, 2.0, 2, N=N).fir(fs, rule="exact")
    ...       for n, N in ((0, 20), (1, 40), (2, 60))]
    >>> bank = StreamBank(fl, channels=7)
    >>> bank.delay, bank.shifts
    (0.03, (20, 10, 0))
    >>> a = np.arange(1.0, 8.0)                       # q_j(t) = a_j t^2
    >>> for k in range(100):
    ...     out = bank.push(a * (k / fs) ** 2)
    >>> t = out.t                                     # the instant of every estimate
    >>> round(t, 12)
    0.069
    >>> bool(np.allclose(out.values, [a * t**2, 2 * a * t, 2 * a]))
    True
    """

    def __init__(self, filters: Sequence[FIRFilter], channels: int | Sequence[int] = (), *,
                 fractional: Fractional = "error", t0: float = 0.0,
                 max_elements: int = MAX_ELEMENTS) -> None:
        fl = tuple(filters) if isinstance(filters, Sequence) else ()
        if not fl:
            raise ValueError("filters must be a non-empty sequence of FIRFilter")
        for i, f in enumerate(fl):
            if not isinstance(f, FIRFilter):
                raise TypeError(f"filters[{i}] must be an FIRFilter, got {type(f).__name__}")
            if np.iscomplexobj(f.taps):
                raise TypeError(f"filters[{i}] ({f.name}) has complex taps; a StreamBank "
                                "runs real filters")
        rates = sorted({f.fs for f in fl})
        if rates[-1] - rates[0] > 1e-12 * rates[-1]:
            raise ValueError(f"all filters must share one sampling rate, got {rates} Hz")
        check.choice("fractional", fractional, FRACTIONAL_MODES)
        self._shape = _channel_shape(channels)
        self._fs = fl[0].fs
        self._t0 = check.real("t0", t0)
        self._filters = fl
        lags = [f.lag_samples for f in fl]
        lag_max = max(lags)
        taps, shifts, offsets = [], [], []
        for i, (f, lag) in enumerate(zip(fl, lags, strict=True)):
            extra = lag_max - lag
            whole = round(extra)
            residual = extra - whole
            if abs(residual) <= _GRID_TOL * max(1.0, extra):
                residual = 0.0
            if residual and fractional == "error":
                raise ValueError(
                    f"filters[{i}] ({f.name}) estimates {lag:.6g} samples back and the "
                    f"slowest {lag_max:.6g}: the difference {extra:.6g} is not a whole "
                    "number of samples; choose filters on a common grid or "
                    "fractional='nearest' or 'linear'")
            if residual and fractional == "linear":
                whole = math.floor(extra)
                a = extra - whole
                g = np.concatenate([np.zeros(whole), (1.0 - a) * f.taps, [0.0]])
                g[whole + 1:] += a * f.taps
                residual = 0.0
            else:
                g = np.concatenate([np.zeros(whole), f.taps])
            taps.append(g)
            shifts.append(whole)
            offsets.append(residual / self._fs)
        self._lag = lag_max
        self._shifts = tuple(shifts)
        self._offsets = np.array(offsets)
        self._offsets.setflags(write=False)
        self._aligned = tuple(
            FIRFilter(g, self._fs, f.order, (lag_max - r * self._fs) / self._fs,
                      label=f"{f.name}, aligned")
            for f, g, r in zip(fl, taps, offsets, strict=True))
        length = max(g.size for g in taps)
        limit = check.integer("max_elements", max_elements, low=1)
        ring = 2 * length * math.prod(self._shape)
        if ring > limit:
            raise ValueError(f"channels={self._shape} with {length}-sample windows need a "
                             f"ring buffer of {ring} values, above max_elements={limit}; "
                             "pass a larger max_elements to allow it")
        stacked = np.zeros((len(fl), length))
        for row, g in zip(stacked, taps, strict=True):
            row[length - g.size:] = g[::-1]    # window rows run oldest first
        stacked.setflags(write=False)
        self._matrix = stacked
        self._length = length
        self._need = np.array([g.size for g in taps])  # samples each output needs
        self._width = math.prod(self._shape)
        self._out_shape = (len(fl), *self._shape)
        # no output can overflow for |x| <= limit (the largest row sum of |taps|)
        self._gain = float(np.max(np.sum(np.abs(stacked), axis=1)))
        self._limit = check.gain_limit(self._gain)
        # one sample is a short vector: checked element by element (faster than a ufunc)
        self._vector = len(self._shape) == 1 and self._width <= 64
        self.reset()

    # --- description ------------------------------------------------------------------
    @property
    def filters(self) -> tuple[FIRFilter, ...]:
        """The filters, in the order of the rows of :attr:`AlignedEstimates.values`."""
        return self._filters

    @property
    def aligned_filters(self) -> tuple[FIRFilter, ...]:
        """Causal filters the bank actually runs: the taps with their alignment folded in.

        ``aligned_filters[f].delay`` is the delay of its outputs (:attr:`delay` minus
        ``offsets[f]``) and its ``exactness_degree`` is computed from the folded taps
        (``fractional="linear"`` lowers it where an interpolation was folded in).
        """
        return self._aligned

    @property
    def channels(self) -> tuple[int, ...]:
        """Shape of one pushed sample."""
        return self._shape

    @property
    def fs(self) -> float:
        """Sampling rate (Hz)."""
        return self._fs

    @property
    def delay(self) -> float:
        """Seconds between a push's sample time and the instant its estimates refer to."""
        return self._lag / self._fs

    @property
    def delay_samples(self) -> float:
        """:attr:`delay` in samples (the largest ``lag_samples`` of the filters)."""
        return self._lag

    @property
    def shifts(self) -> tuple[int, ...]:
        """Whole samples by which each filter's output is delayed to align it."""
        return self._shifts

    @property
    def offsets(self) -> NDArray[np.float64]:
        """Seconds by which each filter's estimate refers later than :attr:`AlignedEstimates.t`
        (non-zero only for ``fractional="nearest"``)."""
        return self._offsets

    @property
    def ntaps(self) -> int:
        """Length of the shared window (samples)."""
        return self._length

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The stacked taps, shape ``(n_filters, ntaps)``, columns oldest sample first."""
        return self._matrix

    @property
    def samples_seen(self) -> int:
        """Number of samples pushed since construction or :meth:`reset`."""
        return self._count

    # --- state ------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget every sample (NaN outputs until the windows fill again)."""
        self._ring = DoubledRing(self._length, (self._width,))
        self._count = 0
        self._history = 0  # valid samples in the window (at most ntaps)

    def fill(self, sample: ArrayLike) -> None:
        """Start from rest: the window holds ``sample`` at every past instant.

        Every filter then has a complete window, so the next push returns no NaN (the
        derivatives of a signal at rest are zero). The sample count is unchanged.
        """
        self._ring.fill(self._sample(sample))
        self._history = self._length

    def push(self, sample: ArrayLike) -> AlignedEstimates:
        """Push the next sample (shape :attr:`channels`) and return the aligned estimates.

        Raises
        ------
        TypeError
            If ``sample`` is not numeric (complex included).
        ValueError
            If it has the wrong shape or a non-finite value; the bank is then unchanged.
        """
        x = sample
        if not (self._vector and type(x) is np.ndarray and x.dtype is _F64
                and x.shape == self._shape and all(-self._limit <= v <= self._limit
                                                   for v in x.tolist())):
            x = self._sample(sample)  # converts, or raises naming the problem
        ring = self._ring
        ring.append(x)
        values = self._matrix.dot(ring.window).reshape(self._out_shape)
        if self._history < self._length:
            self._history += 1
            values[self._need > self._history] = np.nan
        self._count += 1
        return AlignedEstimates(self._t0 + (self._count - 1 - self._lag) / self._fs, values)

    def _sample(self, sample: ArrayLike) -> NDArray[np.float64]:
        x = sample if isinstance(sample, np.ndarray) else np.asarray(sample)
        if x.dtype != np.float64:
            if x.dtype.kind not in "biuf":
                raise TypeError(f"sample must be real numbers, got dtype {x.dtype} "
                                f"({sample!r:.60})")
            x = x.astype(np.float64)
        if x.shape != self._shape:
            raise ValueError(f"sample must have shape {self._shape} (the bank's channels), "
                             f"got {x.shape}")
        if not np.isfinite(x).all():
            raise ValueError(f"sample must be finite, got {x.tolist()!r}")
        check.within_gain("sample", x, self._gain)
        return x.reshape(self._width)


def _channel_shape(channels: int | Sequence[int]) -> tuple[int, ...]:
    if isinstance(channels, numbers.Integral) and not isinstance(channels, bool):
        dims: tuple[Any, ...] = (channels,)
    elif isinstance(channels, Sequence) and not isinstance(channels, str):
        dims = tuple(channels)
    else:
        raise TypeError(f"channels must be an int or a tuple of ints, got {channels!r}")
    return tuple(check.integer(f"channels[{i}]", d, low=1) for i, d in enumerate(dims))
