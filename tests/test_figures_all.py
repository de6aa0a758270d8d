"""One command regenerates every figure; in quick mode it must run cleanly."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_make_all_quick_writes_every_figure(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "figures/make_all.py", "--quick", "--out",
                           str(tmp_path)], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    written = {p.name for p in tmp_path.glob("*.png")}
    committed = {p.name for p in (ROOT / "figures").glob("*.png")}
    if "skipping the EMPS figures" in done.stdout:
        committed = {n for n in committed if not n.startswith("emps_")}
    assert committed <= written, sorted(committed - written)
