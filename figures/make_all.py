"""Regenerate every figure of the project with one command.

``python figures/make_all.py`` rewrites every PNG in ``figures/`` (and the generated
tables of the docs) from the code and data they name, then the gallery page.
``python figures/make_all.py --quick --out DIR`` runs every script in its reduced mode
into ``DIR`` without touching the docs: that is what CI runs, so a broken figure script
fails the build. EMPS figures need the benchmark data (skipped, with the reason, when the
files are absent).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def commands(quick: bool, out: Path) -> list[list[str]]:
    """The figure commands, in order (each a ``python ...`` argument list)."""
    py = sys.executable
    q = ["--quick"] if quick else []
    return [
        [py, "-m", "jacobidiff", "demo", "--out", str(out / "demo_bode.png")],
        [py, "-m", "figures.chapter3", *q, "--out", str(out)],
        [py, str(HERE / "modfunc_fig2_1.py"), *q, "--outdir", str(out)],
        [py, str(HERE / "robid_tables.py"), *q, "--out", str(out)],
        [py, str(HERE / "robid_online.py"), *q, "--out", str(out)],
        [py, str(HERE / "pareto.py"), *q, "--out", str(out)],
        [py, str(HERE / "closed_loop.py"), "--out", str(out)],
        *([] if quick else [[py, str(HERE / "quantization_table.py")]]),
        [py, str(HERE / "emps_validation.py"), "--out", str(out)],
        *([] if quick else [[py, str(HERE / "emps_comparison.py")],
                            [py, str(HERE / "gallery.py")]]),
    ]


def _emps_available() -> bool:
    from robid.datasets import find_emps_file

    try:
        find_emps_file("DATA_EMPS.mat")
        find_emps_file("DATA_EMPS_PULSES.mat")
    except FileNotFoundError as exc:
        print(f"skipping the EMPS figures: {exc}")
        return False
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="reduced versions (CI)")
    parser.add_argument("--out", type=Path, default=HERE, help="output directory")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    emps = _emps_available()
    for cmd in commands(args.quick, args.out.resolve()):
        if not emps and any("emps_" in part for part in cmd):
            continue
        print("$", " ".join(Path(c).name if c == sys.executable else c for c in cmd),
              flush=True)
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if done.returncode:
            print(done.stdout + done.stderr, file=sys.stderr)
            print(f"make_all: {' '.join(cmd[1:])} failed (exit {done.returncode})",
                  file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
