"""``robid identify``: a model from measured column data or from the EMPS benchmark files."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ._common import (
    DATASETS,
    DIFFERENTIATORS,
    METHODS,
    MODELS,
    ROBOTS,
    RULES,
    CLIError,
    Progress,
    column_names,
    floats,
    ints,
    make_robot,
    pick,
    read_columns,
    unit_labels,
)

if TYPE_CHECKING:
    from ..identify import Identification
    from ..models import FilterSet
    from ..robots.base import RobotModel

_EPILOG_IDENTIFY = """examples:
  robid identify --robot 2r --data run.csv --model idim --differentiator jacobi --cutoff 5
  robid identify --robot 1r --data run.npz --time time --position q --torque u --json
  robid identify --robot pendulum --data log.mat --fs 100 --position theta --torque u
  robid identify --dataset emps --data DATA_EMPS.mat --matlab-compat --json
"""


def _filters(args: argparse.Namespace, fs: float, n_samples: int
             ) -> tuple[FilterSet, dict[str, Any]]:
    """The filter set of ``--differentiator`` tuned to ``--cutoff`` at ``fs``."""
    from ..models import FilterSet

    cutoff = args.cutoff if args.cutoff is not None else fs / 20.0
    if not 0.0 < cutoff < fs / 2:
        raise CLIError(f"--cutoff must be in (0, fs/2) = (0, {fs / 2:g}) Hz, got {cutoff:g}")
    if args.differentiator == "butterworth":
        from jacobidiff import ButterworthDifference

        realized = [ButterworthDifference(order=n, filter_order=args.filter_order,
                                          cutoff=cutoff).realize(fs) for n in (0, 1, 2)]
        info: dict[str, Any] = {"kind": "butterworth", "filter_order": args.filter_order,
                                "butterworth_cutoff_hz": cutoff,
                                "labels": [f.name for f in realized]}
        return FilterSet(*realized), info
    from jacobidiff import design

    # a central Jacobi window spans about 1.5 fs / cutoff samples (kappa = mu = 2, q = 2)
    approx = 1.5 * fs / cutoff
    if approx > n_samples / 2:
        raise CLIError(f"--cutoff {cutoff:g} Hz needs Jacobi windows of about {approx:.0f} "
                       f"samples, more than half of the {n_samples} samples of the record; "
                       f"raise --cutoff")
    designs = [design(n, cutoff, fs, kind="central", kappa=args.kappa, mu=args.mu, q=args.q,
                      rule=args.rule) for n in (0, 1, 2)]
    info = {"kind": "jacobi", "kappa": args.kappa, "mu": args.mu, "q": args.q,
            "rule": args.rule, "target_cutoff_hz": cutoff,
            "achieved_cutoff_hz": [d.cutoff for d in designs],
            "window_s": [d.N / fs for d in designs],
            "labels": [d.filter.name for d in designs]}
    return FilterSet(*(d.filter for d in designs)), info



# --- identify ---------------------------------------------------------------------------

#: Options of column data only (default ``None``), rejected with ``--dataset emps``.
_COLUMN_OPTIONS: tuple[str, ...] = ("robot", "time", "fs", "position", "torque", "cutoff",
                                    "decimation", "trim", "intervals", "offsets",
                                    "true_parameters")
#: Options of the EMPS pipeline only, rejected with column data.
_EMPS_OPTIONS: tuple[str, ...] = ("matlab_compat", "validate", "simulate")


def _only_for_columns(args: argparse.Namespace) -> None:
    for opt in _COLUMN_OPTIONS:
        if getattr(args, opt) not in (None, False):
            raise CLIError(f"--{opt.replace('_', '-')} applies to column data, not to "
                           f"--dataset emps (its processing is fixed by the benchmark)")


def run(args: argparse.Namespace) -> int:
    """Run ``robid identify``; returns the exit status."""
    if args.dataset == "emps":
        return _identify_emps(args)
    return _identify_columns(args)


def _identify_columns(args: argparse.Namespace) -> int:
    import numpy as np

    from ..datasets import Measurement, uniform_period
    from ..identify import identify

    for opt in _EMPS_OPTIONS:
        if getattr(args, opt) not in (None, False):
            raise CLIError(f"--{opt.replace('_', '-')} applies to --dataset emps only")
    if args.robot is None:
        raise CLIError("identify: --robot is required for column data (1r, pendulum, 2r, "
                       "emps), or give --dataset emps")
    if args.differentiator == "jacobi-source":
        raise CLIError("--differentiator jacobi-source applies to --dataset emps only; use "
                       "jacobi with --cutoff")
    robot = make_robot(args.robot, asymmetric=args.asymmetric, offsets=bool(args.offsets))
    nj = robot.n_joints
    path = Path(args.data)
    bar = Progress(args, 4, "identify")
    columns = read_columns(path)
    qn = column_names(args.position, [f"q{j + 1}" for j in range(nj)], "--position", nj)
    tn = column_names(args.torque, [f"tau{j + 1}" for j in range(nj)], "--torque", nj)
    q = pick(columns, qn, "--position", path)
    tau = pick(columns, tn, "--torque", path)
    if tau.shape[0] != q.shape[0]:
        raise CLIError(f"{path}: position and torque columns have different lengths "
                       f"({q.shape[0]} and {tau.shape[0]})")
    if args.fs is not None:
        if not (math.isfinite(args.fs) and args.fs > 0):
            raise CLIError(f"--fs must be a positive sampling rate in Hz, got {args.fs:g}")
        t = np.arange(q.shape[0]) / args.fs
        time_label = f"--fs {args.fs:g}"
    else:
        time_name = args.time or "t"
        t = pick(columns, [time_name], "--time", path)[:, 0]
        if t.size != q.shape[0]:
            raise CLIError(f"{path}: time column {time_name} has {t.size} samples, the "
                           f"position columns {q.shape[0]}")
        try:
            uniform_period(t, name=f"time column {time_name!r}")
        except ValueError as exc:
            raise CLIError(f"{path}: {exc}") from None
        time_label = time_name
    q_units, tau_units = unit_labels(args.robot, nj)
    data = Measurement(t=t, q=q, tau=tau, q_units=q_units, tau_units=tau_units,
                       name=path.name)
    fs = data.fs
    bar.step("filters")
    filters, finfo = _filters(args, fs, data.n_samples)
    bank = None
    intervals = floats(args.intervals, "--intervals")
    if args.model == "mf-power":
        from modfunc import Bank

        ls = ints(args.mf_l, "--mf-l", 1)
        fns: list[Any] = []
        if args.mf_family in ("jmf", "jmf+smf"):
            fns += list(Bank.normalized_jmf(1.0, l=ls, k=ints(args.mf_k, "--mf-k", 0)))
        if args.mf_family in ("smf", "jmf+smf"):
            from modfunc import SMF

            fns += [SMF(float(li), 1.0) for li in ls]
        bank = Bank(fns)
        if intervals is None:
            intervals = [0.5, 1.0]
    bar.step("build + solve")
    decimation = 10 if args.decimation is None else args.decimation
    trim = 2.0 if args.trim is None else args.trim
    if decimation < 1:
        raise CLIError(f"--decimation must be an integer >= 1, got {decimation}")
    if not (math.isfinite(trim) and trim >= 0):
        raise CLIError(f"--trim must be >= 0 s, got {trim:g}")
    ivs: float | list[float] | None = intervals
    if args.model == "energy" and intervals is not None:
        if len(intervals) != 1:
            raise CLIError(f"--intervals: the energy model takes one interval length, got "
                           f"{args.intervals!r}")
        ivs = intervals[0]
    truth = None
    if args.true_parameters is not None:
        try:
            truth = [float(v) for v in args.true_parameters.split(",")]
        except ValueError:
            raise CLIError(f"--true-parameters must be comma-separated numbers, got "
                           f"{args.true_parameters!r}") from None
        if len(truth) != robot.n_parameters:
            raise CLIError(f"--true-parameters must give {robot.n_parameters} values "
                           f"({', '.join(robot.parameter_names)}), got {len(truth)}")
    res = identify(data, robot, args.model, filters=filters, bank=bank, lsq=args.method,
                   decimation=decimation, intervals=ivs, trim=trim)
    bar.step("done")
    bar.close()
    out = _columns_report(args, path, robot, res, finfo, fs, data.n_samples, time_label,
                          qn, tn, decimation, trim, intervals)
    if truth is not None:
        for p, x in zip(out["parameters"].values(), truth, strict=True):
            p["true"] = x
            p["error_percent"] = 100.0 * (p["estimate"] - x) / x if x != 0 else None
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(_columns_table(out))
    return 0


def _columns_report(args: argparse.Namespace, path: Path, robot: RobotModel,
                    res: Identification, finfo: dict[str, Any], fs: float, n_samples: int,
                    time_label: str, qn: list[str], tn: list[str], decimation: int,
                    trim: float, intervals: list[float] | None) -> dict[str, Any]:
    units = list(robot.parameter_units)
    params = {name: {"estimate": float(res.estimates[i]), "std": float(res.std[i]),
                     "relative_std_percent": float(res.relative_std[i]), "unit": units[i]}
              for i, name in enumerate(res.names)}
    return {
        "model": args.model,
        "dataset": "columns",
        "data": str(path),
        "robot": args.robot,
        "robot_class": type(robot).__name__,
        "columns": {"time": time_label, "position": qn, "torque": tn},
        "fs": fs,
        "n_samples": n_samples,
        "differentiator": finfo,
        "method": args.method,
        "decimation": decimation,
        "trim_s": trim,
        "intervals_s": intervals if args.model in ("energy", "mf-power") else None,
        "mf_family": args.mf_family if args.model == "mf-power" else None,
        "parameters": params,
        "cond": float(res.cond),
        "relative_residual_percent": float(res.relative_residual_percent),
        "n_equations": int(res.n_equations),
    }


def _columns_table(out: dict[str, Any]) -> str:
    d = out["differentiator"]
    if d["kind"] == "jacobi":
        filt = (f"central Jacobi kappa={d['kappa']:g} mu={d['mu']:g} q={d['q']} "
                f"({d['rule']}) tuned to {d['target_cutoff_hz']:g} Hz, windows "
                + "/".join(f"{w:g}" for w in d["window_s"]) + " s")
    else:
        filt = (f"Butterworth order {d['filter_order']} at {d['butterworth_cutoff_hz']:g} Hz "
                f"(zero phase) + central differences")
    truth = any("true" in p for p in out["parameters"].values())
    lines = [f"{out['model'].upper()}-{out['method'].upper()}  robot: {out['robot']}  "
             f"data: {out['data']}  ({out['n_samples']} samples at {out['fs']:g} Hz)",
             f"differentiator: {filt}",
             f"{'parameter':<10} {'unit':<10} {'estimate':>12} {'std':>10} {'rel. std %':>10}"
             + (f" {'true':>12} {'error %':>9}" if truth else "")]
    for name, p in out["parameters"].items():
        row = (f"{name:<10} {p['unit']:<10} {p['estimate']:>12.6g} {p['std']:>10.4g} "
               f"{p['relative_std_percent']:>10.4g}")
        if truth:
            err = p["error_percent"]
            row += f" {p['true']:>12.6g} " + (f"{err:>9.3g}" if err is not None else f"{'-':>9}")
        lines.append(row)
    lines.append(f"cond(W) = {out['cond']:.4g}   ||Y-WX||/||Y|| = "
                 f"{out['relative_residual_percent']:.4g} %   equations = "
                 f"{out['n_equations']}")
    return "\n".join(lines)


def _identify_emps(args: argparse.Namespace) -> int:
    from ..datasets import load_emps
    from ..pipelines.emps_models import EMPSStudy

    _only_for_columns(args)
    stages = 2 + (args.validate is not None) + bool(args.simulate)
    bar = Progress(args, stages, "identify")
    run = load_emps(args.data)
    bar.step("fit")
    compat = bool(args.matlab_compat)
    study = EMPSStudy(model=args.model, differentiator=args.differentiator,
                      matlab_compat=compat, asymmetric=args.asymmetric, method=args.method)
    fitted = study.fit(run)
    bar.step("validate" if args.validate is not None else "simulate")
    robot = study.robot
    out: dict[str, Any] = {
        "model": args.model,
        "dataset": args.dataset,
        "data": str(args.data),
        "robot": type(robot).__name__ + (" (asymmetric friction)" if args.asymmetric else ""),
        "differentiator": fitted.label,
        "matlab_compat": compat,
        "method": args.method,
        "residual_scale": ("std(e), ddof=1" if fitted.residual_scale == "std"
                           else "||e||/sqrt(r-c)"),
        "parameters": fitted.parameters(),
        "cond": fitted.cond,
        "relative_residual_percent": fitted.relative_residual_percent,
        "n_equations": fitted.n_equations,
        "validation": None,
        "simulation": None,
    }
    runs = [("estimation", run)]
    if args.validate is not None:
        run2 = load_emps(args.validate)
        pred = study.predict(fitted, run2)
        out["validation"] = {"data": str(args.validate),
                             "relative_residual_percent": pred.relative_residual_percent,
                             "cond": pred.cond, "n_equations": pred.n_equations}
        runs.append(("validation", run2))
        bar.step("simulate")
    if args.simulate:
        from ..pipelines.emps import ButterworthCentralDifference
        from ..pipelines.emps_simulation import simulate_closed_loop, simulation_errors

        ref = ButterworthCentralDifference(matlab_compat=compat)
        out["simulation"] = {
            label: simulation_errors(simulate_closed_loop(r, fitted.estimates, robot=robot),
                                     r, ref).as_dict()
            for label, r in runs}
        bar.step("done")
    bar.close()
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"EMPS {args.model.upper()}-{args.method.upper()}  data: {args.data}")
    print(f"differentiator: {fitted.label}  matlab_compat: {compat}  "
          f"std scale: {out['residual_scale']}")
    print(f"{'parameter':<10} {'unit':<6} {'estimate':>12} {'std':>10} {'rel. std %':>10}")
    for name, p in out["parameters"].items():
        print(f"{name:<10} {p['unit']:<6} {p['estimate']:>12.4f} {p['std']:>10.4f} "
              f"{p['relative_std_percent']:>10.4f}")
    print(f"cond(W) = {out['cond']:.4f}   ||Y-WX||/||Y|| = "
          f"{out['relative_residual_percent']:.4f} %   equations = {out['n_equations']}")
    if out["validation"]:
        v = out["validation"]
        print(f"cross test on {v['data']}: ||Y2-W2X||/||Y2|| = "
              f"{v['relative_residual_percent']:.4f} %   cond(W2) = {v['cond']:.4f}")
    if out["simulation"]:
        for label, errs in out["simulation"].items():
            print(f"closed-loop re-simulation ({label}): " + "  ".join(
                f"{k} {e:.4g} %" for k, e in errs.items()))
    return 0



def register(sub: Any) -> None:
    """Register ``identify`` on the subparsers ``sub``."""
    ident = sub.add_parser("identify", help="identify a model from measured data",
                           epilog=_EPILOG_IDENTIFY,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    ident.add_argument("--dataset", default="columns", choices=DATASETS,
                       help="columns (default): a CSV/NPZ/MAT file of named columns, with "
                            "--robot and the column options; emps: the EMPS benchmark "
                            ".mat/.csv/.npz with its reference processing")
    ident.add_argument("--data", required=True, help="estimation run file")
    ident.add_argument("--robot", default=None, choices=ROBOTS,
                       help="robot model of column data: 1r (ZZ, Fv, Fc), pendulum (ZZ, Fv, "
                            "MX), 2r (planar SCARA, 8 base parameters), emps (M, Fv, Fc, OF)")
    tgroup = ident.add_mutually_exclusive_group()
    tgroup.add_argument("--time", default=None, metavar="NAME",
                        help="time column in s (default: t); must be uniformly sampled")
    tgroup.add_argument("--fs", default=None, type=float, metavar="HZ",
                        help="sampling rate, when the file has no time column")
    ident.add_argument("--position", default=None, metavar="A,B,...",
                       help="joint position columns, one per joint (default: q1,q2,...)")
    ident.add_argument("--torque", default=None, metavar="C,D,...",
                       help="joint torque/force columns, one per joint (default: tau1,...)")
    ident.add_argument("--offsets", action="store_true", default=None,
                       help="column data: add constant torque offsets (1r, 2r)")
    ident.add_argument("--model", default="idim", choices=MODELS,
                       help="identification model: idim (inverse dynamics), energy, "
                            "power, mf-power (modulating functions + power)")
    ident.add_argument("--differentiator", default="butterworth", choices=DIFFERENTIATORS,
                       help="butterworth: zero-phase Butterworth + central differences "
                            "(EMPS: the benchmark reference, 4 @ 100 Hz); jacobi: central "
                            "Jacobi differentiators (column data: tuned to --cutoff; EMPS: "
                            "kappa=mu=2, q=2 at the benchmark bandwidth); jacobi-source: "
                            "EMPS only, the source's windows 0.1/0.2/0.24 s")
    ident.add_argument("--cutoff", default=None, type=float, metavar="HZ",
                       help="column data: Butterworth cutoff, or the -3 dB cutoff the "
                            "Jacobi filters are tuned to (default fs/20)")
    ident.add_argument("--filter-order", default=4, type=int, metavar="M",
                       help="Butterworth order of each pass (default 4)")
    ident.add_argument("--kappa", default=2.0, type=float, help="Jacobi kappa (default 2)")
    ident.add_argument("--mu", default=2.0, type=float, help="Jacobi mu (default 2)")
    ident.add_argument("--q", default=2, type=int, help="Jacobi truncation order (default 2)")
    ident.add_argument("--rule", default="exact", choices=RULES,
                       help="Jacobi discretization rule (default exact)")
    ident.add_argument("--decimation", default=None, type=int, metavar="ND",
                       help="column data: decimation factor / default interval step "
                            "(default 10)")
    ident.add_argument("--trim", default=None, type=float, metavar="S",
                       help="column data: seconds dropped at both ends (default 2)")
    ident.add_argument("--intervals", default=None, metavar="S[,S...]",
                       help="column data: interval length(s) in s for energy (one) and "
                            "mf-power (default 0.5,1.0)")
    ident.add_argument("--mf-l", default="10-20", metavar="L",
                       help="column data, mf-power: exponents l of the normalized JMF bank "
                            "(2.9), a range like 10-20 or a list (default 10-20)")
    ident.add_argument("--mf-k", default="0,1,2", metavar="K",
                       help="mf-power: indices k of the JMF bank (default 0,1,2)")
    ident.add_argument("--mf-family", default="jmf", choices=("jmf", "smf", "jmf+smf"),
                       help="mf-power: modulating functions: the normalized JMF (2.9), the "
                            "sine powers SMF sin^l, or both as in the source's Tables "
                            "4.2/4.3 (default jmf)")
    ident.add_argument("--true-parameters", default=None, metavar="X1,X2,...",
                       help="column data: known parameters (e.g. from simulate); adds their "
                            "values and the errors in %% to the output")
    ident.add_argument("--matlab-compat", action="store_true",
                       help="EMPS: MATLAB filtfilt padding and decimate sample phase, std(e) "
                            "as residual scale (reproduces the published values); default: "
                            "scipy defaults and ||e||/sqrt(r-c)")
    ident.add_argument("--asymmetric", action="store_true",
                       help="direction-dependent viscous and Coulomb friction (EMPS model)")
    ident.add_argument("--method", "--lsq", dest="method", default="ols", choices=METHODS,
                       help="least squares")
    ident.add_argument("--validate", default=None, metavar="PATH2",
                       help="EMPS: second run, cross test (force prediction)")
    ident.add_argument("--simulate", action="store_true",
                       help="EMPS: closed-loop re-simulation of the run(s), relative errors")
    ident.add_argument("--json", action="store_true", help="print JSON")
    ident.add_argument("--quiet", action="store_true", help="no progress bar")
    ident.set_defaults(func=run)
