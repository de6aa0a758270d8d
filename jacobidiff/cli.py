"""Command-line interface of jacobidiff (``python -m jacobidiff`` / ``jacobidiff``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def _demo(args: argparse.Namespace) -> int:
    from .designs import CausalJacobi

    d = CausalJacobi(order=args.order, kappa=2.0, mu=2.0, q=1, T=0.054, xi="optimal")
    f = d.fir(fs=1000.0, rule=args.rule)
    print(f"design : {f.name}")
    print(f"taps   : {f.ntaps}")
    print(f"delay  : {f.delay:.6f} s")
    print(f"exact  : degree {f.exactness_degree}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jacobidiff", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="design a differentiator and report it")
    demo.add_argument("--order", type=int, default=2)
    demo.add_argument("--rule", default="exact",
                      choices=["trapezoidal", "midpoint", "simpson", "product", "exact"])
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
