"""Payload identification (1.35)-(1.36) on the 4R of Table 2.4 (§2.3.3)."""

from __future__ import annotations

import numpy as np
import pytest

from robid.models.system import LinearSystem
from robid.online.payload import (
    PAYLOAD_DELTA,
    SOURCE_2_5,
    identify_payload,
    payload_experiment,
    payload_system,
)
from robid.simulate import SimulationData


@pytest.fixture(scope="module")
def clean() -> tuple[object, np.ndarray, SimulationData]:
    return payload_experiment(4.0, snr_db=None)


def test_payload_system_is_exact_on_the_true_regressor(clean) -> None:  # type: ignore[no-untyped-def]
    robot, X, data = clean
    Xp = X.copy()
    Xp[robot.link_columns(4)] += PAYLOAD_DELTA
    D = robot.regressor(data.q[::20], data.qd[::20], data.qdd[::20])
    W = np.transpose(D, (1, 0, 2)).reshape(-1, robot.n_parameters)
    tau = robot.torque_newton_euler(Xp, data.q[::20], data.qd[::20], data.qdd[::20])
    Y = tau.T.reshape(-1)
    sys_ = LinearSystem(W=W, Y=Y, names=robot.parameter_names, units=robot.parameter_units,
                        row_groups=np.zeros(Y.size, dtype=np.intp), t=np.zeros(Y.size),
                        model="idim")
    # the recorded torque is the applied one: D(q, qd, qdd) X_payload reproduces it
    np.testing.assert_allclose(tau, data.tau[::20], rtol=1e-9, atol=1e-8)
    red = payload_system(sys_, robot, X)
    assert red.names == tuple(f"d{p}4" for p in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX",
                                                 "MY", "MZ", "M"))
    np.testing.assert_allclose(red.solve().estimates, PAYLOAD_DELTA, rtol=1e-8, atol=1e-9)
    with pytest.raises(ValueError, match="columns"):
        payload_system(LinearSystem(W=W[:, :5], Y=Y, names=robot.parameter_names[:5],
                                    units=robot.parameter_units[:5], row_groups=red.row_groups,
                                    t=red.t, model="x"), robot, X)


def test_noise_free_payload_by_both_models(clean) -> None:  # type: ignore[no-untyped-def]
    robot, X, data = clean
    for model in ("idim", "mf-power"):
        est = identify_payload(data, robot, X, model, q_cutoff=10.0, tau_cutoff=10.0).estimates
        np.testing.assert_allclose(est, PAYLOAD_DELTA, atol=2e-3)
    with pytest.raises(ValueError, match="model must be"):
        identify_payload(data, robot, X, "energy")


def test_noisy_payload_idim_short_window(clean) -> None:  # type: ignore[no-untyped-def]
    robot, X, data = clean
    est = identify_payload(data.with_noise(30.0, seed=0), robot, X, "idim", q_cutoff=10.0,
                           tau_cutoff=10.0).estimates
    # 4 s instead of 10 s: still within the source's IDIM-OLS accuracy (max 0.020)
    assert np.max(np.abs(est - PAYLOAD_DELTA)) < 0.02


def test_source_table_values() -> None:
    assert all(len(v) == 10 for v in SOURCE_2_5.values())
    assert SOURCE_2_5["IDIM-OLS"][-1] == 1.9862


@pytest.mark.slow
def test_full_payload_study() -> None:
    from robid.online.studies import ONLINE_STUDIES

    r = ONLINE_STUDIES["payload-4r"].run(quick=False)
    cases = r["cases"]
    # matched filters: both models better than every column of Table 2.5 (max 0.0199)
    assert cases["IDIM-OLS, matched filters (q and tau 10 Hz)"]["max_abs_error"] < 0.02
    assert cases["MF + power, matched filters (q and tau 10 Hz)"]["max_abs_error"] < 0.02


def test_loaded_robot_stays_positive_definite() -> None:
    """The source's Delta X inertia tensor is indefinite (eigenvalue -0.115), but the
    loaded 4R's joint-space inertia stays positive definite, so the simulation is sound."""
    from robid.robots.serial import four_r

    d = PAYLOAD_DELTA
    I = np.array([[d[0], d[1], d[2]], [d[1], d[3], d[4]], [d[2], d[4], d[5]]])  # noqa: E741
    assert np.linalg.eigvalsh(I)[0] < -0.1
    robot = four_r()
    X = robot.reference_parameters
    X[robot.link_columns(4)] += PAYLOAD_DELTA
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (500, 4))
    assert np.linalg.eigvalsh(robot.inertia_matrix(X, q)).min() > 0.01
