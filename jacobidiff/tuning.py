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

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from . import _validation as check
from .autodesign import KAPPAS, OBJECTIVES, Candidate, DesignRelaxedWarning, Request, search
from .designs import CausalJacobi, CentralJacobi
from .discretization import RULES
from .spectra import as_spectrum, tap_mse

if TYPE_CHECKING:
    from .bounds import ErrorBounds
    from .designs import _JacobiBase
    from .filters import Filter, FIRFilter

Kind = Literal["causal", "central"]
Objective = Literal["mse", "noise_l2", "noise_l1", "delay", "attenuation"]
KINDS: tuple[str, ...] = ("causal", "central")

__all__ = ["OBJECTIVES", "Design", "DesignRelaxedWarning", "design", "match_cutoff"]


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
    objective : str
        What the choice minimized (``"mse"``, ``"noise_l2"``, ``"noise_l1"``, ``"delay"``)
        or maximized (``"attenuation"``); ``"cutoff"`` when every parameter was given and
        only the window was tuned.
    objective_value : float
        Its value for :attr:`filter` (MSE in the derivative's units², noise gains, delay
        in s, attenuation in dB).
    predicted_mse : float or None
        Mean-square error predicted by the signal and noise models
        (:func:`jacobidiff.spectra.predicted_mse`; the edges count when ``samples`` was
        given).
    active_constraints : tuple of str
        Constraints at (or within 2 % / 1 dB of) their limit: ``"max_delay"``,
        ``"min_attenuation"``, ``"samples"`` (window over 90 % of the record),
        ``"reject"``.
    relaxed : tuple of str
        Constraints that could not be met and were relaxed (``"min_attenuation"``,
        ``"max_delay"``, ``"cutoff"``); empty when the request was feasible.
    runners_up : tuple of Candidate
        The other evaluated designs, best first (feasible ones first).
    edge_filter : FIRFilter or None
        For central designs chosen with ``samples``: the shorter nested design that
        estimates the boundary samples (see :attr:`filter_with_edges`).
    reject : tuple of float
        Frequencies (Hz) where the response is exactly zero.
    """

    filter: FIRFilter
    design: _JacobiBase
    target: float
    cutoff: float
    step_cutoffs: tuple[float, float]
    N: int
    fs: float
    rule: str
    objective: str = "cutoff"
    objective_value: float = math.nan
    predicted_mse: float | None = None
    active_constraints: tuple[str, ...] = ()
    relaxed: tuple[str, ...] = ()
    runners_up: tuple[Candidate, ...] = ()
    edge_filter: FIRFilter | None = None
    reject: tuple[float, ...] = ()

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

    @property
    def filter_with_edges(self) -> FIRFilter:
        """:attr:`filter` with its boundary samples from :attr:`edge_filter` when there is
        one (``FIRFilter.with_edges``), else :attr:`filter` itself."""
        if self.edge_filter is None:
            return self.filter
        return self.filter.with_edges(self.edge_filter)

    @property
    def record(self) -> Candidate:
        """The chosen design as a row of the runner-up table."""
        d, f = self.design, self.filter
        xi = 0.5 if isinstance(d, CentralJacobi) else d.xi_value  # type: ignore[attr-defined]
        return Candidate(kind="central" if isinstance(d, CentralJacobi) else "causal",
                         kappa=d.kappa, mu=d.mu, q=d.q, xi=xi, N=self.N, cutoff=self.cutoff,
                         delay=f.delay, noise_l1=float(np.sum(np.abs(f.taps))),
                         noise_l2=float(np.sqrt(np.sum(f.taps ** 2))),
                         attenuation=(self.objective_value if self.objective == "attenuation"
                                      else math.nan),
                         predicted_mse=(math.nan if self.predicted_mse is None
                                        else self.predicted_mse),
                         objective_value=self.objective_value, feasible=not self.relaxed)

    def runner_up_table(self) -> tuple[tuple[str, ...], list[tuple[Any, ...]]]:
        """``(columns, rows)``: the chosen design first, then :attr:`runners_up`.

        Columns are :attr:`Candidate.COLUMNS` (Hz, s, dB); the CLI prints them.
        """
        rows = [self.record.row()] + [c.row() for c in self.runners_up]
        return Candidate.COLUMNS, rows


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


def design(order: int, cutoff: float, fs: float, kind: Kind = "causal",
           kappa: float | None = None, mu: float | None = None, q: int | None = None,
           xi: float | Literal["optimal"] | None = None, rule: str = "exact", *,
           minimize: Objective | None = "mse", noise: Any = None, signal: Any = None,
           max_delay: float | None = None, min_attenuation: float | None = None,
           stopband: float | None = None, samples: int | None = None,
           reject: float | Sequence[float] | None = None, strict: bool = False,
           kappas: Sequence[float] | None = None, qs: Sequence[int] | None = None) -> Design:
    """The Jacobi differentiator for a cutoff, a record and a noise: every free parameter chosen.

    The window is always chosen so that the **realized** filter's ``-3dB`` cutoff is the
    closest to ``cutoff``. Parameters left ``None`` (``kappa``, ``mu``, ``q``, and ``xi``
    of causal designs) are searched to minimize ``minimize`` under the constraints
    (:mod:`jacobidiff.autodesign` describes the search, the default models and the
    relaxation; the MSE is defined in :mod:`jacobidiff.spectra`). Given values are kept:
    with ``kappa``, ``mu`` and ``q`` all given and no constraint, the result is the window
    tuning of SPEC §7 alone.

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
    kappa, mu : float, optional
        Weight exponents (``kappa`` at the newest / future end), ``> -1``; free if None.
        When both are free they are searched tied (``kappa = mu``) for central designs and
        independently for causal ones.
    q : int, optional
        Truncation order ``>= 0``; free if None.
    xi : "optimal" or float in [0, 1], optional
        Delay ratio of causal designs (ignored for central ones). Free (None): the optimal
        root, lowered only as much as ``max_delay`` requires.
    rule : {"trapezoidal", "midpoint", "simpson", "product", "exact"}, default "exact"
        Discretization rule; the cutoff is that of the filter realized with this rule.
        ``reject`` needs ``"exact"``.
    minimize : {"mse", "noise_l2", "noise_l1", "delay", "attenuation"}, default "mse"
        ``"mse"``: the predicted mean-square error (:func:`jacobidiff.spectra.predicted_mse`
        with ``signal`` and ``noise``; when ``signal`` is given, the window of the best
        families may also move off the cutoff-matched one, from half to twice it, if that
        lowers the predicted MSE — :attr:`Design.cutoff` reports the achieved cutoff);
        ``"noise_l2"`` / ``"noise_l1"``: ``sqrt(sum h^2)`` /
        ``sum |h|`` among windows with cutoff at or above the target; ``"delay"`` (s);
        ``"attenuation"``: maximize the attenuation beyond ``stopband``. ``None`` is
        ``"mse"``.
    noise, signal : optional
        Models: a float (white noise σ), a :class:`jacobidiff.spectra.Spectrum`, a
        ``(f_hz, psd)`` pair (one-sided density) or a density callable; see
        :func:`jacobidiff.spectra.estimate_spectra` for models from data. Default: the
        signal flat up to ``cutoff``, white noise of the same density (the cutoff is where
        the signal meets the noise floor).
    max_delay : float, optional
        Largest delay in seconds (causal designs).
    min_attenuation : float, optional
        Smallest attenuation in dB (``> 0``) of the normalized amplitude
        ``|H(f)| / (2 pi f)^n`` at every ``f`` from ``stopband`` to ``fs/2``.
    stopband : float, optional
        Stopband edge in Hz, ``cutoff < stopband <= fs/2`` (default ``2 cutoff``).
    samples : int, optional
        Record length: the window (and the nested edge design) must fit in it, and the MSE
        counts the boundary estimates of ``edges="shrink"``.
    reject : float or sequence of float, optional
        Frequencies in Hz (``0 < f <= fs/2``) where the realized response must be exactly
        zero; the moment conditions are kept (:mod:`jacobidiff.rejection`).
    strict : bool, default False
        Raise ``ValueError`` instead of relaxing an infeasible request.
    kappas : sequence of float, optional
        Grid of the free weight exponents (default ``0, 0.5, 1, 2, 3, 4``).
    qs : sequence of int, optional
        Grid of a free ``q`` (default ``0 .. 30`` central, a coarse grid refined near the
        best for causal designs).

    Returns
    -------
    Design
        With the objective, the active and relaxed constraints and the runners-up.

    Raises
    ------
    ValueError
        For invalid parameters; with ``strict=True``, for an infeasible request. With all of
        ``kappa``, ``mu``, ``q`` given and no constraint, also when even the shortest
        realizable window has a cutoff more than 10 % below the target.

    Warns
    -----
    DesignRelaxedWarning
        When a constraint (or the cutoff itself) had to be relaxed.

    Examples
    --------
    >>> from jacobidiff import design
    >>> d = design(order=1, cutoff=8.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2)
    >>> d.N, round(d.cutoff, 2)
    (20, 7.69)
    >>> auto = design(order=1, cutoff=20.0, fs=1000.0, kind="central")
    >>> auto.objective, len(auto.runners_up) >= 5, abs(auto.relative_error) < 0.05
    ('mse', True, True)
    """
    order = check.integer("order", order, low=0, high=check.MAX_ORDER)
    fs = check.sampling_rate(fs, order=order)
    target = check.cutoff_frequency(cutoff, fs)
    kind = check.choice("kind", kind, KINDS)  # type: ignore[assignment]
    rule = check.choice("rule", rule, RULES)
    objective = "mse" if minimize is None else check.choice("minimize", minimize, OBJECTIVES)
    kappa_v = None if kappa is None else check.exponent("kappa", kappa)
    mu_v = None if mu is None else check.exponent("mu", mu)
    q_v = None if q is None else check.integer("q", q, low=0, high=check.MAX_Q)
    xi_v: float | str | None
    if xi is None or isinstance(xi, str):
        xi_v = None if xi is None else check.choice("xi", xi, ("optimal",))
    else:
        xi_v = check.real("xi", xi, low=0.0, high=1.0)
    delay_v = None if max_delay is None else check.real("max_delay", max_delay, low=0.0)
    att_v = (None if min_attenuation is None
             else check.real("min_attenuation", min_attenuation, low=0.0, low_open=True))
    stop_v = (None if stopband is None
              else check.real("stopband", stopband, low=target, high=fs / 2, low_open=True))
    samples_v = None if samples is None else check.integer("samples", samples, low=2)
    reject_v = _reject_frequencies(reject, fs)
    if reject_v and rule != "exact":
        raise ValueError(f"reject needs rule='exact' (the rejection conditions are added to "
                         f"its moment conditions), got rule={rule!r}")
    ks = tuple(check.real("kappas", k, low=-1.0, low_open=True)
               for k in (kappas if kappas is not None else KAPPAS))
    qv = None if qs is None else tuple(check.integer("qs", v, low=0) for v in qs)
    if not ks or (qv is not None and not qv):
        raise ValueError("kappas and qs must not be empty")
    sig = as_spectrum(signal, "signal")
    noi = as_spectrum(noise, "noise")
    from .autodesign import default_models

    sig_m, noi_m = default_models(target, fs, sig, noi)
    constrained = (delay_v is not None or att_v is not None or samples_v is not None
                   or bool(reject_v))
    free_window = objective == "mse" and sig is not None
    if (kappa_v is not None and mu_v is not None and q_v is not None and not constrained
            and objective == "mse" and not free_window):
        tuned = _tune_window(kind, order, target, fs, kappa_v, mu_v, q_v,
                             "optimal" if xi_v is None else xi_v, rule)
        f = tuned.filter
        mse = float(tap_mse(f.taps, f.lag_samples, fs, order, sig_m, noi_m)[0])
        return dataclasses.replace(tuned, objective="cutoff", objective_value=mse,
                                   predicted_mse=mse)
    req = Request(order=order, target=target, fs=fs, kind=kind, kappa=kappa_v, mu=mu_v,
                  q=q_v, xi=xi_v, rule=rule, minimize=objective, signal=sig_m, noise=noi_m,
                  max_delay=delay_v, min_attenuation=att_v, stopband=stop_v,
                  samples=samples_v, reject=reject_v, kappas=ks, qs=qv,
                  free_window=free_window)
    out = search(req, strict=bool(strict))
    best = out.best
    return Design(filter=out.filter, design=out.filter.design, target=target,
                  cutoff=best.cutoff, step_cutoffs=out.step_cutoffs, N=best.N, fs=fs,
                  rule=rule, objective=objective, objective_value=best.objective_value,
                  predicted_mse=best.predicted_mse, active_constraints=out.active_constraints,
                  relaxed=out.relaxed, runners_up=out.runners_up, edge_filter=out.edge_filter,
                  reject=reject_v)


def _reject_frequencies(reject: float | Sequence[float] | None, fs: float) -> tuple[float, ...]:
    if reject is None:
        return ()
    values = np.atleast_1d(np.asarray(reject, dtype=float))
    if values.ndim != 1:
        raise ValueError(f"reject must be a frequency or a 1-D sequence of frequencies in Hz, "
                         f"got shape {values.shape}")
    out = []
    for f in values:
        out.append(check.real("reject", float(f), low=0.0, high=fs / 2, low_open=True))
    return tuple(sorted(set(out)))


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
