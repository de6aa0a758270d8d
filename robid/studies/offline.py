"""The offline studies of the source (chapters 2 and 4), registered in :mod:`robid.study`.

Every :class:`Study` has ``run(quick=False) -> dict`` (JSON-serialisable: per row the
parameter, true value, estimate, error in %, and the source's value where it gives one)
and ``render(result) -> str`` (readable tables). ``quick=True`` runs a reduced version
(shorter data, fewer seeds) for the default test run; numbers then differ from the full
study.

Set-ups (source §2.2.3, §2.2.4, §2.3.1, §4.1; SPEC §10 and its errata):

* 2R SCARA, true ``X`` of SPEC errata (b), 30 random via-points in ``[-pi, pi]``
  joined by rest-to-rest quintics, 5000 samples at 100 Hz, computed-torque PID with the
  Appendix A.4 gains (``w = 10`` rad/s), continuous control law, RK4;
* difference + Butterworth: forward-backward Butterworth of total order 12 (6 + 6) at
  8 Hz, Euler central difference; central Jacobi: ``kappa = mu = 2``, ``q = 2``,
  ``T = 0.16 / 0.24 / 0.28`` s for orders 0 / 1 / 2, realized with exact taps
  (``rule="exact"``; the trapezoidal taps have the low-frequency bias of SPEC §4);
* decimation ``n_d = 10``; energy intervals ``n_d / fs = 0.1`` s (the source's §4.1
  prints "0.01 s"; with ``n_d = 10`` at 100 Hz it is 0.1 s, as §2.3.1 says);
  MF + power (1): 0.1 s intervals, (2): 0.5 s plus 1 s intervals, both every 0.1 s;
  bank: the JMF (2.9) ``l = 10..20``, ``k = 0, 1, 2`` plus SMF ``sin^l``, ``l = 10..20``
  (Table 2.2: the JMF alone); 2 s trimmed at both ends; OLS unless WLS is named.

Every study here registers itself in :mod:`robid.study`; the noisy ones (``table-2.1``,
``noisy-4.2-4.3``) run one task per noise seed through :mod:`robid.montecarlo`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..identify import identify
from ..models.processing import FilterSet
from ..montecarlo import Trials
from ..robots import OneR, Pendulum, TwoR
from ..simulate import PD, SimulationData, add_noise, simulate
from ..study import SeededRuns, Study, register
from ..trajectories import QuinticViaPoints
from .ingredients import (
    MODEL_ROWS,
    PARAMS_2R,
    butterworth_filters,
    jacobi_filters,
    run_model,
    source_bank,
    two_r_data,
)

if TYPE_CHECKING:
    from modfunc import Bank

# --------------------------------------------------------------------------------------
# source values (estimates X_hat and signed errors in %; parameter order of PARAMS_2R)

def _src(est: list[float], err: list[float], agg: float) -> dict[str, Any]:
    # the source lists ZZ1R, Fv1, Fs1, ZZ2, LMX2, LMY2, Fv2, Fs2
    order = ("ZZ1R", "Fv1", "Fs1", "ZZ2", "LMX2", "LMY2", "Fv2", "Fs2")
    e = dict(zip(order, est, strict=True))
    r = dict(zip(order, err, strict=True))
    return {"estimate": [e[p] for p in PARAMS_2R], "error_percent": [r[p] for p in PARAMS_2R],
            "aggregate": agg}


SOURCE_4_2: dict[str, dict[str, Any]] = {
    "IDIM-OLS": _src([3.5015, 0.0854, 0.4278, 0.0602, 0.1201, 0.0052, 0.0143, 0.0896],
                     [0.0431, 70.8051, -14.4479, 0.4056, 0.0461, 3.4312, 43.2609, -10.4330],
                     0.8494),
    "IDIM-WLS": _src([3.5015, 0.0853, 0.4278, 0.0600, 0.1203, 0.0049, 0.0144, 0.0894],
                     [0.0425, 70.6945, -14.4397, 0.0762, 0.2619, -1.5058, 44.1980, -10.6053],
                     0.8529),
    "power": _src([3.5009, 0.0483, 0.5036, 0.0600, 0.1201, 0.0052, 0.0104, 0.0982],
                  [0.0271, -3.4186, 0.7106, -0.0560, 0.0896, 4.1414, 4.1441, -1.7738], 0.0705),
    "energy": _src([3.5000, 0.0500, 0.5001, 0.0600, 0.1199, 0.0050, 0.0100, 0.1000],
                   [0.0013, -0.0597, 0.0142, 0.0504, -0.0462, -0.2241, 0.0263, -0.0082],
                   0.0024),
    "MF+power(1)": _src([3.5005, 0.0499, 0.5001, 0.0600, 0.1200, 0.0050, 0.0100, 0.0999],
                        [0.0134, -0.2168, 0.0154, 0.0627, -0.0088, -0.2173, 0.1180, -0.0534],
                        0.0034),
    "MF+power(2)": _src([3.5004, 0.0500, 0.5001, 0.0600, 0.1200, 0.0050, 0.0100, 0.0999],
                        [0.0119, -0.0512, 0.0159, 0.0548, -0.0080, -0.2457, 0.3561, -0.1183],
                        0.0046),
}
SOURCE_4_3: dict[str, dict[str, Any]] = {
    "IDIM-OLS": _src([3.4994, 0.0293, 0.4290, 0.0602, 0.1199, 0.0052, 0.0133, 0.0893],
                     [-0.0185, -41.3506, -14.1965, 0.3534, -0.0920, 3.1983, 32.7090,
                      -10.7227], 0.5574),
    "IDIM-WLS": _src([3.4994, 0.0293, 0.4290, 0.0600, 0.1201, 0.0050, 0.0133, 0.0891],
                     [-0.0169, -41.4265, -14.1910, -0.0165, 0.0811, -0.5698, 33.4821,
                      -10.8555], 0.5619),
    "power": _src([3.4991, 0.0483, 0.5037, 0.0599, 0.1200, 0.0052, 0.0104, 0.0983],
                  [-0.0243, -3.4650, 0.7360, -0.1137, 0.0207, 4.2329, 4.0420, -1.7399],
                  0.0706),
    "energy": _src([3.4982, 0.0499, 0.5002, 0.0600, 0.1199, 0.0050, 0.0100, 0.1000],
                   [-0.0501, -0.1140, 0.0410, -0.0095, -0.1137, -0.1093, -0.0599, 0.0192],
                   0.0021),
    "MF+power(1)": _src([3.4987, 0.0499, 0.5001, 0.0600, 0.1199, 0.0050, 0.0100, 0.1000],
                        [-0.0382, -0.2043, 0.0237, -0.0024, -0.0749, -0.0786, -0.0346,
                         0.0087], 0.0024),
    "MF+power(2)": _src([3.4986, 0.0500, 0.5001, 0.0600, 0.1199, 0.0050, 0.0100, 0.1001],
                        [-0.0398, -0.0363, 0.0149, -0.0040, -0.0718, -0.1836, -0.4543,
                         0.1272], 0.0051),
}
#: Table 2.2: estimate and relative standard deviation in %.
SOURCE_2_2 = {"ZZ1R": (3.5005, 0.0782), "Fv1": (0.0499, 0.0989), "Fs1": (0.5001, 0.0300),
              "ZZ2": (0.0600, 0.0260), "LMX2": (0.1200, 0.0211), "LMY2": (0.0050, 0.0315),
              "Fv2": (0.0100, 0.0226), "Fs2": (0.0999, 0.0315)}
#: Table 2.1: (real, MF mean, IDIM mean, MF variance, IDIM variance).
SOURCE_2_1 = {"ZZ": (3.0, 3.0013, 3.0018, 0.0204, 0.0263),
              "Fv": (0.4, 0.3940, 0.4185, 0.0354, 0.0483),
              "Fc": (0.5, 0.5053, 0.4736, 0.0366, 0.0667)}
#: §2.2.3: mean estimates of alpha, beta, gamma.
SOURCE_PENDULUM = {"alpha": 1.966, "beta": 3.0572, "gamma": 1.4666}


def _errors(est: NDArray[np.float64], X: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(100.0 * (est - X) / X)


def _aggregate(err_percent: NDArray[np.float64] | list[float]) -> float:
    """The source's summary row ``|(X - X_hat)/X|`` = 2-norm of the relative errors
    (a fraction): e.g. Table 4.2, IDIM-OLS: ``||[0.04, 70.8, ...] %|| = 0.8494``."""
    return float(np.linalg.norm(np.asarray(err_percent) / 100.0))


def _rows(names: tuple[str, ...], X: NDArray[np.float64], est: NDArray[np.float64],
          source: dict[str, Any] | None) -> list[dict[str, Any]]:
    err = _errors(est, X)
    rows = []
    for i, n in enumerate(names):
        row: dict[str, Any] = {"parameter": n, "true": float(X[i]), "estimate": float(est[i]),
                               "error_percent": float(err[i])}
        if source is not None:
            row["source_estimate"] = source["estimate"][i]
            row["source_error_percent"] = source["error_percent"][i]
        rows.append(row)
    return rows


# --------------------------------------------------------------------------------------
# Tables 4.2 and 4.3

def _table_4x(quick: bool, filters: FilterSet, source: dict[str, dict[str, Any]],
              label: str) -> dict[str, Any]:
    data = two_r_data(quick)
    X = TwoR().reference_parameters
    bank = source_bank()
    models = {}
    for row in MODEL_ROWS:
        res = run_model(row, data, filters, bank)
        err = _errors(res.estimates, X)
        models[row] = {
            "rows": _rows(PARAMS_2R, X, res.estimates, source[row]),
            "aggregate": _aggregate(err), "source_aggregate": source[row]["aggregate"],
            "max_abs_error_percent": float(np.max(np.abs(err))),
            "source_max_abs_error_percent": float(np.max(np.abs(source[row]["error_percent"]))),
            "cond": res.cond, "n_equations": res.n_equations,
            "relative_residual": res.relative_residual,
        }
    return {"differentiator": label, "models": models}


def _render_4x(result: dict[str, Any]) -> str:
    out = [f"{result['study']}: {result['differentiator']}"
           + (" (quick)" if result["quick"] else "")]
    for row, m in result["models"].items():
        out.append(f"\n{row}: cond(W)={m['cond']:.4g}, {m['n_equations']} equations, "
                   f"||Y-WX||/||Y||={m['relative_residual']:.3g}")
        out.append(f"  {'param':6s} {'true':>8s} {'estimate':>10s} {'err %':>9s} "
                   f"{'source':>8s} {'src err %':>9s}")
        for r in m["rows"]:
            out.append(f"  {r['parameter']:6s} {r['true']:8.4f} {r['estimate']:10.6f} "
                       f"{r['error_percent']:9.4f} {r['source_estimate']:8.4f} "
                       f"{r['source_error_percent']:9.4f}")
        out.append(f"  |(X-X^)/X|: ours {m['aggregate']:.4f}  source "
                   f"{m['source_aggregate']:.4f};  max |err|: ours "
                   f"{m['max_abs_error_percent']:.4f} %  source "
                   f"{m['source_max_abs_error_percent']:.4f} %")
    return "\n".join(out)


def _table_4_2(quick: bool) -> dict[str, Any]:
    f = butterworth_filters()
    return _table_4x(quick, f, SOURCE_4_2, "difference + Butterworth (order 12, 8 Hz)")


def _table_4_3(quick: bool) -> dict[str, Any]:
    return _table_4x(quick, jacobi_filters(), SOURCE_4_3,
                     "central Jacobi kappa=mu=2, q=2, T=0.16/0.24/0.28 s (exact taps)")


# --------------------------------------------------------------------------------------
# Table 2.2

def _table_2_2(quick: bool) -> dict[str, Any]:
    data = two_r_data(quick)
    robot = TwoR()
    X = robot.reference_parameters
    # rule="exact": moment-corrected window quadrature; the trapezoidal sums of the
    # asymmetric JMF on 11-sample windows alone cost up to 0.4 % on friction parameters
    res = identify(data, robot, "mf-power", filters=butterworth_filters(),
                   bank=source_bank(smf=False), intervals=0.1, trim=2.0, rule="exact")
    rows = _rows(PARAMS_2R, X, res.estimates, None)
    for r, rel in zip(rows, res.relative_std, strict=True):
        src = SOURCE_2_2[r["parameter"]]
        r["source_estimate"], r["source_relative_std_percent"] = src
        r["relative_std_percent"] = float(rel)
    err = _errors(res.estimates, X)
    return {"rows": rows, "max_abs_error_percent": float(np.max(np.abs(err))),
            "aggregate": _aggregate(err), "cond": res.cond, "n_equations": res.n_equations,
            "relative_residual": res.relative_residual}


def _render_2_2(result: dict[str, Any]) -> str:
    out = ["table-2.2: MF + power, difference + Butterworth, JMF (2.9), 0.1 s intervals, "
           "exact quadrature"
           + (" (quick)" if result["quick"] else ""),
           f"  {'param':6s} {'true':>7s} {'estimate':>10s} {'err %':>8s} {'rel std %':>9s} "
           f"{'source':>7s} {'src std %':>9s}"]
    for r in result["rows"]:
        out.append(f"  {r['parameter']:6s} {r['true']:7.4f} {r['estimate']:10.6f} "
                   f"{r['error_percent']:8.4f} {r['relative_std_percent']:9.4f} "
                   f"{r['source_estimate']:7.4f} {r['source_relative_std_percent']:9.4f}")
    out.append(f"  max |err| = {result['max_abs_error_percent']:.4f} %, cond(W) = "
               f"{result['cond']:.4g}, {result['n_equations']} equations")
    return "\n".join(out)


# --------------------------------------------------------------------------------------
# Table 2.1 (1R, 30 dB, 20 s window, MF (2.10) vs IDIM)

FS_1R = 1000.0


@lru_cache(maxsize=2)
def one_r_data(quick: bool = False) -> SimulationData:
    """1R tracking slow quintic moves (20 s at 1 kHz; quick: 10 s)."""
    robot = OneR()
    dur = 10.0 if quick else 20.0
    traj = QuinticViaPoints.random(int(dur / 4) + 1, 1, duration=dur, seed=7)
    return simulate(robot, robot.reference_parameters, traj, fs=FS_1R,
                    controller=PD(np.array([300.0]), np.array([60.0])))


def mf_one_r_system(data: SimulationData, filters: FilterSet, bank: Bank,
                    interval: float = 1.0, step: float = 0.1, trim: float = 1.0
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The 1R modulating-function model (2.10)-(2.11).

    ``ZZ int g'' q - Fv int g' q + Fc int g sign(qd) = int g tau`` on intervals of
    ``interval`` s every ``step`` s: no derivative of ``q`` except the sign of ``qd``.
    """
    from ..models.intervals import interval_indices
    from ..models.processing import estimate_states

    st = estimate_states(data, filters, acceleration=False)
    a, b = interval_indices(st.t.size, st.fs, interval, step, trim)
    iv = np.column_stack([a, b]) / st.fs
    q, s, tau = st.q[:, 0], np.sign(st.qd[:, 0]), st.tau[:, 0]
    M2 = bank.integrals(q, st.fs, 2, intervals=iv)
    M1 = bank.integrals(q, st.fs, 1, intervals=iv)
    M0 = bank.integrals(np.column_stack([s, tau]), st.fs, 0, intervals=iv)
    W = np.column_stack([M2.ravel(), -M1.ravel(), M0[:, :, 0].ravel()])
    return W, M0[:, :, 1].ravel()


@dataclass(frozen=True)
class _OneRContext:
    data: SimulationData
    filters: FilterSet
    bank: Bank


def _one_r_setup(quick: bool) -> _OneRContext:
    # 4th-order Butterworth at 2 Hz (applied forward-backward: 2 + 2), central difference
    return _OneRContext(one_r_data(quick), butterworth_filters(FS_1R, 4, 2.0),
                        source_bank(1.0, smf=False))


def table_2_1_trial(ctx: _OneRContext, seed: np.random.SeedSequence) -> NDArray[np.float64]:
    """One noise seed of Table 2.1: ``[[MF estimates], [IDIM estimates]]`` (ZZ, Fv, Fc)."""
    from ..lsq import solve

    robot = OneR()
    data = ctx.data
    rng = np.random.default_rng(seed)
    noisy = SimulationData(t=data.t, q=add_noise(data.q, 30.0, seed=rng),
                           tau=add_noise(data.tau, 30.0, seed=rng), qd=data.qd,
                           qdd=data.qdd, q_ref=data.q_ref, fs=data.fs)
    W, Y = mf_one_r_system(noisy, ctx.filters, ctx.bank)
    mf = solve(W, Y, robot.parameter_names).estimates
    idim = identify(noisy, robot, "idim", filters=ctx.filters, decimation=100,
                    trim=1.0).estimates
    return np.array([mf, idim])


def _table_2_1_trials(quick: bool) -> Trials:
    robot = OneR()
    return Trials("table-2.1", ("MF", "IDIM"), tuple(robot.parameter_names),
                  tuple(float(v) for v in robot.reference_parameters),
                  partial(_one_r_setup, quick), table_2_1_trial)


def _table_2_1_seeds(quick: bool) -> list[np.random.SeedSequence]:
    return [np.random.SeedSequence(1000 + k) for k in range(4 if quick else 20)]


def _table_2_1(trials: Trials, samples: NDArray[np.float64], quick: bool) -> dict[str, Any]:
    X = np.asarray(trials.truth)
    mf, idim = samples[:, 0, :], samples[:, 1, :]
    rows = []
    for i, n in enumerate(trials.quantities):
        src = SOURCE_2_1[n]
        rows.append({"parameter": n, "true": float(X[i]),
                     "mf_mean": float(mf[:, i].mean()), "idim_mean": float(idim[:, i].mean()),
                     "mf_variance": float(mf[:, i].var(ddof=1)),
                     "idim_variance": float(idim[:, i].var(ddof=1)),
                     "mf_error_percent": float(100 * (mf[:, i].mean() - X[i]) / X[i]),
                     "idim_error_percent": float(100 * (idim[:, i].mean() - X[i]) / X[i]),
                     "source_mf_mean": src[1], "source_idim_mean": src[2],
                     "source_mf_variance": src[3], "source_idim_variance": src[4]})
    return {"rows": rows, "n_seeds": int(samples.shape[0]), "snr_db": 30.0,
            "snr_kind": "amplitude"}


def _render_2_1(result: dict[str, Any]) -> str:
    out = [f"table-2.1: 1R, 30 dB (amplitude SNR), {result['n_seeds']} noise seeds"
           + (" (quick)" if result["quick"] else ""),
           f"  {'param':5s} {'true':>5s} {'MF mean':>9s} {'IDIM mean':>9s} {'MF var':>10s} "
           f"{'IDIM var':>10s} | {'src MF':>7s} {'src IDIM':>8s} {'src MF var':>10s} "
           f"{'src IDIM var':>12s}"]
    for r in result["rows"]:
        out.append(f"  {r['parameter']:5s} {r['true']:5.2f} {r['mf_mean']:9.5f} "
                   f"{r['idim_mean']:9.5f} {r['mf_variance']:10.3g} {r['idim_variance']:10.3g}"
                   f" | {r['source_mf_mean']:7.4f} {r['source_idim_mean']:8.4f} "
                   f"{r['source_mf_variance']:10.4f} {r['source_idim_variance']:12.4f}")
    return "\n".join(out)


# --------------------------------------------------------------------------------------
# pendulum (§2.2.3)

def pendulum_rows(q: NDArray[np.float64], tau: NDArray[np.float64], fs: float, T: float,
                  ells: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The system (2.6)-(2.7) on the window ending at the last sample of ``q``.

    ``g_l(v) = (v - t + T)^l / l!`` (``g_l' = g_(l-1)``, null with its first derivative
    at ``t - T`` for ``l > 1``). Unknowns ``[qd(t) + alpha q(t), q(t), alpha, beta,
    gamma]``. Rows are scaled to unit maximum (the raw rows span many decades).
    """
    from scipy.special import gammaln

    n = round(T * fs)
    s = np.arange(n + 1) / fs  # v - t + T
    qw, tw = q[-(n + 1):], tau[-(n + 1):]
    w = np.full(n + 1, 1.0 / fs)
    w[0] = w[-1] = 0.5 / fs

    def g(ell: NDArray[np.float64]) -> NDArray[np.float64]:
        with np.errstate(divide="ignore"):
            logs = np.log(s)[None, :]
        return np.asarray(np.exp(ell[:, None] * logs - gammaln(ell + 1)[:, None]))

    gl, gl1, gl2 = g(ells), g(ells - 1), g(ells - 2)
    A = np.column_stack([gl[:, -1], -gl1[:, -1], -(gl1 * w) @ qw, (gl * w) @ np.sin(qw),
                         -(gl * w) @ tw])
    B = -(gl2 * w) @ qw
    scale = np.max(np.abs(A), axis=1)
    return A / scale[:, None], B / scale


def _pendulum(quick: bool) -> dict[str, Any]:
    robot = Pendulum()
    X = robot.reference_parameters
    fs = 100.0
    dur = 10.0 if quick else 18.0
    traj = QuinticViaPoints.random(int(dur / 1.5) + 1, 1, duration=dur, seed=11, low=-1.5,
                                   high=1.5)
    data = simulate(robot, X, traj, fs=fs, controller=PD(np.array([20.0]), np.array([4.0])))
    ells = 2.0 + np.arange(1, (300 if quick else 1800) + 1) / 100.0
    T = 4.0
    rng = np.random.default_rng(5)
    qn = add_noise(data.q, 30.0, distribution="uniform", seed=rng)[:, 0]
    tau = data.tau[:, 0]
    ests, times = [], []
    for i in range(round(T * fs), data.t.size, 10):  # every 0.1 s once the window is full
        A, B = pendulum_rows(qn[:i + 1], tau[:i + 1], fs, T, ells)
        ests.append(np.linalg.lstsq(A, B, rcond=None)[0])
        times.append(data.t[i])
    E = np.array(ests)
    truth = Pendulum.normalized(X)
    q_true = data.q[:, 0]
    idx = np.rint(np.array(times) * fs).astype(int)
    qd_err = E[:, 0] - E[:, 2] * E[:, 1] - data.qd[idx, 0]
    rows = []
    for k, name in enumerate(("alpha", "beta", "gamma")):
        mean = float(E[:, 2 + k].mean())
        rows.append({"parameter": name, "true": float(truth[k]), "estimate": mean,
                     "error_percent": 100 * (mean - truth[k]) / truth[k],
                     "source_estimate": SOURCE_PENDULUM[name],
                     "std": float(E[:, 2 + k].std())})
    return {"rows": rows, "window_s": T, "n_functions": int(ells.size), "fs": fs,
            "snr_db": 30.0, "snr_kind": "amplitude", "noise": "uniform",
            "velocity_rms_error": float(np.sqrt(np.mean(qd_err**2))),
            "velocity_rms": float(np.sqrt(np.mean(data.qd[idx, 0] ** 2))),
            "position_rms_error": float(np.sqrt(np.mean((E[:, 1] - q_true[idx]) ** 2)))}


def _render_pendulum(result: dict[str, Any]) -> str:
    out = [f"pendulum (§2.2.3): T = {result['window_s']:g} s, {result['n_functions']} "
           f"functions, 30 dB uniform noise on q" + (" (quick)" if result["quick"] else ""),
           f"  {'param':6s} {'true':>6s} {'mean est':>9s} {'err %':>8s} {'std':>8s} "
           f"{'source':>7s}"]
    for r in result["rows"]:
        out.append(f"  {r['parameter']:6s} {r['true']:6.3f} {r['estimate']:9.4f} "
                   f"{r['error_percent']:8.3f} {r['std']:8.4f} {r['source_estimate']:7.4f}")
    out.append(f"  observed velocity: rms error {result['velocity_rms_error']:.4g} rad/s "
               f"(rms velocity {result['velocity_rms']:.3g})")
    return "\n".join(out)


# --------------------------------------------------------------------------------------
# noisy study (Tables 4.2 / 4.3 with 30 dB noise)

#: The ranking the source draws from its experiments (Tables 4.4-4.9), best first.
SOURCE_RANKING: tuple[str, ...] = ("MF+power", "IDIM-WLS", "power", "energy", "IDIM-OLS")


#: Per group of a noisy-4.2-4.3 trial: the 8 estimates, their 8 relative standard
#: deviations in %, and the relative residual.
NOISY_QUANTITIES: tuple[str, ...] = (*PARAMS_2R, *(f"rel_std_{p}" for p in PARAMS_2R),
                                     "relative_residual")
NOISY_DIFFERENTIATORS: tuple[str, ...] = ("butterworth", "jacobi")


@dataclass(frozen=True)
class _TwoRContext:
    data: SimulationData
    filters: dict[str, FilterSet]
    bank: Bank


def _noisy_setup(quick: bool) -> _TwoRContext:
    return _TwoRContext(two_r_data(quick), {"butterworth": butterworth_filters(),
                                            "jacobi": jacobi_filters()}, source_bank())


def noisy_trial(ctx: _TwoRContext, seed: np.random.SeedSequence) -> NDArray[np.float64]:
    """One noise seed of noisy-4.2-4.3: every differentiator x model row, 17 quantities."""
    noisy = ctx.data.with_noise(30.0, kind="amplitude", seed=seed)  # type: ignore[arg-type]
    out = []
    for label in NOISY_DIFFERENTIATORS:
        for row in MODEL_ROWS:
            res = run_model(row, noisy, ctx.filters[label], ctx.bank)
            out.append(np.r_[res.estimates, res.relative_std, res.relative_residual])
    return np.array(out)


def _noisy_trials(quick: bool) -> Trials:
    X = TwoR().reference_parameters
    truth = (*(float(v) for v in X), *([float("nan")] * (len(NOISY_QUANTITIES) - X.size)))
    groups = tuple(f"{d}/{r}" for d in NOISY_DIFFERENTIATORS for r in MODEL_ROWS)
    return Trials("noisy-4.2-4.3", groups, NOISY_QUANTITIES, truth,
                  partial(_noisy_setup, quick), noisy_trial)


def _noisy_seeds(quick: bool) -> list[np.random.SeedSequence]:
    return [np.random.SeedSequence(2000 + k) for k in range(3 if quick else 20)]


def _noisy(trials: Trials, samples: NDArray[np.float64], quick: bool) -> dict[str, Any]:
    X = TwoR().reference_parameters
    n = X.size
    out: dict[str, Any] = {}
    for d, label in enumerate(NOISY_DIFFERENTIATORS):
        table = {}
        for r, row in enumerate(MODEL_ROWS):
            S = samples[:, d * len(MODEL_ROWS) + r, :]
            E = _errors(S[:, :n], X)
            table[row] = {"bias_percent": E.mean(axis=0).tolist(),
                          "spread_percent": E.std(axis=0, ddof=1).tolist(),
                          "rms_error_percent": np.sqrt((E**2).mean(axis=0)).tolist(),
                          "score": float(np.sqrt(np.mean(E**2))),
                          "mean_relative_std_percent": float(np.mean(S[:, n:2 * n])),
                          "mean_relative_residual": float(np.mean(S[:, 2 * n]))}
        out[label] = table
    rank = {}
    for label in NOISY_DIFFERENTIATORS:
        t = out[label]
        best_mf = min(("MF+power(1)", "MF+power(2)"), key=lambda r: t[r]["score"])
        rows = {"MF+power": best_mf, "IDIM-WLS": "IDIM-WLS", "power": "power",
                "energy": "energy", "IDIM-OLS": "IDIM-OLS"}
        scores = {k: t[r]["score"] for k, r in rows.items()}
        order = sorted(scores, key=scores.__getitem__)
        # the criterion the source applies to its experiments: relative standard deviations
        rel = {k: t[r]["mean_relative_std_percent"] for k, r in rows.items()}
        order_rel = sorted(rel, key=rel.__getitem__)
        rank[label] = {"scores": scores, "order": order,
                       "confirms_source": order == list(SOURCE_RANKING),
                       "relative_std": rel, "order_by_relative_std": order_rel}
    return {"n_seeds": int(samples.shape[0]), "snr_db": 30.0, "snr_kind": "amplitude",
            "parameters": list(PARAMS_2R), "differentiators": out, "ranking": rank,
            "source_ranking": list(SOURCE_RANKING)}


def _render_noisy(result: dict[str, Any]) -> str:
    out = [f"noisy-4.2-4.3: 30 dB (amplitude SNR) on q and tau, {result['n_seeds']} seeds"
           + (" (quick)" if result["quick"] else "")]
    for label, table in result["differentiators"].items():
        out.append(f"\n{label}: bias % (spread %) per parameter; score = rms error %; "
                   "mean relative std %")
        out.append("  " + f"{'model':12s}" + "".join(f"{p:>17s}" for p in result["parameters"])
                   + f"{'score':>9s}{'rel std':>9s}")
        for row, m in table.items():
            cells = "".join(f"{b:8.3f} ({s:6.3f})" for b, s in
                            zip(m["bias_percent"], m["spread_percent"], strict=True))
            out.append(f"  {row:12s}{cells}{m['score']:9.3f}"
                       f"{m['mean_relative_std_percent']:9.3g}")
        rk = result["ranking"][label]
        out.append(f"  ranking by true error (best first): {' > '.join(rk['order'])}; "
                   f"source: {' > '.join(result['source_ranking'])}; confirmed: "
                   f"{rk['confirms_source']}")
        out.append(f"  ranking by mean relative std (the source's criterion): "
                   f"{' > '.join(rk['order_by_relative_std'])}")
    return "\n".join(out)


OFFLINE_STUDIES: tuple[Study, ...] = tuple(register(s) for s in (
    Study("table-2.2", "MF + power, noise-free, difference + Butterworth (Table 2.2)",
          _table_2_2, _render_2_2),
    Study("table-4.2", "all models, noise-free, difference + Butterworth (Table 4.2)",
          _table_4_2, _render_4x),
    Study("table-4.3", "all models, noise-free, central Jacobi (Table 4.3)", _table_4_3,
          _render_4x),
    Study("table-2.1", "1R, 30 dB, MF (2.10) vs IDIM over noise seeds (Table 2.1)", None,
          _render_2_1, SeededRuns(_table_2_1_trials, _table_2_1_seeds, _table_2_1)),
    Study("pendulum", "pendulum parameters and velocity from modulating-like functions "
          "(§2.2.3)", _pendulum, _render_pendulum),
    Study("noisy-4.2-4.3", "Tables 4.2/4.3 with 30 dB noise over seeds: bias and spread per "
          "model and differentiator", None, _render_noisy,
          SeededRuns(_noisy_trials, _noisy_seeds, _noisy)),
))

__all__ = ["FS_1R", "MODEL_ROWS", "OFFLINE_STUDIES", "PARAMS_2R", "SOURCE_2_1", "SOURCE_2_2",
           "SOURCE_4_2", "SOURCE_4_3", "SOURCE_PENDULUM", "SOURCE_RANKING", "mf_one_r_system",
           "noisy_trial", "one_r_data", "pendulum_rows", "table_2_1_trial"]
