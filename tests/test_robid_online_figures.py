"""The online figure script runs in --quick mode and writes non-blank PNGs."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("robid_online_fig",
                                                  ROOT / "figures" / "robid_online.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _png_ok(p: Path) -> None:
    import matplotlib.image as mpimg

    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(p)
    assert img.shape[0] > 200 and np.std(img) > 0.01


@pytest.mark.parametrize("name", ["iterative", "simplified", "didim", "payload"])
def test_quick_online_figure(name: str, tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    path = getattr(_module(), f"{name}_figure")(True, tmp_path)
    assert path == tmp_path / f"robid_online_{name}.png"
    _png_ok(path)


def test_main_parses_quick_and_out(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    mod = _module()
    calls: list[tuple[bool, Path]] = []
    for name in ("iterative", "simplified", "didim", "payload"):
        def fake(quick: bool, out: Path, name: str = name) -> Path:
            calls.append((quick, out))
            return out / f"{name}.png"
        monkeypatch.setattr(mod, f"{name}_figure", fake)
    assert mod.main(["--quick", "--out", str(tmp_path / "x")]) == 0
    assert calls == [(True, tmp_path / "x")] * 4
    assert capsys.readouterr().out.splitlines()[0].endswith("iterative.png")
