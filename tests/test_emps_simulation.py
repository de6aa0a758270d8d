"""Closed-loop re-simulation of the EMPS: controller replay, synthetic round trip, real runs."""

from __future__ import annotations

import numpy as np
import pytest

from robid.datasets import EMPSRun
from robid.pipelines.emps import identify
from robid.pipelines.emps_simulation import (
    BenchmarkController,
    simulate_closed_loop,
    simulation_errors,
)
from robid.robots.emps import EMPSRigid


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def test_controller_replays_the_recorded_command(run1: EMPSRun, run2: EMPSRun) -> None:
    ctrl = BenchmarkController.from_run(run1)
    assert _rel(ctrl.replay(run1), run1.vir) < 0.008
    assert _rel(ctrl.replay(run2), run2.vir) < 0.035
    # pulses after the saturation, or no velocity filter, fit clearly worse
    no_filter = BenchmarkController.from_run(run1, velocity_cutoff=499.0)
    assert _rel(no_filter.replay(run1), run1.vir) > 3 * _rel(ctrl.replay(run1), run1.vir)


def _synthetic_run(template: EMPSRun, X: np.ndarray, robot: EMPSRigid, n: int) -> EMPSRun:
    src = EMPSRun(t=template.t[:n], qm=template.qm[:n], qg=template.qg[:n],
                  vir=template.vir[:n], gtau=template.gtau, kp=template.kp, kv=template.kv)
    sim = simulate_closed_loop(src, X, robot=robot, substeps=20)
    return EMPSRun(t=src.t, qm=sim.q, qg=src.qg, vir=sim.vir, gtau=src.gtau, kp=src.kp,
                   kv=src.kv, source="synthetic")


def test_synthetic_round_trip_recovers_parameters(run1: EMPSRun) -> None:
    """Simulate the loop with known parameters, identify them back with the reference pipeline.

    Even noise-free, the reference processing leaves a 3 % relative residual (Coulomb
    friction switching inside the 100 Hz filter band, the zero-order-hold force seen at
    the samples, stick phases): the parameters come back to 1.5 %.
    """
    robot = EMPSRigid()
    X = np.array([90.0, 210.0, 18.0, -2.5])
    synth = _synthetic_run(run1, X, robot, 12000)
    est = identify(synth).estimates
    np.testing.assert_allclose(est[:3], X[:3], rtol=0.015)
    assert est[3] == pytest.approx(X[3], abs=0.1)


def test_stiction_holds_the_load_at_rest(run1: EMPSRun) -> None:
    n = 500
    rest = EMPSRun(t=run1.t[:n], qm=np.full(n, 0.01), qg=np.full(n, 0.01), vir=np.zeros(n),
                   gtau=run1.gtau, kp=run1.kp, kv=run1.kv)
    sim = simulate_closed_loop(rest, [95.0, 200.0, 20.0, -3.0])
    assert np.all(sim.qd == 0.0) and np.all(sim.q == 0.01)
    # without Coulomb friction the offset drives the load; the controller stops it
    moving = simulate_closed_loop(rest, [95.0, 200.0, 0.0, -3.0])
    assert np.max(np.abs(moving.q - 0.01)) > 0


def test_free_motion_is_the_analytic_viscous_decay(run1: EMPSRun) -> None:
    """With zero gains the velocity decays as exp(-Fv t / M) (no Coulomb, no offset)."""
    n = 400
    ctrl = BenchmarkController(kp=1e-12, kv=1e-12, gtau=run1.gtau)
    rest = EMPSRun(t=run1.t[:n], qm=np.zeros(n), qg=np.zeros(n), vir=np.zeros(n),
                   gtau=run1.gtau, kp=run1.kp, kv=run1.kv, pulses=np.full(n, 1.0))
    M, Fv = 95.0, 200.0
    sim = simulate_closed_loop(rest, [M, Fv, 0.0, 0.0], controller=ctrl, substeps=50)
    # constant force gtau*1 V from rest: v(t) = F/Fv (1 - exp(-Fv t / M)), v(0) = 0
    t = rest.t
    v = run1.gtau / Fv * (1 - np.exp(-Fv * t / M))
    np.testing.assert_allclose(sim.qd, v, rtol=2e-3, atol=1e-6)


def test_reference_parameters_resimulate_both_runs(run1: EMPSRun, run2: EMPSRun) -> None:
    X = identify(run1).estimates
    e1 = simulation_errors(simulate_closed_loop(run1, X), run1)
    e2 = simulation_errors(simulate_closed_loop(run2, X), run2)
    for e in (e1, e2):
        assert e.position < 0.01 and e.velocity < 1.0 and e.tracking < 2.0
        assert e.force < 10.0 and e.acceleration < 25.0
    # an extra command delay degrades the fit on both runs (documented default: none)
    late = BenchmarkController.from_run(run2, delay_samples=1)
    e2_late = simulation_errors(simulate_closed_loop(run2, X, controller=late), run2)
    assert e2_late.force > e2.force


def test_simulation_input_validation(run1: EMPSRun) -> None:
    with pytest.raises(ValueError, match="mass M must be positive"):
        simulate_closed_loop(run1, [0.0, 1.0, 1.0, 0.0])
    with pytest.raises(ValueError, match=r"X must have shape \(4,\)"):
        simulate_closed_loop(run1, [1.0, 2.0])
    with pytest.raises(ValueError, match="substeps must be an integer in"):
        simulate_closed_loop(run1, [95.0, 200.0, 20.0, 0.0], substeps=0)
    with pytest.raises(ValueError, match="kp must be in"):
        BenchmarkController(kp=-1.0, kv=1.0, gtau=1.0)


def test_asymmetric_model_with_equal_branches_simulates_like_the_symmetric_one(
        run2: EMPSRun) -> None:
    """[M, Fv, Fv, Fc + OF, Fc - OF] has the same friction law and stiction band as
    [M, Fv, Fc, OF] (band [OF - Fc, OF + Fc] in both)."""
    M, Fv, Fc, OF = 95.0, 203.0, 20.4, -3.2
    n = 3000
    short = EMPSRun(t=run2.t[:n], qm=run2.qm[:n], qg=run2.qg[:n], vir=run2.vir[:n],
                    gtau=run2.gtau, kp=run2.kp, kv=run2.kv, pulses=run2.pulses[:n]
                    if run2.pulses is not None else None)
    sym = simulate_closed_loop(short, [M, Fv, Fc, OF])
    asym = simulate_closed_loop(short, [M, Fv, Fv, Fc + OF, Fc - OF],
                                robot=EMPSRigid(asymmetric=True))
    np.testing.assert_allclose(asym.q, sym.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(asym.force, sym.force, rtol=1e-9, atol=1e-9)
