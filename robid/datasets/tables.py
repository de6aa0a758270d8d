"""Named numeric columns from a CSV file with a header row.

The reader is :func:`jacobidiff.io.read_csv_columns`, the one IO module both command lines
and robid's loaders use (errors: one-line :class:`jacobidiff.io.DataFileError`, a
``ValueError``); this module keeps its old import path.
"""

from __future__ import annotations

from jacobidiff.io import DataFileError, read_csv_columns

__all__ = ["DataFileError", "read_csv_columns"]
