"""Figures of merit of any filter: noise gains, stopband level, the ``compare`` table row.

Everything here works for FIR and IIR filters alike: FIR gains come from the taps, IIR gains
from the impulse response (l1) and the frequency response (l2, Parseval).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import integrate

from .bounds import error_bounds
from .cutoff import cutoff, reference_gain, shape_metrics
from .filters import FIRFilter

if TYPE_CHECKING:
    from .filters import Filter

#: Points of the frequency grid used for the Parseval noise gain and the stopband level.
_GRID = 2**15 + 1


def _finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def noise_l2_parseval(filt: Filter) -> float:
    """``sqrt(sum_k h_k^2)`` of any filter from its response (Parseval), ``Ts = 1 / fs``.

    ``sum h_k^2 = (2 / fs) integral_0^{fs/2} |H(f)|^2 df`` for real impulse responses;
    evaluated with Simpson's rule on a uniform grid of ``2^15 + 1`` points.
    """
    f = np.linspace(0.0, filt.fs / 2, _GRID)
    power = np.abs(filt.response(f)) ** 2
    return float(math.sqrt(2.0 / filt.fs * integrate.simpson(power, x=f)))


def noise_l1_impulse(filt: Filter, *, tol: float = 1e-12, max_length: int = 2**22) -> float:
    """``sum_k |h_k|`` of any linear filter from its response to a unit impulse.

    The impulse sits in the middle of a zero signal of length ``L``; ``L`` grows (x4 from
    4096) until the response outside the central half holds less than ``tol`` of its
    energy, so neither the truncation nor the filter's end handling (padding of a
    forward-backward pass) reaches the sum. Units ``s^-n``.

    Raises
    ------
    ValueError
        If the response has not decayed within ``max_length`` samples.
    """
    length = 4096
    while True:
        x = np.zeros(length)
        x[length // 2] = 1.0
        h = np.nan_to_num(np.asarray(filt.apply(x), dtype=float), nan=0.0)
        quarter = length // 4
        energy = float(np.sum(h * h))
        tail = energy - float(np.sum(h[quarter:length - quarter] ** 2))
        if tail <= tol * energy:
            return float(np.sum(np.abs(h)))
        if length >= max_length:
            raise ValueError(f"the impulse response of {filt.name} has not decayed within "
                             f"{max_length} samples")
        length *= 4


def stopband_max_db(filt: Filter, cutoff_hz: float) -> float:
    """Largest normalized amplitude ``|H| / (2 pi f)^n / A(0+)`` in dB on ``[2 fc, fs/2]``.

    ``nan`` when ``2 fc >= fs/2``.
    """
    lo, hi = 2.0 * cutoff_hz, filt.fs / 2
    if lo >= hi:
        return math.nan
    f = np.linspace(lo, hi, _GRID)
    a = np.abs(filt.response(f)) / (2 * np.pi * f) ** filt.order / reference_gain(filt)
    peak = float(np.max(a))
    return -math.inf if peak == 0 else 20.0 * math.log10(peak)


@dataclass(frozen=True)
class FilterMetrics:
    """Figures of merit of one filter, as reported by ``compare`` (``None``: not defined).

    Attributes
    ----------
    name : str
        Label of the filter.
    order : int
        Derivative order ``n``.
    fs : float
        Sampling rate in Hz.
    cutoff_hz : float
        ``-3dB`` cutoff in Hz (:func:`jacobidiff.cutoff.cutoff`).
    delay_s : float
        Seconds between an output's time stamp and the instant it estimates.
    ntaps, lead : int or None
        Number of taps and of future samples (``None`` for IIR filters).
    exactness_degree : int or None
        Largest polynomial degree reproduced exactly (FIR only).
    noise_l1 : float
        ``sum |h_k|``, units ``s^-n``: from the taps, or from the impulse response for IIR
        filters (:func:`noise_l1_impulse`).
    noise_l2 : float
        ``sqrt(sum h_k^2)``: from the taps, or by Parseval for IIR filters
        (:func:`noise_l2_parseval`).
    noise_l2_method : {"taps", "parseval"}
        How :attr:`noise_l2` was obtained.
    stopband_max_db : float or None
        :func:`stopband_max_db` at :attr:`cutoff_hz`.
    first_lobe_db, first_lobe_hz, rolloff_db_per_decade, overshoot_db : float or None
        From :func:`jacobidiff.shape_metrics` (dB relative to ``A(0+)``).
    """

    name: str
    order: int
    fs: float
    cutoff_hz: float
    delay_s: float
    ntaps: int | None
    lead: int | None
    exactness_degree: int | None
    noise_l1: float
    noise_l2: float
    noise_l2_method: str
    stopband_max_db: float | None
    first_lobe_db: float | None
    first_lobe_hz: float | None
    rolloff_db_per_decade: float | None
    overshoot_db: float | None

    def as_dict(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict (``None`` for undefined values)."""
        return dataclasses.asdict(self)


def filter_metrics(filt: Filter, name: str | None = None) -> FilterMetrics:
    """Cutoff, delay, taps, exactness, noise gains and stopband figures of ``filt``.

    Parameters
    ----------
    filt : Filter
        Any filter of the project (FIR or IIR).
    name : str, optional
        Label (default ``filt.name``).

    Returns
    -------
    FilterMetrics
        Non-finite values (e.g. the first lobe of a monotone stopband) are ``None``.

    Examples
    --------
    >>> from jacobidiff import SavitzkyGolay
    >>> from jacobidiff.metrics import filter_metrics
    >>> m = filter_metrics(SavitzkyGolay(1, 21, 3).realize(100.0))
    >>> m.ntaps, m.exactness_degree, round(m.cutoff_hz, 3), m.noise_l2_method
    (21, 4, 5.992, 'taps')
    """
    fc = cutoff(filt)
    shape = shape_metrics(filt)
    ntaps: int | None
    lead: int | None
    degree: int | None
    if isinstance(filt, FIRFilter):
        b = error_bounds(filt)
        ntaps, lead, degree = filt.ntaps, filt.lead, b.exactness_degree
        l1, l2, method = b.noise_l1, b.noise_l2, "taps"
    else:
        ntaps = lead = degree = None
        l1, l2, method = noise_l1_impulse(filt), noise_l2_parseval(filt), "parseval"
    return FilterMetrics(
        name=name or filt.name, order=filt.order, fs=filt.fs, cutoff_hz=fc,
        delay_s=filt.delay, ntaps=ntaps, lead=lead, exactness_degree=degree, noise_l1=l1,
        noise_l2=l2, noise_l2_method=method,
        stopband_max_db=_finite_or_none(stopband_max_db(filt, fc)),
        first_lobe_db=_finite_or_none(shape.first_lobe_db),
        first_lobe_hz=_finite_or_none(shape.first_lobe_hz),
        rolloff_db_per_decade=_finite_or_none(shape.rolloff_db_per_decade),
        overshoot_db=_finite_or_none(shape.overshoot_db))

