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
    # first identification once 4.5 s of measurements exist, then every 3 s
    assert [r.t for r in ctrl.records] == [4.5, 7.5]
    assert all(r.accepted for r in ctrl.records)
    # source: after 6 s the tracking error stays below 0.02 rad (measured 0.008)
    assert run.max_tracking_error(6.0) < 0.02
    # every parameter within 5 % at every solve (measured <= 2.0 %)
    for r in ctrl.records:
        assert np.all(np.abs(100 * (r.estimate - X) / X) < 5.0), r.t


def test_source_filters_cannot_meet_5_percent_even_without_a_loop() -> None:
    """The source's 0.1/0.5/0.9 s filters are biased beyond 5 % on the reference itself."""
    from robid.online.studies import filter_bias

    source = np.array(filter_bias("source", 9.0))
    ours = np.array(filter_bias("accurate", 9.0))
    assert source.max() > 100.0          # LMY2, Fv1: hundreds of percent
    assert ours.max() < 1.0


def test_held_torque_alignment_removes_the_half_sample_bias() -> None:
    """A held command sampled at t_k is the staircase on [t_k, t_k + Ts): shift Ts/2."""
    from dataclasses import replace

    from robid.models.idim import idim_system
    from robid.models.processing import HeldInput, estimate_states
    from robid.online.iterative import friction_rows
    from robid.online.loop import MeasuredRun

    run, _ = iterative_run(9.0, jump=False)
    X = TwoR().reference_parameters
    fset = causal_jacobi_filters(1000.0, q=3, windows=(0.05, 0.1, 0.15))
    sel = (run.t >= 5.0) & (run.t < 9.0)       # after the first update's transient
    data = run.measured()
    part = MeasuredRun(data.t[sel], data.q[sel], data.tau[sel])
    worst = {}
    for held in (False, True):
        f = replace(fset, torque=HeldInput(fset.position)) if held else fset
        sys_ = idim_system(part, TwoR(), f, decimation=1)
        keep = friction_rows(estimate_states(part, f).qd, 1000.0, guard=0.15).T.reshape(-1)
        est = np.linalg.lstsq(sys_.W[keep], sys_.Y[keep], rcond=None)[0]
        worst[held] = float(np.max(np.abs(100 * (est - X) / X)))
    assert worst[False] > 10.0 and worst[True] < 1.0, worst


def test_held_input_wrapper() -> None:
    from robid.models.processing import HeldInput

    f = CausalJacobi(0, 0.94, 0.0, 1, T=0.1).fir(1000.0)
    h = HeldInput(f)
    assert h.fs == f.fs and h.order == 0 and h.ntaps == f.ntaps
    assert h.delay == pytest.approx(f.delay - 0.0005, abs=1e-15)
    x = np.sin(np.arange(300) / 50.0)
    np.testing.assert_array_equal(h.apply(x), f.apply(x))
    with pytest.raises(TypeError, match="filter must be a filter"):
        HeldInput(object())  # type: ignore[arg-type]


def test_friction_rows_matches_a_direct_loop() -> None:
    from robid.online.iterative import friction_rows

    rng = np.random.default_rng(4)
    qd = np.cumsum(rng.normal(size=(400, 2)), axis=0) * 0.05
    keep = friction_rows(qd, 100.0, min_speed=0.1, guard=0.03)
    bad = np.abs(qd) < 0.1
    bad[1:] |= np.signbit(qd[1:]) != np.signbit(qd[:-1])
    want = np.ones_like(bad)
    for i, j in zip(*np.nonzero(bad), strict=True):
        want[max(i - 3, 0):i + 4, j] = False
    np.testing.assert_array_equal(keep, want)
    assert friction_rows(qd, 100.0).all()
    with pytest.raises(ValueError, match="guard"):
        friction_rows(qd, 100.0, guard=-1.0)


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
    with pytest.raises(ValueError, match="reversal_guard"):
        IterativeIDIMController(robot, np.zeros(8), 1, 1, 1, f, reversal_guard=-0.1)
    with pytest.raises(ValueError, match="window must exceed the longest filter window"):
        IterativeIDIMController(robot, np.zeros(8), 1, 1, 1, f, window=0.5)
    with pytest.raises(ValueError, match="first"):
        IterativeIDIMController(robot, np.zeros(8), 1, 1, 1, f, first=-1.0)


@pytest.mark.slow
def test_abrupt_inertia_change_is_tracked_within_one_window() -> None:
    run, ctrl = iterative_run(18.0, jump=True)
    rec = {r.t: r for r in ctrl.records}
    # solves at 4.5 + 3k s: the one at 13.5 s sees only [9, 13.5], one window after 9 s
    assert sorted(rec) == [4.5, 7.5, 10.5, 13.5, 16.5]
    assert rec[13.5].t_first > 9.0
    Xj = TwoR().reference_parameters.copy()
    Xj[0] = 8.0
    for t in (13.5, 16.5):
        assert np.all(np.abs(100 * (rec[t].estimate - Xj) / Xj) < 5.0), t
    assert run.max_tracking_error(14.0) < 0.02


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
    assert "max |e| after 6 s" in text and "ZZ1R" in text and "filter bias" in text
    assert max(r["filter_bias"]["source"]) > 100 > 1 > max(r["filter_bias"]["accurate"])
