"""Command-line interface of robid (``python -m robid``).

Commands::

    robid identify --data PATH --robot 1r|pendulum|2r|emps
                   [--time NAME | --fs HZ] [--position A,B] [--torque C,D]
                   [--model idim|energy|power|mf-power] [--differentiator butterworth|jacobi]
                   [--cutoff HZ] [--filter-order M] [--kappa K] [--mu M] [--q Q] [--rule R]
                   [--method ols|wls|lsmr] [--decimation ND] [--trim S] [--intervals S,...]
                   [--json] [--quiet]
    robid identify --dataset emps --data PATH [--model ...] [--differentiator
                   butterworth|jacobi|jacobi-source] [--matlab-compat] [--asymmetric]
                   [--method ...] [--validate PATH2] [--simulate] [--json]
    robid simulate --robot R --output FILE.csv|FILE.npz [--trajectory quintic|fourier]
                   [--seed N] [--fs HZ] [--duration S] [--controller ctpid|pd]
                   [--snr-db DB --snr-kind amplitude|power] [--json] [--quiet]
    robid reproduce NAME [--json] [--quick] [--quiet]
    robid reproduce --list

``simulate`` writes the columns ``t, q1..qn, tau1..taun`` (plus the true ``qd*``,
``qdd*`` and the reference ``qr*``), which are ``identify``'s default column names, so
``robid simulate --robot 2r --output run.csv`` followed by
``robid identify --robot 2r --data run.csv`` is a complete round trip.

Errors are reported as one line on stderr with exit status 2. Progress bars (tqdm) go to
stderr when it is a terminal, unless ``--quiet``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NoReturn

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from .identify import Identification
    from .models import FilterSet
    from .robots.base import RobotModel

DATASETS: tuple[str, ...] = ("columns", "emps")
MODELS: tuple[str, ...] = ("idim", "energy", "power", "mf-power")
DIFFERENTIATORS: tuple[str, ...] = ("butterworth", "jacobi", "jacobi-source")
METHODS: tuple[str, ...] = ("ols", "wls", "lsmr")
ROBOTS: tuple[str, ...] = ("1r", "pendulum", "2r", "emps")
TRAJECTORIES: tuple[str, ...] = ("quintic", "fourier")
CONTROLLERS: tuple[str, ...] = ("ctpid", "pd")
RULES: tuple[str, ...] = ("exact", "trapezoidal", "midpoint", "simpson", "product")
FILE_TYPES: tuple[str, ...] = (".csv", ".npz", ".mat")


class CLIError(Exception):
    """A user error: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise CLIError(f"{self.prog}: {message} (see --help)")


class _Progress:
    """A stage progress bar on stderr (tqdm), off with ``--quiet`` or a non-terminal."""

    _open: ClassVar[list[_Progress]] = []

    def __init__(self, args: argparse.Namespace, total: int, desc: str) -> None:
        self._bar: Any = None
        if getattr(args, "quiet", False) or not sys.stderr.isatty():
            return
        from tqdm import tqdm

        _Progress._open.append(self)
        self._bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False,
                         bar_format="{desc}: {n_fmt}/{total_fmt} [{elapsed}]{postfix}")

    def step(self, next_stage: str) -> None:
        if self._bar is not None:
            self._bar.set_postfix_str(next_stage)
            self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
            _Progress._open.remove(self)

    @classmethod
    def close_all(cls) -> None:
        """Close every open bar (before an error line is printed)."""
        for bar in list(cls._open):
            bar.close()


# --- column data ------------------------------------------------------------------------

def _read_columns(path: Path) -> dict[str, NDArray[np.float64]]:
    """Named numeric columns of a CSV (header row), NPZ or MAT file (2-D arrays: one
    column per entry of the second axis, named ``NAME`` as a block)."""
    import numpy as np

    if not path.is_file():
        raise CLIError(f"data file not found: {path}")
    suffix = path.suffix.lower()
    if suffix not in FILE_TYPES:
        raise CLIError(f"{path}: unknown file type {suffix!r}; expected "
                       f"{', '.join(FILE_TYPES)}")
    raw: dict[str, Any]
    if suffix == ".csv":
        from .datasets.tables import read_csv_columns

        try:
            raw = dict(read_csv_columns(path))
        except ValueError as exc:
            raise CLIError(str(exc)) from None
    elif suffix == ".npz":
        try:
            with np.load(path, allow_pickle=False) as npz:
                raw = {k: npz[k] for k in npz.files}
        except Exception as exc:  # numpy raises several types for corrupt archives
            raise CLIError(f"{path}: not a readable NPZ file ({type(exc).__name__})") from None
    else:
        from scipy.io import loadmat

        try:
            raw = {k: v for k, v in loadmat(path).items() if not k.startswith("__")}
        except Exception as exc:  # scipy raises several types for corrupt files
            raise CLIError(f"{path}: not a readable MATLAB v5 file "
                           f"({type(exc).__name__})") from None
    out: dict[str, NDArray[np.float64]] = {}
    for key, value in raw.items():
        arr = np.asarray(value)
        if arr.dtype.kind not in "biuf":
            continue  # strings, structs: not signals
        arr = arr.astype(float)
        if arr.ndim == 2 and 1 in arr.shape:
            arr = arr.ravel()  # MATLAB column / row vectors
        out[key] = arr
    return out


def _pick(columns: dict[str, NDArray[np.float64]], names: Sequence[str], option: str,
          path: Path) -> NDArray[np.float64]:
    """Stack the named columns into ``(samples, len(names))``."""
    import numpy as np

    missing = [n for n in names if n not in columns]
    if missing:
        raise CLIError(f"{path}: column(s) {', '.join(missing)} ({option}) not found; the file "
                       f"holds {', '.join(sorted(columns)) or 'no numeric columns'}")
    parts = []
    for n in names:
        arr = columns[n]
        if arr.ndim != 1:
            raise CLIError(f"{path}: column {n} ({option}) must be 1-D, got shape {arr.shape}")
        parts.append(arr)
    lengths = {a.size for a in parts}
    if len(lengths) > 1:
        raise CLIError(f"{path}: columns {', '.join(names)} ({option}) have different lengths "
                       f"{sorted(lengths)}")
    return np.column_stack(parts)


def _names(text: str | None, default: Sequence[str], option: str, n_joints: int) -> list[str]:
    names = list(default) if text is None else [s.strip() for s in text.split(",")]
    if any(not n for n in names):
        raise CLIError(f"{option}: empty column name in {text!r}")
    if len(names) != n_joints:
        raise CLIError(f"{option} must name {n_joints} column(s) for this robot (one per "
                       f"joint), got {len(names)}: {','.join(names)}")
    return names


# --- robots and filters -----------------------------------------------------------------

def _robot(name: str, *, asymmetric: bool = False, offsets: bool = False) -> RobotModel:
    from . import robots

    if asymmetric and name != "emps":
        raise CLIError(f"--asymmetric applies to --robot emps only, got --robot {name}")
    if name == "1r":
        return robots.OneR(offset=offsets)
    if name == "pendulum":
        if offsets:
            raise CLIError("--offsets applies to --robot 1r, 2r or emps, not pendulum")
        return robots.Pendulum()
    if name == "2r":
        return robots.TwoR(offsets=offsets)
    if asymmetric and offsets:
        raise CLIError("--offsets with --asymmetric: a constant offset is not identifiable "
                       "separately from asymmetric Coulomb friction")
    return robots.EMPSRigid(asymmetric=asymmetric)


def _units(robot_name: str, n_joints: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    if robot_name == "emps":
        return ("m",), ("N",)
    return ("rad",) * n_joints, ("N m",) * n_joints


def _filters(args: argparse.Namespace, fs: float, n_samples: int
             ) -> tuple[FilterSet, dict[str, Any]]:
    """The filter set of ``--differentiator`` tuned to ``--cutoff`` at ``fs``."""
    from .models import FilterSet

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


def _floats(text: str | None, option: str) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(s) for s in text.split(",")]
    except ValueError:
        raise CLIError(f"{option} must be comma-separated numbers, got {text!r}") from None
    if not values or not all(math.isfinite(v) and v > 0 for v in values):
        raise CLIError(f"{option} must be positive numbers, got {text!r}")
    return values


def _ints(text: str, option: str, low: int) -> list[int]:
    """``"10-20"`` (inclusive range) or ``"0,1,2"``."""
    try:
        if "-" in text:
            a, b = (int(v) for v in text.split("-"))
            values = list(range(a, b + 1))
        else:
            values = [int(v) for v in text.split(",")]
    except ValueError:
        raise CLIError(f"{option} must be integers like 10-20 or 0,1,2, got {text!r}") from None
    if not values or min(values) < low:
        raise CLIError(f"{option} must be a non-empty set of integers >= {low}, got {text!r}")
    return values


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


def _identify(args: argparse.Namespace) -> int:
    if args.dataset == "emps":
        return _identify_emps(args)
    return _identify_columns(args)


def _identify_columns(args: argparse.Namespace) -> int:
    import numpy as np

    from .datasets import Measurement, uniform_period
    from .identify import identify

    for opt in _EMPS_OPTIONS:
        if getattr(args, opt) not in (None, False):
            raise CLIError(f"--{opt.replace('_', '-')} applies to --dataset emps only")
    if args.robot is None:
        raise CLIError("identify: --robot is required for column data (1r, pendulum, 2r, "
                       "emps), or give --dataset emps")
    if args.differentiator == "jacobi-source":
        raise CLIError("--differentiator jacobi-source applies to --dataset emps only; use "
                       "jacobi with --cutoff")
    robot = _robot(args.robot, asymmetric=args.asymmetric, offsets=bool(args.offsets))
    nj = robot.n_joints
    path = Path(args.data)
    bar = _Progress(args, 4, "identify")
    columns = _read_columns(path)
    qn = _names(args.position, [f"q{j + 1}" for j in range(nj)], "--position", nj)
    tn = _names(args.torque, [f"tau{j + 1}" for j in range(nj)], "--torque", nj)
    q = _pick(columns, qn, "--position", path)
    tau = _pick(columns, tn, "--torque", path)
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
        t = _pick(columns, [time_name], "--time", path)[:, 0]
        if t.size != q.shape[0]:
            raise CLIError(f"{path}: time column {time_name} has {t.size} samples, the "
                           f"position columns {q.shape[0]}")
        try:
            uniform_period(t, name=f"time column {time_name!r}")
        except ValueError as exc:
            raise CLIError(f"{path}: {exc}") from None
        time_label = time_name
    q_units, tau_units = _units(args.robot, nj)
    data = Measurement(t=t, q=q, tau=tau, q_units=q_units, tau_units=tau_units,
                       name=path.name)
    fs = data.fs
    bar.step("filters")
    filters, finfo = _filters(args, fs, data.n_samples)
    bank = None
    intervals = _floats(args.intervals, "--intervals")
    if args.model == "mf-power":
        from modfunc import Bank

        ls = _ints(args.mf_l, "--mf-l", 1)
        fns: list[Any] = []
        if args.mf_family in ("jmf", "jmf+smf"):
            fns += list(Bank.normalized_jmf(1.0, l=ls, k=_ints(args.mf_k, "--mf-k", 0)))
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
    from .datasets import load_emps
    from .pipelines.emps_models import EMPSStudy

    _only_for_columns(args)
    stages = 2 + (args.validate is not None) + bool(args.simulate)
    bar = _Progress(args, stages, "identify")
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
        from .pipelines.emps import ButterworthCentralDifference
        from .pipelines.emps_simulation import simulate_closed_loop, simulation_errors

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


# --- simulate ---------------------------------------------------------------------------

def _trajectory(args: argparse.Namespace, nj: int) -> Any:
    import numpy as np

    from .trajectories import FourierTrajectory, QuinticViaPoints

    amp = args.amplitude if args.amplitude is not None else (
        0.1 if args.robot == "emps" else math.pi)
    if not (math.isfinite(amp) and amp > 0):
        raise CLIError(f"--amplitude must be > 0, got {amp:g}")
    if args.trajectory == "quintic":
        n_points = (args.points if args.points is not None
                    else max(2, round(args.duration / 2.0) + 1))
        if n_points < 2:
            raise CLIError(f"--points must be >= 2, got {n_points}")
        return QuinticViaPoints.random(n_points, nj, args.duration, low=-amp, high=amp,
                                       seed=args.seed)
    harmonics = 5 if args.harmonics is None else args.harmonics
    if harmonics < 1:
        raise CLIError(f"--harmonics must be >= 1, got {harmonics}")
    period = args.period if args.period is not None else 10.0
    if not (math.isfinite(period) and period > 0):
        raise CLIError(f"--period must be > 0 s, got {period:g}")
    rng = np.random.default_rng(args.seed)
    j = np.arange(1, harmonics + 1)
    # |q - q0| <= sum_j (|a_j| + |b_j|) <= amp: coefficients decay as 1/j
    scale = amp / (2.0 * np.sum(1.0 / j))
    a = rng.uniform(-1.0, 1.0, (nj, harmonics)) * scale / j
    b = rng.uniform(-1.0, 1.0, (nj, harmonics)) * scale / j
    return FourierTrajectory(np.zeros(nj), a, b, 2 * math.pi / period,
                             duration_s=args.duration)


def _simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from .simulate import PD, ComputedTorquePID, simulate

    out_path = Path(args.output)
    if out_path.suffix.lower() not in (".csv", ".npz"):
        raise CLIError(f"--output must end in .csv or .npz, got {out_path.name!r}")
    if not out_path.parent.is_dir():
        raise CLIError(f"--output: directory {str(out_path.parent)!r} does not exist")
    for opt, value in (("--fs", args.fs), ("--duration", args.duration),
                       ("--omega", args.omega), ("--xi", args.xi)):
        if not (math.isfinite(value) and value > 0):
            raise CLIError(f"{opt} must be > 0, got {value:g}")
    if args.snr_db is not None and not math.isfinite(args.snr_db):
        raise CLIError(f"--snr-db must be a finite number of dB, got {args.snr_db}")
    if args.substeps < 1:
        raise CLIError(f"--substeps must be >= 1, got {args.substeps}")
    robot = _robot(args.robot, asymmetric=args.asymmetric, offsets=args.offsets)
    X = robot.reference_parameters
    nj = robot.n_joints
    bar = _Progress(args, 3 + (args.snr_db is not None), "simulate")
    traj = _trajectory(args, nj)
    controller: Any = (ComputedTorquePID.from_poles(robot, X, w=args.omega, xi=args.xi)
                       if args.controller == "ctpid"
                       else PD.from_poles(robot, X, w=args.omega, xi=args.xi))
    bar.step("integrate")
    sim = simulate(robot, X, traj, fs=args.fs, controller=controller, substeps=args.substeps)
    if not (np.all(np.isfinite(sim.q)) and np.all(np.isfinite(sim.tau))):
        raise CLIError("the simulation diverged (non-finite states); lower --omega, raise "
                       "--substeps or --fs")
    if args.snr_db is not None:
        bar.step("noise")
        sim = sim.with_noise(args.snr_db, kind=args.snr_kind, seed=args.seed)
    bar.step("write")
    cols: dict[str, Any] = {"t": sim.t}
    for prefix, block in (("q", sim.q), ("tau", sim.tau), ("qd", sim.qd), ("qdd", sim.qdd),
                          ("qr", sim.q_ref)):
        for j in range(nj):
            cols[f"{prefix}{j + 1}"] = block[:, j]
    if out_path.suffix.lower() == ".npz":
        np.savez(out_path, **cols)
    else:
        table = np.column_stack(list(cols.values()))
        np.savetxt(out_path, table, delimiter=",", header=",".join(cols), comments="",
                   fmt="%.17g")
    bar.step("done")
    bar.close()
    units = _units(args.robot, nj)
    report = {
        "output": str(out_path),
        "robot": args.robot,
        "robot_class": type(robot).__name__,
        "parameters": {n: float(v) for n, v in zip(robot.parameter_names, X, strict=True)},
        "units": dict(zip(robot.parameter_names, robot.parameter_units, strict=True)),
        "trajectory": args.trajectory,
        "seed": args.seed,
        "fs": args.fs,
        "duration_s": args.duration,
        "n_samples": int(sim.n_samples),
        "controller": args.controller,
        "snr_db": args.snr_db,
        "snr_kind": args.snr_kind if args.snr_db is not None else None,
        "columns": list(cols),
        "position_unit": units[0][0],
        "torque_unit": units[1][0],
    }
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        noise = ("noise-free" if args.snr_db is None
                 else f"SNR {args.snr_db:g} dB ({args.snr_kind})")
        print(f"wrote {out_path}: {sim.n_samples} samples at {args.fs:g} Hz, robot "
              f"{args.robot}, {args.trajectory} trajectory (seed {args.seed}), "
              f"{args.controller} controller, {noise}")
        print("true parameters: " + "  ".join(
            f"{n}={v:.6g}" for n, v in report["parameters"].items()))
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    try:
        from .reproduce import STUDIES
    except ImportError as exc:
        raise CLIError(f"reproduce: robid.reproduce is not available ({exc})") from None
    if args.list:
        if args.name is not None:
            raise CLIError("reproduce: give either NAME or --list, not both")
        for name in sorted(STUDIES):
            study = STUDIES[name]
            text = getattr(study, "description", None) or getattr(study, "title", None) or ""
            print(f"{name}\t{text}".rstrip())
        return 0
    if args.name is None:
        raise CLIError("reproduce: give a study NAME or --list")
    if args.name not in STUDIES:
        raise CLIError(f"reproduce: unknown study {args.name!r}; available: "
                       f"{', '.join(sorted(STUDIES))}")
    study = STUDIES[args.name]
    bar = _Progress(args, 1, f"reproduce {args.name}")
    bar.step("running")
    result = study.run(quick=bool(args.quick))
    bar.close()
    if args.json:
        print(json.dumps(result, indent=2, default=_jsonable))
    else:
        print(study.render(result))
    return 0


def _jsonable(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


_EPILOG_IDENTIFY = """examples:
  robid identify --robot 2r --data run.csv --model idim --differentiator jacobi --cutoff 5
  robid identify --robot 1r --data run.npz --time time --position q --torque u --json
  robid identify --robot pendulum --data log.mat --fs 100 --position theta --torque u
  robid identify --dataset emps --data DATA_EMPS.mat --matlab-compat --json
"""
_EPILOG_SIMULATE = """examples:
  robid simulate --robot 2r --seed 1 --duration 20 --output run.csv
  robid simulate --robot 1r --trajectory fourier --snr-db 20 --output run.npz --json
"""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (errors raise :class:`CLIError`)."""
    parser = _Parser(prog="robid", description="Robot dynamic identification.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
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
    ident.set_defaults(func=_identify)

    sim = sub.add_parser("simulate", help="simulate a robot in closed loop and write the "
                                          "data identify reads",
                         epilog=_EPILOG_SIMULATE,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    sim.add_argument("--robot", required=True, choices=ROBOTS,
                     help="plant, with its reference parameters")
    sim.add_argument("--output", required=True, metavar="FILE",
                     help="output .csv (header t,q1..,tau1..,qd1..,qdd1..,qr1..) or .npz")
    sim.add_argument("--trajectory", default="quintic", choices=TRAJECTORIES,
                     help="quintic: random rest-to-rest via-points; fourier: random finite "
                          "Fourier series")
    sim.add_argument("--seed", default=0, type=int, help="trajectory and noise seed")
    sim.add_argument("--points", default=None, type=int,
                     help="quintic via-points (default: one per 2 s)")
    sim.add_argument("--amplitude", default=None, type=float,
                     help="range of the reference, rad (emps: m); default pi (emps 0.1)")
    sim.add_argument("--harmonics", default=None, type=int, help="Fourier harmonics (5)")
    sim.add_argument("--period", default=None, type=float, help="Fourier period in s (10)")
    sim.add_argument("--fs", default=100.0, type=float, help="sampling rate in Hz (100)")
    sim.add_argument("--duration", default=20.0, type=float, help="length in s (20)")
    sim.add_argument("--controller", default="ctpid", choices=CONTROLLERS,
                     help="ctpid: computed torque + PID (Appendix A.4 poles); pd: joint PD")
    sim.add_argument("--omega", default=10.0, type=float,
                     help="closed-loop pulsation w in rad/s (10)")
    sim.add_argument("--xi", default=0.8, type=float, help="closed-loop damping (0.8)")
    sim.add_argument("--substeps", default=2, type=int, help="RK4 steps per sample (2)")
    sim.add_argument("--snr-db", default=None, type=float,
                     help="add white Gaussian noise to q and tau at this SNR (dB)")
    sim.add_argument("--snr-kind", default="amplitude", choices=("amplitude", "power"),
                     help="amplitude: 10 log10(sum|x|/sum|w|) (the source's); power: "
                          "10 log10(sum x^2/sum w^2)")
    sim.add_argument("--asymmetric", action="store_true", help="emps: asymmetric friction")
    sim.add_argument("--offsets", action="store_true", help="1r/2r: torque offsets")
    sim.add_argument("--json", action="store_true", help="print a JSON summary")
    sim.add_argument("--quiet", action="store_true", help="no progress bar")
    sim.set_defaults(func=_simulate)

    rep = sub.add_parser("reproduce", help="reproduce a study of the source")
    rep.add_argument("name", nargs="?", default=None, help="study name (see --list)")
    rep.add_argument("--list", action="store_true", help="list the studies")
    rep.add_argument("--json", action="store_true", help="print JSON")
    rep.add_argument("--quick", action="store_true", help="reduced version")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    rep.set_defaults(func=_reproduce)
    return parser


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return " ".join(text.split())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (errors: one line on stderr, status 2)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args))
    except CLIError as exc:
        message = _one_line(exc)
    except (ValueError, TypeError, OSError, KeyError) as exc:
        message = _one_line(exc)
    except Exception as exc:  # never a traceback for a user
        message = f"internal error ({type(exc).__name__}: {_one_line(exc)})"
    finally:
        _Progress.close_all()
    print(f"robid: error: {message}", file=sys.stderr)
    return 2
