"""Signal and noise spectra, and the mean-square error they predict for a filter (SPEC §11).

A :class:`Spectrum` is a one-sided power spectral density on ``[0, fs/2]`` (units² per Hz,
so that the variance is ``integral_0^{fs/2} S(f) df``) made of up to three parts:

* a white part of variance ``white`` (one-sided density ``2 white / fs``);
* a coloured density ``density(f)`` (a callable of the frequency in Hz);
* spectral lines ``lines = ((f_1, p_1), ...)``: sinusoids of mean power ``p`` (``A^2/2``).

Build one with :func:`white_noise`, :func:`band_limited`, :func:`tabulated`,
:func:`sinusoids`, add them with ``+``, or estimate both models of a record with
:func:`estimate_spectra` (Welch periodogram).

Mean-square error of a realized filter
--------------------------------------
For a filter with response ``H(f)`` (as applied, see
:meth:`jacobidiff.Filter.response`) that estimates ``x^(n)(t - d)`` (``d`` its delay, ``0``
for central filters), applied to ``x + w`` with independent signal and noise spectra
``S_x`` and ``S_w``::

    MSE = integral_0^{fs/2} |H(f) - (j 2 pi f)^n e^{-j 2 pi f d}|^2 S_x(f) df
          + integral_0^{fs/2} |H(f)|^2 S_w(f) df

(lines contribute ``p |.|^2`` at their frequency). The white part of the noise gives
exactly ``white * sum_k h_k^2``. With ``samples=`` the boundary estimates count too
(:func:`predicted_mse`): every sample of the record has its own estimator (the interior
filter, or the boundary kernel that ``edges="shrink"`` uses there) and the MSE is their
average over the record.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check

if TYPE_CHECKING:
    from .filters import Filter, FIRFilter

Density = Callable[[NDArray[np.float64]], NDArray[np.float64]]

#: Lags sampled along each edge zone when the boundary estimators' errors are summed; the
#: per-lag MSE is interpolated (in log scale) between them.
EDGE_LAG_SAMPLES = 17
#: Bins of the running median that estimates the noise inside the band (Welch models).
_RUNNING_MEDIAN = 25
#: Points of the fine grid on which a density's running integral is tabulated.
_CUMULATIVE_POINTS = 8193


@dataclass(frozen=True, eq=False)
class Spectrum:
    """One-sided power spectrum model: white part, coloured density and lines.

    Parameters
    ----------
    white : float, default 0
        Variance of the white part (units²); its one-sided density is ``2 white / fs``.
    density : callable, optional
        ``density(f_hz)`` → one-sided density (units²/Hz), vectorized, ``>= 0``.
    lines : tuple of (float, float)
        ``(frequency Hz, mean power units²)`` of sinusoidal components.
    label : str
        Description used in tables.
    nodes : tuple of float
        Frequencies (Hz) where ``density`` has kinks or narrow features (a table's grid, a
        band edge); the integrals resolve them.

    Notes
    -----
    Integrals against the model are computed cell by cell: a filter's squared error at
    a frequency grid point times the **mass** of the density over the grid cell around it
    (from the density's running integral on a fine grid joined with ``nodes``). So narrow
    features — the lines a Welch periodogram smears over a few bins — keep their power
    whatever the grid.

    Examples
    --------
    >>> from jacobidiff.spectra import white_noise, sinusoids
    >>> s = white_noise(0.1) + sinusoids([(200.0, 0.2)])
    >>> round(s.variance(fs=1000.0), 4)
    0.03
    """

    white: float = 0.0
    density: Density | None = None
    lines: tuple[tuple[float, float], ...] = ()
    label: str = field(default="spectrum")
    nodes: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "white", check.real("white", self.white, low=0.0))
        if self.density is not None and not callable(self.density):
            raise TypeError(f"density must be a callable of the frequency in Hz, got "
                            f"{type(self.density).__name__}")
        lines = tuple((check.real("line frequency", f, low=0.0),
                       check.real("line power", p, low=0.0)) for f, p in self.lines)
        object.__setattr__(self, "lines", lines)

    def psd(self, f_hz: ArrayLike, fs: float) -> NDArray[np.float64]:
        """One-sided density (units²/Hz) at ``f_hz`` without the lines."""
        f = np.asarray(f_hz, dtype=float)
        out = np.full(f.shape, 2.0 * self.white / fs)
        if self.density is not None:
            out = out + np.asarray(self.density(f), dtype=float)
        return out

    def coloured(self, f_hz: NDArray[np.float64]) -> NDArray[np.float64]:
        """The coloured density alone (zeros when there is none)."""
        if self.density is None:
            return np.zeros(f_hz.shape)
        values = np.asarray(self.density(f_hz), dtype=float)
        if values.shape != f_hz.shape or not np.all(np.isfinite(values)) or np.any(values < 0):
            raise ValueError("the spectral density must return finite values >= 0 of the same "
                             "shape as its frequency argument")
        return values

    def variance(self, fs: float) -> float:
        """Total power (units²) up to ``fs/2``."""
        return float(self.white + self._cumulative(fs)[1][-1]
                     + sum(p for fl, p in self.lines if fl <= fs / 2.0))

    def _cumulative(self, fs: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Running integral of the coloured density on ``[0, fs/2]`` (cached per rate)."""
        cache: dict[float, tuple[NDArray[np.float64], NDArray[np.float64]]]
        cache = self.__dict__.setdefault("_cum_cache", {})
        if fs not in cache:
            grid = np.linspace(0.0, fs / 2.0, _CUMULATIVE_POINTS)
            if self.nodes:
                extra = np.asarray(self.nodes, dtype=float)
                grid = np.union1d(grid, extra[(extra > 0) & (extra < fs / 2.0)])
            values = self.coloured(grid)
            cum = np.concatenate([[0.0], np.cumsum(np.diff(grid) * (values[1:] + values[:-1])
                                                   / 2.0)])
            cache[fs] = (grid, cum)
        return cache[fs]

    def cumulative(self, f_hz: ArrayLike, fs: float, *, white: bool = True) -> NDArray[np.float64]:
        """Power (units²) of the white part (unless ``white=False``) and the density on
        ``[0, f]`` (``f`` clipped to ``[0, fs/2]``), elementwise; lines excluded."""
        f = np.clip(np.asarray(f_hz, dtype=float), 0.0, fs / 2.0)
        out = (2.0 * self.white / fs if white else 0.0) * f
        if self.density is not None:
            grid, cum = self._cumulative(fs)
            out = out + np.interp(f, grid, cum)
        return np.asarray(out)

    def cell_mass(self, lo: ArrayLike, hi: ArrayLike, fs: float, *,
                  white: bool = True) -> NDArray[np.float64]:
        """Power (units²) between ``lo`` and ``hi`` (Hz), elementwise (see
        :meth:`cumulative`)."""
        return np.asarray(self.cumulative(hi, fs, white=white)
                          - self.cumulative(lo, fs, white=white))

    def __add__(self, other: Spectrum) -> Spectrum:
        if not isinstance(other, Spectrum):
            return NotImplemented
        a, b = self.density, other.density
        if a is None or b is None:
            dens = a if b is None else b
        else:
            def dens(f: NDArray[np.float64], a: Density = a, b: Density = b) -> NDArray[np.float64]:
                return np.asarray(a(f), dtype=float) + np.asarray(b(f), dtype=float)
        return Spectrum(white=self.white + other.white, density=dens,
                        lines=self.lines + other.lines, label=f"{self.label} + {other.label}",
                        nodes=tuple(sorted(set(self.nodes) | set(other.nodes))))


def white_noise(sigma: float) -> Spectrum:
    """White noise of standard deviation ``sigma`` (units)."""
    s = check.real("sigma", sigma, low=0.0)
    return Spectrum(white=s * s, label=f"white σ={s:g}")


def band_limited(cutoff: float, density: float = 1.0) -> Spectrum:
    """Flat one-sided density ``density`` (units²/Hz) on ``[0, cutoff]``, zero above.

    The "band-limited signal" behind a cutoff: the default signal model of
    :func:`jacobidiff.design`.
    """
    fc = check.real("cutoff", cutoff, low=0.0, low_open=True)
    level = check.real("density", density, low=0.0)

    def flat(f: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.where(np.asarray(f) <= fc, level, 0.0)

    return Spectrum(density=flat, label=f"flat to {fc:g} Hz", nodes=(fc, fc * (1 + 1e-12)))


def tabulated(f_hz: ArrayLike, psd: ArrayLike, label: str = "tabulated") -> Spectrum:
    """Density given on a frequency grid (Hz), linearly interpolated, zero outside it."""
    f = np.asarray(f_hz, dtype=float)
    p = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.shape != p.shape or f.size < 2:
        raise ValueError(f"f_hz and psd must be 1-D arrays of the same length >= 2, got "
                         f"shapes {f.shape} and {p.shape}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(p))):
        raise ValueError("f_hz and psd must be finite")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise ValueError("f_hz must be increasing and >= 0")
    if np.any(p < 0):
        raise ValueError(f"psd must be >= 0, got a minimum of {p.min():g}")
    f.setflags(write=False)
    p.setflags(write=False)

    def interp(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.interp(x, f, p, left=0.0, right=0.0)

    return Spectrum(density=interp, label=label, nodes=tuple(float(v) for v in f))


def sinusoids(components: ArrayLike) -> Spectrum:
    """Lines of sinusoids given as ``(frequency Hz, amplitude)`` pairs (power ``A^2/2``)."""
    comp = np.atleast_2d(np.asarray(components, dtype=float))
    if comp.ndim != 2 or comp.shape[1] != 2:
        raise ValueError(f"components must be (frequency, amplitude) pairs, got shape "
                         f"{comp.shape}")
    return Spectrum(lines=tuple((float(f), float(a) ** 2 / 2.0) for f, a in comp),
                    label="sinusoids")


def as_spectrum(value: Any, name: str) -> Spectrum | None:
    """Coerce a user's model: ``None``, a float σ (white), a :class:`Spectrum`, a
    ``(f_hz, psd)`` pair or a density callable."""
    if value is None or isinstance(value, Spectrum):
        return value
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        return white_noise(float(value))
    if callable(value):
        return Spectrum(density=value, label=f"{name} density")
    if isinstance(value, tuple) and len(value) == 2:
        return tabulated(value[0], value[1], label=f"{name} table")
    raise TypeError(f"{name} must be None, a standard deviation, a Spectrum, a (f_hz, psd) "
                    f"pair or a callable density, got {type(value).__name__}")


# --- estimation from data ----------------------------------------------------------------
def estimate_spectra(x: ArrayLike, fs: float, cutoff: float, *,
                     axis: int = -1) -> tuple[Spectrum, Spectrum]:
    """Signal and noise models of a record from its Welch periodogram.

    Welch: Blackman–Harris segments (sidelobes below -92 dB, so strong signal lines do
    not leak into the noise floor) of ``min(n, max(256, n // 4))`` samples (at most 8192), 50 %
    overlap, mean removed per segment, averaged over every non-time axis; ``P(f)`` below.
    The **floor** is the median of ``P`` above ``max(2 cutoff, fs/4)`` (or above ``cutoff``
    when that band is empty), corrected for the median of the chi-square law of a Welch
    average (Wilson–Hilferty). Then:

    * noise density: ``P(f)`` above ``cutoff`` (the floor and disturbances such as a 200 Hz
      tone); inside the band, a running median of ``P`` over 25 bins (corrected alike),
      capped at the floor — the median steps over narrow signal lines and follows a
      coloured noise;
    * signal density: ``P`` minus the noise density inside the band (clipped at 0), zero
      above ``cutoff``.

    The noise model's white part is the smallest noise density, the rest is tabulated.

    Parameters
    ----------
    x : array_like
        Record, time along ``axis``, at least 8 samples.
    fs : float
        Sampling rate in Hz.
    cutoff : float
        Band of the signal in Hz, ``0 < cutoff < fs/2``.
    axis : int, default -1
        Time axis.

    Returns
    -------
    (Spectrum, Spectrum)
        Signal model, noise model.

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff.spectra import estimate_spectra
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(5000) / 1000.0
    >>> sig, noi = estimate_spectra(np.sin(2 * np.pi * 5 * t) + 0.1 * rng.normal(size=t.size),
    ...                             1000.0, 20.0)
    >>> level = noi.cell_mass(0.0, 500.0, 1000.0)  # noise power up to fs/2
    >>> round(float(np.sqrt(level)), 2), round(sig.variance(1000.0), 1)
    (0.1, 0.5)
    """
    from scipy import ndimage
    from scipy import signal as sps

    fs = check.real("fs", fs, low=0.0, low_open=True)
    fc = check.real("cutoff", cutoff, low=0.0, high=fs / 2, low_open=True, high_open=True)
    arr = check.signal("x", x, axis=axis, min_length=8)
    series = np.moveaxis(arr, axis, -1).reshape(-1, arr.shape[axis])
    n = series.shape[-1]
    nperseg = int(min(n, max(256, n // 4), 8192))
    f, p = sps.welch(series, fs=fs, window="blackmanharris", nperseg=nperseg, noverlap=nperseg // 2,
                     detrend="constant", axis=-1)
    psd = np.mean(p, axis=0)
    segments = max(1, 1 + (n - nperseg) // (nperseg - nperseg // 2))
    dof = 2.0 * segments * series.shape[0]
    high = f >= max(2.0 * fc, fs / 4.0)
    if np.count_nonzero(high) < 3:
        high = f > fc
    if np.count_nonzero(high) < 1:
        high = f >= f[-1]
    median_ratio = (1.0 - 2.0 / (9.0 * dof)) ** 3  # median of chi2_dof / dof
    floor = float(np.median(psd[high])) / median_ratio
    above = f > fc
    # noise inside the band: a running median (it steps over narrow signal lines and follows
    # a coloured noise), never above the floor measured beyond the band
    in_band = max(1, int(np.count_nonzero(~above)))
    width = min(_RUNNING_MEDIAN, in_band // 2 * 2 + 1)
    local = ndimage.median_filter(psd, size=width, mode="nearest") / median_ratio
    noise_density = np.where(above, psd, np.minimum(local, floor))
    signal_col = np.where(above, 0.0, np.maximum(psd - noise_density, 0.0))
    base = float(np.min(noise_density))
    noise = Spectrum(white=base * fs / 2.0, label="Welch noise")
    rest = noise_density - base
    if np.any(rest > 0):
        noise = noise + tabulated(f, rest, label="Welch noise shape")
    return tabulated(f, signal_col, label="Welch signal"), noise


# --- the mean-square error ------------------------------------------------------------------
def _grid_size(ntaps: int) -> int:
    return int(2 ** math.ceil(math.log2(max(2048, 8 * ntaps))))


def tap_mse(taps: NDArray[np.float64], lags: ArrayLike, fs: float, order: int,
            signal: Spectrum | None, noise: Spectrum | None) -> NDArray[np.float64]:
    """MSE of each row of ``taps`` (newest sample first) estimating ``x^(n)`` ``lag``
    samples before its newest sample (module formula with ``d = 0`` at that instant)."""
    h = np.atleast_2d(np.asarray(taps, dtype=float))
    lag = np.broadcast_to(np.asarray(lags, dtype=float), (h.shape[0],))
    ntaps = h.shape[1]
    m = _grid_size(ntaps)
    k = np.arange(m // 2 + 1)
    f = k * fs / m
    resp = np.fft.rfft(h, n=m, axis=-1) * np.exp(2j * np.pi * np.outer(lag, k) / m)
    ideal = (2j * np.pi * f) ** order
    edges = np.append(f - fs / m / 2.0, fs / 2.0)
    total = np.zeros(h.shape[0])
    if signal is not None:
        mass = np.diff(signal.cumulative(edges, fs))
        total += np.einsum("ij,j->i", np.abs(resp - ideal) ** 2, mass)
        total += _lines(h, lag, fs, order, signal, ideal=True)
    if noise is not None:
        total += noise.white * np.einsum("ij,ij->i", h, h)
        if noise.density is not None:
            mass = np.diff(noise.cumulative(edges, fs, white=False))
            total += np.einsum("ij,j->i", np.abs(resp) ** 2, mass)
        total += _lines(h, lag, fs, order, noise, ideal=False)
    return total


def _lines(h: NDArray[np.float64], lag: NDArray[np.float64], fs: float, order: int,
           spec: Spectrum, ideal: bool) -> NDArray[np.float64]:
    out = np.zeros(h.shape[0])
    k = np.arange(h.shape[1])
    for fl, power in spec.lines:
        if fl > fs / 2.0:
            continue
        w = 2.0 * np.pi * fl / fs
        resp = np.einsum("ij,j->i", h, np.exp(-1j * w * k)) * np.exp(1j * w * lag)
        err = resp - (2j * np.pi * fl) ** order if ideal else resp
        out += power * np.abs(err) ** 2
    return out


def predicted_mse(filt: Filter, signal: Any = None, noise: Any = None, *,
                  samples: int | None = None) -> float:
    """Mean-square error of ``filt`` on ``signal + noise`` (module formula, SPEC §11).

    Parameters
    ----------
    filt : Filter
        A realized filter (exact for FIR taps; other filters through their response on a
        fine grid).
    signal, noise : optional
        Spectra of the signal and of the additive noise: a :class:`Spectrum`, a float
        (white noise σ), a ``(f_hz, psd)`` pair or a density callable; ``None`` leaves the
        term out.
    samples : int, optional
        Record length. When given, the MSE is the average over the ``samples`` outputs of
        ``filt.apply(x, edges="shrink")``: the edge samples count with the error of the
        boundary estimator used there (nested shorter filter or boundary kernel), sampled
        at :data:`EDGE_LAG_SAMPLES` lags per edge zone and interpolated between them.

    Returns
    -------
    float
        Predicted MSE in the derivative's units².

    Examples
    --------
    >>> from jacobidiff import design
    >>> from jacobidiff.spectra import predicted_mse
    >>> f = design(1, 8.0, 100.0, kind="central", kappa=2, mu=2, q=2).filter
    >>> bool(abs(predicted_mse(f, noise=0.1) - 0.01 * float((f.taps ** 2).sum())) < 1e-12)
    True
    """
    from .filters import FIRFilter

    sig = as_spectrum(signal, "signal")
    noi = as_spectrum(noise, "noise")
    if not isinstance(filt, FIRFilter):
        return _mse_by_response(filt, sig, noi)
    interior = float(tap_mse(filt.taps, filt.lag_samples, filt.fs, filt.order, sig, noi)[0])
    if samples is None:
        return interior
    n = check.integer("samples", samples, low=1)
    if n < filt.ntaps:
        raise ValueError(f"samples={n} is shorter than the filter's window ({filt.ntaps} taps)")
    head, tail = edge_error_sums(filt, n, sig, noi)
    edge_count = (filt.ntaps - 1 - filt.lead) + filt.lead
    return (interior * (n - edge_count) + head + tail) / n


def _mse_by_response(filt: Filter, sig: Spectrum | None, noi: Spectrum | None) -> float:
    f = np.linspace(0.0, filt.fs / 2.0, 16385)
    resp = filt.response(f)
    ideal = (2j * np.pi * f) ** filt.order * np.exp(-2j * np.pi * f * filt.delay)
    total = 0.0
    for spec, err in ((sig, resp - ideal), (noi, resp)):
        if spec is None:
            continue
        total += float(np.trapezoid(np.abs(err) ** 2 * spec.psd(f, filt.fs), f))
        for fl, power in spec.lines:
            if fl <= filt.fs / 2.0:
                r = filt.response(np.array([fl]))[0]
                e = r - ((2j * np.pi * fl) ** filt.order * np.exp(-2j * np.pi * fl * filt.delay)
                         if spec is sig else 0.0)
                total += power * abs(e) ** 2
    return total


def edge_error_sums(filt: FIRFilter, samples: int, signal: Spectrum | None,
                    noise: Spectrum | None) -> tuple[float, float]:
    """Summed MSE of the head and tail outputs that ``edges="shrink"`` estimates.

    Head: outputs ``0 .. ntaps - 2 - lead`` (first window, lags ``K - i + delay fs``);
    tail: the last ``lead`` outputs (last window, lags ``j + delay fs``), as in
    :meth:`jacobidiff.FIRFilter.apply`.
    """
    k = filt.ntaps - 1
    first = k - filt.lead
    delay_samples = filt.lag_samples - filt.lead
    head_lags = np.asarray(k - np.arange(first) + delay_samples, dtype=np.float64)
    tail_lags = np.asarray(np.arange(filt.lead) + delay_samples, dtype=np.float64)
    return (_lag_sum(filt, head_lags, samples, signal, noise),
            _lag_sum(filt, tail_lags, samples, signal, noise))


def _lag_sum(filt: FIRFilter, lags: NDArray[np.float64], samples: int, signal: Spectrum | None,
             noise: Spectrum | None) -> float:
    if lags.size == 0:
        return 0.0
    if lags.size > EDGE_LAG_SAMPLES:
        pick = np.unique(np.rint(np.linspace(0, lags.size - 1, EDGE_LAG_SAMPLES)).astype(int))
    else:
        pick = np.arange(lags.size)
    values = boundary_mse(filt, lags[pick], signal, noise)
    if pick.size == lags.size:
        return float(np.sum(values))
    logv = np.log(np.maximum(values, 1e-300))
    return float(np.sum(np.exp(np.interp(np.arange(lags.size), pick, logv))))


def boundary_mse(filt: FIRFilter, lags: NDArray[np.float64], signal: Spectrum | None,
                 noise: Spectrum | None) -> NDArray[np.float64]:
    """MSE of the boundary estimates of ``filt`` at window ``lags`` (edges="shrink")."""
    from .edges import NestedEdges

    fit = filt.edge_fit
    if fit is None:
        raise ValueError(f"{filt.name} has no boundary estimates (edges='shrink' is not "
                         "available); leave samples out")
    if isinstance(fit, NestedEdges):
        inner = fit.inner
        outer_taps = filt.ntaps
        # NestedEdges evaluates the inner filter on the window (oldest sample first) at
        # index outer_taps - 1 - lag: inner interior outputs there, else its own edges
        index = outer_taps - 1 - np.rint(lags).astype(int)
        first_in = inner.ntaps - 1 - inner.lead
        stop_in = outer_taps - inner.lead
        interior = (index >= first_in) & (index < stop_in)
        out = np.empty(lags.size)
        if np.any(interior):
            out[interior] = tap_mse(inner.taps, inner.lag_samples, inner.fs, inner.order,
                                    signal, noise)[0]
        if np.any(~interior):
            # position inside the inner filter's own edge zones
            idx = index[~interior]
            k_in = inner.ntaps - 1
            d_in = inner.lag_samples - inner.lead
            head = idx < first_in
            inner_lags = np.where(head, k_in - idx + d_in, (outer_taps - 1 - idx) + d_in)
            out[~interior] = boundary_mse(inner, inner_lags, signal, noise)
        return out
    taps_of = getattr(fit, "taps", None)
    if taps_of is not None:
        rows = np.asarray(taps_of(lags))
    else:
        eye = np.eye(filt.ntaps)
        rows = np.asarray(fit.estimate(eye, lags)).T
    return tap_mse(rows, lags, filt.fs, filt.order, signal, noise)
