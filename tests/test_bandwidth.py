"""estimate_band: noise floor, band edge, and the cutoff against a brute-force optimum."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import design
from jacobidiff.bandwidth import REFERENCE, estimate_band

FS = 1000.0


def _sines(freqs: tuple[float, ...], n: int = 4000, fs: float = FS) -> np.ndarray:
    t = np.arange(n) / fs
    return np.asarray(sum(np.sin(2 * np.pi * f * t) for f in freqs))


@settings(max_examples=15, deadline=None)
@given(sigma=st.floats(1e-3, 10.0), seed=st.integers(0, 10_000))
def test_noise_floor_of_white_noise(sigma: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = _sines((5.0,)) * sigma * 5 + sigma * rng.normal(size=4000)
    b = estimate_band(x, FS)
    assert b.noise_sigma == pytest.approx(sigma, rel=0.1)
    assert b.noise_psd == pytest.approx(2 * b.noise_sigma ** 2 / FS)


def test_band_edge_of_sines_ignores_a_tone_far_above() -> None:
    rng = np.random.default_rng(1)
    t = np.arange(4000) / FS
    x = (_sines((4.0, 9.0, 15.0)) + 0.2 * np.sin(2 * np.pi * 200 * t)
         + rng.uniform(-.3, .3, t.size))
    b = estimate_band(x, FS)
    assert 15.0 <= b.edge <= 15.0 + 5 * FS / 1024  # the Hann window leaks a few bins
    assert 15.0 < b.cutoff < 40.0
    # the same tone within two octaves of the band belongs to it
    near = (_sines((4.0, 9.0, 15.0)) + 0.2 * np.sin(2 * np.pi * 50 * t)
            + rng.uniform(-.3, .3, t.size))
    assert estimate_band(near, FS).edge >= 50.0


def test_odd_harmonics_stay_in_the_band() -> None:
    rng = np.random.default_rng(2)
    t = np.arange(4000) / 200.0
    x = sum(np.sin(2 * np.pi * k * t) / k ** 2 for k in (1, 3, 5, 7)) + 0.001 * rng.normal(
        size=t.size)
    assert estimate_band(x, 200.0).edge >= 7.0


def test_pure_noise_gets_the_lowest_cutoff() -> None:
    x = np.random.default_rng(3).normal(size=2000)
    b = estimate_band(x, FS)
    assert b.cutoff == pytest.approx(2 * FS / 2000)


def test_a_narrow_low_band_is_resolved_finely() -> None:
    rng = np.random.default_rng(4)
    t = np.arange(1000) / 100.0
    x = np.exp(-((t - 4) / 0.8) ** 2) + 0.01 * rng.normal(size=t.size)
    b = estimate_band(x, 100.0)
    assert b.f[1] == pytest.approx(100.0 / 1000)  # one segment: 0.1 Hz bins
    assert 0.5 < b.edge < 1.5


def test_channels_share_one_band() -> None:
    rng = np.random.default_rng(5)
    x = np.stack([_sines((4.0, 9.0)), _sines((4.0, 9.0))]) + 0.1 * rng.normal(size=(2, 4000))
    both = estimate_band(x, FS)
    assert both.psd.shape == estimate_band(x[0], FS).psd.shape
    np.testing.assert_allclose(estimate_band(x.T, FS, axis=0).psd, both.psd)


def _true_mse(order: int, cutoff: float, freqs: tuple[float, ...], sigma: float) -> float:
    """SPEC §11 MSE of the realized reference design for unit sines in white noise."""
    filt = design(order, cutoff, FS, "central", kappa=REFERENCE[0], mu=REFERENCE[0],
                  q=REFERENCE[1]).filter
    f = np.array(freqs)
    bias = np.abs(filt.response(f) - (2j * np.pi * f) ** order) ** 2 * 0.5
    return float(np.sum(bias) + sigma ** 2 * np.sum(filt.taps ** 2))


@pytest.mark.parametrize("order", [1, 2])
def test_cutoff_is_near_the_brute_force_optimum(order: int) -> None:
    freqs, sigma = (4.0, 9.0, 15.0), 0.2
    x = _sines(freqs) + sigma * np.random.default_rng(6).normal(size=4000)
    grid = np.arange(15.0, 36.0, 1.0)
    mse = np.array([_true_mse(order, fc, freqs, sigma) for fc in grid])
    est = estimate_band(x, FS, order)
    # the estimate's true MSE is within 15 % of the best of the grid
    assert _true_mse(order, est.cutoff, freqs, sigma) <= 1.15 * float(mse.min())
    assert abs(est.cutoff - grid[int(np.argmin(mse))]) < 5.0


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"fs": 0.0}, ValueError, "fs"),
    ({"order": 5}, ValueError, "order"),
    ({"false_alarm": 1.0}, ValueError, "false_alarm"),
    ({"x": np.ones(7)}, ValueError, "at least 8"),
    ({"x": np.ones(100) * 1j}, TypeError, "real"),
    ({"x": np.array([1.0, math.inf] * 10)}, ValueError, "finite"),
    ({"axis": 1}, ValueError, "axis"),
])
def test_bad_input(kwargs: dict[str, object], error: type[Exception], match: str) -> None:
    args: dict[str, object] = {"x": _sines((5.0,)), "fs": FS}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        estimate_band(**args)  # type: ignore[arg-type]
