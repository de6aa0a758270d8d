"""The closed-loop example: python-control with ``to_control()`` and the compiled C filter
in the same PD loop give the same trajectory to 1e-9 (figures/closed_loop.py)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from c_build import compiler

from jacobidiff import FIRFilter

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("closed_loop", ROOT / "figures" /
                                                  "closed_loop.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["closed_loop"] = module
    spec.loader.exec_module(module)
    return module


def test_control_and_compiled_loops_agree(example: ModuleType, tmp_path: Path) -> None:
    compiler()
    loop = example.Loop()
    ref = example.simulate_control(loop)
    comp = example.simulate_compiled(loop, example.compile_filter(loop.differentiator(),
                                                                  tmp_path))
    assert np.max(np.abs(ref.y - comp.y)) <= 1e-9
    assert np.max(np.abs(ref.v - comp.v)) <= 1e-9 * np.max(np.abs(ref.v))
    assert np.max(np.abs(ref.u - comp.u)) <= 1e-9 * np.max(np.abs(ref.u))
    # the loop does its job: the 1 rad step is reached and held, the velocity is seen
    assert abs(ref.y[-1] - 1.0) < 1e-2
    assert np.max(ref.v) > 5.0


def test_a_different_filter_is_detected(example: ModuleType, tmp_path: Path) -> None:
    """The comparison is not vacuous: one tap changed by 1e-6 of the largest moves the
    trajectory by more than the 1e-9 tolerance."""
    compiler()
    loop = example.Loop()
    good = loop.differentiator()
    taps = good.taps.copy()
    taps[3] += 1e-6 * np.max(np.abs(taps))
    bad = FIRFilter(taps, good.fs, good.order, good.delay)
    ref = example.simulate_control(loop)
    comp = example.simulate_compiled(loop, example.compile_filter(bad, tmp_path, name="bad"))
    assert np.max(np.abs(ref.y - comp.y)) > 1e-9


def test_the_example_script_writes_its_figure(example: ModuleType, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    compiler()
    assert example.main(["--out", str(tmp_path)]) == 0
    assert (tmp_path / "closed_loop.png").read_bytes()[:4] == b"\x89PNG"
    assert "max |y_control - y_C|" in capsys.readouterr().out
