"""FrequencyResponse quantities and the continuous-kernel response (SPEC §5)."""

from __future__ import annotations

import math
import warnings

import matplotlib
import mpmath as mp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from oracles import causal_kernel
from scipy import signal

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter, FrequencyResponse
from jacobidiff.continuous import continuous_complex, continuous_cutoff, continuous_response

matplotlib.use("Agg")


def direct_dtft(taps: np.ndarray, lead: int, f: np.ndarray, fs: float) -> np.ndarray:
    k = np.arange(taps.size) - lead
    return np.array([np.sum(taps * np.exp(-2j * np.pi * fi / fs * k)) for fi in f])


@pytest.fixture(scope="module")
def causal() -> FIRFilter:
    return CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0, rule="exact")


def test_response_fields_match_direct_sums(causal: FIRFilter) -> None:
    f = np.linspace(0.0, 500.0, 257)
    r = causal.frequency_response(f)
    h = direct_dtft(causal.taps, causal.lead, f, causal.fs)
    np.testing.assert_allclose(r.complex, h, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(r.omega, 2 * np.pi * f)
    np.testing.assert_allclose(r.magnitude_db[1:], 20 * np.log10(np.abs(h[1:])), atol=1e-9)
    # normalized amplitude |H| / w^2, with the 0 Hz point taken from its neighbour
    np.testing.assert_allclose(r.normalized_amplitude[1:], np.abs(h[1:]) / (2 * np.pi * f[1:]) ** 2)
    assert r.normalized_amplitude[0] == r.normalized_amplitude[1]
    np.testing.assert_allclose(r.deviation(), h - (2j * np.pi * f) ** 2
                               * np.exp(-2j * np.pi * f * causal.delay), atol=1e-9)


def test_no_warnings_at_zero_hz_and_finite_values(causal: FIRFilter) -> None:
    f = np.linspace(0.0, 100.0, 101)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = causal.frequency_response(f)
        for arr in (r.phase_deg, r.group_delay, r.normalized_amplitude, r.relative_deviation()):
            assert np.all(np.isfinite(arr))
    # the 0 Hz value is the limit: the delay of the differentiator
    assert r.group_delay[0] == pytest.approx(causal.delay, rel=5e-3)


def test_group_delay_equals_scipy_away_from_zero(causal: FIRFilter) -> None:
    f = np.linspace(0.5, 20.0, 400)
    _, gd = signal.group_delay((causal.taps, [1.0]), w=f, fs=causal.fs)
    ours = causal.frequency_response(f).group_delay
    np.testing.assert_allclose(ours[1:-1], gd[1:-1] / causal.fs, rtol=1e-4)
    np.testing.assert_allclose(ours[[0, -1]], gd[[0, -1]] / causal.fs, rtol=1e-3)


def test_phase_is_linear_with_slope_minus_T_xi_in_passband() -> None:
    # SPEC §5: causal Jacobi has near-linear phase in the pass band with slope -T xi
    d = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054)
    for rule in ("trapezoidal", "exact"):
        filt = d.fir(1000.0, rule=rule)
        f = np.linspace(0.2, 0.25 * filt.cutoff(), 200)
        r = filt.frequency_response(f)
        slope = np.polyfit(r.omega, r.phase, 1)[0]
        assert slope == pytest.approx(-0.054 * d.xi_value, rel=0.02)
        # and the phase starts at the ideal second-derivative phase, 180 degrees
        assert r.phase_deg[0] == pytest.approx(180.0 - 360 * f[0] * d.delay(), abs=1.0)
    assert np.allclose(r.group_delay, d.delay(), rtol=0.04)


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_central_filters_are_zero_phase(order: int) -> None:
    # kappa = mu: symmetric kernel, exactly zero phase (real / imaginary response)
    filt = CentralJacobi(order=order, kappa=2.5, mu=2.5, q=2, N=40).fir(200.0, rule="exact")
    h = filt.frequency_response(np.linspace(0.0, 100.0, 301)).complex
    scale = np.max(np.abs(h))
    if order % 2 == 0:
        assert np.max(np.abs(h.imag)) <= 1e-9 * scale
    else:
        assert np.max(np.abs(h.real)) <= 1e-9 * scale
    # kappa != mu: no longer symmetric, but still centred: group delay ~ 0 in the pass band
    skew = CentralJacobi(order=order, kappa=3.0, mu=1.0, q=2, N=40).fir(200.0, rule="exact")
    r = skew.frequency_response(np.linspace(0.05, 0.5 * skew.cutoff(), 50))
    assert abs(r.group_delay[0]) < 1e-3 * 0.2
    assert r.phase_deg[0] == pytest.approx(90.0 * order, abs=0.1)


@given(st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=12), st.booleans())
def test_linear_phase_taps_have_constant_group_delay(half: list[float], odd: bool) -> None:
    h = np.array(half + ([0.3] if odd else []) + half[::-1])
    if np.max(np.abs(h)) < 1e-3:
        return
    filt = FIRFilter(h, fs=50.0, order=0, delay=0.0)
    f = np.linspace(0.0, 25.0, 513)
    r = filt.frequency_response(f)
    expected = (h.size - 1) / 2 / 50.0
    amp = np.real(r.complex * np.exp(1j * r.omega * expected))  # real amplitude, sign changes
    big = np.abs(amp) > 1e-2 * np.max(np.abs(amp))
    ok = big.copy()
    ok[1:-1] &= (np.sign(amp[:-2]) == np.sign(amp[2:])) & big[:-2] & big[2:]
    ok[[0, -1]] &= np.sign(amp[[0, -1]]) == np.sign(amp[[1, -2]])
    np.testing.assert_allclose(r.group_delay[ok], expected, rtol=1e-9, atol=1e-9)


def test_constructor_validates_shapes() -> None:
    with pytest.raises(ValueError, match="same length"):
        FrequencyResponse(f_hz=np.zeros(3), complex=np.zeros(4), fs=1.0, order=0, delay=0.0)
    r = FrequencyResponse(f_hz=np.array([1.0]), complex=np.array([1.0 + 0j]), fs=1.0, order=0,
                          delay=0.0)
    assert np.isnan(r.group_delay[0])
    with pytest.raises(ValueError, match="no grid frequency"):
        r.max_deviation(0.5)


def test_plot_returns_figure(causal: FIRFilter) -> None:
    import matplotlib.pyplot as plt

    fig, axes = causal.frequency_response(np.linspace(0, 500, 50)).plot()
    assert len(axes) == 2 and fig is axes[0].figure
    plt.close(fig)


# --- continuous kernel -----------------------------------------------------------------------
def mp_continuous(n: int, kappa: float, mu: float, q: int, xi: float, T: float, f: float,
                  shift: float) -> complex:
    w = 2 * mp.pi * f * T
    re = mp.quad(lambda t: causal_kernel(n, kappa, mu, q, xi, t) * mp.cos(w * (t - shift)),
                 mp.linspace(0, 1, 12))
    im = mp.quad(lambda t: -causal_kernel(n, kappa, mu, q, xi, t) * mp.sin(w * (t - shift)),
                 mp.linspace(0, 1, 12))
    return complex((re + 1j * im) * (-T) ** (-n))


def quad_continuous(d: CausalJacobi | CentralJacobi, T: float, f: float, shift: float) -> complex:
    """scipy QAWO (oscillatory-weight quadrature) of the design's kernel."""
    from scipy import integrate

    w = 2 * np.pi * f * T

    def q(t: float) -> float:
        return float(d.kernel(np.array(t)))

    scale = float(np.max(np.abs(d.kernel(np.linspace(0.0, 1.0, 401)))))

    # integral Q(t) e^{-j w (t - shift)} = e^{j w shift} (int Q cos(w t) - j int Q sin(w t))
    opts = {"limit": 400, "epsabs": 1e-12 * scale, "epsrel": 1e-10}
    c, _ = integrate.quad(q, 0.0, 1.0, weight="cos", wvar=w, **opts)
    s, _ = integrate.quad(q, 0.0, 1.0, weight="sin", wvar=w, **opts)
    return complex(np.exp(1j * w * shift) * (c - 1j * s) * (-T) ** (-d.order))


@pytest.mark.parametrize(("n", "kappa", "mu", "q", "central"), [
    (2, 2.0, 2.0, 1, False), (1, 0.5, 3.0, 2, False), (2, 3.0, 1.5, 2, True),
    (3, 6.0, 6.0, 4, True)])
def test_continuous_response_matches_oscillatory_quadrature(n: int, kappa: float, mu: float,
                                                            q: int, central: bool) -> None:
    T = 0.1
    d: CausalJacobi | CentralJacobi
    if central:
        d = CentralJacobi(order=n, kappa=kappa, mu=mu, q=q, T=T)
    else:
        d = CausalJacobi(order=n, kappa=kappa, mu=mu, q=q, T=T)
    shift = 0.5 if central else 0.0
    freqs = np.array([0.3, 7.0, 40.0, 450.0])
    got = continuous_complex(d, freqs) / (2 * np.pi * freqs) ** n
    want = np.array([quad_continuous(d, T, fr, shift) for fr in freqs]) / (2 * np.pi * freqs) ** n
    np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-10)


def test_continuous_response_matches_mpmath_oracle() -> None:
    # fully independent: kernel from the binomial sums of SPEC (3.4) in mpmath
    n, kappa, mu, q, T = 1, 1.0, 2.0, 1, 0.1
    d = CentralJacobi(order=n, kappa=kappa, mu=mu, q=q, T=T)
    freqs = np.array([3.0, 60.0])
    with mp.workdps(18):
        want = np.array([mp_continuous(n, kappa, mu, q, 0.5, T, fr, 0.5) for fr in freqs])
    np.testing.assert_allclose(continuous_complex(d, freqs), want, rtol=1e-9)


def test_continuous_uniform_grid_shortcut_equals_direct_evaluation() -> None:
    d = CentralJacobi(order=2, kappa=12.0, mu=12.0, q=6, T=0.21)
    f = np.linspace(0.0, 500.0, 1000)
    fast = continuous_complex(d, f)
    direct = np.concatenate([continuous_complex(d, f[i:i + 100]) for i in range(0, 1000, 100)])
    np.testing.assert_allclose(fast, direct, rtol=1e-9, atol=1e-9 * np.max(np.abs(direct)))


def test_continuous_response_aligns_with_discrete_and_converges() -> None:
    d = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05)
    r = continuous_response(d, np.linspace(0.0, 40.0, 81))
    assert math.isinf(r.fs) and r.delay == pytest.approx(d.delay())
    np.testing.assert_allclose(r.normalized_amplitude[:3], 1.0, atol=1e-3)
    errors = []
    for fs in (400.0, 1600.0, 6400.0):
        filt = d.fir(fs, rule="trapezoidal")
        errors.append(np.max(np.abs(filt.frequency_response(r.f_hz).complex - r.complex)))
    assert errors[0] > 3 * errors[1] > 9 * errors[2]
    # the continuous cutoff is the limit of the discrete one, and scales as 1/T
    fc = continuous_cutoff(d)
    assert d.fir(20000.0, rule="exact").cutoff() == pytest.approx(fc, rel=2e-3)
    assert continuous_cutoff(CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.1)) == \
        pytest.approx(fc / 2, rel=1e-9)


def test_continuous_needs_fs_for_designs_given_by_n() -> None:
    d = CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=50)
    with pytest.raises(ValueError, match="pass fs"):
        continuous_complex(d, [1.0])
    assert continuous_complex(d, [1.0], fs=1000.0).shape == (1,)
