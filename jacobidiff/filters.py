"""The filter protocol every consumer relies on, and its FIR implementation.

Alignment convention (used everywhere in the project): the output sample ``y[i]``
of :meth:`Filter.apply` estimates ``x^(order)`` at the instant ``t_i - delay``,
where ``t_i`` is the time of input sample ``i`` and ``delay`` is in seconds.
A causal filter uses samples up to ``i``; a filter with ``lead > 0`` (central
differentiators) also uses ``lead`` future samples, ``i + 1 .. i + lead``.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._convolution import aligned_convolve
from ._extensions import ArrayAdapter as ArrayAdapter  # re-exported for adapters
from ._extensions import array_adapter, extension
from ._extensions import register_array_adapter as register_array_adapter
from ._extensions import register_filter_extension as register_filter_extension
from .moments import exactness_degree as _exactness_degree
from .streaming import FIRStream

if TYPE_CHECKING:
    import control
    from scipy import signal as _signal

    from .frequency import FrequencyResponse

Edges = Literal["nan", "shrink", "trim"]
EDGE_MODES: tuple[str, ...] = ("nan", "shrink", "trim")

#: Largest taps x frequencies product evaluated with an explicit phasor matrix.
_PHASOR_MATRIX_MAX = 4_000_000


class EdgeFit(Protocol):
    """Boundary estimator for ``edges="shrink"``, e.g. a ``WeightedFit``.

    ``estimate(windows, lags)`` takes full windows (last axis: ``ntaps`` samples, newest
    first) and returns, for each lag (samples before the newest sample), the estimate of the
    same derivative with the same exactness degree, shape ``windows.shape[:-1] + (nlags,)``.
    """

    def estimate(self, windows: NDArray[np.float64], lags: ArrayLike) -> NDArray[np.float64]:
        """Estimates at ``lags`` from each full window."""
        ...


class TrimmedEstimate(NamedTuple):
    """Result of ``apply(..., edges="trim")``: only samples with a complete window.

    Attributes
    ----------
    t : ndarray
        Instants (s, with the first input sample at ``t = 0``) that ``y`` estimates,
        i.e. ``index / fs - delay``.
    y : ndarray
        The estimates; the time axis has length ``len(t)``.
    samples : ndarray
        Output sample indices ``i`` kept (as in ``apply(x)[..., samples]``).
    """

    t: NDArray[np.float64]
    y: NDArray[Any]
    samples: NDArray[np.intp]


class Filter(abc.ABC):
    """Protocol of every filter of the project (FIR, IIR, zero-phase comparators).

    Subclasses implement :attr:`fs`, :attr:`order`, :attr:`delay`, :meth:`apply`,
    :meth:`stream` and :meth:`response`; analysis methods are shared.
    """

    @property
    @abc.abstractmethod
    def fs(self) -> float:
        """Sampling rate in Hz."""

    @property
    @abc.abstractmethod
    def order(self) -> int:
        """Derivative order ``n`` estimated (``0`` for a smoothing filter)."""

    @property
    @abc.abstractmethod
    def delay(self) -> float:
        """Seconds between an output sample's time stamp and the instant it estimates."""

    @abc.abstractmethod
    def apply(self, x: ArrayLike, axis: int = -1, edges: Edges = "nan") -> Any:
        """Filter ``x`` along ``axis``; see the concrete class."""

    @abc.abstractmethod
    def stream(self, axis: int = -1) -> Any:
        """Return a stateful object that filters chunk by chunk (``push``)."""

    @abc.abstractmethod
    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """Complex frequency response, as applied (output aligned as :meth:`apply`)."""

    @property
    def name(self) -> str:
        """Short human-readable label used in plots and tables."""
        return type(self).__name__

    def frequency_response(self, f_hz: ArrayLike) -> FrequencyResponse:
        """Frequency response on ``f_hz`` (Hz) as a :class:`~jacobidiff.FrequencyResponse`.

        ``.complex`` is ``H(e^{j 2 pi f / fs})`` of the filter as applied: for a filter
        with ``lead`` future samples the factor ``e^{+j w lead Ts}`` is included, so a
        central differentiator is zero-phase (real for even orders, imaginary for odd).
        """
        from .frequency import FrequencyResponse

        f = np.asarray(f_hz, dtype=float)
        return FrequencyResponse(f_hz=f, complex=self.response(f), fs=self.fs,
                                 order=self.order, delay=self.delay, label=self.name)

    def cutoff(self, definition: str = "-3dB") -> float:
        """Cutoff frequency in Hz; the same as :func:`jacobidiff.cutoff.cutoff` (``cutoff(f)``),
        which implements it and lists the definitions."""
        return extension("cutoff")(self, definition=definition)

    def error_bounds(self) -> Any:
        """Noise, truncation and delay bounds; the same as
        :func:`jacobidiff.bounds.error_bounds` (``error_bounds(f)``), which implements it."""
        return extension("error_bounds")(self)


@dataclass(frozen=True, eq=False)
class FIRFilter(Filter):
    """A finite impulse response filter with known alignment and exactness.

    Parameters
    ----------
    taps : array_like
        Coefficients in scipy ``lfilter`` order: ``y[i] = sum_k taps[k] x[i + lead - k]``.
        Real or complex.
    fs : float
        Sampling rate in Hz.
    order : int
        Derivative order ``n`` the filter estimates.
    delay : float
        Seconds between output time stamp ``t_i`` and the instant it estimates
        (``t_i - delay``). May be a fraction of a sample, zero, or negative.
    lead : int, default 0
        Number of future samples used (``0`` for causal filters).
    exactness_degree : int, optional
        Largest polynomial degree reproduced exactly. Computed from the taps (moment
        conditions at ``tol=1e-9``) when not given.
    edge_fit : EdgeFit, optional
        Boundary estimator for ``edges="shrink"``; designs of this package set it.
    label : str, optional
        Name used in plots and tables.
    design : object, optional
        The design object the filter was realized from (``CausalJacobi``, ...), if any;
        analyses that need the continuous kernel (e.g. the asymptotic cutoff) use it.
    """

    taps: NDArray[Any]
    fs_hz: float
    derivative_order: int
    delay_s: float
    lead: int = 0
    degree: int | None = None
    edge_fit: EdgeFit | None = None
    label: str | None = None
    design: Any = None

    def __init__(self, taps: ArrayLike, fs: float, order: int, delay: float, *, lead: int = 0,
                 exactness_degree: int | None = None, edge_fit: EdgeFit | None = None,
                 label: str | None = None, design: Any = None) -> None:
        h = np.array(taps)
        if h.ndim != 1 or h.size == 0:
            raise ValueError(f"taps must be a non-empty 1-D array, got shape {h.shape}")
        if not (np.issubdtype(h.dtype, np.floating) or np.issubdtype(h.dtype, np.complexfloating)
                or np.issubdtype(h.dtype, np.integer)):
            raise TypeError(f"taps must be numeric, got dtype {h.dtype}")
        h = h.astype(np.complex128 if np.iscomplexobj(h) else np.float64)
        if not np.all(np.isfinite(h)):
            raise ValueError("taps must be finite")
        h.setflags(write=False)
        fs_v = check.real("fs", fs, low=0.0, low_open=True)
        lead_v = check.integer("lead", lead, low=0, high=h.size - 1)
        order_v = check.integer("order", order, low=0)
        delay_v = check.real("delay", delay)
        if exactness_degree is None and not np.iscomplexobj(h):
            exactness_degree = _exactness_degree(h, fs_v, order_v, lead_v + delay_v * fs_v)
        object.__setattr__(self, "taps", h)
        object.__setattr__(self, "fs_hz", fs_v)
        object.__setattr__(self, "derivative_order", order_v)
        object.__setattr__(self, "delay_s", delay_v)
        object.__setattr__(self, "lead", lead_v)
        object.__setattr__(self, "degree", exactness_degree)
        object.__setattr__(self, "edge_fit", edge_fit)
        object.__setattr__(self, "label", label)
        object.__setattr__(self, "design", design)

    # --- protocol -------------------------------------------------------------------
    @property
    def fs(self) -> float:
        """Sampling rate in Hz."""
        return self.fs_hz

    @property
    def order(self) -> int:
        """Derivative order ``n``."""
        return self.derivative_order

    @property
    def delay(self) -> float:
        """Seconds between an output's time stamp and the instant it estimates."""
        return self.delay_s

    @property
    def exactness_degree(self) -> int | None:
        """Largest polynomial degree the taps reproduce exactly (``None`` if unknown)."""
        return self.degree

    @property
    def name(self) -> str:
        return self.label or f"FIR ({self.taps.size} taps)"

    @property
    def ntaps(self) -> int:
        """Number of taps (window of ``ntaps - 1`` sampling intervals)."""
        return int(self.taps.size)

    @property
    def lag_samples(self) -> float:
        """Position (samples before the newest sample of the window) of the estimated instant."""
        return self.lead + self.delay_s * self.fs_hz

    def apply(self, x: ArrayLike, axis: int = -1, edges: Edges = "nan") -> Any:
        """Filter ``x`` along ``axis``.

        Parameters
        ----------
        x : array_like
            Finite samples at rate :attr:`fs`; any number of dimensions.
        axis : int, default -1
            Time axis.
        edges : {"nan", "shrink", "trim"}, default "nan"
            ``"nan"``: same shape as ``x``; samples whose window is incomplete are NaN.
            ``"shrink"``: same shape, every sample estimated; where the regular window
            is incomplete, the first (or last) full window is used with a one-sided
            kernel of the same exactness degree evaluated at the right instant (for a
            causal filter the first ``delay * fs`` outputs are then extrapolations).
            ``"trim"``: a :class:`TrimmedEstimate` with only complete windows and the
            instants they estimate.

        Returns
        -------
        ndarray or TrimmedEstimate
            ``y[..., i]`` estimates ``x^(order)`` at ``t_i - delay``.
        """
        check.choice("edges", edges, EDGE_MODES)
        adapter = array_adapter(x)
        if adapter is not None:
            return adapter.apply(self, x, axis, edges)
        arr = check.signal("x", x, axis=axis)
        check.within_gain("x", arr, float(np.sum(np.abs(self.taps))))
        length = arr.shape[axis]
        first = self.ntaps - 1 - self.lead  # first output with a complete window
        stop = max(first, length - self.lead)  # one past the last one
        out = aligned_convolve(arr, self.taps, self.lead, axis)
        if edges == "trim":
            index = np.arange(first, stop)
            keep = [slice(None)] * arr.ndim
            keep[axis] = slice(first, stop)
            return TrimmedEstimate(t=index / self.fs_hz - self.delay_s, y=out[tuple(keep)],
                                   samples=index)
        head = [slice(None)] * arr.ndim
        head[axis] = slice(0, min(first, length))
        out[tuple(head)] = np.nan
        tail = [slice(None)] * arr.ndim
        tail[axis] = slice(stop, length)
        out[tuple(tail)] = np.nan
        if edges == "shrink":
            self._fill_edges(arr, out, axis, length)
        return out

    def _fill_edges(self, x: NDArray, out: NDArray, axis: int, length: int) -> None:
        if self.edge_fit is None:
            raise ValueError(f"edges='shrink' needs boundary kernels; {self.name} has none "
                             "(use a filter realized by a jacobidiff design, or edges='nan')")
        k = self.ntaps - 1
        if length < self.ntaps:
            raise ValueError(f"edges='shrink' needs at least {self.ntaps} samples along axis "
                             f"{axis}, got {length}")
        first, last = k - self.lead, length - 1 - self.lead  # outputs with a full window
        delay_samples = self.lag_samples - self.lead
        xm = np.moveaxis(x, axis, -1)
        om = np.moveaxis(out, axis, -1)
        head = np.arange(0, min(first, length))
        if head.size:
            # first full window: samples 0..k, newest at k; output i estimates i - delay
            om[..., head] = self.edge_fit.estimate(xm[..., k::-1], k - head + delay_samples)
        tail = np.arange(max(last + 1, head.size), length)
        if tail.size:
            newest = length - 1
            window = xm[..., newest - k:][..., ::-1]
            om[..., tail] = self.edge_fit.estimate(window, newest - tail + delay_samples)

    def with_edges(self, inner: FIRFilter) -> FIRFilter:
        """The same filter, with ``edges="shrink"`` estimates taken from ``inner``.

        Where the window of this filter is incomplete, the estimate is ``inner``'s:
        from its complete windows where they exist, from its own boundary kernels in its
        (shorter) edge zone. Interior outputs are unchanged. The result is exact for
        polynomials up to the smaller of the two exactness degrees at every sample.

        Parameters
        ----------
        inner : FIRFilter
            A shorter centred filter of the same order and rate with boundary kernels,
            typically a lower-``q`` design tuned to the same cutoff
            (:class:`jacobidiff.edges.NestedEdges`).

        Examples
        --------
        >>> import numpy as np
        >>> from jacobidiff import design
        >>> long = design(order=2, cutoff=25, fs=1000, kind="central", kappa=1, mu=1,
        ...               q=20).filter
        >>> short = design(order=2, cutoff=25, fs=1000, kind="central", kappa=2, mu=2,
        ...                q=2).filter
        >>> f = long.with_edges(short)
        >>> x = np.sin(2 * np.pi * 3 * np.arange(1000) / 1000)
        >>> bool(np.array_equal(f.apply(x)[150:-150], long.apply(x)[150:-150]))
        True
        >>> bool(np.allclose(f.apply(x, edges="shrink")[:30], short.apply(x, edges="shrink")[:30]))
        True
        """
        from .edges import NestedEdges

        if not isinstance(inner, FIRFilter):
            raise TypeError(f"inner must be an FIRFilter, got {type(inner).__name__}")
        label = f"{self.name}, edges by {inner.name}"
        return FIRFilter(self.taps, self.fs, self.order, self.delay, lead=self.lead,
                         exactness_degree=self.degree, edge_fit=NestedEdges(self, inner),
                         label=label, design=self.design)

    def stream(self, axis: int = -1) -> FIRStream:
        """Return a :class:`~jacobidiff.streaming.FIRStream` that filters chunk by chunk
        like ``apply(x)``."""
        return FIRStream(self, axis)

    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """``sum_k h_k e^{-j w (k - lead) Ts}`` with ``w = 2 pi f``; ``f_hz`` in Hz."""
        f = np.asarray(f_hz, dtype=float)
        w = (2.0 * np.pi / self.fs_hz) * f.ravel()
        if self.ntaps * w.size <= _PHASOR_MATRIX_MAX:
            phasors = np.exp(-1j * np.multiply.outer(w, np.arange(self.ntaps)))
            h_of_w = np.einsum("fk,k->f", phasors, self.taps)
        else:
            # Horner's scheme in z^-1: O(ntaps * nfreq) without the phasor matrix; rounding
            # stays near eps * ntaps * sum|h| because |z| = 1.
            z_inv = np.exp(-1j * w)
            h_of_w = np.full(w.shape, self.taps[-1], dtype=np.complex128)
            for coef in self.taps[-2::-1]:
                h_of_w *= z_inv
                h_of_w += coef
        h_of_w *= np.exp(1j * w * self.lead)
        return np.asarray(h_of_w.reshape(f.shape))

    # --- exports --------------------------------------------------------------------
    def export(self, format: str, *args: Any, **options: Any) -> Any:
        """Deployable representation of this filter (C, CMSIS-DSP, JSON, NPZ, CSV).

        Implemented by :func:`jacobidiff.export.export_filter`; see it for the formats
        and options.
        """
        return extension("export")(self, format, *args, **options)

    def quantize(self, dtype: str, *args: Any, **options: Any) -> Any:
        """Quantized taps (``float32``, ``q15``, ``q31``) and their analysis.

        Implemented by :func:`jacobidiff.fixedpoint.quantize`; see it for the options.
        """
        return extension("quantize")(self, dtype, *args, **options)

    def to_dlti(self) -> _signal.dlti:
        """Causal realization as :class:`scipy.signal.dlti` (``dt = 1/fs``).

        The realization is causal: for ``lead > 0`` its output lags :meth:`apply` by
        ``lead`` samples.
        """
        import warnings

        from scipy import signal

        den = np.zeros(self.ntaps)
        den[0] = 1.0
        with warnings.catch_warnings():
            # leading zero taps (a kernel vanishing at the newest end) are exact, not noise
            warnings.simplefilter("ignore", signal.BadCoefficients)
            return signal.dlti(self.taps, den, dt=1.0 / self.fs_hz)

    def to_control(self) -> control.TransferFunction:
        """Causal realization as a python-control ``TransferFunction``.

        ``H(z) = (h_0 z^K + h_1 z^(K-1) + ... + h_K) / z^K`` with ``K = ntaps - 1`` and
        ``dt = 1/fs``. For ``lead > 0`` its response is ``frequency_response`` times
        ``e^{-j w lead Ts}`` (the causal version of a non-causal filter).
        """
        import control

        den = np.zeros(self.ntaps)
        den[0] = 1.0
        return control.tf(self.taps.tolist(), den.tolist(), 1.0 / self.fs_hz)
