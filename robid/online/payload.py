"""Payload identification with known robot parameters (§1.5 (1.35)-(1.36), §2.3.3).

A payload fixed on the last link adds ``Delta X`` to that link's ten standard
parameters. Any identification model here is linear in the full parameter vector,
``Y = W X_full``, so with the robot's own parameters ``X`` known,

    Y - W X = W_L Delta X,      Delta X = W_L^+ (Y - W X)             (1.36)

with ``W_L`` the columns of the last link. :func:`payload_system` applies this to a
:class:`~robid.models.system.LinearSystem` built by IDIM (1.35) or by the modulating
functions + power model (2.22), so both share the data processing of the offline models.

:func:`payload_experiment` simulates §2.3.3: the 4R of Table 2.4 (:func:`four_r`)
carrying the payload from ``t = 0``, driven by a computed-torque PID that knows only the
robot without payload, sampled at 1 kHz, 30 dB noise on position and torque.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..models.system import LinearSystem
from ..robots.serial import SerialChain, four_r
from ..simulate import SimulationData, simulate
from ..trajectories import QuinticViaPoints
from .loop import Array

if TYPE_CHECKING:
    from ..lsq import LSQResult

#: ``Delta X`` of §2.3.3: ``[XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M]`` of the payload (SI).
PAYLOAD_DELTA = np.array([0.2, 0.3, 0.2, 0.2, 0.1, 0.3, 0.1, 0.5, 0.4, 2.0])
#: Table 2.5 (configuration Z1): modulating functions, IDIM-OLS, "IDIM+M".
SOURCE_2_5 = {"modulating": [0.2137, 0.2992, 0.2534, 0.1656, 0.0898, 0.2434, 0.0566, 0.4713,
                             0.3796, 2.0085],
              "IDIM-OLS": [0.1961, 0.3118, 0.2078, 0.2199, 0.1085, 0.2905, 0.0953, 0.4854,
                           0.4003, 1.9862],
              "IDIM+M": [0.2138, 0.2991, 0.2474, 0.1757, 0.0923, 0.2494, 0.0635, 0.4739,
                         0.3824, 2.0069]}


def payload_system(system: LinearSystem, robot: SerialChain, X_known: ArrayLike,
                   link: int | None = None) -> LinearSystem:
    """Reduce ``Y = W X_full`` to the payload unknowns of ``link`` (default: the last).

    Parameters
    ----------
    system : LinearSystem
        Built for ``robot`` with any model (columns = ``robot.parameter_names``).
    robot : SerialChain
    X_known : array_like
        The robot's parameters without payload.
    link : int, optional
        Link carrying the payload (1-based; default ``robot.n_joints``).
    """
    Xk = robot._params(X_known)
    if system.W.shape[1] != robot.n_parameters:
        raise ValueError(f"system has {system.W.shape[1]} columns, robot has "
                         f"{robot.n_parameters} parameters")
    cols = robot.link_columns(robot.n_joints if link is None else link)
    names = tuple(f"d{p}" for p in system.names[cols])
    return LinearSystem(W=system.W[:, cols], Y=system.Y - system.W @ Xk, names=names,
                        units=system.units[cols], row_groups=system.row_groups, t=system.t,
                        model=f"{system.model} payload")


@dataclass(frozen=True)
class NewtonEulerComputedTorque:
    """Computed-torque PID ``tau = NE(q, qd, v; X_hat)`` (fast path of a serial chain).

    ``v = qdd_r + Kd (qd_r - qd) + Kp (q_r - q) + Ki int (q_r - q)``; same law as
    :class:`robid.simulate.ComputedTorquePID`, evaluated by one Newton–Euler pass.
    """

    robot: SerialChain
    X_hat: Array
    kp: float
    kd: float
    ki: float

    def torque(self, q: Array, qd: Array, e_int: Array, ref: tuple[Array, Array, Array]
               ) -> Array:
        """``NE(q, qd, v) X_hat``."""
        v = ref[2] + self.kd * (ref[1] - qd) + self.kp * (ref[0] - q) + self.ki * e_int
        return self.robot.torque_newton_euler(self.X_hat, q, qd, v)


def payload_experiment(duration: float = 10.0, fs: float = 1000.0, *,
                       snr_db: float | None = 30.0, seed: int = 0,
                       delta: ArrayLike = PAYLOAD_DELTA
                       ) -> tuple[SerialChain, Array, SimulationData]:
    """Simulate the 4R with payload (§2.3.3); returns ``(robot, X_known, data)``.

    Reference: rest-to-rest quintics every second through random points in
    ``[-1.5, 1.5]`` rad (ours: the source only says "successive point to point").
    Controller gains: Appendix A.4 with ``w = 10`` rad/s. Noise: Gaussian at ``snr_db``
    (amplitude SNR, SPEC errata c) on ``q`` and ``tau``; ``None``: noise-free.
    """
    robot = four_r()
    X = robot.reference_parameters
    Xp = X.copy()
    Xp[robot.link_columns(robot.n_joints)] += np.asarray(delta, dtype=float)
    n_moves = int(np.ceil(duration))
    traj = QuinticViaPoints.random(n_moves + 1, robot.n_joints, duration=float(n_moves),
                                   low=-1.5, high=1.5, seed=seed + 11)
    from ..simulate import pole_placement_gains

    kp, kd, ki = pole_placement_gains(10.0)
    ctrl = NewtonEulerComputedTorque(robot, X, kp, kd, ki)
    n = round(duration * fs) + 1
    data = simulate(robot, Xp, traj, fs, n_samples=n, controller=ctrl, substeps=1)
    if snr_db is not None:
        data = data.with_noise(snr_db, seed=seed)
    return robot, X, replace(data)


def identify_payload(data: SimulationData, robot: SerialChain, X_known: ArrayLike,
                     model: str = "idim", *, trim: float = 1.0, q_cutoff: float = 2.5,
                     tau_cutoff: float = 10.0, interval: float = 1.0) -> LSQResult:
    """Payload ``Delta X`` by IDIM-OLS or MF + power with the source's filters (§2.3.3).

    Filters: position by a forward-backward Butterworth of total order 8 at ``q_cutoff``
    (2.5 Hz in the source) and the Euler central difference (and second difference for
    IDIM); torque by a forward-backward Butterworth (order 8) at ``tau_cutoff`` (10 Hz).
    MF + power: the JMF (2.9) ``l = 10..20``, ``k = 0, 1, 2`` plus ``sin^l``,
    ``l = 10..20`` on ``interval``-second intervals every 0.1 s. IDIM: decimation 10.
    """
    from jacobidiff import ButterworthDifference

    from ..models.idim import idim_system
    from ..models.mf_power import mf_power_system
    from ..models.processing import FilterSet
    from ..studies.ingredients import source_bank

    fs = data.fs
    f = [ButterworthDifference(k, 4, q_cutoff, zero_phase=True).realize(fs) for k in (0, 1, 2)]
    ftau = ButterworthDifference(0, 4, tau_cutoff, zero_phase=True).realize(fs)
    filters = FilterSet(f[0], f[1], f[2], torque=ftau)
    if model == "idim":
        system = idim_system(data, robot, filters, decimation=10, trim=trim)
    elif model == "mf-power":
        system = mf_power_system(data, robot, filters, source_bank(interval), intervals=interval,
                                 step=0.1, trim=trim)
    else:
        raise ValueError(f"model must be 'idim' or 'mf-power', got {model!r}")
    return payload_system(system, robot, X_known).solve("ols")
