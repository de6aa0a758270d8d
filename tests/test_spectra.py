"""Signal and noise models and the predicted mean-square error (SPEC §11)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal as sps

from jacobidiff import CentralJacobi, design
from jacobidiff.spectra import (
    Spectrum,
    as_spectrum,
    band_limited,
    estimate_spectra,
    predicted_mse,
    sinusoids,
    tabulated,
    white_noise,
)

FS = 1000.0
TONES = ((3.0, 1.0), (7.0, 0.6), (13.0, 0.3))  # (Hz, amplitude)


def _truth(t: np.ndarray, order: int, phases: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = np.zeros_like(t)
    d = np.zeros_like(t)
    for (f, a), ph in zip(TONES, phases, strict=True):
        w = 2 * np.pi * f
        x += a * np.sin(w * t + ph)
        d += a * w ** order * np.sin(w * t + ph + order * np.pi / 2)
    return x, d


def _measured_mse(filt: object, y: np.ndarray, truth: np.ndarray) -> float:
    est = filt.apply(y)  # type: ignore[attr-defined]
    ok = np.isfinite(est)
    return float(np.mean((est[ok] - truth[ok]) ** 2))


def _coloured_noise(rng: np.random.Generator, n: int) -> tuple[np.ndarray, Spectrum]:
    """White noise through a known high-pass IIR; its exact one-sided PSD as the model."""
    b, a = sps.butter(2, 60.0, btype="high", fs=FS)
    sigma = 0.05
    w = sps.lfilter(b, a, sigma * rng.normal(size=n + 2000))[2000:]

    def density(f: np.ndarray) -> np.ndarray:
        _, h = sps.freqz(b, a, worN=np.asarray(f, dtype=float), fs=FS)
        return np.asarray(2.0 * sigma ** 2 / FS * np.abs(h) ** 2)

    return w, Spectrum(density=density, label="high-passed white")


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("noise_kind", ["white", "coloured"])
def test_predicted_mse_matches_measured(order: int, noise_kind: str) -> None:
    rng = np.random.default_rng(100 + order)
    n = 60000
    t = np.arange(n) / FS
    x, truth = _truth(t, order, rng.uniform(0, 2 * np.pi, len(TONES)))
    if noise_kind == "white":
        sigma = 0.02
        w, model = sigma * rng.normal(size=n), white_noise(sigma)
    else:
        w, model = _coloured_noise(rng, n)
    y = x + w
    sig = sinusoids(TONES)
    filt = CentralJacobi(order=order, kappa=1.0, mu=1.0, q=2, N=60).fir(FS, "exact")
    measured = _measured_mse(filt, y, truth)
    assert predicted_mse(filt, signal=sig, noise=model) == pytest.approx(measured, rel=0.2)
    # the same with both models estimated from the record (Welch)
    sig_w, noi_w = estimate_spectra(y, FS, cutoff=20.0)
    assert predicted_mse(filt, signal=sig_w, noise=noi_w) == pytest.approx(measured, rel=0.2)


def test_predicted_mse_of_an_automatic_design_on_the_welch_models() -> None:
    rng = np.random.default_rng(7)
    n = 40000
    t = np.arange(n) / FS
    x, truth = _truth(t, 1, rng.uniform(0, 2 * np.pi, len(TONES)))
    w, _ = _coloured_noise(rng, n)
    y = x + w + 0.01 * rng.normal(size=n)
    sig_w, noi_w = estimate_spectra(y, FS, cutoff=20.0)
    d = design(1, 20.0, FS, kind="central", signal=sig_w, noise=noi_w)
    assert d.predicted_mse == pytest.approx(_measured_mse(d.filter, y, truth), rel=0.2)


def test_white_noise_term_is_parseval() -> None:
    f = CentralJacobi(order=2, kappa=2.0, mu=2.0, q=2, N=40).fir(FS, "exact")
    assert predicted_mse(f, noise=0.3) == pytest.approx(0.09 * np.sum(f.taps ** 2), rel=1e-12)
    # the same white noise given as a tabulated flat density: numerical integral
    flat = tabulated([0.0, FS / 2], [2 * 0.09 / FS] * 2)
    assert predicted_mse(f, noise=flat) == pytest.approx(0.09 * np.sum(f.taps ** 2), rel=1e-6)


def test_signal_term_is_the_bias_at_the_lines() -> None:
    f = CentralJacobi(order=1, kappa=2.0, mu=2.0, q=2, N=40).fir(FS, "exact")
    f0, a = 30.0, 0.5
    h = f.response(np.array([f0]))[0]
    expected = a ** 2 / 2 * abs(h - 2j * np.pi * f0) ** 2
    assert predicted_mse(f, signal=sinusoids([(f0, a)])) == pytest.approx(expected, rel=1e-12)


def test_edges_count_with_samples() -> None:
    long = design(1, 20.0, FS, kind="central", kappa=2.0, mu=2.0, q=8).filter
    short = design(1, 20.0, FS, kind="central", kappa=1.0, mu=1.0, q=2).filter
    nested = long.with_edges(short)
    sig, noi = band_limited(20.0, 1e-3), white_noise(0.01)
    rng = np.random.default_rng(3)
    # measured by Monte Carlo on white noise only: the edge samples' noise variance
    n, runs = 400, 300
    noise_only = predicted_mse(nested, noise=noi, samples=n)
    acc = np.zeros(n)
    for _ in range(runs):
        acc += nested.apply(0.01 * rng.normal(size=n), edges="shrink") ** 2
    assert noise_only == pytest.approx(float(np.mean(acc / runs)), rel=0.1)
    # the nested edges are better than the long filter's own boundary kernels
    assert (predicted_mse(nested, sig, noi, samples=n)
            < predicted_mse(long, sig, noi, samples=n))


def test_models_and_their_errors() -> None:
    s = white_noise(0.1) + band_limited(10.0, 2.0) + sinusoids([(50.0, 2.0)])
    assert s.variance(FS) == pytest.approx(0.01 + 20.0 + 2.0, rel=1e-3)
    assert as_spectrum(0.5, "noise").white == pytest.approx(0.25)  # type: ignore[union-attr]
    assert as_spectrum(None, "noise") is None
    assert as_spectrum(s, "noise") is s
    tab = as_spectrum(([0.0, 100.0], [1.0, 1.0]), "signal")
    assert tab is not None and tab.variance(1000.0) == pytest.approx(100.0, rel=1e-3)
    with pytest.raises(TypeError, match="noise must be"):
        as_spectrum("loud", "noise")
    with pytest.raises(ValueError, match="sigma"):
        white_noise(-1.0)
    with pytest.raises(ValueError, match="increasing"):
        tabulated([1.0, 0.5], [1.0, 1.0])
    with pytest.raises(ValueError, match="psd must be >= 0"):
        tabulated([0.0, 1.0], [1.0, -1.0])
    with pytest.raises(ValueError, match="cutoff"):
        estimate_spectra(np.zeros(100), FS, cutoff=600.0)
    with pytest.raises(ValueError, match="x"):
        estimate_spectra(np.zeros(4), FS, cutoff=10.0)
    bad = Spectrum(density=lambda f: -np.ones_like(f))
    f = CentralJacobi(order=1, kappa=1.0, mu=1.0, q=0, N=10).fir(FS, "exact")
    with pytest.raises(ValueError, match="finite values >= 0"):
        predicted_mse(f, noise=bad)
    with pytest.raises(ValueError, match="samples"):
        predicted_mse(f, noise=0.1, samples=5)


def test_welch_floor_and_excess() -> None:
    rng = np.random.default_rng(11)
    n = 20000
    t = np.arange(n) / FS
    y = np.sin(2 * np.pi * 5 * t) + 0.05 * rng.normal(size=n) + 0.2 * np.sin(2 * np.pi * 200 * t)
    sig, noi = estimate_spectra(y, FS, cutoff=20.0)
    # white floor 0.05 both inside and beyond the band
    assert np.sqrt(noi.cell_mass(0.0, 20.0, FS) * FS / 40.0) == pytest.approx(0.05, rel=0.1)
    assert np.sqrt(noi.cell_mass(300.0, 500.0, FS) * FS / 400.0) == pytest.approx(0.05, rel=0.1)
    # the 200 Hz tone is in the noise model (its power 0.02), the 5 Hz one in the signal
    assert noi.variance(FS) - 0.05 ** 2 == pytest.approx(0.02, rel=0.15)
    assert sig.variance(FS) == pytest.approx(0.5, rel=0.1)
