"""Modulating functions + power model (2.18)-(2.20).

For every interval ``[t_a, t_b]`` and every modulating function ``g`` of the bank
(rescaled to the interval, time origin ``t_a``):

    int g qd' tau = - int g' h K + int g qd' F(qd) X_f

so neither the acceleration nor ``dh/dt`` is needed: integration by parts moves the
derivative of the energy onto ``g`` (which vanishes at both ends). Integrals are computed
by :meth:`modfunc.Bank.integrals` (vectorized, no Python loop over intervals).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .intervals import interval_indices
from .power import power_integrands
from .processing import FilterSet, MeasuredData, estimate_states
from .system import LinearSystem

if TYPE_CHECKING:
    from modfunc import Bank

    from ..robots.base import RobotModel


def mf_power_system(data: MeasuredData, robot: RobotModel, filters: FilterSet, bank: Bank, *,
                    intervals: float | Sequence[float] = 0.1, step: float | None = None,
                    decimation: int = 10, trim: float = 0.0,
                    rule: str = "trapezoidal") -> LinearSystem:
    """Build the MF + power system: one row per (interval, function).

    Parameters
    ----------
    data, robot, filters
        As for :func:`robid.models.idim.idim_system` (no acceleration filter needed).
    bank : modfunc.Bank
        Modulating functions of order ``>= 1``.
    intervals : float or sequence of float
        Interval length(s) ``t_b - t_a`` in s; several lengths are combined (the
        source's "0.5 s plus 1 s").
    step : float, optional
        Seconds between interval starts; default ``decimation / fs``.
    decimation : int
        Sets the default ``step``.
    trim : float
        Seconds at both ends where no interval may start or end.
    rule : {"trapezoidal", "simpson"}
        Quadrature of :meth:`modfunc.Bank.integrals`.
    """
    if bank.order < 1:
        raise ValueError(f"the MF + power model needs modulating functions of order >= 1, the "
                         f"bank has order {bank.order}")
    st = estimate_states(data, filters, acceleration=False)
    h, f, p = power_integrands(robot, st)
    lengths = ([float(intervals)] if isinstance(intervals, (int, float))
               else [float(v) for v in intervals])
    stp = decimation / st.fs if step is None else step
    idx = [interval_indices(st.t.size, st.fs, L, stp, trim) for L in lengths]
    a = np.concatenate([i[0] for i in idx])
    b = np.concatenate([i[1] for i in idx])
    iv = np.column_stack([a, b]) / st.fs
    c = robot.n_parameters
    X = np.column_stack([p, h, f])  # one pass: (s, 1 + 2c)
    M0 = bank.integrals(X[:, [0, *range(1 + c, 1 + 2 * c)]], st.fs, 0, intervals=iv,
                        rule=rule)  # type: ignore[arg-type]
    M1 = bank.integrals(h, st.fs, 1, intervals=iv, rule=rule)  # type: ignore[arg-type]
    Y = M0[:, :, 0].reshape(-1)
    W = (-M1 + M0[:, :, 1:]).reshape(-1, c)
    t = np.repeat(st.t[a], len(bank))
    return LinearSystem(W=np.asarray(W, dtype=float), Y=np.asarray(Y, dtype=float),
                        names=tuple(robot.parameter_names), units=tuple(robot.parameter_units),
                        row_groups=np.zeros(Y.size, dtype=np.intp), t=t, model="mf-power")
