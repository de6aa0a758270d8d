"""The robid command line, run as a subprocess: outputs, malformed inputs, bad options."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import scipy.io
from hypothesis import given, settings
from hypothesis import strategies as st

from robid.datasets import find_emps_file

REPO = Path(__file__).resolve().parents[1]


def _data(name: str) -> Path:
    try:
        return find_emps_file(name)
    except FileNotFoundError as exc:
        pytest.skip(f"EMPS benchmark data not available: {exc}")


def _robid(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", "robid", *args], capture_output=True,
                          text=True, cwd=REPO, env=env, timeout=120)


def _in_process(capsys: pytest.CaptureFixture[str], *args: str
                ) -> subprocess.CompletedProcess[str]:
    """``main(args)`` in this process, returned like a finished subprocess."""
    from robid.cli import main

    code = main(list(args))
    cap = capsys.readouterr()
    return subprocess.CompletedProcess(list(args), code, cap.out, cap.err)


def _fails_cleanly(proc: subprocess.CompletedProcess[str], match: str) -> None:
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("robid: error: ")
    assert match in lines[0]
    assert "Traceback" not in proc.stderr


def test_identify_json_reproduces_the_benchmark() -> None:
    proc = _robid("identify", "--dataset", "emps", "--data", str(_data("DATA_EMPS.mat")),
                  "--model", "idim", "--differentiator", "butterworth", "--matlab-compat",
                  "--json", "--validate", str(_data("DATA_EMPS_PULSES.mat")))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["model"] == "idim"
    params = out["parameters"]
    assert list(params) == ["M", "Fv", "Fc", "OF"]
    assert [round(params[k]["estimate"], 4) for k in params] == [95.1089, 203.5034, 20.3935,
                                                                  -3.1648]
    assert [round(params[k]["relative_std_percent"], 4) for k in params] == [
        0.1141, 0.5631, 0.4964, 1.4021]
    for p in params.values():
        assert p["relative_std_percent"] == pytest.approx(100 * p["std"] / abs(p["estimate"]))
    assert round(out["cond"], 4) == 25.9883
    assert round(out["relative_residual_percent"], 4) == 4.0834
    assert out["n_equations"] == 2480
    val = out["validation"]
    assert set(val) >= {"relative_residual_percent", "cond", "n_equations"}
    assert 4.0 < val["relative_residual_percent"] < 8.0 and 20 < val["cond"] < 35
    assert out["simulation"] is None


def test_identify_table_and_simulation() -> None:
    proc = _robid("identify", "--dataset", "emps", "--data", str(_data("DATA_EMPS.mat")),
                  "--differentiator", "jacobi", "--simulate")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert "central Jacobi" in text and "cond(W) =" in text
    assert "closed-loop re-simulation (estimation): position" in text
    for name in ("M ", "Fv ", "Fc ", "OF "):
        assert name in text


#: The benchmark's published IDIM estimates (M, Fv, Fc, OF), as in test_emps_reference.py.
PUBLISHED_EMPS = {"M": 95.1089, "Fv": 203.5034, "Fc": 20.3935, "OF": -3.1648}
ENERGY_MODELS = ("energy", "power", "mf-power")


@pytest.fixture(scope="module")
def emps_energy_models() -> dict[str, dict]:
    """``robid identify --dataset emps --asymmetric --json`` for the three energy-based
    models."""
    out = {}
    for model in ENERGY_MODELS:
        proc = _robid("identify", "--dataset", "emps", "--data", str(_data("DATA_EMPS.mat")),
                      "--model", model, "--json", "--asymmetric")
        assert proc.returncode == 0, proc.stderr
        out[model] = json.loads(proc.stdout)
    return out


@pytest.mark.parametrize("model", ENERGY_MODELS)
def test_identify_other_models_json(model: str, emps_energy_models: dict[str, dict]) -> None:
    out = emps_energy_models[model]
    assert out["model"] == model
    params = out["parameters"]
    assert list(params) == ["M", "Fv_pos", "Fv_neg", "Fc_pos", "Fc_neg"]
    est = {k: p["estimate"] for k, p in params.items()}
    # every parameter against the published benchmark: the inertia within 0.6 % (a
    # one-sample misalignment of the power model moves it by 0.7 %), and the mean friction
    # of the asymmetric model (its symmetric equivalent) within 5 %
    assert est["M"] == pytest.approx(PUBLISHED_EMPS["M"], rel=6e-3)
    assert (est["Fv_pos"] + est["Fv_neg"]) / 2 == pytest.approx(PUBLISHED_EMPS["Fv"], rel=0.05)
    assert (est["Fc_pos"] + est["Fc_neg"]) / 2 == pytest.approx(PUBLISHED_EMPS["Fc"], rel=0.05)
    # the direction dependence the IDIM reference shows (test_emps_reference.py)
    assert est["Fv_neg"] > 1.3 * est["Fv_pos"]
    for p in params.values():
        assert 0 < p["relative_std_percent"] < 2.0
        assert p["relative_std_percent"] == pytest.approx(100 * p["std"] / abs(p["estimate"]))


def test_identify_energy_models_agree(emps_energy_models: dict[str, dict]) -> None:
    """Energy and power are the integral and the derivative form of one model: every
    parameter agrees within 0.2 %; with the modulating functions within 1 %. A one-sample
    shift of the power model's input power breaks both (0.7 % on M, 2.5 % on Fv_pos)."""
    est = {m: np.array([p["estimate"] for p in out["parameters"].values()])
           for m, out in emps_energy_models.items()}
    np.testing.assert_allclose(est["power"], est["energy"], rtol=2e-3)
    np.testing.assert_allclose(est["mf-power"], est["power"], rtol=1e-2)
    np.testing.assert_allclose(est["mf-power"], est["energy"], rtol=1e-2)


def test_malformed_input_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.mat"
    scipy.io.savemat(bad, {"t": np.arange(100.0)[:, None] * 1e-3, "qm": np.zeros((100, 1))})
    _fails_cleanly(_robid("identify", "--dataset", "emps", "--data", str(bad)),
                   "missing variable(s) qg, vir, gtau, kp, kv")
    nan = tmp_path / "nan.csv"
    rows = [f"{k * 1e-3},{'nan' if k == 5 else k * 1e-6},0,1,35,160,243" for k in range(400)]
    nan.write_text("t,qm,qg,vir,gtau,kp,kv\n" + "\n".join(rows) + "\n")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", str(nan)),
                   "qm must be finite; found nan at sample 5")
    junk = tmp_path / "junk.mat"
    junk.write_bytes(b"\x00garbage" * 50)
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", str(junk)),
                   "not a readable MATLAB v5 file")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data",
                               str(tmp_path / "no.mat")),
                   "EMPS data file not found")
    short = tmp_path / "short.csv"
    short.write_text("t,qm,qg,vir,gtau,kp,kv\n" + "\n".join(rows[6:60]) + "\n")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", str(short)),
                   "too few")


def test_bad_options(capsys: pytest.CaptureFixture[str]) -> None:
    _fails_cleanly(_robid("identify", "--dataset", "emps"), "required: --data")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "nope", "--data", "x.mat"),
                   "invalid choice: 'nope'")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", "x.mat",
                               "--model", "dnn"),
                   "invalid choice: 'dnn'")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", "x.mat",
                          "--differentiator", "euler"), "invalid choice: 'euler'")
    _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", "x.mat",
                               "--bogus"),
                   "unrecognized arguments: --bogus")
    _fails_cleanly(_in_process(capsys), "the following arguments are required: command")
    _fails_cleanly(_in_process(capsys, "frobnicate"), "invalid choice: 'frobnicate'")


def test_help_exits_zero() -> None:
    proc = _robid("identify", "--help")
    assert proc.returncode == 0 and "--matlab-compat" in proc.stdout


def test_reproduce_command() -> None:
    try:
        from robid.reproduce import STUDIES
    except ImportError:
        _fails_cleanly(_robid("reproduce", "--list"), "robid.reproduce is not available")
        _fails_cleanly(_robid("reproduce", "anything"), "robid.reproduce is not available")
        return
    listing = _robid("reproduce", "--list")
    assert listing.returncode == 0, listing.stderr
    names = [line.split("\t")[0] for line in listing.stdout.splitlines()]
    assert names == sorted(STUDIES)
    for line in listing.stdout.splitlines():
        name, text = line.split("\t")
        assert text == STUDIES[name].description
    _fails_cleanly(_robid("reproduce", "no-such-study"), "unknown study 'no-such-study'")
    _fails_cleanly(_robid("reproduce"), "give a study NAME or --list")
    _fails_cleanly(_robid("reproduce", names[0], "--list"), "not both")
    if "pendulum" in STUDIES:  # the quickest study: run it end to end, JSON and table
        proc = _robid("reproduce", "pendulum", "--quick", "--json")
        assert proc.returncode == 0, proc.stderr
        out = json.loads(proc.stdout)
        assert out["study"] == "pendulum" and out["quick"] is True
        table = _robid("reproduce", "pendulum", "--quick")
        assert table.returncode == 0 and table.stdout.strip()
        assert table.stdout == STUDIES["pendulum"].render(out) + "\n"


# --- column data: simulate -> identify round trips ------------------------------------

def _json(proc: subprocess.CompletedProcess[str]) -> dict:
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def _estimates(out: dict) -> np.ndarray:
    return np.array([p["estimate"] for p in out["parameters"].values()])


@pytest.fixture(scope="module")
def sim2r(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``robid simulate --robot 2r`` (20 s at 100 Hz, noise-free) written as CSV."""
    path = tmp_path_factory.mktemp("cli") / "run2r.csv"
    out = _json(_robid("simulate", "--robot", "2r", "--seed", "1", "--duration", "20",
                       "--output", str(path), "--json"))
    return path, out


def test_simulate_writes_what_the_library_simulates(sim2r: tuple[Path, dict]) -> None:
    """The file holds exactly robid.simulate's output for the documented defaults."""
    from robid import robots, simulate
    from robid.simulate import ComputedTorquePID
    from robid.trajectories import QuinticViaPoints

    path, out = sim2r
    robot = robots.TwoR()
    X = robot.reference_parameters
    assert out["parameters"] == dict(zip(robot.parameter_names, X.tolist(), strict=True))
    assert out["n_samples"] == 2001 and out["columns"][:5] == ["t", "q1", "q2", "tau1", "tau2"]
    traj = QuinticViaPoints.random(11, 2, 20.0, low=-np.pi, high=np.pi, seed=1)
    ref = simulate(robot, X, traj, fs=100.0,
                   controller=ComputedTorquePID.from_poles(robot, X, w=10.0, xi=0.8))
    table = np.genfromtxt(path, delimiter=",", names=True)
    np.testing.assert_array_equal(table["t"], ref.t)
    for j in range(2):
        np.testing.assert_array_equal(table[f"q{j + 1}"], ref.q[:, j])
        np.testing.assert_array_equal(table[f"tau{j + 1}"], ref.tau[:, j])
        np.testing.assert_array_equal(table[f"qd{j + 1}"], ref.qd[:, j])


def test_round_trip_2r_csv_recovers_the_parameters(sim2r: tuple[Path, dict]) -> None:
    path, sim = sim2r
    X = np.array(list(sim["parameters"].values()))
    out = _json(_robid("identify", "--robot", "2r", "--data", str(path), "--model", "energy",
                       "--differentiator", "jacobi", "--cutoff", "5", "--json", "--quiet"))
    assert list(out["parameters"]) == list(sim["parameters"])
    err = 100 * (_estimates(out) - X) / X
    assert np.max(np.abs(err)) < 0.5, err
    d = out["differentiator"]
    assert d["kind"] == "jacobi" and d["target_cutoff_hz"] == 5.0
    # each filter is tuned to the cutoff: the achieved -3 dB points are within 10 %
    assert all(abs(fc - 5.0) < 0.5 for fc in d["achieved_cutoff_hz"])
    for p in out["parameters"].values():
        assert p["relative_std_percent"] == pytest.approx(100 * p["std"] / abs(p["estimate"]))
    # the readable table shows the same estimates (6 significant digits)
    table = _robid("identify", "--robot", "2r", "--data", str(path), "--model", "energy",
                   "--differentiator", "jacobi", "--cutoff", "5")
    assert table.returncode == 0, table.stderr
    rows = {line.split()[0]: line.split() for line in table.stdout.splitlines()[3:11]}
    for name, p in out["parameters"].items():
        assert float(rows[name][-3]) == pytest.approx(p["estimate"], rel=1e-5)
    assert "ENERGY-OLS  robot: 2r" in table.stdout and "cond(W) =" in table.stdout


def test_round_trip_1r_npz_with_noise_mf_power(tmp_path: Path) -> None:
    """Noise at 30 dB (amplitude SNR): the file holds the clean simulation plus noise at
    exactly that SNR, and MF + power recovers ZZ within 0.5 %, the friction within 5 %."""
    from robid import robots, simulate
    from robid.simulate import snr
    from robid.trajectories import QuinticViaPoints

    path = tmp_path / "run1r.npz"
    sim = _json(_robid("simulate", "--robot", "1r", "--seed", "3", "--duration", "30",
                       "--snr-db", "30", "--snr-kind", "amplitude", "--output", str(path),
                       "--json"))
    robot = robots.OneR()
    X = robot.reference_parameters
    clean = simulate(robot, X, QuinticViaPoints.random(16, 1, 30.0, low=-np.pi, high=np.pi,
                                                        seed=3), fs=100.0)
    with np.load(path) as npz:
        q, tau = npz["q1"], npz["tau1"]
    for noisy, ref in ((q, clean.q[:, 0]), (tau, clean.tau[:, 0])):
        assert float(snr(ref, noisy - ref, "amplitude")) == pytest.approx(30.0, abs=1e-9)
    assert sim["snr_db"] == 30.0 and sim["snr_kind"] == "amplitude"
    out = _json(_robid("identify", "--robot", "1r", "--data", str(path), "--model",
                       "mf-power", "--differentiator", "jacobi", "--cutoff", "4",
                       "--method", "wls", "--json"))
    err = 100 * (_estimates(out) - X) / X
    assert abs(err[0]) < 0.5 and np.max(np.abs(err[1:])) < 5.0, err
    assert out["method"] == "wls" and out["intervals_s"] == [0.5, 1.0]
    # a smaller bank (l = 12..14, k = 1: 3 functions instead of 33) and the known values
    small = _json(_robid("identify", "--robot", "1r", "--data", str(path), "--model",
                         "mf-power", "--differentiator", "jacobi", "--cutoff", "4",
                         "--mf-l", "12-14", "--mf-k", "1", "--true-parameters", "3,0.4,0.5",
                         "--json"))
    assert small["n_equations"] * 33 == out["n_equations"] * 3
    for p, x in zip(small["parameters"].values(), X, strict=True):
        assert p["true"] == x
        assert p["error_percent"] == pytest.approx(100 * (p["estimate"] - x) / x)
    # the source's bank: the 33 JMF plus 11 sine powers; and the sine powers alone
    assert out["mf_family"] == "jmf"
    for family, n_functions in (("jmf+smf", 44), ("smf", 11)):
        other = _json(_robid("identify", "--robot", "1r", "--data", str(path), "--model",
                             "mf-power", "--differentiator", "jacobi", "--cutoff", "4",
                             "--mf-family", family, "--json"))
        assert other["mf_family"] == family
        assert other["n_equations"] * 33 == out["n_equations"] * n_functions
        err = 100 * (_estimates(other) - X) / X
        assert np.max(np.abs(err)) < 5.0, (family, err)


def test_round_trip_power_snr_kind(tmp_path: Path) -> None:
    from robid.simulate import snr

    path = tmp_path / "p.npz"
    clean = tmp_path / "c.npz"
    for file, extra in ((path, ["--snr-db", "25", "--snr-kind", "power"]), (clean, [])):
        _json(_robid("simulate", "--robot", "pendulum", "--duration", "6", "--trajectory",
                     "fourier", "--output", str(file), "--json", *extra))
    with np.load(path) as noisy, np.load(clean) as ref:
        for key in ("q1", "tau1"):
            assert float(snr(ref[key], noisy[key] - ref[key], "power")) == pytest.approx(25.0)


def test_identify_mat_file_with_column_mapping_and_fs(tmp_path: Path) -> None:
    """A MATLAB file with other column names and no time vector (``--fs``); Butterworth
    tuned to a cutoff; IDIM on the pendulum recovers ZZ, Fv, MX."""
    npz = tmp_path / "pend.npz"
    _json(_robid("simulate", "--robot", "pendulum", "--seed", "4", "--duration", "20",
                 "--output", str(npz), "--json"))
    with np.load(npz) as data:
        mat = {"theta": data["q1"][:, None], "u": data["tau1"][:, None],
               "label": "pendulum run"}
    path = tmp_path / "log.mat"
    scipy.io.savemat(path, mat)
    out = _json(_robid("identify", "--robot", "pendulum", "--data", str(path), "--fs", "100",
                       "--position", "theta", "--torque", "u", "--model", "idim",
                       "--differentiator", "butterworth", "--cutoff", "8", "--filter-order",
                       "4", "--json"))
    from robid import robots

    X = robots.Pendulum().reference_parameters
    err = 100 * (_estimates(out) - X) / X
    assert np.max(np.abs(err)) < 1.0, err
    assert out["columns"] == {"time": "--fs 100", "position": ["theta"], "torque": ["u"]}
    assert out["differentiator"]["butterworth_cutoff_hz"] == 8.0


def test_identify_emps_robot_on_column_data(tmp_path: Path) -> None:
    path = tmp_path / "emps.csv"
    _json(_robid("simulate", "--robot", "emps", "--seed", "2", "--duration", "20",
                 "--output", str(path), "--json"))
    out = _json(_robid("identify", "--robot", "emps", "--data", str(path), "--model", "power",
                       "--differentiator", "jacobi", "--method", "lsmr", "--json"))
    from robid import robots

    X = robots.EMPSRigid().reference_parameters
    assert list(out["parameters"]) == ["M", "Fv", "Fc", "OF"]
    assert out["parameters"]["M"]["unit"] == "kg"
    err = 100 * (_estimates(out) - X) / X
    assert np.max(np.abs(err)) < 0.5, err


# --- malformed inputs and bad options (column data, simulate) ---------------------------

@pytest.fixture(scope="module")
def good_npz(sim2r: tuple[Path, dict]) -> Path:
    table = np.genfromtxt(sim2r[0], delimiter=",", names=True)
    path = sim2r[0].with_name("good.npz")
    cols: dict[str, Any] = {k: table[k] for k in table.dtype.names or ()}
    np.savez(path, **cols)
    return path


def test_malformed_column_files(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                good_npz: Path) -> None:
    def ident(path: Path, *extra: str) -> subprocess.CompletedProcess[str]:
        return _in_process(capsys, "identify", "--robot", "1r", "--data", str(path), *extra)

    cases = {
        "text.csv": ("t,q1,tau1\n0,0,1\n0.01,0.1,x\n", "line 3 holds a non-numeric field"),
        "ragged.csv": ("t,q1,tau1\n0,0,1\n0.01,0.1\n", "line 3 has 2 fields, the header has 3"),
        "empty.csv": ("", "empty CSV file"),
        "dup.csv": ("t,q1,q1\n0,0,1\n", "distinct non-empty column names"),
        "junk.npz": ("garbage", "not a readable NPZ file"),
        "junk.mat": ("garbage", "not a readable MATLAB v5 file"),
        "run.txt": ("t,q1,tau1\n", "unknown file type '.txt'"),
    }
    for name, (text, match) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        _fails_cleanly(ident(path), match)
    _fails_cleanly(ident(tmp_path / "absent.csv"), "data file not found")
    t = np.arange(400) * 0.01
    t[200:] += 0.004
    np.savez(tmp_path / "jitter.npz", t=t, q1=np.sin(t), tau1=np.cos(t))
    _fails_cleanly(ident(tmp_path / "jitter.npz"), "time column 't' is not uniformly sampled")
    np.savez(tmp_path / "nan.npz", t=t[:100], q1=np.r_[np.zeros(50), np.nan, np.zeros(49)],
             tau1=np.zeros(100))
    _fails_cleanly(ident(tmp_path / "nan.npz", "--fs", "100"), "q must be finite")
    np.savez(tmp_path / "short.npz", t=t[:100], q1=np.zeros(100), tau1=np.zeros(99))
    _fails_cleanly(ident(tmp_path / "short.npz", "--fs", "100"), "different lengths")
    _fails_cleanly(ident(good_npz, "--position", "q7"),
                   "column(s) q7 (--position) not found; the file holds")
    _fails_cleanly(ident(good_npz, "--time", "clock"), "column(s) clock (--time) not found")
    _fails_cleanly(ident(good_npz, "--position", "q1,q2"), "--position must name 1 column")
    # a real subprocess for one malformed file: no traceback reaches the user
    _fails_cleanly(_robid("identify", "--robot", "1r", "--data", str(tmp_path / "junk.mat")),
                   "not a readable MATLAB v5 file")


@pytest.mark.parametrize("extra, match", [
    ((), "--robot is required for column data"),
    (("--robot", "1r", "--fs", "100", "--time", "t"), "--time: not allowed with argument --fs"),
    (("--robot", "2r", "--cutoff", "80"), "--cutoff must be in (0, fs/2) = (0, 50) Hz"),
    (("--robot", "2r", "--cutoff", "0.01", "--differentiator", "jacobi"),
     "more than half of the 2001 samples"),
    (("--robot", "2r", "--differentiator", "jacobi-source"), "applies to --dataset emps only"),
    (("--robot", "2r", "--validate", "x.mat"), "--validate applies to --dataset emps only"),
    (("--robot", "2r", "--matlab-compat"), "--matlab-compat applies to --dataset emps only"),
    (("--robot", "2r", "--asymmetric"), "--asymmetric applies to --robot emps only"),
    (("--robot", "pendulum", "--offsets"), "not pendulum"),
    (("--robot", "2r", "--differentiator", "jacobi", "--kappa", "-3"), "kappa must be in"),
    (("--robot", "2r", "--filter-order", "0"), "filter_order must be an integer in [1, inf]"),
    (("--robot", "2r", "--intervals", "a,b", "--model", "mf-power"),
     "--intervals must be comma-separated numbers"),
    (("--robot", "2r", "--intervals", "0.5,1", "--model", "energy"),
     "the energy model takes one interval length"),
    (("--robot", "2r", "--fs", "-1"), "--fs must be a positive sampling rate"),
    (("--robot", "2r", "--cutoff", "abc"), "invalid float value: 'abc'"),
    (("--robot", "7r"), "invalid choice: '7r'"),
    (("--robot", "2r", "--model", "mf-power", "--mf-l", "a-b"), "--mf-l must be integers"),
    (("--robot", "2r", "--model", "mf-power", "--mf-k", "-1"), "--mf-k must be"),
    (("--robot", "2r", "--model", "mf-power", "--mf-family", "hmf"), "invalid choice: 'hmf'"),
    (("--robot", "2r", "--true-parameters", "1,2"), "must give 8 values (ZZ1R, ZZ2"),
    (("--robot", "2r", "--true-parameters", "1,x"), "--true-parameters must be comma"),
    (("--robot", "2r", "--lsq", "svd"), "invalid choice: 'svd'"),
])
def test_identify_bad_options(capsys: pytest.CaptureFixture[str], good_npz: Path,
                              extra: tuple[str, ...], match: str) -> None:
    _fails_cleanly(_in_process(capsys, "identify", "--data", str(good_npz), *extra), match)


def test_emps_dataset_rejects_column_options(capsys: pytest.CaptureFixture[str]) -> None:
    for extra in (("--robot", "1r"), ("--cutoff", "5"), ("--position", "q1"), ("--fs", "10")):
        _fails_cleanly(_in_process(capsys, "identify", "--dataset", "emps", "--data", "x.mat",
                                   *extra), "applies to column data, not to --dataset emps")


@pytest.mark.parametrize("extra, match", [
    (("--output", "run.txt"), "--output must end in .csv or .npz"),
    (("--output", "/no/such/dir/run.csv"), "does not exist"),
    (("--output", "{tmp}/r.csv", "--fs", "0"), "--fs must be > 0"),
    (("--output", "{tmp}/r.csv", "--duration", "-2"), "--duration must be > 0"),
    (("--output", "{tmp}/r.csv", "--snr-db", "nan"), "--snr-db must be a finite number"),
    (("--output", "{tmp}/r.csv", "--snr-kind", "db"), "invalid choice: 'db'"),
    (("--output", "{tmp}/r.csv", "--points", "1"), "--points must be >= 2"),
    (("--output", "{tmp}/r.csv", "--trajectory", "fourier", "--harmonics", "0"),
     "--harmonics must be >= 1"),
    (("--output", "{tmp}/r.csv", "--trajectory", "spline"), "invalid choice: 'spline'"),
    (("--output", "{tmp}/r.csv", "--controller", "lqr"), "invalid choice: 'lqr'"),
    (("--output", "{tmp}/r.csv", "--asymmetric"), "--asymmetric applies to --robot emps"),
    ((), "the following arguments are required: --output"),
])
def test_simulate_bad_options(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                              extra: tuple[str, ...], match: str) -> None:
    args = [a.replace("{tmp}", str(tmp_path)) for a in extra]
    _fails_cleanly(_in_process(capsys, "simulate", "--robot", "2r", *args), match)
    assert not (tmp_path / "r.csv").exists()


def test_simulate_bad_option_subprocess() -> None:
    _fails_cleanly(_robid("simulate", "--robot", "2r", "--output", "x.csv", "--fs", "x"),
                   "argument --fs: invalid float value: 'x'")


def test_help_of_every_command() -> None:
    for command, needle in (("identify", "--position"), ("simulate", "--snr-kind"),
                            ("reproduce", "--scheduler"), ("montecarlo", "--differentiators")):
        proc = _robid(command, "--help")
        assert proc.returncode == 0 and needle in proc.stdout, proc.stderr
    assert "examples:" in _robid("simulate", "--help").stdout


# --- progress bars and --quiet --------------------------------------------------------

class _TTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal_and_quiet(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    from robid.cli import main

    out = tmp_path / "short.npz"
    args = ["simulate", "--robot", "1r", "--duration", "2", "--output", str(out)]
    for quiet in (False, True):
        err = _TTY()
        monkeypatch.setattr(sys, "stderr", err)
        assert main([*args, *(["--quiet"] if quiet else [])]) == 0
        assert ("simulate:" in err.getvalue()) is not quiet, err.getvalue()
    # an error after the bar started: the bar is closed, then the one error line
    err = _TTY()
    monkeypatch.setattr(sys, "stderr", err)
    assert main(["identify", "--robot", "1r", "--data", str(out), "--cutoff", "90"]) == 2
    assert err.getvalue().rstrip().endswith("robid: error: --cutoff must be in (0, fs/2) = "
                                            "(0, 50) Hz, got 90")


def test_reproduce_quiet(capsys: pytest.CaptureFixture[str]) -> None:
    loud = _in_process(capsys, "reproduce", "--list")
    quiet = _in_process(capsys, "reproduce", "--list", "--quiet")
    assert loud.returncode == quiet.returncode == 0
    assert quiet.stdout == loud.stdout and quiet.stderr == ""


# --- the CSV reader (property) --------------------------------------------------------

@settings(max_examples=25, deadline=None)
@given(st.lists(st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,8}", fullmatch=True), min_size=1,
                max_size=4, unique=True),
       st.integers(1, 6), st.data())
def test_csv_columns_read_back_exactly(names: list[str], rows: int,
                                       data: st.DataObject) -> None:
    import tempfile

    from robid.cli._common import read_columns

    values = np.array(data.draw(st.lists(
        st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64),
                 min_size=len(names), max_size=len(names)), min_size=rows, max_size=rows)))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "c.csv"
        np.savetxt(path, values.reshape(rows, len(names)), delimiter=",",
                   header=",".join(names), comments="", fmt="%.17g")
        cols = read_columns(path)
    assert list(cols) == names
    for j, name in enumerate(names):
        np.testing.assert_array_equal(cols[name], values.reshape(rows, len(names))[:, j])


# --- montecarlo and the seeded reproduce -------------------------------------------------

_TINY_GRID = ("--robot", "1r", "--models", "idim,power", "--differentiators", "butterworth",
              "--snr-db", "20,40", "--duration", "8")


def test_montecarlo_grid_json_is_the_library_summary(capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    from robid.montecarlo import Grid, run

    out = _json(_in_process(capsys, "montecarlo", "grid", *_TINY_GRID, "--seeds", "3",
                            "--root-seed", "11", "--scheduler", "serial", "--json"))
    lib = run(Grid(robot="1r", models=("idim", "power"), differentiators=("butterworth",),
                   snr_db=(20.0, 40.0), duration=8.0), seeds=3, root_seed=11)
    assert out == json.loads(lib.to_json())
    assert out["groups"][0] == "idim/butterworth/20dB" and len(out["summary"]) == 12
    table = _in_process(capsys, "montecarlo", "grid", *_TINY_GRID, "--seeds", "3",
                        "--root-seed", "11", "--scheduler", "serial")
    assert table.returncode == 0 and table.stdout == lib.table() + "\n"


def test_montecarlo_list(capsys: pytest.CaptureFixture[str]) -> None:
    proc = _in_process(capsys, "montecarlo", "--list")
    assert proc.returncode == 0
    names = [line.split("\t")[0] for line in proc.stdout.splitlines()]
    assert names == ["didim", "noisy-4.2-4.3", "payload-4r", "table-2.1", "grid"]


@pytest.mark.parametrize("args, match", [
    (("montecarlo", "table-2.1", "--scheduler", "threads"),
     "argument --scheduler: scheduler must be serial, local or tcp://HOST:PORT, got 'threads'"),
    (("montecarlo", "table-2.1", "--seeds", "0"), "seeds must be an integer in [1, 1000000]"),
    (("montecarlo", "table-2.1", "--root-seed", "-4"), "root_seed must be a non-negative"),
    (("montecarlo", "pendulum"), "'pendulum' is not a noisy study; available: didim"),
    (("montecarlo", "table-2.1", "--robot", "2r"), "--robot applies to the grid, not to"),
    (("montecarlo", "grid", "--models", "idim,dnn"), "grid: models must be distinct values"),
    (("montecarlo", "grid", "--snr-db", "30,x"), "--snr-db must be comma-separated numbers"),
    (("montecarlo", "grid", "--fs", "1"), "grid: fs must be a sampling rate in [10, 1e5] Hz"),
    (("montecarlo",), "give a noisy study NAME, grid, or --list"),
    (("montecarlo", "grid", "--list"), "not both"),
    (("montecarlo", "grid", "--scheduler", "local", "--workers", "0", "--seeds", "2"),
     "n_workers must be an integer in [1, 256]"),
    (("reproduce", "pendulum", "--seeds", "3"),
     "--seeds and --scheduler apply to the studies that repeat over noise seeds"),
    (("reproduce", "didim", "--scheduler", "local"), "its Monte-Carlo over seeds: robid "
                                                     "montecarlo didim"),
    (("reproduce", "table-2.1", "--scheduler", "tcp://"), "argument --scheduler"),
])
def test_montecarlo_bad_options(capsys: pytest.CaptureFixture[str], args: tuple[str, ...],
                                match: str) -> None:
    _fails_cleanly(_in_process(capsys, *args), match)


def test_montecarlo_subprocess_on_a_local_cluster(tmp_path: Path) -> None:
    """The default scheduler (a LocalCluster, here of 2 workers) from a real process: the
    same JSON as the serial run."""
    pytest.importorskip("distributed", reason="dask.distributed is not installed ([dask])")
    args = ("montecarlo", "grid", *_TINY_GRID, "--seeds", "2", "--json", "--quiet")
    local = _json(_robid(*args, "--workers", "2"))
    serial = _json(_robid(*args, "--scheduler", "serial"))
    assert local["scheduler"] == "local (2 workers)" and serial["scheduler"] == "serial"
    assert local["samples"] == serial["samples"] and local["summary"] == serial["summary"]


def test_reproduce_with_spawned_seeds_is_the_montecarlo_run(
        capsys: pytest.CaptureFixture[str]) -> None:
    from robid.montecarlo import run
    from robid.reproduce import STUDIES

    out = _json(_in_process(capsys, "reproduce", "table-2.1", "--quick", "--seeds", "2",
                            "--root-seed", "3", "--json"))
    assert out["n_seeds"] == 2 and out["seeds"] == "numpy.random.SeedSequence(3).spawn(2)"
    mc = run(STUDIES["table-2.1"], seeds=2, root_seed=3, quick=True)
    for k, row in enumerate(out["rows"]):
        assert row["mf_mean"] == float(mc.samples[:, 0, k].mean())
        assert row["idim_variance"] == float(mc.samples[:, 1, k].var(ddof=1))
