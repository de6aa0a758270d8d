"""Command-line interface of jacobidiff (``python -m jacobidiff`` / ``jacobidiff``).

One module per command (``design``, ``compare``, ``apply``, ``demo``, ...), each with a
``register(subparsers)`` that adds its parser and a ``run(args)`` that returns the exit
status. The analysis they print lives in the library (:mod:`jacobidiff.metrics`,
:mod:`jacobidiff.specs`, :mod:`jacobidiff.io`). Errors are one line on stderr with exit
status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import apply, compare, demo, design, export, gui, pareto
from ._common import CLIError, Parser, one_line

__all__ = ["COMMANDS", "CLIError", "build_parser", "main"]

#: The command modules, in the order ``--help`` lists them.
COMMANDS = (design, compare, apply, pareto, export, demo, gui)

_MAIN_EPILOG = """examples (each command has its own --help):
  jacobidiff design --order 1 --cutoff 8 --fs 100 --kind central --json
  jacobidiff compare --fs 100 --filter "central:q=2,T=0.2" --filter "savgol:window_length=21,\
polyorder=3"
  jacobidiff apply signal.csv --order 1 --cutoff 8 --out dx.csv
  jacobidiff export --filter "causal:q=1,cutoff=25" --fs 1000 --format c --dtype q15 \
--out gen/
  jacobidiff pareto --order 1 --cutoff 20 --fs 1000 --plot pareto.png
  jacobidiff demo
  jacobidiff gui --port 5006
"""


def build_parser() -> argparse.ArgumentParser:
    """The ``jacobidiff`` argument parser, one subcommand per module of :data:`COMMANDS`."""
    parser = Parser(prog="jacobidiff", description=__doc__, epilog=_MAIN_EPILOG,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return the exit status; errors are one line on stderr, status 2."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, already printed)
        return exc.code if isinstance(exc.code, int) else 2
    try:
        return int(args.func(args))
    except BrokenPipeError:  # e.g. piped into `head`: stop quietly
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (ValueError, TypeError, OSError, LookupError, ArithmeticError,
            NotImplementedError) as exc:
        print(f"jacobidiff: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # never a traceback on the command line
        print(f"jacobidiff: error: unexpected {type(exc).__name__}: {one_line(exc)}",
              file=sys.stderr)
        return 2
