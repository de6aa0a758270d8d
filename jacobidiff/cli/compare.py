"""``jacobidiff compare``: several filters, one metrics table and one Bode plot."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..metrics import filter_metrics
from ..specs import FilterSpec, load_spec_file, parse_filter_spec, to_float, to_int
from ._common import CLIError, fmt, save_bode
from ._common import wrap as _wrap

_COMPARE_EPILOG = """examples:
  jacobidiff compare --fs 100 --order 1 \\
      --filter "central:kappa=2,mu=2,q=2,T=0.2" \\
      --filter "butterworth:filter_order=6,cutoff=8" \\
      --filter "savgol:window_length=21,polyorder=3" --plot compare.png
  jacobidiff compare --spec filters.toml --json

filter kinds and keys (kind:key=value,...):
  causal       order kappa mu q xi rule label and one of T (s), N (intervals), cutoff (Hz)
  central      order kappa mu q rule label and one of T, N, cutoff
  butterworth  order filter_order cutoff zero_phase label
  fir          order numtaps cutoff window central label
  savgol       order window_length polyorder pos label
spec file (.toml or .json): fs, order, and a list 'filters' of tables with 'kind'.
"""

def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff compare``; returns the exit status."""
    specs: list[FilterSpec] = []
    settings: dict[str, Any] = {}
    if args.spec:
        settings, specs = load_spec_file(args.spec)
    specs += [parse_filter_spec(s) for s in args.filter or []]
    if not specs:
        raise CLIError("give at least one --filter or a --spec file")
    fs = args.fs if args.fs is not None else settings.get("fs")
    if fs is None:
        raise CLIError("the sampling rate is missing: give --fs or 'fs' in the spec file")
    fs = to_float("fs", fs)
    order = args.order if args.order is not None else to_int("order", settings.get("order", 1))
    filters = [s.build(fs, order) for s in specs]
    labels = [s.label or f.name for s, f in zip(specs, filters, strict=True)]
    rows = [filter_metrics(f, name) for f, name in zip(filters, labels, strict=True)]
    result: dict[str, Any] = {"fs": fs, "filters": [r.as_dict() for r in rows]}
    if args.plot:
        result["plot"] = str(save_bode(filters, args.plot, title=f"fs = {fs:g} Hz",
                                           labels=labels))
    if args.json:
        print(json.dumps(result, indent=2, allow_nan=False))
        return 0
    head = ["#", "cutoff Hz", "delay s", "taps", "exact", "noise l1", "noise l2",
            "stop dB", "lobe dB", "dB/dec"]
    table = [head]
    for i, r in enumerate(rows, 1):
        table.append([str(i), fmt(r.cutoff_hz, ".5g"), fmt(r.delay_s, ".5g"),
                      fmt(r.ntaps), fmt(r.exactness_degree),
                      fmt(r.noise_l1, ".5g") + ("*" if r.noise_l2_method == "parseval" else ""),
                      fmt(r.noise_l2, ".5g") + ("*" if r.noise_l2_method == "parseval" else ""),
                      fmt(r.stopband_max_db, ".1f"), fmt(r.first_lobe_db, ".1f"),
                      fmt(r.rolloff_db_per_decade, ".1f")])
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    for row in table:
        print("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
    for i, r in enumerate(rows, 1):
        print(f"{i}: {r.name}")
    if any(r.noise_l2_method == "parseval" for r in rows):
        print("*: IIR filter, noise l1 from its impulse response, noise l2 from its response "
              "(Parseval)")
    if args.plot:
        print(f"wrote {result['plot']}")
    return 0



def register(sub: Any) -> None:
    """Add the ``compare`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "compare", help="compare several filters: metrics table and one Bode plot",
        description=_wrap("Realize the filters given by --filter and/or --spec at --fs and "
                    "report cutoff, delay, taps, exactness, noise gains and stopband level."),
        epilog=_COMPARE_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--filter", action="append", metavar="SPEC",
                         help='filter spec "kind:key=value,..." (repeatable)')
    p.add_argument("--spec", metavar="FILE", help="TOML or JSON file of filters")
    p.add_argument("--fs", type=float, default=None, help="sampling rate in Hz")
    p.add_argument("--order", type=int, default=None,
                         help="default derivative order of the filters (1)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--plot", metavar="FILE", help="write the Bode plot of all filters")
    p.set_defaults(func=run)
