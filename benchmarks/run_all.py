"""Run every benchmark of the project and record the results in RESULTS.md.

``python benchmarks/run_all.py``. Scripts that write their own section of RESULTS.md do
so; the printed output of the others is recorded verbatim in a section named after the
script, with the machine line. Run it on a quiet machine: the numbers are wall times.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from _report import machine_line, write_section

HERE = Path(__file__).resolve().parent

#: script -> (writes its own section?, title of the recorded section)
SCRIPTS: dict[str, tuple[bool, str]] = {
    "bench_core.py": (True, ""),
    "bench_analysis.py": (True, ""),
    "accuracy_table.py": (True, ""),
    "bench_modfunc.py": (False, "modfunc banks (33 normalized JMF, 5000 samples, best of 20)"),
    "bench_robid.py": (False, "robid offline: Tables 4.2 + 4.3 study and MF system build (s)"),
    "bench_emps.py": (False, "EMPS pipelines (median s)"),
    "bench_online.py": (True, ""),
    "bench_streaming.py": (True, ""),
    "bench_export.py": (True, ""),
    "bench_autodesign_speed.py": (True, ""),
    # PyNumDiff's tuning is read from autodesign_peers_cache.json (--refresh re-runs it)
    "bench_autodesign_peers.py": (True, ""),
    # headless Chromium + the designer; prints "skipped: ..." without Chromium or Panel
    "bench_gui.py": (True, ""),
}


def main() -> int:
    for script, (own, title) in SCRIPTS.items():
        print(f"=== {script}", flush=True)
        out = subprocess.run([sys.executable, str(HERE / script)], capture_output=True,
                             text=True, check=True, cwd=HERE.parent)
        print(out.stdout)
        if not own:
            body = (f"## {title} (`python benchmarks/{script}`)\n\n"
                    f"Machine: {machine_line()}.\n\n```\n{out.stdout.strip()}\n```")
            write_section(script.removesuffix(".py"), body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
