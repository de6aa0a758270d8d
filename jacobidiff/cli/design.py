"""``jacobidiff design``: tune a Jacobi differentiator to a cutoff and report it."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ..designs import CausalJacobi
from ..metrics import filter_metrics
from ..tuning import Design
from ._common import add_jacobi_options, design_from_args, fmt, matched_butterworth, save_bode
from ._common import wrap as _wrap

_DESIGN_EPILOG = """examples:
  jacobidiff design --order 1 --cutoff 20 --fs 1000 --kind central --samples 2000
  jacobidiff design --order 1 --cutoff 8 --fs 100 --kind central --q 2
  jacobidiff design --order 2 --cutoff 5 --fs 1000 --kind causal --kappa 1 --json
  jacobidiff design --order 1 --cutoff 25 --fs 1000 --max-delay 0.01 --reject 50
  jacobidiff design --order 1 --cutoff 8 --fs 100 --minimize noise_l2 --plot bode.png

parameters not given (--kappa, --mu, --q, --xi) are chosen by the automatic design, which
minimizes --minimize (default: the predicted mean square error) under the constraints;
the table ends with the best runners-up.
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


def _json_value(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def choice_report(d: Design, runners_up: int | None = None) -> dict[str, Any]:
    """Why the design won: objective, constraints, relaxations and the runner-up table."""
    columns, rows = d.runner_up_table()
    rows = rows[1:] if runners_up is None else rows[1:1 + runners_up]
    return {
        "objective": d.objective, "objective_value": _json_value(d.objective_value),
        "predicted_mse": None if d.predicted_mse is None else _json_value(d.predicted_mse),
        "active_constraints": list(d.active_constraints), "relaxed": list(d.relaxed),
        "reject_hz": list(d.reject),
        "edge_design": None if d.edge_filter is None else d.edge_filter.name,
        "runners_up": [{c: _json_value(v) for c, v in zip(columns, row, strict=True)}
                       for row in rows],
    }


def _runner_up_lines(rep: dict[str, Any]) -> list[str]:
    rows = rep["runners_up"]
    if not rows:
        return []
    head = f"{'kind':<8} {'kappa':>6} {'mu':>6} {'q':>3} {'N':>6} {'cutoff Hz':>10} " \
           f"{'delay s':>10} {'noise l2':>10} {'objective':>11}"
    out = ["", f"runners-up ({len(rows)} shown, best first):", head]
    for r in rows:
        out.append(f"{r['kind']:<8} {r['kappa']:>6g} {r['mu']:>6g} {r['q']:>3d} {r['N']:>6d} "
                   f"{fmt(r['cutoff_hz'], '.5g'):>10} {fmt(r['delay_s'], '.4g'):>10} "
                   f"{fmt(r['noise_l2'], '.5g'):>10} {fmt(r['objective'], '.5g'):>11}"
                   + ("" if r["feasible"] else "  (infeasible)"))
    return out


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff design``; returns the exit status."""
    d, warned = design_from_args(args, args.fs)
    for message in warned:
        print(f"jacobidiff: warning: {message}", file=sys.stderr)
    rep = design_report(d)
    rep["choice"] = choice_report(d, None if args.json else args.runners_up)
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
    ch = rep["choice"]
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
        ("chosen by", f"{ch['objective']} = {fmt(ch['objective_value'], '.6g')}"
                      + ("" if ch["predicted_mse"] is None
                         else f" (predicted MSE {ch['predicted_mse']:.6g})")),
        ("constraints", (", ".join(ch["active_constraints"]) or "none") + " active"
                        + (f"; relaxed: {', '.join(ch['relaxed'])}" if ch["relaxed"] else "")),
    ]
    if ch["edge_design"] is not None:
        rows.append(("edges", ch["edge_design"]))
    if "comparison" in rep:
        c = rep["comparison"]
        rows.append(("compare", f"{c['name']} (-3 dB at {c['cutoff_hz']:.6g} Hz)"))
        rows.append(("plot", rep["plot"]))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}} : {v}")
    for line in _runner_up_lines(ch):
        print(line)
    return 0


def _finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def register(sub: Any) -> None:
    """Add the ``design`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "design", help="tune a Jacobi differentiator to a cutoff and print its design table",
        description=_wrap("Choose the window of a Jacobi differentiator so that its realized "
                    "-3 dB cutoff is closest to --cutoff, and every parameter not given, "
                    "and report window, taps, delay, exactness, noise gains, stopband "
                    "level, why it won and the runners-up."),
        epilog=_DESIGN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fs", type=float, required=True, help="sampling rate in Hz")
    add_jacobi_options(p, cutoff_required=True)
    p.add_argument("--butter-order", type=int, default=6,
                        help="Butterworth order per pass of the --plot comparison (6)")
    p.add_argument("--runners-up", type=int, default=5, metavar="K",
                   help="runners-up printed in the table (default 5; --json has all)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--plot", metavar="FILE", help="write the Bode comparison with a "
                        "Butterworth + difference tuned to the same cutoff")
    p.set_defaults(func=run)
