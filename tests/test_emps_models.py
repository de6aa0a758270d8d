"""EMPS robot models: regressors against the written-out equations, energy theorem, recovery."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from robid.lsq import solve
from robid.robots.base import RobotModel
from robid.robots.emps import PUBLISHED_PARAMETERS, EMPSMotorOnly, EMPSRigid

finite = st.floats(-5.0, 5.0, allow_nan=False)


@given(q=finite, qd=finite, qdd=finite)
def test_rigid_force_is_the_written_model(q: float, qd: float, qdd: float) -> None:
    M, Fv, Fc, OF = 95.1, 203.5, 20.4, -3.16
    robot = EMPSRigid()
    assert isinstance(robot, RobotModel)
    F = robot.torque([M, Fv, Fc, OF], [q], [qd], [qdd])[0, 0]
    assert F == pytest.approx(M * qdd + Fv * qd + Fc * np.sign(qd) + OF, abs=1e-9)


@given(qd=finite, qdd=finite)
def test_asymmetric_force_is_the_written_model(qd: float, qdd: float) -> None:
    M, fvp, fvn, fcp, fcn = 90.0, 200.0, 210.0, 17.0, 24.0
    robot = EMPSRigid(asymmetric=True)
    F = robot.torque([M, fvp, fvn, fcp, fcn], [0.0], [qd], [qdd])[0, 0]
    friction = (fvp * qd + fcp) if qd > 0 else ((fvn * qd - fcn) if qd < 0 else 0.0)
    assert F == pytest.approx(M * qdd + friction, abs=1e-9)


def test_parameters_and_reference() -> None:
    assert EMPSRigid().parameter_names == ("M", "Fv", "Fc", "OF")
    assert EMPSRigid(offset=False).parameter_names == ("M", "Fv", "Fc")
    asym = EMPSRigid(asymmetric=True)
    assert asym.parameter_names == ("M", "Fv_pos", "Fv_neg", "Fc_pos", "Fc_neg")
    np.testing.assert_allclose(EMPSRigid().reference_parameters,
                               [PUBLISHED_PARAMETERS[k] for k in ("M", "Fv", "Fc", "OF")])
    eq = asym.symmetric_equivalent(asym.reference_parameters)
    assert eq["Fc"] == pytest.approx(PUBLISHED_PARAMETERS["Fc"])
    assert eq["OF"] == pytest.approx(PUBLISHED_PARAMETERS["OF"])
    with pytest.raises(ValueError, match="offset=True with asymmetric=True"):
        EMPSRigid(asymmetric=True, offset=True)
    with pytest.raises(ValueError, match="symmetric_equivalent applies"):
        EMPSRigid().symmetric_equivalent([1, 2, 3, 4])


def test_asymmetric_offset_would_be_rank_deficient() -> None:
    """The reason the asymmetric model has no offset: its column is a sum of two others."""
    from robid.lsq import IdentifiabilityError

    rng = np.random.default_rng(3)
    qd = rng.uniform(-1, 1, 300)
    D = EMPSRigid(asymmetric=True).regressor(np.zeros(300), qd, rng.normal(size=300))[:, 0, :]
    W = np.column_stack([D, np.ones(300)])
    with pytest.raises(IdentifiabilityError, match="cannot be identified"):
        solve(W, rng.normal(size=300), ["M", "Fv+", "Fv-", "Fc+", "Fc-", "OF"])


def test_energy_theorem() -> None:
    """dH/dt = qd (F - F_friction) on a smooth motion, with H = h(q, qd) X."""
    robot = EMPSRigid()
    X = robot.reference_parameters
    t = np.linspace(0, 2, 20001)
    q = 0.1 * np.sin(3 * t)
    qd = 0.3 * np.cos(3 * t)
    qdd = -0.9 * np.sin(3 * t)
    F = robot.torque(X, q, qd, qdd)[:, 0]
    Ff = (robot.friction_regressor(qd) @ X)[:, 0]
    H = robot.energy(X, q, qd)
    dH = np.gradient(H, t)
    np.testing.assert_allclose(dH[1:-1], (qd * (F - Ff))[1:-1], atol=1e-5 * np.abs(dH).max())
    assert list(robot.energy_parameters) == [True, False, False, False]
    assert list(robot.friction_parameters) == [False, True, True, True]


def test_direct_dynamics_inverts_the_model() -> None:
    robot = EMPSRigid()
    X = robot.reference_parameters
    rng = np.random.default_rng(0)
    qd = rng.uniform(-0.5, 0.5, 50)
    qdd = rng.normal(size=50)
    F = robot.torque(X, np.zeros(50), qd, qdd)
    np.testing.assert_allclose(robot.acceleration(X, np.zeros(50), qd, F)[:, 0], qdd,
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("asymmetric", [False, True])
def test_least_squares_recovers_parameters(asymmetric: bool) -> None:
    robot = EMPSRigid(asymmetric=asymmetric)
    X = np.array([95.0, 200.0, 20.0, -3.0]) if not asymmetric else np.array(
        [95.0, 190.0, 215.0, 18.0, 23.0])
    rng = np.random.default_rng(7)
    qd = rng.uniform(-0.3, 0.3, 500)
    qdd = rng.normal(size=500)
    D = robot.regressor(np.zeros(500), qd, qdd)[:, 0, :]
    res = solve(D, D @ X, robot.parameter_names)
    np.testing.assert_allclose(res.estimates, X, rtol=1e-10)


def test_motor_only_recovery_inverts_the_definitions() -> None:
    """o1..o7 built from physical values by (3.33) give them back by (3.34)-(3.36)."""
    ZZ1, ZZ2, Fv1, Fs1, K12, Foff = 68.0, 38.4, 191.1, 19.4, 8.37e5, -5.84
    o = [ZZ2 / K12, ZZ1 * ZZ2 / K12, ZZ2 * Fv1 / K12, ZZ1 + ZZ2, Fv1, Fs1, Foff]
    p = EMPSMotorOnly.physical_parameters(o)
    assert (p.ZZ1, p.ZZ2, p.Fv1, p.Fs1, p.K12, p.Foff) == pytest.approx(
        (ZZ1, ZZ2, Fv1, Fs1, K12, Foff), rel=1e-12)
    with pytest.raises(ValueError, match="7 parameters"):
        EMPSMotorOnly.physical_parameters([1.0, 2.0])


def test_motor_only_model_holds_on_a_simulated_two_mass_system() -> None:
    """The (3.33) regression is exact on an analytic motion of the flexible model (3.29)-(3.30).

    Choose the load motion ``q12`` and the deflection from (3.30); the motor position is
    ``q1 = q12 - q2`` and the force follows from (3.29); then ``F = D2 X2`` must hold.
    """
    ZZ1, ZZ2, Fv1, Fs1, K12, Foff = 60.0, 35.0, 190.0, 19.0, 8.0e5, -5.0
    w = 2 * np.pi * 1.3
    t = np.linspace(0.05, 1.0, 400)
    # load position q12 = sin(w t) + 10 t (q' > 0); q2 = -ZZ2 q12'' / K12, q1 = q12 - q2
    d = [np.sin(w * t) + 10 * t, w * np.cos(w * t) + 10, -w**2 * np.sin(w * t),
         -w**3 * np.cos(w * t), w**4 * np.sin(w * t), w**5 * np.cos(w * t),
         -w**6 * np.sin(w * t)]
    q2 = [-ZZ2 / K12 * d[k + 2] for k in range(5)]
    q1 = [d[k] - q2[k] for k in range(5)]  # q1 and its derivatives 0..4
    F = ZZ1 * q1[2] + Fv1 * q1[1] + Fs1 * np.sign(q1[1]) - K12 * q2[0] + Foff
    dF = ZZ1 * q1[3] + Fv1 * q1[2] - K12 * q2[1]
    ddF = ZZ1 * q1[4] + Fv1 * q1[3] - K12 * q2[2]
    assert np.all(np.abs(np.diff(np.sign(q1[1]))) == 0)  # sign constant: F is smooth
    model = EMPSMotorOnly()
    D2 = model.regressor(q1[1], q1[2], q1[3], q1[4], ddF)
    X2 = [ZZ2 / K12, ZZ1 * ZZ2 / K12, ZZ2 * Fv1 / K12, ZZ1 + ZZ2, Fv1, Fs1, Foff]
    np.testing.assert_allclose(D2 @ X2, F, rtol=1e-9)
    assert dF.shape == F.shape
