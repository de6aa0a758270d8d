"""Pieces shared by the ``jacobidiff`` commands: the parser, errors, Jacobi options."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from ..specs import check_rule, to_float

if TYPE_CHECKING:
    from ..filters import Filter
    from ..tuning import Design, Match

RULE_CHOICES = ["trapezoidal", "midpoint", "simpson", "product", "exact"]


class CLIError(ValueError):
    """A user error reported as one line on stderr (exit status 2)."""


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line on stderr, exit status 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {one_line(message)}", file=sys.stderr)
        raise SystemExit(2)


def one_line(message: object) -> str:
    """``message`` with every run of white space (newlines included) made one space."""
    return " ".join(str(message).split())


def fmt(x: Any, spec: str = ".6g") -> str:
    """A table cell: ``-`` for ``None``, ``spec`` for floats."""
    if x is None:
        return "-"
    if isinstance(x, float):
        return format(x, spec)
    return str(x)


def wrap(text: str) -> str:
    """A command description wrapped to 88 columns."""
    import textwrap

    return textwrap.fill(text, width=88)


def matched_butterworth(order: int, butter_order: int, target: float, fs: float,
                        zero_phase: bool) -> Match:
    """Butterworth + difference whose realized ``-3dB`` cutoff matches ``target``."""
    from ..comparators import ButterworthDifference
    from ..tuning import match_cutoff

    def butter(fb: float) -> ButterworthDifference:
        return ButterworthDifference(order, butter_order, fb, zero_phase=zero_phase)

    return match_cutoff(lambda fb: butter(fb).realize(fs), target, target * 0.2,
                        min(fs / 2 * 0.999, target * 5))


def save_bode(filters: Sequence[Filter], out: str, title: str,
              labels: Sequence[str] | None = None) -> Path:
    """Write the Bode plot of ``filters`` (log frequency) to ``out``; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..plotting import bode_plot

    fs_max = max(f.fs for f in filters)
    grid = np.geomspace(fs_max / 2e4, fs_max / 2, 2000)
    fig, _ = bode_plot(list(filters), grid, log_frequency=True, title=title,
                       labels=labels)
    path = Path(out)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
    return path


def design_from_args(args: argparse.Namespace, fs: float, samples: int | None = None
                     ) -> tuple[Design, tuple[str, ...]]:
    """The :func:`jacobidiff.design` the Jacobi options of ``args`` ask for.

    Options left out (``--kappa``, ``--mu``, ``--q``, ``--xi``) are chosen by the
    automatic design. Returns the design and the messages of the relaxation warnings it
    raised (the command prints them on stderr).
    """
    import warnings

    from ..tuning import design

    if args.cutoff is None:
        raise CLIError("--cutoff is required (target -3 dB cutoff in Hz)")
    check_rule(args.kind, args.rule)
    xi: float | str | None = (args.xi if args.xi in (None, "optimal")
                              else to_float("--xi", args.xi))
    mu = args.kappa if args.mu is None else args.mu
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d = design(args.order, args.cutoff, fs, kind=args.kind, kappa=args.kappa, mu=mu,
                   q=args.q, xi=xi, rule=args.rule, minimize=args.minimize,  # type: ignore[arg-type]
                   noise=args.noise, max_delay=args.max_delay,
                   min_attenuation=args.min_attenuation, stopband=args.stopband,
                   samples=samples if args.samples is None else args.samples,
                   reject=args.reject, strict=args.strict, kappas=args.kappas, qs=args.qs)
    return d, tuple(one_line(w.message) for w in caught)


#: Defaults of the Jacobi options (``apply --filter`` refuses any other value).
JACOBI_DEFAULTS: dict[str, Any] = {"cutoff": None, "kind": "causal", "kappa": None, "mu": None,
                                   "q": None, "xi": None, "rule": "exact", "minimize": None,
                                   "kappas": None, "qs": None, "noise": None,
                                   "max_delay": None, "min_attenuation": None,
                                   "stopband": None, "samples": None, "reject": None,
                                   "strict": False}


def add_jacobi_options(p: argparse.ArgumentParser, *, cutoff_required: bool) -> None:
    """The options of a tuned Jacobi design (``--order``, ``--cutoff``, ``--kappa`` ...)."""
    g = p.add_argument_group("Jacobi design (tuned to --cutoff; parameters left out are "
                             "chosen automatically)")
    g.add_argument("--order", type=int, default=1, help="derivative order n (default 1)")
    g.add_argument("--cutoff", type=float, required=cutoff_required, default=None,
                   help="target -3 dB cutoff in Hz")
    g.add_argument("--kind", default="causal", choices=["causal", "central"],
                   help="causal (on-line, delayed) or central (off-line, zero delay)")
    g.add_argument("--kappa", type=float, default=None, help="weight exponent at the newest "
                   "(future) end (default: chosen)")
    g.add_argument("--mu", type=float, default=None, help="weight exponent at the oldest end "
                   "(default: kappa if given, else chosen)")
    g.add_argument("--q", type=int, default=None, help="truncation order (default: chosen)")
    g.add_argument("--xi", default=None, help="delay ratio of causal designs: 'optimal' "
                   "or a number in [0, 1] (default: chosen)")
    g.add_argument("--rule", default="exact", choices=RULE_CHOICES,
                   help="discretization rule (default exact)")
    g.add_argument("--minimize", default=None,
                   choices=["mse", "noise_l2", "noise_l1", "delay", "attenuation"],
                   help="what the automatic choice minimizes (default mse; attenuation is "
                   "maximized)")
    g.add_argument("--noise", type=float, default=None, metavar="SIGMA",
                   help="white-noise standard deviation of the data for the mse objective")
    g.add_argument("--max-delay", type=float, default=None, metavar="S",
                   help="largest delay in seconds (causal designs)")
    g.add_argument("--min-attenuation", type=float, default=None, metavar="DB",
                   help="smallest attenuation in dB beyond --stopband")
    g.add_argument("--stopband", type=float, default=None, metavar="HZ",
                   help="stopband edge in Hz (default 2 cutoff)")
    g.add_argument("--samples", type=int, default=None,
                   help="record length the window and its edge design must fit")
    g.add_argument("--reject", type=float, nargs="+", default=None, metavar="HZ",
                   help="frequencies in Hz where the response must be exactly zero")
    g.add_argument("--strict", action="store_true",
                   help="fail instead of relaxing an infeasible request")
    g.add_argument("--kappas", type=float, nargs="+", default=None,
                   help="kappa values searched when kappa is free")
    g.add_argument("--qs", type=int, nargs="+", default=None,
                   help="q values searched when q is free")

