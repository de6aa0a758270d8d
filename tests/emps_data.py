"""Locating the EMPS benchmark files for tests: skip with the reason when they are absent."""

from __future__ import annotations

from pathlib import Path

import pytest

from robid.datasets import find_emps_file


def emps_file(name: str) -> Path:
    """Path of an EMPS data file (``../shared/data/emps`` or ``$EMPS_DATA_DIR``), or skip."""
    try:
        return find_emps_file(name)
    except FileNotFoundError as exc:
        pytest.skip(f"EMPS benchmark data not available: {exc}")
