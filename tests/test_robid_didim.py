"""§1.4 DIDIM: closed-loop output-error identification from the torque only."""

from __future__ import annotations

import numpy as np
import pytest

from robid.online.didim import identify_didim
from robid.online.loop import pid_gains
from robid.robots import TwoR
from robid.simulate import ComputedTorquePID, simulate
from robid.trajectories import QuinticViaPoints


def _setup(duration: float = 8.0) -> tuple[TwoR, np.ndarray, QuinticViaPoints, object]:
    robot = TwoR()
    X = robot.reference_parameters
    traj = QuinticViaPoints.random(6, 2, duration=duration, seed=0)
    kp, kd, ki = pid_gains([10.0, 10.0])

    def factory() -> ComputedTorquePID:
        return ComputedTorquePID(robot, 0.8 * X, kp, kd, ki)  # type: ignore[arg-type]

    return robot, X, traj, factory


def test_noise_free_didim_recovers_the_parameters() -> None:
    robot, X, traj, factory = _setup(5.0)
    data = simulate(robot, X, traj, fs=100.0, controller=factory())  # type: ignore[operator]
    res = identify_didim(robot, data.tau, traj, 100.0, factory, 0.5 * X,  # type: ignore[arg-type]
                residual_tol=1e-9, step_tol=1e-9)
    assert res.converged
    # same simulator for the experiment and the model: the fixed point is X itself
    np.testing.assert_allclose(res.estimates, X, rtol=1e-6)
    r = [it.residual_norm for it in res.iterations]
    assert r[-1] < 1e-6 * r[0]
    assert res.iterations[0].step_norm > 0.5          # first step from 0.5 X is large


def test_stopping_rule_and_max_iterations() -> None:
    robot, X, traj, factory = _setup(4.0)
    data = simulate(robot, X, traj, fs=100.0, controller=factory())  # type: ignore[operator]
    res = identify_didim(robot, data.tau, traj, 100.0, factory, 0.5 * X,  # type: ignore[arg-type]
                max_iterations=1)
    assert not res.converged and res.n_iterations == 1
    assert "max_iterations" in res.reason


def test_didim_vs_idim_at_30db_reduced() -> None:
    from robid.online.studies import didim_experiment

    r = didim_experiment(quick=True)
    didim_err = np.abs(r["didim_error_percent"])
    idim_err = np.abs(r["idim_error_percent"])
    assert r["converged"]
    # measured: DIDIM max 3.1 % (Fv2), IDIM-OLS max 31.8 % (LMY2) on the same noisy data
    assert didim_err.max() < 5.0
    assert np.linalg.norm(didim_err) < np.linalg.norm(idim_err)


def test_bad_input() -> None:
    robot, X, traj, factory = _setup(4.0)
    with pytest.raises(ValueError, match="tau_measured must have shape"):
        identify_didim(robot, np.zeros((10, 3)), traj, 100.0, factory, X)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="max_iterations"):
        identify_didim(robot, np.zeros((10, 2)), traj, 100.0, factory, X,  # type: ignore[arg-type]
              max_iterations=0)
    with pytest.raises(ValueError, match="skip"):
        identify_didim(robot, np.zeros((10, 2)), traj, 100.0, factory, X,  # type: ignore[arg-type]
              skip=1.0)


@pytest.mark.slow
def test_full_didim_study() -> None:
    from robid.online.studies import ONLINE_STUDIES

    r = ONLINE_STUDIES["didim"].run(quick=False)
    assert r["converged"]
    assert np.max(np.abs(r["didim_error_percent"])) < 5.0
