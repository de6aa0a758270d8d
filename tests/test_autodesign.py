"""The automatic design (SPEC §11): free parameters, objectives, constraints, relaxation."""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import CausalJacobi, CentralJacobi, cutoff, design
from jacobidiff.autodesign import Candidate
from jacobidiff.spectra import estimate_spectra, predicted_mse
from jacobidiff.tuning import DesignRelaxedWarning


def normalized_amplitude(filt: object, f: np.ndarray) -> np.ndarray:
    """``|H(f)| / (2 pi f)^n`` by a direct sum over the taps (independent of the library)."""
    h = np.asarray(filt.taps)  # type: ignore[attr-defined]
    fs, n = filt.fs, filt.order  # type: ignore[attr-defined]
    k = np.arange(h.size)
    resp = np.exp(-2j * np.pi * np.outer(f, k) / fs) @ h
    return np.abs(resp) / (2 * np.pi * f) ** n


def test_given_parameters_are_kept_and_the_filter_is_unchanged() -> None:
    d = design(1, 8.0, 100.0, kind="central", kappa=2.0, mu=2.0, q=2)
    ref = CentralJacobi(order=1, kappa=2.0, mu=2.0, q=2, N=d.N).fir(100.0, "exact")
    assert np.array_equal(d.filter.taps, ref.taps) and d.N == 20
    assert d.objective == "cutoff" and d.relaxed == () and d.runners_up == ()
    # fixing q only: kappa = mu searched, q kept
    part = design(1, 20.0, 1000.0, kind="central", q=4)
    assert part.design.q == 4 and part.design.kappa == part.design.mu
    # fixing kappa only on a causal design: mu searched independently
    causal = design(1, 20.0, 1000.0, kind="causal", kappa=1.0, qs=range(4))
    assert causal.design.kappa == 1.0
    assert {c.mu for c in causal.runners_up} - {1.0}


def test_automatic_filter_equals_the_design_objects_realization() -> None:
    d = design(2, 25.0, 1000.0, kind="central")
    obj = d.design
    ref = CentralJacobi(order=2, kappa=obj.kappa, mu=obj.mu, q=obj.q, N=d.N).fir(1000.0, "exact")
    assert np.allclose(d.filter.taps, ref.taps, rtol=1e-8, atol=1e-10 * np.abs(ref.taps).max())
    assert d.filter.exactness_degree == ref.exactness_degree and d.filter.lead == ref.lead
    assert d.cutoff == pytest.approx(cutoff(ref), rel=1e-9)


def test_design_reports_why_it_won() -> None:
    d = design(1, 20.0, 1000.0, kind="central")
    assert d.objective == "mse" and d.objective_value == pytest.approx(d.predicted_mse)
    assert len(d.runners_up) >= 5 and all(isinstance(c, Candidate) for c in d.runners_up)
    feasible = [c.objective_value for c in d.runners_up if c.feasible]
    assert all(d.objective_value <= v * (1 + 1e-12) for v in feasible)
    assert feasible == sorted(feasible)
    cols, rows = d.runner_up_table()
    assert cols == Candidate.COLUMNS and len(rows) == len(d.runners_up) + 1
    assert rows[0][cols.index("N")] == d.N and rows[0][cols.index("q")] == d.design.q
    # each runner-up's objective is the MSE of its own realization (recomputed here)
    r = d.runners_up[0]
    other = CentralJacobi(order=1, kappa=r.kappa, mu=r.mu, q=r.q, N=r.N).fir(1000.0, "exact")
    from jacobidiff.autodesign import default_models

    sig, noi = default_models(20.0, 1000.0, None, None)
    assert predicted_mse(other, sig, noi) == pytest.approx(r.objective_value, rel=1e-6)
    assert cutoff(other) == pytest.approx(r.cutoff, rel=1e-9)


def test_source_signal_near_the_best_jacobi() -> None:
    """§3.2.2 (4/9/15 Hz, uniform 0.3 + 200 Hz 0.2, 1 kHz, 5 s, 20 Hz, first derivative)."""
    from figures.chapter3 import noise_causal, signal_and_derivatives

    fs = 1000.0
    t = np.arange(0, 5, 1 / fs)
    x, dx, _ = signal_and_derivatives(t)
    y = x + noise_causal(t, np.random.default_rng(1))

    def rmse(filt: object) -> float:
        # without the first and last 100 samples, on the outputs with a complete window
        e = filt.apply(y)[100:-100] - dx[100:-100]  # type: ignore[attr-defined]
        return float(np.sqrt(np.nanmean(e ** 2)))

    today = rmse(design(1, 20.0, fs, kind="central", kappa=2.0, mu=2.0, q=1).filter)
    auto = rmse(design(1, 20.0, fs, kind="central").filter)
    sig, noi = estimate_spectra(y, fs, 20.0)
    welch = rmse(design(1, 20.0, fs, kind="central", signal=sig, noise=noi).filter)
    best_known = rmse(design(1, 20.0, fs, kind="central", kappa=2.0, mu=2.0, q=24).filter)
    assert auto <= 1.05 * best_known and welch <= 1.05 * best_known
    assert today > 3 * auto


@settings(max_examples=12, deadline=None)
@given(order=st.integers(0, 3), kind=st.sampled_from(["causal", "central"]),
       fs=st.sampled_from([100.0, 1000.0]), ratio=st.floats(0.01, 0.2),
       which=st.sampled_from(["max_delay", "min_attenuation", "samples"]),
       amount=st.floats(0.0, 1.0))
def test_constraints_are_honoured_or_reported_relaxed(order: int, kind: str, fs: float,
                                                      ratio: float, which: str,
                                                      amount: float) -> None:
    target = ratio * fs
    kwargs: dict[str, float | int] = {}
    if which == "max_delay":
        kwargs["max_delay"] = amount * 0.5 / target
    elif which == "min_attenuation":
        kwargs["min_attenuation"] = 10.0 + 50.0 * amount
        kwargs["stopband"] = min(fs / 2, 3.0 * target)
    else:
        kwargs["samples"] = 8 + int(amount * 400)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d = design(order, target, fs, kind=kind, **kwargs)  # type: ignore[arg-type]
    relaxed_warnings = [w for w in caught if issubclass(w.category, DesignRelaxedWarning)]
    assert bool(relaxed_warnings) == bool(d.relaxed)
    for name in d.relaxed:
        assert name in str(relaxed_warnings[0].message)
    assert np.all(np.isfinite(d.filter.taps))
    if which == "max_delay" and "max_delay" not in d.relaxed:
        assert d.delay <= kwargs["max_delay"] * (1 + 1e-9) + 1e-15
    if which == "min_attenuation" and "min_attenuation" not in d.relaxed:
        f = np.linspace(kwargs["stopband"], fs / 2, 20001)
        worst = -20 * np.log10(normalized_amplitude(d.filter, f).max())
        assert worst >= kwargs["min_attenuation"] - 0.01
    if which == "samples":
        assert d.filter.ntaps <= kwargs["samples"]  # always: the window must fit
        if d.edge_filter is not None:
            assert d.edge_filter.ntaps <= d.filter.ntaps
            y = d.filter_with_edges.apply(np.ones(int(kwargs["samples"])), edges="shrink")
            assert np.all(np.isfinite(y))
    if "cutoff" not in d.relaxed:
        step = 2 if kind == "central" else 1
        # the target lies between this window's cutoff and a neighbour's
        values = sorted((d.cutoff, *(c for c in d.step_cutoffs if math.isfinite(c))))
        lo, hi = values[0], values[-1]
        assert lo <= target <= hi or abs(d.cutoff - target) <= 1e-3 * target
        assert d.N % step == 0


@settings(max_examples=15, deadline=None)
@given(order=st.integers(0, 4), kind=st.sampled_from(["causal", "central"]),
       fs=st.sampled_from([50.0, 100.0, 1000.0, 10000.0]), ratio=st.floats(1e-3, 0.449),
       samples=st.one_of(st.none(), st.integers(8, 2000)))
def test_never_fails_in_the_documented_domain(order: int, kind: str, fs: float, ratio: float,
                                              samples: int | None) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DesignRelaxedWarning)
        d = design(order, ratio * fs, fs, kind=kind, samples=samples)  # type: ignore[arg-type]
    assert np.all(np.isfinite(d.filter.taps)) and d.filter.order == order
    if samples is not None:
        assert d.filter.ntaps <= samples
    assert math.isfinite(d.cutoff) and d.cutoff > 0


def _exact_moments(taps: np.ndarray, lag: float, fs: float, degree: int) -> list[mpmath.mpf]:
    """``sum_k h_k ((lag - k) / fs)^m`` in 50-digit arithmetic on the float taps."""
    with mpmath.workdps(50):
        h = [mpmath.mpf(float(v)) for v in taps]
        x = [(mpmath.mpf(float(lag)) - k) / mpmath.mpf(fs) for k in range(len(h))]
        return [mpmath.fsum(hk * xk ** m for hk, xk in zip(h, x, strict=True))
                for m in range(degree + 1)]


@pytest.mark.parametrize(("order", "kind", "reject"), [
    (1, "central", (50.0,)),
    (2, "central", (50.0, 150.0)),
    (1, "causal", (60.0, 180.0, 500.0)),
    (0, "causal", (100.0,)),
])
def test_rejected_frequencies_are_exact_zeros_with_moments_intact(
        order: int, kind: str, reject: tuple[float, ...]) -> None:
    fs = 1000.0
    d = design(order, 20.0, fs, kind=kind, reject=reject)  # type: ignore[arg-type]
    assert d.reject == tuple(sorted(reject)) and "reject" in d.active_constraints
    f = d.filter
    passband = normalized_amplitude(f, np.array([0.2 * 20.0]))[0]
    assert passband == pytest.approx(1.0, abs=0.05)
    att = normalized_amplitude(f, np.asarray(reject)) / passband
    assert np.all(att <= 1e-6)  # -120 dB relative to the pass band
    # the moment conditions, checked in 50-digit arithmetic on the taps themselves
    degree = f.exactness_degree
    assert degree is not None and degree >= order + (0 if d.design.q == 0 else 1)
    moments = _exact_moments(f.taps, f.lag_samples, fs, degree)
    scale = [float(mpmath.fsum(abs(float(h)) * abs((f.lag_samples - k) / fs) ** m
                               for k, h in enumerate(f.taps))) for m in range(degree + 1)]
    for m, (got, size) in enumerate(zip(moments, scale, strict=True)):
        expected = math.factorial(order) if m == order else 0.0
        # SPEC §4: sum_k h_k (T xi - k Ts)^m = n! [m == n]
        assert abs(float(got) - expected) <= 1e-9 * max(size, 1.0), m
    # exact on a polynomial of the design's degree
    t = np.arange(400) / fs
    coeffs = np.random.default_rng(5).normal(size=degree + 1)
    x = np.polyval(coeffs, t)
    truth = np.polyval(np.polyder(coeffs, order), t - f.delay) if order else np.polyval(
        coeffs, t - f.delay)
    est = f.apply(x)
    ok = np.isfinite(est)
    assert np.allclose(est[ok], truth[ok], rtol=1e-6, atol=1e-6 * np.abs(truth).max())


def test_reject_keeps_the_record_limit_and_needs_the_exact_rule() -> None:
    d = design(1, 10.0, 100.0, kind="central", reject=[25.0], samples=60)
    assert d.filter.ntaps <= 60
    with pytest.raises(ValueError, match="rule='exact'"):
        design(1, 10.0, 100.0, rule="trapezoidal", reject=[25.0])


def test_infeasible_requests_are_relaxed_or_raise_when_strict() -> None:
    kwargs = dict(order=1, cutoff=20.0, fs=1000.0, kind="central", min_attenuation=200.0,
                  stopband=30.0)
    with pytest.warns(DesignRelaxedWarning, match="min_attenuation"):
        d = design(**kwargs)  # type: ignore[arg-type]
    assert d.relaxed == ("min_attenuation",)
    # the relaxed choice is the best attenuation among those evaluated
    assert all(d.objective_value <= c.objective_value * (1 + 1e-9) or not c.feasible
               for c in d.runners_up)
    with pytest.raises(ValueError, match=r"min_attenuation.*strict"):
        design(**kwargs, strict=True)  # type: ignore[arg-type]
    # a cutoff far too low for an 8-sample record: the cutoff is relaxed, the window fits
    with pytest.warns(DesignRelaxedWarning, match="cutoff"):
        short = design(1, 1.0, 1000.0, kind="causal", samples=8)
    assert short.relaxed == ("cutoff",) and short.filter.ntaps <= 8
    # a delay below one sample on a causal design is met (smaller or zero xi), not relaxed
    tight = design(1, 20.0, 1000.0, kind="causal", max_delay=0.0005)
    assert tight.delay <= 0.0005 * (1 + 1e-9) and tight.relaxed == ()
    # a binding delay is reported active
    held = design(1, 20.0, 1000.0, kind="causal", max_delay=0.01)
    assert held.delay <= 0.01 * (1 + 1e-9) and "max_delay" in held.active_constraints


def test_issue_cases() -> None:
    # 29.75 Hz at 100 Hz used to raise: shorter, higher-q designs reach it
    d = design(1, 29.75, 100.0, kind="central")
    longer, shorter = d.step_cutoffs
    assert d.relaxed == ()
    assert (shorter >= 29.75 >= d.cutoff) or (d.cutoff >= 29.75 >= longer)
    # 400-sample records at 100 Hz: the window (and its edges) fit in the record
    rec = design(2, 5.0, 100.0, kind="central", samples=400)
    assert rec.filter.ntaps <= 400
    y = rec.filter_with_edges.apply(np.sin(np.arange(400) / 10.0), edges="shrink")
    assert np.all(np.isfinite(y))


def test_objectives() -> None:
    # a grid small enough that every family is realized exactly: compare with each one
    kw = dict(order=1, cutoff=20.0, fs=1000.0, kind="causal", kappas=(0.0, 2.0), qs=range(3))
    mse = design(**kw)  # type: ignore[arg-type]
    l2 = design(**kw, minimize="noise_l2")  # type: ignore[arg-type]
    l1 = design(**kw, minimize="noise_l1")  # type: ignore[arg-type]
    every = [design(1, 20.0, 1000.0, kind="causal", kappa=k, mu=m, q=q)
             for k in (0.0, 2.0) for m in (0.0, 2.0) for q in range(3)]
    admissible = [d for d in every if d.cutoff >= 20.0]
    assert admissible and l2.cutoff >= 20.0 and l1.cutoff >= 20.0
    assert l2.noise_l2 <= min(d.noise_l2 for d in admissible) * (1 + 1e-9)
    assert l1.noise_l1 <= min(d.noise_l1 for d in admissible) * (1 + 1e-9)
    assert mse.predicted_mse <= min(d.predicted_mse for d in every) * (1 + 1e-9)  # type: ignore[type-var]
    delay = design(**kw, minimize="delay")  # type: ignore[arg-type]
    assert delay.delay == 0.0 and delay.objective_value == 0.0  # free xi: delay-free
    att = design(**kw, minimize="attenuation", stopband=60.0)  # type: ignore[arg-type]
    f = np.linspace(60.0, 500.0, 20001)
    got = -20 * np.log10(normalized_amplitude(att.filter, f).max())
    assert got == pytest.approx(att.objective_value, abs=0.01)
    for other in (mse, l2, l1):
        assert got >= -20 * np.log10(normalized_amplitude(other.filter, f).max()) - 0.01


def test_bad_input_names_the_parameter() -> None:
    cases = [
        (dict(minimize="fast"), "minimize"),
        (dict(reject=[0.0]), "reject"),
        (dict(reject=[600.0]), "reject"),
        (dict(samples=1), "samples"),
        (dict(max_delay=-1.0), "max_delay"),
        (dict(min_attenuation=0.0), "min_attenuation"),
        (dict(min_attenuation=40.0, stopband=10.0), "stopband"),
        (dict(kappas=[]), "kappas"),
        (dict(qs=[-1]), "qs"),
        (dict(kappa=-2.0), "kappa"),
        (dict(xi=1.5), "xi"),
    ]
    for kwargs, name in cases:
        with pytest.raises(ValueError, match=name):
            design(1, 20.0, 1000.0, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="noise"):
        design(1, 20.0, 1000.0, noise="loud")
    with pytest.raises(ValueError, match="cutoff"):
        design(1, 600.0, 1000.0)


def test_causal_search_uses_unequal_exponents() -> None:
    d = design(1, 20.0, 1000.0, kind="causal")
    pairs = {(c.kappa, c.mu) for c in d.runners_up} | {(d.design.kappa, d.design.mu)}
    assert any(k != m for k, m in pairs)
    assert isinstance(d.design, CausalJacobi)


@pytest.mark.slow
def test_source_signal_within_5_percent_of_the_brute_force_grid() -> None:
    """κ = μ ∈ {0, .5, 1, 2, 3, 4}, q ≤ 30, every window from 0.4 to 2.5 times the
    cutoff-matched one: the automatic central design with the record's Welch models is
    within 5 % of the grid's best RMSE on the §3.2.2 signal (first and last 100 samples
    left out). (Measured: grid 2.467, automatic 2.564; the cutoff-matched default 2.704.)"""
    from scipy import signal as sps

    from figures.chapter3 import noise_causal, signal_and_derivatives
    from jacobidiff.autodesign import fast_taps

    fs = 1000.0
    t = np.arange(0, 5, 1 / fs)
    x, dx, _ = signal_and_derivatives(t)
    y = x + noise_causal(t, np.random.default_rng(1))

    def rmse_of_taps(h: np.ndarray) -> float:
        lead = (h.size - 1) // 2
        est = sps.fftconvolve(y, h, mode="full")[lead:lead + y.size]
        est[: h.size - 1 - lead] = np.nan
        est[y.size - lead:] = np.nan
        e = est[100:-100] - dx[100:-100]
        return float(np.sqrt(np.nanmean(e ** 2)))

    best = math.inf
    for k in (0.0, 0.5, 1.0, 2.0, 3.0, 4.0):
        for q in range(0, 31, 2):  # odd q repeats q - 1 for central kappa = mu
            n_c = design(1, 20.0, fs, kind="central", kappa=k, mu=k, q=q).N
            for N in range(max(q + 2, int(0.4 * n_c)) // 2 * 2, int(2.5 * n_c), 2):
                if N + 1 > y.size - 200:
                    break
                best = min(best, rmse_of_taps(fast_taps("central", 1, k, k, q, "optimal", N,
                                                        fs)[0]))
    sig, noi = estimate_spectra(y, fs, 20.0)
    auto = rmse_of_taps(design(1, 20.0, fs, kind="central", signal=sig, noise=noi).filter.taps)
    assert auto <= 1.05 * best, (auto, best)
