"""Export: the generated C is compiled and run (proof by compiling), CMSIS-DSP layout,
JSON spec round trip, NPZ / CSV content, atomic writes and bad input."""

from __future__ import annotations

import ctypes
import json
import re
from pathlib import Path

import numpy as np
import pytest
from c_build import build, call, compiler, driver

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter, SavitzkyGolay, design
from jacobidiff.export import ExportedFilter, export_filter, spec_entry
from jacobidiff.specs import load_spec_file

FS = 1000.0


@pytest.fixture(scope="module")
def causal() -> FIRFilter:
    return CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=FS, rule="exact")


@pytest.fixture(scope="module")
def central() -> FIRFilter:
    return CentralJacobi(order=2, kappa=1, mu=1, q=2, T=0.04).fir(fs=FS, rule="exact")


def _signal(n: int = 600, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return np.sin(2 * np.pi * 7 * t) + 0.3 * np.cos(2 * np.pi * 31 * t) + 0.05 * rng.normal(
        size=n)


def _compiled(tmp: Path, filt: FIRFilter, dtype: str, name: str, **kw: object
              ) -> tuple[ctypes.CDLL, ExportedFilter]:
    out = export_filter(filt, "c", dtype=dtype, name=name, **kw)  # type: ignore[arg-type]
    out.write(tmp)
    ctype = {"double": "double", "float": "float", "q15": "int16_t", "q31": "int32_t"}[dtype]
    (tmp / "driver.c").write_text(driver(name, ctype))
    return build(tmp, [f"{name}.c", "driver.c"], lib=f"lib{name}.so"), out


def _causal_reference(filt: FIRFilter, x: np.ndarray) -> np.ndarray:
    """``apply`` shifted to the causal realization (output i uses samples up to i)."""
    y = filt.apply(x)
    out = np.full_like(y, np.nan)
    out[filt.lead:] = y[: y.size - filt.lead]
    return out


# --- proof by compiling: the c format -------------------------------------------------------
@pytest.mark.parametrize("which", ["causal", "central"])
def test_double_c_equals_apply(which: str, request: pytest.FixtureRequest,
                               tmp_path: Path) -> None:
    filt = request.getfixturevalue(which)
    lib, _ = _compiled(tmp_path, filt, "double", f"d_{which}")
    x = _signal()
    y_c = call(lib, "run", x, "double")
    ref = _causal_reference(filt, x)
    full = ~np.isnan(ref)
    assert full.sum() > 400
    err = np.max(np.abs(y_c[full] - ref[full]))
    assert err <= 1e-12 * np.max(np.abs(ref[full]))
    # the start-up (zero state) is the FIR with zeros before the first sample
    np.testing.assert_allclose(y_c, np.convolve(x, filt.taps)[: x.size], rtol=0,
                               atol=1e-12 * np.max(np.abs(ref[full])))


def test_reset_fills_the_window(causal: FIRFilter, tmp_path: Path) -> None:
    lib, _ = _compiled(tmp_path, causal, "double", "d_reset")
    ramp = 2.5 + 0.1 * np.arange(50) / FS * FS  # slope 0.1 per sample
    y = call(lib, "run_steps_after_reset", ramp, "double", 2.5)
    # window holds 2.5 before the ramp: the first output is the FIR of [2.5 ..., ramp[0]]
    window = np.concatenate([[ramp[0]], np.full(causal.ntaps - 1, 2.5)])
    assert y[0] == pytest.approx(float(causal.taps @ window), abs=1e-9)
    # a full window of the ramp: the derivative, 0.1 per sample = 100 per second
    assert y[-1] == pytest.approx(100.0, rel=1e-9)


def test_float_c_within_rounding_bound(central: FIRFilter, tmp_path: Path) -> None:
    lib, out = _compiled(tmp_path, central, "float", "f_central")
    assert out.quantized is not None
    x = 3.0 * _signal(seed=2)
    y_c = call(lib, "run", x, "float").astype(float)
    exact = np.convolve(x, central.taps)[: x.size]
    bound = out.quantized.float32_error_bound(x)
    err = np.abs(y_c - exact)
    assert np.all(err <= bound)
    assert np.max(err) > 0  # the comparison is not trivially exact
    assert np.max(bound) < 1e-4 * np.max(np.abs(exact))  # and the bound is not vacuous


@pytest.mark.parametrize(("dtype", "method", "input_range"),
                         [("q15", "round", 1.0), ("q15", "moment", 0.5),
                          ("q31", "round", 1.0), ("q31", "moment", 0.25)])
def test_fixed_point_c_is_bit_exact(dtype: str, method: str, input_range: float,
                                    causal: FIRFilter, tmp_path: Path) -> None:
    name = f"{dtype}_{method}"
    lib, out = _compiled(tmp_path, causal, dtype, name, method=method,
                         input_range=input_range)
    q = out.quantized
    assert q is not None
    rng = np.random.default_rng(7)
    x = q.quantize_input(input_range * _signal(seed=3) / 1.5)
    extremes = rng.choice([-q.input_max, q.input_max - 1, 0, 1, -1], size=200)
    x_all = np.concatenate([x, extremes.astype(np.int64)])
    y_c = call(lib, "run", x_all, dtype).astype(np.int64)
    y_model = q.simulate(x_all)
    np.testing.assert_array_equal(y_c, y_model)
    assert np.any(y_model != 0)
    # the dequantized output approximates the double filter
    y_phys = y_model[: x.size] * q.output_lsb
    ref = np.convolve(x / 2.0**q.fraction_bits, causal.taps)[: x.size]
    assert np.max(np.abs(y_phys - ref)) < 2e-2 * np.max(np.abs(ref)) + 2 * q.output_lsb


@pytest.mark.parametrize("filt", [
    FIRFilter([0.75], fs=10.0, order=0, delay=0.0),
    FIRFilter([10.0, -10.0], fs=10.0, order=1, delay=0.05),
    FIRFilter([2500.0, -5000.0, 2500.0], fs=50.0, order=2, delay=0.0, lead=1),
    CausalJacobi(order=0, kappa=1, mu=3, q=2, N=40).fir(fs=200.0, rule="trapezoidal"),
], ids=["one-tap", "two-tap", "three-tap-central", "smoother"])
def test_odd_shapes_compile_and_agree(filt: FIRFilter, tmp_path: Path) -> None:
    """Tiny windows, zero delay, order 0 and 2: every dtype compiles (one library) and
    matches ``apply`` (double), the rounding bound (float) or the model (q15, q31)."""
    names = {dt: f"s_{dt}" for dt in ("double", "float", "q15", "q31")}
    sources = []
    exports = {}
    for dt, name in names.items():
        exports[dt] = export_filter(filt, "c", dtype=dt, name=name)
        exports[dt].write(tmp_path)
        ctype = {"double": "double", "float": "float", "q15": "int16_t", "q31": "int32_t"}[dt]
        (tmp_path / f"{name}_drv.c").write_text(
            driver(name, ctype).replace("void run(", f"void run_{dt}(").replace(
                "void run_steps_after_reset(", f"void reset_{dt}("))
        sources += [f"{name}.c", f"{name}_drv.c"]
    lib = build(tmp_path, sources)
    x = _signal(n=120, seed=9)
    exact = np.convolve(x, filt.taps)[: x.size]
    y = call(lib, "run_double", x, "double")
    np.testing.assert_allclose(y, exact, rtol=0, atol=1e-12 * np.max(np.abs(exact)))
    q32 = exports["float"].quantized
    assert q32 is not None
    assert np.all(np.abs(call(lib, "run_float", x, "float") - exact)
                  <= q32.float32_error_bound(x))
    for dt in ("q15", "q31"):
        q = exports[dt].quantized
        assert q is not None
        xi = q.quantize_input(x / 1.5)
        np.testing.assert_array_equal(call(lib, f"run_{dt}", xi, dt).astype(np.int64),
                                      q.simulate(xi))


def test_generated_c_documents_the_design(causal: FIRFilter) -> None:
    out = export_filter(causal, "c", dtype="q31", name="vel")
    text = out.files["vel.c"]
    for word in ("fs       : 1000 Hz", "taps     : 31", "delay", "cutoff", "exact",
                 "round_half_away", "OUTPUT_LSB"):
        assert word in text
    header = out.files["vel.h"]
    for fn in ("void vel_init(vel_state *s);", "void vel_reset(vel_state *s, int32_t x0);",
               "int32_t vel_step(vel_state *s, int32_t x);",
               "void vel_process_block(vel_state *s, const int32_t *x, int32_t *y, size_t n);"):
        assert fn in header


# --- CMSIS-DSP layout, against a reference of the arm_fir_* semantics ------------------------
_ARM_MATH_H = r"""
/* Test double of CMSIS-DSP's FIR API (types and semantics from its documentation). */
#ifndef ARM_MATH_H
#define ARM_MATH_H
#include <stdint.h>
typedef float float32_t;
typedef double float64_t;
typedef int16_t q15_t;
typedef int32_t q31_t;
typedef int64_t q63_t;
typedef enum { ARM_MATH_SUCCESS = 0, ARM_MATH_ARGUMENT_ERROR = -1 } arm_status;
#define JD_FIR(T, S) \
    typedef struct { uint16_t numTaps; T *pState; const T *pCoeffs; } arm_fir_instance_##S;
JD_FIR(float64_t, f64)
JD_FIR(float32_t, f32)
JD_FIR(q15_t, q15)
JD_FIR(q31_t, q31)
void arm_fir_init_f64(arm_fir_instance_f64 *S, uint16_t numTaps, const float64_t *pCoeffs,
                      float64_t *pState, uint32_t blockSize);
void arm_fir_init_f32(arm_fir_instance_f32 *S, uint16_t numTaps, const float32_t *pCoeffs,
                      float32_t *pState, uint32_t blockSize);
arm_status arm_fir_init_q15(arm_fir_instance_q15 *S, uint16_t numTaps, const q15_t *pCoeffs,
                            q15_t *pState, uint32_t blockSize);
void arm_fir_init_q31(arm_fir_instance_q31 *S, uint16_t numTaps, const q31_t *pCoeffs,
                      q31_t *pState, uint32_t blockSize);
void arm_fir_f64(const arm_fir_instance_f64 *S, const float64_t *pSrc, float64_t *pDst,
                 uint32_t blockSize);
void arm_fir_f32(const arm_fir_instance_f32 *S, const float32_t *pSrc, float32_t *pDst,
                 uint32_t blockSize);
void arm_fir_q15(const arm_fir_instance_q15 *S, const q15_t *pSrc, q15_t *pDst,
                 uint32_t blockSize);
void arm_fir_q31(const arm_fir_instance_q31 *S, const q31_t *pSrc, q31_t *pDst,
                 uint32_t blockSize);
#endif
"""

# State: the numTaps - 1 previous samples, oldest first, then the new block; output n is
# sum_k pCoeffs[k] * state[n + k] (coefficients time-reversed); the tail is kept.
_ARM_FIR_C = r"""
#include <string.h>
#include "arm_math.h"
#define JD_INIT(T, S) \
    S->numTaps = numTaps; S->pCoeffs = pCoeffs; S->pState = pState; \
    memset(pState, 0, (numTaps + blockSize - 1u) * sizeof(T));
void arm_fir_init_f64(arm_fir_instance_f64 *S, uint16_t numTaps, const float64_t *pCoeffs,
                      float64_t *pState, uint32_t blockSize) { JD_INIT(float64_t, S) }
void arm_fir_init_f32(arm_fir_instance_f32 *S, uint16_t numTaps, const float32_t *pCoeffs,
                      float32_t *pState, uint32_t blockSize) { JD_INIT(float32_t, S) }
void arm_fir_init_q31(arm_fir_instance_q31 *S, uint16_t numTaps, const q31_t *pCoeffs,
                      q31_t *pState, uint32_t blockSize) { JD_INIT(q31_t, S) }
arm_status arm_fir_init_q15(arm_fir_instance_q15 *S, uint16_t numTaps, const q15_t *pCoeffs,
                            q15_t *pState, uint32_t blockSize)
{
    if ((numTaps & 1u) || numTaps < 4u) {
        return ARM_MATH_ARGUMENT_ERROR;
    }
    JD_INIT(q15_t, S)
    return ARM_MATH_SUCCESS;
}
#define JD_RUN(ACC_T, FINISH) \
    uint32_t n, k, N = S->numTaps; \
    for (n = 0; n < blockSize; ++n) { S->pState[N - 1u + n] = pSrc[n]; } \
    for (n = 0; n < blockSize; ++n) { \
        ACC_T acc = 0; \
        for (k = 0; k < N; ++k) { acc += (ACC_T)S->pCoeffs[k] * (ACC_T)S->pState[n + k]; } \
        FINISH; \
    } \
    memmove(S->pState, S->pState + blockSize, (N - 1u) * sizeof(*S->pState));
static q63_t jd_sat(q63_t v, q63_t lo, q63_t hi) { return v < lo ? lo : (v > hi ? hi : v); }
void arm_fir_f64(const arm_fir_instance_f64 *S, const float64_t *pSrc, float64_t *pDst,
                 uint32_t blockSize) { JD_RUN(float64_t, pDst[n] = acc) }
void arm_fir_f32(const arm_fir_instance_f32 *S, const float32_t *pSrc, float32_t *pDst,
                 uint32_t blockSize) { JD_RUN(float32_t, pDst[n] = acc) }
void arm_fir_q15(const arm_fir_instance_q15 *S, const q15_t *pSrc, q15_t *pDst,
                 uint32_t blockSize)
{ JD_RUN(q63_t, pDst[n] = (q15_t)jd_sat(acc >> 15, INT16_MIN, INT16_MAX)) }
void arm_fir_q31(const arm_fir_instance_q31 *S, const q31_t *pSrc, q31_t *pDst,
                 uint32_t blockSize)
{ JD_RUN(q63_t, pDst[n] = (q31_t)jd_sat(acc >> 31, INT32_MIN, INT32_MAX)) }
"""


def _cmsis_driver(name: str, ctype: str, suffix: str, status: bool) -> str:
    init = (f"if ({name}_init(&S) != ARM_MATH_SUCCESS) {{ return 1; }}" if status
            else f"{name}_init(&S);")
    return f"""#include <stddef.h>
#include "{name}_cmsis.h"
int run(const {ctype} *x, {ctype} *y, size_t n)
{{
    arm_fir_instance_{suffix} S;
    size_t i = 0;
    {init}
    for (; i + {name.upper()}_BLOCK_SIZE <= n; i += {name.upper()}_BLOCK_SIZE) {{
        arm_fir_{suffix}(&S, x + i, y + i, {name.upper()}_BLOCK_SIZE);
    }}
    if (i < n) {{
        arm_fir_{suffix}(&S, x + i, y + i, (uint32_t)(n - i));
    }}
    return 0;
}}
"""


@pytest.mark.parametrize("dtype", ["double", "float", "q15", "q31"])
def test_cmsis_layout_runs_on_reference_arm_fir(dtype: str, causal: FIRFilter,
                                                tmp_path: Path) -> None:
    compiler()
    name = f"c_{dtype}"
    out = export_filter(causal, "cmsis", dtype=dtype, name=name, block_size=16)
    out.write(tmp_path)
    (tmp_path / "arm_math.h").write_text(_ARM_MATH_H)
    (tmp_path / "arm_fir_ref.c").write_text(_ARM_FIR_C)
    ctype, suffix = {"double": ("float64_t", "f64"), "float": ("float32_t", "f32"),
                     "q15": ("q15_t", "q15"), "q31": ("q31_t", "q31")}[dtype]
    (tmp_path / "driver.c").write_text(_cmsis_driver(name, ctype, suffix, dtype == "q15"))
    lib = build(tmp_path, [f"{name}_cmsis.c", "arm_fir_ref.c", "driver.c"])
    lib.run.restype = ctypes.c_int
    q = out.quantized
    x_float = _signal(n=203, seed=5) / 1.6  # 203: a partial last block
    x = x_float if q is None or q.dtype == "float32" else q.quantize_input(x_float)
    from c_build import CTYPES

    cty, npt = CTYPES[dtype]
    xs = np.ascontiguousarray(x, dtype=npt)
    ys = np.zeros_like(xs)
    status = lib.run(xs.ctypes.data_as(ctypes.POINTER(cty)),
                     ys.ctypes.data_as(ctypes.POINTER(cty)), ctypes.c_size_t(xs.size))
    assert status == 0
    if dtype == "double":
        ref = np.convolve(x, causal.taps)[: x.size] / FS
        np.testing.assert_allclose(ys, ref, rtol=0, atol=1e-13 * np.max(np.abs(ref)))
    elif dtype == "float":
        assert q is not None
        bound = q.float32_error_bound(x) / FS
        exact = np.convolve(x, causal.taps)[: x.size] / FS
        assert np.all(np.abs(ys - exact) <= bound)
    else:
        assert q is not None
        f = q.fraction_bits
        assert q.output_shift == f  # arm_fir_q15/q31 shift the accumulator by f
        np.testing.assert_array_equal(ys.astype(np.int64), q.simulate(xs, rounding="floor"))
        assert np.any(ys != 0)
    # coefficients are time-reversed (and Q15 padded at the oldest end)
    body = out.files[f"{name}_cmsis.c"].split("_coeffs[")[1].split("};")[0]
    numbers = [float(v.rstrip("f")) for v in re.findall(r"-?[0-9][0-9.e+-]*f?", body.split(
        "= {")[1])]
    stored = (causal.taps / FS) if q is None else q.coefficients
    expect = list(np.asarray(stored, dtype=float)[::-1])
    if dtype == "q15":
        assert len(numbers) % 2 == 0 and len(numbers) >= 4
        expect = [0.0] * (len(numbers) - len(expect)) + expect
    np.testing.assert_allclose(numbers, expect, rtol=1e-6 if dtype == "float" else 1e-15)


def test_cmsis_q15_pads_to_even_numtaps() -> None:
    f = FIRFilter([0.5, -0.25, 0.125], fs=10.0, order=0, delay=0.0)
    text = export_filter(f, "cmsis", dtype="q15").files["jd_filter_cmsis.h"]
    assert "#define JD_FILTER_NUM_TAPS 4" in text
    assert "padded with 1 zero tap" in text


# --- json spec round trip, npz, csv -------------------------------------------------------
@pytest.mark.parametrize("make", [
    lambda: CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=FS, rule="exact"),
    lambda: CausalJacobi(order=2, kappa=1.5, mu=0.5, q=1, N=40, xi=0.25).fir(
        fs=FS, rule="trapezoidal"),
    lambda: CentralJacobi(order=1, kappa=2, mu=2, q=2, T=0.2).fir(fs=100.0, rule="simpson"),
    lambda: design(order=1, cutoff=8.0, fs=100.0, kind="central", q=2, rule="exact").filter,
])
def test_json_spec_round_trips(make: object, tmp_path: Path) -> None:
    filt = make()  # type: ignore[operator]
    out = export_filter(filt, "json", name="spec", out_dir=tmp_path)
    settings, specs = load_spec_file(str(tmp_path / "spec.json"))
    assert settings == {"fs": filt.fs, "order": filt.order}
    again = specs[0].build(settings["fs"], settings["order"])
    assert isinstance(again, FIRFilter)
    np.testing.assert_allclose(again.taps, filt.taps, rtol=0,
                               atol=1e-12 * np.max(np.abs(filt.taps)))
    assert (again.delay, again.lead) == (filt.delay, filt.lead)
    assert json.loads(out.files["spec.json"])["filters"][0] == {
        k: v for k, v in spec_entry(filt).items() if k != "order"}


def test_json_spec_is_read_by_compare(tmp_path: Path) -> None:
    from jacobidiff.cli import main

    f = CentralJacobi(order=1, kappa=2, mu=2, q=2, T=0.2).fir(fs=100.0, rule="exact")
    f.export("json", name="spec", out_dir=tmp_path)
    assert main(["compare", "--spec", str(tmp_path / "spec.json"), "--json"]) == 0


def test_json_needs_a_jacobi_design() -> None:
    sg = SavitzkyGolay(1, 21, 3).realize(100.0)
    with pytest.raises(ValueError, match="records a Jacobi design"):
        export_filter(sg, "json")
    raw = FIRFilter([1.0, -1.0], fs=10.0, order=1, delay=0.05)
    with pytest.raises(ValueError, match="npz"):
        export_filter(raw, "json")


def test_npz_and_csv_hold_taps_and_metadata(causal: FIRFilter, tmp_path: Path) -> None:
    import io

    npz = export_filter(causal, "npz", dtype="q31", name="v").files["v.npz"]
    assert isinstance(npz, bytes)
    data = np.load(io.BytesIO(npz))
    q = causal.quantize("q31")
    np.testing.assert_array_equal(data["coefficients"], q.coefficients)
    np.testing.assert_array_equal(data["taps"], q.filter.taps)
    assert float(data["fs"]) == FS and int(data["order"]) == 1
    assert float(data["output_lsb"]) == q.output_lsb
    text = export_filter(causal, "csv", name="v").files["v.csv"]
    assert isinstance(text, str)
    rows = [line for line in text.splitlines() if not line.startswith("#")]
    assert rows[0] == "k,h,coefficient"
    table = np.array([[float(c) for c in r.split(",")] for r in rows[1:]])
    np.testing.assert_array_equal(table[:, 1], causal.taps)
    np.testing.assert_array_equal(table[:, 0], np.arange(causal.ntaps))


# --- writing ------------------------------------------------------------------------------------
def test_write_new_and_existing_directory(causal: FIRFilter, tmp_path: Path) -> None:
    out = causal.export("c", name="v")
    paths = out.write(tmp_path / "gen")
    assert sorted(p.name for p in paths) == ["v.c", "v.h"]
    assert (tmp_path / "gen" / "v.h").read_text() == out.files["v.h"]
    (tmp_path / "gen" / "keep.txt").write_text("mine")
    causal.export("json", name="v").write(tmp_path / "gen")
    assert sorted(p.name for p in (tmp_path / "gen").iterdir()) == ["keep.txt", "v.c", "v.h",
                                                                   "v.json"]


def test_write_errors_are_clear_and_leave_nothing(causal: FIRFilter, tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    out = causal.export("c", name="v")
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    with pytest.raises(NotADirectoryError, match="not a directory"):
        out.write(blocker)
    with pytest.raises(FileNotFoundError, match="parent"):
        out.write(tmp_path / "missing" / "gen")
    # a failure while writing the second file leaves neither the target nor a temp dir
    import builtins

    real_open = builtins.open
    calls = {"n": 0}

    def failing_open(*args: object, **kwargs: object) -> object:
        calls["n"] += 1
        if calls["n"] == 2:
            raise OSError(28, "No space left on device")
        return real_open(*args, **kwargs)  # type: ignore[call-overload]

    monkeypatch.setattr(builtins, "open", failing_open)
    with pytest.raises(OSError, match="No space left on device"):
        out.write(tmp_path / "gen")
    monkeypatch.undo()
    assert calls["n"] == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"format": "verilog"}, "format"),
    ({"format": "c", "dtype": "int8"}, "dtype"),
    ({"format": "c", "name": "3d"}, "C identifier"),
    ({"format": "cmsis", "block_size": 0}, "block_size"),
    ({"format": "c", "dtype": "q15", "input_range": 2.0}, "input_range"),
    ({"format": "json", "dtype": "q15"}, "dtype"),
    ({"format": "c", "method": "moment"}, "method"),
])
def test_bad_arguments(kwargs: dict[str, object], match: str, causal: FIRFilter) -> None:
    with pytest.raises(ValueError, match=match):
        export_filter(causal, **kwargs)  # type: ignore[arg-type]


def test_not_a_fir_filter() -> None:
    with pytest.raises(TypeError, match="FIRFilter"):
        export_filter("taps", "c")  # type: ignore[arg-type]


# --- the command line ---------------------------------------------------------------------------
def _cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    from jacobidiff.cli import main

    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_help_examples_run(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                               monkeypatch: pytest.MonkeyPatch) -> None:
    """Every ``jacobidiff export`` line of ``export --help`` runs as printed."""
    import shlex

    code, help_text, _ = _cli(["export", "--help"], capsys)
    assert code == 0
    examples = help_text.split("examples:")[1].split("formats:")[0].replace("\\\n", " ")
    lines = [ln.split("#")[0].strip() for ln in examples.splitlines() if ln.strip()]
    assert sum(ln.startswith("jacobidiff export") for ln in lines) == 4
    monkeypatch.chdir(tmp_path)
    for line in lines:
        code, _, err = _cli(shlex.split(line)[1:], capsys)
        assert code == 0, (line, err)
    assert sorted(p.name for p in (tmp_path / "gen").iterdir()) == [
        "jd_filter.c", "jd_filter.h", "jd_filter_cmsis.c", "jd_filter_cmsis.h", "velocity.c",
        "velocity.h"]
    assert (tmp_path / "specs" / "jd_filter.json").exists()


def test_cli_json_spec_round_trip(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = "savgol:window_length=21,polyorder=3,label=SG"
    code, _, err = _cli(["export", "--filter", spec, "--fs", "100", "--format", "json",
                         "--out", str(tmp_path), "--name", "sg"], capsys)
    assert code == 0, err
    settings, specs = load_spec_file(str(tmp_path / "sg.json"))
    from jacobidiff.specs import parse_filter_spec

    want = parse_filter_spec(spec).build(100.0, 1)
    got = specs[0].build(settings["fs"], settings["order"])
    np.testing.assert_array_equal(got.taps, want.taps)  # type: ignore[attr-defined]
    assert specs[0].label == "SG"


@pytest.mark.parametrize(("args", "match"), [
    (["--format", "vhdl"], "invalid choice"),
    (["--format", "c", "--dtype", "int8"], "invalid choice"),
    (["--format", "c", "--filter", "central:foo=1"], "unknown parameter"),
    (["--format", "c", "--filter", "butterworth:cutoff=5"], "FIR"),
    (["--format", "c", "--name", "1x"], "C identifier"),
    (["--format", "c", "--input-range", "0"], "input_range"),
    (["--format", "json", "--dtype", "q15"], "dtype"),
    (["--format", "c", "--fs", "-5"], "fs"),
])
def test_cli_bad_input_exits_2_with_one_line(args: list[str], match: str, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    base = {"--filter": "central:kappa=2,q=2,T=0.2", "--fs": "100", "--out": str(tmp_path / "o")}
    given = dict(zip(args[::2], args[1::2], strict=True))
    argv = ["export"] + [v for k, val in {**base, **given}.items() for v in (k, val)]
    code, _, err = _cli(argv, capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and match in err
    assert not (tmp_path / "o").exists()


def test_cli_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    for target, match in ((blocker, "not a directory"), (tmp_path / "no" / "gen", "parent")):
        code, _, err = _cli(["export", "--filter", "central:T=0.2", "--fs", "100", "--format",
                             "c", "--out", str(target)], capsys)
        assert code == 2 and match in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
