"""FIRStream (scalar / chunk pushes) and StreamBank (aligned multi-filter, multi-channel).

Oracles: ``np.convolve`` per channel (independent of the library's convolution engine) and
``FIRFilter.apply``; for the bank, each filter's own batch output shifted by hand and
robid's batch alignment ``estimate_states``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import AlignedEstimates, CausalJacobi, CentralJacobi, FIRFilter, StreamBank
from jacobidiff.streaming import DoubledRing


def _causal_reference(x: np.ndarray, h: np.ndarray) -> np.ndarray:
    """c[j] = sum_k h[k] x[j - k] along the last axis, NaN for j < K (np.convolve)."""
    k = h.size - 1
    flat = x.reshape(-1, x.shape[-1])
    out = np.array([np.convolve(row, h)[:x.shape[-1]] for row in flat]).reshape(x.shape)
    out = out.astype(np.result_type(out, float))
    out[..., :k] = np.nan
    return out


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    same_nan = np.array_equal(np.isnan(a), np.isnan(b))
    ok = np.isfinite(b)
    scale = 1e-10 * max(1.0, float(np.abs(b[ok]).max()) if ok.any() else 1.0)
    return same_nan and bool(np.allclose(a[ok], b[ok], rtol=1e-10, atol=scale))


# --- FIRStream: scalars --------------------------------------------------------------
@pytest.mark.parametrize("ntaps", [1, 2, 31, 1001])
def test_scalar_push_returns_one_float_per_sample(ntaps: int) -> None:
    rng = np.random.default_rng(ntaps)
    h = rng.standard_normal(ntaps)
    f = FIRFilter(h, fs=100.0, order=0, delay=0.0)
    x = rng.standard_normal(ntaps + 40)
    s = f.stream()
    got = [s.push(float(v)) for v in x]
    assert all(type(v) in (float, np.float64) for v in got)
    assert _close(np.array(got), _causal_reference(x, h))
    assert s.samples_seen == x.size


def test_scalar_kinds_all_take_the_scalar_path() -> None:
    f = FIRFilter([0.5, 0.25, 0.25], fs=1.0, order=0, delay=1.0)
    for push in (lambda s, v: s.push(v), lambda s, v: s.push(np.float32(v)),
                 lambda s, v: s.push(np.array(v)), lambda s, v: s.push(int(v))):
        s = f.stream()
        got = [push(s, v) for v in (4.0, 8.0, 2.0, 6.0)]
        assert np.isnan(got[0]) and np.isnan(got[1])
        assert got[2:] == [0.5 * 2 + 0.25 * 8 + 0.25 * 4, 0.5 * 6 + 0.25 * 2 + 0.25 * 8]
        assert all(np.ndim(v) == 0 for v in got)


@pytest.mark.parametrize("lead", [1, 5, 20])
def test_scalar_push_with_lead_returns_the_estimate_lead_samples_back(lead: int) -> None:
    f = CentralJacobi(order=1, kappa=1.0, mu=2.0, q=1, N=2 * lead).fir(50.0, rule="exact")
    assert f.lead == lead
    x = np.cos(np.arange(120) / 9.0)
    s = f.stream()
    scalars = np.array([s.push(float(v)) for v in x])
    batch = f.apply(x)
    # push j answers y[j - lead]: the first `lead` results precede output 0 (NaN)
    assert np.isnan(scalars[:lead]).all()
    assert _close(np.concatenate([scalars[lead:], s.finish()]), batch)


def test_scalar_then_chunk_then_scalar_is_one_signal() -> None:
    rng = np.random.default_rng(3)
    f = CausalJacobi(order=2, kappa=1.0, mu=1.0, q=1, N=60).fir(200.0, rule="exact")
    x = rng.standard_normal(300)
    s = f.stream()
    parts = [np.array([s.push(float(v)) for v in x[:10]]), s.push(x[10:13]),
             s.push(x[13:250]), np.array([s.push(float(v)) for v in x[250:]])]
    assert _close(np.concatenate(parts), f.apply(x))


def test_complex_taps_and_complex_scalars() -> None:
    h = np.array([1.0 + 2.0j, -0.5j, 0.25])
    f = FIRFilter(h, fs=1.0, order=0, delay=0.0)
    x = np.array([1.0, 2.0 - 1.0j, -3.0, 0.5j, 4.0])
    s = f.stream()
    got = np.array([s.push(v) for v in x])
    assert _close(got, _causal_reference(x, h))
    s = FIRFilter([1.0, -1.0], fs=1.0, order=1, delay=0.5).stream()
    got = [s.push(1.0), s.push(3.0), s.push(2.0 + 1.0j)]
    assert np.isnan(got[0]) and got[1] == 2.0 and got[2] == -1.0 + 1.0j


# --- FIRStream: chunks ---------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(central=st.booleans(), half=st.sampled_from([2, 3, 15, 50, 200]),
       channels=st.sampled_from([(), (2,), (2, 3)]), axis_pos=st.integers(0, 2),
       cuts=st.lists(st.integers(0, 600), max_size=8), singles=st.integers(0, 12),
       seed=st.integers(0, 1000))
def test_stream_equals_batch_for_any_chunking(central: bool, half: int,
                                              channels: tuple[int, ...], axis_pos: int,
                                              cuts: list[int], singles: int, seed: int
                                              ) -> None:
    d = (CentralJacobi(order=1, kappa=2.0, mu=1.0, q=1, N=2 * half) if central
         else CausalJacobi(order=1, kappa=2.0, mu=1.0, q=1, N=2 * half))
    f = d.fir(1000.0, rule="exact")
    rng = np.random.default_rng(seed)
    length = 600
    axis = min(axis_pos, len(channels))
    x = np.moveaxis(rng.standard_normal((*channels, length)), -1, axis)
    batch = f.apply(x, axis=axis)
    # size-1 chunks at the start (the per-sample path), then arbitrary cuts
    bounds = sorted({0, *range(1, singles + 1), *cuts, length})
    s = f.stream(axis=axis)
    parts = [s.push(np.take(x, range(a, b), axis=axis)) for a, b in itertools.pairwise(bounds)]
    parts.append(s.finish())
    streamed = np.concatenate(parts, axis=axis)
    assert streamed.shape == batch.shape
    assert _close(streamed, batch)


@pytest.mark.parametrize("ntaps", [3, 97, 1001])
@pytest.mark.parametrize("chunk", [1, 8, 9, 32, 33, 5000])
def test_every_chunk_path_matches_numpy_convolve(ntaps: int, chunk: int) -> None:
    rng = np.random.default_rng(ntaps + chunk)
    h = rng.standard_normal(ntaps)
    f = FIRFilter(h, fs=10.0, order=0, delay=0.0)
    x = rng.standard_normal((2, 6000))
    s = f.stream()
    y = np.concatenate([s.push(x[:, a:a + chunk]) for a in range(0, 6000, chunk)], axis=-1)
    assert _close(y, _causal_reference(x, h))


def test_empty_chunks_and_reset() -> None:
    f = FIRFilter([1.0, 1.0], fs=1.0, order=0, delay=0.5)
    s = f.stream()
    assert s.push(np.zeros(0)).shape == (0,)
    assert np.isnan(s.push(1.0))
    assert s.push(2.0) == 3.0
    s.reset()
    assert s.samples_seen == 0 and np.isnan(s.push(5.0))
    assert s.filter is f


# --- FIRStream: bad input ------------------------------------------------------------
def test_bad_pushes_are_rejected_and_leave_the_stream_unchanged() -> None:
    f = FIRFilter([0.5, 0.5], fs=1.0, order=0, delay=0.5)
    s = f.stream()
    s.push(1.0)
    for bad, err, msg in ((math.nan, ValueError, "finite"), (math.inf, ValueError, "finite"),
                          (np.float64(-np.inf), ValueError, "finite"),
                          (np.array(np.nan), ValueError, "finite"),
                          ("1.0", TypeError, "real number"), (None, TypeError, "real number"),
                          (np.array([1.0, np.nan]), ValueError, "finite"),
                          ([1.0, "a"], TypeError, "chunk")):
        with pytest.raises(err, match=msg):
            s.push(bad)  # type: ignore[arg-type]
    assert s.samples_seen == 1
    assert s.push(3.0) == 2.0          # the window still holds 1.0
    multi = f.stream()
    multi.push(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="single-channel"):
        multi.push(1.0)
    with pytest.raises(ValueError, match="does not match earlier chunks"):
        multi.push(np.zeros((3, 4)))
    with pytest.raises(TypeError, match="axis must be an integer"):
        f.stream(axis=1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="axis must be in"):
        f.stream(axis=2).push(np.zeros(4))


# --- DoubledRing ---------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(length=st.integers(1, 20), pushes=st.integers(0, 70))
def test_doubled_ring_window_is_the_last_samples_without_copies(length: int, pushes: int
                                                                ) -> None:
    ring = DoubledRing(length, (2,))
    history = [np.zeros(2)] * length
    for k in range(pushes):
        sample = np.array([k, -k], dtype=float)
        ring.append(sample)
        history.append(sample)
    w = ring.window
    assert np.shares_memory(w, ring._buffer) and w.flags.c_contiguous
    np.testing.assert_array_equal(w, np.array(history[-length:]))


# --- StreamBank ----------------------------------------------------------------------
def _batch_aligned(bank: StreamBank, x: np.ndarray) -> np.ndarray:
    """Each aligned filter applied in batch (np.convolve), shape (samples, filters, ch)."""
    out = [_causal_reference(np.moveaxis(x, 0, -1), g.taps) for g in bank.aligned_filters]
    return np.moveaxis(np.array(out), -1, 0)


@pytest.mark.parametrize("channels", [(), (7,), (2, 3)])
def test_bank_on_a_common_grid_equals_shifted_batch_outputs(channels: tuple[int, ...]) -> None:
    fs = 500.0
    fl = [CentralJacobi(0, 2.0, 2.0, 2, N=20).fir(fs, rule="exact"),
          CentralJacobi(1, 2.0, 2.0, 2, N=40).fir(fs, rule="exact"),
          CausalJacobi(2, 1.0, 1.0, 1, N=30, xi=0.5).fir(fs, rule="exact")]
    bank = StreamBank(fl, channels=channels, t0=2.0)
    lags = [f.lag_samples for f in fl]
    assert bank.delay_samples == pytest.approx(max(lags))
    assert bank.delay == pytest.approx(max(lags) / fs)
    assert [s + lag for s, lag in zip(bank.shifts, lags, strict=True)] == pytest.approx(
        [max(lags)] * 3)
    assert np.all(bank.offsets == 0.0)
    rng = np.random.default_rng(0)
    x = rng.standard_normal((200, *channels))
    outs = [bank.push(xi) for xi in x]
    assert all(isinstance(o, AlignedEstimates) and o.values.shape == (3, *channels)
               for o in outs)
    got = np.array([o.values for o in outs])
    # filter f's bank output at push j is its own apply() output at j - lead_f - shift_f
    for fi, (f, shift) in enumerate(zip(fl, bank.shifts, strict=True)):
        y = np.moveaxis(f.apply(np.moveaxis(x, 0, -1)), -1, 0)
        back = f.lead + shift
        want = np.full_like(y, np.nan)
        want[back:] = y[:y.shape[0] - back]
        assert _close(got[:, fi], want)
    t = np.array([o.t for o in outs])
    np.testing.assert_allclose(t, 2.0 + np.arange(200) / fs - bank.delay, rtol=0, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(spec=st.lists(st.tuples(st.integers(1, 40), st.integers(0, 39), st.integers(-5, 30)),
                     min_size=1, max_size=4),
       channels=st.sampled_from([(), (3,), (2, 2)]), seed=st.integers(0, 1000))
def test_bank_equals_each_filter_delayed_by_its_shift(spec: list[tuple[int, int, int]],
                                                      channels: tuple[int, ...], seed: int
                                                      ) -> None:
    """Random taps, leads and whole-sample delays: push j of row f is apply()[j - back_f]."""
    rng = np.random.default_rng(seed)
    fs = 50.0
    fl = [FIRFilter(rng.standard_normal(n), fs, order=0, delay=d / fs, lead=min(lead, n - 1))
          for n, lead, d in spec]
    bank = StreamBank(fl, channels=channels)
    x = rng.standard_normal((120, *channels))
    got = np.array([bank.push(v).values for v in x])
    for fi, (f, shift) in enumerate(zip(fl, bank.shifts, strict=True)):
        assert shift >= 0 and f.lag_samples + shift == pytest.approx(bank.delay_samples)
        y = np.moveaxis(f.apply(np.moveaxis(x, 0, -1)), -1, 0)
        back = f.lead + shift
        want = np.full_like(y, np.nan)
        want[back:] = y[:y.shape[0] - back]
        # the stream is causal: the last `lead` batch outputs have no window yet, but the
        # bank's rows are defined wherever the delayed causal window is complete
        ok = np.isfinite(want)
        assert _close(np.where(ok, got[:, fi], np.nan), want)
        finite = np.isfinite(got[:, fi].reshape(120, -1))
        valid = np.arange(120) >= f.ntaps - 1 + shift   # the row's own window is complete
        assert np.array_equal(finite, np.broadcast_to(valid[:, None], finite.shape))


@pytest.mark.parametrize("fractional", ["nearest", "linear"])
def test_bank_fractional_alignment(fractional: str) -> None:
    """Causal Jacobi filters at optimal xi have fractional delays (the robid set)."""
    fs = 1000.0
    fl = [CausalJacobi(n, 0.94, 0.0, 1, T=T).fir(fs, rule="exact")
          for n, T in ((0, 0.03), (1, 0.06), (2, 0.09))]
    with pytest.raises(ValueError, match="not a whole number of samples"):
        StreamBank(fl, channels=2)
    bank = StreamBank(fl, channels=2, fractional=fractional)  # type: ignore[arg-type]
    x = np.column_stack([np.sin(np.arange(400) / 30.0), np.cos(np.arange(400) / 17.0)])
    got = np.array([bank.push(v).values for v in x])
    assert _close(got, _batch_aligned(bank, x))
    degrees = [g.exactness_degree for g in bank.aligned_filters]
    if fractional == "nearest":
        assert np.all(np.abs(bank.offsets) <= 0.5 / fs + 1e-15)
        assert np.any(bank.offsets != 0)
        assert degrees == [f.exactness_degree for f in fl]   # zero padding keeps exactness
        # each estimate is exact at its own instant t + offset on polynomials
        for g, off in zip(bank.aligned_filters, bank.offsets, strict=True):
            assert g.delay == pytest.approx(bank.delay - off, abs=1e-15)
    else:
        assert np.all(bank.offsets == 0)
        assert all(g.delay == bank.delay for g in bank.aligned_filters)
        assert all(d is not None and d >= 1 for d in degrees)


def test_bank_estimates_a_polynomial_at_the_stated_instant() -> None:
    fs = 1000.0
    fl = [CentralJacobi(n, 1.0, 1.0, 2, N=N).fir(fs, rule="exact")
          for n, N in ((0, 50), (1, 100), (2, 300))]
    bank = StreamBank(fl, channels=7)
    a = np.linspace(-1, 1, 7)
    b = np.linspace(0.5, 2, 7)
    for k in range(400):
        t = k / fs
        out = bank.push(a * t**3 + b * t)
    t = out.t
    want = [a * t**3 + b * t, 3 * a * t**2 + b, 6 * a * t]
    np.testing.assert_allclose(out.values, want, rtol=1e-8, atol=1e-8)


def test_bank_matches_robid_batch_alignment() -> None:
    """fractional="linear" is the stream form of robid.models.processing.estimate_states."""
    from robid.models.processing import FilterSet, estimate_states
    from robid.online.loop import MeasuredRun

    fs = 1000.0
    fl = [CausalJacobi(n, 0.94, 0.0, 1, T=T).fir(fs, rule="exact")
          for n, T in ((0, 0.02), (1, 0.05), (2, 0.08))]
    fset = FilterSet(fl[0], fl[1], fl[2])
    rng = np.random.default_rng(5)
    n, joints = 300, 3
    t = np.arange(n) / fs
    q = np.sin(np.outer(t, [7.0, 11.0, 13.0])) + 1e-3 * rng.standard_normal((n, joints))
    tau = np.cos(np.outer(t, [5.0, 3.0, 9.0]))
    states = estimate_states(MeasuredRun(t, q, tau), fset, acceleration=True)
    bank = StreamBank([fset.position, fset.velocity, fset.acceleration, fset.torque_filter],
                      channels=(2, joints), fractional="linear")
    outs = [bank.push(np.stack([qi, ti])) for qi, ti in zip(q, tau, strict=True)]
    times = np.array([o.t for o in outs])
    rows = np.flatnonzero(np.isin(np.round(times * fs), np.round(states.t * fs)))
    vals = np.array([outs[i].values for i in rows])
    assert rows.size == states.t.size
    np.testing.assert_allclose(times[rows], states.t, atol=1e-12)
    for got, want in ((vals[:, 0, 0], states.q), (vals[:, 1, 0], states.qd),
                      (vals[:, 2, 0], states.qdd), (vals[:, 3, 1], states.tau)):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_bank_fill_starts_at_rest_and_reset_forgets() -> None:
    fs = 100.0
    fl = [FIRFilter([fs, -fs], fs, order=1, delay=0.5 / fs),
          FIRFilter([0.5, 0.5], fs, order=0, delay=0.5 / fs)]
    bank = StreamBank(fl, channels=2)
    bank.fill([1.0, 2.0])
    out = bank.push([1.5, 2.0])
    np.testing.assert_allclose(out.values, [[50.0, 0.0], [1.25, 2.0]])
    assert out.t == pytest.approx(-0.5 / fs) and bank.samples_seen == 1
    bank.reset()
    assert np.isnan(bank.push([0.0, 0.0]).values).all()
    assert bank.samples_seen == 1 and bank.channels == (2,) and bank.ntaps == 2


def test_bank_rows_turn_valid_when_their_own_window_fills() -> None:
    fl = [FIRFilter(np.ones(3) / 3, 1.0, 0, 1.0), FIRFilter(np.ones(7) / 7, 1.0, 0, 3.0)]
    bank = StreamBank(fl)
    assert bank.shifts == (2, 0) and bank.ntaps == 7
    valid = [np.isfinite(bank.push(1.0).values) for _ in range(8)]
    assert [bool(v[0]) for v in valid] == [False] * 4 + [True] * 4    # 3 taps + 2 zeros
    assert [bool(v[1]) for v in valid] == [False] * 6 + [True] * 2


def test_bank_bad_input() -> None:
    f = FIRFilter([1.0, 1.0], 10.0, 0, 0.05)
    with pytest.raises(ValueError, match="non-empty"):
        StreamBank([])
    with pytest.raises(TypeError, match=r"filters\[1\] must be an FIRFilter"):
        StreamBank([f, "velocity"])  # type: ignore[list-item]
    with pytest.raises(TypeError, match="complex taps"):
        StreamBank([FIRFilter([1j, 1.0], 10.0, 0, 0.05)])
    with pytest.raises(ValueError, match="one sampling rate"):
        StreamBank([f, FIRFilter([1.0, 1.0], 20.0, 0, 0.025)])
    with pytest.raises(ValueError, match="fractional must be one of"):
        StreamBank([f], fractional="cubic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"channels\[0\] must be an integer in \[1, inf\]"):
        StreamBank([f], channels=0)
    with pytest.raises(TypeError, match="channels must be"):
        StreamBank([f], channels="7")  # type: ignore[arg-type]
    bank = StreamBank([f], channels=3)
    bank.push([1.0, 2.0, 3.0])
    for bad, err, msg in (([1.0, 2.0], ValueError, r"shape \(3,\)"),
                          ([1.0, np.nan, 3.0], ValueError, "finite"),
                          ([1.0, np.inf, 3.0], ValueError, "finite"),
                          (["a", "b", "c"], TypeError, "real numbers"),
                          ([1j, 0, 0], TypeError, "real numbers")):
        with pytest.raises(err, match=msg):
            bank.push(bad)
    out = bank.push(np.array([1e200, 0.0, 0.0]))     # huge but in range is fine
    assert out.values[0, 0] == 1e200 + 1.0 and bank.samples_seen == 2
    with pytest.raises(ValueError, match="float64 maximum"):  # 1e308 * (1 + 1) overflows
        bank.push([1e308, 0.0, 0.0])
    assert bank.samples_seen == 2
