"""Cutoff frequency and shape metrics of differentiators (SPEC §5).

Definitions used throughout the project
---------------------------------------
Normalized amplitude
    ``A(w) = |H(e^{j w Ts})| / |w|^n`` (plain amplitude for ``n = 0``).
Low-frequency reference ``A(0+)``
    For an FIR filter, the modulus of the ``n``-th Taylor coefficient of ``H`` at 0,
    ``A(0+) = |sum_k h_k ((lag - k) Ts)^n| / n!`` (``lag`` = position of the estimated
    instant, in samples before the newest sample). It is exactly 1 for taps that are
    exact on polynomials of degree ``>= n``. Taps with non-zero lower moments
    (the trapezoidal rule for ``n >= 1``, SPEC §4) make ``A(w)`` itself diverge like
    ``|w|^(m - n)`` as ``w -> 0``; the Taylor coefficient is still the gain on the
    ``n``-th derivative of a slowly varying signal, so it is the reference used. For a
    filter without taps (IIR comparators) ``A(0+)`` is ``A`` at ``fs * 1e-6``.
``"-3dB"`` (default)
    The smallest ``f > 0`` where ``A`` falls to ``A(0+) / sqrt(2)``. For biased FIR taps
    ``A`` is measured after removing the divergent low-order Taylor terms (``debias``,
    see :func:`cutoff`). The crossing is located on an FFT
    grid of at least 16 points per ``fs / ntaps`` and refined by Brent's method on the
    exact response. Reported in Hz.
``"asymptotic"``
    The corner frequency of AlgDiff (Othmane et al.): where the dominant high-frequency
    asymptote of the *continuous* kernel's normalized amplitude, ``a / (w T)^p`` with
    ``p = n + 1 + min(kappa, mu)``, equals ``A(0+) = 1``. ``a`` is
    ``Gamma(kappa + 1) |p(0)|`` (newest end) or ``Gamma(mu + 1) |p(1)|`` (oldest end) for
    the kernel ``Q = w p``, the end with the smaller exponent (the larger of the two
    when ``kappa = mu``). Needs the Jacobi design (pass the design object, or a filter
    that carries it as ``.design``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from scipy import special

from . import _validation as check
from ._extensions import register_filter_extension

if TYPE_CHECKING:
    from .designs import _JacobiBase
    from .filters import Filter
    from .frequency import FrequencyResponse

DEFINITIONS: tuple[str, ...] = ("-3dB", "asymptotic")

_HALF_POWER = 1.0 / math.sqrt(2.0)


def _is_design(obj: Any) -> bool:
    from .designs import _JacobiBase

    return isinstance(obj, _JacobiBase)


def reference_gain(filt: Filter) -> float:
    """``A(0+)``, the low-frequency reference of the normalized amplitude (module docstring)."""
    from .filters import FIRFilter

    n = filt.order
    if isinstance(filt, FIRFilter):
        k = np.arange(filt.ntaps)
        pos = (filt.lag_samples - k) / filt.fs
        return float(abs(np.sum(filt.taps * pos ** n)) / math.factorial(n))
    f0 = filt.fs * 1e-6
    return float(abs(filt.response(np.array([f0]))[0]) / (2 * math.pi * f0) ** n)


def _low_moments(filt: Filter) -> NDArray[np.float64]:
    """``mu_m / m!`` for ``m < n``: ``mu_m = sum_k h_k ((lag - k) Ts)^m`` (zero for exact taps)."""
    from .filters import FIRFilter

    if not isinstance(filt, FIRFilter) or filt.order == 0 or np.iscomplexobj(filt.taps):
        return np.zeros(0)
    u = (filt.lag_samples - np.arange(filt.ntaps)) / filt.fs
    return np.array([np.sum(filt.taps * u ** m) / math.factorial(m) for m in range(filt.order)])


def _shifted(filt: Filter, f: NDArray[np.float64], spectrum: NDArray[np.complex128] | None = None,
             debias: bool = True) -> NDArray[np.float64]:
    """Normalized amplitude; with ``debias`` the Taylor terms of order ``< n`` are removed.

    For an FIR, ``G(w) = e^{j w d} H(w) = sum_k h_k e^{j w u_k}`` (same modulus as ``H``)
    with ``u_k = (lag - k) Ts``; ``G = sum_m (j w)^m mu_m / m!``.
    """
    from .filters import FIRFilter

    w = 2.0 * np.pi * f
    if not isinstance(filt, FIRFilter):
        return np.asarray(np.abs(filt.response(f)) / w ** filt.order)
    if spectrum is None:
        u = (filt.lag_samples - np.arange(filt.ntaps)) / filt.fs
        g = np.exp(1j * np.outer(w, u)) @ filt.taps
    else:
        g = spectrum * np.exp(1j * w * filt.lag_samples / filt.fs)
    if debias:
        for m, c in enumerate(_low_moments(filt)):
            g = g - c * (1j * w) ** m
    return np.asarray(np.abs(g) / w ** filt.order)


def _normalized(filt: Filter, f: NDArray[np.float64], debias: bool = True) -> NDArray[np.float64]:
    return _shifted(filt, f, None, debias)


def _coarse_grid(filt: Filter, debias: bool = True
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Normalized amplitude on a grid of positive frequencies up to ``fs/2``."""
    from .filters import FIRFilter

    fs = filt.fs
    if isinstance(filt, FIRFilter):
        nfft = int(2 ** math.ceil(math.log2(max(4096, 16 * filt.ntaps))))
        if np.iscomplexobj(filt.taps):
            spec = np.fft.fft(filt.taps, nfft)[1:nfft // 2 + 1]
        else:
            spec = np.fft.rfft(filt.taps, nfft)[1:]
        f = np.arange(1, nfft // 2 + 1) * fs / nfft
        return f, _shifted(filt, f, spec, debias)
    f = np.geomspace(fs * 1e-6, fs / 2, 4000)
    return f, _normalized(filt, f)


def _minus3db(filt: Filter, reference: float | None, debias: bool = True) -> float:
    ref = reference_gain(filt) if reference is None else reference
    if not ref > 0:
        raise ValueError(f"{filt.name}: the low-frequency gain A(0+) is {ref!r}; the -3 dB "
                         "cutoff is undefined")
    level = ref * _HALF_POWER
    f, a = _coarse_grid(filt, debias)
    below = np.flatnonzero(a < level)
    if below.size == 0:
        raise ValueError(f"{filt.name}: the normalized amplitude never falls to A(0+)/sqrt(2) "
                         f"below the Nyquist frequency {filt.fs / 2:g} Hz")
    i = int(below[0])
    hi = float(f[i])
    lo = float(f[i - 1]) if i > 0 else hi * 1e-6

    def g(x: float) -> float:
        return float(_normalized(filt, np.array([x]), debias)[0] - level)

    if g(lo) <= 0:  # the coarse grid started below the level already: search down
        while g(lo) <= 0 and lo > filt.fs * 1e-12:
            lo /= 10
        if g(lo) <= 0:
            raise ValueError(f"{filt.name}: no -3 dB point found above 0 Hz")
    from scipy import optimize

    return float(optimize.brentq(g, lo, hi, xtol=1e-12 * hi, rtol=1e-12))


def _asymptotic_design(design: _JacobiBase, fs: float | None) -> float:
    from .designs import _window_intervals

    if design.T is not None:
        T = design.T
    elif fs is not None:
        T = _window_intervals(None, design.N, fs) / fs
    else:
        raise ValueError("the design was given N (samples): pass fs to get its asymptotic cutoff")
    n, kappa, mu = design.order, design.kappa, design.mu
    spec = design.kernel_spec
    ends = np.array([0.0, 1.0])
    poly = np.sum(np.exp(spec.log_scale)[:, None] * spec.poly_terms(ends), axis=0)
    a_new = math.exp(special.gammaln(kappa + 1)) * abs(poly[0])  # tau = 0: ~ tau^kappa
    a_old = math.exp(special.gammaln(mu + 1)) * abs(poly[1])  # tau = 1: ~ (1 - tau)^mu
    if kappa < mu:
        a, expo = a_new, kappa
    elif mu < kappa:
        a, expo = a_old, mu
    else:
        a, expo = max(a_new, a_old), kappa
    p = n + 1 + expo
    return float(a ** (1.0 / p) / T / (2 * math.pi))


def cutoff(item: Filter | FrequencyResponse | _JacobiBase, definition: str = "-3dB", *,
           reference: float | None = None, fs: float | None = None,
           debias: bool = True) -> float:
    """Cutoff frequency in Hz of a filter, a sampled response, or a Jacobi design.

    Parameters
    ----------
    item : Filter, FrequencyResponse or CausalJacobi/CentralJacobi
        A filter (exact response used), a :class:`FrequencyResponse` (crossing located by
        linear interpolation on its grid: less accurate), or a design object (only for
        ``definition="asymptotic"``).
    definition : {"-3dB", "asymptotic"}, default "-3dB"
        ``"-3dB"``: smallest ``f > 0`` with ``A(f) = A(0+)/sqrt(2)``, ``A = |H|/|w|^n``.
        ``"asymptotic"``: AlgDiff's corner frequency of the continuous kernel (see the
        module docstring); needs the Jacobi design.
    reference : float, optional
        Override ``A(0+)`` (``-3dB`` only).
    fs : float, optional
        Sampling rate for a design given by ``N`` (``asymptotic`` only).
    debias : bool, default True
        For FIR taps whose moments of order ``m < n`` do not vanish (biased taps, e.g. the
        trapezoidal rule for ``n >= 1``), remove those Taylor terms
        ``e^{-j w d} (j w)^m mu_m / m!`` before measuring ``A``: they make ``A`` diverge at
        0 Hz and can put a spurious notch far below the pass-band edge (for example at
        0.06 Hz for the central ``n = 2, kappa = mu = 2, q = 2, N = 28`` trapezoidal taps at
        100 Hz). ``False`` measures the literal first crossing. No effect on exact taps.

    Returns
    -------
    float
        Cutoff in Hz.

    Examples
    --------
    >>> from jacobidiff import CausalJacobi, cutoff
    >>> d = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054)
    >>> round(cutoff(d.fir(1000.0, rule="exact")), 2)
    26.25
    >>> round(cutoff(d, "asymptotic"), 2)
    27.06
    """
    from .filters import Filter
    from .frequency import FrequencyResponse

    check.choice("definition", definition, DEFINITIONS)
    if definition == "asymptotic":
        if _is_design(item):
            return _asymptotic_design(item, fs)  # type: ignore[arg-type]
        design = getattr(item, "design", None)
        if design is not None and _is_design(design):
            return _asymptotic_design(design, getattr(item, "fs", fs))
        raise ValueError(f"definition='asymptotic' needs the Jacobi design (continuous kernel); "
                         f"{getattr(item, 'name', type(item).__name__)} does not carry one: pass "
                         "the CausalJacobi/CentralJacobi object instead")
    if isinstance(item, FrequencyResponse):
        return _cutoff_from_grid(item, reference)
    if isinstance(item, Filter):
        return _minus3db(item, reference, debias)
    raise TypeError(f"item must be a Filter, a FrequencyResponse or a Jacobi design, got "
                    f"{type(item).__name__}")


def _cutoff_from_grid(r: FrequencyResponse, reference: float | None) -> float:
    pos = r.f_hz > 0
    f, a = r.f_hz[pos], r.normalized_amplitude[pos]
    if f.size < 2:
        raise ValueError("the response needs at least two positive frequencies")
    ref = float(a[0]) if reference is None else reference
    level = ref * _HALF_POWER
    below = np.flatnonzero(a < level)
    if below.size == 0 or below[0] == 0:
        raise ValueError(f"{r.label}: no -3 dB crossing on the grid")
    i = int(below[0])
    f0, f1, a0, a1 = f[i - 1], f[i], a[i - 1], a[i]
    return float(f0 + (a0 - level) * (f1 - f0) / (a0 - a1))


@dataclass(frozen=True)
class ShapeMetrics:
    """Shape of the normalized amplitude of a differentiator (all relative to ``A(0+)``).

    Attributes
    ----------
    cutoff : float
        ``-3dB`` cutoff in Hz.
    reference : float
        ``A(0+)`` used.
    overshoot_db : float
        ``20 log10(max A / A(0+))`` over ``(0, cutoff]``: passband ripple above the
        low-frequency gain (``0`` for a monotone passband).
    first_lobe_db : float
        Level of the first local maximum of ``A`` above the cutoff (after the first
        stopband minimum), in dB relative to ``A(0+)``; ``nan`` for a monotone stopband
        (e.g. Butterworth).
    first_lobe_hz : float
        Frequency of that lobe (``nan`` if none).
    rolloff_db_per_decade : float
        Least-squares slope of ``20 log10`` of the stopband envelope versus
        ``log10 f`` on ``[2 cutoff, min(20 cutoff, fs / 4)]``: the envelope is the
        lobe peaks when there are at least two, else ``A`` itself.
    """

    cutoff: float
    reference: float
    overshoot_db: float
    first_lobe_db: float
    first_lobe_hz: float
    rolloff_db_per_decade: float


def shape_metrics(filt: Filter) -> ShapeMetrics:
    """Overshoot, first stopband lobe and roll-off of ``filt`` (see :class:`ShapeMetrics`)."""
    fc = _minus3db(filt, None)
    ref = reference_gain(filt)
    fs = filt.fs
    f = np.linspace(fc * 1e-3, min(fs / 2, max(40 * fc, fc * 1.01)), 20001)
    a = _normalized(filt, f) / ref
    with np.errstate(divide="ignore"):
        db = 20.0 * np.log10(a)
    passband = f <= fc
    # ignore the low-frequency divergence of biased taps: overshoot measured after the
    # amplitude first comes within 1 % of the reference
    start = int(np.argmax(np.abs(a - 1.0) < 0.01)) if np.any(np.abs(a - 1.0) < 0.01) else 0
    over = float(max(0.0, np.max(db[start:][passband[start:]], initial=0.0)))
    stop = np.flatnonzero(f > fc)
    sa = a[stop]
    peaks = np.flatnonzero((sa[1:-1] > sa[:-2]) & (sa[1:-1] >= sa[2:])) + 1
    if peaks.size:
        lobe_db, lobe_hz = float(db[stop][peaks[0]]), float(f[stop][peaks[0]])
    else:
        lobe_db, lobe_hz = math.nan, math.nan
    lo, hi = 2 * fc, min(20 * fc, fs / 4)
    band = (f >= lo) & (f <= hi)
    if hi <= lo or band.sum() < 3:
        slope = math.nan
    else:
        fb, ab = f[band], a[band]
        pk = np.flatnonzero((ab[1:-1] > ab[:-2]) & (ab[1:-1] >= ab[2:])) + 1
        if pk.size >= 2:
            fb, ab = fb[pk], ab[pk]
        good = ab > 0
        slope = (float(np.polyfit(np.log10(fb[good]), 20 * np.log10(ab[good]), 1)[0])
                 if good.sum() >= 2 else math.nan)
    return ShapeMetrics(cutoff=fc, reference=ref, overshoot_db=over, first_lobe_db=lobe_db,
                        first_lobe_hz=lobe_hz, rolloff_db_per_decade=slope)


register_filter_extension("cutoff", cutoff)
register_filter_extension("response_cutoff", cutoff)
