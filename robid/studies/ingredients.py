"""Ingredients shared by the offline and online studies: the 2R data, filters and banks.

Set-ups (source §2.2.3, §2.2.4, §2.3.1, §4.1; SPEC §10 and its errata): see
:mod:`robid.studies.offline`.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

from ..identify import Identification, identify
from ..models.processing import FilterSet
from ..robots import TwoR
from ..simulate import SimulationData, simulate
from ..trajectories import QuinticViaPoints

if TYPE_CHECKING:
    from modfunc import Bank

FS_2R = 100.0
PARAMS_2R = ("ZZ1R", "ZZ2", "LMX2", "LMY2", "Fv1", "Fs1", "Fv2", "Fs2")
MODEL_ROWS: tuple[str, ...] = ("IDIM-OLS", "IDIM-WLS", "power", "energy", "MF+power(1)",
                               "MF+power(2)")



@lru_cache(maxsize=4)
def two_r_data(quick: bool = False, seed: int = 0) -> SimulationData:
    """The noise-free 2R simulation of §4.1 (cached): 5000 samples at 100 Hz.

    ``quick``: 12 via-points over 20 s (2001 samples).
    """
    robot = TwoR()
    n_pts, dur = (12, 20.0) if quick else (30, 49.99)
    traj = QuinticViaPoints.random(n_pts, 2, duration=dur, seed=seed)
    return simulate(robot, robot.reference_parameters, traj, fs=FS_2R)


def butterworth_filters(fs: float = FS_2R, total_order: int = 12, cutoff: float = 8.0
                        ) -> FilterSet:
    """Forward-backward Butterworth + Euler central difference for orders 0, 1, 2.

    ``total_order`` is the order of the forward-backward pass (the source's "order 12":
    6 forward + 6 backward); :class:`jacobidiff.ButterworthDifference` takes the order of
    one pass.
    """
    from jacobidiff import ButterworthDifference

    if total_order % 2:
        raise ValueError(f"total_order must be even (forward + backward), got {total_order}")
    f = [ButterworthDifference(n, total_order // 2, cutoff, zero_phase=True).realize(fs)
         for n in (0, 1, 2)]
    return FilterSet(f[0], f[1], f[2])


def jacobi_filters(fs: float = FS_2R, rule: str = "exact",
                   windows: tuple[float, float, float] = (0.16, 0.24, 0.28)) -> FilterSet:
    """Central Jacobi ``kappa = mu = 2``, ``q = 2`` for orders 0, 1, 2 (§4.1 windows)."""
    from jacobidiff import CentralJacobi

    f = [CentralJacobi(n, 2.0, 2.0, 2, T=T).fir(fs, rule)  # type: ignore[arg-type]
         for n, T in zip((0, 1, 2), windows, strict=True)]
    return FilterSet(f[0], f[1], f[2])


def source_bank(T: float = 1.0, smf: bool = True) -> Bank:
    """The JMF (2.9) ``l = 10..20``, ``k = 0, 1, 2`` (+ SMF ``l = 10..20``) bank."""
    from modfunc import SMF, Bank

    fns = list(Bank.normalized_jmf(T))
    if smf:
        fns += [SMF(float(ell), T) for ell in range(10, 21)]
    return Bank(fns)


def run_model(row: str, data: SimulationData, filters: FilterSet, bank: Bank,
              trim: float = 2.0) -> Identification:
    """One row of Tables 4.2 / 4.3."""
    robot = TwoR()
    if row in ("IDIM-OLS", "IDIM-WLS"):
        return identify(data, robot, "idim", filters=filters,
                        lsq="wls" if row == "IDIM-WLS" else "ols", trim=trim)
    if row in ("power", "energy"):
        return identify(data, robot, row, filters=filters, trim=trim)
    iv: float | list[float] = 0.1 if row == "MF+power(1)" else [0.5, 1.0]
    return identify(data, robot, "mf-power", filters=filters, bank=bank, intervals=iv,
                    trim=trim)


__all__ = ["FS_2R", "MODEL_ROWS", "PARAMS_2R", "butterworth_filters", "jacobi_filters",
           "run_model", "source_bank", "two_r_data"]
