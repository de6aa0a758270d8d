"""Fuzz every CLI command of jacobidiff and robid with random argv and random files.

The argv grammar is read from each command's argparse parser, so commands that land later
are fuzzed too. Each example starts from a working invocation of the command (when one is
known) and adds, replaces or drops options with values drawn from valid ones, wild numbers
("nan", "1e308", 20-digit integers, ...) and junk; input files are random bytes, empty,
truncated CSV, CSV with NaN / inf / 1e308, ragged rows, valid CSV, and .npy/.npz/.mat files
of the wrong shape or random content.

Invariants: the exit status is 0 or 2; on 2, stderr is one non-empty line and never reports
an unexpected or internal error (the CLIs' catch-all for exceptions other than ValueError,
TypeError and OSError); input files are never modified (SHA-256 before and after).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _wild import budget
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jacobidiff.cli
import robid.cli

WILD_VALUES = ("0", "1", "2", "-1", "0.5", "8", "100", "1000", "nan", "inf", "-inf", "1e308",
               "-1e308", "1e-300", "5e-324", "2.5e15", "99999999999999999999", "", "abc",
               "1,2", "0.2", "central:q=2,T=0.2", "savgol:window_length=21,polyorder=3",
               "causal:kappa=1e308", "x", "-")

#: Commands that are only fuzzed through ``--help`` and bad options (they serve or run
#: long studies), and options never fuzzed (network schedulers would wait for a host).
PARSE_ONLY = {"gui"}
SKIP_OPTIONS = {"--scheduler", "--workers", "--host", "--port", "--browser", "--show"}
#: Study runners: only names that are not studies are drawn, so nothing long starts.
STUDY_RUNNERS = {"reproduce", "montecarlo"}

OUTPUT_WORDS = ("out", "plot", "output", "save", "figure", "dir")


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _files(folder: Path, rng: np.random.Generator) -> list[Path]:
    """Hostile and valid input files in ``folder``."""
    t = np.arange(300) / 100.0
    x = np.sin(2 * np.pi * 1.5 * t)
    valid = "t,x,q,tau\n" + "\n".join(f"{a:.6f},{b:.9f},{b:.9f},{2 * b:.9f}"
                                       for a, b in zip(t, x, strict=True)) + "\n"
    contents: dict[str, bytes] = {
        "random.csv": rng.bytes(int(rng.integers(1, 400))),
        "empty.csv": b"",
        "truncated.csv": valid[: int(rng.integers(1, len(valid)))].encode(),
        "nan.csv": valid.replace("0.000000,", "nan,", 1).replace(",1.0", ",inf").encode(),
        "huge.csv": "t,x\n" + "\n".join(f"{a},{1.7e308 * (-1) ** i}" for i, a in
                                         enumerate(t[:50])) + "\n",
        "ragged.csv": b"t,x\n0,1,2\n0.01\n0.02,3\n",
        "valid.csv": valid.encode(),
        "header_only.csv": b"t,x\n",
        "random.npy": rng.bytes(64),
        "random.mat": rng.bytes(200),
        "random.json": b'{"filters": [' + rng.bytes(20) + b"]}",
    }
    paths = []
    for name, data in contents.items():
        p = folder / name
        p.write_bytes(data if isinstance(data, bytes) else data.encode())
        paths.append(p)
    shape = tuple(int(s) for s in rng.integers(0, 4, size=int(rng.integers(0, 4))))
    np.save(folder / "shape.npy", rng.standard_normal(shape))
    np.savez(folder / "shape.npz", x=rng.standard_normal(shape), t=np.arange(3.0))
    paths += [folder / "shape.npy", folder / "shape.npz"]
    return paths


def _digest(paths: list[Path]) -> dict[Path, str]:
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if a.option_strings
            and not isinstance(a, argparse._HelpAction)
            and not set(a.option_strings) & SKIP_OPTIONS]


def _value(draw: Any, action: argparse.Action, files: list[Path], out: Path,
           name: str) -> list[str]:
    if action.nargs == 0:
        return []
    opt = action.option_strings[-1].lstrip("-")
    if any(w in opt for w in OUTPUT_WORDS):
        return [str(out / draw(st.sampled_from(["o.csv", "o.png", "o.json", "o.npz", "o"])))]
    choices = [str(c) for c in action.choices] if action.choices else []
    pool: list[st.SearchStrategy[str]] = [st.sampled_from(WILD_VALUES),
                                          st.sampled_from([str(f) for f in files])]
    if choices:
        pool = [st.sampled_from(choices)] * 3 + pool
    if name in STUDY_RUNNERS and opt in ("seeds",):
        pool = [st.sampled_from(["0", "-1", "nan", "99999999999999999999", "x"])]
    return [draw(st.one_of(*pool))]


#: A working invocation per known command; ``{csv}`` is a valid CSV file, ``{out}`` the
#: output folder.
BASES: dict[tuple[str, str], list[str]] = {
    ("jacobidiff", "design"): ["--fs", "100", "--cutoff", "8", "--order", "1", "--kind",
                               "central", "--kappa", "2", "--mu", "2", "--q", "2"],
    ("jacobidiff", "compare"): ["--fs", "100", "--filter", "central:q=2,T=0.2"],
    ("jacobidiff", "apply"): ["{csv}", "--order", "1", "--cutoff", "8", "--kappa", "2",
                              "--mu", "2", "--q", "2", "--out", "{out}/dx.csv"],
    ("jacobidiff", "demo"): ["--out", "{out}/demo.png"],
    ("robid", "simulate"): ["--robot", "1r", "--output", "{out}/sim.csv", "--duration", "2",
                            "--quiet"],
    ("robid", "identify"): ["--data", "{csv}", "--robot", "1r", "--time", "t",
                            "--position", "q", "--torque", "tau", "--model", "idim"],
    ("robid", "reproduce"): ["--list"],
    ("robid", "montecarlo"): ["--list"],
}

#: Examples per command (the study runners and demo are slower per call).
BUDGETS = {"demo": 3, "pareto": 8, "export": 8, "simulate": 8, "gui": 6}


def _argv(draw: Any, prog: str, name: str, sub: argparse.ArgumentParser, files: list[Path],
          out: Path) -> list[str]:
    csv = next(str(f) for f in files if f.name == "valid.csv")
    base = [a.replace("{csv}", csv).replace("{out}", str(out))
            for a in BASES.get((prog, name), [])]
    if name in PARSE_ONLY:  # every argv fails or asks for help: nothing is served
        return [name, draw(st.sampled_from(["--help", "--no-such-option", "", "--port=abc",
                                            "--port=0", "--port=99999", "--port=-1"]))]
    argv = list(base)
    options = _options(sub)
    if options:
        for _ in range(draw(st.integers(0, 4))):
            action = draw(st.sampled_from(options))
            opt = draw(st.sampled_from(action.option_strings))
            if opt in argv and draw(st.booleans()):  # replace the base value
                i = argv.index(opt)
                vals = _value(draw, action, files, out, name)
                argv[i + 1:i + 1 + len(vals)] = vals
            else:
                argv += [opt, *_value(draw, action, files, out, name)]
    positionals = [a for a in sub._actions if not a.option_strings]
    if positionals and draw(st.integers(0, 3)) == 0:  # swap the positional argument
        wild = [str(f) for f in files] + ["nonexistent.csv", "-x"]
        if name in STUDY_RUNNERS:
            wild = ["no-such-study", "", "table 2.1", "../x"]
        pick = draw(st.sampled_from(wild))
        if base and base[0] == csv:
            argv[0] = pick
        else:
            argv.append(pick)
    if draw(st.integers(0, 9)) == 0 and argv:  # drop an argument
        del argv[draw(st.integers(0, len(argv) - 1))]
    return [name, *argv]


def _run(main: Callable[[list[str]], int], argv: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # --help may exit from inside a parser
            code = exc.code if isinstance(exc.code, int) else 2
    return code, err.getvalue()


MAINS = {"jacobidiff": (jacobidiff.cli.main, jacobidiff.cli.build_parser),
         "robid": (robid.cli.main, robid.cli.build_parser)}
COMMANDS = [(prog, name) for prog, (_, build) in MAINS.items()
            for name in _subcommands(build())]


@pytest.mark.parametrize(("prog", "name"), COMMANDS, ids=[f"{p}-{n}" for p, n in COMMANDS])
def test_cli_commands_exit_0_or_2_with_one_line(prog: str, name: str) -> None:
    main, build = MAINS[prog]
    sub = _subcommands(build())[name]

    @settings(max_examples=budget(BUDGETS.get(name, 15)), deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(data=st.data(), seed=st.integers(0, 2**32 - 1))
    def run(data: st.DataObject, seed: int) -> None:
        with tempfile.TemporaryDirectory(prefix="h7fuzz") as tmp:
            folder = Path(tmp)
            out = folder / "out"
            out.mkdir()
            files = _files(folder, np.random.default_rng(seed))
            before = _digest(files)
            argv = _argv(data.draw, prog, name, sub, files, out)
            cwd = os.getcwd()
            os.chdir(out)  # anything written to a default path lands in the temp dir
            try:
                code, err = _run(main, argv)
            finally:
                os.chdir(cwd)
            assert _digest(files) == before, f"{argv}: an input file was modified"
            assert code in (0, 2), f"{argv}: exit status {code}"
            if code == 2:
                lines = err.strip().splitlines()
                assert len(lines) == 1 and lines[0], f"{argv}: stderr is not one line: {err!r}"
                assert "unexpected" not in err and "internal error" not in err, \
                    f"{argv}: {err.strip()}"

    run()


@pytest.mark.parametrize("argv", [
    [sys.executable, "-m", "jacobidiff", "design", "--fs", "nan", "--cutoff", "8"],
    [sys.executable, "-m", "jacobidiff", "apply", "/nonexistent/x.csv", "--cutoff", "8"],
    [sys.executable, "-m", "robid", "simulate", "--robot", "1r", "--output", "o.csv",
     "--fs", "-1"],
], ids=["jacobidiff-nan-fs", "jacobidiff-missing-file", "robid-negative-fs"])
def test_the_real_entry_points_exit_2_with_one_line(argv: list[str], tmp_path: Path) -> None:
    done = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=120,
                          check=False)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "Traceback" not in done.stderr
