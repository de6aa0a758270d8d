"""Energy identification model (1.30)-(1.31).

On intervals ``[t_a, t_b]``: ``int qd' tau dt = Delta h K + int qd' F(qd) dt X_f``.
The energy functions and the integrands are first passed through the zero-phase
anti-aliasing low-pass of the decimation (§1.2: "the parallel decimate procedure is
applied on the energy model"); that keeps the relation exact because the same linear
filter is applied to every term. Integrals use Simpson's rule on the samples by default.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from jacobidiff import _validation as check

from .intervals import interval_indices
from .power import power_integrands
from .processing import FilterSet, MeasuredData, estimate_states, lowpass
from .system import LinearSystem

if TYPE_CHECKING:
    from ..robots.base import RobotModel


RULES: tuple[str, ...] = ("simpson", "trapezoidal")


def interval_integrals(x: np.ndarray, fs: float, a: np.ndarray, b: np.ndarray,
                       rule: str = "simpson") -> np.ndarray:
    """``int_{t_a}^{t_b} x dt`` for every interval (samples ``a[i] .. b[i]``, one length).

    ``x`` has time on axis 0; the result has shape ``(len(a),) + x.shape[1:]``.
    ``"simpson"`` needs an even number of sampling intervals.
    """
    check.choice("rule", rule, RULES)
    L = int(b[0] - a[0])
    if np.any(b - a != L):
        raise ValueError("interval_integrals needs intervals of one common length")
    w = np.full(L + 1, 1.0)
    if rule == "simpson":
        if L % 2:
            raise ValueError(f"rule 'simpson' needs an even number of sampling intervals per "
                             f"interval, got {L}; use rule='trapezoidal'")
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        w /= 3.0
    else:
        w[0] = w[-1] = 0.5
    windows = x[a[:, None] + np.arange(L + 1)]  # (m, L + 1, ...)
    return np.asarray(np.tensordot(w, windows, axes=([0], [1])) / fs)


def energy_system(data: MeasuredData, robot: RobotModel, filters: FilterSet, *,
                  interval: float = 0.1, step: float | None = None, decimation: int = 10,
                  trim: float = 0.0, rule: str = "simpson") -> LinearSystem:
    """Build the energy-model system, one equation per interval.

    Parameters
    ----------
    data, robot, filters
        As for :func:`robid.models.idim.idim_system` (no acceleration filter needed).
    interval : float
        ``t_b - t_a`` in seconds (the source: ``n_d / fs`` = 0.1 s at 100 Hz).
    step : float, optional
        Seconds between interval starts; default ``interval`` (consecutive intervals).
    decimation : int
        Factor of the anti-aliasing low-pass applied to ``h`` and the integrands
        (``1`` = none).
    trim : float
        Seconds at both ends where no interval may start or end.
    rule : {"simpson", "trapezoidal"}
        Quadrature of the integrals. Simpson (the default) matters: with the trapezoidal
        rule the quadrature error of ``int qd' tau`` over 0.1 s intervals gives
        systematic errors of ~0.2 % on the 2R parameters even with exact velocities,
        Simpson's ~0.02 % (measured on the Table 4.2 trajectory).
    """
    st = estimate_states(data, filters, acceleration=False)
    h, f, p = power_integrands(robot, st)
    h, f, p = (lowpass(v, decimation, axis=0) for v in (h, f, p))
    a, b = interval_indices(st.t.size, st.fs, interval, interval if step is None else step,
                            trim)
    W = (h[b] - h[a]) + interval_integrals(f, st.fs, a, b, rule)
    Y = interval_integrals(p, st.fs, a, b, rule)
    return LinearSystem(W=W, Y=Y, names=tuple(robot.parameter_names),
                        units=tuple(robot.parameter_units),
                        row_groups=np.zeros(Y.size, dtype=np.intp), t=st.t[a], model="energy")
