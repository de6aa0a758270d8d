"""``jacobidiff demo``: the README's first command (a design and its Bode comparison)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..bounds import error_bounds
from ..tuning import design
from ._common import RULE_CHOICES, matched_butterworth, save_bode
from ._common import wrap as _wrap

DEFAULT_OUT = Path("figures") / "demo_bode.png"


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff demo``; returns the exit status."""
    fs, target = args.fs, args.cutoff
    dsg = design(order=args.order, cutoff=target, fs=fs, kind=args.kind, kappa=args.kappa,
                 mu=args.kappa, q=args.q, rule=args.rule)
    match = matched_butterworth(args.order, args.butter_order, target, fs,
                                 zero_phase=args.kind == "central")
    bw = match.filter
    out = save_bode([dsg.filter, bw], args.out, title=(
        f"order {args.order}, both tuned to a -3 dB cutoff of {target:g} Hz at fs = {fs:g} Hz"))
    b = error_bounds(dsg.filter)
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


def register(sub: Any) -> None:
    """Add the ``demo`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "demo", help="tune a differentiator to a cutoff and write its Bode comparison PNG",
        description=_wrap("Design a Jacobi differentiator for a target -3 dB cutoff, tune a "
                    "Butterworth + difference to the same cutoff, and write both Bode plots."),
        epilog="example:\n  jacobidiff demo --order 1 --cutoff 5 --out bode.png",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--order", type=int, default=2, help="derivative order (default 2)")
    p.add_argument("--cutoff", type=float, default=8.0, help="target cutoff in Hz (8)")
    p.add_argument("--fs", type=float, default=100.0, help="sampling rate in Hz (100)")
    p.add_argument("--kind", default="central", choices=["causal", "central"])
    p.add_argument("--kappa", type=float, default=2.0, help="kappa = mu (default 2)")
    p.add_argument("--q", type=int, default=2, help="truncation order (default 2)")
    p.add_argument("--butter-order", type=int, default=6,
                      help="Butterworth order per pass (default 6)")
    p.add_argument("--rule", default="exact", choices=RULE_CHOICES)
    p.add_argument("--out", default=str(DEFAULT_OUT),
                      help=f"output PNG (default {DEFAULT_OUT})")
    p.set_defaults(func=run)
