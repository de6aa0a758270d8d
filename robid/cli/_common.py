"""What every robid command shares: errors, the parser class, progress bars, readers."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NoReturn

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from ..robots.base import RobotModel

DATASETS: tuple[str, ...] = ("columns", "emps")
MODELS: tuple[str, ...] = ("idim", "energy", "power", "mf-power")
DIFFERENTIATORS: tuple[str, ...] = ("butterworth", "jacobi", "jacobi-source")
METHODS: tuple[str, ...] = ("ols", "wls", "lsmr")
ROBOTS: tuple[str, ...] = ("1r", "pendulum", "2r", "emps")
TRAJECTORIES: tuple[str, ...] = ("quintic", "fourier")
CONTROLLERS: tuple[str, ...] = ("ctpid", "pd")
RULES: tuple[str, ...] = ("exact", "trapezoidal", "midpoint", "simpson", "product")


class CLIError(Exception):
    """A user error: reported as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise CLIError(f"{self.prog}: {message} (see --help)")


class Progress:
    """A stage progress bar on stderr (tqdm), off with ``--quiet`` or a non-terminal."""

    _open: ClassVar[list[Progress]] = []

    def __init__(self, args: argparse.Namespace, total: int, desc: str) -> None:
        self._bar: Any = None
        if getattr(args, "quiet", False) or not sys.stderr.isatty():
            return
        from tqdm import tqdm

        Progress._open.append(self)
        self._bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False,
                         bar_format="{desc}: {n_fmt}/{total_fmt} [{elapsed}]{postfix}")

    def advance(self, k: int = 1) -> None:
        """``k`` more units done (e.g. Monte-Carlo trials)."""
        if self._bar is not None:
            self._bar.update(k)

    def step(self, next_stage: str) -> None:
        """One stage done; ``next_stage`` starts."""
        if self._bar is not None:
            self._bar.set_postfix_str(next_stage)
            self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
            Progress._open.remove(self)

    @classmethod
    def close_all(cls) -> None:
        """Close every open bar (before an error line is printed)."""
        for bar in list(cls._open):
            bar.close()


# --- column data ------------------------------------------------------------------------

def read_columns(path: Path) -> dict[str, NDArray[np.float64]]:
    """Named numeric columns of a CSV (header row), NPZ or MAT file (2-D arrays: one
    column per entry of the second axis, named ``NAME`` as a block), read by
    :func:`jacobidiff.io.read_columns` (one-line ``DataFileError``)."""
    from jacobidiff.io import read_columns as read

    return read(path)


def pick(columns: dict[str, NDArray[np.float64]], names: Sequence[str], option: str,
          path: Path) -> NDArray[np.float64]:
    """Stack the named columns into ``(samples, len(names))``."""
    import numpy as np

    missing = [n for n in names if n not in columns]
    if missing:
        raise CLIError(f"{path}: column(s) {', '.join(missing)} ({option}) not found; the file "
                       f"holds {', '.join(sorted(columns)) or 'no numeric columns'}")
    parts = []
    for n in names:
        arr = columns[n]
        if arr.ndim != 1:
            raise CLIError(f"{path}: column {n} ({option}) must be 1-D, got shape {arr.shape}")
        parts.append(arr)
    lengths = {a.size for a in parts}
    if len(lengths) > 1:
        raise CLIError(f"{path}: columns {', '.join(names)} ({option}) have different lengths "
                       f"{sorted(lengths)}")
    return np.column_stack(parts)


def column_names(text: str | None, default: Sequence[str], option: str, n_joints: int
                 ) -> list[str]:
    names = list(default) if text is None else [s.strip() for s in text.split(",")]
    if any(not n for n in names):
        raise CLIError(f"{option}: empty column name in {text!r}")
    if len(names) != n_joints:
        raise CLIError(f"{option} must name {n_joints} column(s) for this robot (one per "
                       f"joint), got {len(names)}: {','.join(names)}")
    return names


# --- robots and filters -----------------------------------------------------------------

def make_robot(name: str, *, asymmetric: bool = False, offsets: bool = False) -> RobotModel:
    from .. import robots

    if asymmetric and name != "emps":
        raise CLIError(f"--asymmetric applies to --robot emps only, got --robot {name}")
    if name == "1r":
        return robots.OneR(offset=offsets)
    if name == "pendulum":
        if offsets:
            raise CLIError("--offsets applies to --robot 1r, 2r or emps, not pendulum")
        return robots.Pendulum()
    if name == "2r":
        return robots.TwoR(offsets=offsets)
    if asymmetric and offsets:
        raise CLIError("--offsets with --asymmetric: a constant offset is not identifiable "
                       "separately from asymmetric Coulomb friction")
    return robots.EMPSRigid(asymmetric=asymmetric)


def unit_labels(robot_name: str, n_joints: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    if robot_name == "emps":
        return ("m",), ("N",)
    return ("rad",) * n_joints, ("N m",) * n_joints


def floats(text: str | None, option: str) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(s) for s in text.split(",")]
    except ValueError:
        raise CLIError(f"{option} must be comma-separated numbers, got {text!r}") from None
    if not values or not all(math.isfinite(v) and v > 0 for v in values):
        raise CLIError(f"{option} must be positive numbers, got {text!r}")
    return values


def ints(text: str, option: str, low: int) -> list[int]:
    """``"10-20"`` (inclusive range) or ``"0,1,2"``."""
    try:
        if "-" in text:
            a, b = (int(v) for v in text.split("-"))
            values = list(range(a, b + 1))
        else:
            values = [int(v) for v in text.split(",")]
    except ValueError:
        raise CLIError(f"{option} must be integers like 10-20 or 0,1,2, got {text!r}") from None
    if not values or min(values) < low:
        raise CLIError(f"{option} must be a non-empty set of integers >= {low}, got {text!r}")
    return values



def jsonable(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")



def scheduler_arg(text: str) -> str:
    """argparse type of ``--scheduler``: serial, local or tcp://HOST:PORT."""
    from ..executor import check_scheduler

    try:
        return check_scheduler(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_scheduler_options(parser: argparse.ArgumentParser, default: str) -> None:
    """``--scheduler``, ``--workers``, ``--seeds`` and ``--root-seed``."""
    parser.add_argument("--scheduler", default=default, type=scheduler_arg,
                        metavar="serial|local|tcp://HOST:PORT",
                        help=f"where the noise seeds run: serial (this process), local (a "
                             f"dask LocalCluster, one worker per CPU), or an existing dask "
                             f"scheduler (default {default})")
    parser.add_argument("--workers", default=None, type=int, metavar="N",
                        help="workers of a local cluster (default: the CPUs available)")
    parser.add_argument("--root-seed", default=0, type=int, metavar="R",
                        help="noise seeds: numpy.random.SeedSequence(R).spawn(N) (default 0)")


def one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return " ".join(text.split())

