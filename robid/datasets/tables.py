"""Named numeric columns from a CSV file with a header row (shared by loaders and the CLI)."""

from __future__ import annotations

import csv
import os

import numpy as np
from numpy.typing import NDArray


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
    ValueError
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
                raise ValueError(f"{path}: empty CSV file (expected a header row of "
                                 f"{expected})") from None
            if len(set(header)) != len(header) or not all(header):
                raise ValueError(f"{path}: the header row must hold distinct non-empty "
                                 f"column names, got {','.join(header)[:80]!r}")
            rows: list[list[float]] = []
            for lineno, row in enumerate(reader, start=2):
                if not row:
                    continue
                if len(row) != len(header):
                    raise ValueError(f"{path}: line {lineno} has {len(row)} fields, the header "
                                     f"has {len(header)}")
                try:
                    rows.append([float(v) for v in row])
                except ValueError:
                    raise ValueError(f"{path}: line {lineno} holds a non-numeric field: "
                                     f"{','.join(row)[:60]!r}") from None
    except (csv.Error, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable CSV file ({exc})") from None
    table = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return {name: table[:, j] for j, name in enumerate(header)}
