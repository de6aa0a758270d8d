"""Classical comparators (SPEC §8) against scipy.signal computations."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from scipy import signal

from jacobidiff import (
    ButterworthDifference,
    FIRDifference,
    FIRFilter,
    SavitzkyGolay,
    bode_plot,
    match_cutoff,
)
from jacobidiff.comparators import CausalButterworth, ZeroPhaseButterworth

matplotlib.use("Agg")
FS = 1000.0


def impulse_response_dtft(filt: object, f: np.ndarray, length: int = 8001) -> np.ndarray:
    x = np.zeros(length)
    mid = length // 2
    x[mid] = 1.0
    y = np.nan_to_num(filt.apply(x, edges="nan"))  # type: ignore[attr-defined]
    k = np.arange(length) - mid
    return np.array([np.sum(y * np.exp(-2j * np.pi * fi / FS * k)) for fi in f])


@pytest.mark.parametrize("order", [0, 1, 2])
def test_zero_phase_butterworth_response_equals_scipy(order: int) -> None:
    bw = ButterworthDifference(order=order, filter_order=6, cutoff=25.0).realize(FS)
    assert isinstance(bw, ZeroPhaseButterworth) and bw.delay == 0.0
    f = np.linspace(0.0, 200.0, 97)
    b, a = signal.butter(6, 25.0, fs=FS)
    _, hb = signal.freqz(b, a, worN=f, fs=FS)
    _, hd = signal.freqz([FS / 2, 0.0, -FS / 2], [1.0], worN=f, fs=FS)  # causal [1, 0, -1]/2Ts
    want = np.abs(hb) ** 2 * (hd * np.exp(2j * np.pi * f / FS)) ** order  # centred: lead 1
    np.testing.assert_allclose(bw.response(f), want, rtol=1e-8, atol=1e-8 * np.max(np.abs(want)))
    # and apply realizes that response away from the ends
    got = impulse_response_dtft(bw, f[:40])
    np.testing.assert_allclose(got, want[:40], rtol=1e-6, atol=1e-6 * np.max(np.abs(want)))


def test_zero_phase_apply_matches_filtfilt_and_gradient() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(3, 600))
    bw = ButterworthDifference(order=2, filter_order=4, cutoff=30.0).realize(FS)
    sos = signal.butter(4, 30.0, fs=FS, output="sos")
    want = np.gradient(np.gradient(signal.sosfiltfilt(sos, x, axis=-1), 1 / FS, axis=-1),
                       1 / FS, axis=-1)
    np.testing.assert_allclose(bw.apply(x, edges="shrink"), want, rtol=1e-10, atol=1e-6)
    nan = bw.apply(x)
    assert np.all(np.isnan(nan[:, :2])) and np.all(np.isnan(nan[:, -2:]))
    np.testing.assert_allclose(nan[:, 2:-2], want[:, 2:-2])
    tr = bw.apply(x, edges="trim")
    np.testing.assert_allclose(tr.y, want[:, 2:-2])
    np.testing.assert_allclose(bw.apply(x.T, axis=0, edges="shrink"), want.T, atol=1e-6)
    with pytest.raises(NotImplementedError, match="whole signal"):
        bw.stream()


def test_causal_butterworth_response_stream_and_delay() -> None:
    bw = ButterworthDifference(order=2, filter_order=4, cutoff=25.0, zero_phase=False).realize(FS)
    assert isinstance(bw, CausalButterworth)
    f = np.linspace(0.0, 300.0, 121)
    b, a = signal.butter(4, 25.0, fs=FS)
    num = np.convolve(b, np.convolve([FS / 2, 0, -FS / 2], [FS / 2, 0, -FS / 2]))
    _, want = signal.freqz(num, a, worN=f, fs=FS)
    np.testing.assert_allclose(bw.response(f), want, rtol=1e-7, atol=1e-7 * np.max(np.abs(want)))
    got = impulse_response_dtft(bw, f[:30])
    np.testing.assert_allclose(got, want[:30], rtol=1e-6, atol=1e-6 * np.max(np.abs(want)))
    # delay: group delay at 0 Hz of the whole causal system
    _, gd = signal.group_delay((np.convolve(b, [1, 0, -1]), a), w=[0.01], fs=FS)
    assert bw.delay == pytest.approx(gd[0] / FS + 1 / FS, rel=1e-4)  # second diff: 1 more
    rng = np.random.default_rng(2)
    x = rng.normal(size=(2, 700))
    st = bw.stream()
    y = np.concatenate([st.push(x[:, :5]), st.push(x[:, 5:333]), st.push(x[:, 333:])], axis=-1)
    np.testing.assert_allclose(y, bw.apply(x), rtol=1e-10, atol=1e-6, equal_nan=True)
    with pytest.raises(ValueError, match="shrink"):
        bw.apply(x, edges="shrink")
    tr = bw.apply(x, edges="trim")
    assert tr.y.shape == (2, 696) and tr.t[0] == pytest.approx(4 / FS - bw.delay)


@pytest.mark.parametrize(("order", "central"), [(0, False), (1, False), (2, False), (2, True)])
def test_fir_difference(order: int, central: bool) -> None:
    fd = FIRDifference(order=order, numtaps=39, cutoff=25.0, central=central).realize(FS)
    assert isinstance(fd, FIRFilter)
    d = np.array([1.0])
    for _ in range(order):
        d = np.convolve(d, [FS / 2, 0.0, -FS / 2])
    np.testing.assert_allclose(fd.taps, np.convolve(signal.firwin(39, 25.0, fs=FS), d))
    if central:
        assert fd.delay == 0.0 and fd.lead == 19 + order
    else:
        assert fd.delay == pytest.approx(19 / FS + order / FS)
    # a low-degree polynomial is differentiated exactly at the stated instant
    t = np.arange(300) / FS
    x = 1.0 + 2.0 * t - 3.0 * t ** 2
    truth = [x, 2.0 - 6.0 * t, np.full_like(t, -6.0)][order]
    shifted = np.interp(t - fd.delay, t, truth) if order < 2 else truth
    y = fd.apply(x)
    ok = np.isfinite(y) & (t - fd.delay >= 0)
    if order == 0:  # the low-pass keeps degree 1 only: compare a line
        y = fd.apply(1.0 + 2.0 * t)
        shifted = 1.0 + 2.0 * (t - fd.delay)
    np.testing.assert_allclose(y[ok], shifted[ok], rtol=1e-9, atol=1e-8)
    with pytest.raises(ValueError, match="odd"):
        FIRDifference(order=1, numtaps=40, cutoff=25.0, central=True)


@pytest.mark.parametrize(("order", "wl", "po", "pos"), [(0, 11, 2, None), (1, 21, 3, None),
                                                        (2, 31, 4, None), (1, 15, 2, 14)])
def test_savitzky_golay_equals_scipy(order: int, wl: int, po: int, pos: int | None) -> None:
    sg = SavitzkyGolay(order=order, window_length=wl, polyorder=po, pos=pos).realize(FS)
    want = signal.savgol_coeffs(wl, po, deriv=order, delta=1 / FS, pos=pos, use="conv")
    np.testing.assert_allclose(sg.taps, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))
    assert sg.delay == 0.0
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(size=400))
    if pos is None:
        ref = signal.savgol_filter(x, wl, po, deriv=order, delta=1 / FS, mode="interp")
        got = sg.apply(x, edges="shrink")
        np.testing.assert_allclose(got, ref, rtol=1e-8, atol=1e-8 * np.max(np.abs(ref)))
    else:  # causal end-point estimate: y[i] from x[i-wl+1 .. i]
        got = sg.apply(x)
        i = 100
        direct = np.dot(signal.savgol_coeffs(wl, po, deriv=order, delta=1 / FS, pos=pos,
                                             use="dot"), x[i - wl + 1:i + 1])
        assert got[i] == pytest.approx(direct, rel=1e-10)


def test_comparators_work_wherever_a_filter_does() -> None:
    import matplotlib.pyplot as plt

    items = [ButterworthDifference(2, 6, 25.0).realize(FS),
             ButterworthDifference(2, 4, 25.0, zero_phase=False).realize(FS),
             FIRDifference(2, 39, 25.0).realize(FS),
             SavitzkyGolay(2, 41, 4).realize(FS)]
    for it in items:
        assert 5.0 < it.cutoff() < 60.0
        r = it.frequency_response(np.linspace(0.0, 100.0, 11))
        assert np.all(np.isfinite(r.normalized_amplitude))
    fig, axes = bode_plot(items)
    assert len(axes[0].lines) == len(items) + 1
    plt.close(fig)
    # tuned to a common cutoff
    m = match_cutoff(lambda fb: ButterworthDifference(2, 6, fb).realize(FS), 20.0, 5.0, 100.0)
    assert m.filter.cutoff() == pytest.approx(20.0, rel=1e-9)


def test_bad_parameters() -> None:
    with pytest.raises(ValueError, match="cutoff"):
        ButterworthDifference(1, 4, 60.0).realize(100.0)
    with pytest.raises(ValueError, match="filter_order"):
        ButterworthDifference(1, 0, 10.0)
    with pytest.raises(TypeError, match="zero_phase"):
        ButterworthDifference(1, 4, 10.0, zero_phase="yes")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="polyorder"):
        SavitzkyGolay(1, 5, 5)
    with pytest.raises(ValueError, match="odd"):
        SavitzkyGolay(1, 10, 3)
    with pytest.raises(ValueError, match="order"):
        SavitzkyGolay(4, 11, 3)
    with pytest.raises(ValueError, match="cutoff"):
        FIRDifference(1, 11, 80.0).realize(100.0)
