"""The Fig. 2.1 script runs (quick mode) and writes both images."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import matplotlib.image as mpimg

SCRIPT = Path(__file__).resolve().parents[1] / "figures" / "modfunc_fig2_1.py"


def test_figure_script_quick_mode(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--outdir", str(tmp_path)],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    for name in ("modfunc_fig2_1.png", "modfunc_passband_shift.png"):
        path = tmp_path / name
        assert str(path) in done.stdout
        image = mpimg.imread(path)
        assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 300
        assert image[..., :3].std() > 0.05  # not a blank canvas
