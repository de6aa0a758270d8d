"""Power identification model (1.33)-(1.34).

``qd' tau = dh/dt K + qd' [diag(qd) Fv + diag(sign qd) Fs + Toff]`` at every sample:
no acceleration is needed; ``dh/dt`` is obtained by applying the order-1
``energy_derivative`` filter (central difference by default, as in the source) to the
energy functions computed from the filtered position and velocity. All columns are
decimated in parallel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .processing import FilterSet, MeasuredData, States, decimate, estimate_states, trim_edges
from .system import LinearSystem

if TYPE_CHECKING:
    from ..robots.base import RobotModel


def power_integrands(robot: RobotModel, st: States) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
    """``(h, f, p)``: energy functions ``(s, c)``, friction power columns
    ``f = qd' F(qd)`` ``(s, c)`` and the input power ``p = qd' tau`` ``(s,)``."""
    h = robot.energy_functions(st.q, st.qd)
    f = np.einsum("sj,sjc->sc", st.qd, robot.friction_regressor(st.qd))
    p = np.einsum("sj,sj->s", st.qd, st.tau)
    return h, f, p


def power_system(data: MeasuredData, robot: RobotModel, filters: FilterSet, *,
                 decimation: int = 10, trim: float = 0.0) -> LinearSystem:
    """Build the power-model system (one scalar equation per decimated sample).

    Parameters are those of :func:`robid.models.idim.idim_system` (no acceleration
    filter needed).
    """
    st = estimate_states(data, filters, acceleration=False)
    h, f, p = power_integrands(robot, st)
    dfilt = filters.energy_derivative_filter()
    dh = np.asarray(dfilt.apply(h, axis=0), dtype=float)
    # align: dh[i] refers to t_i - delay; delay the other columns by the same amount
    lag = float(dfilt.delay) * st.fs
    k = round(lag)
    if abs(lag - k) > 1e-9:
        raise ValueError(f"the energy_derivative filter delay must be a whole number of "
                         f"samples, got {lag:g}")
    if k:
        f = np.concatenate([np.full((k, f.shape[1]), np.nan), f[:-k]])
        p = np.concatenate([np.full(k, np.nan), p[:-k]])
    ok = np.isfinite(dh).all(axis=1) & np.isfinite(f).all(axis=1) & np.isfinite(p)
    idx = np.flatnonzero(ok)
    sel = slice(int(idx[0]), int(idx[-1]) + 1)
    W = dh[sel] + f[sel]  # energy and friction columns are disjoint
    Y = p[sel]
    t = st.t[sel] - k / st.fs
    Wd = decimate(W, decimation, axis=0)
    Yd = decimate(Y, decimation, axis=0)
    td = t[::decimation][:Wd.shape[0]]
    keep = trim_edges(Wd.shape[0], st.fs / decimation, trim)
    return LinearSystem(W=Wd[keep], Y=Yd[keep], names=tuple(robot.parameter_names),
                        units=tuple(robot.parameter_units),
                        row_groups=np.zeros(Yd[keep].size, dtype=np.intp), t=td[keep],
                        model="power")
