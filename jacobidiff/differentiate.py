"""From data to derivative in one call: :func:`differentiate`.

The call chains the parts of the automatic design:

1. the band: the ``cutoff`` given, or :func:`jacobidiff.bandwidth.estimate_band` of the
   record (the cutoff minimizing the mean square error predicted from the record's Welch
   periodogram; see that module);
2. the signal and noise models of the record below and above that band
   (:func:`jacobidiff.spectra.estimate_spectra`), unless ``noise`` is given;
3. :func:`jacobidiff.design` with every Jacobi parameter free, minimizing the predicted
   mean square error for a record of this length (the window and its edge designs must
   fit), under the ``max_delay`` and ``reject`` constraints;
4. the filter applied with ``edges="shrink"``: the boundary samples are estimated by the
   shorter nested design the automatic design chose (``FIRFilter.with_edges``), so every
   sample has an estimate.

A dask array (or any array type registered with
:func:`jacobidiff._extensions.register_array_adapter`) is differentiated lazily: steps 1 and
2 read only an excerpt of the record into memory (its first :data:`EXCERPT_SAMPLES` samples
along time, every channel), step 3 designs for the whole record length, and step 4 is the
chunked :meth:`~jacobidiff.FIRFilter.apply` of the array itself, so the result is a dask
array and nothing else of the record is read until it is computed.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._extensions import array_adapter
from .bandwidth import MAX_ORDER, MIN_SAMPLES, Band, estimate_band

if TYPE_CHECKING:
    from .filters import FIRFilter
    from .tuning import Design

KINDS: tuple[str, ...] = ("central", "causal")
#: Most samples along time of the excerpt of a dask record that the band and the spectra
#: are estimated from (2**18: 2 MB a channel; the Welch segments are at most 8192 long, so
#: the excerpt averages at least 63 of them). A record this short or shorter is used whole,
#: and then gives exactly the numbers of the in-memory record.
EXCERPT_SAMPLES = 2 ** 18


@dataclass(frozen=True, eq=False)
class Derivative:
    """Result of :func:`differentiate`.

    Attributes
    ----------
    y : ndarray or dask.array.Array
        The estimates, same shape as the input; ``y[..., i]`` estimates ``x^(order)`` at
        ``t[i]`` (every sample, the edges included). A (lazy) dask array for a dask input.
    t : ndarray or dask.array.Array
        Instants (s) that ``y`` estimates along the time axis, with the first input sample
        at ``t = 0``: ``i / fs - delay`` (``delay = 0`` for central filters). For a causal
        filter the first ``delay * fs`` estimates precede the record (extrapolations). A
        lazy dask array, chunked like ``y`` along time, for a dask input.
    design : Design
        The automatic design (filter, parameters, predicted error, runners-up).
    filter : FIRFilter
        The filter applied, with its nested boundary estimator when one was chosen.
    cutoff : float
        The band (Hz) the design was asked for: the given ``cutoff``, or the estimate.
    band : Band or None
        The estimate of the band from the record (``None`` when ``cutoff`` was given).
    order : int
        Derivative order.
    fs : float
        Sampling rate in Hz.
    axis : int
        Time axis of :attr:`y` (non-negative).
    """

    y: Any
    t: Any
    design: Design
    filter: FIRFilter
    cutoff: float
    band: Band | None
    order: int
    fs: float
    axis: int

    @property
    def delay(self) -> float:
        """Delay of the applied filter in seconds."""
        return self.filter.delay


#: Largest magnitude of a sample accepted: the band and spectra estimates sum its square.
MAX_ABS = 1e150

def differentiate(x: ArrayLike, fs: float, order: int = 1, *, cutoff: float | None = None,
                  kind: Literal["central", "causal"] = "central", axis: int = -1,
                  noise: Any = None, max_delay: float | None = None,
                  reject: Sequence[float] | None = None) -> Derivative:
    """Estimate the ``order``-th derivative of a sampled record, every parameter chosen for it.

    Parameters
    ----------
    x : array_like or dask.array.Array
        Real samples at rate ``fs`` (units), at least 8 along ``axis``, ``|x| <= 1e150``;
        any number of dimensions (every channel gets the same filter). A dask array is
        differentiated lazily (see Notes).
    fs : float
        Sampling rate in Hz.
    order : int, default 1
        Derivative order ``0 .. 4`` (``0`` smooths).
    cutoff : float, optional
        Band of the signal in Hz: the ``-3dB`` cutoff asked of the design,
        ``0 < cutoff < fs/2``. When omitted it is estimated from the record
        (:func:`jacobidiff.bandwidth.estimate_band`: the cutoff that minimizes the mean
        square error predicted from the record's periodogram for this order).
    kind : {"central", "causal"}, default "central"
        Central (off-line, zero delay) or causal (on-line, delay ``T xi``) design.
    axis : int, default -1
        Time axis.
    noise : optional
        Noise model: a standard deviation (white noise, units of ``x``), a
        :class:`jacobidiff.spectra.Spectrum`, a ``(f_hz, psd)`` pair or a density callable.
        Default: estimated from the record (the Welch floor above the band, plus any
        line above it).
    max_delay : float, optional
        Largest delay in seconds (causal designs).
    reject : sequence of float, optional
        Frequencies (Hz) at which the filter's response must vanish exactly.

    Returns
    -------
    Derivative
        ``.y`` (estimates), ``.t`` (the instants, s), ``.design``, ``.cutoff``, ...

    Raises
    ------
    ValueError
        For a record shorter than 8 samples, non-finite samples or samples beyond
        :data:`MAX_ABS`, an order outside 0..4, a
        cutoff outside ``(0, fs/2)`` or an unknown kind (the message names the parameter).
        For a dask record, non-finite samples are found only where they are read: in the
        excerpt (at the call) or, elsewhere, when the result is computed.
    TypeError
        For complex or non-numeric data.

    Notes
    -----
    A dask record (of ``n`` samples along ``axis``) is not read into memory. Only its shape
    and dtype are checked at the call; the band and the signal and noise models are
    estimated from its first ``min(n, EXCERPT_SAMPLES)`` samples along ``axis`` (every
    channel; :data:`EXCERPT_SAMPLES` is ``2**18``), which is computed; the design is made
    for ``samples=n``; ``.y`` is the lazy chunked ``filter.apply(x, axis,
    edges="shrink")`` (:mod:`jacobidiff.chunked`) and ``.t`` a lazy ``dask.array.arange``.
    A record no longer than the excerpt gives the in-memory numbers (to rounding). For a
    longer record, pass ``cutoff`` and ``noise`` when the start is not representative of
    the whole (a record that starts at rest, for instance).

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff import differentiate
    >>> t = np.arange(2000) / 1000.0
    >>> rng = np.random.default_rng(0)
    >>> x = np.sin(2 * np.pi * 5 * t) + 0.01 * rng.normal(size=t.size)
    >>> d = differentiate(x, fs=1000.0)
    >>> err = d.y - 2 * np.pi * 5 * np.cos(2 * np.pi * 5 * d.t)
    >>> d.y.shape, bool(np.sqrt(np.mean(err ** 2)) < 0.05 * 2 * np.pi * 5)
    ((2000,), True)
    """
    from .spectra import as_spectrum, estimate_spectra
    from .tuning import design

    fs = check.real("fs", fs, low=0.0, low_open=True)
    order = check.integer("order", order, low=0, high=MAX_ORDER)
    kind = check.choice("kind", kind, KINDS)  # type: ignore[assignment]
    if cutoff is not None:
        cutoff = check.real("cutoff", cutoff, low=0.0, high=fs / 2.0, low_open=True,
                            high_open=True)
    if max_delay is not None:
        max_delay = check.real("max_delay", max_delay, low=0.0)
    lazy = array_adapter(x) is not None
    if lazy:
        arr, n = _excerpt(x, axis)
    else:
        arr = check.signal("x", x, axis=axis, min_length=MIN_SAMPLES)
        n = arr.shape[axis % arr.ndim]
    if np.iscomplexobj(arr):
        raise TypeError("x must be real, got a complex array")
    check.bounded("x", arr, MAX_ABS)  # the spectra sum squares of the samples
    axis = axis % arr.ndim
    noise_model = as_spectrum(noise, "noise")
    band = None
    if cutoff is None:
        band = estimate_band(arr, fs, order, axis=axis)
        cutoff = band.cutoff
    signal_model, estimated_noise = estimate_spectra(arr, fs, cutoff, axis=axis)
    chosen = design(order, cutoff, fs, kind, signal=signal_model,
                    noise=estimated_noise if noise_model is None else noise_model,
                    samples=n, max_delay=max_delay, reject=reject)
    filt = chosen.filter_with_edges
    if lazy:
        import dask.array as da

        y = filt.apply(x, axis=axis, edges="shrink")
        t = da.arange(n, chunks=(y.chunks[axis],)) / fs - filt.delay
    else:
        y = np.asarray(filt.apply(arr, axis=axis, edges="shrink"))
        t = np.arange(n) / fs - filt.delay
    return Derivative(y=y, t=t, design=chosen, filter=filt, cutoff=cutoff,
                      band=band, order=order, fs=fs, axis=axis)


def _excerpt(x: Any, axis: Any) -> tuple[NDArray[np.float64], int]:
    """The first ``EXCERPT_SAMPLES`` samples of a lazy record along ``axis``, in memory, and
    the record's length along ``axis``.

    The shape and dtype of the whole record are checked first (cheap: no sample is read),
    so a wrong axis, a non-numeric or complex dtype or a too short record is reported before
    anything is computed.
    """
    dtype = np.dtype(x.dtype)
    if dtype.kind not in "biufc":
        raise TypeError(f"x must be an array of real numbers, got dtype {dtype}")
    if dtype.kind == "c":
        raise TypeError("x must be real, got a complex array")
    ndim = len(x.shape)
    if ndim == 0:
        raise ValueError("x must have at least one dimension, got a scalar")
    if isinstance(axis, bool) or not isinstance(axis, numbers.Integral):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    if not -ndim <= int(axis) < ndim:
        raise ValueError(f"axis must be in [{-ndim}, {ndim - 1}] for a {ndim}-D x, got {axis}")
    axis = int(axis) % ndim
    length = x.shape[axis]
    if not isinstance(length, numbers.Integral) and math.isnan(length):
        raise ValueError(f"x has an unknown length along the time axis {axis}; call "
                         "x.compute_chunk_sizes() first")
    n = int(length)
    if n < MIN_SAMPLES:
        raise ValueError(f"x needs at least {MIN_SAMPLES} samples along axis {axis}, got {n}")
    keep: list[slice] = [slice(None)] * ndim
    keep[axis] = slice(0, min(n, EXCERPT_SAMPLES))
    excerpt = np.asarray(x[tuple(keep)].compute())
    return check.signal("x", excerpt, axis=axis, min_length=MIN_SAMPLES), n
