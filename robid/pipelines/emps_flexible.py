"""The flexible EMPS identified from the motor position and force only (3.29)-(3.36).

``F = D2 X2`` with ``D2 = [-F'', q^(4), q^(3), q'', q', sign(q'), 1]`` (see
:class:`robid.robots.emps.EMPSMotorOnly`): derivatives of the position up to order 4 and
of the force up to order 2, all by central (zero-delay) filters, then the benchmark's
processing (rows from the 50th sample and where every window is complete, parallel
decimation by 10, OLS) and the recovery of the physical parameters (3.34)-(3.36).

Differentiators, as in §3.5.6 of the source:

* :func:`jacobi_filters` — central Jacobi ``kappa = mu = 2``, ``q = 2``, by default with
  the source's windows (position 0.1 / 0.2 / 0.24 / 0.4 / 0.52 s for orders 0..4, force
  0.16 / 0.32 s for orders 1, 2);
* :func:`tuned_jacobi_filters` — the same family with windows tuned to the bandwidth of
  the Butterworth differentiators below;
* :func:`butterworth_filters` — zero-phase Butterworth (the source's order 6) and
  repeated central differences.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jacobidiff import _validation as check
from jacobidiff.filters import Filter

from ..datasets.emps import EMPSRun
from ..lsq import LSQResult, solve
from ..robots.emps import EMPSMotorOnly, FlexibleParameters
from .signal_ops import decimate

Array = NDArray[np.float64]

#: The source's windows (s): position derivatives 0..4 and force derivatives 1, 2.
SOURCE_POSITION_WINDOWS: tuple[float, ...] = (0.1, 0.2, 0.24, 0.4, 0.52)
SOURCE_FORCE_WINDOWS: tuple[float, ...] = (0.16, 0.32)


@dataclass(frozen=True)
class MotorOnlyFilters:
    """Zero-delay filters for ``q', q'', q''', q''''`` and ``F''``.

    Attributes
    ----------
    position : tuple of Filter
        Orders 1..4 (index ``k - 1`` estimates ``q^(k)``).
    force_dd : Filter
        Order 2, applied to the force.
    label : str
        Description for tables.
    """

    position: tuple[Filter, ...]
    force_dd: Filter
    label: str

    def __post_init__(self) -> None:
        if len(self.position) != 4:
            raise ValueError(f"position needs the filters of orders 1..4, got "
                             f"{len(self.position)}")
        for k, f in enumerate(self.position, start=1):
            if f.order != k or abs(f.delay) > 1e-12:
                raise ValueError(f"position[{k - 1}] must be a zero-delay filter of order {k}, "
                                 f"got order {f.order}, delay {f.delay!r} s")
        if self.force_dd.order != 2 or abs(self.force_dd.delay) > 1e-12:
            raise ValueError("force_dd must be a zero-delay filter of order 2")


def jacobi_filters(fs: float, *, position_windows: Sequence[float] = SOURCE_POSITION_WINDOWS,
                   force_windows: Sequence[float] = SOURCE_FORCE_WINDOWS, kappa: float = 2.0,
                   mu: float = 2.0, q: int = 2) -> MotorOnlyFilters:
    """Central Jacobi filters (``rule="exact"``); windows for orders 0..4 and force 1, 2.

    The order-0 position window is accepted for symmetry with the source but unused (the
    model has no position column).
    """
    from jacobidiff import CentralJacobi

    if len(position_windows) != 5 or len(force_windows) != 2:
        raise ValueError("give 5 position windows (orders 0..4) and 2 force windows "
                         "(orders 1, 2)")

    def fir(n: int, T: float) -> Filter:
        return CentralJacobi(order=n, kappa=kappa, mu=mu, q=q, T=float(T)).fir(fs, "exact")

    pos = tuple(fir(n, position_windows[n]) for n in range(1, 5))
    label = (f"central Jacobi κ={kappa:g} μ={mu:g} q={q}, q: T="
             + "/".join(f"{T:g}" for T in position_windows[1:]) + " s, F'': T="
             + f"{force_windows[1]:g} s")
    return MotorOnlyFilters(position=pos, force_dd=fir(2, force_windows[1]), label=label)


def tuned_jacobi_filters(fs: float, *, filter_order: int = 6, cutoff: float = 100.0,
                         kappa: float = 2.0, mu: float = 2.0, q: int = 2) -> MotorOnlyFilters:
    """Central Jacobi filters tuned to the bandwidth of :func:`butterworth_filters`.

    Each order's window has the -3 dB cutoff closest to that of the zero-phase
    Butterworth (``filter_order``, ``cutoff``) + central differences of the same order
    (:func:`robid.pipelines.emps.jacobi_bank`); the force filter is the order-2 one.
    """
    from .emps import ButterworthCentralDifference, jacobi_bank

    ref = ButterworthCentralDifference(order=filter_order, cutoff=cutoff)
    tuned = jacobi_bank(fs, max_order=4, kappa=kappa, mu=mu, q=q, reference=ref)
    f = tuned.bank.filters
    label = (f"central Jacobi κ={kappa:g} μ={mu:g} q={q} tuned to Butterworth "
             f"{filter_order} @ {cutoff:g} Hz, T=" + "/".join(
                 f"{T:g}" for T in tuned.windows_s[1:]) + " s")
    return MotorOnlyFilters(position=tuple(f[1:5]), force_dd=f[2], label=label)


def butterworth_filters(fs: float, *, filter_order: int = 6,
                        cutoff: float = 100.0) -> MotorOnlyFilters:
    """Zero-phase Butterworth (``filter_order`` per pass) + central differences."""
    from jacobidiff import ButterworthDifference

    filter_order = check.integer("filter_order", filter_order, low=1)
    pos = tuple(ButterworthDifference(n, filter_order, cutoff).realize(fs) for n in range(1, 5))
    return MotorOnlyFilters(position=pos,
                            force_dd=ButterworthDifference(2, filter_order, cutoff).realize(fs),
                            label=f"Butterworth {filter_order} @ {cutoff:g} Hz + central "
                                  "differences")


@dataclass(frozen=True)
class MotorOnlyIdentification:
    """Result of :func:`identify_motor_only`.

    Attributes
    ----------
    result : LSQResult
        OLS on ``o1..o7`` (``std`` with ``||e|| / sqrt(r - c)``).
    physical : FlexibleParameters
        ``ZZ1, ZZ2, Fv1, Fs1, K12, Foff`` recovered by (3.34)-(3.36).
    first, last : int
        Samples (inclusive) used before decimation.
    label : str
        Differentiators used.
    """

    result: LSQResult
    physical: FlexibleParameters
    first: int
    last: int
    label: str


def identify_motor_only(run: EMPSRun, filters: MotorOnlyFilters, *, skip: int = 49,
                        decimation: int = 10, matlab_compat: bool = True,
                        margin: int = 200) -> MotorOnlyIdentification:
    """Identify ``o1..o7`` of (3.33) from ``run`` and recover the physical parameters.

    Rows: from sample ``max(skip, first complete window) + margin`` to the last complete
    window minus ``margin``; then parallel decimation and OLS. The force itself (the
    left-hand side) is not filtered. The default ``margin`` (200 samples) drops the
    start-up transients of forward-backward filters, which the 4th derivative amplifies
    (on a synthetic two-mass motion, without it the Butterworth estimates of ``o1..o3``
    are off by 30 %, with it by 0.4 %).
    """
    skip = check.integer("skip", skip, low=0)
    margin = check.integer("margin", margin, low=0)
    model = EMPSMotorOnly()
    d = [np.asarray(f.apply(run.qm, axis=0), dtype=float) for f in filters.position]
    fdd = np.asarray(filters.force_dd.apply(run.force, axis=0), dtype=float)
    D = model.regressor(d[0], d[1], d[2], d[3], fdd)
    good = np.flatnonzero(np.all(np.isfinite(D), axis=1))
    if good.size == 0:
        raise ValueError(f"{run.source}: the run is shorter than the differentiator windows")
    first, last = max(skip, int(good[0])) + margin, int(good[-1]) - margin
    if last - first < 30 * decimation:
        raise ValueError(f"{run.source}: too few samples ({last - first + 1}) after trimming")
    rows = slice(first, last + 1)
    if not np.all(np.isfinite(D[rows])):
        raise ValueError("derivative estimates have NaN inside the run")
    W = decimate(D[rows], decimation, axis=0, matlab_compat=matlab_compat)
    Y = decimate(run.force[rows], decimation, axis=0, matlab_compat=matlab_compat)
    res = solve(W, Y, model.parameter_names, units=model.parameter_units)
    return MotorOnlyIdentification(result=res,
                                   physical=model.physical_parameters(res.estimates),
                                   first=first, last=last, label=filters.label)
