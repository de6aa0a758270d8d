"""§3.4 IDIM with iterative learning and computed-torque PID (causal Jacobi filters)."""

from __future__ import annotations

import numpy as np
import pytest

from jacobidiff import CausalJacobi
from jacobidiff.designs import optimal_xi
from robid.online.iterative import IterativeIDIMController, causal_jacobi_filters
from robid.online.studies import iterative_run
from robid.robots import TwoR


def test_source_delays_and_q2_equivalence() -> None:
    f = causal_jacobi_filters(1000.0)
    assert f.acceleration is not None
    delays = [f.position.delay, f.velocity.delay, f.acceleration.delay]
    # the source quotes 0.035 / 0.183 / 0.339 s (SPEC §2 errata: q = 1 at the optimal xi)
    np.testing.assert_allclose(delays, [0.035, 0.183, 0.339], atol=1.5e-3)
    # "q = 2" at xi = smallest root of P_2 is the same filter: the i = 2 term vanishes
    for n, T in ((0, 0.1), (1, 0.5), (2, 0.9)):
        xi = optimal_xi(n, 0.94, 0.0, 1)
        a = CausalJacobi(n, 0.94, 0.0, 1, T=T).fir(1000.0, "trapezoidal").taps
        b = CausalJacobi(n, 0.94, 0.0, 2, T=T, xi=xi).fir(1000.0, "trapezoidal").taps
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.max(np.abs(a)))


def test_controller_with_true_model_tracks_like_computed_torque() -> None:
    """With X_hat = X and no identification, the error obeys the PID error dynamics."""
    from robid.online.loop import pid_gains, run_closed_loop
    from robid.trajectories import QuinticViaPoints

    robot = TwoR()
    X = robot.reference_parameters
    kp, kd, ki = pid_gains([10.0, 10.0])
    ctrl = IterativeIDIMController(robot, X, kp, kd, ki, causal_jacobi_filters(1000.0),
                                   period=100.0)
    traj = QuinticViaPoints.random(4, 2, duration=3.0, low=-1, high=1, seed=2)
    run = run_closed_loop(robot, X, ctrl, traj, 1000.0, 3.0)
    assert ctrl.records == []
    assert run.max_tracking_error() < 2e-3


def test_iterative_idim_reduced_run() -> None:
    run, ctrl = iterative_run(9.0, jump=False)
    X = TwoR().reference_parameters
    # first identification when 4.5 s + the 0.9 s filter history exist: t = 6 s
    assert [r.t for r in ctrl.records] == [6.0, 9.0]
    assert all(r.accepted for r in ctrl.records)
    # source: after 6 s the tracking error stays below 0.02 rad
    assert run.max_tracking_error(6.0) < 0.02
    err = 100 * (ctrl.records[-1].estimate - X) / X
    # inertial parameters ZZ1R, ZZ2, LMX2 within 5 % (measured 1.5 / 2.3 / 2.4 %); LMY2 and
    # the frictions are NOT within the source's 5 % (see docs/online.md)
    assert np.all(np.abs(err[:3]) < 5.0)


def test_bad_input() -> None:
    robot = TwoR()
    f = causal_jacobi_filters(1000.0)
    with pytest.raises(ValueError, match="period"):
        IterativeIDIMController(robot, np.zeros(8), 1, 1, 1, f, period=0.0)
    with pytest.raises(ValueError, match="lsq"):
        IterativeIDIMController(robot, np.zeros(8), 1, 1, 1, f, lsq="lsmr")
    with pytest.raises(ValueError, match="min_speed"):
        IterativeIDIMController(robot, np.zeros(8), 1, 1, 1, f, min_speed=-1.0)
    with pytest.raises(ValueError, match="X must have shape"):
        IterativeIDIMController(robot, np.zeros(3), 1, 1, 1, f)


@pytest.mark.slow
def test_abrupt_inertia_change_is_tracked_within_one_window() -> None:
    run, ctrl = iterative_run(18.0, jump=True)
    rec = {r.t: r for r in ctrl.records}
    # the first window entirely after the change at 9 s is the one solved at 15 s
    assert rec[15.0].t_first > 9.0
    assert abs(rec[15.0].estimate[0] - 8.0) / 8.0 < 0.05
    assert abs(rec[18.0].estimate[0] - 8.0) / 8.0 < 0.05
    assert run.max_tracking_error(15.0) < 0.02


def test_online_studies_registry_and_json() -> None:
    import json

    from robid.online.studies import ONLINE_STUDIES
    from robid.study import Study

    assert set(ONLINE_STUDIES) == {"online-iterative", "online-simplified", "payload-4r",
                                   "didim"}
    assert all(isinstance(s, Study) and s.name == n for n, s in ONLINE_STUDIES.items())
    r = ONLINE_STUDIES["online-iterative"].run(quick=True)
    assert r["quick"] and r["study"] == "online-iterative"
    json.dumps(r, allow_nan=False)
    text = ONLINE_STUDIES["online-iterative"].render(r)
    assert "max |e| after 6 s" in text and "ZZ1R" in text
