"""The chapter-3 figure script and the demo command run and write their PNGs (CI-sized)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXPECTED = ["fig3_1_causal_acceleration.png", "fig3_2_causal_bode.png",
            "fig3_3_causal_parameters.png", "fig3_4_central_errors.png",
            "fig3_5_central_magnitude.png", "fig3_6_central_phase.png",
            "fig3_7_central_parameters.png", "fig4_1_tuning_8hz.png"]


def _png_ok(path: Path) -> None:
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(path)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert np.std(img) > 0.01  # not a blank canvas


def test_quick_figures_are_written(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "figures.chapter3", "--quick", "--out",
                          str(tmp_path)], capture_output=True, text=True, cwd=ROOT, check=True,
                         env={**os.environ, "MPLBACKEND": "Agg"})
    written = [Path(line).name for line in out.stdout.splitlines()]
    assert written == EXPECTED
    for name in EXPECTED:
        _png_ok(tmp_path / name)


def test_demo_writes_the_bode_comparison(tmp_path: Path) -> None:
    target = tmp_path / "sub" / "bode.png"
    out = subprocess.run([sys.executable, "-m", "jacobidiff", "demo", "--order", "1",
                          "--cutoff", "10", "--fs", "200", "--out", str(target)],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    _png_ok(target)
    assert "delay" in out.stdout and str(target) in out.stdout
    line = next(s for s in out.stdout.splitlines() if s.startswith("cutoff"))
    achieved = float(line.split()[2])
    assert achieved == pytest.approx(10.0, rel=0.1)


def test_demo_errors_are_one_line_exit_2(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "jacobidiff", "demo", "--cutoff", "80",
                          "--out", str(tmp_path / "x.png")], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and out.stderr.startswith("jacobidiff: error: cutoff")
    assert not (tmp_path / "x.png").exists()
