"""The gallery page lists every committed figure with a generator, and is up to date."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _gallery():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("gallery", ROOT / "figures" / "gallery.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_figure_has_a_generator_and_the_page_is_current() -> None:
    gallery = _gallery()
    pngs = sorted((ROOT / "figures").glob("*.png"))
    assert pngs
    for png in pngs:
        command, _ = gallery.generator(png.name)
        assert command.startswith("python")
    assert (ROOT / "docs" / "gallery.md").read_text() == gallery.render()
