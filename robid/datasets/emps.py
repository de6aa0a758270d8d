"""Loader of the EMPS benchmark runs (LS2N electro-mechanical positioning system).

The benchmark is described in A. Janot, M. Gautier, M. Brunot, *Data Set and Reference
Models of EMPS*, Workshop on Nonlinear System Identification Benchmarks, 2019. The data
files (``DATA_EMPS.mat``, ``DATA_EMPS_PULSES.mat``) are distributed at
https://www.nonlinearbenchmark.org (EMPS); this package never ships them.

Variables (load side, SI units): ``t`` time (s), ``qm`` measured position (m), ``qg``
reference position (m), ``vir`` controller output (V), ``gtau`` drive gain (N/V),
``kp`` position gain (1/s), ``kv`` velocity gain (V/(m/s)), optional ``pulses_N`` (V,
added to the controller output before saturation; present in the validation run).
"""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jacobidiff.io import read_columns, read_csv_columns

from .measurement import Measurement, UniformlySampled, uniform_period

#: Signals every EMPS file holds, one value per sample.
SIGNALS: tuple[str, ...] = ("t", "qm", "qg", "vir")
#: Scalars every EMPS file holds.
SCALARS: tuple[str, ...] = ("gtau", "kp", "kv")
#: Optional signal (validation run only).
OPTIONAL_SIGNALS: tuple[str, ...] = ("pulses_N",)
#: Environment variable naming a directory that holds the EMPS files.
DATA_DIR_ENV = "EMPS_DATA_DIR"
#: Where to obtain the files, quoted in error messages.
SOURCE_URL = "https://www.nonlinearbenchmark.org (EMPS benchmark)"
FILES: tuple[str, ...] = ("DATA_EMPS.mat", "DATA_EMPS_PULSES.mat")


@dataclass(frozen=True, eq=False)
class EMPSRun(UniformlySampled):
    """One EMPS experiment, as stored in the benchmark files.

    Attributes
    ----------
    t : ndarray, shape (samples,)
        Time in seconds (1 kHz in the benchmark).
    qm : ndarray
        Measured load position, m.
    qg : ndarray
        Reference position, m.
    vir : ndarray
        Controller output (current reference), V. The drive force is ``gtau * vir``.
    gtau : float
        Drive gain, N/V.
    kp : float
        Position-loop gain, 1/s.
    kv : float
        Velocity-loop gain, V/(m/s).
    pulses : ndarray or None
        Voltage pulses added to the controller output (validation run), V.
    source : str
        Where the run was read from.
    """

    t: NDArray[np.float64]
    qm: NDArray[np.float64]
    qg: NDArray[np.float64]
    vir: NDArray[np.float64]
    gtau: float
    kp: float
    kv: float
    pulses: NDArray[np.float64] | None = None
    source: str = ""

    def __post_init__(self) -> None:
        arrays: dict[str, object] = {"t": self.t, "qm": self.qm, "qg": self.qg, "vir": self.vir}
        if self.pulses is not None:
            arrays["pulses_N"] = self.pulses
        checked = _check_signals(arrays, self.source or "EMPSRun")
        for key, attr in (("t", "t"), ("qm", "qm"), ("qg", "qg"), ("vir", "vir"),
                          ("pulses_N", "pulses")):
            if key in checked:
                object.__setattr__(self, attr, checked[key])
        for key in SCALARS:
            value = float(getattr(self, key))
            if not np.isfinite(value):
                raise ValueError(f"{self.source or 'EMPSRun'}: {key} must be finite, got {value!r}")
            object.__setattr__(self, key, value)

    @property
    def force(self) -> NDArray[np.float64]:
        """Drive force ``gtau * vir`` in N (the left-hand side of the inverse model)."""
        return self.gtau * self.vir

    def measurement(self, *, regular_time: bool = True) -> Measurement:
        """The run as a :class:`~robid.datasets.Measurement` (``q = qm`` in m, ``tau`` in N).

        Parameters
        ----------
        regular_time : bool, default True
            Replace the recorded time stamps by the exact grid ``t[0] + k Ts``
            (``Ts`` = mean step). The benchmark files' stamps jitter by ~1e-8 s
            (1e-5 of a step, storage rounding), which stricter consumers reject.
        """
        t = self.t[0] + np.arange(self.n_samples) * self.Ts if regular_time else self.t
        return Measurement(t=t, q=self.qm, tau=self.force, q_units=("m",),
                           tau_units=("N",), name=Path(self.source).name or "EMPS")

    def to_npz(self, path: str | os.PathLike[str]) -> None:
        """Write the run to ``path`` as NPZ with the benchmark's variable names."""
        arrays: dict[str, Any] = {**self._columns(), "gtau": self.gtau, "kp": self.kp,
                                  "kv": self.kv}
        np.savez(path, **arrays)

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the run to ``path`` as CSV: one column per signal, scalars as constant columns."""
        cols = self._columns()
        for key in SCALARS:
            cols[key] = np.full(self.n_samples, getattr(self, key))
        names = list(cols)
        with open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(names)
            for row in zip(*(cols[n] for n in names), strict=True):
                writer.writerow([repr(float(v)) for v in row])

    def _columns(self) -> dict[str, NDArray[np.float64]]:
        cols = {"t": self.t, "qm": self.qm, "qg": self.qg, "vir": self.vir}
        if self.pulses is not None:
            cols["pulses_N"] = self.pulses
        return cols


def _check_signals(arrays: Mapping[str, object], where: str) -> dict[str, NDArray[np.float64]]:
    out: dict[str, NDArray[np.float64]] = {}
    length: int | None = None
    for key, value in arrays.items():
        raw = np.asarray(value)
        if raw.dtype == object or not (np.issubdtype(raw.dtype, np.number)
                                       or raw.dtype == bool):
            raise ValueError(f"{where}: {key} must be numeric, got dtype {raw.dtype}")
        if raw.ndim == 2 and 1 in raw.shape:
            raw = raw.ravel()
        if raw.ndim != 1:
            raise ValueError(f"{where}: {key} must be a vector (N x 1 or 1 x N), "
                             f"got shape {np.asarray(value).shape}")
        arr = raw.astype(float)
        if length is None:
            length = arr.size
        elif arr.size != length:
            raise ValueError(f"{where}: {key} has {arr.size} samples but t has {length}")
        if not np.all(np.isfinite(arr)):
            bad = int(np.flatnonzero(~np.isfinite(arr))[0])
            raise ValueError(f"{where}: {key} must be finite; found {float(arr[bad])!r} "
                             f"at sample {bad}")
        arr.setflags(write=False)
        out[key] = arr
    if length is not None and length < 2:
        raise ValueError(f"{where}: need at least 2 samples, got {length}")
    try:
        uniform_period(out["t"], name="t")
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    return out


def _scalar(where: str, key: str, value: object) -> float:
    arr = np.asarray(value)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise ValueError(f"{where}: {key} must be a number, got dtype {arr.dtype}")
    if arr.size != 1:
        raise ValueError(f"{where}: {key} must be a scalar (1 x 1), got shape {arr.shape}")
    v = float(arr.ravel()[0])
    if not np.isfinite(v):
        raise ValueError(f"{where}: {key} must be finite, got {v!r}")
    return v


def _from_mapping(data: dict[str, object], where: str, *, constant_scalars: bool) -> EMPSRun:
    missing = [k for k in SIGNALS + SCALARS if k not in data]
    if missing:
        raise ValueError(f"{where}: missing variable(s) {', '.join(missing)} (an EMPS file holds "
                         f"{', '.join(SIGNALS + SCALARS)} and optionally pulses_N)")
    scalars: dict[str, float] = {}
    for key in SCALARS:
        value = data[key]
        if constant_scalars:
            col = np.asarray(value, dtype=float)
            if col.size == 0 or not np.all(col == col.ravel()[0]):
                raise ValueError(f"{where}: column {key} must hold one constant value")
            value = col.ravel()[0]
        scalars[key] = _scalar(where, key, value)
    pulses = data.get("pulses_N")
    arrays = {k: data[k] for k in SIGNALS}
    if pulses is not None:
        arrays["pulses_N"] = pulses
    checked = _check_signals(arrays, where)
    return EMPSRun(t=checked["t"], qm=checked["qm"], qg=checked["qg"], vir=checked["vir"],
                   pulses=checked.get("pulses_N"), source=where, **scalars)


def load_emps(path: str | os.PathLike[str]) -> EMPSRun:
    """Read an EMPS run from a MATLAB ``.mat`` file, or a CSV / NPZ file of the same variables.

    Parameters
    ----------
    path : str or path-like
        ``.mat`` (MATLAB v5), ``.npz`` (arrays named like
        the MATLAB variables) or ``.csv`` (header row of variable names; ``gtau``, ``kp``,
        ``kv`` as constant columns).

    Returns
    -------
    EMPSRun

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (the message says where the benchmark is distributed).
    ValueError
        One line naming the file and the problem (the file readers of :mod:`jacobidiff.io`
        raise :class:`jacobidiff.io.DataFileError`): unknown format, unreadable file, missing
        variables, wrong shapes, unequal lengths, non-uniform time, NaN or infinite values.

    Examples
    --------
    >>> run = load_emps(find_emps_file("DATA_EMPS.mat"))  # doctest: +SKIP
    >>> run.fs, run.n_samples  # doctest: +SKIP
    (1000.0, 24841)
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"EMPS data file not found: {p} (the benchmark files are "
                                f"distributed at {SOURCE_URL})")
    suffix = p.suffix.lower()
    if suffix in (".mat", ".npz"):
        # jacobidiff.io: numeric variables, MATLAB vectors as 1-D, one-line DataFileError
        return _from_mapping(dict(read_columns(p)), str(p), constant_scalars=False)
    if suffix == ".csv":
        columns = read_csv_columns(p, expected=",".join(SIGNALS + SCALARS))
        return _from_mapping(dict(columns), str(p), constant_scalars=True)
    raise ValueError(f"{p}: unknown file type {suffix!r}; expected .mat, .npz or .csv")


def emps_data_dir() -> Path:
    """Directory searched for the EMPS files.

    ``$EMPS_DATA_DIR`` if set, else ``../shared/data/emps`` relative to the repository root
    (the directory holding the ``robid`` package).
    """
    env = os.environ.get(DATA_DIR_ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data" / "emps"


def find_emps_file(name: str = "DATA_EMPS.mat") -> Path:
    """Path of the benchmark file ``name`` in :func:`emps_data_dir`.

    Raises
    ------
    FileNotFoundError
        If the file is not there; the message names the directory, the environment
        variable to set and where to download the benchmark.
    """
    path = emps_data_dir() / name
    if not path.is_file():
        raise FileNotFoundError(
            f"{name} not found in {path.parent}; set {DATA_DIR_ENV} to the directory holding "
            f"the EMPS benchmark files (distributed at {SOURCE_URL})")
    return path
