"""The band of a noisy record, estimated from its own spectrum (the cutoff of ``differentiate``).

Why this band: for an ideal band-limited differentiator ``H = (j w)^n 1[w < w_c]`` the mean
square error is ``int_{w > w_c} w^(2n) S_x + int_{w < w_c} w^(2n) S_w``; its derivative in
``w_c`` vanishes where ``S_x(w_c) = S_w(w_c)``, whatever the order n: the cutoff to aim at
is where the signal's spectrum sinks into the noise floor. A real filter has a transition
band, so the cutoff is chosen by minimizing the mean square error of SPEC §11 for a
reference filter shape, with the signal and noise spectra read from the record.

How it is found (:func:`estimate_band`):

1. Welch periodogram of the record (Hann segments of about a quarter of the record, 50 %
   overlap, linear trend removed per segment), averaged over every non-time axis; when the
   band found in step 4 spans fewer than 8 bins, once more with a single segment of the
   whole record (finer resolution, so a narrow low band is not smeared by the window).
2. The noise floor: the median of the periodogram over ``[fs/4, fs/2]``, divided by the
   median of its chi-square law so that it estimates the mean of white noise.
3. The signal bins: those whose periodogram exceeds the floor by more than white noise
   would at a false-alarm rate of 5 % over all bins (Bonferroni bound on the chi-square
   law of a Welch average).
4. The band edge: the highest signal bin reached from the strongest one without an empty
   gap of more than two octaves (a ratio of 4: odd harmonics 1, 3, 5, ... stay in the
   band). Lines isolated further above the band (a 200 Hz vibration over a 15 Hz signal)
   are treated as disturbances, not signal.
5. The cutoff: the signal spectrum is the periodogram minus the floor (clipped at zero)
   up to the band edge, zero above; the noise is white at the floor. For cutoffs ``f_c``
   on a geometric grid over ``[2 fs / n_samples, 0.45 fs]`` the mean square error

       sum_f (2 pi f)^(2n) [ (A(f / f_c) - 1)^2 S_x(f) + A(f / f_c)^2 S_w ] df

   is evaluated with ``A`` the normalized amplitude of the reference design (central
   Jacobi, ``kappa = mu = 2``, ``q = 8``, exact rule) as a function of ``f / f_c``; the
   minimizer is returned. It is not the ``-3dB`` point of the spectrum: a line at 15 Hz
   asks for a cutoff above 15 Hz, a spectrum decaying into the noise for one near the
   crossing.

The measured performance on the benchmark signals is in ``docs/automatic-design.md``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check

#: Fewest samples :func:`estimate_band` accepts.
MIN_SAMPLES = 8
#: Highest derivative order.
MAX_ORDER = 4
#: (kappa = mu, q) of the central design whose response shape scores the cutoffs.
REFERENCE = (2.0, 8)
#: Frequency ratio of an empty gap that ends the band (two octaves).
GAP = 4.0
#: A band narrower than this many periodogram bins is re-estimated with one long segment.
_MIN_BAND_BINS = 8


@dataclass(frozen=True)
class Band:
    """The band of a record, estimated by :func:`estimate_band`.

    Attributes
    ----------
    cutoff : float
        Recommended ``-3dB`` cutoff in Hz: the one minimizing the estimated mean square
        error of the reference design (module documentation, step 5).
    edge : float
        Upper edge (Hz) of the signal band: the highest frequency whose periodogram bin
        stands above the noise floor, reached without a gap of two octaves.
    noise_psd : float
        One-sided noise floor (units² / Hz) above the band.
    noise_sigma : float
        Standard deviation of white noise with that floor, ``sqrt(noise_psd * fs / 2)``.
    f : ndarray
        Frequencies (Hz) of the periodogram.
    psd : ndarray
        One-sided Welch periodogram (units² / Hz), averaged over the non-time axes.
    threshold : float
        Level (units² / Hz) above which a bin counts as signal.
    fs : float
        Sampling rate in Hz.
    """

    cutoff: float
    edge: float
    noise_psd: float
    noise_sigma: float
    f: NDArray[np.float64]
    psd: NDArray[np.float64]
    threshold: float
    fs: float


def _segment_length(n: int) -> int:
    return int(min(n, max(MIN_SAMPLES, 2 ** round(math.log2(max(n / 4.0, 1.0))))))


@dataclass(frozen=True)
class _Spectrum:
    f: NDArray[np.float64]
    psd: NDArray[np.float64]
    floor: float
    threshold: float
    edge: float
    resolution: float


def _spectrum(series: NDArray[np.float64], fs: float, nperseg: int,
              false_alarm: float) -> _Spectrum:
    from scipy import signal, stats

    n = series.shape[-1]
    f, p = signal.welch(series, fs=fs, window="hann", nperseg=nperseg,
                        noverlap=nperseg // 2, detrend="linear", axis=-1)
    psd = np.mean(p, axis=0)
    # equivalent degrees of freedom of a Hann Welch average with 50 % overlap (each extra
    # overlapped segment adds about 0.9 of an independent one)
    step = max(nperseg - nperseg // 2, 1)
    segments = max(1, 1 + (n - nperseg) // step)
    dof = 2.0 * (1.0 + 0.9 * (segments - 1)) * series.shape[0]
    upper = f >= fs / 4.0
    if np.count_nonzero(upper) < 2:
        upper = f >= f[len(f) // 2]
    floor = float(np.median(psd[upper]) / (stats.chi2.median(dof) / dof))
    floor = max(floor, np.finfo(float).tiny)
    bins = np.arange(1, len(f))  # bin 0 (the mean) is removed by the detrend
    threshold = floor * float(stats.chi2.isf(false_alarm / max(len(bins), 1), dof) / dof)
    resolution = fs / nperseg
    significant = bins[psd[bins] > threshold]
    if significant.size == 0:
        edge = resolution
    else:
        # walk up from the strongest signal bin, so a stray low bin cannot end the band
        last = significant[np.argmax(psd[significant])]
        for k in significant[significant > last]:
            if f[k] > GAP * f[last] + resolution:
                break
            last = k
        edge = float(f[last]) + resolution / 2.0
    return _Spectrum(f=f, psd=psd, floor=floor, threshold=threshold, edge=edge,
                     resolution=resolution)


@functools.lru_cache(maxsize=8)
def _reference_shape(order: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Normalized amplitude ``A(f) / A(0)`` of the reference design against ``f / cutoff``."""
    from .tuning import design

    d = design(order, 10.0, 1000.0, "central", kappa=REFERENCE[0], mu=REFERENCE[0],
               q=REFERENCE[1])
    ratio = np.linspace(0.0, 50.0, 5001)
    ratio[0] = 1e-3  # A(0+): the division by (j w)^n is ill-conditioned at w = 0 itself
    f = ratio * d.cutoff
    amp = np.real(d.filter.response(f) / (2j * np.pi * f) ** order)
    ratio[0] = 0.0
    return ratio, amp / amp[0]


def _best_cutoff(spec: _Spectrum, order: int, fs: float, n: int) -> float:
    f = spec.f
    df = f[1] - f[0]
    signal_psd = np.clip(spec.psd - spec.floor, 0.0, None)
    signal_psd[f > spec.edge + 2.0 * spec.resolution] = 0.0  # lines beyond the band
    weight = (2.0 * np.pi * f) ** (2 * order) * df
    ratio, amp = _reference_shape(order)
    low, high = min(2.0 * fs / n, 0.45 * fs), 0.45 * fs
    grid = np.geomspace(low, high, 240)
    a = np.interp(f[None, :] / grid[:, None], ratio, amp, right=0.0)
    mse = np.sum(((a - 1.0) ** 2 * signal_psd + a ** 2 * spec.floor) * weight, axis=1)
    return float(grid[int(np.argmin(mse))])


def estimate_band(x: ArrayLike, fs: float, order: int = 1, *, axis: int = -1,
                  false_alarm: float = 0.05) -> Band:
    """Estimate the signal band of a noisy, uniformly sampled record.

    Parameters
    ----------
    x : array_like
        Real samples at rate ``fs``, at least 8 along ``axis``; several channels (any other
        axes) share one band.
    fs : float
        Sampling rate in Hz.
    axis : int, default -1
        Time axis.
    order : int, default 1
        Derivative order ``0 .. 4`` the cutoff is chosen for.
    false_alarm : float, default 0.05
        Probability that white noise alone puts a bin above the threshold anywhere in the
        spectrum, in ``(0, 1)``.

    Returns
    -------
    Band

    Raises
    ------
    ValueError
        For a record shorter than 8 samples, non-finite samples, or parameters out of range.

    Notes
    -----
    The method (see the module documentation) locates where the periodogram meets the noise
    floor, the crossing that minimizes the mean square error of an ideal band-limited
    differentiator of any order. It assumes the noise is white above ``fs/4`` and the signal
    occupies a low band; a line isolated more than two octaves above the band is not counted.

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff.bandwidth import estimate_band
    >>> t = np.arange(5000) / 1000.0
    >>> x = np.sin(2 * np.pi * 4 * t) + np.sin(2 * np.pi * 15 * t)
    >>> x = x + np.random.default_rng(0).normal(scale=0.1, size=t.size)
    >>> b = estimate_band(x, fs=1000.0)
    >>> 15 < b.edge < 20, round(b.cutoff, 1), round(b.noise_sigma, 2)
    (True, 23.8, 0.1)
    """
    fs = check.real("fs", fs, low=0.0, low_open=True)
    order = check.integer("order", order, low=0, high=MAX_ORDER)
    false_alarm = check.real("false_alarm", false_alarm, low=0.0, high=1.0, low_open=True,
                             high_open=True)
    arr = check.signal("x", x, axis=axis, min_length=MIN_SAMPLES)
    if np.iscomplexobj(arr):
        raise TypeError("x must be real, got a complex array")
    series = np.moveaxis(arr, axis, -1).reshape(-1, arr.shape[axis])
    n = series.shape[-1]
    nperseg = _segment_length(n)
    spectrum = _spectrum(series, fs, nperseg, false_alarm)
    if spectrum.edge < _MIN_BAND_BINS * spectrum.resolution and nperseg < n:
        # a band of a few bins is smeared by the window's main lobe: resolve it finer
        spectrum = _spectrum(series, fs, n, false_alarm)
    cutoff = _best_cutoff(spectrum, order, fs, n)
    f, psd, floor = spectrum.f, spectrum.psd, spectrum.floor
    threshold, edge = spectrum.threshold, spectrum.edge
    return Band(cutoff=cutoff, edge=edge, noise_psd=floor,
                noise_sigma=math.sqrt(floor * fs / 2.0), f=f, psd=psd, threshold=threshold,
                fs=fs)
