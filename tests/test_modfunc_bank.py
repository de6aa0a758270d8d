"""Bank of modulating functions: sliding and interval integrals against a slow loop."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy import integrate

from modfunc import FMF, HMF, JMF, SMF, Bank, ModulatingFunction, NormalizedJMF
from modfunc import bank as bank_module


def reference(fns: list[ModulatingFunction], x: NDArray[Any], fs: float, d: int,
              spans: list[tuple[int, int]], rule: str = "trapezoidal") -> NDArray[np.complex128]:
    """Slow loop: scipy's trapezoid / Simpson of g^(d)(t - t_a) x(t) on each window.

    ``x`` has time on axis 0; returns (windows, functions) + rest, complex, plus the
    integrals of |g^(d) x| (the rounding scale).
    """
    rest = x.shape[1:]
    out = np.zeros((len(spans), len(fns), *rest), dtype=complex)
    size = np.zeros((len(spans), len(fns), *rest))
    for w, (a, b) in enumerate(spans):
        t = np.arange(b - a + 1) / fs  # t - t_a on the window's own grid
        for j, fn in enumerate(fns):
            scaled = fn.with_window((b - a) / fs)
            g = scaled.derivative(d, t)
            vals = g.reshape((-1,) + (1,) * len(rest)) * x[a:b + 1]
            if rule == "trapezoidal":
                out[w, j] = integrate.trapezoid(vals, t, axis=0)
            else:
                out[w, j] = integrate.simpson(vals, x=t, axis=0)
            # rounding scale: |g^(d) x|, plus the rounding of g^(d) itself (samples that
            # are zero up to rounding, e.g. g' at the centre of a symmetric g)
            gmax = np.max(np.abs(scaled.derivative(d, np.linspace(0, scaled.T, 257))))
            size[w, j] = integrate.trapezoid(np.abs(vals) + 1e-15 * gmax * np.abs(x[a:b + 1]),
                                             t, axis=0)
    return np.stack([out, size])


def assert_matches(M: NDArray, ref: NDArray) -> None:
    """1e-12 relative, relative to the integral of |g x| (the integrals cancel heavily)."""
    value, size = ref[0], ref[1].real
    err = np.abs(M - value)
    assert np.all(err <= 1e-12 * size), float(np.max(err / size))


FS = 200.0
T_LEN = 0.1  # 20 intervals at 200 Hz
T_AXIS = np.arange(173) / FS
SIGNALS = np.stack([np.sin(3 * T_AXIS) + 0.2 * T_AXIS, np.sign(np.cos(5 * T_AXIS)),
                    np.cos(3 * T_AXIS) * np.sin(2 * T_AXIS) + 3.0], axis=1)  # q, sign, product


def mixed_bank(T: float = T_LEN) -> list[ModulatingFunction]:
    return [NormalizedJMF(10, 0, T), NormalizedJMF(11, 2, T), JMF(3, 5.5, T), SMF(4, T),
            SMF(6.5, T), HMF(3, 2, T)]


@pytest.mark.parametrize("d", [0, 1, 2])
@pytest.mark.parametrize("step", [1, 3, 10])
def test_sliding_integrals_match_slow_loop(d: int, step: int) -> None:
    fns = mixed_bank()
    bank = Bank(fns)
    M = bank.integrals(SIGNALS, FS, derivative=d, step=step)
    n = round(T_LEN * FS)
    starts = range(0, SIGNALS.shape[0] - n, step)
    assert M.shape == (len(starts), len(fns), 3)
    assert_matches(M, reference(fns, SIGNALS, FS, d, [(a, a + n) for a in starts]))
    np.testing.assert_allclose(bank.window_starts(SIGNALS.shape[0], FS, step=step),
                               np.array(starts) / FS, rtol=0, atol=1e-15)


def test_sliding_fft_path_matches_slow_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    """Long windows use one FFT convolution; force it on a short case and compare."""
    monkeypatch.setattr(bank_module, "DIRECT_MAX_TAPS", 4)
    fns = mixed_bank()
    M = Bank(fns).integrals(SIGNALS, FS, derivative=1, step=2)
    n = round(T_LEN * FS)
    spans = [(a, a + n) for a in range(0, SIGNALS.shape[0] - n, 2)]
    assert_matches(M, reference(fns, SIGNALS, FS, 1, spans))


def test_fft_and_direct_paths_agree_on_long_windows() -> None:
    fs = 1000.0
    t = np.arange(3000) / fs
    x = np.sin(2 * np.pi * 1.3 * t) + 0.1 * np.cos(2 * np.pi * 37 * t)
    bank = Bank.normalized_jmf(0.5, l=[10, 15], k=[0, 2])
    fft = bank.integrals(x, fs, derivative=2, step=7)  # 501 taps: FFT path
    G = bank.weights(fs, 2)
    starts = np.arange(fft.shape[0]) * 7
    direct = np.stack([x[s:s + 501] @ G.T for s in starts])
    scale = np.abs(G) @ np.abs(np.lib.stride_tricks.sliding_window_view(x, 501)[starts]).T
    assert np.all(np.abs(fft - direct) <= 1e-12 * scale.T)


def test_complex_functions_and_signals() -> None:
    fns: list[ModulatingFunction] = [FMF(2, 10, 0.3, T_LEN), SMF(5, T_LEN)]
    x = SIGNALS[:, 0] + 1j * SIGNALS[:, 2]
    M = Bank(fns).integrals(x, FS, derivative=2, step=5)
    assert np.iscomplexobj(M) and M.shape[1:] == (2,)
    n = round(T_LEN * FS)
    spans = [(a, a + n) for a in range(0, x.size - n, 5)]
    assert_matches(M, reference(fns, x[:, None], FS, 2, spans)[:, :, :, 0])


def test_simpson_rule_matches_scipy() -> None:
    fns = mixed_bank()
    M = Bank(fns).integrals(SIGNALS, FS, derivative=1, step=4, rule="simpson")
    n = round(T_LEN * FS)
    spans = [(a, a + n) for a in range(0, SIGNALS.shape[0] - n, 4)]
    assert_matches(M, reference(fns, SIGNALS, FS, 1, spans, rule="simpson"))


@given(data=st.data())
def test_interval_integrals_match_slow_loop(data: st.DataObject) -> None:
    """Random intervals of mixed lengths; each function rescaled to each interval."""
    length = SIGNALS.shape[0]
    m = data.draw(st.integers(1, 12))
    a = np.array(data.draw(st.lists(st.integers(0, length - 3), min_size=m, max_size=m)))
    n = np.array(data.draw(st.lists(st.sampled_from([2, 9, 20, 41]), min_size=m, max_size=m)))
    b = np.minimum(a + n, length - 1)
    d = data.draw(st.integers(0, 2))
    fns = [NormalizedJMF(10, 1, 1.0), JMF(3, 4, 2.0), SMF(5.5, 0.3), HMF(2, 1, 0.5)]
    M = Bank(fns).integrals(SIGNALS, FS, derivative=d, intervals=np.stack([a, b], 1) / FS)
    assert M.shape == (m, len(fns), 3)
    assert_matches(M, reference(fns, SIGNALS, FS, d, list(zip(a, b, strict=True))))


def test_interval_mode_equals_sliding_mode_on_the_same_windows() -> None:
    bank = Bank(mixed_bank())
    slide = bank.integrals(SIGNALS, FS, derivative=1, step=6)
    starts = bank.window_starts(SIGNALS.shape[0], FS, step=6)
    iv = np.stack([starts, starts + T_LEN], axis=1)
    np.testing.assert_allclose(bank.integrals(SIGNALS, FS, derivative=1, intervals=iv), slide,
                               rtol=1e-13, atol=1e-13 * np.max(np.abs(slide)))


def test_time_axis_and_extra_dimensions() -> None:
    bank = Bank(mixed_bank())
    x3 = np.stack([SIGNALS, 2 * SIGNALS], axis=2)  # (time, 3, 2)
    M = bank.integrals(x3, FS, derivative=1, step=5)
    assert M.shape[1:] == (len(bank), 3, 2)
    np.testing.assert_allclose(M[..., 1], 2 * M[..., 0], rtol=1e-14, atol=1e-14)
    moved = bank.integrals(np.moveaxis(x3, 0, 2), FS, derivative=1, step=5, axis=2)
    np.testing.assert_allclose(moved, M, rtol=1e-14, atol=1e-14)


def test_order_reduction_through_the_bank() -> None:
    """integral g q'' over every window = integral g'' q (the identification use)."""
    fs = 1000.0
    t = np.arange(2000) / fs
    q = np.sin(2 * t) + 0.5 * np.cos(5 * t + 1)
    qdd = -4 * np.sin(2 * t) - 12.5 * np.cos(5 * t + 1)
    bank = Bank.normalized_jmf(0.1)
    lhs = bank.integrals(qdd, fs, derivative=0, step=50)
    rhs = bank.integrals(q, fs, derivative=2, step=50)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-10, atol=1e-12 * np.max(np.abs(lhs)))


def test_normalized_jmf_bank_layout() -> None:
    bank = Bank.normalized_jmf(0.1)
    assert len(bank) == 33 and bank.T == 0.1 and bank.order == 10
    assert all(isinstance(g, NormalizedJMF) for g in bank)
    assert [(g.l, g.k) for g in bank][:4] == [(10, 0), (10, 1), (10, 2), (11, 0)]  # type: ignore[attr-defined]
    assert bank.n_windows(5000, 100.0, step=10) == 499  # starts 0, 10, .., 4980 (+10 samples)


def test_bank_errors() -> None:
    with pytest.raises(ValueError, match="at least one"):
        Bank([])
    with pytest.raises(TypeError, match=r"functions\[1\] must be a ModulatingFunction"):
        Bank([SMF(3, 0.1), "JMF"])  # type: ignore[list-item]
    mixed = Bank([SMF(3, 0.1), SMF(3, 0.2)])
    with pytest.raises(ValueError, match="one common window T"):
        mixed.integrals(SIGNALS, FS)
    bank = Bank(mixed_bank())
    with pytest.raises(ValueError, match="derivative=4 exceeds the smallest modulating order K=3"):
        bank.integrals(SIGNALS, FS, derivative=4)
    with pytest.raises(ValueError, match="not a whole number"):
        bank.integrals(SIGNALS, 333.3)
    with pytest.raises(ValueError, match="not on the sample grid"):
        bank.integrals(SIGNALS, FS, intervals=[[0.0, 0.1], [0.0012, 0.1]])
    with pytest.raises(ValueError, match="must satisfy 0 <= t_a < t_b"):
        bank.integrals(SIGNALS, FS, intervals=[[0.1, 0.1]])
    with pytest.raises(ValueError, match="must satisfy 0 <= t_a < t_b"):
        bank.integrals(SIGNALS, FS, intervals=[[0.5, 2.0]])
    with pytest.raises(ValueError, match=r"shape \(m, 2\)"):
        bank.integrals(SIGNALS, FS, intervals=[0.0, 0.1])
    with pytest.raises(ValueError, match="even number"):
        bank.integrals(SIGNALS, FS, intervals=[[0.0, 0.015]], rule="simpson")
    with pytest.raises(ValueError, match="applies to sliding windows only"):
        bank.integrals(SIGNALS, FS, step=2, intervals=[[0.0, 0.1]])
    with pytest.raises(ValueError, match="step must be an integer in"):
        bank.integrals(SIGNALS, FS, step=0)
    with pytest.raises(ValueError, match="x must be finite"):
        bank.integrals(np.array([np.nan] * 50), FS)
    short = bank.integrals(SIGNALS[:10], FS)
    assert short.shape == (0, len(bank), 3)
    assert bank.window_starts(10, FS).size == 0
