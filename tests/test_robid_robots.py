"""Robot models against an independent symbolic (sympy) Lagrangian derivation."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from robid.robots import OneR, Pendulum, RobotModel, TwoR, parameter_vector
from robid.robots.base import RobotModel as Base


def _lagrange_torques(L, qs, qds, qdds, t):
    """tau_i = d/dt dL/dqd_i - dL/dq_i with q(t) symbolic functions, then substituted."""
    funcs = [sp.Function(f"x{i}")(t) for i in range(len(qs))]
    sub = {}
    for q, qd, f in zip(qs, qds, funcs, strict=True):
        sub[q] = f
        sub[qd] = sp.diff(f, t)
    Lt = L.subs(sub)
    out = []
    for f in funcs:
        expr = sp.diff(sp.diff(Lt, sp.diff(f, t)), t) - sp.diff(Lt, f)
        out.append(expr)
    back = {}
    for f, qd, qdd in zip(funcs, qds, qdds, strict=True):
        back[sp.diff(f, t, 2)] = qdd
        back[sp.diff(f, t)] = qd
    res = []
    for e in out:
        e = e.subs({k: v for k, v in back.items() if k.is_Derivative and
                    k.derivative_count == 2})
        e = e.subs({k: v for k, v in back.items() if k.derivative_count == 1})
        e = e.subs({f: q for f, q in zip(funcs, qs, strict=True)})
        res.append(sp.simplify(e))
    return res


@pytest.fixture(scope="module")
def two_r_symbolic():
    t = sp.symbols("t")
    q1, q2, d1, d2, a1, a2 = sp.symbols("q1 q2 d1 d2 a1 a2")
    ZZ1R, ZZ2, LMX2, LMY2, Fv1, Fs1, Fv2, Fs2 = sp.symbols("ZZ1R ZZ2 LMX2 LMY2 Fv1 Fs1 Fv2 Fs2")
    # kinetic energy (1.5) of the source, written independently of robid's code
    E = (sp.Rational(1, 2) * ZZ2 * (d1 + d2) ** 2 + sp.Rational(1, 2) * ZZ1R * d1**2
         + LMX2 * d1 * sp.cos(q2) * (d1 + d2) - LMY2 * d1 * sp.sin(q2) * (d1 + d2))
    taus = _lagrange_torques(E, [q1, q2], [d1, d2], [a1, a2], t)
    taus[0] += Fv1 * d1 + Fs1 * sp.sign(d1)
    taus[1] += Fv2 * d2 + Fs2 * sp.sign(d2)
    syms = (q1, q2, d1, d2, a1, a2, ZZ1R, ZZ2, LMX2, LMY2, Fv1, Fs1, Fv2, Fs2)
    return sp.lambdify(syms, taus, "numpy"), sp.lambdify(syms[:4] + syms[6:], E, "numpy")


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_two_r_regressor_matches_sympy_lagrangian(two_r_symbolic, seed):
    tau_fn, energy_fn = two_r_symbolic
    rng = np.random.default_rng(seed)
    robot = TwoR()
    X = rng.uniform(0.01, 4.0, 8)
    q, qd, qdd = (rng.uniform(-3, 3, (1, 2)) for _ in range(3))
    tau = robot.torque(X, q, qd, qdd)[0]
    ref = tau_fn(*q[0], *qd[0], *qdd[0], *X)
    np.testing.assert_allclose(tau, np.array(ref, dtype=float), rtol=1e-10, atol=1e-10)
    assert robot.energy(X, q, qd)[0] == pytest.approx(energy_fn(*q[0], *qd[0], *X), rel=1e-12)


def test_two_r_offsets_and_masks():
    robot = TwoR(offsets=True)
    assert robot.parameter_names[-2:] == ("Toff1", "Toff2")
    X = robot.reference_parameters
    zero = np.zeros((1, 2))
    # at rest with zero acceleration only the offsets (sign(0) = 0) remain
    np.testing.assert_allclose(robot.torque(X, np.ones((1, 2)), zero, zero), [[0.05, -0.02]])
    assert robot.energy_parameters.tolist() == [True] * 4 + [False] * 6
    assert robot.friction_parameters.tolist() == [False] * 4 + [True] * 6


@pytest.mark.parametrize("robot", [OneR(), OneR(offset=True), Pendulum(), TwoR(),
                                   TwoR(offsets=True)], ids=repr)
def test_direct_dynamics_inverts_inverse_dynamics(robot: RobotModel):
    rng = np.random.default_rng(1)
    X = robot.reference_parameters
    q, qd, qdd = (rng.uniform(-2, 2, (9, robot.n_joints)) for _ in range(3))
    tau = robot.torque(X, q, qd, qdd)
    np.testing.assert_allclose(robot.acceleration(X, q, qd, tau), qdd, rtol=1e-10, atol=1e-10)
    # the generic implementation of the base class agrees with any override
    np.testing.assert_allclose(Base.acceleration(robot, X, q, qd, tau), qdd, atol=1e-10)
    M = robot.inertia_matrix(X, q)
    np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-14)
    # kinetic energy = qd' M qd / 2 for the robots without potential energy
    if not isinstance(robot, Pendulum):
        E = 0.5 * np.einsum("si,sij,sj->s", qd, M, qd)
        np.testing.assert_allclose(robot.energy(X, q, qd), E, rtol=1e-12)


def test_regressor_is_rigid_body_plus_friction_columns():
    rng = np.random.default_rng(2)
    for robot in (OneR(offset=True), Pendulum(), TwoR(offsets=True)):
        q, qd, qdd = (rng.uniform(-2, 2, (5, robot.n_joints)) for _ in range(3))
        D = robot.regressor(q, qd, qdd)
        F = robot.friction_regressor(qd)
        fr = robot.friction_parameters
        np.testing.assert_array_equal(D[..., fr], F[..., fr])
        assert not np.any(F[..., ~fr])


def test_one_joint_models_against_sympy():
    t = sp.symbols("t")
    q, d, a, ZZ, Fv, MX = sp.symbols("q d a ZZ Fv MX")
    L = sp.Rational(1, 2) * ZZ * d**2 + MX * sp.cos(q)  # potential -MX cos q
    (tau,) = _lagrange_torques(L, [q], [d], [a], t)
    fn = sp.lambdify((q, d, a, ZZ, Fv, MX), tau + Fv * d, "numpy")
    rng = np.random.default_rng(3)
    p = Pendulum()
    for _ in range(5):
        s = rng.uniform(-3, 3, 3)
        X = rng.uniform(0.1, 3, 3)
        assert p.torque(X, s[:1], s[1:2], s[2:])[0, 0] == pytest.approx(fn(*s, *X))
    np.testing.assert_allclose(Pendulum.normalized(p.reference_parameters), [2.0, 3.0, 1.5])
    r = OneR()
    assert r.torque([3.0, 0.4, 0.5], [0.0], [-2.0], [1.0])[0, 0] == pytest.approx(
        3.0 - 0.8 - 0.5)


def test_bad_shapes_and_parameter_vector():
    robot = TwoR()
    with pytest.raises(ValueError, match="shape"):
        robot.regressor(np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="X must have shape"):
        robot.torque(np.zeros(3), np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)))
    X = parameter_vector(robot, dict(zip(robot.parameter_names, range(1, 9), strict=True)))
    assert X.tolist() == list(map(float, range(1, 9)))
    with pytest.raises(ValueError, match="missing"):
        parameter_vector(robot, {"ZZ1R": 1.0})
    with pytest.raises(KeyError, match="no parameter"):
        robot.parameter_index("M2")
