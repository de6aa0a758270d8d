"""The jacobidiff command line: design, compare, apply, demo; malformed inputs, bad options.

Outputs are checked against the library (``jacobidiff.design``, the comparators) and
against independent computations (taps sums, scipy impulse responses, exact polynomial
derivatives); a few runs go through a real subprocess, the rest through ``main([...])``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from jacobidiff import ButterworthDifference, CentralJacobi, FIRFilter, SavitzkyGolay, design
from jacobidiff.cli import main
from jacobidiff.metrics import filter_metrics, noise_l2_parseval, stopband_max_db
from jacobidiff.specs import SpecError as CLIError
from jacobidiff.specs import parse_filter_spec

REPO = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _run(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "jacobidiff", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)


def _in(capsys: pytest.CaptureFixture[str], *args: str) -> subprocess.CompletedProcess[str]:
    """``main(args)`` in this process, returned like a finished subprocess."""
    code = main(list(args))
    cap = capsys.readouterr()
    return subprocess.CompletedProcess(list(args), code, cap.out, cap.err)


def _fails_cleanly(proc: subprocess.CompletedProcess[str], match: str) -> None:
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("jacobidiff"), lines[0]
    assert ": error: " in lines[0]
    assert "Traceback" not in proc.stderr
    assert match in lines[0], lines[0]


def _png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert path.stat().st_size > 10_000


@pytest.fixture(scope="module")
def signal_csv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """t, x = t^2 - t, y = sin(2 pi t) at 100 Hz starting at t0 = 1.5 s."""
    path = tmp_path_factory.mktemp("cli") / "signal.csv"
    t = 1.5 + np.arange(300) / 100.0
    lines = ["t,x,y"] + [f"{a:.17g},{a * a - a:.17g},{math.sin(2 * math.pi * a):.17g}"
                         for a in t]
    path.write_text("\n".join(lines) + "\n")
    return path


# --------------------------------------------------------------------------------------
# design
# --------------------------------------------------------------------------------------
def test_design_json_subprocess_matches_library() -> None:
    proc = _run("design", "--order", "2", "--cutoff", "5", "--fs", "1000", "--kind", "causal",
                "--kappa", "1", "--mu", "3", "--q", "1", "--json")
    assert proc.returncode == 0, proc.stderr
    rep = json.loads(proc.stdout)
    d = design(order=2, cutoff=5.0, fs=1000.0, kind="causal", kappa=1.0, mu=3.0, q=1)
    taps = np.asarray(d.filter.taps)
    assert rep["N"] == d.N and rep["ntaps"] == taps.size == d.N + 1
    assert rep["T_s"] == pytest.approx(d.N / 1000.0)
    assert rep["cutoff_hz"] == pytest.approx(d.cutoff, rel=1e-12)
    assert rep["delay_s"] == pytest.approx(d.design._xi_value * d.N / 1000.0, rel=1e-12)
    assert rep["kappa"] == 1.0 and rep["mu"] == 3.0 and rep["kind"] == "causal"
    # noise gains from the taps themselves, not from the library's bounds
    assert rep["noise_l1"] == pytest.approx(np.sum(np.abs(taps)), rel=1e-12)
    assert rep["noise_l2"] == pytest.approx(np.sqrt(np.sum(taps**2)), rel=1e-12)
    # exactness: the taps differentiate t^k exactly at t - delay for k <= degree
    deg = rep["exactness_degree"]
    assert deg == d.filter.exactness_degree == 2 + 1 + 1
    u = (-np.arange(taps.size) / 1000.0) + rep["delay_s"]  # tap times rel. to the estimate
    for k in range(deg + 2):
        moment = np.sum(taps * u**k)  # estimate for x(t) = (t - t_e)^k
        scale = np.sum(np.abs(taps) * np.abs(u) ** k)
        if k <= deg:
            assert moment == pytest.approx(2.0 if k == 2 else 0.0, abs=1e-9 * scale)
        else:
            assert abs(moment) > 1e-6 * scale  # and not beyond the reported degree
    lo, hi = rep["neighbour_cutoffs_hz"]
    assert lo < rep["cutoff_hz"] < hi  # longer window, lower cutoff


def test_design_table_and_plot(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "sub" / "bode.png"
    proc = _in(capsys, "design", "--order", "1", "--cutoff", "8", "--fs", "100", "--kind",
               "central", "--kappa", "2", "--q", "2", "--plot", str(out))
    assert proc.returncode == 0, proc.stderr
    _png(out)
    d = design(order=1, cutoff=8.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2)
    text = proc.stdout
    assert f"N = {d.N} intervals, {d.filter.ntaps} taps" in text
    assert f"{d.cutoff:.6g} Hz (target 8 Hz" in text
    assert f"{d.noise_l1:.6g}" in text and f"{d.noise_l2:.6g}" in text
    assert "zero-phase Butterworth" in text and str(out) in text
    proc = _in(capsys, "design", "--order", "1", "--cutoff", "8", "--fs", "100", "--kind",
               "central", "--kappa", "2", "--q", "2", "--plot", str(out), "--json")
    rep = json.loads(proc.stdout)
    # the Butterworth comparison is tuned to the achieved cutoff of the design
    assert rep["comparison"]["cutoff_hz"] == pytest.approx(d.cutoff, rel=1e-6)
    assert rep["comparison"]["delay_s"] == 0.0


def test_design_minimize_matches_library(capsys: pytest.CaptureFixture[str]) -> None:
    proc = _in(capsys, "design", "--order", "1", "--cutoff", "10", "--fs", "200",
               "--minimize", "noise_l2", "--kappas", "0", "2", "--qs", "0", "1", "--json")
    assert proc.returncode == 0, proc.stderr
    rep = json.loads(proc.stdout)
    d = design(1, 10.0, 200.0, minimize="noise_l2", kappas=[0.0, 2.0], qs=[0, 1])
    assert (rep["kappa"], rep["q"], rep["N"]) == (d.design.kappa, d.design.q, d.N)
    assert rep["noise_l2"] == pytest.approx(d.noise_l2)


# --------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------
SPECS = ["central:kappa=2,mu=2,q=2,T=0.2", "butterworth:filter_order=6,cutoff=8",
         "savgol:window_length=21,polyorder=3"]


def _library_filters() -> list:
    return [CentralJacobi(1, 2.0, 2.0, 2, T=0.2).fir(100.0, "exact"),
            ButterworthDifference(1, 6, 8.0).realize(100.0),
            SavitzkyGolay(1, 21, 3).realize(100.0)]


def test_compare_subprocess_json_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "cmp.png"
    args = ["compare", "--fs", "100", "--order", "1"]
    for s in SPECS:
        args += ["--filter", s]
    proc = _run(*args, "--plot", str(out), "--json")
    assert proc.returncode == 0, proc.stderr
    _png(out)
    rows = json.loads(proc.stdout)["filters"]
    assert len(rows) == 3
    for row, f in zip(rows, _library_filters(), strict=True):
        assert row["name"] == f.name
        assert row["cutoff_hz"] == pytest.approx(f.cutoff(), rel=1e-10)
        assert row["delay_s"] == f.delay == 0.0
    jac, bw, sg = rows
    taps = np.asarray(_library_filters()[2].taps)
    assert sg["ntaps"] == 21 and sg["noise_l1"] == pytest.approx(np.sum(np.abs(taps)))
    assert sg["noise_l2"] == pytest.approx(np.sqrt(np.sum(taps**2)))
    assert bw["ntaps"] is None and bw["noise_l1"] > bw["noise_l2"] > 0
    assert bw["noise_l2_method"] == "parseval" and bw["first_lobe_db"] is None
    assert jac["exactness_degree"] == 4 and jac["first_lobe_db"] < -20


def test_compare_table(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["compare", "--fs", "100"]
    for s in [*SPECS, "fir:numtaps=21,cutoff=8,central=true,label=my low-pass"]:
        args += ["--filter", s]
    proc = _in(capsys, *args)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].split()[:3] == ["#", "cutoff", "Hz"]
    f = _library_filters()
    assert f"{f[0].cutoff():.5g}" in lines[1] and f"{f[2].cutoff():.5g}" in lines[3]
    assert "4: my low-pass" in lines and "2: " + f[1].name in lines
    assert any("Parseval" in line for line in lines)


def test_compare_spec_files_equal_command_line(capsys: pytest.CaptureFixture[str],
                                               tmp_path: Path) -> None:
    toml = tmp_path / "f.toml"
    toml.write_text('fs = 100.0\norder = 1\n[[filters]]\nkind = "central"\nkappa = 2\nmu = 2\n'
                    'q = 2\nT = 0.2\n[[filters]]\nkind = "butterworth"\nfilter_order = 6\n'
                    'cutoff = 8\n[[filters]]\nkind = "savgol"\nwindow_length = 21\n'
                    'polyorder = 3\n')
    js = tmp_path / "f.json"
    js.write_text(json.dumps({"fs": 100, "filters": [
        {"kind": "central", "kappa": 2, "mu": 2, "q": 2, "T": 0.2},
        {"kind": "butterworth", "filter_order": 6, "cutoff": 8},
        {"kind": "savgol", "window_length": 21, "polyorder": 3}]}))
    args = ["compare", "--fs", "100", "--json"]
    for s in SPECS:
        args += ["--filter", s]
    ref = json.loads(_in(capsys, *args).stdout)
    for path in (toml, js):
        got = json.loads(_in(capsys, "compare", "--spec", str(path), "--json").stdout)
        assert got == ref


def test_parseval_noise_gain_is_independent_of_taps() -> None:
    fir = SavitzkyGolay(2, 15, 4).realize(50.0)
    assert noise_l2_parseval(fir) == pytest.approx(np.sqrt(np.sum(np.square(fir.taps))),
                                                   rel=1e-9)
    # causal Butterworth: long impulse response from scipy as the oracle
    bw = ButterworthDifference(1, 4, 5.0, zero_phase=False).realize(100.0)
    impulse = np.zeros(20000)
    impulse[0] = 1.0
    h = signal.sosfilt(bw.sos, impulse)
    h = signal.lfilter(np.array([1.0, 0.0, -1.0]) * 50.0, [1.0], h)
    assert noise_l2_parseval(bw) == pytest.approx(np.sqrt(np.sum(h**2)), rel=1e-6)


def test_impulse_noise_l1_against_scipy_and_taps() -> None:
    from jacobidiff.metrics import noise_l1_impulse

    fir = SavitzkyGolay(2, 15, 4).realize(50.0)
    assert noise_l1_impulse(fir) == pytest.approx(np.sum(np.abs(fir.taps)), rel=1e-12)
    # causal Butterworth + difference: scipy's sosfilt / lfilter impulse response
    bw = ButterworthDifference(1, 4, 5.0, zero_phase=False).realize(100.0)
    impulse = np.zeros(20000)
    impulse[0] = 1.0
    h = signal.lfilter(np.array([1.0, 0.0, -1.0]) * 50.0, [1.0],
                       signal.sosfilt(bw.sos, impulse))
    assert noise_l1_impulse(bw) == pytest.approx(np.sum(np.abs(h)), rel=1e-6)
    # zero phase: the forward-backward impulse response is the autocorrelation of the
    # one-pass response; its l2 must equal the Parseval value
    zp = ButterworthDifference(1, 4, 5.0).realize(100.0)
    x = np.zeros(8192)
    x[4096] = 1.0
    hz = np.nan_to_num(np.asarray(zp.apply(x)))         # NaN: the two end samples
    assert noise_l1_impulse(zp) == pytest.approx(np.sum(np.abs(hz)), rel=1e-9)
    assert np.sqrt(np.sum(hz**2)) == pytest.approx(noise_l2_parseval(zp), rel=1e-6)


def test_stopband_level_against_direct_dft() -> None:
    f = CentralJacobi(1, 1.0, 1.0, 1, N=16).fir(100.0, "exact")
    fc = f.cutoff()
    grid = np.linspace(2 * fc, 50.0, 20001)
    k = np.arange(f.ntaps)
    h = np.asarray(f.taps) @ np.exp(-2j * np.pi * np.outer(k, grid) / 100.0)
    ref = abs(np.sum(np.asarray(f.taps) * (f.lead - k) / 100.0))  # first moment = A(0+)
    level = 20 * np.log10(np.max(np.abs(h) / (2 * np.pi * grid) / ref))
    assert stopband_max_db(f, fc) == pytest.approx(level, abs=1e-3)
    m = filter_metrics(f)
    assert m.stopband_max_db is not None and m.first_lobe_db is not None
    assert m.stopband_max_db >= m.first_lobe_db - 1e-6
    assert m.as_dict()["noise_l2"] == m.noise_l2


def test_docstring_examples() -> None:
    import doctest

    import jacobidiff.metrics
    import jacobidiff.specs

    results = [doctest.testmod(m, optionflags=doctest.ELLIPSIS)
               for m in (jacobidiff.specs, jacobidiff.metrics)]
    assert sum(r.failed for r in results) == 0
    assert sum(r.attempted for r in results) >= 4


# --------------------------------------------------------------------------------------
# apply
# --------------------------------------------------------------------------------------
def test_apply_subprocess_csv_to_stdout(signal_csv: Path) -> None:
    proc = _run("apply", str(signal_csv), "--filter", "central:kappa=2,mu=2,q=2,T=0.2",
                "--edges", "trim")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert lines[0] == "t,d1_x,d1_y"
    out = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    t = 1.5 + np.arange(10, 290) / 100.0  # complete windows: 10 samples each side
    np.testing.assert_allclose(out[:, 0], t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out[:, 1], 2 * t - 1, rtol=0, atol=1e-7)  # exact: degree 4
    np.testing.assert_allclose(out[:, 2], 2 * np.pi * np.cos(2 * np.pi * t), rtol=0,
                               atol=2e-2)


def test_apply_reads_csv_from_stdin(signal_csv: Path) -> None:
    """``-`` pipes CSV in; the result equals the same file given by name."""
    args = ["apply", "--filter", "central:kappa=2,mu=2,q=2,T=0.2", "--edges", "trim"]
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
    piped = subprocess.run([sys.executable, "-m", "jacobidiff", args[0], "-", *args[1:]],
                           input=signal_csv.read_text(), capture_output=True, text=True,
                           cwd=REPO, env=env, timeout=120)
    assert piped.returncode == 0, piped.stderr
    assert piped.stdout == _run(args[0], str(signal_csv), *args[1:]).stdout
    empty = subprocess.run([sys.executable, "-m", "jacobidiff", "apply", "-", "--cutoff", "8"],
                           input="", capture_output=True, text=True, cwd=REPO, env=env,
                           timeout=120)
    _fails_cleanly(empty, "<stdin> holds no data rows")


def test_apply_causal_time_stamps_and_edges(capsys: pytest.CaptureFixture[str],
                                            signal_csv: Path, tmp_path: Path) -> None:
    out = tmp_path / "d.csv"
    proc = _in(capsys, "apply", str(signal_csv), "--column", "x", "--order", "1",
               "--cutoff", "8", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and "-> " + str(out) in proc.stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data.dtype.names == ("t", "d1_x")
    d = design(1, 8.0, 100.0, samples=300)  # the window is chosen for the record
    t_in = 1.5 + np.arange(300) / 100.0
    np.testing.assert_allclose(data["t"], t_in - d.delay, atol=1e-12)
    assert np.all(np.isnan(data["d1_x"][:d.N]))
    ok = ~np.isnan(data["d1_x"])
    assert ok.sum() == 300 - d.N
    # x = t^2 - t: exact derivative at the instants the estimates refer to
    np.testing.assert_allclose(data["d1_x"][ok], 2 * data["t"][ok] - 1, atol=1e-8)
    proc = _in(capsys, "apply", str(signal_csv), "--column", "1", "--order", "1",
               "--cutoff", "8", "--edges", "shrink")
    rows = np.array([[float(v) for v in line.split(",")] for line in
                     proc.stdout.strip().splitlines()[1:]])
    assert rows.shape == (300, 2) and np.all(np.isfinite(rows))
    np.testing.assert_allclose(rows[:, 1], 2 * rows[:, 0] - 1, atol=1e-7)


def test_apply_npy_in_and_out_matches_filter(capsys: pytest.CaptureFixture[str],
                                             tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    x = rng.standard_normal((400, 2)).cumsum(axis=0)
    src = tmp_path / "x.npy"
    np.save(src, x)
    out = tmp_path / "y.npy"
    proc = _in(capsys, "apply", str(src), "--fs", "1000", "--order", "2", "--cutoff", "20",
               "--kind", "central", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    got = np.load(out)
    f = design(2, 20.0, 1000.0, kind="central", samples=400).filter_with_edges
    np.testing.assert_allclose(got[:, 0], np.arange(400) / 1000.0)
    np.testing.assert_array_equal(np.isnan(got[:, 1:]), np.isnan(f.apply(x, axis=0)))
    np.testing.assert_allclose(got[:, 1:], f.apply(x, axis=0), equal_nan=True)
    # a 1-D array is one signal
    np.save(src, x[:, 0])
    proc = _in(capsys, "apply", str(src), "--fs", "1000", "--filter",
               "butterworth:cutoff=30,filter_order=4,order=1", "--edges", "trim")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "t,d1_x0" and len(lines) == 1 + 400 - 2
    bw = ButterworthDifference(1, 4, 30.0).realize(1000.0).apply(x[:, 0], edges="trim")
    np.testing.assert_allclose([float(v.split(",")[1]) for v in lines[1:]], bw.y, rtol=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=3, max_size=30))
def test_apply_order_zero_identity_round_trip(values: list[float]) -> None:
    """An order-0 one-tap filter returns the CSV column itself (parse/format round trip)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        src, out = Path(tmp) / "in.csv", Path(tmp) / "out.csv"
        src.write_text("v\n" + "\n".join(repr(v) for v in values) + "\n")
        code = main(["apply", str(src), "--fs", "10", "--order", "0", "--filter",
                     "savgol:window_length=1,polyorder=0", "--out", str(out)])
        assert code == 0
        got = np.genfromtxt(out, delimiter=",", skip_header=1)
        np.testing.assert_array_equal(got[:, 1], np.asarray(values))
        np.testing.assert_allclose(got[:, 0], np.arange(len(values)) / 10.0)


# --------------------------------------------------------------------------------------
# automatic design: design without kappa/mu/q, apply without --cutoff, pareto
# --------------------------------------------------------------------------------------
def test_design_automatic_prints_why_and_runners_up(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["design", "--order", "1", "--cutoff", "20", "--fs", "1000", "--kind", "central",
            "--samples", "2000"]
    proc = _in(capsys, *args)
    assert proc.returncode == 0, proc.stderr
    d = design(1, 20.0, 1000.0, "central", samples=2000)
    text = proc.stdout
    assert d.filter.name in text and f"N = {d.N} intervals" in text
    assert f"chosen by   : mse = {d.objective_value:.6g}" in text
    assert "runners-up (5 shown, best first):" in text
    first = d.runners_up[0]
    assert f"{first.N:>6d}" in text.split("runners-up", 1)[1].splitlines()[2]
    rep = json.loads(_in(capsys, *args, "--json").stdout)
    assert (rep["kappa"], rep["mu"], rep["q"], rep["N"]) == (
        d.design.kappa, d.design.mu, d.design.q, d.N)
    choice = rep["choice"]
    assert choice["objective"] == "mse"
    assert choice["predicted_mse"] == pytest.approx(d.predicted_mse)
    assert len(choice["runners_up"]) == len(d.runners_up)
    assert choice["runners_up"][0]["N"] == first.N
    assert choice["edge_design"] == (None if d.edge_filter is None else d.edge_filter.name)


def test_design_constraints_and_relaxation(capsys: pytest.CaptureFixture[str]) -> None:
    proc = _in(capsys, "design", "--order", "1", "--cutoff", "25", "--fs", "1000",
               "--max-delay", "0.01", "--reject", "50", "--json")
    assert proc.returncode == 0, proc.stderr
    rep = json.loads(proc.stdout)
    d = design(1, 25.0, 1000.0, max_delay=0.01, reject=[50.0])
    assert rep["delay_s"] <= 0.01 + 1e-12 and rep["N"] == d.N
    assert rep["choice"]["reject_hz"] == [50.0]
    assert abs(d.filter.response(np.array([50.0]))[0]) < 1e-9
    # an infeasible request: relaxed with a warning on stderr, or refused with --strict
    relaxed = _in(capsys, "design", "--order", "1", "--cutoff", "20", "--fs", "1000",
                  "--kind", "central", "--samples", "10")
    assert relaxed.returncode == 0 and "jacobidiff: warning:" in relaxed.stderr
    assert "relaxed:" in relaxed.stdout
    _fails_cleanly(_in(capsys, "design", "--order", "1", "--cutoff", "20", "--fs", "1000",
                       "--kind", "central", "--samples", "10", "--strict"), "error")


def test_apply_without_cutoff_is_differentiate(capsys: pytest.CaptureFixture[str],
                                               tmp_path: Path) -> None:
    from jacobidiff import differentiate

    rng = np.random.default_rng(5)
    t = np.arange(1000) / 200.0
    x = np.column_stack([np.sin(2 * np.pi * 2 * t), np.cos(2 * np.pi * 3 * t)])
    x += 0.01 * rng.standard_normal(x.shape)
    src, out = tmp_path / "x.npy", tmp_path / "dx.npy"
    np.save(src, x)
    proc = _in(capsys, "apply", str(src), "--fs", "200", "--kind", "central", "--edges",
               "shrink", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    want = differentiate(x, 200.0, 1, axis=0)
    assert f"band estimated from the data: cutoff {want.cutoff:.6g} Hz" in proc.stderr
    got = np.load(out)
    np.testing.assert_allclose(got[:, 0], want.t)
    np.testing.assert_allclose(got[:, 1:], want.y, rtol=1e-12, atol=1e-12)
    _fails_cleanly(_in(capsys, "apply", str(src), "--fs", "200", "--q", "3"),
                   "--q needs --cutoff")


def test_pareto_table_json_and_plot(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    from jacobidiff import pareto

    args = ["pareto", "--order", "1", "--cutoff", "20", "--fs", "1000", "--kappas", "1", "2",
            "--qs", "1", "4", "8"]
    front = pareto(1, 20.0, 1000.0, kappas=(1.0, 2.0), qs=(1, 4, 8))
    proc = _in(capsys, *args)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert lines[0].startswith(f"{len(front.table)} non-dominated of {len(front.candidates)}")
    assert len(lines) == 2 + len(front.table)
    for line, p in zip(lines[2:], front.table, strict=True):
        assert line.split()[:4] == [f"{p.kappa:g}", f"{p.mu:g}", str(p.q), str(p.ntaps)]
    out = tmp_path / "front.png"
    rep = json.loads(_in(capsys, *args, "--json", "--plot", str(out)).stdout)
    _png(out)
    assert rep["plot"] == str(out) and rep["candidates"] == len(front.candidates)
    assert [r["N"] for r in rep["table"]] == [p.N for p in front.table]
    assert rep["table"][0]["noise_l2"] == pytest.approx(front.table[0].noise_l2)
    _fails_cleanly(_in(capsys, "pareto", "--order", "1", "--cutoff", "600", "--fs", "1000"),
                   "cutoff must be in")


# --------------------------------------------------------------------------------------
# demo and help
# --------------------------------------------------------------------------------------
def test_demo_in_process(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "demo.png"
    proc = _in(capsys, "demo", "--order", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    _png(out)
    assert f"wrote  : {out}" in proc.stdout


@pytest.mark.parametrize("command", ["design", "compare", "apply", "pareto", "demo"])
def test_help_has_examples(capsys: pytest.CaptureFixture[str], command: str) -> None:
    proc = _in(capsys, command, "--help")
    assert proc.returncode == 0
    assert "example" in proc.stdout and f"jacobidiff {command}" in proc.stdout
    top = _in(capsys, "--help")
    assert top.returncode == 0 and f"  jacobidiff {command}" in top.stdout


# --------------------------------------------------------------------------------------
# errors: one line on stderr, status 2
# --------------------------------------------------------------------------------------
def test_usage_errors_subprocess() -> None:
    _fails_cleanly(_run("design", "--fs", "100"), "--cutoff")
    _fails_cleanly(_run("compare", "--fs", "100", "--filter", "savgol:window_length=x,"
                        "polyorder=3"), "window_length must be a number")
    _fails_cleanly(_run("apply", "/nonexistent/file.csv", "--cutoff", "8"), "cannot read")
    _fails_cleanly(_run("frobnicate"), "invalid choice")


@pytest.mark.parametrize(("args", "match"), [
    ([], "the following arguments are required: command"),
    (["design", "--fs", "100", "--cutoff", "8", "--colour", "red"], "unrecognized arguments"),
    (["design", "--fs", "100", "--cutoff", "8", "--kind", "central", "--rule", "midpoint"],
     "midpoint"),
    (["design", "--fs", "abc", "--cutoff", "8"], "invalid float value"),
    (["design", "--fs", "100", "--cutoff", "80"], "cutoff must be in (0, 50)"),
    (["design", "--fs", "100", "--cutoff", "8", "--kind", "sideways"], "invalid choice"),
    (["design", "--fs", "100", "--cutoff", "8", "--xi", "half"], "--xi must be a number"),
    (["design", "--fs", "100", "--cutoff", "8", "--xi", "2"], "xi must be in [0, 1]"),
    (["design", "--fs", "100", "--cutoff", "8", "--kappa", "-3"], "kappa must be in"),
    (["design", "--fs", "100", "--cutoff", "8", "--plot", "x.unknownext"], "unknownext"),
    (["compare", "--fs", "100"], "at least one --filter"),
    (["compare", "--filter", "savgol:window_length=21,polyorder=3"], "sampling rate"),
    (["compare", "--fs", "100", "--filter", "chebyshev:cutoff=3"], "filter kind must be"),
    (["compare", "--fs", "100", "--filter", "savgol:window_length=21"], "needs polyorder"),
    (["compare", "--fs", "100", "--filter", "savgol:window_length"], "is not key=value"),
    (["compare", "--fs", "100", "--filter", "butterworth:cutoff=8,cutoff=9"], "given twice"),
    (["compare", "--fs", "100", "--filter", "central:q=2"], "exactly one of T"),
    (["compare", "--fs", "100", "--filter", "central:T=0.2,rule=midpoint"],
     "rule 'midpoint' is not available"),
    (["compare", "--fs", "100", "--filter", "causal:T=0.2,rule=bogus"], "rule must be one of"),
    (["compare", "--fs", "100", "--filter", "central:T=0.25"], "even number"),
    (["compare", "--fs", "100", "--filter", "butterworth:cutoff=8,zero_phase=maybe"],
     "zero_phase must be true or false"),
    (["compare", "--fs", "100", "--filter", "savgol:window_length=21,polyorder=2.5"],
     "polyorder must be an integer"),
    (["compare", "--fs", "100", "--filter", "butterworth:cutoff=60"], "cutoff must be in"),
    (["apply", "in.txt", "--cutoff", "8"], "must end in .csv or .npy"),
])
def test_bad_options(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                     monkeypatch: pytest.MonkeyPatch, args: list[str], match: str) -> None:
    monkeypatch.chdir(tmp_path)
    _fails_cleanly(_in(capsys, *args), match)


@pytest.mark.parametrize(("content", "match", "extra"), [
    ("", "no data rows", []),
    ("t,x\n", "header but no data rows", []),
    ("t,x\n0,1\n0.01,2,3\n", "data row 3 has 3 fields", []),
    ("t,x\n0,1\n0.01,oops\n", "'oops' is not a number", []),
    ("t,t\n0,1\n0.01,2\n", "duplicate column names", []),
    ("t,x\n0,1\n0.01,2\n0.03,3\n0.04,4\n", "not uniformly increasing", []),
    ("t,x\n0,1\n", "at least two samples", []),
    ("t,x\n0,1\n0.01,2\n0.02,3\n", "column 'z' not found", ["--column", "z"]),
    ("t,x\n0,1\n0.01,2\n0.02,3\n", "column index 7 out of range", ["--column", "7"]),
    ("t\n0\n0.01\n0.02\n", "no signal column", []),
    ("t,x\n0,1\n0.01,nan\n0.02,3\n", "must be finite", []),
    ("t,x\n0,1\n0.01,2\n0.02,3\n", "cannot be combined", ["--filter", "savgol:window_length="
                                                          "3,polyorder=1", "--kind", "central"]),
    ("t,x\n0,1\n0.01,2\n0.02,3\n", "--filter and --rule cannot be combined",
     ["--filter", "savgol:window_length=3,polyorder=1", "--rule", "simpson"]),
    ("t,x\n0,1\n0.01,2\n0.02,3\n", "--out y.txt must end in .csv or .npy", ["--out", "y.txt"]),
    ("t,x\n0,1\n0.01,2\n0.02,3\n", "give either --fs or --time", ["--fs", "10", "--time", "t"]),
])
def test_malformed_csv(capsys: pytest.CaptureFixture[str], tmp_path: Path, content: str,
                       match: str, extra: list[str]) -> None:
    src = tmp_path / "bad.csv"
    src.write_text(content)
    args = ["apply", str(src)]
    if "--filter" not in extra:
        args += ["--cutoff", "8", "--order", "1"]
    _fails_cleanly(_in(capsys, *args, *extra), match)


def test_malformed_npy(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.npy"
    bad.write_bytes(b"this is not an npy file at all")
    _fails_cleanly(_in(capsys, "apply", str(bad), "--fs", "100", "--cutoff", "8"),
                   "not a valid .npy file")
    np.save(bad, np.array(["a", "b"]))
    _fails_cleanly(_in(capsys, "apply", str(bad), "--fs", "100", "--cutoff", "8"),
                   "must hold real numbers")
    np.save(bad, np.array([{"a": 1}], dtype=object))
    _fails_cleanly(_in(capsys, "apply", str(bad), "--fs", "100", "--cutoff", "8"),
                   "not a valid .npy file")
    np.save(bad, np.zeros((3, 4, 5)))
    _fails_cleanly(_in(capsys, "apply", str(bad), "--fs", "100", "--cutoff", "8"),
                   "got shape (3, 4, 5)")
    np.save(bad, np.zeros(5))
    # without --cutoff the band comes from the data, which needs 8 samples; with it the
    # design fits the 5 samples (relaxing the cutoff, with a warning)
    _fails_cleanly(_in(capsys, "apply", str(bad), "--fs", "100", "--edges", "shrink"),
                   "needs at least 8 samples")
    short = _in(capsys, "apply", str(bad), "--fs", "100", "--cutoff", "8", "--edges", "shrink")
    assert short.returncode == 0 and "relaxed: cutoff" in short.stderr
    assert len(short.stdout.strip().splitlines()) == 6
    _fails_cleanly(_in(capsys, "apply", str(tmp_path / "missing.npy"), "--fs", "100",
                       "--cutoff", "8"), "no such file")


@pytest.mark.parametrize(("name", "content", "match"), [
    ("a.toml", "fs = 100\n[[filters]\nkind = 'savgol'\n", "malformed spec file"),
    ("a.json", '{"fs": 100, "filters": [', "malformed spec file"),
    ("a.json", '[1, 2]', "must hold a table"),
    ("a.json", '{"fs": 100}', "non-empty list 'filters'"),
    ("a.json", '{"fs": 100, "filters": [{"cutoff": 3}]}', "with a 'kind'"),
    ("a.json", '{"fs": 100, "colour": 1, "filters": [{"kind": "fir"}]}', "unknown key(s) colour"),
    ("a.toml", "fs = 100\n[[filters]]\nkind = 'fir'\nnumtaps = 'many'\ncutoff = 8\n",
     "numtaps must be a number"),
    ("a.toml", "fs = 'fast'\n[[filters]]\nkind = 'fir'\nnumtaps = 11\ncutoff = 8\n",
     "fs must be a number"),
    ("a.yaml", "fs: 100\n", "must end in .toml or .json"),
    ("a.toml", b"\xff\xfe\x00garbage", "malformed spec file"),
])
def test_malformed_spec_files(capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str,
                              content: str | bytes, match: str) -> None:
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    _fails_cleanly(_in(capsys, "compare", "--spec", str(path)), match)


def test_tuned_spec_equals_design_and_time_column_by_name(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    proc = _in(capsys, "compare", "--fs", "200", "--order", "2", "--json", "--filter",
               "causal:cutoff=12,kappa=1,mu=3,q=0")
    row = json.loads(proc.stdout)["filters"][0]
    d = design(2, 12.0, 200.0, kind="causal", kappa=1.0, mu=3.0, q=0)
    assert row["name"] == d.filter.name and row["ntaps"] == d.N + 1
    assert row["cutoff_hz"] == pytest.approx(d.cutoff, rel=1e-12)
    # time column last, named; a signal column chosen by index
    src = tmp_path / "s.csv"
    t = 0.25 + np.arange(100) / 200.0
    src.write_text("a,time\n" + "".join(f"{3 * v * v!r},{v!r}\n" for v in t.tolist()))
    proc = _in(capsys, "apply", str(src), "--time", "time", "--column", "0", "--filter",
               "causal:cutoff=12,kappa=1,mu=3,q=0", "--order", "2", "--edges", "trim")
    assert proc.returncode == 0, proc.stderr
    rows = np.array([[float(v) for v in line.split(",")]
                     for line in proc.stdout.splitlines()[1:]])
    assert proc.stdout.splitlines()[0] == "t,d2_a"
    np.testing.assert_allclose(rows[:, 0], t[d.N:] - d.delay, atol=1e-12)
    np.testing.assert_allclose(rows[:, 1], 6.0, rtol=1e-7)  # (3 t^2)'' = 6


def test_parse_filter_spec_converts_values() -> None:
    s = parse_filter_spec("causal: kappa=1.5, q=2 ,N=30, xi=optimal, label=a b")
    assert s.kind == "causal" and s.label == "a b"
    assert dict(s.params) == {"kappa": 1.5, "q": 2, "N": 30, "xi": "optimal", "label": "a b"}
    f = s.build(100.0, order=1)
    assert isinstance(f, FIRFilter)
    assert f.ntaps == 31 and f.order == 1
    with pytest.raises(CLIError, match="xi"):
        parse_filter_spec("central:xi=0.5,T=0.2")
