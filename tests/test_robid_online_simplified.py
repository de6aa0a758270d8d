"""Chapter 5: simplified-model estimator (against a direct least-squares oracle and exact
synthetic data) and the adaptive closed loop (reduced-length reproductions)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robid.online.simplified import SimplifiedEstimate, SimplifiedModelEstimator
from robid.online.studies import simplified_run, simplified_summary

FS = 1000.0


def _exact_window(M: np.ndarray, N0: np.ndarray, N1: np.ndarray, T: float = 0.1
                  ) -> tuple[np.ndarray, np.ndarray]:
    """q with analytic qdd (rich in a 0.1 s window) and tau = M qdd + N0 + N1 s exactly."""
    n = round(T * FS) + 1
    s = (np.arange(n) - (n - 1)) / FS                      # 0 at the newest sample
    w = np.array([40.0, 63.0])
    q = np.column_stack([np.sin(w[0] * s + 0.3), 0.5 * np.cos(w[1] * s)])
    qdd = np.column_stack([-w[0] ** 2 * np.sin(w[0] * s + 0.3),
                           -0.5 * w[1] ** 2 * np.cos(w[1] * s)])
    tau = qdd @ M.T + N0 + np.outer(s, N1)
    return q, tau


M_TRUE = np.array([[3.8, 0.18], [0.18, 0.06]])
N0_TRUE = np.array([0.7, -0.2])
N1_TRUE = np.array([2.0, 0.5])


def test_solve_equals_direct_least_squares_of_the_full_system() -> None:
    est = SimplifiedModelEstimator(2, FS)
    rng = np.random.default_rng(0)
    q, tau = _exact_window(M_TRUE, N0_TRUE, N1_TRUE)
    tau = tau + 0.05 * rng.standard_normal(tau.shape)     # inconsistent data
    A, B = est.system(q, tau)
    assert A.shape == (2 * 42, 7)
    theta = np.linalg.lstsq(A, B, rcond=None)[0]           # oracle: plain QR/SVD solve
    e, ok = est.solve(q, tau)
    assert ok
    got = np.array([e.M[0, 0], e.M[0, 1], e.M[1, 1], *e.N0, *e.N1])
    # the full system is ill conditioned (cond ~1e6): agreement to ~1e-8 relative
    np.testing.assert_allclose(got, theta, rtol=1e-6, atol=1e-8)


def test_exact_model_is_recovered_from_position_and_torque_only() -> None:
    est = SimplifiedModelEstimator(2, FS, rule="simpson")
    q, tau = _exact_window(M_TRUE, N0_TRUE, N1_TRUE)
    e, ok = est.solve(q, tau)
    assert ok
    np.testing.assert_allclose(e.M, M_TRUE, rtol=2e-4, atol=1e-5)
    np.testing.assert_allclose(e.N0, N0_TRUE, atol=2e-3)
    np.testing.assert_allclose(e.N1, N1_TRUE, atol=5e-2)


def test_newest_torque_sample_has_zero_weight() -> None:
    est = SimplifiedModelEstimator(2, FS)
    q, tau = _exact_window(M_TRUE, N0_TRUE, N1_TRUE)
    t2 = tau.copy()
    t2[-1] = 1e6
    a, _ = est.solve(q, tau)
    b, _ = est.solve(q, t2)
    np.testing.assert_allclose(a.M, b.M, rtol=1e-12)


_EST = SimplifiedModelEstimator(2, FS)


@settings(max_examples=25, deadline=None)
@given(dm=st.floats(1e-4, 1.0), dn=st.floats(1e-3, 5.0), seed=st.integers(0, 1000))
def test_update_step_is_bounded(dm: float, dn: float, seed: int) -> None:
    est = _EST
    est.max_step_M, est.max_step_N = dm, dn
    rng = np.random.default_rng(seed)
    q, tau = _exact_window(M_TRUE, N0_TRUE, N1_TRUE)
    A = rng.uniform(-1, 1, (2, 2))
    prev = SimplifiedEstimate(A + A.T + 3 * np.eye(2), rng.uniform(-1, 1, 2),
                              rng.uniform(-1, 1, 2))
    new = est.step(prev, q, tau)
    assert np.all(np.abs(new.M - prev.M) <= dm + 1e-12)
    assert np.all(np.abs(new.N0 - prev.N0) <= dn + 1e-12)
    np.testing.assert_allclose(new.M, new.M.T)


def test_excitation_gate_keeps_M() -> None:
    est = SimplifiedModelEstimator(2, FS, min_excitation=1e9)
    q, tau = _exact_window(M_TRUE, N0_TRUE, N1_TRUE)
    prev = SimplifiedEstimate(np.eye(2), np.zeros(2), np.zeros(2))
    assert est.excitation_floor(1e-3) > 0
    np.testing.assert_array_equal(est.step(prev, q, tau).M, np.eye(2))


def test_bad_input() -> None:
    with pytest.raises(ValueError, match="l must be an integer"):
        SimplifiedModelEstimator(2, FS, l=[1, 10])
    with pytest.raises(ValueError, match="max_step_M"):
        SimplifiedModelEstimator(2, FS, max_step_M=-1.0)
    with pytest.raises(ValueError, match=r"T=0\.1005 s is not a whole number"):
        SimplifiedModelEstimator(2, FS, T=0.1005)
    est = SimplifiedModelEstimator(2, FS)
    with pytest.raises(ValueError, match="q_window and tau_window must have shape"):
        est.solve(np.zeros((100, 2)), np.zeros((101, 2)))


def test_held_torque_weights_integrate_a_staircase_exactly() -> None:
    """``int g u`` of a zero-order-hold signal, cell by cell, against scipy's quad."""
    from scipy.integrate import quad

    from modfunc import Bank
    from robid.online.simplified import _cell_integrals, jmf_family

    fs = 200.0
    bank = Bank(jmf_family(0.1, (10, 30), (0, 1)))   # type: ignore[arg-type]
    W = _cell_integrals(bank, fs, 21)
    u = np.random.default_rng(2).normal(size=21)
    for r, g in enumerate(bank.functions):
        cells = [quad(lambda t, g=g: float(g(t)), k / fs, (k + 1) / fs, epsabs=0,
                      epsrel=1e-12)[0] for k in range(20)]
        want = float(np.dot(cells, u[:20]))         # the last sample's hold lies outside
        assert W[r] @ u == pytest.approx(want, rel=1e-10, abs=1e-14 * np.sum(np.abs(cells)))
    assert np.all(W[:, -1] == 0.0)


def test_held_torque_estimator_is_exact_on_held_data() -> None:
    """tau held over each period: exact M with held_torque, biased without it."""
    T, n = 0.1, 101
    fine = 50                                           # sub-samples per period
    s_f = (np.arange((n - 1) * fine + 1) - (n - 1) * fine) / (FS * fine)
    w = np.array([40.0, 63.0])
    qdd_f = np.column_stack([-w[0] ** 2 * np.sin(w[0] * s_f + 0.3),
                             -0.5 * w[1] ** 2 * np.cos(w[1] * s_f)])
    # choose the held torque, then integrate the motion it produces under M, N
    tau = (qdd_f[::fine] @ M_TRUE.T + N0_TRUE)          # (n, 2), held on [t_k, t_k+Ts)
    Minv = np.linalg.inv(M_TRUE)
    acc = np.repeat((tau[:-1] - N0_TRUE) @ Minv.T, fine, axis=0)
    h = 1.0 / (FS * fine)
    v = np.vstack([np.zeros((1, 2)), np.cumsum(acc, axis=0) * h])
    p = np.vstack([np.zeros((1, 2)), np.cumsum(v[:-1] + 0.5 * acc * h, axis=0) * h])
    q = p[::fine]
    e_held, _ = SimplifiedModelEstimator(2, FS, T, held_torque=True).solve(q, tau)
    e_point, _ = SimplifiedModelEstimator(2, FS, T).solve(q, tau)
    err_held = np.max(np.abs(e_held.M - M_TRUE) / np.abs(M_TRUE))
    err_point = np.max(np.abs(e_point.M - M_TRUE) / np.abs(M_TRUE))
    assert err_held < 1e-3 < err_point, (err_held, err_point)


def test_adaptive_control_noise_free_and_inertia_jumps() -> None:
    run, ctrl = simplified_run(6.0, jumps=False)
    s = simplified_summary(run, ctrl)
    assert s["max_error_after_1s"] < 0.02                  # source: < 0.02 rad
    assert s["M11_median_relative_error_after_1s"] < 0.05
    run, ctrl = simplified_run(6.0)
    s = simplified_summary(run, ctrl, (2.0, 5.0))
    # M follows each ZZ1R change "within about 0.5 s" (measured 0.67 s and 0.46 s)
    assert all(r is not None and r < 0.8 for r in s["M11_reaction_time_s"])
    assert s["max_error_after_1s"] < 0.02                  # source: < 0.02 rad


def test_adaptive_control_30db_high_gains() -> None:
    run, ctrl = simplified_run(4.0, jumps=False, w=(20.0, 20.0), snr_db=30.0)
    s = simplified_summary(run, ctrl)
    assert s["max_error_after_1s"] < 0.04                  # source: < 0.04 rad
    # M is NOT identifiable at 30 dB with this estimator: the excitation gate keeps M0
    _, Mh, _ = ctrl.history()
    np.testing.assert_array_equal(Mh[-1], [[1.5, 0.5], [0.5, 0.5]])
    # the position noise really is at 30 dB (amplitude SNR, calibrated on the reference)
    from robid.simulate import snr

    assert np.allclose(snr(run.q_ref, run.q_meas - run.q), 30.0, atol=0.3)


@pytest.mark.slow
@pytest.mark.parametrize("trajectory_seed", [2, 3, 4])
def test_targets_hold_for_other_references(trajectory_seed: int) -> None:
    run, ctrl = simplified_run(6.0, jumps=False, trajectory_seed=trajectory_seed)
    assert simplified_summary(run, ctrl)["max_error_after_1s"] < 0.02
    run, ctrl = simplified_run(6.0, trajectory_seed=trajectory_seed)
    s = simplified_summary(run, ctrl, (2.0, 5.0))
    assert s["max_error_after_1s"] < 0.02
    assert all(r is not None and r < 0.8 for r in s["M11_reaction_time_s"])


@pytest.mark.slow
def test_full_simplified_study() -> None:
    from robid.online.studies import ONLINE_STUDIES

    r = ONLINE_STUDIES["online-simplified"].run(quick=False)
    assert r["nominal"]["max_error_after_1s"] < 0.02
    assert r["noise_30dB_high_gains"]["max_error_after_1s"] < 0.04
    assert r["slower_reference_window_0.1s"]["max_error_after_1s"] < 0.02
    # §5.4.2: the fast reference is lost with the nominal N bound (source: "hard"), kept
    # within 1.5 % of its 10 rad amplitude once the bound grows like N ~ qd^2
    assert r["faster_reference_window_0.05s"]["max_error_after_1s"] > 0.3
    fast = r["faster_reference_window_0.05s_N_step_x100"]["seeds"]
    assert len(fast) == 4 and all(x["max_error_after_1s"] < 0.15 for x in fast)
    slow = r["slower_reference_window_0.2s"]["seeds"]
    assert all(x["M11_median_relative_error_after_1s"] < 0.02 for x in slow)


@pytest.mark.parametrize("n", [1, 3])
def test_other_joint_counts(n: int) -> None:
    """The symmetric-M bookkeeping for any n: exact recovery on synthetic data."""
    rng = np.random.default_rng(n)
    A = rng.uniform(-0.3, 0.3, (n, n))
    M = A @ A.T + np.eye(n)
    N0, N1 = rng.uniform(-1, 1, n), rng.uniform(-2, 2, n)
    est = SimplifiedModelEstimator(n, FS, rule="simpson")
    assert est.n_parameters == n * (n + 1) // 2 + 2 * n
    m = est.n_window
    s = (np.arange(m) - (m - 1)) / FS
    w = 30.0 + 17.0 * np.arange(n)
    q = np.sin(np.outer(s, w) + np.arange(n))
    qdd = -(w**2) * q
    tau = qdd @ M.T + N0 + np.outer(s, N1)
    e, ok = est.solve(q, tau)
    assert ok
    np.testing.assert_allclose(e.M, M, rtol=1e-3, atol=1e-4)
    np.testing.assert_allclose(e.N0, N0, atol=5e-3)


@pytest.mark.slow
def test_single_window_estimate_is_poor_without_the_bounded_step() -> None:
    """Unbounded window estimates of M11 on a well-tracked smooth run: median error > 100 %."""
    from robid.online.iterative import IterativeIDIMController, causal_jacobi_filters
    from robid.online.loop import pid_gains, run_closed_loop
    from robid.online.simplified import true_simplified_terms
    from robid.robots import TwoR
    from robid.trajectories import QuinticViaPoints

    robot = TwoR()
    X = robot.reference_parameters
    kp, kd, ki = pid_gains([10.0, 10.0])
    exact = IterativeIDIMController(robot, X, kp, kd, ki, causal_jacobi_filters(FS),
                                    period=1e3)      # the true model, never re-identified
    traj = QuinticViaPoints.random(9, 2, duration=8.0, low=-1, high=1, seed=1)
    run = run_closed_loop(robot, X, exact, traj, FS, 8.0)
    for held in (False, True):
        est = SimplifiedModelEstimator(2, FS, 0.1, held_torque=held)
        n = est.n_window
        rel = []
        for k in range(n, run.t.size, 10):
            e, _ = est.solve(run.q_meas[k - n + 1:k + 1], run.tau_meas[k - n + 1:k + 1])
            Mt, _ = true_simplified_terms(robot, X, run.q[k:k + 1], run.qd[k:k + 1])
            rel.append(abs(e.M[0, 0] - Mt[0, 0, 0]) / Mt[0, 0, 0])
        assert np.median(rel) > 1.0, (held, np.median(rel))
