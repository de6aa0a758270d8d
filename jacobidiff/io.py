"""Reading and writing signal files: CSV, NPY, NPZ and MAT, with one-line errors.

One module serves both command lines (``jacobidiff``, ``robid``) and robid's dataset
loaders. Every reader raises :class:`DataFileError` (a ``ValueError``) whose message is one
line naming the file and the problem; files are only ever opened for reading.
"""

from __future__ import annotations

import csv
import io
import os
import sys
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from numpy.typing import NDArray

#: The input name that reads CSV text from standard input.
STDIN = "-"
#: Suffixes :func:`read_columns` understands.
COLUMN_FILE_TYPES = (".csv", ".npz", ".mat")

__all__ = ["COLUMN_FILE_TYPES", "STDIN", "DataFileError", "column_index", "read_columns",
           "read_csv_columns", "read_npy", "read_table", "uniform_rate", "write_table"]


class DataFileError(ValueError):
    """A data file that cannot be read as asked (one-line message naming the file)."""


def _one_line(message: object) -> str:
    return " ".join(str(message).split())


def read_table(path: str | os.PathLike[str]) -> tuple[list[str] | None, NDArray[np.float64]]:
    """A numeric CSV table with an optional header row (``"-"``: standard input).

    Blank lines and lines starting with ``#`` are skipped; the first row is a header when
    one of its fields is not a number.

    Returns
    -------
    header : list of str or None
        Column names, if the file has a header row.
    values : ndarray, shape (rows, columns)

    Raises
    ------
    DataFileError
        Unreadable file, no data rows, duplicate column names, ragged rows or a
        non-numeric field (the message names the row and column).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.csv"
    >>> _ = p.write_text("t,x\\n0,1\\n0.5,2\\n")
    >>> header, values = read_table(p)
    >>> header, values.tolist()
    (['t', 'x'], [[0.0, 1.0], [0.5, 2.0]])
    """
    name = "<stdin>" if str(path) == STDIN else str(path)
    try:
        text = sys.stdin.read() if str(path) == STDIN else Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(f"cannot read {name}: "
                            f"{getattr(exc, 'strerror', None) or _one_line(exc)}") from None
    try:
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    except csv.Error as exc:
        raise DataFileError(f"{name}: not a readable CSV file ({_one_line(exc)})") from None
    rows = [r for r in rows if not r[0].lstrip().startswith("#")]
    if not rows:
        raise DataFileError(f"{name} holds no data rows")
    header: list[str] | None = None
    try:
        [float(c) for c in rows[0]]
    except ValueError:
        header = [c.strip() for c in rows[0]]
        rows = rows[1:]
        if len(set(header)) != len(header):
            raise DataFileError(f"{name}: duplicate column names in the header "
                                f"{header}") from None
    if not rows:
        raise DataFileError(f"{name} holds a header but no data rows")
    width = len(header) if header is not None else len(rows[0])
    values = np.empty((len(rows), width))
    first_data_line = 2 if header is not None else 1
    for i, r in enumerate(rows):
        if len(r) != width:
            raise DataFileError(f"{name}: data row {i + first_data_line} has {len(r)} "
                                f"fields, expected {width}")
        for j, c in enumerate(r):
            try:
                values[i, j] = float(c)
            except ValueError:
                raise DataFileError(f"{name}: data row {i + first_data_line}, column "
                                    f"{j + 1}: {c.strip()[:40]!r} is not a number") from None
    return header, values


def read_npy(path: str | os.PathLike[str]) -> NDArray[np.float64]:
    """A real 1-D signal or 2-D ``(samples, columns)`` array from a ``.npy`` file.

    A 1-D array is returned as one column. Pickled objects are refused.

    Raises
    ------
    DataFileError
        Missing or corrupt file, an archive, complex or non-numeric data, or a shape that
        is not 1-D or 2-D with at least one sample.
    """
    try:
        arr = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise DataFileError(f"cannot read {path}: no such file") from None
    except (OSError, ValueError, EOFError) as exc:
        raise DataFileError(f"{path} is not a valid .npy file: {_one_line(exc)}") from None
    if not isinstance(arr, np.ndarray):
        if hasattr(arr, "close"):
            arr.close()
        raise DataFileError(f"{path} must hold one array (.npy), not an archive")
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise DataFileError(f"{path} must hold real numbers, got dtype {arr.dtype}")
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise DataFileError(f"{path} must hold a 1-D signal or a 2-D (samples, columns) "
                            f"array, got shape {arr.shape}")
    return np.asarray(arr, dtype=float)


def read_csv_columns(path: str | os.PathLike[str], *, expected: str = "column names"
                     ) -> dict[str, NDArray[np.float64]]:
    """The columns of a CSV file whose first row names them.

    Parameters
    ----------
    path : str or path-like
        The file. Empty lines are skipped.
    expected : str
        What the header row should hold, for the message of an empty file.

    Returns
    -------
    dict
        Column name -> float array, in file order.

    Raises
    ------
    DataFileError
        One line naming the file and the problem: empty file, repeated or empty column
        names, a row with the wrong number of fields, a non-numeric field, or a file that
        is not text CSV.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> _ = p.write_text("t,q\\n0,1.5\\n0.01,2\\n")
    >>> {k: v.tolist() for k, v in read_csv_columns(p).items()}
    {'t': [0.0, 0.01], 'q': [1.5, 2.0]}
    """
    try:
        with open(path, newline="") as fh:
            reader = csv.reader(fh)
            try:
                header = [h.strip() for h in next(reader)]
            except StopIteration:
                raise DataFileError(f"{path}: empty CSV file (expected a header row of "
                                    f"{expected})") from None
            if len(set(header)) != len(header) or not all(header):
                raise DataFileError(f"{path}: the header row must hold distinct non-empty "
                                    f"column names, got {','.join(header)[:80]!r}")
            rows: list[list[float]] = []
            for lineno, row in enumerate(reader, start=2):
                if not row:
                    continue
                if len(row) != len(header):
                    raise DataFileError(f"{path}: line {lineno} has {len(row)} fields, the "
                                        f"header has {len(header)}")
                try:
                    rows.append([float(v) for v in row])
                except ValueError:
                    raise DataFileError(f"{path}: line {lineno} holds a non-numeric field: "
                                        f"{','.join(row)[:60]!r}") from None
    except OSError as exc:
        raise DataFileError(f"cannot read {path}: {exc.strerror or _one_line(exc)}") from None
    except (csv.Error, UnicodeDecodeError) as exc:
        raise DataFileError(f"{path}: not a readable CSV file ({_one_line(exc)})") from None
    table = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return {name: table[:, j] for j, name in enumerate(header)}


def read_columns(path: str | os.PathLike[str]) -> dict[str, NDArray[np.float64]]:
    """Named numeric columns of a CSV (header row), NPZ or MAT (v5) file.

    Non-numeric entries (strings, structs) are skipped; MATLAB row and column vectors
    become 1-D; 2-D arrays are kept as blocks (one column per entry of the second axis).

    Raises
    ------
    DataFileError
        Missing file, unknown suffix, or a file its reader rejects.
    """
    p = Path(path)
    if not p.is_file():
        raise DataFileError(f"data file not found: {p}")
    suffix = p.suffix.lower()
    if suffix not in COLUMN_FILE_TYPES:
        raise DataFileError(f"{p}: unknown file type {suffix!r}; expected "
                            f"{', '.join(COLUMN_FILE_TYPES)}")
    raw: dict[str, Any]
    if suffix == ".csv":
        raw = dict(read_csv_columns(p))
    elif suffix == ".npz":
        try:
            with np.load(p, allow_pickle=False) as npz:
                raw = {k: npz[k] for k in npz.files}
        except Exception as exc:  # numpy raises several types for corrupt archives
            raise DataFileError(f"{p}: not a readable NPZ file ({type(exc).__name__})") from None
    else:
        from scipy.io import loadmat

        try:
            raw = {k: v for k, v in loadmat(p).items() if not k.startswith("__")}
        except Exception as exc:  # scipy raises several types for corrupt files
            raise DataFileError(f"{p}: not a readable MATLAB v5 file "
                                f"({type(exc).__name__})") from None
    out: dict[str, NDArray[np.float64]] = {}
    for key, value in raw.items():
        arr = np.asarray(value)
        if arr.dtype.kind not in "biuf":
            continue  # strings, structs: not signals
        arr = arr.astype(float)
        if arr.ndim == 2 and 1 in arr.shape:
            arr = arr.ravel()  # MATLAB column / row vectors
        out[key] = arr
    return out


def column_index(selector: str, header: list[str] | None, width: int) -> int:
    """Index of a column given by name (when there is a header) or by position.

    Raises
    ------
    DataFileError
        Unknown name (the message lists the columns) or an index outside ``[0, width)``.
    """
    if header is not None and selector in header:
        return header.index(selector)
    try:
        j = int(selector)
    except ValueError:
        names = f"; columns: {', '.join(header)}" if header else ""
        raise DataFileError(f"column {selector!r} not found{names}") from None
    if not 0 <= j < width:
        raise DataFileError(f"column index {j} out of range [0, {width - 1}]")
    return j


def uniform_rate(t: NDArray[np.float64], source: str, *, rtol: float = 1e-3) -> float:
    """Sampling rate in Hz of a uniformly increasing time column (seconds).

    Raises
    ------
    DataFileError
        Fewer than two samples, non-finite values, or steps that differ from the mean step
        by more than ``rtol`` of it (the message gives the range of steps).
    """
    if t.size < 2:
        raise DataFileError(f"{source}: at least two samples are needed to read fs from the "
                            "time column (or give --fs)")
    if not np.all(np.isfinite(t)):
        raise DataFileError(f"{source}: the time column holds non-finite values")
    with np.errstate(over="ignore", invalid="ignore"):
        dt = np.diff(t)
        mean = (t[-1] - t[0]) / (t.size - 1)
        ok = (np.isfinite(mean) and mean > 0 and np.all(np.isfinite(dt))
              and np.max(np.abs(dt - mean)) <= rtol * mean)
    if not ok:
        raise DataFileError(f"{source}: the time column is not uniformly increasing (steps "
                            f"{dt.min():.6g} .. {dt.max():.6g} s); resample or give --fs")
    return float(1.0 / mean)


def _write_csv(stream: TextIO, names: list[str], data: NDArray[np.float64]) -> None:
    w = csv.writer(stream, lineterminator="\n")
    w.writerow(names)
    for row in data:
        w.writerow([repr(float(v)) for v in row])


def write_table(out: str | os.PathLike[str] | None, names: list[str],
                data: NDArray[np.float64], *, stream: TextIO | None = None) -> None:
    """Write ``data`` (rows x columns) as CSV with a header, or as ``.npy``.

    ``out=None`` writes CSV to ``stream`` (default standard output). A file is written to
    a temporary name beside it and renamed, so a failed write leaves no partial file.

    Raises
    ------
    DataFileError
        A suffix other than ``.csv`` / ``.npy``, or an unwritable destination.
    """
    if out is None:
        _write_csv(stream if stream is not None else sys.stdout, names, data)
        return
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npy"):
        raise DataFileError(f"output {out} must end in .csv or .npy")
    tmp = path.with_name(f".{path.name}.partial{suffix}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if suffix == ".npy":
            np.save(tmp, data)
        else:
            with tmp.open("w", newline="") as fh:
                _write_csv(fh, names, data)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise DataFileError(f"cannot write {out}: {exc.strerror or _one_line(exc)}") from None
