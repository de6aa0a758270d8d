"""Boundary estimates of a long filter from a shorter one (``FIRFilter.with_edges``).

A long, high-degree filter is the most accurate where its whole window exists, but its own
boundary fit (same window, same degree, evaluated near a window end) extrapolates noise:
for the 2nd derivative at 25 Hz / 1 kHz, ``kappa = mu = 1``, ``q = 20`` (301 taps) has the
best interior error of every method tried and a whole-signal error ten times worse.
:class:`NestedEdges` estimates the boundary samples with a shorter filter instead: with its
complete windows wherever they exist, and with its own boundary fit only in its own,
shorter, edge zone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from .filters import FIRFilter


class NestedEdges:
    """Edge estimator (:class:`~jacobidiff.filters.EdgeFit`) delegating to a shorter filter.

    Parameters
    ----------
    outer : FIRFilter
        The filter whose boundary samples are estimated (its window gives the length of
        the windows :meth:`estimate` receives).
    inner : FIRFilter
        A filter of the same derivative order and rate with at most as many taps, with
        boundary kernels of its own (``edges="shrink"``). Both filters must estimate the
        instant of their centre sample (zero delay, as central filters do), so that the
        inner filter's outputs fall on the instants the outer one needs.

    Raises
    ------
    ValueError
        If the orders, rates or delays differ, or ``inner`` is longer than ``outer``.
    """

    def __init__(self, outer: FIRFilter, inner: FIRFilter) -> None:
        if inner.order != outer.order:
            raise ValueError(f"inner filter must estimate derivative order {outer.order}, got "
                             f"{inner.order}")
        if abs(inner.fs - outer.fs) > 1e-9 * outer.fs:
            raise ValueError(f"inner filter must be realized at {outer.fs:g} Hz, got "
                             f"{inner.fs:g} Hz")
        for name, f in (("outer", outer), ("inner", inner)):
            if abs(f.delay) > 1e-12:
                raise ValueError(f"{name} filter must have zero delay (a centred filter) for "
                                 f"nested edges, got delay {f.delay:g} s")
        if inner.ntaps > outer.ntaps:
            raise ValueError(f"inner filter must not be longer than the outer one: "
                             f"{inner.ntaps} > {outer.ntaps} taps")
        if inner.edge_fit is None:
            raise ValueError(f"inner filter {inner.name} has no boundary kernels of its own")
        self.outer_taps = outer.ntaps
        self.inner = inner

    def estimate(self, windows: NDArray[np.float64], lags: ArrayLike) -> NDArray[np.float64]:
        """Estimates at ``lags`` (samples before the newest) from full outer windows.

        ``windows``: last axis the outer window, newest sample first.
        """
        w = np.asarray(windows)
        if w.shape[-1] != self.outer_taps:
            raise ValueError(f"windows must have {self.outer_taps} samples on the last axis, "
                             f"got {w.shape[-1]}")
        lag = np.asarray(lags, dtype=float)
        k = np.rint(lag).astype(int)
        if np.any(np.abs(lag - k) > 1e-9) or np.any(k < 0) or np.any(k >= self.outer_taps):
            raise ValueError(f"lags must be whole samples in [0, {self.outer_taps - 1}], got "
                             f"{lag}")
        oldest_first = w[..., ::-1]
        y = np.asarray(self.inner.apply(oldest_first, axis=-1, edges="shrink"))
        return np.asarray(y[..., self.outer_taps - 1 - k])
