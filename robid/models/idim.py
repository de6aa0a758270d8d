"""Inverse dynamic identification model (IDIM) (1.13)-(1.16).

``tau(t_i) = D(q, qd, qdd)(t_i) X`` at every sample, with ``q``, ``qd``, ``qdd``
estimated by the filters passed in and ``tau`` smoothed by the torque filter; ``W`` and
``Y`` are decimated in parallel (§1.1.5) and the rows stacked joint by joint (4.1).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .processing import FilterSet, MeasuredData, States, decimate, estimate_states, trim_edges
from .system import LinearSystem

if TYPE_CHECKING:
    from ..robots.base import RobotModel


def idim_system(data: MeasuredData, robot: RobotModel, filters: FilterSet, *,
                decimation: int = 10, trim: float = 0.0) -> LinearSystem:
    """Build the IDIM system.

    Parameters
    ----------
    data : object with ``t``, ``q``, ``tau``
        Measured data (time on axis 0).
    robot : RobotModel
        Model providing the regressor.
    filters : FilterSet
        Needs ``position``, ``velocity`` and ``acceleration`` filters.
    decimation : int
        Parallel decimation factor ``n_d`` (the source uses 10).
    trim : float
        Seconds removed at both ends after decimation (the source drops 2 s).

    Returns
    -------
    LinearSystem
        Rows ordered joint 1 (all samples), joint 2, ...; ``row_groups`` = joint index.
    """
    return idim_system_from_states(estimate_states(data, filters, acceleration=True), robot,
                                   decimation=decimation, trim=trim)


def idim_system_from_states(st: States, robot: RobotModel, *, decimation: int = 10,
                            trim: float = 0.0) -> LinearSystem:
    """The IDIM system of already estimated states (see :func:`idim_system`).

    For callers that also need the states themselves (data selection), so that the
    filters run once.
    """
    if st.qdd is None:
        raise ValueError("the IDIM needs the acceleration: estimate the states with "
                         "acceleration=True")
    D = robot.regressor(st.q, st.qd, st.qdd)  # (s, n, c)
    Dd = decimate(D, decimation, axis=0)
    Yd = decimate(st.tau, decimation, axis=0)
    td = st.t[::decimation][:Dd.shape[0]]
    keep = trim_edges(Dd.shape[0], st.fs / decimation, trim)
    Dd, Yd, td = Dd[keep], Yd[keep], td[keep]
    n, c = robot.n_joints, robot.n_parameters
    W = np.transpose(Dd, (1, 0, 2)).reshape(-1, c)
    Y = Yd.T.reshape(-1)
    groups = np.repeat(np.arange(n), Dd.shape[0])
    return LinearSystem(W=W, Y=Y, names=tuple(robot.parameter_names),
                        units=tuple(robot.parameter_units), row_groups=groups,
                        t=np.tile(td, n), model="idim")
