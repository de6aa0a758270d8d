"""``robid simulate``: a closed-loop robot simulation written as the data ``identify`` reads."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from ._common import CONTROLLERS, ROBOTS, TRAJECTORIES, CLIError, Progress, make_robot, unit_labels

_EPILOG_SIMULATE = """examples:
  robid simulate --robot 2r --seed 1 --duration 20 --output run.csv
  robid simulate --robot 1r --trajectory fourier --snr-db 20 --output run.npz --json
"""



def _trajectory(args: argparse.Namespace, nj: int) -> Any:
    import numpy as np

    from ..trajectories import FourierTrajectory, QuinticViaPoints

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


def run(args: argparse.Namespace) -> int:
    """Run ``robid simulate``; returns the exit status."""
    import numpy as np

    from ..simulate import PD, ComputedTorquePID, simulate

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
    robot = make_robot(args.robot, asymmetric=args.asymmetric, offsets=args.offsets)
    X = robot.reference_parameters
    nj = robot.n_joints
    bar = Progress(args, 3 + (args.snr_db is not None), "simulate")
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
    units = unit_labels(args.robot, nj)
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



def register(sub: Any) -> None:
    """Register ``simulate`` on the subparsers ``sub``."""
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
    sim.set_defaults(func=run)
