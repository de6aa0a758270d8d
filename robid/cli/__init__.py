"""Command-line interface of robid (``python -m robid``), one module per command.

Commands::

    robid identify --data PATH --robot 1r|pendulum|2r|emps
                   [--time NAME | --fs HZ] [--position A,B] [--torque C,D]
                   [--model idim|energy|power|mf-power] [--differentiator butterworth|jacobi]
                   [--cutoff HZ] [--filter-order M] [--kappa K] [--mu M] [--q Q] [--rule R]
                   [--method ols|wls|lsmr] [--decimation ND] [--trim S] [--intervals S,...]
                   [--json] [--quiet]
    robid identify --dataset emps --data PATH [--model ...] [--differentiator
                   butterworth|jacobi|jacobi-source] [--matlab-compat] [--asymmetric]
                   [--method ...] [--validate PATH2] [--simulate] [--json]
    robid simulate --robot R --output FILE.csv|FILE.npz [--trajectory quintic|fourier]
                   [--seed N] [--fs HZ] [--duration S] [--controller ctpid|pd]
                   [--snr-db DB --snr-kind amplitude|power] [--json] [--quiet]
    robid reproduce NAME [--json] [--quick] [--quiet]
                   [--seeds N --root-seed R] [--scheduler serial|local|tcp://HOST:PORT]
    robid reproduce --list
    robid montecarlo NAME|grid [--seeds N] [--root-seed R]
                   [--scheduler local|serial|tcp://HOST:PORT] [--workers N] [--quick]
                   [--robot R --models M,.. --differentiators D,.. --snr-db DB,..] [--json]
    robid montecarlo --list

``simulate`` writes the columns ``t, q1..qn, tau1..taun`` (plus the true ``qd*``,
``qdd*`` and the reference ``qr*``), which are ``identify``'s default column names, so
``robid simulate --robot 2r --output run.csv`` followed by
``robid identify --robot 2r --data run.csv`` is a complete round trip.

Errors are reported as one line on stderr with exit status 2. Progress bars (tqdm) go to
stderr when it is a terminal, unless ``--quiet``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import identify, montecarlo, reproduce, simulate
from ._common import CLIError, Parser, Progress, one_line

#: The command modules, in ``--help`` order; each has ``register(sub)`` and ``run(args)``.
COMMANDS = (identify, simulate, reproduce, montecarlo)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (errors raise :class:`CLIError`)."""
    parser = Parser(prog="robid", description="Robot dynamic identification.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (errors: one line on stderr, status 2)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args))
    except CLIError as exc:
        message = one_line(exc)
    except (ValueError, TypeError, OSError, KeyError, ImportError) as exc:
        message = one_line(exc)
    except Exception as exc:  # never a traceback for a user
        message = f"internal error ({type(exc).__name__}: {one_line(exc)})"
    finally:
        Progress.close_all()
    print(f"robid: error: {message}", file=sys.stderr)
    return 2


__all__ = ["CLIError", "build_parser", "main"]
