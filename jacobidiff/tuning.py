"""Tuning differentiators to a target cutoff frequency (SPEC §7).

:func:`design` chooses the window of a Jacobi differentiator so that the **realized
discrete filter** (not the continuous kernel) has the ``-3dB`` cutoff closest to the
target; optionally it also searches ``kappa = mu`` and ``q`` for the smallest noise gain
or delay. :func:`match_cutoff` does the same for any filter family with one scalar or
integer knob (the comparators).

The continuous cutoff scales exactly as ``1/T``; it gives the starting window, and the
search then walks over the integer window (even for central designs) on the discrete
filter until the target is bracketed. The discrete cutoff decreases monotonically with
the window for every design the source uses (checked in the tests).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from . import _validation as check
from .designs import CausalJacobi, CentralJacobi
from .discretization import RULES

if TYPE_CHECKING:
    from .bounds import ErrorBounds
    from .designs import _JacobiBase
    from .filters import Filter, FIRFilter

Kind = Literal["causal", "central"]
Objective = Literal["noise_l2", "noise_l1", "delay"]
KINDS: tuple[str, ...] = ("causal", "central")
OBJECTIVES: tuple[str, ...] = ("noise_l2", "noise_l1", "delay")


@dataclass(frozen=True)
class Design:
    """A tuned differentiator: what was asked and what was achieved.

    Attributes
    ----------
    filter : FIRFilter
        The realized filter.
    design : CausalJacobi or CentralJacobi
        The design object (window given by ``N``).
    target : float
        Requested ``-3dB`` cutoff in Hz.
    cutoff : float
        Achieved ``-3dB`` cutoff of :attr:`filter` in Hz.
    step_cutoffs : tuple of float
        Cutoffs (Hz) of the neighbouring windows ``N + step`` and ``N - step`` (``nan`` when
        that window is not realizable): the quantization of the achievable cutoffs
        around the target.
    N : int
        Window length in sampling intervals.
    fs : float
        Sampling rate in Hz.
    rule : str
        Discretization rule.
    """

    filter: FIRFilter
    design: _JacobiBase
    target: float
    cutoff: float
    step_cutoffs: tuple[float, float]
    N: int
    fs: float
    rule: str

    @property
    def T(self) -> float:
        """Window length in seconds."""
        return self.N / self.fs

    @property
    def delay(self) -> float:
        """Delay of the filter in seconds."""
        return self.filter.delay

    @property
    def bounds(self) -> ErrorBounds:
        """Error bounds of the realized filter."""
        return self.filter.error_bounds()

    @property
    def noise_l1(self) -> float:
        """``sum |h_k|``."""
        return self.bounds.noise_l1

    @property
    def noise_l2(self) -> float:
        """``sqrt(sum h_k^2)``."""
        return self.bounds.noise_l2

    @property
    def asymptotic_cutoff(self) -> float:
        """AlgDiff's asymptotic corner (Hz) of the continuous kernel of :attr:`design`."""
        from .cutoff import cutoff

        return cutoff(self.design, "asymptotic", fs=self.fs)

    @property
    def relative_error(self) -> float:
        """``(cutoff - target) / target``."""
        return (self.cutoff - self.target) / self.target


def _make(kind: str, order: int, kappa: float, mu: float, q: int, xi: float | str,
          N: int) -> CausalJacobi | CentralJacobi:
    if kind == "central":
        return CentralJacobi(order=order, kappa=kappa, mu=mu, q=q, N=N)
    return CausalJacobi(order=order, kappa=kappa, mu=mu, q=q, N=N, xi=xi)  # type: ignore[arg-type]


@functools.lru_cache(maxsize=256)
def _cutoff_constant(kind: str, order: int, kappa: float, mu: float, q: int,
                     xi: float | str) -> float:
    """``c`` with continuous cutoff ``c / T`` (Hz, T in s) for the design family."""
    from .continuous import continuous_cutoff

    probe = _make(kind, order, kappa, mu, q, xi, 2)
    return continuous_cutoff(probe, fs=1.0) * 2.0


def _tune_window(kind: str, order: int, target: float, fs: float, kappa: float, mu: float,
                 q: int, xi: float | str, rule: str) -> Design:
    step = 2 if kind == "central" else 1
    probe = _make(kind, order, kappa, mu, q, xi, 1000 * step)
    c = _cutoff_constant(kind, order, kappa, mu, q, xi)
    degree = probe.exactness_degree
    n_min = degree + (1 if rule == "midpoint" else 0)
    if rule == "simpson":
        step = 2
    n_min = max(n_min, 1)
    n_min += (-n_min) % step

    @functools.cache
    def fc(N: int) -> float:
        if N < n_min:
            return math.nan
        try:
            return _make(kind, order, kappa, mu, q, xi, N).fir(fs, rule).cutoff()  # type: ignore[arg-type]
        except ValueError:
            return math.nan

    guess = max(n_min, round(c * fs / target))
    guess += (-guess) % step
    # realize once outside the search so that a configuration error (a rule the kind does
    # not offer, a weight singular for the rule) reaches the user with its own message
    _make(kind, order, kappa, mu, q, xi, guess).fir(fs, rule)  # type: ignore[arg-type]
    N = guess
    # walk until the target is bracketed: fc(N) >= target >= fc(N + step)
    for _ in range(100000):
        here = fc(N)
        if math.isnan(here):
            if N <= n_min:
                N += step
                continue
            raise ValueError(f"no realizable window near N={N} for cutoff {target:g} Hz")
        if here < target:
            if N - step < n_min or math.isnan(fc(N - step)):
                break  # even the shortest window is below the target: take it
            N -= step
            continue
        nxt = fc(N + step)
        if nxt <= target:
            if target - nxt < here - target:
                N += step
            break
        N += step
    achieved = fc(N)
    if math.isnan(achieved):
        raise ValueError(f"cutoff {target:g} Hz is not reachable at fs={fs:g} Hz")
    if achieved < 0.9 * target and math.isnan(fc(N - step)):
        raise ValueError(f"cutoff {target:g} Hz is too high for fs={fs:g} Hz with this design: "
                         f"the shortest realizable window (N={N}) reaches {achieved:g} Hz")
    design_obj = _make(kind, order, kappa, mu, q, xi, N)
    filt = design_obj.fir(fs, rule)  # type: ignore[arg-type]
    return Design(filter=filt, design=design_obj, target=target, cutoff=achieved,
                  step_cutoffs=(fc(N + step), fc(N - step)), N=N, fs=fs, rule=rule)


def design(order: int, cutoff: float, fs: float, kind: Kind = "causal", kappa: float = 2.0,
           mu: float = 2.0, q: int = 1, xi: float | Literal["optimal"] = "optimal",
           rule: str = "exact", *, minimize: Objective | None = None,
           kappas: Sequence[float] | None = None, qs: Sequence[int] | None = None) -> Design:
    """Jacobi differentiator whose realized ``-3dB`` cutoff is closest to ``cutoff``.

    Parameters
    ----------
    order : int
        Derivative order ``n >= 0``.
    cutoff : float
        Target ``-3dB`` cutoff in Hz (definition of :func:`jacobidiff.cutoff.cutoff`),
        ``0 < cutoff < fs/2``.
    fs : float
        Sampling rate in Hz.
    kind : {"causal", "central"}
        Causal (on-line, delay ``T xi``) or central (off-line, zero delay, even window).
    kappa, mu : float
        Weight exponents (``kappa`` at the newest / future end).
    q : int
        Truncation order.
    xi : "optimal" or float
        Delay ratio of causal designs (ignored for central ones).
    rule : {"trapezoidal", "midpoint", "simpson", "product", "exact"}, default "exact"
        Discretization rule; the cutoff is that of the filter realized with this rule.
    minimize : {"noise_l2", "noise_l1", "delay"}, optional
        Also search ``kappa = mu`` over ``kappas`` and ``q`` over ``qs``: each candidate is
        tuned to the target, and the one with the smallest objective among those whose
        achieved cutoff is at least the target (or, if none is, the closest) is returned.
    kappas : sequence of float, optional
        Values of ``kappa = mu`` searched when ``minimize`` is given (default
        ``0, 0.5, 1, 2, 3, 4``).
    qs : sequence of int, optional
        Values of ``q`` searched (default ``0 .. 3``).

    Returns
    -------
    Design

    Raises
    ------
    ValueError
        For invalid parameters, or when even the shortest realizable window has a
        cutoff more than 10 % below the target (the target is too high for ``fs``).

    Examples
    --------
    >>> from jacobidiff import design
    >>> d = design(order=1, cutoff=8.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2)
    >>> d.N, round(d.cutoff, 2)
    (20, 7.69)
    """
    order = check.integer("order", order, low=0)
    fs = check.real("fs", fs, low=0.0, low_open=True)
    target = check.real("cutoff", cutoff, low=0.0, high=fs / 2, low_open=True, high_open=True)
    kind = check.choice("kind", kind, KINDS)  # type: ignore[assignment]
    rule = check.choice("rule", rule, RULES)
    kappa = check.real("kappa", kappa, low=-1.0, low_open=True)
    mu = check.real("mu", mu, low=-1.0, low_open=True)
    q = check.integer("q", q, low=0)
    if minimize is None:
        return _tune_window(kind, order, target, fs, kappa, mu, q, xi, rule)
    check.choice("minimize", minimize, OBJECTIVES)
    ks = [check.real("kappas", k, low=-1.0, low_open=True)
          for k in (kappas if kappas is not None else (0.0, 0.5, 1.0, 2.0, 3.0, 4.0))]
    qv = [check.integer("qs", v, low=0) for v in (qs if qs is not None else (0, 1, 2, 3))]
    if not ks or not qv:
        raise ValueError("kappas and qs must not be empty")
    candidates: list[Design] = []
    for k in ks:
        for qq in qv:
            try:
                candidates.append(_tune_window(kind, order, target, fs, k, k, qq, xi, rule))
            except ValueError:
                continue
    if not candidates:
        raise ValueError(f"no candidate reaches cutoff {target:g} Hz at fs={fs:g} Hz")

    def objective(d: Design) -> float:
        if minimize == "delay":
            return d.delay
        return d.noise_l1 if minimize == "noise_l1" else d.noise_l2

    ok = [d for d in candidates if d.cutoff >= target]
    pool = ok or [min(candidates, key=lambda d: abs(d.cutoff - target))]
    return min(pool, key=objective)


@dataclass(frozen=True)
class Match:
    """Result of :func:`match_cutoff`: the filter, its parameter and achieved cutoff (Hz)."""

    filter: Filter
    parameter: float
    target: float
    cutoff: float


def match_cutoff(make: Callable[[float], Filter], target: float, lo: float, hi: float, *,
                 integer_step: int = 0, increasing: bool = True) -> Match:
    """Tune one parameter of any filter family so its ``-3dB`` cutoff matches ``target``.

    Parameters
    ----------
    make : callable
        ``make(p)`` returns the filter for parameter value ``p``.
    target : float
        Target cutoff in Hz.
    lo, hi : float
        Search interval of the parameter; the cutoff must be monotone on it.
    integer_step : int, default 0
        ``0``: continuous parameter (Brent's method). ``> 0``: integer parameter on the
        lattice ``lo, lo + step, ...`` (bisection), the value with the closest cutoff is
        returned.
    increasing : bool, default True
        Whether the cutoff increases with the parameter (a Butterworth cutoff) or
        decreases (a window length).

    Examples
    --------
    >>> from jacobidiff import ButterworthDifference
    >>> from jacobidiff.tuning import match_cutoff
    >>> m = match_cutoff(lambda fb: ButterworthDifference(1, 6, fb).realize(100.0), 8.0, 1.0, 45.0)
    >>> round(m.cutoff, 6)
    8.0
    """
    from scipy import optimize

    target = check.real("target", target, low=0.0, low_open=True)

    def fc(p: float) -> float:
        return make(p).cutoff()

    sign = 1.0 if increasing else -1.0
    if integer_step == 0:
        g_lo, g_hi = fc(lo) - target, fc(hi) - target
        if sign * g_lo > 0 or sign * g_hi < 0:
            raise ValueError(f"target {target:g} Hz is outside the cutoffs reachable on "
                             f"[{lo:g}, {hi:g}]: {fc(lo):g} .. {fc(hi):g} Hz")
        p = float(optimize.brentq(lambda x: fc(x) - target, lo, hi, rtol=1e-12, xtol=1e-12))
    else:
        a, b = int(lo), int(hi)
        if sign * (fc(a) - target) > 0 or sign * (fc(b) - target) < 0:
            raise ValueError(f"target {target:g} Hz is outside the cutoffs reachable on "
                             f"[{a}, {b}]: {fc(a):g} .. {fc(b):g} Hz")
        while b - a > integer_step:
            mid = a + ((b - a) // (2 * integer_step)) * integer_step
            mid = max(mid, a + integer_step)
            if sign * (fc(mid) - target) <= 0:
                a = mid
            else:
                b = mid
        p = float(a if abs(fc(a) - target) <= abs(fc(b) - target) else b)
    filt = make(int(p) if integer_step else p)
    return Match(filter=filt, parameter=p, target=target, cutoff=filt.cutoff())
