"""Command-line interface of robid (``python -m robid``).

Commands::

    robid identify --dataset emps --data PATH [--model idim|energy|power|mf-power]
                   [--differentiator butterworth|jacobi|jacobi-source] [--matlab-compat]
                   [--asymmetric] [--method ols|wls|lsmr]
                   [--validate PATH2] [--simulate] [--json]
    robid reproduce NAME [--json] [--quick]
    robid reproduce --list

Errors are reported as one line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

DATASETS: tuple[str, ...] = ("emps",)
MODELS: tuple[str, ...] = ("idim", "energy", "power", "mf-power")
DIFFERENTIATORS: tuple[str, ...] = ("butterworth", "jacobi", "jacobi-source")
METHODS: tuple[str, ...] = ("ols", "wls", "lsmr")


class CLIError(Exception):
    """A user error: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise CLIError(f"{self.prog}: {message} (see --help)")


def _identify(args: argparse.Namespace) -> int:
    from .datasets import load_emps
    from .pipelines.emps_models import EMPSStudy

    run = load_emps(args.data)
    compat = bool(args.matlab_compat)
    study = EMPSStudy(model=args.model, differentiator=args.differentiator,
                      matlab_compat=compat, asymmetric=args.asymmetric, method=args.method)
    fitted = study.fit(run)
    robot = study.robot
    out: dict[str, Any] = {
        "model": args.model,
        "dataset": args.dataset,
        "data": str(args.data),
        "robot": type(robot).__name__ + (" (asymmetric friction)" if args.asymmetric else ""),
        "differentiator": fitted.label,
        "matlab_compat": compat,
        "method": args.method,
        "residual_scale": ("std(e), ddof=1" if fitted.residual_scale == "std"
                           else "||e||/sqrt(r-c)"),
        "parameters": fitted.parameters(),
        "cond": fitted.cond,
        "relative_residual_percent": fitted.relative_residual_percent,
        "n_equations": fitted.n_equations,
        "validation": None,
        "simulation": None,
    }
    runs = [("estimation", run)]
    if args.validate is not None:
        run2 = load_emps(args.validate)
        pred = study.predict(fitted, run2)
        out["validation"] = {"data": str(args.validate),
                             "relative_residual_percent": pred.relative_residual_percent,
                             "cond": pred.cond, "n_equations": pred.n_equations}
        runs.append(("validation", run2))
    if args.simulate:
        from .pipelines.emps import ButterworthCentralDifference
        from .pipelines.emps_simulation import simulate_closed_loop, simulation_errors

        ref = ButterworthCentralDifference(matlab_compat=compat)
        out["simulation"] = {
            label: simulation_errors(simulate_closed_loop(r, fitted.estimates, robot=robot),
                                     r, ref).as_dict()
            for label, r in runs}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"EMPS {args.model.upper()}-{args.method.upper()}  data: {args.data}")
    print(f"differentiator: {fitted.label}  matlab_compat: {compat}  "
          f"std scale: {out['residual_scale']}")
    print(f"{'parameter':<10} {'unit':<6} {'estimate':>12} {'std':>10} {'rel. std %':>10}")
    for name, p in out["parameters"].items():
        print(f"{name:<10} {p['unit']:<6} {p['estimate']:>12.4f} {p['std']:>10.4f} "
              f"{p['relative_std_percent']:>10.4f}")
    print(f"cond(W) = {out['cond']:.4f}   ||Y-WX||/||Y|| = "
          f"{out['relative_residual_percent']:.4f} %   equations = {out['n_equations']}")
    if out["validation"]:
        v = out["validation"]
        print(f"cross test on {v['data']}: ||Y2-W2X||/||Y2|| = "
              f"{v['relative_residual_percent']:.4f} %   cond(W2) = {v['cond']:.4f}")
    if out["simulation"]:
        for label, errs in out["simulation"].items():
            print(f"closed-loop re-simulation ({label}): " + "  ".join(
                f"{k} {e:.4g} %" for k, e in errs.items()))
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    try:
        from .reproduce import STUDIES
    except ImportError as exc:
        raise CLIError(f"reproduce: robid.reproduce is not available ({exc})") from None
    if args.list:
        if args.name is not None:
            raise CLIError("reproduce: give either NAME or --list, not both")
        for name in sorted(STUDIES):
            study = STUDIES[name]
            text = getattr(study, "description", None) or getattr(study, "title", None) or ""
            print(f"{name}\t{text}".rstrip())
        return 0
    if args.name is None:
        raise CLIError("reproduce: give a study NAME or --list")
    if args.name not in STUDIES:
        raise CLIError(f"reproduce: unknown study {args.name!r}; available: "
                       f"{', '.join(sorted(STUDIES))}")
    study = STUDIES[args.name]
    result = study.run(quick=bool(args.quick))
    if args.json:
        print(json.dumps(result, indent=2, default=_jsonable))
    else:
        print(study.render(result))
    return 0


def _jsonable(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (errors raise :class:`CLIError`)."""
    parser = _Parser(prog="robid", description="Robot dynamic identification.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    ident = sub.add_parser("identify", help="identify a model from measured data")
    ident.add_argument("--dataset", required=True, choices=DATASETS,
                       help="data format (emps: EMPS benchmark .mat/.csv/.npz)")
    ident.add_argument("--data", required=True, help="estimation run file")
    ident.add_argument("--model", default="idim", choices=MODELS,
                       help="identification model: idim (benchmark processing), energy, "
                            "power, mf-power (modulating functions + power)")
    ident.add_argument("--differentiator", default="butterworth", choices=DIFFERENTIATORS,
                       help="butterworth: benchmark reference (Butterworth 4 @ 100 Hz + "
                            "central differences); jacobi: central Jacobi kappa=mu=2, q=2 "
                            "tuned to the same bandwidth; jacobi-source: the same with the "
                            "source's windows 0.1/0.2/0.24 s")
    ident.add_argument("--matlab-compat", action="store_true",
                       help="MATLAB filtfilt padding and decimate sample phase, std(e) as "
                            "residual scale (reproduces the published values); default: "
                            "scipy defaults and ||e||/sqrt(r-c)")
    ident.add_argument("--asymmetric", action="store_true",
                       help="direction-dependent viscous and Coulomb friction")
    ident.add_argument("--method", default="ols", choices=METHODS, help="least squares")
    ident.add_argument("--validate", default=None, metavar="PATH2",
                       help="second run: cross test (force prediction)")
    ident.add_argument("--simulate", action="store_true",
                       help="closed-loop re-simulation of the run(s), relative errors")
    ident.add_argument("--json", action="store_true", help="print JSON")
    ident.set_defaults(func=_identify)
    rep = sub.add_parser("reproduce", help="reproduce a study of the source")
    rep.add_argument("name", nargs="?", default=None, help="study name (see --list)")
    rep.add_argument("--list", action="store_true", help="list the studies")
    rep.add_argument("--json", action="store_true", help="print JSON")
    rep.add_argument("--quick", action="store_true", help="reduced version")
    rep.set_defaults(func=_reproduce)
    return parser


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return " ".join(text.split())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (errors: one line on stderr, status 2)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args))
    except CLIError as exc:
        print(f"robid: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (ValueError, TypeError, OSError, KeyError) as exc:
        print(f"robid: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # never a traceback for a user
        print(f"robid: error: internal error ({type(exc).__name__}: {_one_line(exc)})",
              file=sys.stderr)
        return 2
