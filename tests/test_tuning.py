"""Tuning to a target cutoff (SPEC §7)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import (
    ButterworthDifference,
    CausalJacobi,
    CentralJacobi,
    Design,
    SavitzkyGolay,
    cutoff,
    design,
    match_cutoff,
)


def realized_cutoff(kind: str, n: int, N: int, fs: float, **kw: float) -> float:
    cls = CentralJacobi if kind == "central" else CausalJacobi
    return cls(order=n, N=N, **kw).fir(fs, rule="exact").cutoff()  # type: ignore[arg-type]


@pytest.mark.parametrize("kind", ["causal", "central"])
@pytest.mark.parametrize("order", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("fs", [100.0, 1000.0, 10000.0])
def test_achieved_cutoff_within_one_window_step(kind: str, order: int, fs: float) -> None:
    target = 0.061 * fs  # deliberately not a round cutoff
    dsg = design(order=order, cutoff=target, fs=fs, kind=kind, kappa=2.0, mu=2.0, q=2)
    step = 2 if kind == "central" else 1
    assert dsg.filter.ntaps == dsg.N + 1 and dsg.T == pytest.approx(dsg.N / fs)
    # recompute the neighbours independently of the search
    here = realized_cutoff(kind, order, dsg.N, fs, kappa=2.0, mu=2.0, q=2)
    longer = realized_cutoff(kind, order, dsg.N + step, fs, kappa=2.0, mu=2.0, q=2)
    shorter = realized_cutoff(kind, order, dsg.N - step, fs, kappa=2.0, mu=2.0, q=2)
    assert dsg.cutoff == pytest.approx(here, rel=1e-12)
    assert dsg.step_cutoffs == pytest.approx((longer, shorter), rel=1e-12)
    assert longer < here < shorter
    assert abs(here - target) <= abs(longer - target)
    assert abs(here - target) <= abs(shorter - target)
    assert abs(here - target) <= (shorter - longer) / 2


def _dft_cutoff(taps: np.ndarray, order: int, fs: float) -> float:
    """-3 dB point of ``|sum_k h_k e^(-j w k Ts)| / w^n`` against its exact low-frequency
    limit ``|sum_k h_k ((N/2 - k) Ts)^n| / n!``: a plain DFT sum and bisection, independent
    of :func:`jacobidiff.cutoff`."""
    from scipy.optimize import brentq

    k = np.arange(taps.size)
    ref = abs(np.sum(taps * ((taps.size // 2 - k) / fs) ** order)) / math.factorial(order)

    def rel(f: float) -> float:
        h = abs(np.sum(taps * np.exp(-2j * np.pi * f * k / fs)))
        return float(h / (2 * np.pi * f) ** order / ref - 2 ** -0.5)

    # from 1 Hz: the trapezoidal order-2 taps are not exact (sum h != 0), which makes the
    # normalized amplitude dip and rise again below 0.2 Hz, far below any cutoff here
    grid = np.arange(1.0, fs / 2, 0.05)
    i = next(j for j, f in enumerate(grid) if rel(f) < 0)
    return float(brentq(rel, grid[i - 1], grid[i], xtol=1e-12))


def test_reference_points_of_the_source_at_100_hz() -> None:
    # Source §4.1.1: central Jacobi, kappa = mu = 2, q = 2, at 100 Hz; "the cutoff frequency
    # should be regulated at 8 Hz as the Butterworth filter ... after several plots, we
    # choose the best T": T = 0.16 / 0.24 / 0.28 s for orders 0 / 1 / 2. Only T is
    # published, not the cutoff those windows reach. Their -3 dB cutoffs (8.8, 6.5, 6.0 Hz,
    # by a plain DFT sum) show the source read "8 Hz" off its plots to within +10 % / -25 %,
    # so the source's T cannot be matched closer than that directly. What the published
    # numbers do fix: the cutoff scales as 1 / T (SPEC §11), so the window with an 8 Hz
    # cutoff is T_source * fc_source / 8 Hz, and design() must land on it to within one
    # step of an even window at 100 Hz (0.02 s).
    for order, source_T in ((0, 0.16), (1, 0.24), (2, 0.28)):
        source = CentralJacobi(order=order, kappa=2.0, mu=2.0, q=2, T=source_T).fir(
            100.0, "trapezoidal")
        fc_source = _dft_cutoff(source.taps, order, 100.0)
        # order 2: cutoff() discounts the trapezoidal taps' low-moment defect (2e-4 here)
        assert cutoff(source) == pytest.approx(fc_source, rel=1e-8 if order < 2 else 5e-4)
        assert 0.74 * 8.0 <= fc_source <= 1.11 * 8.0
        dsg = design(order=order, cutoff=8.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2,
                     rule="trapezoidal")
        assert abs(dsg.T - source_T * fc_source / 8.0) <= 0.02 + 1e-12
        assert dsg.relative_error == pytest.approx((dsg.cutoff - 8.0) / 8.0)


def test_design_reports_bounds_and_delay() -> None:
    dsg = design(order=1, cutoff=8.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2,
                 rule="exact")
    assert isinstance(dsg, Design) and dsg.target == 8.0
    assert dsg.delay == 0.0 and dsg.filter.lead == dsg.N // 2
    assert dsg.noise_l2 == pytest.approx(np.sqrt(np.sum(dsg.filter.taps ** 2)))
    assert dsg.noise_l1 == dsg.bounds.noise_l1
    causal = design(order=2, cutoff=25.0, fs=1000.0, kind="causal", kappa=2.0, mu=2.0, q=1,
                    rule="trapezoidal")
    assert causal.delay == pytest.approx(causal.T * causal.design.xi_value)  # type: ignore[attr-defined]


def test_minimize_search_picks_the_best_admissible_candidate() -> None:
    kappas, qs = (0.0, 1.0, 2.0), (0, 1, 2)
    best = design(order=1, cutoff=20.0, fs=500.0, kind="causal", minimize="noise_l2",
                  kappas=kappas, qs=qs)
    assert best.cutoff >= 20.0
    for k in kappas:
        for q in qs:
            cand = design(order=1, cutoff=20.0, fs=500.0, kind="causal", kappa=k, mu=k, q=q)
            if cand.cutoff >= 20.0:
                assert best.noise_l2 <= cand.noise_l2 * (1 + 1e-12)
    fast = design(order=1, cutoff=20.0, fs=500.0, kind="causal", minimize="delay",
                  kappas=kappas, qs=qs)
    assert fast.delay <= best.delay


def test_bad_targets() -> None:
    with pytest.raises(ValueError, match="cutoff"):
        design(order=1, cutoff=60.0, fs=100.0)
    with pytest.raises(ValueError, match="kind"):
        design(order=1, cutoff=8.0, fs=100.0, kind="acausal")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="too high"):
        design(order=2, cutoff=45.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2)
    # with kappa and mu free the search relaxes the cutoff instead (or raises if strict)
    with pytest.raises(ValueError, match="cutoff"):
        design(order=2, cutoff=45.0, fs=100.0, kind="central", q=2, strict=True)
    with pytest.raises(ValueError, match="minimize"):
        design(order=1, cutoff=8.0, fs=100.0, minimize="taps")  # type: ignore[arg-type]


def test_match_cutoff_continuous_and_integer() -> None:
    m = match_cutoff(lambda fb: ButterworthDifference(2, 6, fb).realize(100.0), 8.0, 1.0, 45.0)
    assert m.cutoff == pytest.approx(8.0, rel=1e-9) and m.parameter > 8.0
    # Savitzky-Golay window length: odd lattice, cutoff decreases with the window
    def sg(wl: float) -> SavitzkyGolay:
        return SavitzkyGolay(order=1, window_length=int(wl), polyorder=3)

    s = match_cutoff(lambda wl: sg(wl).realize(100.0), 8.0, 7, 101, integer_step=2,
                     increasing=False)
    wl = int(s.parameter)
    assert wl % 2 == 1
    near = [sg(w).realize(100.0).cutoff() for w in (wl - 2, wl, wl + 2)]
    assert abs(near[1] - 8.0) <= min(abs(near[0] - 8.0), abs(near[2] - 8.0))
    with pytest.raises(ValueError, match="outside"):
        match_cutoff(lambda fb: ButterworthDifference(2, 6, fb).realize(100.0), 60.0, 1.0, 45.0)


def test_cutoff_monotone_in_window_for_source_designs() -> None:
    for n in range(5):
        fcs = [realized_cutoff("causal", n, N, 1000.0, kappa=2.0, mu=2.0, q=1)
               for N in range(n + 3, 120, 7)]
        assert np.all(np.diff(fcs) < 0)
        assert not any(math.isnan(v) for v in fcs)


@settings(max_examples=20)
@given(st.integers(0, 3), st.sampled_from(["causal", "central"]), st.floats(0.01, 0.12),
       st.sampled_from([0.5, 2.0, 4.0]), st.integers(0, 2))
def test_design_picks_the_closest_window(order: int, kind: str, ratio: float, kappa: float,
                                         q: int) -> None:
    fs = 500.0
    target = ratio * fs
    step = 2 if kind == "central" else 1
    cls = CentralJacobi if kind == "central" else CausalJacobi
    degree = cls(order=order, kappa=kappa, mu=kappa, q=q, N=1000).exactness_degree
    shortest = degree + (-degree) % step  # the shortest realizable window, independently

    def fc(N: int) -> float:
        return realized_cutoff(kind, order, N, fs, kappa=kappa, mu=kappa, q=q)

    try:
        dsg = design(order=order, cutoff=target, fs=fs, kind=kind,  # type: ignore[arg-type]
                     kappa=kappa, mu=kappa, q=q)
    except ValueError as exc:
        # only allowed when even the shortest window stays more than 10 % below the target
        assert "too high" in str(exc)
        assert fc(shortest) < 0.9 * target
        return
    assert dsg.N >= shortest and dsg.N % step == 0
    here = fc(dsg.N)
    assert dsg.cutoff == pytest.approx(here, rel=1e-12)
    # both neighbours recomputed independently of the search; a missing one must really be
    # unrealizable (shorter than the exactness degree allows)
    for N, reported in ((dsg.N + step, dsg.step_cutoffs[0]), (dsg.N - step, dsg.step_cutoffs[1])):
        if N < shortest:
            assert math.isnan(reported)
            continue
        other = fc(N)
        assert reported == pytest.approx(other, rel=1e-12)
        assert abs(here - target) <= abs(other - target) * (1 + 1e-12)
    assert dsg.asymptotic_cutoff > 0


def test_configuration_errors_keep_their_own_message() -> None:
    with pytest.raises(ValueError, match="'midpoint' is not available for central"):
        design(order=1, cutoff=8.0, fs=100.0, kind="central", rule="midpoint")
    with pytest.raises(ValueError, match="singular"):
        design(order=1, cutoff=8.0, fs=100.0, kind="causal", kappa=-0.5, rule="trapezoidal")
