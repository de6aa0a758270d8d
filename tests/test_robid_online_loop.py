"""Digital closed loop: backward differences, SNR calibration, gains, plant changes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robid.online.loop import BackwardDifference, noise_std_for_snr, pid_gains, run_closed_loop
from robid.robots import OneR
from robid.simulate import snr
from robid.trajectories import QuinticViaPoints


@settings(max_examples=30, deadline=None)
@given(a=st.floats(-5, 5), b=st.floats(-5, 5), c=st.floats(-5, 5))
def test_backward_differences_exactness(a: float, b: float, c: float) -> None:
    fs = 100.0
    t = np.arange(6) / fs
    one, two = BackwardDifference(fs, 1), BackwardDifference(fs, 2)
    for tk in t:                       # one-step: exact on lines
        v1 = one(np.array([a + b * tk]))
    assert v1[0] == pytest.approx(b, abs=1e-9)
    for tk in t:                       # two-step: exact on quadratics
        v2 = two(np.array([a + b * tk + c * tk**2]))
    assert v2[0] == pytest.approx(b + 2 * c * t[-1], abs=1e-8)


def test_noise_std_matches_the_snr_definitions() -> None:
    rng = np.random.default_rng(0)
    x = np.column_stack([np.sin(np.linspace(0, 20, 200_000)), 3 + np.zeros(200_000)])
    for kind in ("amplitude", "power"):
        sd = noise_std_for_snr(x, 30.0, kind)
        w = rng.standard_normal(x.shape) * sd
        np.testing.assert_allclose(snr(x, w, kind), 30.0, atol=0.05)
    with pytest.raises(ValueError, match="kind"):
        noise_std_for_snr(x, 30.0, "rms")


def test_pid_gains_of_appendix_a4() -> None:
    kp, kd, ki = pid_gains([1.0, 10.0])
    np.testing.assert_allclose(kp, [49.0, 580.0])
    np.testing.assert_allclose(kd, [31.6, 46.0])
    np.testing.assert_allclose(ki, [30.0, 3000.0])
    kp, kd, ki = pid_gains([20.0, 20.0])
    np.testing.assert_allclose([kp[0], kd[0], ki[0]], [1360.0, 62.0, 12000.0])


class _Hold:
    """Constant torque, records what it is told."""

    def __init__(self, u: float) -> None:
        self.u = u
        self.seen: list[float] = []

    def control(self, k, t, q_meas, ref):  # type: ignore[no-untyped-def]
        return np.array([self.u])

    def observe_torque(self, k, tau_meas):  # type: ignore[no-untyped-def]
        self.seen.append(float(tau_meas[0]))


def test_open_loop_motion_matches_the_analytic_solution_and_plant_changes() -> None:
    """1R without friction under constant torque: q = q0 + u t^2 / (2 ZZ)."""
    robot = OneR()
    X = np.array([2.0, 0.0, 0.0])
    traj = QuinticViaPoints(np.array([[0.3], [0.3]]), np.array([0.0, 1.0]))
    run = run_closed_loop(robot, X, _Hold(1.0), traj, 100.0, 1.0)
    np.testing.assert_allclose(run.q[:, 0], 0.3 + run.t**2 / 4.0, atol=1e-12)
    # inertia halves at t = 0.5 s: acceleration doubles from then on
    run2 = run_closed_loop(robot, lambda t: X if t < 0.5 else X * 0.5, _Hold(1.0), traj,
                           100.0, 1.0)
    np.testing.assert_allclose(run2.qdd[:50, 0], 0.5)
    np.testing.assert_allclose(run2.qdd[50:, 0], 1.0)
    c = _Hold(1.0)
    run3 = run_closed_loop(robot, X, c, traj, 100.0, 1.0, tau_noise=[0.1], q_noise=[0.0])
    np.testing.assert_allclose(c.seen, run3.tau_meas[:, 0])
    assert np.std(run3.tau_meas - run3.tau) == pytest.approx(0.1, rel=0.3)
    with pytest.raises(ValueError, match="q_noise"):
        run_closed_loop(robot, X, _Hold(1.0), traj, 100.0, 1.0, q_noise=[-1.0])


def test_docstring_examples() -> None:
    import doctest
    import importlib

    for name in ("robid.online.loop", "robid.online.simplified", "robid.robots.serial"):
        result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
        assert result.failed == 0 and result.attempted > 0, name
