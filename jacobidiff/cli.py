"""Command-line interface of jacobidiff (``python -m jacobidiff`` / ``jacobidiff``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

DEFAULT_OUT = Path("figures") / "demo_bode.png"


def _demo(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import numpy as np

    from .comparators import ButterworthDifference
    from .plotting import bode_plot
    from .tuning import design, match_cutoff

    fs, target = args.fs, args.cutoff
    dsg = design(order=args.order, cutoff=target, fs=fs, kind=args.kind, kappa=args.kappa,
                 mu=args.kappa, q=args.q, rule=args.rule)
    zero_phase = args.kind == "central"

    def butter(fb: float) -> ButterworthDifference:
        return ButterworthDifference(args.order, args.butter_order, fb, zero_phase=zero_phase)

    match = match_cutoff(lambda fb: butter(fb).realize(fs), target, target * 0.2,
                         min(fs / 2 * 0.999, target * 5))
    bw = match.filter
    f = np.geomspace(fs / 2e4, fs / 2, 2000)
    fig, _ = bode_plot([dsg.filter, bw], f, log_frequency=True, title=(
        f"order {args.order}, both tuned to a -3 dB cutoff of {target:g} Hz at fs = {fs:g} Hz"))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    b = dsg.filter.error_bounds()
    print(f"design : {dsg.filter.name}")
    print(f"taps   : {dsg.filter.ntaps} (window N = {dsg.N}, T = {dsg.T:g} s)")
    print(f"cutoff : {dsg.cutoff:.4f} Hz (target {target:g} Hz)")
    print(f"delay  : {dsg.delay:.6f} s")
    print(f"exact  : degree {dsg.filter.exactness_degree}")
    print(f"noise  : sum|h| = {b.noise_l1:.6g}, sqrt(sum h^2) = {b.noise_l2:.6g}")
    print(f"compare: {bw.name} (Butterworth cutoff {match.parameter:.4f} Hz, -3 dB at "
          f"{match.cutoff:.4f} Hz)")
    print(f"wrote  : {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jacobidiff", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser(
        "demo", help="tune a differentiator to a cutoff and write its Bode comparison PNG",
        description="Design a Jacobi differentiator for a target -3 dB cutoff, tune a "
                    "Butterworth + difference to the same cutoff, and write both Bode plots.")
    demo.add_argument("--order", type=int, default=2, help="derivative order (default 2)")
    demo.add_argument("--cutoff", type=float, default=8.0, help="target cutoff in Hz (8)")
    demo.add_argument("--fs", type=float, default=100.0, help="sampling rate in Hz (100)")
    demo.add_argument("--kind", default="central", choices=["causal", "central"])
    demo.add_argument("--kappa", type=float, default=2.0, help="kappa = mu (default 2)")
    demo.add_argument("--q", type=int, default=2, help="truncation order (default 2)")
    demo.add_argument("--butter-order", type=int, default=6,
                      help="Butterworth order per pass (default 6)")
    demo.add_argument("--rule", default="exact",
                      choices=["trapezoidal", "midpoint", "simpson", "product", "exact"])
    demo.add_argument("--out", default=str(DEFAULT_OUT),
                      help=f"output PNG (default {DEFAULT_OUT})")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; errors are one line on stderr and exit status 2."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, TypeError, OSError) as exc:
        print(f"jacobidiff: error: {exc}", file=sys.stderr)
        return 2
