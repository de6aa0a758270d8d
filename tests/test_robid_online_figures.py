"""The online figure script runs in --quick mode and writes non-blank PNGs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_quick_online_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import matplotlib.image as mpimg

    spec = importlib.util.spec_from_file_location("robid_online_fig",
                                                  ROOT / "figures" / "robid_online.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--quick", "--out", str(tmp_path)]) == 0
    names = [Path(line).name for line in capsys.readouterr().out.splitlines()]
    assert names == ["robid_online_iterative.png", "robid_online_simplified.png",
                     "robid_online_didim.png", "robid_online_payload.png"]
    for n in names:
        p = tmp_path / n
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        img = mpimg.imread(p)
        assert img.shape[0] > 200 and np.std(img) > 0.01
