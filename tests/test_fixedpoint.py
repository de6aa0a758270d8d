"""Quantization: exactness that survives (checked at 150 digits with mpmath, independently of
``jacobidiff.moments`` and of the module's own integer arithmetic), the moment-preserving
integer taps, range guarantees, the bit-level model, the analysis numbers and bad input."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter, cutoff
from jacobidiff.fixedpoint import QuantizedFilter, quantize


def _surviving_degree_mpmath(q: QuantizedFilter, top: int) -> int:
    """Largest d with sum_k c_k (lag - k)^m == scale n! [m == n] for all m <= d, at 150
    digits (integer taps and a lag that is a float or a small rational are exact there; a
    lag within 1e-9 of a fraction with denominator <= 1000 is taken as that fraction)."""
    f = q.source
    with mp.workdps(150):
        lag = mp.mpf(f.lag_samples)
        small = Fraction(f.lag_samples).limit_denominator(1000)  # e.g. central, or q = 0
        if abs(float(small) - f.lag_samples) <= 1e-9 * max(1.0, f.lag_samples):
            lag = mp.mpf(small.numerator) / small.denominator
        coeffs = [mp.mpf(int(c)) if q.dtype != "float32" else mp.mpf(float(c))
                  for c in q.coefficients]
        scale = mp.mpf(q.scale_multiplier) * mp.mpf(2) ** q.shift if q.dtype != "float32" \
            else mp.mpf(1)
        degree = -1
        for m in range(top + 1):
            got = mp.fsum(c * (lag - k) ** m for k, c in enumerate(coeffs))
            target = scale * math.factorial(f.order) if m == f.order else mp.mpf(0)
            size = mp.fsum(abs(c) * abs(lag - k) ** m for k, c in enumerate(coeffs)) + abs(target)
            if abs(got - target) > mp.mpf(10) ** -120 * size:
                break
            degree = m
    return degree


designs = st.one_of(
    st.builds(lambda n, q, k, N: CentralJacobi(order=n, kappa=k, mu=k, q=q, N=2 * N).fir(
        fs=100.0, rule="exact"),
        st.integers(0, 2), st.integers(0, 3), st.sampled_from([0.0, 1.0, 2.0]),
        st.integers(8, 30)),
    st.builds(lambda n, q, k, N: CausalJacobi(order=n, kappa=k, mu=k + 1, q=q, N=N).fir(
        fs=1000.0, rule="exact"),
        st.integers(0, 2), st.integers(0, 2), st.sampled_from([0.0, 2.0]), st.integers(12, 60)),
)


@given(filt=designs, dtype=st.sampled_from(["q15", "q31"]),
       method=st.sampled_from(["round", "moment"]), mult=st.sampled_from([1, 3, 15]))
def test_surviving_degree_matches_high_precision(filt: FIRFilter, dtype: str, method: str,
                                                  mult: int) -> None:
    q = quantize(filt, dtype, method=method, scale_multiplier=mult)  # type: ignore[arg-type]
    top = q.moment_defects.size - 1
    assert q.exactness_degree == _surviving_degree_mpmath(q, top)
    assert q.filter.exactness_degree == q.exactness_degree
    # stored integers fit their type; the dequantized taps are c / scale * fs^n
    assert np.max(np.abs(q.coefficients)) <= 2 ** q.fraction_bits - 1
    np.testing.assert_array_equal(q.filter.taps,
                                  q.coefficients / q.scale * filt.fs ** filt.order)
    if method == "moment":
        # the lag-independent conditions m <= n are always reachable with an integer scale
        assert q.exactness_degree >= min(filt.order, q.source_degree)
        assert q.tap_error_lsb < 3.0  # short windows with many kept moments cost most


@given(filt=designs)
def test_float32_defects_match_high_precision(filt: FIRFilter) -> None:
    q = quantize(filt, "float32")
    assert q.exactness_degree == _surviving_degree_mpmath(q, q.moment_defects.size - 1)
    with mp.workdps(150):  # the relative defect of m = 0 itself, at 150 digits
        s = mp.fsum(mp.mpf(float(c)) for c in q.coefficients)
        size = mp.fsum(abs(mp.mpf(float(c))) for c in q.coefficients)
        want = 1 if filt.order == 0 else 0
        expected = float(abs(s - want) / (size + want))
    assert q.moment_defects[0] == pytest.approx(expected, rel=1e-12, abs=1e-300)


@given(filt=designs)
def test_moment_method_never_loses_to_rounding(filt: FIRFilter) -> None:
    for dtype in ("q15", "q31"):
        plain = quantize(filt, dtype)  # type: ignore[arg-type]
        kept = quantize(filt, dtype, method="moment")  # type: ignore[arg-type]
        assert kept.exactness_degree >= plain.exactness_degree
        assert kept.exactness_degree >= min(filt.order, kept.source_degree)


def test_scale_decides_what_survives() -> None:
    """Central first derivative, degree 4 designed: a power-of-two scale can keep degree 2 only
    (U_3 carries a factor 1/3); scale 3 * 2^s keeps all of it."""
    f = CentralJacobi(order=1, kappa=2, mu=2, q=2, T=0.2).fir(fs=100.0, rule="exact")
    assert f.exactness_degree == 4
    assert quantize(f, "q15").exactness_degree == 0
    assert quantize(f, "q15", method="moment").exactness_degree == 2
    assert quantize(f, "q15", method="moment", scale_multiplier=3).exactness_degree == 4
    assert quantize(f, "q31", method="moment", scale_multiplier=3).exactness_degree == 4


@given(c=st.lists(st.integers(-10**6, 10**6), min_size=3, max_size=40),
       lead=st.integers(0, 39))
def test_degree_three_needs_a_factor_three(c: list[int], lead: int) -> None:
    """sum c u^3 - sum c u = sum c (u-1) u (u+1) is a multiple of 6 for integer u = lag - k,
    so sum c u = 2^s (first derivative) and sum c u^3 = 0 cannot both hold."""
    u = [lead - k for k in range(len(c))]
    s1 = sum(ci * ui for ci, ui in zip(c, u, strict=True))
    s3 = sum(ci * ui**3 for ci, ui in zip(c, u, strict=True))
    assert (s3 - s1) % 6 == 0


def test_moment_taps_on_a_long_causal_window() -> None:
    f = CausalJacobi(order=2, kappa=2, mu=2, q=1, T=0.3).fir(fs=1000.0, rule="exact")
    plain = quantize(f, "q15")
    kept = quantize(f, "q15", method="moment")
    assert plain.exactness_degree == -1  # rounding breaks even sum h = 0
    assert kept.exactness_degree == 2  # the irrational optimal lag allows m <= n only
    assert kept.tap_error_lsb < 0.6
    assert abs(kept.dc_gain_error) == 0.0
    assert abs(plain.dc_gain_error) > 0.0


def test_moment_taps_on_thousands_of_taps() -> None:
    """Long windows (the Gram matrix of the lattice is far too ill-conditioned to factor
    whole) keep their moments and stay near the real taps."""
    f = CausalJacobi(order=1, kappa=2, mu=2, q=1, N=3000, xi=0.25).fir(fs=1000.0,
                                                                       rule="exact")
    kept = quantize(f, "q31", method="moment")
    assert kept.exactness_degree == 2 == _surviving_degree_mpmath(kept, 3)
    assert kept.tap_error_lsb < 0.6


# --- ranges and the arithmetic model ------------------------------------------------------------
@pytest.mark.parametrize("dtype", ["q15", "q31"])
@pytest.mark.parametrize("input_range", [1.0, 0.3])
def test_worst_case_input_neither_overflows_nor_saturates(dtype: str, input_range: float
                                                          ) -> None:
    f = CausalJacobi(order=1, kappa=1, mu=1, q=1, T=0.05).fir(fs=1000.0, rule="exact")
    q = quantize(f, dtype, input_range=input_range)  # type: ignore[arg-type]
    c = [int(v) for v in q.coefficients]
    xmax = q.input_max
    assert sum(abs(v) for v in c) * xmax == q.accumulator_bound
    assert q.accumulator_bound + (1 << q.output_shift) < 2**63
    assert q.accumulator_headroom_bits >= 0 and q.output_headroom_bits >= 0
    # the input that makes |acc| largest: +-xmax with the signs of the taps (newest first)
    worst = np.array([xmax * (1 if v > 0 else -1) if v else 0 for v in c[::-1]], dtype=np.int64)
    worst = np.minimum(worst, 2**q.fraction_bits - 1)
    y = q.simulate(worst)
    acc_last = sum(ci * int(xi) for ci, xi in zip(c, worst[::-1], strict=True))
    assert abs(int(y[-1])) <= 2**q.fraction_bits - 1
    assert int(y[-1]) == _round_half_away(acc_last, q.output_shift)


def _round_half_away(acc: int, r: int) -> int:
    if r == 0:
        return acc
    mag = (abs(acc) + (1 << (r - 1))) >> r
    return mag if acc >= 0 else -mag


@given(seed=st.integers(0, 2**32 - 1), dtype=st.sampled_from(["q15", "q31"]),
       rounding=st.sampled_from(["half-away", "floor"]))
def test_simulate_equals_python_integer_arithmetic(seed: int, dtype: str, rounding: str
                                                   ) -> None:
    f = CentralJacobi(order=2, kappa=1, mu=1, q=2, N=16).fir(fs=200.0, rule="exact")
    q = quantize(f, dtype, input_range=0.5)  # type: ignore[arg-type]
    rng = np.random.default_rng(seed)
    x = rng.integers(-q.input_max, q.input_max + 1, size=60)
    r = q.output_shift if rounding == "half-away" else q.fraction_bits
    y = q.simulate(x, rounding=rounding, output_shift=r)  # type: ignore[arg-type]
    c = [int(v) for v in q.coefficients]
    lim = 2**q.fraction_bits
    for i in (0, 5, 17, 59):
        acc = sum(c[k] * int(x[i - k]) for k in range(len(c)) if i - k >= 0)
        want = _round_half_away(acc, r) if rounding == "half-away" else acc >> r
        assert int(y[i]) == min(max(want, -lim), lim - 1)


def test_imposed_output_shift_lowers_the_tap_scale() -> None:
    f = CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=1000.0, rule="exact")
    free = quantize(f, "q15")
    cmsis = quantize(f, "q15", output_shift=15)
    assert cmsis.output_shift == 15 and cmsis.shift < free.shift
    assert cmsis.output_headroom_bits >= 0


def test_input_outside_the_stated_range_is_rejected() -> None:
    f = CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=1000.0, rule="exact")
    q = quantize(f, "q15", input_range=0.25)
    with pytest.raises(ValueError, match=r"input_range=0\.25"):
        q.simulate(np.array([0, 9000]))
    with pytest.raises(TypeError, match="integer"):
        q.simulate(np.array([0.5]))


# --- analysis numbers, against direct computations ----------------------------------------------
def test_analysis_numbers() -> None:
    f = CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=1000.0, rule="exact")
    q = quantize(f, "q15")
    hq = q.coefficients / q.scale * 1000.0
    lag = f.lag_samples
    assert q.dc_gain_error == pytest.approx(float(np.sum(hq)), abs=1e-12)
    ramp = float(np.sum(hq * (lag - np.arange(f.ntaps)) / 1000.0)) - 1.0
    assert q.ramp_gain_error == pytest.approx(ramp, abs=1e-12)
    assert q.noise_l1 == pytest.approx(float(np.sum(np.abs(hq))))
    assert q.noise_l2 == pytest.approx(float(np.linalg.norm(hq)))
    assert q.cutoff_shift == pytest.approx(cutoff(q.filter) - cutoff(f))
    assert abs(q.cutoff_shift) < 1e-3 * cutoff(f)
    np.testing.assert_allclose(q.tap_error, hq - f.taps, atol=1e-9)
    # one output LSB: fs^n 2^(r - f) / scale
    assert q.output_lsb == pytest.approx(1000.0 * 2.0 ** (q.output_shift - 15) / q.scale)
    assert q.output_noise_rms == pytest.approx(q.output_lsb / math.sqrt(12))
    # defects of the original double taps in the same exact arithmetic are rounding-small
    assert np.all(q.moment_defects[: q.source_degree + 1] < 2.0**-13)


def test_float32() -> None:
    f = CentralJacobi(order=2, kappa=1, mu=1, q=2, T=0.04).fir(fs=1000.0, rule="exact")
    q = f.quantize("float32")
    assert q.coefficients.dtype == np.float32
    assert np.all(q.moment_defects[: f.exactness_degree + 1] < 1e-6)
    assert abs(q.cutoff_shift) < 1e-4
    x = np.sin(np.arange(300) / 10.0)
    y32 = np.zeros(x.size, dtype=np.float32)
    g32 = q.coefficients
    x32 = x.astype(np.float32)
    for i in range(x.size):  # float32 accumulation, newest first, as the C code
        acc = np.float32(0)
        for k in range(min(i + 1, g32.size)):
            acc = np.float32(acc + g32[k] * x32[i - k])
        y32[i] = acc * np.float32(1e6)
    exact = np.convolve(x, f.taps)[: x.size]
    assert np.all(np.abs(y32 - exact) <= q.float32_error_bound(x))


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"dtype": "q7"}, ValueError, "dtype"),
    ({"dtype": "q15", "method": "best"}, ValueError, "method"),
    ({"dtype": "q15", "input_range": 0.0}, ValueError, "input_range"),
    ({"dtype": "q15", "input_range": 1.5}, ValueError, "input_range"),
    ({"dtype": "q15", "scale_multiplier": 2}, ValueError, "odd"),
    ({"dtype": "float32", "method": "moment"}, ValueError, "q15/q31"),
    ({"dtype": "q15", "output_shift": -1}, ValueError, "output_shift"),
])
def test_bad_arguments(kwargs: dict[str, object], error: type[Exception], match: str) -> None:
    f = CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=1000.0, rule="exact")
    with pytest.raises(error, match=match):
        quantize(f, **kwargs)  # type: ignore[arg-type]


def test_bad_filters() -> None:
    with pytest.raises(TypeError, match="FIRFilter"):
        quantize([1.0, -1.0], "q15")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="complex"):
        quantize(FIRFilter([1j, 1.0], fs=1.0, order=0, delay=0.0), "q15")
    with pytest.raises(ValueError, match="zero"):
        quantize(FIRFilter([0.0, 0.0], fs=1.0, order=0, delay=0.0), "q15")


def test_docs_quantization_table_is_current() -> None:
    """The rounding vs moment-preserving table of docs/deploying.md is what the code gives."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "figures" / "quantization_table.py"
    spec = importlib.util.spec_from_file_location("quantization_table", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.current() == module.table_markdown(), (
        "docs/deploying.md is stale: run .venv/bin/python figures/quantization_table.py")
