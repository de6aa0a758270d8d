"""The design space at one cutoff: the non-dominated Jacobi differentiators (:func:`pareto`).

Every candidate of a grid of ``kappa``, ``mu`` and ``q`` (central designs: ``kappa = mu``;
causal designs: ``xi`` at the optimal root) is given the window that puts its realized
``-3dB`` cutoff at the target, and scored on four figures, all to be made small:

* ``noise_l2`` — ``sqrt(sum h_k^2)``, the gain on white noise (units ``s^-n``);
* ``delay`` — ``T xi`` in seconds (0 for central designs);
* ``-attenuation`` — the attenuation is ``-20 log10`` of the largest normalized amplitude
  ``|H(f)| / (2 pi f)^n`` on ``[stopband, fs/2]`` (``A(0+) = 1`` for exact taps), as
  ``design(min_attenuation=...)`` measures it (:func:`jacobidiff.autodesign.attenuation_db`);
* ``ntaps`` — the window length (edges, short records, cost per sample).

A candidate is *dominated* when another is at least as good on all four and better on one;
:attr:`ParetoFront.table` lists the others. The window comes from the continuous kernel's
cutoff, which scales exactly as ``1/T`` (SPEC §11): ``N = c fs / f_c`` for the candidate's
constant ``c``, corrected once by the ratio of the realized to the target cutoff, so each
candidate is realized once or twice rather than searched.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from . import _validation as check
from .designs import CausalJacobi, CentralJacobi

KINDS: tuple[str, ...] = ("central", "causal")
#: Default grid of ``kappa`` (and ``mu``) values.
DEFAULT_KAPPAS: tuple[float, ...] = (0.0, 0.5, 1.0, 2.0, 4.0)
#: Default grid of ``q`` values.
DEFAULT_QS: tuple[int, ...] = (0, 1, 2, 3, 4, 6, 8, 12, 16, 20, 24)


@dataclass(frozen=True)
class ParetoPoint:
    """One realized candidate of :func:`pareto` (a row of :attr:`ParetoFront.table`).

    Attributes
    ----------
    kind : str
        ``"central"`` or ``"causal"``.
    kappa, mu : float
        Weight exponents (``kappa`` at the newest / future end).
    q : int
        Truncation order.
    xi : float
        Delay ratio (``0.5`` for central designs).
    N : int
        Window in sampling intervals (``ntaps = N + 1``).
    ntaps : int
        Number of taps.
    cutoff : float
        Realized ``-3dB`` cutoff in Hz.
    delay : float
        Delay in seconds.
    noise_l2, noise_l1 : float
        ``sqrt(sum h_k^2)`` and ``sum |h_k|`` (units ``s^-n``).
    attenuation : float
        Smallest attenuation (dB, positive) of the normalized amplitude on
        ``[stopband, fs/2]`` relative to ``A(0+)``; ``nan`` when the stopband is empty.
    """

    kind: str
    kappa: float
    mu: float
    q: int
    xi: float
    N: int
    ntaps: int
    cutoff: float
    delay: float
    noise_l2: float
    noise_l1: float
    attenuation: float

    def objectives(self) -> tuple[float, float, float, float]:
        """The four figures to minimize: ``noise_l2, delay, -attenuation, ntaps``."""
        att = -self.attenuation if math.isfinite(self.attenuation) else 0.0
        return (self.noise_l2, self.delay, att, float(self.ntaps))

    def as_dict(self) -> dict[str, float | int | str]:
        """The fields as a JSON-ready dict."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class ParetoFront:
    """Result of :func:`pareto`.

    Attributes
    ----------
    table : tuple of ParetoPoint
        The non-dominated candidates, by increasing ``noise_l2``.
    candidates : tuple of ParetoPoint
        Every candidate realized (dominated ones included).
    order : int
        Derivative order.
    target : float
        Target cutoff in Hz.
    fs : float
        Sampling rate in Hz.
    kind : str
        ``"central"`` or ``"causal"``.
    stopband : float
        Lower edge (Hz) of the band where the attenuation is measured.
    """

    table: tuple[ParetoPoint, ...]
    candidates: tuple[ParetoPoint, ...]
    order: int
    target: float
    fs: float
    kind: str
    stopband: float

    @property
    def columns(self) -> tuple[str, ...]:
        """Names of the fields of a row."""
        return tuple(ParetoPoint.__dataclass_fields__)


def _make(kind: str, order: int, kappa: float, mu: float, q: int,
          N: int) -> CausalJacobi | CentralJacobi:
    if kind == "central":
        return CentralJacobi(order=order, kappa=kappa, mu=mu, q=q, N=N)
    return CausalJacobi(order=order, kappa=kappa, mu=mu, q=q, N=N, xi="optimal")


def _realize(kind: str, order: int, kappa: float, mu: float, q: int, target: float,
             fs: float, samples: int | None, stopband: float) -> ParetoPoint | None:
    from .autodesign import attenuation_db, fast_taps
    from .cutoff import cutoff
    from .filters import FIRFilter
    from .tuning import _cutoff_constant

    step = 2 if kind == "central" else 1
    probe = _make(kind, order, kappa, mu, q, 4)
    low = max(probe.exactness_degree + 1, 2)
    low += (-low) % step
    c = _cutoff_constant(kind, order, kappa, mu, q, "optimal")
    N = max(low, step * round(c * fs / target / step))
    filt = None
    for _ in range(2):
        if samples is not None and N + 1 > samples:
            return None
        try:
            # the exact-rule taps of the design at N, without building the design's fit
            h, lag = fast_taps(kind, order, kappa, mu, q, "optimal", N, fs)
            lead = N // 2 if kind == "central" else 0
            filt = FIRFilter(h, fs, order, (lag - lead) / fs, lead=lead,
                             exactness_degree=probe.exactness_degree)
            fc = cutoff(filt)
        except ValueError:
            return None
        better = max(low, step * round(N * fc / target / step))
        if better == N or not math.isfinite(fc):
            break
        N = better
    if filt is None or not math.isfinite(fc) or abs(fc - target) > 0.1 * target:
        return None
    attenuation = attenuation_db(filt.taps, fs, order, stopband)
    attenuation = attenuation if math.isfinite(attenuation) else math.nan
    h = filt.taps
    return ParetoPoint(kind=kind, kappa=kappa, mu=mu, q=q, xi=filt.lag_samples / N,
                       N=N, ntaps=filt.ntaps, cutoff=fc, delay=filt.delay,
                       noise_l2=float(np.sqrt(np.sum(h * h))),
                       noise_l1=float(np.sum(np.abs(h))), attenuation=attenuation)


def _distinct(points: list[ParetoPoint]) -> list[ParetoPoint]:
    """Drop repeats: a central design of even ``q`` equals the one of ``q + 1`` (symmetry)."""
    seen: set[tuple[float, float, int, float]] = set()
    out = []
    for p in sorted(points, key=lambda p: p.q):
        key = (p.kappa, p.mu, p.N, round(p.noise_l2, 9))
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out


def non_dominated(points: Sequence[ParetoPoint]) -> list[ParetoPoint]:
    """The points no other point dominates on :meth:`ParetoPoint.objectives`."""
    obj = np.array([p.objectives() for p in points], dtype=float).reshape(len(points), 4)
    keep = []
    for i in range(len(points)):
        no_worse = np.all(obj <= obj[i], axis=1)
        better = np.any(obj < obj[i], axis=1)
        if not np.any(no_worse & better):
            keep.append(points[i])
    return keep


def pareto(order: int, cutoff: float, fs: float, kind: Literal["central", "causal"] = "central",
           *, kappas: Sequence[float] | None = None, mus: Sequence[float] | None = None,
           qs: Sequence[int] | None = None, stopband: float | None = None,
           samples: int | None = None) -> ParetoFront:
    """The non-dominated Jacobi differentiators for one cutoff.

    Parameters
    ----------
    order : int
        Derivative order ``n >= 0``.
    cutoff : float
        Target ``-3dB`` cutoff in Hz, ``0 < cutoff < fs/2``.
    fs : float
        Sampling rate in Hz.
    kind : {"central", "causal"}, default "central"
        Central designs use ``kappa = mu``; causal ones every ``(kappa, mu)`` pair and the
        optimal ``xi``.
    kappas : sequence of float, optional
        Values of ``kappa`` (default ``0, 0.5, 1, 2, 4``), each ``> -1``.
    mus : sequence of float, optional
        Values of ``mu`` for causal designs (default: ``kappas``).
    qs : sequence of int, optional
        Truncation orders (default ``0, 1, 2, 3, 4, 6, 8, 12, 16, 20, 24``).
    stopband : float, optional
        Lower edge (Hz) of the band where the attenuation is measured (default
        ``2 * cutoff``), ``cutoff < stopband < fs/2``.
    samples : int, optional
        Record length: candidates whose window is longer are left out.

    Returns
    -------
    ParetoFront
        ``.table``: the non-dominated candidates; ``.candidates``: all of them.

    Raises
    ------
    ValueError
        For parameters out of range, or when no candidate reaches the cutoff.

    Examples
    --------
    >>> from jacobidiff import pareto
    >>> front = pareto(1, 20.0, 1000.0, "central", kappas=(1.0, 2.0), qs=(1, 4))
    >>> [(p.kappa, p.q, p.ntaps) for p in front.table]
    [(1.0, 4, 105), (2.0, 4, 113), (2.0, 1, 41), (1.0, 1, 35)]
    >>> all(abs(p.cutoff - 20.0) < 1.0 for p in front.table)
    True
    """
    order = check.integer("order", order, low=0)
    fs = check.real("fs", fs, low=0.0, low_open=True)
    target = check.real("cutoff", cutoff, low=0.0, high=fs / 2.0, low_open=True,
                        high_open=True)
    kind = check.choice("kind", kind, KINDS)  # type: ignore[assignment]
    edge = 2.0 * target if stopband is None else check.real(
        "stopband", stopband, low=target, high=fs / 2.0, low_open=True, high_open=True)
    if samples is not None:
        samples = check.integer("samples", samples, low=2)
    ks = [check.real("kappas", k, low=-1.0, low_open=True)
          for k in (DEFAULT_KAPPAS if kappas is None else kappas)]
    ms = ks if mus is None else [check.real("mus", m, low=-1.0, low_open=True) for m in mus]
    qv = [check.integer("qs", q, low=0) for q in (DEFAULT_QS if qs is None else qs)]
    if not ks or not ms or not qv:
        raise ValueError("kappas, mus and qs must not be empty")
    pairs = [(k, k) for k in ks] if kind == "central" else [(k, m) for k in ks for m in ms]
    points = [p for k, m in pairs for q in qv
              if (p := _realize(kind, order, k, m, q, target, fs, samples, edge)) is not None]
    points = _distinct(points)
    if not points:
        raise ValueError(f"no candidate reaches cutoff {target:g} Hz at fs={fs:g} Hz"
                         + ("" if samples is None else f" within {samples} samples"))
    table = sorted(non_dominated(points), key=lambda p: (p.noise_l2, p.ntaps))
    return ParetoFront(table=tuple(table), candidates=tuple(points), order=order,
                       target=target, fs=fs, kind=kind, stopband=edge)
