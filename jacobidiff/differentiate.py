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
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from .bandwidth import MAX_ORDER, MIN_SAMPLES, Band, estimate_band

if TYPE_CHECKING:
    from .filters import FIRFilter
    from .tuning import Design

KINDS: tuple[str, ...] = ("central", "causal")


@dataclass(frozen=True, eq=False)
class Derivative:
    """Result of :func:`differentiate`.

    Attributes
    ----------
    y : ndarray
        The estimates, same shape as the input; ``y[..., i]`` estimates ``x^(order)`` at
        ``t[i]`` (every sample, the edges included).
    t : ndarray
        Instants (s) that ``y`` estimates along the time axis, with the first input sample
        at ``t = 0``: ``i / fs - delay`` (``delay = 0`` for central filters). For a causal
        filter the first ``delay * fs`` estimates precede the record (extrapolations).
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

    y: NDArray[np.float64]
    t: NDArray[np.float64]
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


def differentiate(x: ArrayLike, fs: float, order: int = 1, *, cutoff: float | None = None,
                  kind: Literal["central", "causal"] = "central", axis: int = -1,
                  noise: Any = None, max_delay: float | None = None,
                  reject: Sequence[float] | None = None) -> Derivative:
    """Estimate the ``order``-th derivative of a sampled record, every parameter chosen for it.

    Parameters
    ----------
    x : array_like
        Real samples at rate ``fs`` (units), at least 8 along ``axis``; any number of
        dimensions (every channel gets the same filter).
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
        For a record shorter than 8 samples, non-finite samples, an order outside 0..4, a
        cutoff outside ``(0, fs/2)`` or an unknown kind (the message names the parameter).
    TypeError
        For complex or non-numeric data.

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
    arr = check.signal("x", x, axis=axis, min_length=MIN_SAMPLES)
    if np.iscomplexobj(arr):
        raise TypeError("x must be real, got a complex array")
    axis = axis % arr.ndim
    n = arr.shape[axis]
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
    y = filt.apply(arr, axis=axis, edges="shrink")
    t = np.arange(n) / fs - filt.delay
    return Derivative(y=np.asarray(y), t=t, design=chosen, filter=filt, cutoff=cutoff,
                      band=band, order=order, fs=fs, axis=axis)
