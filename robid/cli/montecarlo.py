"""``robid montecarlo``: a noisy study, or a model x differentiator x noise grid, over seeds.

Prints the summary table (mean, std, quantiles per group and parameter) or, with
``--json``, :meth:`robid.montecarlo.MonteCarloSummary.to_dict` (summary and samples).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ._common import ROBOTS, CLIError, Progress, add_scheduler_options

_EPILOG = """examples:
  robid montecarlo --list
  robid montecarlo table-2.1 --seeds 1000 --root-seed 1 --scheduler local
  robid montecarlo grid --robot 2r --models idim,power --differentiators butterworth,jacobi \\
      --snr-db 20,30 --seeds 200 --json
  robid montecarlo table-2.1 --seeds 1000 --scheduler tcp://127.0.0.1:8786
"""
#: Options of the grid only (default None).
_GRID_OPTIONS: tuple[str, ...] = ("robot", "models", "differentiators", "snr_db", "duration",
                                  "fs", "cutoff", "trajectory_seed")


def _words(text: str | None, option: str) -> tuple[str, ...] | None:
    if text is None:
        return None
    words = tuple(w.strip() for w in text.split(","))
    if not all(words):
        raise CLIError(f"{option} must be comma-separated names, got {text!r}")
    return words


def _numbers(text: str | None, option: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        values = tuple(float(w) for w in text.split(","))
    except ValueError:
        raise CLIError(f"{option} must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise CLIError(f"{option} must be finite numbers, got {text!r}")
    return values


def _grid(args: argparse.Namespace) -> Any:
    from ..montecarlo import Grid

    kw: dict[str, Any] = {}
    for key, value in (("robot", args.robot),
                       ("models", _words(args.models, "--models")),
                       ("differentiators", _words(args.differentiators, "--differentiators")),
                       ("snr_db", _numbers(args.snr_db, "--snr-db")),
                       ("duration", args.duration), ("fs", args.fs), ("cutoff", args.cutoff),
                       ("trajectory_seed", args.trajectory_seed)):
        if value is not None:
            kw[key] = value
    try:
        return Grid(**kw)
    except ValueError as exc:
        raise CLIError(f"grid: {exc}") from None


def run(args: argparse.Namespace) -> int:
    """Run ``robid montecarlo``; returns the exit status."""
    from ..reproduce import STUDIES

    noisy = sorted(n for n, s in STUDIES.items() if s.noisy)
    if args.list:
        if args.name is not None:
            raise CLIError("montecarlo: give either NAME or --list, not both")
        for name in noisy:
            print(f"{name}\t{STUDIES[name].description}")
        print("grid\tany models x differentiators x noise levels on one simulated robot "
              "(--robot, --models, --differentiators, --snr-db)")
        return 0
    if args.name is None:
        raise CLIError("montecarlo: give a noisy study NAME, grid, or --list")
    target: Any
    if args.name == "grid":
        target = _grid(args)
    elif args.name in noisy:
        for opt in _GRID_OPTIONS:
            if getattr(args, opt) is not None:
                raise CLIError(f"--{opt.replace('_', '-')} applies to the grid, not to the "
                               f"study {args.name}")
        target = STUDIES[args.name]
    else:
        raise CLIError(f"montecarlo: {args.name!r} is not a noisy study; available: "
                       f"{', '.join(noisy)}, grid")
    from ..executor import open_executor
    from ..montecarlo import run as run_montecarlo
    from ..montecarlo import spawn_seeds

    spawn_seeds(args.root_seed, args.seeds)  # the domain, before any cluster starts
    with open_executor(args.scheduler, n_workers=args.workers) as ex:
        bar = Progress(args, args.seeds, f"montecarlo {args.name} ({ex.label})")
        summary = run_montecarlo(target, seeds=args.seeds, root_seed=args.root_seed,
                                 scheduler=ex, quick=bool(args.quick), progress=bar.advance)
        bar.close()
    print(summary.to_json() if args.json else summary.table())
    return 0


def register(sub: Any) -> None:
    """Register ``montecarlo`` on the subparsers ``sub``."""
    from ..montecarlo import GRID_DIFFERENTIATORS, GRID_MODELS

    mc = sub.add_parser("montecarlo", help="a noisy study or a model x differentiator x noise "
                                           "grid over noise seeds, on a cluster",
                        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    mc.add_argument("name", nargs="?", default=None,
                    help="a noisy study (see --list) or grid")
    mc.add_argument("--list", action="store_true", help="list what can run")
    mc.add_argument("--seeds", default=100, type=int, metavar="N",
                    help="number of noise seeds (default 100)")
    add_scheduler_options(mc, "local")
    mc.add_argument("--quick", action="store_true", help="the study's reduced version")
    mc.add_argument("--json", action="store_true",
                    help="print JSON (summary rows and every sample)")
    mc.add_argument("--quiet", action="store_true", help="no progress bar")
    g = mc.add_argument_group("grid")
    g.add_argument("--robot", default=None, choices=ROBOTS, help="simulated robot (2r)")
    g.add_argument("--models", default=None, metavar="M1,M2",
                   help=f"identification models among {','.join(GRID_MODELS)} (idim,power)")
    g.add_argument("--differentiators", default=None, metavar="D1,D2",
                   help=f"among {','.join(GRID_DIFFERENTIATORS)} (both)")
    g.add_argument("--snr-db", default=None, metavar="DB1,DB2",
                   help="noise levels, amplitude SNR in dB (30)")
    g.add_argument("--duration", default=None, type=float, metavar="S",
                   help="seconds of data (20)")
    g.add_argument("--fs", default=None, type=float, metavar="HZ", help="sampling rate (100)")
    g.add_argument("--cutoff", default=None, type=float, metavar="HZ",
                   help="filter cutoff (fs/20)")
    g.add_argument("--trajectory-seed", default=None, type=int, metavar="N",
                   help="seed of the reference via-points (0)")
    mc.set_defaults(func=run)
