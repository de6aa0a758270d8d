"""Cutoff definitions and shape metrics (SPEC §5), against independent computations."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from jacobidiff import (
    ButterworthDifference,
    CausalJacobi,
    CentralJacobi,
    FIRFilter,
    cutoff,
    shape_metrics,
)
from jacobidiff.continuous import continuous_complex
from jacobidiff.cutoff import reference_gain


def mp_cutoff(filt: FIRFilter) -> float:
    """Independent -3 dB point: mpmath root of |sum h e^{-j w k}| / w^n = ref / sqrt 2."""
    h = [mp.mpf(float(v)) for v in filt.taps]
    n, fs = filt.order, filt.fs
    u = [(mp.mpf(filt.lag_samples) - k) / fs for k in range(len(h))]
    ref = abs(mp.fsum(hk * uk ** n for hk, uk in zip(h, u, strict=True))) / mp.factorial(n)

    def a(f: mp.mpf) -> mp.mpf:
        w = 2 * mp.pi * f
        s = mp.fsum(hk * mp.expj(-w * k / fs) for k, hk in enumerate(h))
        return abs(s) / w ** n - ref / mp.sqrt(2)

    # bracket by a coarse scan in plain floats, then refine in mpmath
    grid = np.linspace(fs / 20000, fs / 2, 4000)
    vals = [float(a(mp.mpf(g))) for g in grid[:: max(1, 4000 // 400)]]
    sub = grid[:: max(1, 4000 // 400)]
    i = next(j for j, v in enumerate(vals) if v < 0)
    return float(mp.findroot(a, (mp.mpf(sub[i - 1]), mp.mpf(sub[i])), solver="anderson"))


CASES = [
    ("causal", 0, 2.0, 2.0, 1, 40, 1000.0), ("causal", 1, 1.0, 3.0, 2, 60, 1000.0),
    ("causal", 2, 2.0, 2.0, 1, 54, 1000.0), ("central", 2, 2.0, 2.0, 2, 28, 100.0),
    ("central", 3, 0.5, 1.5, 2, 60, 500.0), ("causal", 4, 2.0, 2.0, 0, 80, 10000.0),
]


@pytest.mark.parametrize(("kind", "n", "kappa", "mu", "q", "N", "fs"), CASES)
def test_cutoff_matches_mpmath_root_on_the_taps(kind: str, n: int, kappa: float, mu: float,
                                                q: int, N: int, fs: float) -> None:
    cls = CentralJacobi if kind == "central" else CausalJacobi
    filt = cls(order=n, kappa=kappa, mu=mu, q=q, N=N).fir(fs, rule="exact")
    with mp.workdps(25):
        want = mp_cutoff(filt)
    assert filt.cutoff() == pytest.approx(want, rel=5e-3)
    assert filt.cutoff() == pytest.approx(want, rel=1e-8)  # in fact to root-finding accuracy


def test_reference_gain_is_one_for_exact_taps_and_the_moment_otherwise() -> None:
    d = CentralJacobi(order=2, kappa=2.0, mu=2.0, q=2, N=28)
    assert reference_gain(d.fir(100.0, rule="exact")) == pytest.approx(1.0, abs=1e-12)
    trap = d.fir(100.0, rule="trapezoidal")
    u = (trap.lag_samples - np.arange(trap.ntaps)) / 100.0
    assert reference_gain(trap) == pytest.approx(abs(np.sum(trap.taps * u ** 2)) / 2)


def test_biased_trapezoidal_taps_debias_option() -> None:
    # SPEC §4: trapezoidal taps of this design do not sum to zero, A diverges at 0 Hz
    d = CentralJacobi(order=2, kappa=2.0, mu=2.0, q=2, N=28)
    trap, exact = d.fir(100.0, rule="trapezoidal"), d.fir(100.0, rule="exact")
    assert abs(np.sum(trap.taps)) > 0.05
    literal = cutoff(trap, debias=False)
    assert literal < 0.2  # spurious notch where the constant leak cancels the w^2 term
    assert cutoff(trap) == pytest.approx(exact.cutoff(), rel=0.02)
    assert cutoff(exact, debias=False) == pytest.approx(exact.cutoff(), rel=1e-12)


def test_zero_phase_butterworth_smoother_matches_bilinear_closed_form() -> None:
    # n = 0: |H_b|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fb / fs))^(2m)) = 1/sqrt 2
    fs, fb, m = 1000.0, 25.0, 6
    bw = ButterworthDifference(order=0, filter_order=m, cutoff=fb).realize(fs)
    ratio = (math.sqrt(2.0) - 1.0) ** (1.0 / (2 * m))
    want = fs / math.pi * math.atan(ratio * math.tan(math.pi * fb / fs))
    assert bw.cutoff() == pytest.approx(want, rel=1e-7)


def test_cutoff_from_a_sampled_response_is_close() -> None:
    filt = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05).fir(1000.0, rule="exact")
    r = filt.frequency_response(np.linspace(0.0, 100.0, 2001))
    assert cutoff(r) == pytest.approx(filt.cutoff(), rel=1e-3)
    assert r.cutoff() == cutoff(r)
    with pytest.raises(ValueError, match="no -3 dB crossing"):
        filt.frequency_response(np.linspace(0.0, 5.0, 50)).cutoff()


# --- SPEC §5 qualitative facts ---------------------------------------------------------------
def test_cutoff_falls_as_the_window_grows() -> None:
    for kind, cls in (("causal", CausalJacobi), ("central", CentralJacobi)):
        fcs = [cls(order=2, kappa=2.0, mu=2.0, q=2, N=N).fir(1000.0, "exact").cutoff()
               for N in range(20, 300, 20)]
        assert np.all(np.diff(fcs) < 0), kind


def test_cutoff_rises_with_q_and_slightly_with_mu_and_kappa() -> None:
    def fc(kappa: float = 2.0, mu: float = 2.0, q: int = 1) -> float:
        return CausalJacobi(order=2, kappa=kappa, mu=mu, q=q, T=0.054).fir(1000.0,
                                                                           "exact").cutoff()
    by_q = [fc(q=q) for q in range(5)]
    assert np.all(np.diff(by_q) > 0.2 * by_q[0])  # strongly
    by_mu = [fc(mu=m) for m in (0.0, 1.0, 2.0, 3.0, 4.0)]
    by_kappa = [fc(kappa=k) for k in (0.0, 1.0, 2.0, 3.0, 4.0)]
    for seq in (by_mu, by_kappa):
        assert np.all(np.diff(seq) > 0)
        assert seq[-1] / seq[0] < 1.25  # slightly: a few percent per unit
    central = [CentralJacobi(order=2, kappa=12.0, mu=12.0, q=q, T=0.21).fir(1000.0,
                                                                           "exact").cutoff()
               for q in (2, 4, 6, 8)]
    assert np.all(np.diff(central) > 0)


def test_jacobi_stopband_is_lobed_and_falls_faster_than_butterworth() -> None:
    # the source's central configuration against its zero-phase Butterworth (order 6, 25 Hz)
    fs = 1000.0
    jac = CentralJacobi(order=2, kappa=12.0, mu=12.0, q=6, T=0.21).fir(fs, "trapezoidal")
    bw = ButterworthDifference(order=2, filter_order=6, cutoff=25.0).realize(fs)
    mj, mb = shape_metrics(jac), shape_metrics(bw)
    assert np.isfinite(mj.first_lobe_db) and mj.first_lobe_db < -40
    assert math.isnan(mb.first_lobe_db)  # monotone stopband
    assert mj.rolloff_db_per_decade < mb.rolloff_db_per_decade
    f = np.linspace(2 * mj.cutoff, 0.2 * fs, 400)
    aj = np.abs(jac.response(f)) / (2 * np.pi * f) ** 2
    ab = np.abs(bw.response(f)) / (2 * np.pi * f) ** 2
    assert np.all(aj < ab)


def test_shape_metrics_against_a_dense_scan() -> None:
    filt = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0, "exact")
    m = shape_metrics(filt)
    f = np.linspace(m.cutoff, 150.0, 200001)
    a = np.abs(filt.response(f)) / (2 * np.pi * f) ** 2
    first_min = int(np.argmax(np.diff(a) > 0))
    peak = first_min + int(np.argmax(a[first_min:first_min + 20000]))
    assert m.first_lobe_hz == pytest.approx(f[peak], abs=0.05)
    assert m.first_lobe_db == pytest.approx(20 * np.log10(a[peak]), abs=0.01)
    assert -140 < m.rolloff_db_per_decade < -60


# --- asymptotic (AlgDiff) definition ----------------------------------------------------------
def test_asymptotic_cutoff_is_where_the_kernel_asymptote_reaches_one() -> None:
    # independent: the continuous normalized amplitude times (w T)^p tends to a constant a
    # at high frequency, and a / (w_c T)^p = 1 at the asymptotic cutoff
    d = CausalJacobi(order=1, kappa=1.0, mu=3.0, q=1, T=0.1)  # kappa < mu: newest end
    p = 1 + 1 + 1.0
    fa = cutoff(d, "asymptotic")
    f = np.linspace(3000.0, 3200.0, 2001)
    a = np.abs(continuous_complex(d, f)) / (2 * np.pi * f)
    envelope = np.max(a * (2 * np.pi * f * 0.1) ** p)
    assert envelope / (2 * np.pi * fa * 0.1) ** p == pytest.approx(1.0, rel=0.02)


def test_asymptotic_cutoff_matches_algdiff() -> None:
    algdiff = pytest.importorskip("AlgDiff")
    for n, kappa, mu, q in [(2, 2.0, 2.0, 1), (1, 1.0, 3.0, 1), (0, 0.5, 2.0, 2)]:
        d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, T=0.1)
        ad = algdiff.AlgebraicDifferentiator(ts=0.001, alpha=kappa + n, beta=mu + n, N=q, T=0.1,
                                             display=False)
        assert ad.get_delay() == pytest.approx(d.delay(), rel=1e-9)
        assert cutoff(d, "asymptotic") == pytest.approx(ad.get_cutoffFreq() / (2 * np.pi),
                                                        rel=1e-9)


def test_asymptotic_needs_the_design() -> None:
    d = CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=50)
    with pytest.raises(ValueError, match="pass fs"):
        cutoff(d, "asymptotic")
    assert cutoff(d, "asymptotic", fs=1000.0) == pytest.approx(
        cutoff(CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, T=0.05), "asymptotic"))
    # a realized filter carries its design, so the asymptotic cutoff is available on it
    assert d.fir(1000.0).cutoff(definition="asymptotic") == pytest.approx(
        cutoff(d, "asymptotic", fs=1000.0))
    bare = FIRFilter(d.fir(1000.0).taps, fs=1000.0, order=1, delay=0.0)
    with pytest.raises(ValueError, match="carry"):
        bare.cutoff(definition="asymptotic")


def test_bad_definitions_and_items() -> None:
    filt = CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=50).fir(1000.0)
    with pytest.raises(ValueError, match="definition"):
        filt.cutoff(definition="-6dB")
    with pytest.raises(TypeError, match="item"):
        cutoff(np.ones(3))  # type: ignore[arg-type]
    allpass = FIRFilter([1.0], fs=10.0, order=0, delay=0.0)
    with pytest.raises(ValueError, match="never falls"):
        allpass.cutoff()
    with pytest.raises(ValueError, match="A\\(0\\+\\)"):
        FIRFilter([1.0, -1.0], fs=10.0, order=2, delay=0.0).cutoff()


def test_fir_window_comparator_cutoff_on_scipy_grid() -> None:
    # an FIR from scipy: cutoff found on a 2^16-point freqz grid
    taps = signal.firwin(39, 25.0, fs=1000.0)
    filt = FIRFilter(taps, fs=1000.0, order=0, delay=19 / 1000.0)
    f, h = signal.freqz(taps, worN=2 ** 16, fs=1000.0)
    i = int(np.argmax(np.abs(h) < 1 / np.sqrt(2)))
    assert filt.cutoff() == pytest.approx(f[i], abs=2 * (f[1] - f[0]))


@settings(max_examples=25)
@given(st.integers(0, 3), st.integers(8, 120), st.sampled_from([0.0, 1.0, 2.5]),
       st.integers(0, 2), st.floats(50.0, 20000.0), st.floats(-3.0, 3.0))
def test_cutoff_invariances(n: int, N: int, kappa: float, q: int, fs: float,
                            log_gain: float) -> None:
    # an FIR's response depends on f / fs only, and A(0+) scales with the taps
    filt = CausalJacobi(order=n, kappa=kappa, mu=1.0, q=q, N=N).fir(1000.0, rule="exact")
    fc = filt.cutoff()
    same_taps = FIRFilter(filt.taps * (1000.0 / fs) ** n, fs, n, filt.delay * 1000.0 / fs)
    assert same_taps.cutoff() == pytest.approx(fc * fs / 1000.0, rel=1e-9)
    scaled = FIRFilter(-(10.0 ** log_gain) * filt.taps, 1000.0, n, filt.delay,
                       exactness_degree=-1)
    assert scaled.cutoff() == pytest.approx(fc, rel=1e-9)


def test_complex_taps_are_measured_on_the_full_spectrum() -> None:
    # a complex (analytic-signal-like) smoother: the cutoff of its positive-frequency side
    real = CausalJacobi(order=0, kappa=2.0, mu=2.0, q=1, N=40).fir(1000.0, rule="exact")
    cplx = FIRFilter(real.taps * (1 + 0j), 1000.0, 0, real.delay)
    assert cplx.cutoff() == pytest.approx(real.cutoff(), rel=1e-9)
