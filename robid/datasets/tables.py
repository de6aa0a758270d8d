"""Named numeric columns from a CSV file with a header row.

The reader lives in :mod:`jacobidiff.io`, the one IO module of both command lines and the
dataset loaders; it is re-exported here for the loaders of this package.
"""

from __future__ import annotations

from jacobidiff.io import read_csv_columns

__all__ = ["read_csv_columns"]
