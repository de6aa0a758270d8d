"""``jacobidiff apply``: differentiate the columns of a CSV/NPY file (or CSV on stdin)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validation as check
from ..io import STDIN, column_index, read_npy, read_table, uniform_rate, write_table
from ..specs import parse_filter_spec, to_float
from ._common import JACOBI_DEFAULTS, CLIError, add_jacobi_options, design_from_args, one_line
from ._common import wrap as _wrap

_APPLY_EPILOG = """examples:
  jacobidiff apply signal.csv --order 1 --kind central --edges shrink
  jacobidiff apply signal.csv --order 1 --cutoff 8 --kind central --edges trim
  jacobidiff apply signal.csv --column x --filter "central:kappa=2,q=2,T=0.2" --out dx.csv
  jacobidiff apply samples.npy --fs 1000 --order 2 --cutoff 20 --out d2x.npy
  python make_signal.py | jacobidiff apply - --order 1 --cutoff 8 > dx.csv

input: CSV (optional header) or NPY (1-D, or 2-D samples x columns), or - for CSV on
standard input; the time column
(--time, default the first) gives fs unless --fs is given. Output columns: t (the instant
each estimate refers to, t_i - delay) then one derivative estimate per signal column.
Without --cutoff and --filter the band is estimated from the data and the design chosen
for it (jacobidiff.differentiate); with --edges shrink the boundary samples come from the
shorter nested design it chose.
"""



def _from_data(args: argparse.Namespace, x: np.ndarray, fs: float) -> Any:
    """The filter of :func:`jacobidiff.differentiate` for the columns ``x`` (band from data)."""
    import warnings

    from ..differentiate import differentiate

    for name in ("kappa", "mu", "q", "xi", "minimize", "min_attenuation", "stopband",
                 "samples", "kappas", "qs"):
        if getattr(args, name) != JACOBI_DEFAULTS[name]:
            raise CLIError(f"--{name.replace('_', '-')} needs --cutoff (without it the band "
                           "and the design come from the data)")
    if args.strict:
        raise CLIError("--strict needs --cutoff")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = differentiate(x, fs, args.order, kind=args.kind, axis=0, noise=args.noise,
                               max_delay=args.max_delay, reject=args.reject)
    for w in caught:
        print(f"jacobidiff: warning: {one_line(w.message)}", file=sys.stderr)
    band = result.band
    assert band is not None  # no cutoff given: the band is estimated
    print(f"band estimated from the data: cutoff {result.cutoff:.6g} Hz (signal edge "
          f"{band.edge:.6g} Hz, noise sigma {band.noise_sigma:.6g})", file=sys.stderr)
    return result.filter


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff apply``; returns the exit status."""
    path = args.input
    suffix = Path(path).suffix.lower()
    if path == STDIN:
        header, values = read_table(path)
        path = "<stdin>"
    elif suffix == ".csv":
        header, values = read_table(path)
    elif suffix == ".npy":
        header, values = None, read_npy(path)
    else:
        raise CLIError(f"input {path} must end in .csv or .npy (or be - for CSV on stdin)")
    width = values.shape[1]
    if args.fs is not None and args.time is not None:
        raise CLIError("give either --fs or --time, not both")
    if args.fs is not None:
        fs = to_float("--fs", args.fs)
        if not (math.isfinite(fs) and fs > 0):
            raise CLIError(f"--fs must be a positive number, got {args.fs}")
        tcol: int | None = None
        t0 = 0.0
    else:
        tcol = column_index(args.time if args.time is not None else "0", header, width)
        fs = uniform_rate(values[:, tcol], path)
        t0 = float(values[0, tcol])
    if args.column:
        cols = [column_index(c, header, width) for c in args.column]
    else:
        cols = [j for j in range(width) if j != tcol]
    if not cols:
        raise CLIError(f"{path} has no signal column besides the time column")
    if args.filter is not None:
        for name in JACOBI_DEFAULTS:
            if getattr(args, name) != JACOBI_DEFAULTS[name]:
                raise CLIError(f"--filter and --{name.replace('_', '-')} cannot be combined "
                               "(put it in the filter spec)")
    if args.out is not None and Path(args.out).suffix.lower() not in (".csv", ".npy"):
        raise CLIError(f"--out {args.out} must end in .csv or .npy")
    x = check.signal("x", values[:, cols], axis=0)  # bad data fails before any design
    if args.filter is not None:
        filt = parse_filter_spec(args.filter).build(fs, args.order)
    elif args.cutoff is None:
        filt = _from_data(args, x, fs)
    else:
        d, warned = design_from_args(args, fs, samples=x.shape[0])
        for message in warned:
            print(f"jacobidiff: warning: {message}", file=sys.stderr)
        filt = d.filter_with_edges
    result = filt.apply(x, axis=0, edges=args.edges)
    if args.edges == "trim":
        t, y = np.asarray(result.t) + t0, np.asarray(result.y)
    else:
        y = np.asarray(result)
        t = t0 + np.arange(x.shape[0]) / fs - filt.delay
    base = [header[j] if header is not None else f"x{j}" for j in cols]
    names = ["t", *(f"d{filt.order}_{b}" for b in base)]
    write_table(args.out, names, np.column_stack([t, y]))
    if args.out is not None:
        print(f"{filt.name}: {y.shape[0]} estimates of {len(cols)} column(s), delay "
              f"{filt.delay:.6g} s, fs {fs:.6g} Hz -> {args.out}", file=sys.stderr)
    return 0


def register(sub: Any) -> None:
    """Add the ``apply`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "apply", help="differentiate the columns of a CSV/NPY file",
        description=_wrap("Estimate the derivative of each signal column; the output has the "
                    "instants the estimates refer to and the estimates."),
        epilog=_APPLY_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", help="input .csv or .npy file, or - for CSV on stdin")
    p.add_argument("--fs", type=float, default=None,
                       help="sampling rate in Hz (instead of a time column)")
    p.add_argument("--time", default=None, metavar="COL",
                       help="time column, by name or index (default 0 when --fs is absent)")
    p.add_argument("--column", action="append", metavar="COL",
                       help="signal column by name or index (repeatable; default all others)")
    p.add_argument("--edges", default="nan", choices=["nan", "shrink", "trim"],
                       help="incomplete windows: NaN, one-sided kernels, or dropped")
    p.add_argument("--filter", metavar="SPEC", default=None,
                       help='filter spec "kind:key=value,..." instead of the design')
    p.add_argument("--out", metavar="FILE", default=None,
                       help="output .csv or .npy (default: CSV on stdout)")
    add_jacobi_options(p, cutoff_required=False)
    p.set_defaults(func=run)
