"""``jacobidiff design``: tune a Jacobi differentiator to a cutoff and report it."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from ..designs import CausalJacobi
from ..metrics import filter_metrics
from ..tuning import Design
from ._common import add_jacobi_options, design_from_args, fmt, matched_butterworth, save_bode
from ._common import wrap as _wrap

_DESIGN_EPILOG = """examples:
  jacobidiff design --order 1 --cutoff 8 --fs 100 --kind central --q 2
  jacobidiff design --order 2 --cutoff 5 --fs 1000 --kind causal --kappa 1 --json
  jacobidiff design --order 1 --cutoff 8 --fs 100 --minimize noise_l2 --plot bode.png
"""


def design_report(d: Design) -> dict[str, Any]:
    """Machine-readable description of a :class:`~jacobidiff.Design` (``design --json``)."""
    dj = d.design
    m = filter_metrics(d.filter)
    return {
        "name": d.filter.name, "kind": "causal" if isinstance(dj, CausalJacobi) else "central",
        "order": dj.order, "kappa": dj.kappa, "mu": dj.mu, "q": dj.q,
        "xi": dj.xi_value if isinstance(dj, CausalJacobi) else 0.5,
        "rule": d.rule, "fs": d.fs, "target_hz": d.target, "cutoff_hz": d.cutoff,
        "relative_error": d.relative_error,
        "neighbour_cutoffs_hz": [_finite_or_none(c) for c in d.step_cutoffs],
        "asymptotic_cutoff_hz": _finite_or_none(d.asymptotic_cutoff),
        "T_s": d.T, "N": d.N, "ntaps": d.filter.ntaps, "lead": d.filter.lead,
        "delay_s": d.delay, "exactness_degree": m.exactness_degree,
        "noise_l1": m.noise_l1, "noise_l2": m.noise_l2,
        "truncation_moment": d.bounds.truncation_moment(),
        "stopband_max_db": m.stopband_max_db, "first_lobe_db": m.first_lobe_db,
        "first_lobe_hz": m.first_lobe_hz, "rolloff_db_per_decade": m.rolloff_db_per_decade,
        "overshoot_db": m.overshoot_db,
    }


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff design``; returns the exit status."""
    d = design_from_args(args, args.fs)
    rep = design_report(d)
    if args.plot:
        match = matched_butterworth(rep["order"], args.butter_order, d.cutoff, d.fs,
                                     zero_phase=rep["kind"] == "central")
        path = save_bode([d.filter, match.filter], args.plot, title=(
            f"order {rep['order']}: both at a -3 dB cutoff of {d.cutoff:.4g} Hz, "
            f"fs = {d.fs:g} Hz"))
        rep["comparison"] = {"name": match.filter.name, "butterworth_cutoff_hz":
                             match.parameter, "cutoff_hz": match.cutoff,
                             "delay_s": match.filter.delay}
        rep["plot"] = str(path)
    if args.json:
        print(json.dumps(rep, indent=2, allow_nan=False))
        return 0
    nb = rep["neighbour_cutoffs_hz"]
    rows = [
        ("design", rep["name"]),
        ("window", f"T = {rep['T_s']:g} s, N = {rep['N']} intervals, {rep['ntaps']} taps"
                   f" ({rep['lead']} future)"),
        ("cutoff", f"{rep['cutoff_hz']:.6g} Hz (target {rep['target_hz']:g} Hz, "
                   f"{100 * rep['relative_error']:+.2f} %)"),
        ("neighbours", f"N+step: {fmt(nb[0])} Hz, N-step: {fmt(nb[1])} Hz"),
        ("asymptotic", f"{fmt(rep['asymptotic_cutoff_hz'])} Hz (continuous kernel)"),
        ("delay", f"{rep['delay_s']:.6g} s (xi = {rep['xi']:.6g})"),
        ("exactness", f"polynomials of degree <= {rep['exactness_degree']}"),
        ("noise l1", f"{rep['noise_l1']:.6g} (sum|h|)"),
        ("noise l2", f"{rep['noise_l2']:.6g} (sqrt(sum h^2))"),
        ("truncation", f"{rep['truncation_moment']:.6g} (bound = M * this)"),
        ("stopband", f"max {fmt(rep['stopband_max_db'], '.2f')} dB above 2 fc, first lobe "
                     f"{fmt(rep['first_lobe_db'], '.2f')} dB at "
                     f"{fmt(rep['first_lobe_hz'], '.4g')} Hz, roll-off "
                     f"{fmt(rep['rolloff_db_per_decade'], '.1f')} dB/decade"),
    ]
    if "comparison" in rep:
        c = rep["comparison"]
        rows.append(("compare", f"{c['name']} (-3 dB at {c['cutoff_hz']:.6g} Hz)"))
        rows.append(("plot", rep["plot"]))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}} : {v}")
    return 0



def _finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def register(sub: Any) -> None:
    """Add the ``design`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "design", help="tune a Jacobi differentiator to a cutoff and print its design table",
        description=_wrap("Choose the window of a Jacobi differentiator so that its realized "
                    "-3 dB cutoff is closest to --cutoff, and report window, taps, delay, "
                    "exactness, noise gains and stopband level."),
        epilog=_DESIGN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fs", type=float, required=True, help="sampling rate in Hz")
    add_jacobi_options(p, cutoff_required=True)
    p.add_argument("--butter-order", type=int, default=6,
                        help="Butterworth order per pass of the --plot comparison (6)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--plot", metavar="FILE", help="write the Bode comparison with a "
                        "Butterworth + difference tuned to the same cutoff")
    p.set_defaults(func=run)
