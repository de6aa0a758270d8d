"""Every ``python`` code block of the documentation pages runs as written.

The blocks of one page run in order in one namespace, as a reader would paste them.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]
EMPS_DIR = ROOT.parent / "shared" / "data" / "emps"


def _blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(), re.S)


PAGES_WITH_CODE = [p for p in PAGES if _blocks(p)]


@pytest.mark.parametrize("path", PAGES_WITH_CODE, ids=[p.name for p in PAGES_WITH_CODE])
def test_doc_page_code_runs(path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    text = path.read_text()
    if "DATA_EMPS" in text and not (EMPS_DIR / "DATA_EMPS.mat").exists():
        pytest.skip(f"EMPS data not found in {EMPS_DIR} (see robid.datasets for where to get it)")
    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)  # blocks that write files write them here
    namespace: dict[str, object] = {"__name__": "__doc_example__"}
    for index, code in enumerate(_blocks(path)):
        exec(compile(code, f"{path.name}[block {index}]", "exec"), namespace)
