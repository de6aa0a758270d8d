"""Trajectories, closed-loop simulation, energy identity along motion, noise and SNR."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

from robid.robots import OneR, Pendulum, TwoR
from robid.simulate import PD, ComputedTorquePID, add_noise, pole_placement_gains, simulate, snr
from robid.trajectories import (
    FourierTrajectory,
    QuinticViaPoints,
    excitation_cost,
    optimize_fourier,
)


def test_pole_placement_reproduces_appendix_gains():
    assert pole_placement_gains(1.0) == pytest.approx((49.0, 31.6, 30.0))
    assert pole_placement_gains(10.0) == pytest.approx((580.0, 46.0, 3000.0))
    kp, kd, ki = pole_placement_gains(3.0, 0.7, 5.0)
    # roots of s^3 + Kd s^2 + Kp s + Ki are -T and w(-xi +- j sqrt(1-xi^2))
    roots = np.sort_complex(np.roots([1.0, kd, kp, ki]))
    want = np.sort_complex(np.array([-5.0, 3 * (-0.7 + 1j * math.sqrt(0.51)),
                                     3 * (-0.7 - 1j * math.sqrt(0.51))]))
    np.testing.assert_allclose(roots, want, atol=1e-9)
    with pytest.raises(ValueError, match="w must be"):
        pole_placement_gains(-1.0)


def test_quintic_via_points_derivatives_and_rest_conditions():
    traj = QuinticViaPoints.random(6, 2, duration=5.0, seed=4)
    t = np.linspace(0, 5, 5001)
    q, qd, qdd = traj.evaluate(t)
    np.testing.assert_allclose(q[::1000], traj.points, atol=1e-12)
    np.testing.assert_allclose(qd[::1000], 0.0, atol=1e-12)
    np.testing.assert_allclose(qdd[::1000], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.gradient(q, t, axis=0)[1:-1], qd[1:-1],
                               atol=1e-4 * np.abs(qd).max())
    # the jerk jumps at the via-points: compare away from them
    away = np.min(np.abs(t[:, None] - traj.times[None, :]), axis=1) > 2.5e-3
    np.testing.assert_allclose(np.gradient(qd, t, axis=0)[away], qdd[away],
                               atol=1e-4 * np.abs(qdd).max())
    assert np.all(np.abs(traj.points) <= math.pi)
    with pytest.raises(ValueError, match="strictly increasing"):
        QuinticViaPoints(np.zeros((3, 1)), [0.0, 1.0, 1.0])


@given(st.integers(0, 1000), st.integers(1, 4))
@settings(max_examples=20, deadline=None)
def test_fourier_series_derivatives(seed, nh):
    rng = np.random.default_rng(seed)
    traj = FourierTrajectory(rng.normal(size=2), rng.normal(size=(2, nh)),
                             rng.normal(size=(2, nh)), wf=0.7)
    t = np.linspace(0, traj.duration, 20001)
    q, qd, qdd = traj.evaluate(t)
    np.testing.assert_allclose(q[0], q[-1], atol=1e-9)  # periodic
    scale = 1 + np.abs(qd).max()
    np.testing.assert_allclose(np.gradient(q, t, axis=0)[2:-2], qd[2:-2], atol=1e-5 * scale * nh**2)
    np.testing.assert_allclose(np.gradient(qd, t, axis=0)[2:-2], qdd[2:-2],
                               atol=1e-5 * (1 + np.abs(qdd).max()) * nh**2)


def test_fourier_optimization_lowers_the_criterion():
    robot = TwoR()
    res = optimize_fourier(robot, n_harmonics=2, wf=2 * math.pi / 5, fs=20.0, maxiter=150,
                           seed=1)
    assert res.cost < res.initial_cost
    t = np.arange(0, res.trajectory.duration, 1 / 20.0)
    s = np.linalg.svd(robot.regressor(*res.trajectory.evaluate(t)).reshape(-1, 8),
                      compute_uv=False)
    assert res.cond == pytest.approx(s[0] / s[-1])
    assert excitation_cost(robot, res.trajectory, t) == pytest.approx(
        s[0] / s[-1] + 1 / s[-1])


def test_computed_torque_tracks_and_records_consistent_torque():
    robot = TwoR()
    X = robot.reference_parameters
    traj = QuinticViaPoints.random(5, 2, duration=4.0, seed=2)
    data = simulate(robot, X, traj, fs=100.0, substeps=4)
    assert data.q.shape == (401, 2) and data.t[-1] == pytest.approx(4.0)
    # perfect model: the error dynamics start at rest and stay ~0 (integration error only)
    assert np.abs(data.q - data.q_ref).max() < 1e-6
    np.testing.assert_allclose(robot.torque(X, data.q, data.qd, data.qdd), data.tau,
                               atol=1e-10)
    # a wrong model leaves a tracking error that the integral action drives to zero slowly
    ctrl = ComputedTorquePID.from_poles(robot, 1.3 * X, w=10.0)
    wrong = simulate(robot, X, traj, fs=100.0, controller=ctrl)
    assert 1e-5 < np.abs(wrong.q - wrong.q_ref).max() < 0.05


def test_simulation_converges_under_step_refinement():
    robot = TwoR()
    X = robot.reference_parameters
    traj = QuinticViaPoints.random(4, 2, duration=3.0, seed=3)
    pd = PD.from_poles(robot, X, w=10.0)
    a, b, c = (simulate(robot, X, traj, fs=100.0, controller=pd, substeps=k,
                        initial_error=[0.05, -0.05]) for k in (2, 6, 18))
    # Coulomb friction (sign(qd)) makes the right-hand side discontinuous, so RK4 loses its
    # order near velocity reversals; the solution still converges
    assert np.abs(a.q - c.q).max() < 1e-3
    assert np.abs(b.q - c.q).max() < 0.5 * np.abs(a.q - c.q).max()
    # PD without feed-forward lags the reference
    assert np.abs(b.q - b.q_ref).max() > 1e-3


def test_zero_order_hold_controller():
    robot = OneR()
    X = robot.reference_parameters
    traj = QuinticViaPoints(np.array([[0.0], [1.0]]), [0.0, 2.0])
    data = simulate(robot, X, traj, fs=100.0, control_rate=1000.0)
    assert np.abs(data.q - data.q_ref).max() < 1e-3
    with pytest.raises(ValueError, match="integer multiple"):
        simulate(robot, X, traj, fs=100.0, control_rate=150.0)


@pytest.mark.parametrize("robot", [OneR(), Pendulum(), TwoR()], ids=repr)
def test_energy_identity_along_simulated_motion(robot):
    """H(t_b) - H(t_a) = int qd'(tau - tau_f) dt along a simulated closed-loop motion."""
    X = robot.reference_parameters
    traj = QuinticViaPoints.random(4, robot.n_joints, duration=3.0, seed=5, low=-1, high=1)
    pd = PD.from_poles(robot, X, w=8.0) if robot.n_joints == 2 else PD([30.0], [10.0])
    data = simulate(robot, X, traj, fs=1000.0, controller=pd, substeps=2,
                    initial_error=np.full(robot.n_joints, 0.1))
    H = robot.energy(X, data.q, data.qd)
    tau_f = robot.friction_regressor(data.qd) @ X
    power = np.einsum("sj,sj->s", data.qd, data.tau - tau_f)
    for a, b in ((0, 1000), (500, 2500), (100, 3000)):
        lhs = H[b] - H[a]
        rhs = simpson(power[a:b + 1], dx=1e-3)
        assert lhs == pytest.approx(rhs, rel=1e-4, abs=1e-6 * np.abs(H).max())


def test_noise_hits_the_requested_snr_exactly():
    rng = np.random.default_rng(0)
    x = np.column_stack([np.sin(np.linspace(0, 9, 2000)), 3 + np.cos(np.linspace(0, 5, 2000))])
    for kind in ("amplitude", "power"):
        for dist in ("gaussian", "uniform"):
            y = add_noise(x, 30.0, kind=kind, distribution=dist, seed=rng)
            np.testing.assert_allclose(snr(x, y - x, kind), 30.0, rtol=1e-12)
    # the source's amplitude SNR of 30 dB is a much smaller noise than a power SNR of 30 dB
    ya = add_noise(x, 30.0, kind="amplitude", seed=1) - x
    yp = add_noise(x, 30.0, kind="power", seed=1) - x
    assert np.std(ya) < 0.1 * np.std(yp)
    with pytest.raises(ValueError, match="kind"):
        add_noise(x, 30.0, kind="rms")


def test_simulation_data_with_noise():
    robot = OneR()
    traj = QuinticViaPoints(np.array([[0.0], [1.0], [-1.0]]), [0.0, 1.0, 2.0])
    data = simulate(robot, robot.reference_parameters, traj, fs=100.0)
    noisy = data.with_noise(30.0, seed=3)
    np.testing.assert_allclose(snr(data.q, noisy.q - data.q), 30.0)
    np.testing.assert_allclose(snr(data.tau, noisy.tau - data.tau), 30.0)
    assert noisy.qd is data.qd


def test_simulate_rejects_a_trajectory_of_the_wrong_size():
    traj = QuinticViaPoints.random(3, 1, duration=1.0)
    with pytest.raises(ValueError, match="trajectory has 1 joints but the robot has 2"):
        simulate(TwoR(), TwoR().reference_parameters, traj)
