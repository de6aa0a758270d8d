"""Monte-Carlo runs: seeds, summaries, the grid, and bit-identical runs on dask clusters."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robid.executor import SerialExecutor, check_scheduler, open_executor
from robid.montecarlo import Grid, MonteCarloSummary, Trials, run, run_trials, spawn_seeds

#: A grid that simulates in well under a second: 1R, 8 s at 100 Hz, two models.
TINY = Grid(robot="1r", models=("idim", "power"), differentiators=("butterworth",),
            snr_db=(20.0, 40.0), duration=8.0)


@pytest.fixture(scope="module")
def tiny_serial() -> MonteCarloSummary:
    return run(TINY, seeds=4, root_seed=11)


# --- seeds --------------------------------------------------------------------------------

def test_study_seeds_draw_what_integer_seeds_draw() -> None:
    """The published studies' seeds ``SeedSequence(s)`` give the noise ``default_rng(s)``
    gave before they ran through the executor."""
    for s in (0, 5, 1000, 2019):
        a = np.random.default_rng(np.random.SeedSequence(s)).standard_normal(5)
        np.testing.assert_array_equal(a, np.random.default_rng(s).standard_normal(5))


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**63), st.integers(1, 40), st.integers(1, 40))
def test_spawned_seeds_are_prefix_stable(root: int, n: int, k: int) -> None:
    """``spawn(n)[:k] == spawn(k)``: more seeds extend a run, they never change its start."""
    a = [s.generate_state(2).tolist() for s in spawn_seeds(root, n)]
    b = [s.generate_state(2).tolist() for s in spawn_seeds(root, k)]
    m = min(n, k)
    assert a[:m] == b[:m]
    assert len({tuple(x) for x in a}) == n


@pytest.mark.parametrize("root, n, match", [
    (0, 0, "seeds must be an integer in"), (0, 2.5, "seeds must be an integer in"),
    (0, True, "seeds must be an integer in"), (-1, 3, "root_seed must be a non-negative"),
    ("1", 3, "root_seed must be a non-negative"), (0, 10**7, "seeds must be an integer in"),
])
def test_seed_domain(root: object, n: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        spawn_seeds(root, n)  # type: ignore[arg-type]


def test_scheduler_domain() -> None:
    for good in ("serial", "local", "tcp://127.0.0.1:8786", "tcp://node-1.lab:9000"):
        assert check_scheduler(good) == good
    for bad in ("threads", "tcp://", "127.0.0.1:8786", "tcp://host", "", "LOCAL"):
        with pytest.raises(ValueError, match="scheduler must be serial, local or tcp://"):
            check_scheduler(bad)
    for n in (0, 257, 1.5, True):
        with pytest.raises(ValueError, match=r"n_workers must be an integer in \[1, 256\]"), \
                open_executor("local", n_workers=n):  # type: ignore[arg-type]
            pass


# --- summaries ------------------------------------------------------------------------------

def test_summary_statistics_are_those_of_the_samples(tiny_serial: MonteCarloSummary) -> None:
    s = tiny_serial
    assert s.samples.shape == (4, 4, 3)
    assert s.groups == ("idim/butterworth/20dB", "idim/butterworth/40dB",
                        "power/butterworth/20dB", "power/butterworth/40dB")
    assert s.quantities == ("ZZ", "Fv", "Fc")
    # independent computation: plain Python over the sample lists
    for row in s.rows():
        g, k = s.groups.index(row["group"]), s.quantities.index(row["quantity"])
        xs = [float(v) for v in s.samples[:, g, k]]
        mean = sum(xs) / len(xs)
        std = (sum((x - mean) ** 2 for x in xs) / (len(xs) - 1)) ** 0.5
        assert row["mean"] == pytest.approx(mean, rel=1e-12)
        assert row["std"] == pytest.approx(std, rel=1e-9)
        assert row["quantiles"]["0.5"] == pytest.approx(sorted(xs)[1] / 2 + sorted(xs)[2] / 2)
        assert row["quantiles"]["0.05"] >= min(xs) and row["quantiles"]["0.95"] <= max(xs)
        assert row["bias_percent"] == pytest.approx(100 * (mean - row["true"]) / row["true"])
    # less noise, less spread (20 dB vs 40 dB: 10 times the noise amplitude)
    std = s.std()
    assert np.all(std[0] > std[1]) and np.all(std[2] > std[3])
    out = json.loads(s.to_json())
    assert out["samples"] == s.samples.tolist() and out["n_seeds"] == 4
    assert out["seeds"] == "numpy.random.SeedSequence(11).spawn(4)"
    text = s.table()
    assert "4 seeds from SeedSequence(11)" in text and "power/butterworth/40dB" in text
    with pytest.raises(ValueError, match=r"quantile p must be in \[0, 1\]"):
        s.quantile(1.5)


def test_a_grid_trial_is_the_identification_of_its_noisy_run(
        tiny_serial: MonteCarloSummary) -> None:
    """Seed 2 of the run, recomputed by hand with the public API."""
    from jacobidiff import ButterworthDifference
    from robid import identify, robots, simulate
    from robid.models import FilterSet
    from robid.simulate import ComputedTorquePID
    from robid.trajectories import QuinticViaPoints

    robot = robots.OneR()
    X = robot.reference_parameters
    clean = simulate(robot, X, QuinticViaPoints.random(5, 1, 8.0, low=-np.pi, high=np.pi,
                                                       seed=0), fs=100.0,
                     controller=ComputedTorquePID.from_poles(robot, X, w=10.0, xi=0.8))
    rng = np.random.default_rng(spawn_seeds(11, 3)[2])
    n20 = clean.with_noise(20.0, seed=rng)
    n40 = clean.with_noise(40.0, seed=rng)
    f = FilterSet(*(ButterworthDifference(n, 4, 5.0).realize(100.0) for n in (0, 1, 2)))
    for g, (model, data) in enumerate((("idim", n20), ("idim", n40), ("power", n20),
                                       ("power", n40))):
        est = identify(data, robot, model, filters=f, decimation=10, trim=2.0).estimates
        np.testing.assert_array_equal(tiny_serial.samples[2, g], est)


def test_runs_repeat_and_extend(tiny_serial: MonteCarloSummary) -> None:
    again = run(TINY, seeds=2, root_seed=11, scheduler=SerialExecutor())
    np.testing.assert_array_equal(again.samples, tiny_serial.samples[:2])
    other = run(TINY, seeds=2, root_seed=12)
    assert not np.array_equal(other.samples, again.samples)


def _bad_trial(ctx: object, seed: np.random.SeedSequence) -> np.ndarray:
    return np.zeros(3)


def test_bad_inputs_are_named() -> None:
    from robid.reproduce import STUDIES

    with pytest.raises(ValueError, match="study 'pendulum' has no noise seeds"):
        run(STUDIES["pendulum"], seeds=2)
    with pytest.raises(ValueError, match="robot must be one of 1r, pendulum, 2r, emps"):
        Grid(robot="6r")
    with pytest.raises(ValueError, match="models must be distinct values among"):
        Grid(models=("idim", "idim"))
    with pytest.raises(ValueError, match="differentiators must be distinct values among"):
        Grid(differentiators=("euler",))
    with pytest.raises(ValueError, match=r"snr_db must be finite noise levels"):
        Grid(snr_db=(float("nan"),))
    with pytest.raises(ValueError, match=r"cutoff must be in \(0, fs/4\]"):
        Grid(cutoff=40.0)
    with pytest.raises(ValueError, match=r"duration must be in \[4, 3600\] s"):
        Grid(duration=1e9)
    bad = Trials("bad", ("a", "b"), ("x", "y", "z"), (1.0, 2.0, 3.0), lambda: None, _bad_trial)
    with pytest.raises(ValueError, match=r"trial of bad returned shape \(3,\), expected \(2, 3\)"):
        run_trials(bad, spawn_seeds(0, 1))
    with pytest.raises(ValueError, match="truth has 1 values for 3 quantities"):
        Trials("bad", ("a",), ("x", "y", "z"), (1.0,), lambda: None, _bad_trial)


def test_every_noisy_study_has_trials() -> None:
    from robid.reproduce import STUDIES

    noisy = {n for n, s in STUDIES.items() if s.noisy}
    assert noisy == {"noisy-4.2-4.3", "table-2.1", "payload-4r", "didim"}
    for name in noisy:
        t = STUDIES[name].trials(quick=True)
        assert t.name == name and len(t.truth) == len(t.quantities)
        seeds = STUDIES[name].seeded.default_seeds(True)  # type: ignore[union-attr]
        assert seeds and all(isinstance(s, np.random.SeedSequence) for s in seeds)


# --- clusters (127.0.0.1 only, shut down by the context managers) -----------------------------

def _noise_plus(ctx: int, seed: np.random.SeedSequence) -> np.ndarray:
    return np.array([[ctx + np.random.default_rng(seed).standard_normal()]])


def test_clusters_are_bit_identical_to_serial(tiny_serial: MonteCarloSummary) -> None:
    """A LocalCluster of 2 worker processes (``local``), then the same cluster reached by
    its address as an existing one (``tcp://HOST:PORT``): the same samples as serial."""
    pytest.importorskip("distributed", reason="dask.distributed is not installed ([dask])")
    from robid.executor import DistributedExecutor

    done: list[int] = []
    with open_executor("local", n_workers=2) as ex:
        assert isinstance(ex, DistributedExecutor)
        s = run(TINY, seeds=4, root_seed=11, scheduler=ex, progress=done.append)
        assert s.scheduler == "local (2 workers)" and sum(done) == 4
        np.testing.assert_array_equal(s.samples, tiny_serial.samples)
        assert s.to_dict()["summary"] == tiny_serial.to_dict()["summary"]
        assert ex.address.startswith("tcp://127.0.0.1:")
        trials = Trials("toy", ("g",), ("x",), (0.0,), lambda: 10, _noise_plus)
        seeds = spawn_seeds(5, 6)
        with open_executor(ex.address) as other:
            assert other.n_workers == 2 and other.label.startswith("tcp://127.0.0.1:")
            np.testing.assert_array_equal(run_trials(trials, seeds, other),
                                          run_trials(trials, seeds))
            assert other.map(_noise_plus, 1, []) == []


def test_no_scheduler_at_the_address() -> None:
    pytest.importorskip("distributed", reason="dask.distributed is not installed ([dask])")
    import socket

    with socket.socket() as sock:  # a port nobody listens on
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    with pytest.raises(OSError, match=f"no dask scheduler answers at tcp://127.0.0.1:{port}"), \
            open_executor(f"tcp://127.0.0.1:{port}", connect_timeout=1.0):
        pass
