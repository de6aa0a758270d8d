"""EMPS loader and the Measurement type: formats, round trips and one-line validation errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io
from emps_data import emps_file
from hypothesis import given
from hypothesis import strategies as st

from robid.datasets import (
    EMPSRun,
    Measurement,
    emps_data_dir,
    find_emps_file,
    load_emps,
    uniform_period,
)
from robid.datasets.emps import DATA_DIR_ENV


def _raw(path: Path) -> dict[str, np.ndarray]:
    return {k: v for k, v in scipy.io.loadmat(path).items() if not k.startswith("__")}


def _small(n: int = 200, pulses: bool = False) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    t = np.arange(n) * 1e-3
    d = {"t": t[:, None], "qm": np.cumsum(rng.normal(size=n))[:, None] * 1e-5,
         "qg": np.sin(t)[:, None], "vir": rng.normal(size=(n, 1)),
         "gtau": np.array([[35.0]]), "kp": np.array([[160.0]]), "kv": np.array([[243.0]])}
    if pulses:
        d["pulses_N"] = (np.arange(n) % 50 < 25).astype(np.uint8)[:, None] * 5
    return d


# --- the real files --------------------------------------------------------------------------

def test_real_estimation_run(run1: EMPSRun) -> None:
    raw = _raw(emps_file("DATA_EMPS.mat"))
    assert run1.n_samples == 24841
    assert run1.fs == pytest.approx(1000.0, rel=1e-12)
    assert run1.gtau == pytest.approx(35.15065188)
    assert run1.kp == pytest.approx(160.18) and run1.kv == pytest.approx(243.45)
    np.testing.assert_array_equal(run1.qm, raw["qm"].ravel())
    np.testing.assert_allclose(run1.force, raw["gtau"].item() * raw["vir"].ravel(), rtol=0)
    assert run1.pulses is None


def test_real_validation_run_has_pulses() -> None:
    run2 = load_emps(emps_file("DATA_EMPS_PULSES.mat"))
    assert run2.pulses is not None
    assert set(np.unique(run2.pulses)) == {0.0, 5.0}


def test_measurement_view(run1: EMPSRun) -> None:
    m = run1.measurement()
    assert isinstance(m, Measurement)
    assert m.q.shape == (24841, 1) and m.tau.shape == (24841, 1)
    assert m.q_units == ("m",) and m.tau_units == ("N",)
    assert m.n_joints == 1 and m.fs == pytest.approx(1000.0)
    assert not m.q.flags.writeable
    # the regularized time grid differs from the recorded stamps by storage jitter only
    assert np.all(np.diff(m.t) == pytest.approx(1e-3, rel=1e-9))
    assert np.max(np.abs(m.t - run1.t)) < 1e-7
    np.testing.assert_array_equal(run1.measurement(regular_time=False).t, run1.t)


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip_other_formats(tmp_path: Path, suffix: str) -> None:
    run2 = load_emps(emps_file("DATA_EMPS_PULSES.mat"))
    path = tmp_path / f"run{suffix}"
    (run2.to_csv if suffix == ".csv" else run2.to_npz)(path)
    back = load_emps(path)
    for name in ("t", "qm", "qg", "vir", "pulses"):
        np.testing.assert_array_equal(getattr(back, name), getattr(run2, name))
    assert (back.gtau, back.kp, back.kv) == (run2.gtau, run2.kp, run2.kv)


def test_data_dir_from_environment(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv(DATA_DIR_ENV, str(tmp_path))
    assert emps_data_dir() == tmp_path
    with pytest.raises(FileNotFoundError, match=DATA_DIR_ENV):
        find_emps_file("DATA_EMPS.mat")


def test_default_data_dir_is_next_to_the_repository(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(DATA_DIR_ENV, raising=False)
    repo = Path(__file__).resolve().parents[1]
    assert emps_data_dir() == repo.parent / "shared" / "data" / "emps"


# --- validation ------------------------------------------------------------------------------

def _save_mat(tmp_path: Path, data: dict[str, np.ndarray]) -> Path:
    path = tmp_path / "bad.mat"
    scipy.io.savemat(path, data)
    return path


def _one_line_error(path: Path, match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        load_emps(path)
    assert "\n" not in str(info.value)
    assert str(path) in str(info.value)


def test_valid_small_file_loads(tmp_path: Path) -> None:
    run = load_emps(_save_mat(tmp_path, _small(pulses=True)))
    assert run.n_samples == 200 and run.pulses is not None


@pytest.mark.parametrize("missing", ["qm", "t", "gtau", "vir"])
def test_missing_variable(tmp_path: Path, missing: str) -> None:
    d = _small()
    del d[missing]
    _one_line_error(_save_mat(tmp_path, d), f"missing variable.*{missing}")


def test_wrong_shape(tmp_path: Path) -> None:
    d = _small()
    d["qm"] = np.zeros((100, 2))
    _one_line_error(_save_mat(tmp_path, d), "qm must be a vector")


def test_unequal_lengths(tmp_path: Path) -> None:
    d = _small()
    d["vir"] = d["vir"][:-3]
    _one_line_error(_save_mat(tmp_path, d), "vir has 197 samples but t has 200")


def test_scalar_gain_must_be_scalar(tmp_path: Path) -> None:
    d = _small()
    d["kp"] = np.array([[1.0, 2.0]])
    _one_line_error(_save_mat(tmp_path, d), "kp must be a scalar")


def test_non_uniform_time(tmp_path: Path) -> None:
    d = _small()
    d["t"] = d["t"].copy()
    d["t"][100:] += 0.5e-3
    _one_line_error(_save_mat(tmp_path, d), "not uniformly sampled: step 99 -> 100")


def test_nan(tmp_path: Path) -> None:
    d = _small()
    d["qm"] = d["qm"].copy()
    d["qm"][17] = np.nan
    _one_line_error(_save_mat(tmp_path, d), "qm must be finite; found nan at sample 17")


def test_decreasing_time(tmp_path: Path) -> None:
    d = _small()
    d["t"] = d["t"][::-1].copy()
    _one_line_error(_save_mat(tmp_path, d), "t must be increasing")


def test_corrupt_and_unknown_files(tmp_path: Path) -> None:
    bad = tmp_path / "junk.mat"
    bad.write_bytes(b"this is not a MATLAB file at all" * 10)
    _one_line_error(bad, "not a readable MATLAB v5 file")
    other = tmp_path / "run.txt"
    other.write_text("t,qm\n")
    _one_line_error(other, "unknown file type '.txt'")
    npz = tmp_path / "junk.npz"
    npz.write_bytes(b"garbage")
    _one_line_error(npz, "not a readable NPZ file")
    with pytest.raises(FileNotFoundError, match="nonlinearbenchmark"):
        load_emps(tmp_path / "absent.mat")


def _write_csv(path: Path, header: str, rows: list[str]) -> Path:
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    return path


def test_csv_errors(tmp_path: Path) -> None:
    header = "t,qm,qg,vir,gtau,kp,kv"
    good = [f"{k * 1e-3},{k * 1e-5},0,1,35,160,243" for k in range(50)]
    assert load_emps(_write_csv(tmp_path / "ok.csv", header, good)).n_samples == 50
    _one_line_error(_write_csv(tmp_path / "a.csv", header, [*good[:10], "0.01,x,0,1,35,160,243"]),
                    "line 12 holds a non-numeric field")
    _one_line_error(_write_csv(tmp_path / "b.csv", header, [*good[:10], "0.01,0,1"]),
                    "line 12 has 3 fields, the header has 7")
    _one_line_error(_write_csv(tmp_path / "c.csv", "t,qm,qg,gtau,kp,kv",
                               [f"{k},0,0,1,1,1" for k in range(5)]),
                    "missing variable.*vir")
    varying = [f"{k * 1e-3},0,0,1,{35 + k},160,243" for k in range(50)]
    _one_line_error(_write_csv(tmp_path / "d.csv", header, varying),
                    "column gtau must hold one constant value")
    nan_row = [*good[:5], "0.005,nan,0,1,35,160,243", *good[6:]]
    _one_line_error(_write_csv(tmp_path / "e.csv", header, nan_row), "qm must be finite")
    (tmp_path / "f.csv").write_text("")
    _one_line_error(tmp_path / "f.csv", "empty CSV file")


# --- uniform_period / Measurement properties ---------------------------------------------------

@given(n=st.integers(2, 500), period=st.floats(1e-5, 1.0),
       jitter=st.floats(0.0, 0.9e-3), seed=st.integers(0, 2**31 - 1))
def test_uniform_period_accepts_small_jitter(n: int, period: float, jitter: float,
                                             seed: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * period
    t[1:-1] += rng.uniform(-1, 1, n - 2) * jitter * period / 2.1
    assert uniform_period(t) == pytest.approx(period, rel=1e-9)


@given(n=st.integers(3, 500), k=st.integers(0, 10_000), period=st.floats(1e-5, 1.0),
       factor=st.floats(1.01, 3.0))
def test_uniform_period_rejects_a_long_step(n: int, k: int, period: float,
                                            factor: float) -> None:
    steps = np.full(n - 1, period)
    steps[k % (n - 1)] *= factor
    t = np.concatenate([[0.0], np.cumsum(steps)])
    with pytest.raises(ValueError, match="not uniformly sampled"):
        uniform_period(t)


def test_measurement_validation() -> None:
    t = np.arange(10) * 0.01
    with pytest.raises(ValueError, match="tau must have the shape of q"):
        Measurement(t=t, q=np.zeros(10), tau=np.zeros((10, 2)), q_units=("m",),
                    tau_units=("N",))
    with pytest.raises(ValueError, match="q_units must be a tuple of 2 unit strings"):
        Measurement(t=t, q=np.zeros((10, 2)), tau=np.zeros((10, 2)), q_units=("m",),
                    tau_units=("N", "N"))
    with pytest.raises(ValueError, match=r"q must have shape \(10,\)"):
        Measurement(t=t, q=np.zeros(9), tau=np.zeros(9), q_units=("m",), tau_units=("N",))
    q = np.zeros(10)
    q[3] = np.inf
    with pytest.raises(ValueError, match="q must be finite; found inf at sample 3, joint 0"):
        Measurement(t=t, q=q, tau=np.zeros(10), q_units=("m",), tau_units=("N",))


@given(n=st.integers(2, 60), seed=st.integers(0, 2**31 - 1), pulses=st.booleans(),
       fmt=st.sampled_from([".mat", ".npz", ".csv"]))
def test_round_trip_property(tmp_path_factory: pytest.TempPathFactory, n: int, seed: int,
                             pulses: bool, fmt: str) -> None:
    """Any valid run written in any format reads back bit for bit."""
    rng = np.random.default_rng(seed)
    run = EMPSRun(t=np.arange(n) * 1e-3 + rng.uniform(-1, 1), qm=rng.normal(size=n),
                  qg=rng.normal(size=n), vir=rng.normal(size=n) * 1e3,
                  gtau=float(rng.uniform(1, 50)), kp=float(rng.uniform(1, 500)),
                  kv=float(rng.uniform(1, 500)),
                  pulses=rng.integers(0, 2, n) * 5.0 if pulses else None)
    path = tmp_path_factory.mktemp("rt") / f"run{fmt}"
    if fmt == ".mat":
        data = {"t": run.t[:, None], "qm": run.qm[:, None], "qg": run.qg[:, None],
                "vir": run.vir[:, None], "gtau": run.gtau, "kp": run.kp, "kv": run.kv}
        if run.pulses is not None:
            data["pulses_N"] = run.pulses[:, None]
        scipy.io.savemat(path, data)
    elif fmt == ".npz":
        run.to_npz(path)
    else:
        run.to_csv(path)
    back = load_emps(path)
    for name in ("t", "qm", "qg", "vir"):
        np.testing.assert_array_equal(getattr(back, name), getattr(run, name))
    assert (back.pulses is None) == (run.pulses is None)
    assert (back.gtau, back.kp, back.kv) == (run.gtau, run.kp, run.kv)
