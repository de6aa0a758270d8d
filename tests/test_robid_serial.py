"""General serial chain (modified DH) vs the closed-form 2R, energy functions and the
energy theorem, and the fast Newton–Euler path vs the regressor."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robid.robots import TwoR
from robid.robots.serial import DHRow, SerialChain, four_r

L = 0.7


def _two_r_chain_and_map() -> tuple[SerialChain, np.ndarray, np.ndarray]:
    chain = SerialChain([DHRow(0.0, 0.0), DHRow(0.0, L)])
    rng = np.random.default_rng(3)
    Xs = rng.uniform(0.05, 1.0, chain.n_parameters)
    p = dict(zip(chain.parameter_names, Xs, strict=True))
    Xb = np.array([p["ZZ1"] + p["M2"] * L**2, p["ZZ2"], L * p["MX2"], L * p["MY2"],
                   p["Fv1"], p["Fs1"], p["Fv2"], p["Fs2"]])
    return chain, Xs, Xb


def test_two_r_chain_equals_closed_form_two_r() -> None:
    chain, Xs, Xb = _two_r_chain_and_map()
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-3, 3, (50, 2)) for _ in range(3))
    np.testing.assert_allclose(chain.torque(Xs, q, qd, qdd), TwoR().torque(Xb, q, qd, qdd),
                               rtol=1e-12, atol=1e-12)
    # vertical joint axes: gravity only adds the constant potential g (MZ1 + MZ2)
    p = dict(zip(chain.parameter_names, Xs, strict=True))
    np.testing.assert_allclose(chain.energy(Xs, q, qd) - 9.81 * (p["MZ1"] + p["MZ2"]),
                               TwoR().energy(Xb, q, qd), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(chain.inertia_matrix(Xs, q), TwoR().inertia_matrix(Xb, q),
                               rtol=1e-12, atol=1e-12)


def test_newton_euler_equals_regressor_and_kinetic_energy_matches_inertia() -> None:
    robot = four_r()
    X = robot.reference_parameters
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-2, 2, (20, 4)) for _ in range(3))
    np.testing.assert_allclose(robot.torque_newton_euler(X, q, qd, qdd),
                               robot.regressor(q, qd, qdd) @ X, rtol=1e-11, atol=1e-11)
    # kinetic energy from the (separately coded) energy functions = qd' M qd / 2
    nog = SerialChain(robot.table, gravity=(0.0, 0.0, 0.0))
    K = nog.energy(X, q, qd)
    M = robot.inertia_matrix(X, q)
    np.testing.assert_allclose(K, 0.5 * np.einsum("si,sij,sj->s", qd, M, qd), rtol=1e-11)
    # generic inertia matrix of the base class (from the regressor) agrees
    from robid.robots.base import RobotModel

    np.testing.assert_allclose(RobotModel.inertia_matrix(robot, X, q), M, rtol=1e-11,
                               atol=1e-12)


def test_gravity_torque_is_gradient_of_potential_energy() -> None:
    robot = four_r()
    X = robot.reference_parameters
    rng = np.random.default_rng(2)
    q = rng.uniform(-2, 2, (5, 4))
    z = np.zeros_like(q)
    g_tau = robot.torque(X, q, z, z) - robot.friction_regressor(z) @ X
    eps = 1e-6
    grad = np.empty_like(q)
    for k in range(4):
        e = np.zeros(4)
        e[k] = eps
        grad[:, k] = (robot.energy(X, q + e, z) - robot.energy(X, q - e, z)) / (2 * eps)
    np.testing.assert_allclose(g_tau, grad, rtol=1e-6, atol=1e-6)


@settings(max_examples=20, deadline=None)
@given(alpha=st.floats(-3.0, 3.0), d=st.floats(-1.0, 1.0), r=st.floats(-1.0, 1.0),
       seed=st.integers(0, 10_000))
def test_energy_theorem_for_random_chains(alpha: float, d: float, r: float, seed: int) -> None:
    """dH/dt = qd' (tau - tau_f) with qdd from the direct dynamics (any DH geometry)."""
    robot = SerialChain([DHRow(0.0, 0.0, 0.0, 0.2), DHRow(alpha, d, 0.3, r),
                         DHRow(0.5, 0.4)], armature=True)
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.1, 1.0, robot.n_parameters)
    for j in range(1, 4):  # a physically consistent inertia (diagonal dominant)
        c = robot.link_columns(j)
        X[c.start + 1], X[c.start + 2], X[c.start + 4] = 0.01, -0.02, 0.015
        X[c.start + 0] += 1.0
        X[c.start + 3] += 1.0
        X[c.start + 5] += 1.0
    q, qd = rng.uniform(-2, 2, (1, 3)), rng.uniform(-2, 2, (1, 3))
    tau = rng.uniform(-5, 5, (1, 3))
    qdd = robot.acceleration(X, q, qd, tau)
    np.testing.assert_allclose(robot.torque(X, q, qd, qdd), tau, rtol=1e-9, atol=1e-9)
    h = 1e-6
    Hp = robot.energy(X, q + h * qd + 0.5 * h * h * qdd, qd + h * qdd)
    Hm = robot.energy(X, q - h * qd + 0.5 * h * h * qdd, qd - h * qdd)
    dH = (Hp - Hm) / (2 * h)
    tau_f = robot.friction_regressor(qd) @ X
    np.testing.assert_allclose(dH, np.sum(qd * (tau - tau_f), axis=1), rtol=1e-5, atol=1e-6)


def test_parameters_and_bad_input() -> None:
    robot = four_r()
    assert robot.n_parameters == 48
    assert robot.parameter_names[30:40] == tuple(f"{p}4" for p in
                                                 ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX",
                                                  "MY", "MZ", "M"))
    assert robot.link_columns(4) == slice(30, 40)
    with pytest.raises(ValueError, match="j must be"):
        robot.link_columns(5)
    with pytest.raises(TypeError, match="DHRow"):
        SerialChain([])
    with pytest.raises(ValueError, match="gravity"):
        SerialChain([DHRow()], gravity=(0.0, 1.0))
    with pytest.raises(ValueError, match="alpha must be finite"):
        DHRow(alpha=float("nan"))
    with pytest.raises(ValueError, match="q must have shape"):
        robot.regressor(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))


def test_scalar_fast_path_equals_batched_path() -> None:
    robot = SerialChain(four_r().table, armature=True)
    rng = np.random.default_rng(7)
    X = rng.uniform(0.1, 1.0, robot.n_parameters)
    q, qd, qdd = (rng.uniform(-2, 2, (3, 4)) for _ in range(3))
    batched = robot.torque_newton_euler(X, q, qd, qdd)
    single = np.vstack([robot.torque_newton_euler(X, q[i:i + 1], qd[i:i + 1], qdd[i:i + 1])
                        for i in range(3)])
    np.testing.assert_allclose(single, batched, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(batched, robot.regressor(q, qd, qdd) @ X, rtol=1e-11)
    a = np.vstack([robot.acceleration(X, q[i:i + 1], qd[i:i + 1], qdd[i:i + 1])
                   for i in range(3)])
    np.testing.assert_allclose(a, robot.acceleration(X, q, qd, qdd), rtol=1e-9, atol=1e-10)


@settings(max_examples=30, deadline=None)
@given(q=st.lists(st.floats(-np.pi, np.pi), min_size=4, max_size=4))
def test_four_r_inertia_is_symmetric_positive_definite(q: list[float]) -> None:
    robot = four_r()
    M = robot.inertia_matrix(robot.reference_parameters, np.array([q]))[0]
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
