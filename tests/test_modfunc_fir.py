"""FIR realization of modulating functions: alignment, normalization, responses (Fig. 2.1).

The frequency-domain claims of the source (§2.2.1–§2.2.2) are checked on the complex
responses ``FIRFilter.response(f)`` computed here, not on plots.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy import integrate

from jacobidiff import CausalJacobi, FIRFilter
from modfunc import FMF, HMF, JMF, SMF, ModulatingFunction, NormalizedJMF

FS = 1000.0


def signal(t: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.sin(7.0 * t + 0.4) + 0.3 * np.cos(23.0 * t) + 0.2 * t ** 2


@pytest.mark.parametrize("g", [JMF(3, 7, 0.05), SMF(4.5, 0.05), NormalizedJMF(10, 2, 0.05),
                               FMF(2, 10, 0.3, 0.05), HMF(2, 3, 0.05)], ids=lambda g: g.label)
@pytest.mark.parametrize("k", [0, 1, 2])
def test_filter_output_is_the_window_integral_with_origin_at_the_oldest_sample(
        g: ModulatingFunction, k: int) -> None:
    """apply(x)[i] = trapezoid of g^(k)(t - (t_i - T)) x(t) over [t_i - T, t_i]."""
    h = g.fir(k, FS)
    n = round(g.T * FS)
    t = np.arange(400) / FS
    x = signal(t)
    y = h.apply(x)
    assert np.all(np.isnan(y[:n])) and not np.any(np.isnan(y[n:]))
    for i in (n, n + 17, 399):
        window = t[i - n:i + 1]
        values = g.derivative(k, window - window[0]) * x[i - n:i + 1]
        direct = integrate.trapezoid(values, window)
        # rounding judged against the sum of |terms| (the integrals of HMF cancel heavily)
        assert abs(y[i] - direct) <= 1e-13 * integrate.trapezoid(np.abs(values), window)


def test_orientation_matters_for_asymmetric_functions() -> None:
    """Control: the reversed orientation gives a clearly different number."""
    g = JMF(2, 9, 0.05)
    h = g.fir(0, FS)
    t = np.arange(51) / FS
    x = signal(t) + 5 * t
    ours = h.apply(x)[-1]
    reversed_origin = integrate.trapezoid(g(g.T - t) * x, t)
    assert abs(ours - reversed_origin) > 1e-3 * abs(ours)
    assert ours == pytest.approx(integrate.trapezoid(g(t) * x, t), rel=1e-12)


@pytest.mark.parametrize("g", [JMF(10, 10, 0.1), JMF(9, 14, 0.1), SMF(10, 0.1),
                               NormalizedJMF(12, 1, 0.1)], ids=lambda g: g.label)
@pytest.mark.parametrize("k", [0, 1, 2])
def test_normalized_filter_estimates_the_derivative_at_the_centroid(g: ModulatingFunction,
                                                                    k: int) -> None:
    """(-1)^k / integral g times the taps: exact on degree k + 1 up to the quadrature error,
    which is tiny here (l >= 9, k <= 2: the trapezoid error is O(h^8) or smaller)."""
    h = g.fir(k, FS, normalized=True)
    assert h.order == k
    assert h.delay == pytest.approx(g.T - g.centroid, abs=1e-15)
    coef = np.array([0.3, -1.2, 0.8, 2.5, -0.7])[:k + 2]  # degree k + 1
    t = np.arange(300) / FS
    x = np.polynomial.polynomial.polyval(t, coef)
    deriv = np.polynomial.polynomial.polyder(coef, k)
    y = h.apply(x, edges="trim")
    expected = np.polynomial.polynomial.polyval(y.t, deriv)
    # measured quadrature error: up to 2e-8 relative (JMF l1=9 l2=14, k=2)
    np.testing.assert_allclose(y.y, expected, rtol=1e-7, atol=1e-9)
    # control: the same estimate compared at a wrong instant is clearly off
    wrong = np.polynomial.polynomial.polyval(y.t + 0.01, deriv)
    assert np.max(np.abs(y.y - wrong)) > 1e-4


@pytest.mark.parametrize(("kappa", "mu", "n"), [(2.0, 2.0, 2), (0.5, 3.0, 1), (4.0, 1.0, 0)])
def test_jmf_is_the_jacobi_differentiator_with_q_zero(kappa: float, mu: float, n: int) -> None:
    """Rodrigues: (-1)^n g^(n)/integral g with l1 = mu + n, l2 = kappa + n is Q of q = 0."""
    T = 0.06
    g = JMF(mu + n, kappa + n, T)
    ours = g.fir(n, FS, normalized=True)
    ref = CausalJacobi(order=n, kappa=kappa, mu=mu, q=0, T=T, xi="optimal").fir(FS)
    np.testing.assert_allclose(ours.taps, ref.taps, rtol=1e-10,
                               atol=1e-12 * np.max(np.abs(ref.taps)))
    # the optimal delay of q = 0 (root of P_1) is the centroid of the weight
    assert ours.delay == pytest.approx(ref.delay, rel=1e-12)


def test_raw_filter_conventions() -> None:
    g = JMF(4, 4, 0.01)
    h = g.fir(2, FS)
    assert isinstance(h, FIRFilter) and h.ntaps == 11 and h.lead == 0
    # h[m] = c_m T g''(T - m Ts): h[0] is g'' at the newest end (zero: order 4 > 2)
    tm = g.T - np.arange(11) / FS
    c = np.full(11, 0.1)
    c[[0, -1]] = 0.05
    np.testing.assert_allclose(h.taps, g.T * c * g.derivative(2, tm), rtol=1e-14)
    # DC gain: integral g^(k) = 0 for 1 <= k <= K, and integral g for k = 0 (l = 10: the
    # trapezoid error is O(h^10), below rounding at N = 100)
    g = JMF(10, 10, 0.1)
    h2 = g.fir(2, FS)
    assert abs(h2.response(np.array([0.0]))[0]) <= 1e-13 * np.sum(np.abs(h2.taps))
    assert g.fir(0, FS).response(np.array([0.0]))[0].real == pytest.approx(g.integral(),
                                                                           rel=1e-13)


def test_complex_fmf_filter_has_a_two_sided_response() -> None:
    h = FMF(2, 10, 0.0, 0.1).fir(2, FS)
    assert np.iscomplexobj(h.taps)
    f = np.array([15.0, 20.0])
    pos, neg = np.abs(h.response(f)), np.abs(h.response(-f))
    assert np.all(pos > 10 * neg)
    # response is the DTFT of the taps (independent evaluation)
    m = np.arange(h.ntaps)
    direct = np.array([np.sum(h.taps * np.exp(-2j * np.pi * fi * m / FS)) for fi in f])
    np.testing.assert_allclose(h.response(f), direct, rtol=1e-10)


def test_stream_equals_batch_for_modulating_filters() -> None:
    h = SMF(10, 0.05).fir(1, FS)
    x = signal(np.arange(700) / FS)
    s = h.stream()
    chunks = [s.push(x[i:i + 97]) for i in range(0, 700, 97)]
    np.testing.assert_allclose(np.concatenate(chunks), h.apply(x), rtol=1e-12, equal_nan=True)


# --- Fig. 2.1: Ts = 1 ms, T = 0.1 s, l = 10, second derivatives -------------------------
GRID = np.linspace(0.05, 499.95, 5000)  # avoid the exact zeros at multiples of 1/T


def band_db(h: FIRFilter, lo: float, hi: float) -> float:
    """Largest gain in [lo, hi) Hz (both signs of f) relative to the overall peak, in dB."""
    mag = np.maximum(np.abs(h.response(GRID)), np.abs(h.response(-GRID)))
    sel = (GRID >= lo) & (GRID < hi)
    return float(20 * np.log10(mag[sel].max() / mag.max()))


def peak_hz(h: FIRFilter) -> float:
    mag = np.maximum(np.abs(h.response(GRID)), np.abs(h.response(-GRID)))
    return float(GRID[np.argmax(mag)])


@pytest.mark.parametrize("g", [SMF(10, 0.1), JMF(10, 10, 0.1), NormalizedJMF(10, 0, 0.1)],
                         ids=lambda g: g.label)
def test_jmf_and_smf_are_low_pass(g: ModulatingFunction) -> None:
    """Pass band below ~50 Hz; everything above 150 Hz at least 100 dB down (source: cut
    above ~150 Hz); the second derivative attenuates the lowest frequencies too."""
    h = g.fir(2, FS)
    assert 15.0 < peak_hz(h) < 30.0
    assert band_db(h, 150.0, 500.0) < -100.0
    assert band_db(h, 0.0, 1.05) < -40.0


@pytest.mark.parametrize("n", [2, 10])
def test_hmf_is_high_pass(n: int) -> None:
    """HMF l = 10: harmonics 10/T .. (10 + n)/T; below 50 Hz at least 60 dB down."""
    h = HMF(n, 10, 0.1).fir(2, FS)
    assert peak_hz(h) > 100.0
    assert band_db(h, 0.0, 50.0) < -60.0
    jmf = JMF(10, 10, 0.1).fir(2, FS)
    assert band_db(h, 150.0, 500.0) > band_db(jmf, 150.0, 500.0) + 60.0


def test_fmf_passes_high_frequencies() -> None:
    """FMF K = 2: g'' does not vanish at the window ends, the stopband decays only as 1/f.

    Above 150 Hz it keeps at least 80 dB more than JMF/SMF (measured: -39 dB vs -123 dB);
    with K = 10 its pass band moves up (peak ~59 Hz, above JMF's ~21 Hz)."""
    fmf = FMF(2, 10, 0.0, 0.1).fir(2, FS)
    jmf = JMF(10, 10, 0.1).fir(2, FS)
    assert band_db(fmf, 150.0, 500.0) > -50.0
    assert band_db(fmf, 150.0, 500.0) > band_db(jmf, 150.0, 500.0) + 80.0
    assert peak_hz(FMF(10, 10, 0.0, 0.1).fir(2, FS)) > 2 * peak_hz(jmf)


@pytest.mark.parametrize(("g", "k"), [(SMF(10, 0.1), 2), (SMF(10, 0.1), 0), (JMF(10, 10, 0.1), 2),
                                      (NormalizedJMF(10, 1, 0.1), 1)], ids=str)
def test_pass_band_shifts_lower_as_the_window_grows(g: ModulatingFunction, k: int) -> None:
    """§2.2.2: a longer window moves the pass band down, as 1/T (g_T(t) = T^p phi(t/T)).

    Measured by the upper -3 dB edge of the pass band. The gain scales as T^(p + 1 - k):
    it grows with T for k < p + 1 (g itself, or the unnormalized JMF), but falls for the
    SMF's second derivative (p = 0, k = 2)."""
    p = g.l1 + g.l2 if isinstance(g, JMF) else 0.0
    edges, gains = [], []
    windows = [0.1, 0.2, 0.4]
    f = np.linspace(0.0, 100.0, 8_001)
    for T in windows:
        mag = np.abs(g.with_window(T).fir(k, FS).response(f))
        top = int(np.argmax(mag))
        edges.append(f[top + np.argmax(mag[top:] < mag[top] / np.sqrt(2))])
        gains.append(mag[top])
    assert edges[0] > edges[1] > edges[2]
    np.testing.assert_allclose(np.array(edges) * windows, edges[0] * windows[0], rtol=0.01)
    np.testing.assert_allclose(np.array(gains[1:]) / gains[:-1], 2.0 ** (p + 1 - k), rtol=0.01)


def test_jacobidiff_analysis_applies_unchanged() -> None:
    """The realized filter goes through jacobidiff's analysis layer (cutoff of A(w))."""
    h = NormalizedJMF(10, 0, 0.1).fir(2, FS, normalized=True)
    fr = h.frequency_response(GRID)
    assert np.allclose(fr.complex, h.response(GRID))
    fc = h.cutoff()
    # independent: first f where |H| / w^2 falls to 1/sqrt(2) of its low-frequency value
    f = np.linspace(0.01, 100, 20_001)
    a = np.abs(h.response(f)) / (2 * np.pi * f) ** 2
    ref = f[np.argmax(a < a[0] / np.sqrt(2))]
    assert fc == pytest.approx(ref, rel=1e-3)


# --- validation -------------------------------------------------------------------------
def test_fir_argument_errors() -> None:
    g = SMF(10, 0.1)
    with pytest.raises(ValueError, match="not a whole number"):
        g.fir(2, fs=1234.5678)
    with pytest.raises(ValueError, match="exceeds the modulating order K=10"):
        g.fir(11, FS)
    with pytest.raises(ValueError, match="rule must be one of"):
        g.fir(1, FS, rule="midpoint")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="fs must be in"):
        g.fir(1, -5.0)
    with pytest.raises(ValueError, match="integral g != 0"):
        HMF(2, 10, 0.1).fir(1, FS, normalized=True)
    with pytest.raises(TypeError, match="normalized must be a bool"):
        g.fir(1, FS, normalized=1)  # type: ignore[arg-type]


def test_bode_plot_accepts_modulating_filters() -> None:
    import matplotlib.pyplot as plt

    from jacobidiff import bode_plot

    filters = [g.fir(2, FS) for g in (SMF(10, 0.1), JMF(10, 10, 0.1), HMF(2, 10, 0.1))]
    fig, axes = bode_plot(filters, np.linspace(0.5, 500, 300), log_frequency=True)
    assert len(axes[0].get_lines()) >= 3
    plt.close(fig)
    fmf = FMF(2, 10, 0.0, 0.1).fir(2, FS)  # complex taps: two-sided response
    fig, axes = bode_plot(fmf, np.linspace(-500, 500, 301), phase=False, ideal=False)
    (line,) = axes[0].get_lines()
    assert line.get_xdata().min() < 0
    plt.close(fig)
    # the ideal |j w|^n reference is drawn on a two-sided grid too
    fig, axes = bode_plot(fmf, np.linspace(-500, 500, 301), phase=False)
    assert len(axes[0].get_lines()) == 2
    plt.close(fig)
