"""``jacobidiff gui``: the interactive designer in the browser (extra ``jacobidiff[gui]``)."""

from __future__ import annotations

import argparse
import importlib.util
import socket
from typing import Any

from ._common import CLIError
from ._common import wrap as _wrap

DEFAULT_PORT = 5006

_EPILOG = """examples:
  jacobidiff gui                         # serves and opens http://127.0.0.1:5006/jacobidiff
  jacobidiff gui --port 8080 --no-browser

The page is served from this machine only (127.0.0.1) with the JavaScript and CSS of the
installed Panel and Bokeh packages: it works offline. The design is kept in the address
(share it to share the design). Ctrl+C stops the server.
"""


def run(args: argparse.Namespace) -> int:
    """Run ``jacobidiff gui``; returns the exit status (serves until interrupted)."""
    port = args.port
    if not 1 <= port <= 65535:
        raise CLIError(f"--port must be in [1, 65535], got {port}")
    missing = [m for m in ("panel", "bokeh") if importlib.util.find_spec(m) is None]
    if missing:
        raise CLIError(f"jacobidiff gui needs {' and '.join(missing)}: "
                       "pip install 'jacobidiff[gui]'")
    with socket.socket() as probe:  # a clear message before the server starts
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as exc:
            raise CLIError(f"cannot serve on 127.0.0.1:{port}: {exc.strerror or exc}") from None
    from ..gui import serve

    print(f"jacobidiff designer at http://127.0.0.1:{port}/jacobidiff (Ctrl+C stops it)",
          flush=True)
    try:
        serve(port, show=not args.no_browser)
    except KeyboardInterrupt:
        return 0
    except OSError as exc:
        raise CLIError(f"cannot serve on 127.0.0.1:{port}: {exc.strerror or exc}") from None
    return 0


def register(sub: Any) -> None:
    """Add the ``gui`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser(
        "gui", help="the interactive designer in the browser (needs jacobidiff[gui])",
        description=_wrap("Serve the interactive designer on 127.0.0.1: design by cutoff or "
                          "window, Bode / group delay / normalized amplitude / taps, "
                          "comparators and saved designs as overlays, the automatic design "
                          "with its runners-up, a time-domain tab, and exports (spec JSON, "
                          "Python, C, PNG, SVG)."),
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"TCP port on 127.0.0.1 (default {DEFAULT_PORT})")
    p.add_argument("--no-browser", action="store_true",
                   help="do not open a browser window (print the address only)")
    p.set_defaults(func=run)
