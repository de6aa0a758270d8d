"""The robid command line, run as a subprocess: outputs, malformed inputs, bad options."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io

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


@pytest.mark.parametrize("model", ["energy", "power", "mf-power"])
def test_identify_other_models_json(model: str) -> None:
    proc = _robid("identify", "--dataset", "emps", "--data", str(_data("DATA_EMPS.mat")),
                  "--model", model, "--json", "--asymmetric")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["model"] == model
    assert list(out["parameters"]) == ["M", "Fv_pos", "Fv_neg", "Fc_pos", "Fc_neg"]
    assert out["parameters"]["M"]["estimate"] == pytest.approx(95.1, rel=0.02)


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
