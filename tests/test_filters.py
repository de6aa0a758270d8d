"""FIRFilter: convolution engine, alignment, edges, streaming, axes, exports, bad input."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import Polynomial

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter
from jacobidiff._convolution import DIRECT_MAX_TAPS, valid_convolve


@pytest.mark.parametrize("ntaps", [1, 5, DIRECT_MAX_TAPS, DIRECT_MAX_TAPS + 1, 301])
@pytest.mark.parametrize("shape_axis", [((500,), 0), ((3, 400), 1), ((400, 2), 0),
                                        ((2, 3, 300), -1), ((2, 300, 3), 1)])
@pytest.mark.parametrize("dtype", [float, complex])
def test_valid_convolve_matches_numpy(ntaps: int, shape_axis: tuple[tuple[int, ...], int],
                                      dtype: type) -> None:
    shape, axis = shape_axis
    rng = np.random.default_rng(ntaps)
    x = rng.standard_normal(shape)
    h = rng.standard_normal(ntaps).astype(dtype)
    if dtype is complex:
        h = h + 1j * rng.standard_normal(ntaps)
    got = valid_convolve(x, h, axis)
    xm = np.moveaxis(x, axis, -1)
    if xm.shape[-1] < ntaps:  # no complete window (numpy would swap the operands)
        assert got.shape[axis] == 0
        return
    ref = np.apply_along_axis(lambda r: np.convolve(r, h, mode="valid"), -1, xm)
    assert np.allclose(got, np.moveaxis(ref, -1, axis), rtol=1e-10, atol=1e-10 * ntaps)


def _poly_signal(rng: np.random.Generator, degree: int, length: int, fs: float
                 ) -> tuple[np.ndarray, Polynomial]:
    t = np.arange(length) / fs
    span = length / fs
    p = Polynomial(rng.standard_normal(degree + 1), domain=[0, span], window=[-1, 1])
    return p(t), p


@pytest.mark.parametrize("kind", ["causal", "central"])
def test_apply_alignment_and_nan_edges(kind: str) -> None:
    fs, n = 200.0, 2
    d = (CausalJacobi(order=n, kappa=1.0, mu=2.0, q=2, N=40) if kind == "causal"
         else CentralJacobi(order=n, kappa=1.0, mu=2.0, q=2, N=40))
    f = d.fir(fs, rule="exact")
    x, p = _poly_signal(np.random.default_rng(1), f.exactness_degree, 300, fs)
    y = f.apply(x)
    t = np.arange(300) / fs
    ok = np.isfinite(y)
    truth = p.deriv(n)(t - f.delay)
    assert np.allclose(y[ok], truth[ok], rtol=1e-8, atol=1e-8 * np.abs(truth).max())
    if kind == "causal":
        assert not ok[:40].any() and ok[40:].all()
    else:
        assert not ok[:20].any() and ok[20:280].all() and not ok[280:].any()
        assert f.delay == 0.0 and f.lead == 20
    trim = f.apply(x, edges="trim")
    assert np.array_equal(trim.y, y[trim.samples])
    assert np.allclose(trim.t, trim.samples / fs - f.delay)


@settings(max_examples=40)
@given(order=st.integers(0, 3), q=st.integers(0, 3), k=st.floats(0.0, 6.0),
       m=st.floats(0.0, 6.0), extra=st.integers(0, 40), central=st.booleans(),
       length_extra=st.integers(0, 60), seed=st.integers(0, 10_000))
def test_shrink_is_exact_on_polynomials_at_every_sample(order: int, q: int, k: float, m: float,
                                                        extra: int, central: bool,
                                                        length_extra: int, seed: int) -> None:
    fs = 100.0
    probe = CausalJacobi(order=order, kappa=k, mu=m, q=q, N=1)
    n_int = probe.exactness_degree + 2 + extra
    n_int += n_int % 2
    d = (CentralJacobi(order=order, kappa=k, mu=m, q=q, N=n_int) if central
         else CausalJacobi(order=order, kappa=k, mu=m, q=q, N=n_int))
    f = d.fir(fs, rule="exact")
    length = n_int + 1 + length_extra
    x, p = _poly_signal(np.random.default_rng(seed), f.exactness_degree, length, fs)
    y = f.apply(x, edges="shrink")
    truth = p.deriv(order)(np.arange(length) / fs - f.delay)
    assert np.all(np.isfinite(y))
    scale = np.abs(truth).max() + np.abs(x).max() * np.abs(f.taps).sum()
    assert np.max(np.abs(y - truth)) <= 1e-9 * scale


@settings(max_examples=40)
@given(central=st.booleans(), ntaps_half=st.integers(2, 80), ndim=st.integers(1, 3),
       cuts=st.lists(st.integers(0, 400), max_size=6), seed=st.integers(0, 1000))
def test_stream_equals_batch(central: bool, ntaps_half: int, ndim: int, cuts: list[int],
                             seed: int) -> None:
    n_int = 2 * ntaps_half
    d = (CentralJacobi(order=1, kappa=2.0, mu=1.0, q=1, N=n_int) if central
         else CausalJacobi(order=1, kappa=2.0, mu=1.0, q=1, N=n_int))
    f = d.fir(1000.0, rule="exact")
    rng = np.random.default_rng(seed)
    length = 400
    shape = (*(2, 3)[:ndim - 1], length)
    x = rng.standard_normal(shape)
    batch = f.apply(x, axis=-1)
    s = f.stream(axis=-1)
    bounds = [0, *sorted(cuts), length]
    parts = [s.push(x[..., a:b]) for a, b in itertools.pairwise(bounds)]
    parts.append(s.finish())
    streamed = np.concatenate(parts, axis=-1)
    assert streamed.shape == batch.shape
    assert np.array_equal(np.isnan(streamed), np.isnan(batch))
    ok = np.isfinite(batch)
    assert np.allclose(streamed[ok], batch[ok], rtol=1e-10, atol=1e-10 * np.abs(batch[ok]).max())


@pytest.mark.parametrize("shape_axis", [((300,), 0), ((300,), -1), ((2, 300), 1),
                                        ((300, 2), 0), ((2, 300, 3), 1), ((3, 2, 300), -1),
                                        ((300, 2, 2), 0)])
@pytest.mark.parametrize("edges", ["nan", "shrink"])
def test_axis_for_1d_to_3d(shape_axis: tuple[tuple[int, ...], int], edges: str) -> None:
    shape, axis = shape_axis
    f = CentralJacobi(order=1, kappa=2.0, mu=2.0, q=2, N=30).fir(100.0, rule="exact")
    rng = np.random.default_rng(3)
    x = rng.standard_normal(shape)
    y = f.apply(x, axis=axis, edges=edges)
    assert y.shape == x.shape
    xm = np.moveaxis(x, axis, -1).reshape(-1, 300)
    ym = np.moveaxis(y, axis, -1).reshape(-1, 300)
    for row_x, row_y in zip(xm, ym, strict=True):
        ref = f.apply(row_x, edges=edges)
        assert np.allclose(row_y, ref, equal_nan=True, rtol=1e-12, atol=1e-12)


def test_to_control_and_to_dlti_match_frequency_response() -> None:
    f_hz = np.linspace(0.0, 499.0, 97)
    for f in (CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0),
              CausalJacobi(order=1, kappa=0.94, mu=0.0, q=1, N=60).fir(1000.0, "midpoint")):
        H = f.frequency_response(f_hz).complex
        sys = f.to_control()
        Hc = sys(np.exp(2j * np.pi * f_hz / f.fs))
        assert np.allclose(Hc, H, rtol=1e-10, atol=1e-10 * np.abs(H).max())
        assert sys.dt == pytest.approx(1.0 / f.fs)
        _, Hd = f.to_dlti().freqresp(w=2 * np.pi * f_hz / f.fs)
        assert np.allclose(Hd, H, rtol=1e-10, atol=1e-10 * np.abs(H).max())
    c = CentralJacobi(order=1, kappa=2.0, mu=2.0, q=2, T=0.2).fir(1000.0, rule="exact")
    H = c.frequency_response(f_hz).complex
    assert np.allclose(H.real, 0.0, atol=1e-9 * np.abs(H).max())  # zero phase: odd order
    Hc = c.to_control()(np.exp(2j * np.pi * f_hz / c.fs))
    causal = H * np.exp(-2j * np.pi * f_hz * c.lead / c.fs)
    assert np.allclose(Hc, causal, rtol=1e-10, atol=1e-10 * np.abs(H).max())


def test_response_is_the_sum_of_taps_times_phasors() -> None:
    f = FIRFilter([0.5, 0.25, -0.125], fs=10.0, order=0, delay=0.0)
    fr = np.array([0.0, 1.0, 2.5])
    w = 2 * np.pi * fr / 10.0
    ref = 0.5 + 0.25 * np.exp(-1j * w) - 0.125 * np.exp(-2j * w)
    assert np.allclose(f.response(fr), ref, rtol=1e-15)


def test_user_taps_exactness_is_computed() -> None:
    central_difference = FIRFilter([0.5, 0.0, -0.5], fs=1.0, order=1, delay=0.0, lead=1)
    assert central_difference.exactness_degree == 2
    backward = FIRFilter([1.0, -1.0], fs=1.0, order=1, delay=0.5)
    assert backward.exactness_degree == 2
    assert FIRFilter([1.0, -1.0], fs=1.0, order=1, delay=0.0).exactness_degree == 1
    with pytest.raises(ValueError, match="boundary kernels"):
        backward.apply(np.arange(10.0), edges="shrink")


def test_bad_signal_and_options_raise_clear_errors() -> None:
    f = CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=10).fir(100.0, rule="exact")
    with pytest.raises(ValueError, match=r"x must be finite; found nan at flat index 3"):
        f.apply([0.0, 1.0, 2.0, np.nan, 4.0])
    with pytest.raises(ValueError, match="x must be finite; found inf"):
        f.apply(np.array([[0.0, np.inf]]))
    with pytest.raises(ValueError, match=r"axis must be in \[-2, 1\] for a 2-D x, got 2"):
        f.apply(np.zeros((3, 20)), axis=2)
    with pytest.raises(TypeError, match="axis must be an integer"):
        f.apply(np.zeros(20), axis=0.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="edges must be one of"):
        f.apply(np.zeros(20), edges="same")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="x must be an array of real numbers"):
        f.apply(["a", "b"])
    with pytest.raises(ValueError, match="at least one dimension"):
        f.apply(3.0)
    with pytest.raises(ValueError, match="edges='shrink' needs at least 11 samples"):
        f.apply(np.zeros(5), edges="shrink")
    with pytest.raises(ValueError, match="taps must be finite"):
        FIRFilter([1.0, np.nan], fs=1.0, order=0, delay=0.0)
    with pytest.raises(ValueError, match=r"lead must be an integer in \[0, 1\]"):
        FIRFilter([1.0, 2.0], fs=1.0, order=0, delay=0.0, lead=2)
    s = f.stream()
    s.push(np.zeros((2, 5)))
    with pytest.raises(ValueError, match="does not match earlier chunks"):
        s.push(np.zeros((3, 5)))


def test_short_signals_give_all_nan_not_errors() -> None:
    f = CentralJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=10).fir(100.0, rule="exact")
    y = f.apply(np.arange(6.0))
    assert y.shape == (6,) and np.isnan(y).all()
    s = f.stream()
    out = np.concatenate([s.push(np.arange(3.0)), s.push(np.arange(3.0)), s.finish()])
    assert out.shape == (6,) and np.isnan(out).all()
