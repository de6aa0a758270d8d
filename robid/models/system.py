"""The linear identification system ``Y = W X + rho`` built by every identification model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..lsq import LSQResult, solve


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """Observation matrix, measurement vector and what each row means.

    Attributes
    ----------
    W : ndarray, shape (r, c)
        Observation matrix (columns in the robot's parameter order).
    Y : ndarray, shape (r,)
        Measurement vector.
    names, units : tuple of str
        Parameter names and units of the columns.
    row_groups : ndarray of int, shape (r,)
        Group of each row (joint index for IDIM, ``0`` for the scalar models); the
        weights of WLS are computed per group.
    t : ndarray, shape (r,)
        Instant each row refers to (s): the sample time for IDIM/power, the interval
        start for energy/modulating models.
    model : str
        Name of the model that built the system.
    """

    W: NDArray[np.float64]
    Y: NDArray[np.float64]
    names: tuple[str, ...]
    units: tuple[str, ...]
    row_groups: NDArray[np.intp]
    t: NDArray[np.float64]
    model: str

    @property
    def n_equations(self) -> int:
        """Number of rows."""
        return int(self.Y.size)

    def solve(self, method: str = "ols") -> LSQResult:
        """Least-squares solution with :func:`robid.lsq.solve` (``row_groups`` for WLS)."""
        return solve(self.W, self.Y, self.names, method, row_groups=self.row_groups,
                     units=self.units)
