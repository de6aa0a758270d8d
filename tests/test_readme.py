"""The README's set-up commands and CI agree, and the demo command works."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```\n(.*?)```", text, re.S)
    assert block, "README must open with a code block of set-up commands"
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_readme_opens_with_two_commands() -> None:
    cmds = readme_commands()
    assert len(cmds) == 2
    assert "pytest" in cmds[1] and "pytest" not in cmds[0]


def test_ci_runs_the_readme_test_command_verbatim() -> None:
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert readme_commands()[1] in ci


def test_demo_runs() -> None:
    out = subprocess.run([sys.executable, "-m", "jacobidiff", "demo"], capture_output=True,
                         text=True, check=True, cwd=ROOT)
    assert "delay" in out.stdout


def test_ci_environment_selects_the_ci_hypothesis_profile() -> None:
    code = ("import sys; sys.path.insert(0, 'tests'); import conftest; "
            "from hypothesis import settings; s = settings(); "
            "print(s.max_examples, s.derandomize, s.deadline)")
    env = {"CI": "true", "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT, env=env)
    assert out.stdout.split() == ["200", "True", "None"]
    env["CI"] = "false"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT, env=env)
    assert out.stdout.split() == ["50", "False", "None"]
