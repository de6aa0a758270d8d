"""Reproduction studies of the online chapters, as :class:`robid.study.Study` objects.

``ONLINE_STUDIES`` maps a name to a study (``run(quick) -> dict``, ``render(dict) ->
str``); each registers in :mod:`robid.study` (collected by :mod:`robid.reproduce`). The
noisy ones (``payload-4r``, ``didim``) also run one task per noise seed through
:mod:`robid.montecarlo`. Set-ups (ours where the source is silent, stated in
every result under ``"setup"``):

* ``online-iterative`` (§3.4): 2R, true ``X`` of SPEC errata (b), 1 kHz, computed-torque
  PID with the Appendix A.4 gains (``w = 1`` / ``10`` rad/s for joints 1 / 2), two-step
  backward-difference velocity, IDIM-OLS at 4.5 s and every 3 s after on the last 4.5 s
  with causal Jacobi (``kappa = 0.94``, ``mu = 0``, optimal ``xi``, exact taps): ours
  ``q = 3`` on 0.05 / 0.1 / 0.15 s, and the source's ``q = 1`` on 0.1 / 0.5 / 0.9 s for
  comparison; initial estimate ``ZZ1R = 1``, ``ZZ2 = 0.5``, others 0; reference:
  rest-to-rest quintics every 2 s through random points in ``[-2, 2]`` rad. Full: 15 s
  unchanged, 18 s with ``ZZ1R -> 8`` at 9 s, and 8 reference seeds.
* ``online-simplified`` (chapter 5): 2R, 1 kHz, estimator on 0.1 s, JMF (5.9)
  ``l = 10..30``, ``k = 0, 1``, torque integrals exact for the held command
  (``held_torque``), 100 Hz adaptation, bounded steps 0.02 kg m^2 / 0.25 N m per update
  (ours, chosen over 4 reference seeds: larger bounds adapt faster but sometimes lose
  tracking),
  initial ``M = [[1.5, 0.5], [0.5, 0.5]]``, ``N = 0``, one-step backward difference;
  reference: quintics every 1 s through random points in ``[-1, 1]`` rad; ``ZZ1R`` 3.5 ->
  5 at 2 s -> 4 at 5 s; the 30 dB case with ``w = 20`` rad/s gains and the estimator's
  excitation gate; slower (amplitude / 10: velocity and acceleration / 10; window 0.1 s
  and the source's doubled 0.2 s) and faster (amplitude x 10; window 0.05 s and 0.1 s)
  references, each over 4 reference seeds; the fast one also with a 100 times larger
  ``N`` step bound (``N`` grows like ``qd^2``).
* ``payload-4r`` (§2.3.3): the 4R of :func:`robid.robots.serial.four_r` carrying the
  payload ``Delta X`` of the source, computed-torque PID knowing only the robot, 10 s at
  1 kHz, 30 dB on ``q`` and ``tau`` over noise seeds; MF + power (1 s intervals every
  0.1 s, JMF + SMF ``l = 10..20``) and IDIM-OLS, with the source's filters (2.5 Hz on
  ``q``, 10 Hz on ``tau``) and with matched 10 Hz filters.
* ``didim`` (§1.4): 2R at 100 Hz, computed-torque PID with a nominal model ``0.8 X``,
  30 dB (amplitude SNR) on ``q`` and ``tau``; DIDIM from ``0.5 X`` vs IDIM-OLS with the
  forward-backward Butterworth + central difference of the offline studies.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..montecarlo import Trials
from ..robots import TwoR
from ..study import SeededRuns, Study, register
from ..trajectories import QuinticViaPoints
from .loop import ClosedLoopRun, noise_std_for_snr, pid_gains, run_closed_loop
from .simplified import AdaptiveController, SimplifiedModelEstimator, true_simplified_terms

FS = 1000.0
SETUP_ITERATIVE = (
    "2R, X of SPEC errata (b), 1 kHz digital loop, computed-torque PID with A.4 gains "
    "(w = 1 / 10 rad/s), two-step backward-difference velocity, integral reset at each "
    "accepted update; IDIM-OLS at 4.5 s and then every 3 s on the last 4.5 s of "
    "measurements; causal Jacobi kappa=0.94 mu=0 at optimal xi, exact taps: ours q=3 "
    "T = 0.05/0.1/0.15 s, source q=1 T = 0.1/0.5/0.9 s (delays 0.0348/0.182/0.339 s); "
    "torque time line corrected for the held command; rows within the longest filter "
    "window of a velocity reversal or of a previous update dropped; non-positive-definite "
    "estimates rejected; X0: ZZ1R=1, ZZ2=0.5, others 0; reference: quintics every 2 s "
    "through random points in [-2, 2] rad (seed 1); full: ZZ1R -> 8 at 9 s")
SETUP_SIMPLIFIED = (
    "2R, 1 kHz digital loop, estimator on 0.1 s with the JMF (5.9) l=10..30 k=0,1, "
    "torque integrals exact for the held command, "
    "100 Hz adaptation, step bounds 0.02 kg m^2 / 0.25 N m, M0=[[1.5,0.5],[0.5,0.5]], "
    "one-step backward-difference velocity, gains w = 1 / 10 rad/s (noisy case: w = 20, "
    "30 dB amplitude SNR on q and tau, excitation gate 3 x noise floor); reference: quintics "
    "every 1 s through random points in [-1, 1] rad; slower: amplitude / 10; faster: x 10")
#: Bounds of the simplified-model update step per 10 ms update (ours; the source gives none).
MAX_STEP_M = 0.02
MAX_STEP_N = 0.25
#: Reference seeds of the slower / faster reference sweep (§5.4.2).
SPEED_SEEDS = (1, 2, 3, 4)
PARAMS = ("ZZ1R", "ZZ2", "LMX2", "LMY2", "Fv1", "Fs1", "Fv2", "Fs2")


def _percent(est: np.ndarray, X: np.ndarray) -> list[float]:
    return [float(v) for v in 100.0 * (est - X) / X]


# --------------------------------------------------------------------------------------
# §3.4 iterative IDIM

#: The source's filters (§3.4.2): causal Jacobi kappa = 0.94, mu = 0, q = 1, 0.1/0.5/0.9 s.
SOURCE_ILIC_FILTERS: dict[str, Any] = {"q": 1, "windows": (0.1, 0.5, 0.9)}
#: Ours: the same family with q = 3 on 0.05/0.1/0.15 s, accurate enough for the 5 % target.
ACCURATE_ILIC_FILTERS: dict[str, Any] = {"q": 3, "windows": (0.05, 0.1, 0.15)}
ILIC_SEEDS = (1, 2, 3, 4, 5, 6, 7, 8)


def _ilic_filters(filters: str) -> Any:
    from .iterative import causal_jacobi_filters

    spec = {"source": SOURCE_ILIC_FILTERS, "accurate": ACCURATE_ILIC_FILTERS}[filters]
    return causal_jacobi_filters(FS, **spec)


def _guard(filters: str) -> float:
    return float(max(ACCURATE_ILIC_FILTERS["windows"])) if filters == "accurate" else 0.0


def ilic_trajectory(duration: float, seed: int = 1) -> QuinticViaPoints:
    """Rest-to-rest quintics every 2 s through random points in ``[-2, 2]`` rad."""
    n_moves = int(duration // 2) + 1
    return QuinticViaPoints.random(n_moves + 1, 2, duration=2.0 * n_moves, low=-2.0,
                                   high=2.0, seed=seed)


def iterative_run(duration: float, jump: bool, *, filters: str = "accurate", seed: int = 1
                  ) -> tuple[ClosedLoopRun, Any]:
    """One IDIM-ILIC run (``jump``: ``ZZ1R`` becomes 8 at t = 9 s).

    ``filters="accurate"``: ``q = 3`` on 0.05 / 0.1 / 0.15 s with a reversal guard of the
    longest window (0.15 s); ``"source"``: the source's 0.1 / 0.5 / 0.9 s, ``q = 1``, no
    guard (a 0.9 s guard leaves too few rows: the errors grow). Both: torque time line
    corrected for the held command, integral term reset at each accepted update.
    """
    from .iterative import IterativeIDIMController

    robot = TwoR()
    X = robot.reference_parameters
    kp, kd, ki = pid_gains([1.0, 10.0])
    X0 = np.zeros(8)
    X0[0], X0[1] = 1.0, 0.5
    fset = _ilic_filters(filters)
    ctrl = IterativeIDIMController(robot, X0, kp, kd, ki, fset, reversal_guard=_guard(filters),
                                   reset_integral=True)

    def plant(t: float) -> np.ndarray:
        Y = X.copy()
        if jump and t >= 9.0:
            Y[0] = 8.0
        return Y

    return run_closed_loop(robot, plant, ctrl, ilic_trajectory(duration, seed), FS,
                           duration), ctrl


def filter_bias(filters: str, duration: float = 15.0, seed: int = 1) -> list[float]:
    """Largest |error| in % per parameter of window IDIMs on the *reference* (no loop).

    The torque is the exact inverse dynamics of the reference, so the only error left is
    the filters': this is the floor any closed loop with these filters starts from.
    Windows of 4.5 s every 1.5 s; rows near velocity reversals dropped as in the loop.
    """
    from ..models.idim import idim_system_from_states
    from ..models.processing import estimate_states
    from .iterative import friction_rows
    from .loop import MeasuredRun

    robot = TwoR()
    X = robot.reference_parameters
    fset = _ilic_filters(filters)
    traj = ilic_trajectory(duration, seed)
    t = np.arange(round(duration * FS)) / FS
    q, qd, qdd = traj.evaluate(t)
    tau = robot.torque(X, q, qd, qdd)
    worst = np.zeros(X.size)
    n_win = round(4.5 * FS)
    for a in range(0, t.size - n_win + 1, round(1.5 * FS)):
        data = MeasuredRun(t[a:a + n_win], q[a:a + n_win], tau[a:a + n_win])
        st = estimate_states(data, fset, acceleration=True)
        sys_ = idim_system_from_states(st, robot, decimation=1)
        keep = friction_rows(st.qd, FS, guard=_guard(filters)).T.reshape(-1)
        est = np.linalg.lstsq(sys_.W[keep], sys_.Y[keep], rcond=None)[0]
        worst = np.maximum(worst, np.abs(100.0 * (est - X) / X))
    return [float(v) for v in worst]


def _iterative_summary(run: ClosedLoopRun, ctrl: Any) -> dict[str, Any]:
    recs = []
    for r in ctrl.records:
        Xt = run.plant_parameters[min(round(r.t_last * FS), run.t.size - 1)]
        recs.append({"t": r.t, "window": [r.t_first, r.t_last], "accepted": r.accepted,
                     "estimate": [float(v) for v in r.estimate],
                     "error_percent": _percent(r.estimate, Xt), "cond": r.cond})
    per_second = [float(np.max(np.abs(run.tracking_error[(run.t >= a) & (run.t < a + 1)])))
                  for a in range(int(run.t[-1]))]
    return {"identifications": recs, "max_error_per_second": per_second,
            "max_error_after_6s": run.max_tracking_error(6.0)}


def _iterative(quick: bool) -> dict[str, Any]:
    out: dict[str, Any] = {"setup": SETUP_ITERATIVE, "parameters": list(PARAMS)}
    run, ctrl = iterative_run(9.0 if quick else 15.0, jump=False, seed=ILIC_SEEDS[0])
    out["stationary"] = _iterative_summary(run, ctrl)
    first = (run, out["stationary"])
    run, ctrl = iterative_run(9.0 if quick else 15.0, jump=False, filters="source")
    out["source_filters"] = _iterative_summary(run, ctrl)
    out["filter_bias"] = {f: filter_bias(f, 9.0 if quick else 15.0)
                          for f in ("source", "accurate")}
    if not quick:
        run, ctrl = iterative_run(18.0, jump=True)
        out["jump"] = _iterative_summary(run, ctrl)
        sweep = []
        for seed in ILIC_SEEDS:     # the first seed is the stationary run above
            if seed == ILIC_SEEDS[0]:
                run, summary = first
            else:
                run, ctrl = iterative_run(15.0, jump=False, seed=seed)
                summary = _iterative_summary(run, ctrl)
            after = [max(abs(e) for e in r["error_percent"])
                     for r in summary["identifications"] if r["t"] > 6]
            sweep.append({"seed": seed, "max_error_after_6s": run.max_tracking_error(6.0),
                          "max_parameter_error_after_6s": max(after)})
        out["seeds"] = sweep
    return out


def _render_iterative(res: dict[str, Any]) -> str:
    lines = ["online-iterative: IDIM-ILIC on the 2R (§3.4)" + (" (quick)" if res["quick"]
                                                               else "")]
    titles = {"stationary": "ours (q = 3, 0.05/0.1/0.15 s)",
              "source_filters": "source filters (q = 1, 0.1/0.5/0.9 s)",
              "jump": "ours, ZZ1R -> 8 at 9 s"}
    for case in ("stationary", "source_filters", "jump"):
        if case not in res:
            continue
        c = res[case]
        lines.append(f"\n{titles[case]}: max |e| after 6 s = {c['max_error_after_6s']:.4f} rad")
        lines.append("  t    window          " + " ".join(f"{p:>8s}" for p in PARAMS))
        for r in c["identifications"]:
            lines.append(f"  {r['t']:4.1f} [{r['window'][0]:5.2f},{r['window'][1]:5.2f}] "
                         + " ".join(f"{e:8.2f}" for e in r["error_percent"])
                         + ("" if r["accepted"] else "  (rejected)"))
        lines.append("  max |e| per second: " + " ".join(f"{v:.3f}"
                                                         for v in c["max_error_per_second"]))
    lines.append("\nfilter bias floor (reference trajectory, exact torque), max |error| %:")
    for f, v in res["filter_bias"].items():
        lines.append(f"  {f:8s}           " + " ".join(f"{e:8.2f}" for e in v))
    if "seeds" in res:
        lines.append("\nother trajectories (seed: max |e| after 6 s, worst parameter error "
                     "after 6 s):")
        lines.append("  " + "; ".join(f"{s['seed']}: {s['max_error_after_6s']:.4f} rad, "
                                      f"{s['max_parameter_error_after_6s']:.1f} %"
                                      for s in res["seeds"]))
    return "\n".join(lines)


# --------------------------------------------------------------------------------------
# chapter 5 simplified model


def simplified_run(duration: float, *, jumps: bool = True, amplitude: float = 1.0,
                   window: float = 0.1, w: tuple[float, float] = (1.0, 10.0),
                   snr_db: float | None = None, seed: int = 3, trajectory_seed: int = 1,
                   max_step_M: float = MAX_STEP_M, max_step_N: float = MAX_STEP_N,
                   held_torque: bool = True
                   ) -> tuple[ClosedLoopRun, AdaptiveController]:
    """One run of the adaptive controller with the real-time simplified-model estimator."""
    robot = TwoR()
    X = robot.reference_parameters
    n_moves = int(duration) + 1
    traj = QuinticViaPoints.random(n_moves + 1, 2, duration=float(n_moves), low=-amplitude,
                                   high=amplitude, seed=trajectory_seed)
    kp, kd, ki = pid_gains(list(w))

    def plant(t: float) -> np.ndarray:
        Y = X.copy()
        if jumps and t >= 2.0:
            Y[0] = 5.0 if t < 5.0 else 4.0
        return Y

    def controller(min_exc: float = 0.0) -> AdaptiveController:
        est = SimplifiedModelEstimator(2, FS, window, max_step_M=max_step_M, max_step_N=max_step_N,
                                       min_excitation=min_exc, held_torque=held_torque)
        return AdaptiveController(est, kp, kd, ki, M0=[[1.5, 0.5], [0.5, 0.5]],
                                  update_every=10)

    if snr_db is None:
        ctrl = controller()
        return run_closed_loop(robot, plant, ctrl, traj, FS, duration), ctrl
    pilot = run_closed_loop(robot, plant, controller(), traj, FS, duration)
    sq = noise_std_for_snr(pilot.q_ref, snr_db)
    st = noise_std_for_snr(pilot.tau, snr_db)
    probe = controller()
    ctrl = controller(3.0 * probe.estimator.excitation_floor(float(np.max(sq))))
    run = run_closed_loop(robot, plant, ctrl, traj, FS, duration, q_noise=sq, tau_noise=st,
                          seed=seed)
    return run, ctrl


def simplified_summary(run: ClosedLoopRun, ctrl: AdaptiveController,
                       changes: tuple[float, ...] = ()) -> dict[str, Any]:
    """Tracking errors, ``M_11`` reaction times after each change and estimate quality."""
    robot = TwoR()
    _, Mh, _ = ctrl.history()
    Mt = np.concatenate([true_simplified_terms(robot, run.plant_parameters[k],
                                               run.q[k:k + 1], run.qd[k:k + 1])[0]
                         for k in range(run.t.size)])
    rel = np.abs(Mh[:, 0, 0] - Mt[:, 0, 0]) / Mt[:, 0, 0]
    reaction = []
    for tc in changes:
        sel = np.nonzero((run.t >= tc) & (rel <= 0.05))[0]
        reaction.append(float(run.t[sel[0]] - tc) if sel.size else None)
    after = run.t >= 1.0
    return {"max_error_after_1s": run.max_tracking_error(1.0),
            "max_error": run.max_tracking_error(0.0),
            "M11_reaction_time_s": reaction, "changes_s": list(changes),
            "M11_median_relative_error_after_1s": float(np.median(rel[after])),
            "M11_final": float(Mh[-1, 0, 0]), "M11_true_final": float(Mt[-1, 0, 0])}


def _simplified(quick: bool) -> dict[str, Any]:
    dur = 6.0 if quick else 8.0
    out: dict[str, Any] = {"setup": SETUP_SIMPLIFIED}
    run, ctrl = simplified_run(dur, jumps=False)
    out["nominal"] = simplified_summary(run, ctrl)
    run, ctrl = simplified_run(dur)
    out["inertia_jumps"] = simplified_summary(run, ctrl, (2.0, 5.0))
    run, ctrl = simplified_run(dur, jumps=False, w=(20.0, 20.0), snr_db=30.0)
    out["noise_30dB_high_gains"] = simplified_summary(run, ctrl)
    if not quick:
        # N ~ qd^2 grows 100 times with 10 times the speed: so may its update bound
        for amp, win, key, dN in (
                (0.1, 0.1, "slower_reference_window_0.1s", MAX_STEP_N),
                (0.1, 0.2, "slower_reference_window_0.2s", MAX_STEP_N),
                (10.0, 0.05, "faster_reference_window_0.05s", MAX_STEP_N),
                (10.0, 0.1, "faster_reference_window_0.1s", MAX_STEP_N),
                (10.0, 0.05, "faster_reference_window_0.05s_N_step_x100", 100 * MAX_STEP_N)):
            by_seed = {}
            for ts in SPEED_SEEDS:      # the first seed is the study's reference (seed 1)
                run, ctrl = simplified_run(dur, jumps=False, amplitude=amp, window=win,
                                           trajectory_seed=ts, max_step_N=dN)
                by_seed[ts] = simplified_summary(run, ctrl)
            out[key] = dict(by_seed[SPEED_SEEDS[0]])
            out[key]["seeds"] = [
                {"trajectory_seed": ts, "max_error_after_1s": sm["max_error_after_1s"],
                 "M11_median_relative_error_after_1s": sm["M11_median_relative_error_after_1s"]}
                for ts, sm in by_seed.items()]
    return out


def _render_simplified(res: dict[str, Any]) -> str:
    lines = ["online-simplified: adaptive control with the chapter-5 estimator"
             + (" (quick)" if res["quick"] else "")]
    for k, v in res.items():
        if isinstance(v, dict):
            rt = ", ".join("-" if x is None else f"{x:.2f} s" for x in v["M11_reaction_time_s"])
            med = 100 * v["M11_median_relative_error_after_1s"]
            lines.append(f"  {k:30s} max|e| after 1 s {v['max_error_after_1s']:.4f} rad; "
                         f"M11 median rel. error {med:.1f} %"
                         + (f"; M11 within 5 % after {rt}" if rt else ""))
            if "seeds" in v:
                lines.append("    seeds " + ", ".join(
                    f"{x['trajectory_seed']}: {x['max_error_after_1s']:.4f} rad / "
                    f"{100 * x['M11_median_relative_error_after_1s']:.1f} %"
                    for x in v["seeds"]))
    return "\n".join(lines)


# --------------------------------------------------------------------------------------
# §1.4 DIDIM


def didim_experiment(quick: bool, seed: int = 5) -> dict[str, Any]:
    """DIDIM and IDIM-OLS on one noisy closed-loop experiment."""
    from ..identify import identify
    from ..simulate import ComputedTorquePID, simulate
    from ..studies.ingredients import butterworth_filters
    from .didim import identify_didim

    robot = TwoR()
    X = robot.reference_parameters
    dur = 20.0 if quick else 49.99
    traj = QuinticViaPoints.random(12 if quick else 30, 2, duration=dur, seed=0)
    kp, kd, ki = pid_gains([10.0, 10.0])
    Xc = 0.8 * X

    def factory() -> ComputedTorquePID:
        return ComputedTorquePID(robot, Xc, kp, kd, ki)  # type: ignore[arg-type]

    data = simulate(robot, X, traj, fs=100.0, controller=factory())
    noisy = data.with_noise(30.0, seed=np.random.default_rng(seed))
    res = identify_didim(robot, noisy.tau, traj, 100.0, factory, 0.5 * X)
    idim = identify(noisy, robot, "idim", filters=butterworth_filters(), trim=2.0)
    return {"parameters": list(PARAMS), "true": [float(v) for v in X],
            "didim": [float(v) for v in res.estimates],
            "didim_error_percent": _percent(res.estimates, X),
            "idim_ols": [float(v) for v in idim.estimates],
            "idim_error_percent": _percent(np.asarray(idim.estimates), X),
            "iterations": res.n_iterations, "converged": res.converged, "reason": res.reason,
            "relative_residuals": [it.relative_residual for it in res.iterations]}


def _didim(quick: bool) -> dict[str, Any]:
    return didim_experiment(quick)


@dataclass(frozen=True)
class _DidimContext:
    data: Any
    traj: Any


def _didim_setup(quick: bool) -> _DidimContext:
    from ..simulate import simulate

    robot = TwoR()
    dur = 20.0 if quick else 49.99
    traj = QuinticViaPoints.random(12 if quick else 30, 2, duration=dur, seed=0)
    return _DidimContext(simulate(robot, robot.reference_parameters, traj, fs=100.0,
                                  controller=_didim_controller()), traj)


def _didim_controller() -> Any:
    from ..simulate import ComputedTorquePID

    robot = TwoR()
    kp, kd, ki = pid_gains([10.0, 10.0])
    Xc = 0.8 * robot.reference_parameters
    return ComputedTorquePID(robot, Xc, kp, kd, ki)  # type: ignore[arg-type]


def didim_trial(ctx: _DidimContext, seed: np.random.SeedSequence) -> NDArray[np.float64]:
    """One noise seed of the DIDIM study: ``[[DIDIM estimates], [IDIM-OLS estimates]]``."""
    from ..identify import identify
    from ..studies.ingredients import butterworth_filters
    from .didim import identify_didim

    robot = TwoR()
    X = robot.reference_parameters
    noisy = ctx.data.with_noise(30.0, seed=np.random.default_rng(seed))
    res = identify_didim(robot, noisy.tau, ctx.traj, 100.0, _didim_controller, 0.5 * X)
    idim = identify(noisy, robot, "idim", filters=butterworth_filters(), trim=2.0)
    return np.array([res.estimates, idim.estimates])


def _didim_trials(quick: bool) -> Trials:
    X = TwoR().reference_parameters
    return Trials("didim", ("DIDIM", "IDIM-OLS"), PARAMS, tuple(float(v) for v in X),
                  partial(_didim_setup, quick), didim_trial)


def _render_didim(res: dict[str, Any]) -> str:
    lines = [f"didim: 2R, 30 dB, {res['iterations']} Gauss-Newton steps ({res['reason']})"
             + (" (quick)" if res["quick"] else ""),
             f"  {'param':6s} {'true':>7s} {'DIDIM':>9s} {'err %':>8s} {'IDIM-OLS':>9s} "
             f"{'err %':>8s}"]
    for i, p in enumerate(res["parameters"]):
        lines.append(f"  {p:6s} {res['true'][i]:7.4f} {res['didim'][i]:9.5f} "
                     f"{res['didim_error_percent'][i]:8.2f} {res['idim_ols'][i]:9.5f} "
                     f"{res['idim_error_percent'][i]:8.2f}")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------
# §2.3.3 payload on the 4R


PAYLOAD_NAMES: tuple[str, ...] = tuple(f"d{p}" for p in ("XX", "XY", "XZ", "YY", "YZ", "ZZ",
                                                          "MX", "MY", "MZ", "M"))
#: (label, q cutoff Hz, tau cutoff Hz) of the payload filters; models x filters = groups.
PAYLOAD_FILTERS: tuple[tuple[str, float, float], ...] = (
    ("source filters (q 2.5 Hz, tau 10 Hz)", 2.5, 10.0),
    ("matched filters (q and tau 10 Hz)", 10.0, 10.0))
PAYLOAD_MODELS: tuple[tuple[str, str], ...] = (("mf-power", "MF + power"), ("idim", "IDIM-OLS"))


@dataclass(frozen=True)
class _PayloadContext:
    robot: Any
    X: NDArray[np.float64]
    clean: Any


@lru_cache(maxsize=2)
def _payload_setup(quick: bool) -> _PayloadContext:
    from .payload import payload_experiment

    robot, X, clean = payload_experiment(4.0 if quick else 10.0, snr_db=None)
    return _PayloadContext(robot, X, clean)


def payload_trial(ctx: _PayloadContext, seed: np.random.SeedSequence) -> NDArray[np.float64]:
    """One noise seed of the payload study: ``Delta X`` per filter x model case (the same
    noise realisation for every case)."""
    from .payload import identify_payload

    out = []
    for _, qc, tc in PAYLOAD_FILTERS:
        for model, _ in PAYLOAD_MODELS:
            noisy = ctx.clean.with_noise(30.0, seed=seed)
            out.append(identify_payload(noisy, ctx.robot, ctx.X, model, q_cutoff=qc,
                                        tau_cutoff=tc).estimates)
    return np.array(out)


def _payload_trials(quick: bool) -> Trials:
    from .payload import PAYLOAD_DELTA

    groups = tuple(f"{row}, {label}" for label, _, _ in PAYLOAD_FILTERS
                   for _, row in PAYLOAD_MODELS)
    return Trials("payload-4r", groups, PAYLOAD_NAMES, tuple(float(v) for v in PAYLOAD_DELTA),
                  partial(_payload_setup, quick), payload_trial)


def _payload_seeds(quick: bool) -> list[np.random.SeedSequence]:
    return [np.random.SeedSequence(s) for s in ((0,) if quick else (0, 1, 2, 3))]


def _payload(trials: Trials, samples: NDArray[np.float64], quick: bool) -> dict[str, Any]:
    from .payload import PAYLOAD_DELTA, SOURCE_2_5

    ctx = _payload_setup(quick)
    cases: dict[str, Any] = {}
    for g, group in enumerate(trials.groups):
        est = samples[:, g, :]
        mean = est.mean(axis=0)
        cases[group] = {"estimate_mean": [float(v) for v in mean],
                        "max_abs_error": float(np.max(np.abs(mean - PAYLOAD_DELTA))),
                        "spread_std": [float(v) for v in est.std(axis=0)]}
    src = {k: {"estimate": v, "max_abs_error": float(np.max(np.abs(np.array(v)
                                                                       - PAYLOAD_DELTA)))}
           for k, v in SOURCE_2_5.items()}
    return {"parameters": list(PAYLOAD_NAMES), "true": [float(v) for v in PAYLOAD_DELTA],
            "cases": cases, "source": src, "window_s": 4.0 if quick else 10.0,
            "noise_seeds": int(samples.shape[0]), "snr_db": 30.0,
            "max_tracking_error": float(np.max(np.abs(ctx.clean.q_ref - ctx.clean.q)))}


def _render_payload(res: dict[str, Any]) -> str:
    lines = [f"payload: 4R, Delta X of the last link, {res['window_s']:g} s at 1 kHz, 30 dB, "
             f"{res['noise_seeds']} noise seed(s)" + (" (quick)" if res["quick"] else ""),
             "  " + " " * 50 + " ".join(f"{p:>6s}" for p in res["parameters"]) + "  max|err|",
             "  " + f"{'true':50s}" + " ".join(f"{v:6.3f}" for v in res["true"])]
    for k, v in res["cases"].items():
        lines.append(f"  {k:50s}" + " ".join(f"{x:6.3f}" for x in v["estimate_mean"])
                     + f"  {v['max_abs_error']:.4f}")
    for k, v in res["source"].items():
        lines.append(f"  {'Table 2.5 ' + k:50s}" + " ".join(f"{x:6.3f}" for x in v["estimate"])
                     + f"  {v['max_abs_error']:.4f}")
    return "\n".join(lines)


ONLINE_STUDIES: dict[str, Study] = {s.name: register(s) for s in (
    Study("payload-4r", "payload of the 4R (Table 2.4) by MF + power and IDIM-OLS with known "
          "robot parameters, 30 dB (Table 2.5)", None, _render_payload,
          SeededRuns(_payload_trials, _payload_seeds, _payload)),
    Study("online-iterative", "IDIM with iterative learning and computed-torque PID, causal "
          "Jacobi (§3.4)", _iterative, _render_iterative),
    Study("online-simplified", "simplified-model real-time estimator and adaptive control "
          "(chapter 5)", _simplified, _render_simplified),
    Study("didim", "DIDIM closed-loop output error vs IDIM-OLS, 30 dB (§1.4)", _didim,
          _render_didim, SeededRuns(_didim_trials, lambda quick: [np.random.SeedSequence(5)])),
)}

__all__ = ["ONLINE_STUDIES", "didim_trial", "payload_trial"]
