"""Digital closed loop: a sampled controller driving a continuous-time robot.

Online identification needs what :func:`robid.simulate.simulate` does not offer: a
controller with internal state that changes while the robot moves (its parameter
estimate), measurements corrupted by noise *inside* the loop, and plant parameters
that change abruptly (a payload change). :func:`run_closed_loop` provides that:

* at every sampling instant ``t_k = k / fs`` the controller receives the measured
  position ``q_meas[k] = q(t_k) + w_q[k]`` and returns the torque ``tau[k]``, held
  constant (zero-order hold) on ``[t_k, t_k + Ts)``;
* the controller is then told the measured torque ``tau_meas[k] = tau[k] + w_tau[k]``
  (what a current sensor reports), which estimators use;
* the plant integrates its direct dynamics with classical RK4 (``substeps`` steps per
  period) with the parameters ``plant(t_k)`` of that period.

:class:`BackwardDifference` is the velocity feedback the source uses (one- or two-step
backward difference of the measured position), and :func:`noise_std_for_snr` turns the
source's amplitude SNR (SPEC errata c) into a Gaussian standard deviation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

if TYPE_CHECKING:
    from ..robots.base import RobotModel
    from ..trajectories import Trajectory

Array = NDArray[np.float64]


class DigitalController(Protocol):
    """A sampled control law with memory (see :func:`run_closed_loop`)."""

    def control(self, k: int, t: float, q_meas: Array, ref: tuple[Array, Array, Array]
                ) -> Array:
        """Torque (N m), shape ``(n_joints,)``, from the measurement at sample ``k``.

        ``ref`` is ``(q_r, qd_r, qdd_r)`` at ``t``, each of shape ``(n_joints,)``.
        """
        ...

    def observe_torque(self, k: int, tau_meas: Array) -> None:
        """Receive the measured torque of sample ``k`` (after :meth:`control`)."""
        ...


class BackwardDifference:
    """Causal velocity from the measured position: one- or two-step backward difference.

    ``steps=1``: ``(q[k] - q[k-1]) / Ts`` (first order, half a sample of delay);
    ``steps=2``: ``(3 q[k] - 4 q[k-1] + q[k-2]) / (2 Ts)`` (second order, exact on
    quadratics). Before enough samples exist the missing ones equal the first sample
    (zero velocity at start, consistent with a robot starting at rest).

    Parameters
    ----------
    fs : float
        Sampling rate in Hz.
    steps : {1, 2}
        Number of past samples used.
    """

    def __init__(self, fs: float, steps: int = 1) -> None:
        self.fs = check.real("fs", fs, low=0.0, low_open=True)
        self.steps = check.integer("steps", steps, low=1, high=2)
        self._prev: list[Array] = []

    def __call__(self, q: Array) -> Array:
        """Push ``q[k]`` and return the velocity estimate at ``t_k`` (rad/s)."""
        q = np.asarray(q, dtype=float)
        if not self._prev:
            self._prev = [q.copy(), q.copy()]
        q1, q2 = self._prev[-1], self._prev[-2]
        if self.steps == 1:
            v = (q - q1) * self.fs
        else:
            v = (3.0 * q - 4.0 * q1 + q2) * (0.5 * self.fs)
        self._prev = [q1, q.copy()]
        return np.asarray(v)


@dataclass(frozen=True, eq=False)
class ClosedLoopRun:
    """Record of :func:`run_closed_loop` (time on axis 0, ``samples x joints`` arrays).

    ``q``, ``qd`` are the true states, ``q_meas`` / ``tau_meas`` what the controller
    measured, ``tau`` the torque applied on ``[t_k, t_k + Ts)``, ``q_ref`` / ``qd_ref``
    the reference, ``plant_parameters`` the plant's ``X`` in every period.
    """

    t: Array
    q: Array
    qd: Array
    qdd: Array
    q_meas: Array
    tau: Array
    tau_meas: Array
    q_ref: Array
    qd_ref: Array
    plant_parameters: Array
    fs: float

    @property
    def tracking_error(self) -> Array:
        """``q_ref - q`` (true position), rad."""
        return np.asarray(self.q_ref - self.q)

    def max_tracking_error(self, after: float = 0.0) -> float:
        """``max |q_ref - q|`` over all joints for ``t >= after`` (rad)."""
        sel = self.t >= after - 1e-12
        return float(np.max(np.abs(self.tracking_error[sel])))

    def measured(self) -> MeasuredRun:
        """The measured signals as a data set (``t``, ``q``, ``tau``) for identification."""
        return MeasuredRun(self.t, self.q_meas, self.tau_meas)


@dataclass(frozen=True, eq=False)
class MeasuredRun:
    """Measured position and torque, the input of the identification models."""

    t: Array
    q: Array
    tau: Array


def noise_std_for_snr(x: ArrayLike, snr_db: float, kind: str = "amplitude") -> Array:
    """Per-column standard deviation of Gaussian noise giving ``snr_db`` against ``x``.

    ``kind="amplitude"`` (the source's SNR, SPEC errata c): ``mean |x| / mean |w| =
    10^(snr/10)`` with ``mean |w| = sigma sqrt(2/pi)``; ``kind="power"``:
    ``rms(x) / sigma = 10^(snr/20)``. ``x`` has time on axis 0.
    """
    level = check.real("snr_db", snr_db)
    check.choice("kind", kind, ("amplitude", "power"))
    xa = check.signal("x", x, axis=0)
    if kind == "amplitude":
        return np.asarray(np.mean(np.abs(xa), axis=0) / 10 ** (level / 10)
                          / math.sqrt(2.0 / math.pi))
    return np.asarray(np.sqrt(np.mean(xa**2, axis=0)) / 10 ** (level / 20))


def run_closed_loop(robot: RobotModel, plant: ArrayLike | Callable[[float], ArrayLike],
                    controller: DigitalController, trajectory: Trajectory, fs: float,
                    duration: float, *, substeps: int = 1,
                    q_noise: ArrayLike | None = None, tau_noise: ArrayLike | None = None,
                    seed: int | np.random.Generator | None = 0) -> ClosedLoopRun:
    """Simulate ``controller`` (sampled at ``fs``) driving ``robot`` along ``trajectory``.

    Parameters
    ----------
    robot : RobotModel
        Plant model (direct dynamics :meth:`~robid.robots.RobotModel.acceleration`).
    plant : array_like or callable
        True parameters, or a function ``t -> X`` evaluated at every sampling instant
        (piecewise-constant parameters: an abrupt change at ``t_c`` acts from the first
        sample ``t_k >= t_c``).
    controller : DigitalController
        Sampled controller, called once per period.
    trajectory : Trajectory
        Reference; the robot starts at rest on ``q_r(0)``.
    fs : float
        Sampling (= control) rate in Hz.
    duration : float
        Simulated time in s (``round(duration fs) + 1`` samples).
    substeps : int
        RK4 steps per sampling period.
    q_noise, tau_noise : array_like, optional
        Standard deviations (per joint) of white Gaussian noise added to the measured
        position (rad) and torque (N m); see :func:`noise_std_for_snr`.
    seed : int or Generator, optional
        Noise seed.

    Returns
    -------
    ClosedLoopRun
    """
    fs = check.real("fs", fs, low=0.0, low_open=True)
    duration = check.real("duration", duration, low=0.0, low_open=True)
    nsub = check.integer("substeps", substeps, low=1)
    n = round(duration * fs) + 1
    nj = robot.n_joints
    Ts = 1.0 / fs
    h = Ts / nsub
    t = np.arange(n, dtype=float) * Ts
    rq, rqd, rqdd = trajectory.evaluate(t)
    rng = np.random.default_rng(seed)

    def noise(std: ArrayLike | None, name: str) -> Array:
        if std is None:
            return np.zeros((n, nj))
        s = np.broadcast_to(np.asarray(std, dtype=float), (nj,))
        if np.any(s < 0) or not np.all(np.isfinite(s)):
            raise ValueError(f"{name} must be finite standard deviations >= 0, got {s}")
        return np.asarray(rng.standard_normal((n, nj)) * s)

    wq, wt = noise(q_noise, "q_noise"), noise(tau_noise, "tau_noise")
    if callable(plant):
        plant_fn: Callable[[float], ArrayLike] = plant
    else:
        X_const = np.asarray(plant, dtype=float)

        def plant_fn(_t: float) -> ArrayLike:
            return X_const
    q = rq[0:1].copy()
    qd = np.zeros((1, nj))
    out = {name: np.empty((n, nj)) for name in ("q", "qd", "qdd", "qm", "tau", "taum")}
    Xs = np.empty((n, robot.n_parameters))
    for k in range(n):
        X = np.asarray(plant_fn(float(t[k])), dtype=float)
        Xs[k] = X
        qm = q[0] + wq[k]
        u = np.asarray(controller.control(k, float(t[k]), qm, (rq[k], rqd[k], rqdd[k])),
                       dtype=float).reshape(1, nj)
        controller.observe_torque(k, u[0] + wt[k])
        a1 = robot.acceleration(X, q, qd, u)
        out["q"][k], out["qd"][k], out["qdd"][k] = q[0], qd[0], a1[0]
        out["qm"][k], out["tau"][k], out["taum"][k] = qm, u[0], u[0] + wt[k]
        if k == n - 1:
            break
        for s in range(nsub):
            k1v, k1a = qd, (a1 if s == 0 else robot.acceleration(X, q, qd, u))
            k2v = qd + h / 2 * k1a
            k2a = robot.acceleration(X, q + h / 2 * k1v, k2v, u)
            k3v = qd + h / 2 * k2a
            k3a = robot.acceleration(X, q + h / 2 * k2v, k3v, u)
            k4v = qd + h * k3a
            k4a = robot.acceleration(X, q + h * k3v, k4v, u)
            q = q + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            qd = qd + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
    return ClosedLoopRun(t=t, q=out["q"], qd=out["qd"], qdd=out["qdd"], q_meas=out["qm"],
                         tau=out["tau"], tau_meas=out["taum"], q_ref=rq, qd_ref=rqd,
                         plant_parameters=Xs, fs=fs)


def pid_gains(w: ArrayLike, xi: float = 0.8, T: float = 30.0) -> tuple[Array, Array, Array]:
    """Per-joint ``(Kp, Kd, Ki)`` of Appendix A.4 for the pulsations ``w`` (rad/s).

    ``w = [1, 10]`` gives the source's ``Kp = [49, 580]``, ``Kd = [31.6, 46]``,
    ``Ki = [30, 3000]``; ``w = [20, 20]`` the high gains of §5.4.3 (``1360, 62, 12000``).

    Examples
    --------
    >>> kp, kd, ki = pid_gains([1.0, 10.0])
    >>> kp.tolist(), kd.tolist(), ki.tolist()
    ([49.0, 580.0], [31.6, 46.0], [30.0, 3000.0])
    """
    from ..simulate import pole_placement_gains

    ws = np.atleast_1d(np.asarray(w, dtype=float))
    g = np.array([pole_placement_gains(float(wi), xi, T) for wi in ws])
    return g[:, 0].copy(), g[:, 1].copy(), g[:, 2].copy()
