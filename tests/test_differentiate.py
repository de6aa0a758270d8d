"""differentiate(): exact on polynomials at every sample, N-D and axis handling, bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import polynomial as P

from jacobidiff import Derivative, differentiate
from jacobidiff.bandwidth import estimate_band

FS = 200.0
N = 400
T = (N - 1) / FS


def _noisy_sine(seed: int = 0, n: int = N) -> np.ndarray:
    t = np.arange(n) / FS
    return np.sin(2 * np.pi * 3 * t) + 0.01 * np.random.default_rng(seed).normal(size=n)


def _poly(coef: np.ndarray, order: int, t: np.ndarray) -> np.ndarray:
    """``d^order/dt^order`` of ``sum c_k u^k`` with ``u = (t - T/2) / T`` (well scaled)."""
    return np.asarray(P.polyval((t - T / 2) / T, P.polyder(coef, order)) / T ** order)


def _degree(d: Derivative) -> int:
    degrees = [d.filter.exactness_degree]
    if d.design.edge_filter is not None:
        degrees.append(d.design.edge_filter.exactness_degree)
    assert all(g is not None for g in degrees)
    return min(int(g) for g in degrees if g is not None)


@pytest.mark.parametrize("kind", ["central", "causal"])
@pytest.mark.parametrize("order", [0, 1, 2, 3, 4])
def test_exact_on_polynomials_of_the_chosen_degree_at_every_sample(kind: str, order: int) -> None:
    d = differentiate(_noisy_sine(), FS, order, cutoff=15.0, kind=kind)
    degree = _degree(d)
    assert degree >= order
    coef = np.random.default_rng(order).normal(size=degree + 1)
    t = np.arange(N) / FS
    y = d.filter.apply(_poly(coef, 0, t), edges="shrink")
    want = _poly(coef, order, d.t)
    assert np.all(np.isfinite(y))
    # relative to the derivative's scale; the filters' noise gains amplify rounding
    np.testing.assert_allclose(y, want, atol=1e-6 * np.max(np.abs(want)), rtol=0)


@pytest.mark.parametrize("kind", ["central", "causal"])
def test_differentiate_of_a_polynomial_record_is_exact(kind: str) -> None:
    t = np.arange(N) / FS
    coef = np.array([0.3, -1.0, 2.0, 0.5])
    d = differentiate(_poly(coef, 0, t), FS, 1, cutoff=10.0, kind=kind)
    assert _degree(d) >= 3
    want = _poly(coef, 1, d.t)
    np.testing.assert_allclose(d.y, want, atol=1e-7 * np.max(np.abs(want)), rtol=0)


def test_times_are_the_instants_estimated() -> None:
    central = differentiate(_noisy_sine(), FS, 1, cutoff=15.0)
    np.testing.assert_allclose(central.t, np.arange(N) / FS)
    assert central.delay == 0.0
    causal = differentiate(_noisy_sine(), FS, 1, cutoff=15.0, kind="causal")
    assert causal.delay > 0
    np.testing.assert_allclose(causal.t, np.arange(N) / FS - causal.delay)


def test_n_d_arrays_and_axis() -> None:
    rng = np.random.default_rng(3)
    x = np.stack([_noisy_sine(0), _noisy_sine(1), _noisy_sine(2)])  # (3, N)
    d = differentiate(x, FS, 1, cutoff=15.0)
    assert d.y.shape == x.shape and d.axis == 1
    for k in range(3):
        np.testing.assert_allclose(d.y[k], d.filter.apply(x[k], edges="shrink"), atol=1e-12)
    cube = rng.normal(size=(2, N, 3)) * 0.01 + np.sin(np.arange(N) / FS * 6 * np.pi)[None, :, None]
    d3 = differentiate(cube, FS, 2, cutoff=15.0, axis=1)
    assert d3.y.shape == cube.shape and d3.axis == 1
    moved = differentiate(np.moveaxis(cube, 1, -1), FS, 2, cutoff=15.0, axis=-1)
    assert moved.design.N == d3.design.N
    np.testing.assert_allclose(np.moveaxis(moved.y, -1, 1), d3.y, atol=1e-9)


def test_estimated_band_is_reported_and_used() -> None:
    x = _noisy_sine()
    d = differentiate(x, FS, 1)
    band = estimate_band(x, FS, 1)
    assert d.band is not None and d.cutoff == pytest.approx(band.cutoff)
    assert d.design.target == pytest.approx(band.cutoff)
    given_band = differentiate(x, FS, 1, cutoff=12.0)
    assert given_band.band is None and given_band.cutoff == 12.0


def test_accuracy_against_the_true_derivative() -> None:
    t = np.arange(N) / FS
    d = differentiate(_noisy_sine(), FS, 1)
    truth = 6 * np.pi * np.cos(6 * np.pi * t)
    rmse = math.sqrt(float(np.mean((d.y - truth) ** 2)))
    assert rmse < 0.02 * np.max(np.abs(truth))


def test_max_delay_and_reject_are_forwarded() -> None:
    x = _noisy_sine()
    d = differentiate(x, FS, 1, cutoff=15.0, kind="causal", max_delay=0.05)
    assert d.delay <= 0.05 + 1e-12
    r = differentiate(x, FS, 1, cutoff=15.0, reject=[50.0])
    assert abs(r.filter.response(np.array([50.0]))[0]) < 1e-6 * abs(
        r.filter.response(np.array([3.0]))[0])


@settings(max_examples=10, deadline=None)
@given(n=st.integers(8, 60), order=st.integers(0, 2), seed=st.integers(0, 100))
def test_short_records_always_get_an_estimate_at_every_sample(n: int, order: int,
                                                               seed: int) -> None:
    x = _noisy_sine(seed, n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a relaxed design may warn; the result must exist
        d = differentiate(x, FS, order)
    assert d.y.shape == (n,) and np.all(np.isfinite(d.y))
    assert d.filter.ntaps <= n


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"fs": 0.0}, "fs"),
    ({"fs": -1.0}, "fs"),
    ({"order": 5}, "order"),
    ({"order": -1}, "order"),
    ({"cutoff": 0.0}, "cutoff"),
    ({"cutoff": 100.0}, "cutoff"),
    ({"kind": "acausal"}, "kind"),
    ({"axis": 2}, "axis"),
    ({"max_delay": -0.1}, "max_delay"),
])
def test_bad_input_names_the_parameter(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"x": _noisy_sine(), "fs": FS}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        differentiate(**args)  # type: ignore[arg-type]


def test_bad_records() -> None:
    with pytest.raises(ValueError, match="x needs at least 8 samples"):
        differentiate(np.ones(7), FS)
    x = _noisy_sine()
    x[10] = np.nan
    with pytest.raises(ValueError, match="x must be finite"):
        differentiate(x, FS)
    with pytest.raises(TypeError, match="x must be real"):
        differentiate(_noisy_sine() * 1j, FS)
    with pytest.raises(TypeError, match="x must be"):
        differentiate(["a", "b"] * 10, FS)
