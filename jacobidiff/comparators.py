"""Classical differentiators with the same filter protocol (SPEC §8).

Design objects (frozen dataclasses, no signals) whose ``.realize(fs)`` returns a
:class:`~jacobidiff.Filter`:

* :class:`ButterworthDifference` — Butterworth low-pass followed by ``n`` difference
  steps. ``zero_phase=True`` is the source's off-line baseline: forward–backward
  (``sosfiltfilt``) filtering, magnitude ``|H_b|^2``, then ``n`` Euler central
  differences (2.12), ``D(z) = (z - z^-1) / (2 Ts)``. ``zero_phase=False`` is the on-line
  variant: forward filtering then ``n`` backward differences ``(1 - z^-2) / (2 Ts)``.
* :class:`FIRDifference` — linear-phase FIR low-pass (``scipy.signal.firwin``) followed by
  the same differences; an :class:`~jacobidiff.FIRFilter`.
* :class:`SavitzkyGolay` — ``scipy.signal.savgol_coeffs``; an
  :class:`~jacobidiff.FIRFilter` whose ``edges="shrink"`` equals
  ``savgol_filter(mode="interp")``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._extensions import array_adapter
from .filters import EDGE_MODES, Edges, Filter, FIRFilter, TrimmedEstimate


def _central_difference_taps(order: int, fs: float) -> NDArray[np.float64]:
    """Taps (lfilter order) of ``((z - z^-1) / (2 Ts))^n``: ``2n + 1`` taps, lead ``n``."""
    d = np.array([1.0, 0.0, -1.0]) * fs / 2.0
    taps = np.array([1.0])
    for _ in range(order):
        taps = np.convolve(taps, d)
    return taps


def _butter_sos(filter_order: int, cutoff: float, fs: float) -> NDArray[np.float64]:
    from scipy import signal

    return np.asarray(signal.butter(filter_order, cutoff, btype="low", output="sos", fs=fs))


def _sos_response(sos: NDArray[np.float64], f: NDArray[np.float64],
                  fs: float) -> NDArray[np.complex128]:
    from scipy import signal

    _, h = signal.sosfreqz(sos, worN=f, fs=fs)
    return np.asarray(h)


@dataclass(frozen=True)
class ButterworthDifference:
    """Butterworth low-pass plus ``order`` difference steps (the source's baseline).

    Parameters
    ----------
    order : int
        Derivative order ``n >= 0``.
    filter_order : int
        Order ``m >= 1`` of the Butterworth filter of each pass (the forward–backward
        filter has order ``2 m`` and magnitude ``1 / (1 + (f / f_b)^(2m))``).
    cutoff : float
        Butterworth cutoff ``f_b`` in Hz (its own -3 dB point for one pass; the
        differentiator's ``-3dB`` cutoff in the sense of :func:`jacobidiff.cutoff.cutoff`
        is found by :meth:`Filter.cutoff`).
    zero_phase : bool, default True
        Forward–backward filtering and central differences (off-line, delay 0) if true;
        forward filtering and backward differences (on-line) otherwise.

    Examples
    --------
    >>> from jacobidiff import ButterworthDifference
    >>> bw = ButterworthDifference(order=2, filter_order=6, cutoff=8.0).realize(fs=100.0)
    >>> bw.delay, round(bw.cutoff(), 2)
    (0.0, 7.3)
    """

    order: int
    filter_order: int
    cutoff: float
    zero_phase: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", check.integer("order", self.order, low=0))
        object.__setattr__(self, "filter_order",
                           check.integer("filter_order", self.filter_order, low=1))
        object.__setattr__(self, "cutoff",
                           check.real("cutoff", self.cutoff, low=0.0, low_open=True))
        if not isinstance(self.zero_phase, bool):
            raise TypeError(f"zero_phase must be a bool, got {self.zero_phase!r}")

    def realize(self, fs: float) -> ZeroPhaseButterworth | CausalButterworth:
        """Filter at ``fs`` Hz (``cutoff < fs/2`` required)."""
        fs = check.real("fs", fs, low=0.0, low_open=True)
        if not self.cutoff < fs / 2:
            raise ValueError(f"cutoff must be in (0, fs/2) = (0, {fs / 2:g}) Hz, got "
                             f"{self.cutoff!r}")
        if self.zero_phase:
            return ZeroPhaseButterworth(self, fs)
        return CausalButterworth(self, fs)


class _ButterBase(Filter):
    def __init__(self, spec: ButterworthDifference, fs: float) -> None:
        self.spec = spec
        self._fs = fs
        self.sos = _butter_sos(spec.filter_order, spec.cutoff, fs)

    @property
    def fs(self) -> float:
        return self._fs

    @property
    def order(self) -> int:
        return self.spec.order


class ZeroPhaseButterworth(_ButterBase):
    """Forward–backward Butterworth then ``n`` Euler central differences (off-line).

    ``apply`` uses ``scipy.signal.sosfiltfilt`` (its default odd padding) and
    ``np.gradient``-style central differences; ``response`` is the exact response of the
    definition, ``|H_b(e^{j w Ts})|^2 (j sin(w Ts) / Ts)^n``, which ``apply`` realizes away
    from the ends (the forward–backward pass has start-up transients near both ends that no
    finite window bounds). ``delay`` is 0. A dask array is filtered with its time axis
    rechunked to one chunk (exact; the other axes stay chunked, see :mod:`jacobidiff.chunked`).
    """

    @property
    def delay(self) -> float:
        return 0.0

    @property
    def name(self) -> str:
        s = self.spec
        return f"zero-phase Butterworth {s.filter_order}x2 @{s.cutoff:g}Hz + central diff"

    def apply(self, x: ArrayLike, axis: int = -1, edges: Edges = "nan") -> Any:
        """Filter then differentiate along ``axis``.

        ``edges``: ``"nan"`` marks the ``n`` samples at each end where the central
        difference is incomplete; ``"shrink"`` uses the one-sided differences of (2.12)
        there; ``"trim"`` returns a :class:`TrimmedEstimate` without them.
        """
        from scipy import signal

        check.choice("edges", edges, EDGE_MODES)
        adapter = array_adapter(x)
        if adapter is not None:  # dask: exact with the time axis in one chunk
            return adapter.apply(self, x, axis, edges)
        n = self.order
        arr = check.signal("x", x, axis=axis, min_length=max(2 * n + 1, 2))
        y = np.moveaxis(signal.sosfiltfilt(self.sos, arr, axis=axis), axis, -1)
        ts = 1.0 / self._fs
        for _ in range(n):
            y = np.gradient(y, ts, axis=-1, edge_order=1)
        length = y.shape[-1]
        if edges == "trim":
            keep = np.arange(n, length - n)
            return TrimmedEstimate(t=keep / self._fs, y=np.moveaxis(y[..., keep], -1, axis),
                                   samples=keep)
        if edges == "nan" and n:
            y = y.copy()
            y[..., :n] = np.nan
            y[..., length - n:] = np.nan
        return np.moveaxis(y, -1, axis)

    def stream(self, axis: int = -1) -> Any:
        raise NotImplementedError(
            "a zero-phase (forward-backward) Butterworth filter needs the whole signal and "
            "cannot run chunk by chunk; use ButterworthDifference(..., zero_phase=False) for "
            "on-line filtering")

    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """``|H_b|^2 (j sin(w Ts) / Ts)^n`` at ``f_hz`` (Hz)."""
        f = np.asarray(f_hz, dtype=float)
        hb = _sos_response(self.sos, f.ravel(), self._fs).reshape(f.shape)
        d = 1j * np.sin(2 * np.pi * f / self._fs) * self._fs
        return np.asarray(np.abs(hb) ** 2 * d ** self.order)


class CausalButterworth(_ButterBase):
    """Forward Butterworth then ``n`` backward differences ``(1 - z^-2) / (2 Ts)`` (on-line).

    ``delay`` is ``n / fs`` (each difference is centred one sample back) plus the
    Butterworth group delay at 0 Hz; the phase is not linear, so the delay holds only at
    low frequency. ``edges="nan"`` marks the first ``2 n`` samples (incomplete differences);
    the filter starts from rest, so its start-up transient remains. ``"shrink"`` is not
    available. A dask array is filtered with its time axis in one chunk (exact).
    """

    @property
    def delay(self) -> float:
        from scipy import signal

        f0 = self._fs * 1e-6
        sos = self.sos
        gd = 0.0
        for sec in sos:  # group delay of each section at a tiny frequency
            _, g = signal.group_delay((sec[:3], sec[3:]), w=[f0], fs=self._fs)
            gd += float(g[0])
        return (gd + self.order) / self._fs

    @property
    def name(self) -> str:
        s = self.spec
        return f"causal Butterworth {s.filter_order} @{s.cutoff:g}Hz + backward diff"

    def _diff_taps(self) -> NDArray[np.float64]:
        return _central_difference_taps(self.order, self._fs)  # same taps, used causally

    def apply(self, x: ArrayLike, axis: int = -1, edges: Edges = "nan") -> Any:
        """Filter (from rest) then differentiate along ``axis``; see the class docstring."""
        from scipy import signal

        check.choice("edges", edges, EDGE_MODES)
        if edges == "shrink":
            raise ValueError("edges='shrink' is not available for a causal Butterworth "
                             "comparator (an IIR filter has no boundary kernels); use 'nan' "
                             "or 'trim'")
        adapter = array_adapter(x)
        if adapter is not None:  # dask: exact with the time axis in one chunk
            return adapter.apply(self, x, axis, edges)
        arr = check.signal("x", x, axis=axis)
        y = signal.sosfilt(self.sos, arr, axis=axis)
        y = np.moveaxis(signal.lfilter(self._diff_taps(), [1.0], y, axis=axis), axis, -1)
        skip = min(2 * self.order, y.shape[-1])
        if edges == "trim":
            keep = np.arange(skip, y.shape[-1])
            return TrimmedEstimate(t=keep / self._fs - self.delay,
                                   y=np.moveaxis(y[..., keep], -1, axis), samples=keep)
        y = y.copy()
        y[..., :skip] = np.nan
        return np.moveaxis(y, -1, axis)

    def stream(self, axis: int = -1) -> ButterworthStream:
        """Chunk-by-chunk filtering with the same numbers as :meth:`apply`."""
        return ButterworthStream(self, axis)

    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """``H_b(e^{j w Ts}) ((1 - e^{-2 j w Ts}) / (2 Ts))^n`` at ``f_hz`` (Hz)."""
        f = np.asarray(f_hz, dtype=float)
        hb = _sos_response(self.sos, f.ravel(), self._fs).reshape(f.shape)
        z1 = np.exp(-2j * np.pi * f / self._fs)
        return np.asarray(hb * ((1 - z1 ** 2) * self._fs / 2) ** self.order)


class ButterworthStream:
    """State of a :class:`CausalButterworth` between chunks (``push``)."""

    def __init__(self, filt: CausalButterworth, axis: int = -1) -> None:
        self._f = filt
        self._axis = axis
        self._zi: NDArray[np.float64] | None = None
        self._zd: NDArray[np.float64] | None = None
        self._seen = 0

    def push(self, chunk: ArrayLike) -> NDArray[np.float64]:
        """Filter the next samples; the outputs equal the matching part of ``apply``."""
        from scipy import signal

        arr = np.moveaxis(check.signal("chunk", chunk, axis=self._axis, min_length=0),
                          self._axis, -1)
        f = self._f
        taps = f._diff_taps()
        if self._zi is None:
            self._zi = np.zeros((f.sos.shape[0], *arr.shape[:-1], 2))
            self._zd = np.zeros((*arr.shape[:-1], taps.size - 1))
        y, self._zi = signal.sosfilt(f.sos, arr, axis=-1, zi=self._zi)
        if taps.size > 1:
            y, self._zd = signal.lfilter(taps, [1.0], y, axis=-1, zi=self._zd)
        else:
            y = y * taps[0]
        skip = max(0, min(arr.shape[-1], 2 * f.order - self._seen))
        y = np.array(y, dtype=float)
        y[..., :skip] = np.nan
        self._seen += arr.shape[-1]
        return np.moveaxis(y, -1, self._axis)


@dataclass(frozen=True)
class FIRDifference:
    """Linear-phase FIR low-pass (``firwin``) followed by ``order`` difference steps.

    Parameters
    ----------
    order : int
        Derivative order ``n >= 0``.
    numtaps : int
        Length ``N_f`` of the low-pass (delay ``(N_f - 1) / (2 fs)``).
    cutoff : float
        Cutoff of ``firwin`` in Hz (its -6 dB point).
    window : str, default "hamming"
        Window passed to ``firwin``.
    central : bool, default False
        ``False``: causal, backward differences ``(1 - z^-2) / (2 Ts)``, delay
        ``(N_f - 1) / (2 fs) + n / fs``. ``True``: centred on the estimate (off-line,
        central differences, delay 0; needs an odd ``numtaps``).
    """

    order: int
    numtaps: int
    cutoff: float
    window: str = "hamming"
    central: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", check.integer("order", self.order, low=0))
        object.__setattr__(self, "numtaps", check.integer("numtaps", self.numtaps, low=1))
        object.__setattr__(self, "cutoff",
                           check.real("cutoff", self.cutoff, low=0.0, low_open=True))
        if self.central and self.numtaps % 2 == 0:
            raise ValueError(f"numtaps must be odd for a central FIR differentiator, got "
                             f"{self.numtaps}")

    def realize(self, fs: float) -> FIRFilter:
        """The combined taps as an :class:`~jacobidiff.FIRFilter` at ``fs`` Hz."""
        from scipy import signal

        fs = check.real("fs", fs, low=0.0, low_open=True)
        if not self.cutoff < fs / 2:
            raise ValueError(f"cutoff must be in (0, fs/2) = (0, {fs / 2:g}) Hz, got "
                             f"{self.cutoff!r}")
        low = signal.firwin(self.numtaps, self.cutoff, window=self.window, fs=fs)
        taps = np.convolve(low, _central_difference_taps(self.order, fs))
        lag = (self.numtaps - 1) / 2 + self.order
        kind = "central" if self.central else "causal"
        label = (f"FIR {self.numtaps} taps @{self.cutoff:g}Hz + {kind} diff"
                 if self.order else f"FIR {self.numtaps} taps @{self.cutoff:g}Hz")
        if self.central:
            return FIRFilter(taps, fs, self.order, 0.0, lead=int(lag), label=label)
        return FIRFilter(taps, fs, self.order, lag / fs, label=label)


@dataclass(frozen=True)
class SavitzkyGolay:
    """Savitzky–Golay differentiator: least-squares polynomial fit on a sliding window.

    Parameters
    ----------
    order : int
        Derivative order ``n >= 0`` (``deriv`` of scipy).
    window_length : int
        Number of samples in the window (odd when ``pos`` is None).
    polyorder : int
        Degree of the fitted polynomial, ``order <= polyorder < window_length``.
    pos : int, optional
        Window index of the estimated sample (0 = oldest); default the centre (off-line,
        delay 0). ``pos = window_length - 1`` gives the causal end-point estimate.

    Examples
    --------
    >>> from jacobidiff import SavitzkyGolay
    >>> sg = SavitzkyGolay(order=1, window_length=21, polyorder=3).realize(fs=100.0)
    >>> sg.lead, sg.exactness_degree
    (10, 4)
    """

    order: int
    window_length: int
    polyorder: int
    pos: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "window_length",
                           check.integer("window_length", self.window_length, low=1))
        object.__setattr__(self, "polyorder", check.integer(
            "polyorder", self.polyorder, low=0, high=self.window_length - 1))
        object.__setattr__(self, "order",
                           check.integer("order", self.order, low=0, high=self.polyorder))
        if self.pos is None:
            if self.window_length % 2 == 0:
                raise ValueError(f"window_length must be odd for a centred Savitzky-Golay "
                                 f"filter, got {self.window_length}; or pass pos")
        else:
            object.__setattr__(self, "pos", check.integer("pos", self.pos, low=0,
                                                          high=self.window_length - 1))

    def realize(self, fs: float) -> FIRFilter:
        """Taps ``savgol_coeffs(..., deriv=order, delta=1/fs, use="conv")`` at ``fs`` Hz.

        The filter has ``lead = window_length - 1 - pos`` and delay 0, and boundary
        kernels (uniformly weighted polynomial fits at the shifted instant), so
        ``apply(x, edges="shrink")`` equals ``savgol_filter(x, ..., mode="interp")``.
        """
        from scipy import signal

        from .discretization import WeightedFit

        fs = check.real("fs", fs, low=0.0, low_open=True)
        wl, po, n = self.window_length, self.polyorder, self.order
        pos = wl // 2 if self.pos is None else self.pos
        taps = signal.savgol_coeffs(wl, po, deriv=n, delta=1.0 / fs, pos=pos, use="conv")
        edge_fit = WeightedFit(np.ones(wl), n, po, fs)
        label = f"Savitzky-Golay {wl} samples deg {po}"
        return FIRFilter(taps, fs, n, 0.0, lead=wl - 1 - pos, edge_fit=edge_fit,
                         label=label)
