"""``jacobidiff pareto``: the non-dominated Jacobi designs for one cutoff, as a table and a plot."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from ..pareto import ParetoFront, pareto
from ._common import fmt
from ._common import wrap as _wrap

_PARETO_EPILOG = """examples:
  jacobidiff pareto --order 1 --cutoff 20 --fs 1000 --kind central --plot pareto.png
  jacobidiff pareto --order 2 --cutoff 8 --fs 100 --kind causal --kappas 0 2 --qs 0 1 2 --json
  jacobidiff pareto --order 1 --cutoff 20 --fs 1000 --samples 400 --stopband 60

every candidate (kappa, mu, q) gets the window that puts its -3 dB cutoff at --cutoff;
the table lists those no other candidate beats on all of noise gain, delay, attenuation
beyond --stopband and window length.
"""


def front_report(front: ParetoFront) -> dict[str, Any]:
    """Machine-readable front (``pareto --json``): the request, the table, the counts."""
    def clean(row: dict[str, Any]) -> dict[str, Any]:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in row.items()}

    return {"order": front.order, "kind": front.kind, "fs": front.fs,
            "target_hz": front.target, "stopband_hz": front.stopband,
            "candidates": len(front.candidates),
            "table": [clean(p.as_dict()) for p in front.table]}


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff pareto``; returns the exit status."""
    front = pareto(args.order, args.cutoff, args.fs, args.kind, kappas=args.kappas,
                   mus=args.mus, qs=args.qs, stopband=args.stopband, samples=args.samples)
    rep = front_report(front)
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..plotting import pareto_plot

        path = Path(args.plot)
        fig, _ = pareto_plot(front)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(path, dpi=110)
        finally:
            plt.close(fig)
        rep["plot"] = str(path)
    if args.json:
        print(json.dumps(rep, indent=2, allow_nan=False))
        return 0
    print(f"{len(front.table)} non-dominated of {len(front.candidates)} {front.kind} designs, "
          f"order {front.order}, cutoff {front.target:g} Hz at {front.fs:g} Hz "
          f"(attenuation beyond {front.stopband:g} Hz)")
    print(f"{'kappa':>6} {'mu':>6} {'q':>3} {'ntaps':>6} {'cutoff Hz':>10} {'delay s':>10} "
          f"{'noise l2':>10} {'noise l1':>10} {'atten dB':>9}")
    for p in front.table:
        print(f"{p.kappa:>6g} {p.mu:>6g} {p.q:>3d} {p.ntaps:>6d} {p.cutoff:>10.5g} "
              f"{p.delay:>10.4g} {p.noise_l2:>10.5g} {p.noise_l1:>10.5g} "
              f"{fmt(p.attenuation, '.2f'):>9}")
    if args.plot:
        print(f"plot: {rep['plot']}")
    return 0


def register(sub: Any) -> None:
    """Add the ``pareto`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "pareto", help="the non-dominated Jacobi designs for a cutoff (table and plot)",
        description=_wrap("Tune every (kappa, mu, q) candidate to --cutoff and list those that "
                          "no other beats on noise gain, delay, attenuation and window "
                          "length; optionally plot the front."),
        epilog=_PARETO_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--order", type=int, default=1, help="derivative order n (default 1)")
    p.add_argument("--cutoff", type=float, required=True, help="target -3 dB cutoff in Hz")
    p.add_argument("--fs", type=float, required=True, help="sampling rate in Hz")
    p.add_argument("--kind", default="central", choices=["central", "causal"],
                   help="central (kappa = mu) or causal (every kappa, mu pair) designs")
    p.add_argument("--kappas", type=float, nargs="+", default=None,
                   help="kappa values (default 0 0.5 1 2 4)")
    p.add_argument("--mus", type=float, nargs="+", default=None,
                   help="mu values of causal designs (default: the kappas)")
    p.add_argument("--qs", type=int, nargs="+", default=None,
                   help="q values (default 0 1 2 3 4 6 8 12 16 20 24)")
    p.add_argument("--stopband", type=float, default=None, metavar="HZ",
                   help="where the attenuation is measured from (default 2 cutoff)")
    p.add_argument("--samples", type=int, default=None,
                   help="record length: longer windows are left out")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--plot", metavar="FILE", help="write the front's plot (PNG, SVG, PDF)")
    p.set_defaults(func=run)
