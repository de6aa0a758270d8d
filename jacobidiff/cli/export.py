"""``jacobidiff export``: a filter as C99, CMSIS-DSP arrays, a JSON spec, NPZ or CSV."""

from __future__ import annotations

import argparse
from typing import Any

from ..export import EXPORT_DTYPES, FORMATS, export_filter
from ..filters import FIRFilter
from ..specs import parse_filter_spec
from ._common import CLIError
from ._common import wrap as _wrap

_EPILOG = """examples:
  jacobidiff export --filter "causal:kappa=2,mu=2,q=1,T=0.03,rule=exact" --order 1 \\
      --fs 1000 --format c --dtype double --out gen/
  jacobidiff export --filter "causal:q=1,cutoff=25" --order 1 --fs 1000 \\
      --format c --dtype q15 --method moment --input-range 0.5 --out gen/ --name velocity
  jacobidiff export --filter "central:kappa=2,q=2,T=0.2" --order 1 --fs 100 \\
      --format cmsis --dtype q31 --block-size 64 --out gen/
  jacobidiff export --filter "central:kappa=2,q=2,T=0.2" --fs 100 --format json --out specs/
  jacobidiff compare --spec specs/jd_filter.json     # reads the exported spec back

formats: c (NAME.h, NAME.c: taps, ring-buffer state, init/reset/step/process_block),
  cmsis (NAME_cmsis.h/.c: time-reversed coefficients and state for arm_fir_init_*),
  json (the spec file of 'compare --spec'), npz and csv (taps and metadata).
dtypes: double, float, q15 (int16 taps, int64 accumulator), q31 (int32 taps, int64
  accumulator); fixed-point outputs are rounded half away from zero and saturated.
Files are written to a temporary directory first and moved into --out together.
"""


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff export``; returns the exit status."""
    spec = parse_filter_spec(args.filter)
    if args.fs <= 0 or args.fs != args.fs:
        raise CLIError(f"--fs must be a positive number, got {args.fs}")
    filt = spec.build(args.fs, args.order)
    if not isinstance(filt, FIRFilter):
        raise CLIError(f"export needs an FIR filter; {spec.kind!r} is realized as "
                       f"{type(filt).__name__} (IIR), use causal, central, fir or savgol")
    out = export_filter(filt, args.format, dtype=args.dtype, name=args.name,
                        block_size=args.block_size, method=args.method,
                        input_range=args.input_range, spec=spec if args.format == "json"
                        else None)
    paths = out.write(args.out)
    q = out.quantized
    print(f"filter : {filt.name}")
    print(f"taps   : {filt.ntaps}, delay {filt.delay:.6g} s"
          + (f" (+{filt.lead} future samples; the C step lags by them)" if filt.lead else ""))
    if q is not None and q.dtype != "float32":
        print(f"exact  : degree {q.exactness_degree} kept by the {q.dtype} taps "
              f"(design: {q.source_degree}, method {q.method})")
        print(f"scale  : taps * {q.scale_multiplier} * 2^{q.shift}, output shift "
              f"{q.output_shift}, one output LSB = {q.output_lsb:.6g} (per unit full scale)")
        print(f"room   : accumulator {q.accumulator_headroom_bits:.2f} bits, output "
              f"{q.output_headroom_bits:.2f} bits for |x| <= {q.input_range:g} of full scale")
    else:
        print(f"exact  : degree {filt.exactness_degree}")
    for p in paths:
        print(f"wrote  : {p}")
    return 0


def register(sub: Any) -> None:
    """Add the ``export`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "export", help="write a filter as C, CMSIS-DSP arrays, a JSON spec, NPZ or CSV",
        description=_wrap("Realize the filter given by --filter at --fs and write it in a "
                          "deployable form; fixed-point dtypes report the exactness degree "
                          "that survives and the headroom."),
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--filter", required=True, metavar="SPEC",
                   help='filter spec "kind:key=value,..." as for compare --filter')
    p.add_argument("--order", type=int, default=1, help="derivative order (default 1)")
    p.add_argument("--fs", type=float, required=True, help="sampling rate in Hz")
    p.add_argument("--format", required=True, choices=list(FORMATS))
    p.add_argument("--dtype", default="double", choices=list(EXPORT_DTYPES),
                   help="tap storage (default double; json ignores it)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--name", default="jd_filter",
                   help="C identifier for files, functions and macros (default jd_filter)")
    p.add_argument("--method", default="round", choices=["round", "moment"],
                   help="q15/q31 taps: plain rounding or moment-preserving (default round)")
    p.add_argument("--input-range", type=float, default=1.0, metavar="R",
                   help="largest |input| as a fraction of full scale, in (0, 1] (default 1)")
    p.add_argument("--block-size", type=int, default=32, metavar="B",
                   help="cmsis: samples per arm_fir call (default 32)")
    p.set_defaults(func=run)
