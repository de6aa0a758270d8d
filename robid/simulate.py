"""Closed-loop simulation of a robot model tracking a reference, and measurement noise.

* Controllers: :class:`PD` (joint-space ``tau = Kp e + Kd ed``) and
  :class:`ComputedTorquePID` (``tau = D(q, qd, v) X_hat`` with
  ``v = qdd_r + Kd ed + Kp e + Ki int e``). :func:`pole_placement_gains` gives the gains
  of Appendix A.4, placing the error dynamics ``e''' + Kd e'' + Kp e' + Ki e = 0`` at
  ``(s + T)(s^2 + 2 xi w s + w^2)``: ``Kp = 2 xi w T + w^2``, ``Kd = T + 2 xi w``,
  ``Ki = T w^2``.
* Integration: fixed-step classical Runge–Kutta (RK4) with ``substeps`` steps per
  sampling period. With ``control_rate=None`` the control law is evaluated continuously
  (at every RK4 stage), so the recorded torque is exactly the torque applied at the
  sampling instant; with a control rate the torque is held (zero-order hold) over each
  control period, as a digital controller would.
* Noise: :func:`add_noise` at a given SNR, either the source's amplitude SNR
  ``10 log10(sum |x| / sum |w|)`` (SPEC errata c) or the usual power SNR
  ``10 log10(sum x^2 / sum w^2)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

if TYPE_CHECKING:
    from .robots.base import RobotModel
    from .trajectories import Trajectory

Array = NDArray[np.float64]
SNR_KINDS: tuple[str, ...] = ("amplitude", "power")
#: Largest number of RK4 steps of one simulation (checked before anything is allocated).
MAX_RK4_STEPS = 10**7
#: A state beyond this magnitude means the explicit integration diverged.
_DIVERGED = 1e100
NOISE_DISTRIBUTIONS: tuple[str, ...] = ("gaussian", "uniform")


def pole_placement_gains(w: float, xi: float = 0.8, T: float = 30.0) -> tuple[float, float, float]:
    """Gains ``(Kp, Kd, Ki)`` placing the poles at ``-T`` and ``w (-xi +- j sqrt(1 - xi^2))``.

    Appendix A.4 of the source: with ``w = 1`` and ``10`` rad/s, ``xi = 0.8`` and
    ``T = 30`` 1/s this gives ``Kp = 49 / 580``, ``Kd = 31.6 / 46``, ``Ki = 30 / 3000``.
    """
    w = check.real("w", w, low=0.0, low_open=True)
    xi = check.real("xi", xi, low=0.0, low_open=True)
    T = check.real("T", T, low=0.0, low_open=True)
    return 2 * xi * w * T + w**2, T + 2 * xi * w, T * w**2


class Controller(Protocol):
    """A control law ``tau = law(q, qd, e_int, reference)``."""

    def torque(self, q: Array, qd: Array, e_int: Array, ref: tuple[Array, Array, Array]
               ) -> Array:
        """Torque (N m), shape ``(1, n_joints)``, from the state and the reference."""
        ...


@dataclass(frozen=True)
class PD:
    """Joint-space PD ``tau = Kp (q_r - q) + Kd (qd_r - qd)`` (gains per joint, SI units)."""

    kp: Array
    kd: Array

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", np.atleast_1d(np.asarray(self.kp, dtype=float)))
        object.__setattr__(self, "kd", np.atleast_1d(np.asarray(self.kd, dtype=float)))

    @classmethod
    def from_poles(cls, robot: RobotModel, X: ArrayLike, w: float = 10.0, xi: float = 0.8
                   ) -> PD:
        """PD with ``Kp_j = m_j w^2``, ``Kd_j = 2 xi w m_j``, ``m_j`` the largest diagonal
        inertia of joint ``j`` over ``q2 in [-pi, pi]`` (a decoupled second-order design)."""
        qs = np.zeros((64, robot.n_joints))
        qs[:, -1] = np.linspace(-math.pi, math.pi, 64)
        M = robot.inertia_matrix(X, qs)
        m = np.max(np.diagonal(M, axis1=1, axis2=2), axis=0)
        return cls(m * w**2, 2 * xi * w * m)

    def torque(self, q: Array, qd: Array, e_int: Array, ref: tuple[Array, Array, Array]
               ) -> Array:
        """``Kp e + Kd ed``."""
        return self.kp * (ref[0] - q) + self.kd * (ref[1] - qd)


@dataclass(frozen=True)
class ComputedTorquePID:
    """Computed torque with PID outer loop: ``tau = D(q, qd, v) X_hat``.

    ``v = qdd_r + Kd (qd_r - qd) + Kp (q_r - q) + Ki int (q_r - q)``. With a perfect
    model (``X_hat = X``) the error obeys ``e''' + Kd e'' + Kp e' + Ki e = 0``.
    """

    robot: RobotModel
    X_hat: Array
    kp: float
    kd: float
    ki: float

    @classmethod
    def from_poles(cls, robot: RobotModel, X_hat: ArrayLike, w: float = 10.0, xi: float = 0.8,
                   T: float = 30.0) -> ComputedTorquePID:
        """Gains from :func:`pole_placement_gains`."""
        kp, kd, ki = pole_placement_gains(w, xi, T)
        return cls(robot, np.asarray(X_hat, dtype=float), kp, kd, ki)

    def torque(self, q: Array, qd: Array, e_int: Array, ref: tuple[Array, Array, Array]
               ) -> Array:
        """``D(q, qd, v) X_hat``."""
        v = ref[2] + self.kd * (ref[1] - qd) + self.kp * (ref[0] - q) + self.ki * e_int
        return np.asarray(self.robot.regressor(q, qd, v) @ self.X_hat)


@dataclass(frozen=True, eq=False)
class SimulationData:
    """Sampled closed-loop simulation (time on axis 0; ``samples x joints`` arrays).

    ``q`` and ``tau`` are the "measurements" (noise-free unless :meth:`with_noise`);
    ``qd``, ``qdd`` and ``q_ref`` are the true velocity, acceleration and reference,
    kept for validation.
    """

    t: Array
    q: Array
    tau: Array
    qd: Array
    qdd: Array
    q_ref: Array
    fs: float

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.t.size)

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def with_noise(self, snr_db: float, *, kind: str = "amplitude",
                   distribution: str = "gaussian",
                   seed: int | np.random.Generator | None = None) -> SimulationData:
        """Copy with noise added to ``q`` and ``tau`` (each joint separately) at ``snr_db``."""
        rng = np.random.default_rng(seed)
        q = add_noise(self.q, snr_db, kind=kind, distribution=distribution, seed=rng)
        tau = add_noise(self.tau, snr_db, kind=kind, distribution=distribution, seed=rng)
        return replace(self, q=q, tau=tau)


def snr(x: ArrayLike, noise: ArrayLike, kind: str = "amplitude", axis: int = 0) -> Array:
    """Signal-to-noise ratio in dB along ``axis``.

    ``kind="amplitude"``: ``10 log10(sum |x| / sum |w|)``, the definition the source uses
    (§2.2.3; SPEC errata c). ``kind="power"``: ``10 log10(sum x^2 / sum w^2)``.
    """
    check.choice("kind", kind, SNR_KINDS)
    xa, wa = np.asarray(x, dtype=float), np.asarray(noise, dtype=float)
    if kind == "amplitude":
        return np.asarray(10 * np.log10(np.sum(np.abs(xa), axis) / np.sum(np.abs(wa), axis)))
    return np.asarray(10 * np.log10(np.sum(xa**2, axis) / np.sum(wa**2, axis)))


def add_noise(x: ArrayLike, snr_db: float, *, kind: str = "amplitude",
              distribution: str = "gaussian", seed: int | np.random.Generator | None = None,
              axis: int = 0) -> Array:
    """Return ``x + w`` with white noise ``w`` scaled so that ``snr(x, w, kind) == snr_db``.

    The realization is scaled exactly (per column along ``axis``), not only in
    expectation. ``distribution`` is ``"gaussian"`` or ``"uniform"`` (zero mean).
    Domain: ``snr_db`` in ``[-200, 300]`` dB, finite ``|x| <= 1e150``.
    """
    check.choice("kind", kind, SNR_KINDS)
    check.choice("distribution", distribution, NOISE_DISTRIBUTIONS)
    level = check.real("snr_db", snr_db, low=-200.0, high=300.0)  # 10**(-snr/10) finite
    xa = check.signal("x", x, axis=axis)
    # |x| <= 1e150: the power SNR sums x^2, which must stay finite
    check.bounded("x", xa, 1e150)
    rng = np.random.default_rng(seed)
    w = (rng.standard_normal(xa.shape) if distribution == "gaussian"
         else rng.uniform(-1.0, 1.0, xa.shape))
    if kind == "amplitude":
        scale = np.sum(np.abs(xa), axis, keepdims=True) / np.sum(np.abs(w), axis, keepdims=True)
        scale *= 10 ** (-level / 10)
    else:
        scale = np.sqrt(np.sum(xa**2, axis, keepdims=True) / np.sum(w**2, axis, keepdims=True))
        scale *= 10 ** (-level / 20)
    return np.asarray(xa + scale * w)


def simulate(robot: RobotModel, X: ArrayLike, trajectory: Trajectory, fs: float = 100.0, *,
             n_samples: int | None = None, controller: Controller | None = None,
             substeps: int = 2, control_rate: float | None = None,
             initial_error: ArrayLike | None = None) -> SimulationData:
    """Simulate ``robot`` with true parameters ``X`` tracking ``trajectory`` in closed loop.

    Parameters
    ----------
    robot : RobotModel
        The plant (direct dynamics :meth:`RobotModel.acceleration`).
    X : array_like
        True parameters (SI).
    trajectory : Trajectory
        Reference; the robot starts on it (plus ``initial_error``).
    fs : float
        Sampling rate of the recorded data, Hz.
    n_samples : int, optional
        Number of samples; default covers ``trajectory.duration``.
    controller : PD or ComputedTorquePID, optional
        Default: :meth:`ComputedTorquePID.from_poles` with the true parameters and
        ``w = 10`` rad/s (Appendix A.4).
    substeps : int
        RK4 steps per sampling period (per control period with ``control_rate``).
    control_rate : float, optional
        Rate (Hz) of a zero-order-hold digital controller; must be an integer multiple
        of ``fs``. ``None`` (default): continuous-time control law.
    initial_error : array_like, optional
        ``q(0) - q_r(0)`` in rad.

    Returns
    -------
    SimulationData
        ``t`` (s, from 0), ``q`` and ``tau`` at the sampling instants (``tau`` is the
        torque applied at that instant), true ``qd``, ``qdd`` and the reference.

    Raises
    ------
    ValueError
        When the run needs more than ``MAX_RK4_STEPS`` (``10**7``) integration steps, or
        for parameters outside their stated ranges.
    """
    fs = check.real("fs", fs, low=0.0, low_open=True)
    Xa = np.asarray(X, dtype=float)
    if trajectory.n_joints != robot.n_joints:
        raise ValueError(f"trajectory has {trajectory.n_joints} joints but the robot has "
                         f"{robot.n_joints}")
    nsub = check.integer("substeps", substeps, low=1)
    if n_samples is None:
        n = math.floor(trajectory.duration * fs + 1e-9) + 1
    else:
        n = check.integer("n_samples", n_samples, low=2)
    ctrl: Controller = (ComputedTorquePID.from_poles(robot, Xa) if controller is None
                        else controller)
    if control_rate is None:
        ratio = 1
        hold = False
    else:
        cr = check.real("control_rate", control_rate, low=0.0, low_open=True)
        ratio = round(cr / fs)
        if ratio < 1 or abs(ratio * fs - cr) > 1e-9 * cr:
            raise ValueError(f"control_rate must be an integer multiple of fs={fs:g} Hz, got "
                             f"{cr:g}")
        hold = True
    nj = robot.n_joints
    Ts = 1.0 / fs
    h = Ts / (ratio * nsub)
    q_r0, qd_r0, _ = trajectory.evaluate([0.0])
    q = q_r0.copy()
    if initial_error is not None:
        q = q + np.asarray(initial_error, dtype=float).reshape(1, nj)
    qd = qd_r0.copy()
    e_int = np.zeros((1, nj))

    # reference at every RK4 stage instant, evaluated once (vectorized)
    n_steps = (n - 1) * ratio * nsub
    if n_steps > MAX_RK4_STEPS:
        raise ValueError(f"the simulation needs {n_steps} RK4 steps ((n_samples - 1) x "
                         f"control_rate/fs x substeps = {n - 1} x {ratio} x {nsub}), more than "
                         f"{MAX_RK4_STEPS}: shorten it, or lower control_rate or substeps")
    stage_t = (np.arange(n_steps)[:, None] * h + np.array([0.0, h / 2, h])).ravel()
    rq, rqd, rqdd = trajectory.evaluate(np.append(stage_t, (n - 1) * Ts))

    def ref(k: int) -> tuple[Array, Array, Array]:
        return rq[k:k + 1], rqd[k:k + 1], rqdd[k:k + 1]

    def deriv(k: int, q: Array, qd: Array, e_int: Array, tau: Array | None
              ) -> tuple[Array, Array, Array, Array]:
        r = ref(k)
        u = ctrl.torque(q, qd, e_int, r) if tau is None else tau
        return qd, robot.acceleration(Xa, q, qd, u), r[0] - q, u

    out_q = np.empty((n, nj))
    out_qd = np.empty((n, nj))
    out_qdd = np.empty((n, nj))
    out_tau = np.empty((n, nj))
    step = 0
    for i in range(n):
        out_q[i], out_qd[i] = q[0], qd[0]
        if i == n - 1:
            _, a, _, u = deriv(3 * n_steps, q, qd, e_int, None)
            out_qdd[i], out_tau[i] = a[0], u[0]
            break
        for c in range(ratio):
            held = ctrl.torque(q, qd, e_int, ref(3 * step)) if hold else None
            for s in range(nsub):
                k0 = 3 * step
                k1 = deriv(k0, q, qd, e_int, held)
                if c == 0 and s == 0:
                    out_qdd[i], out_tau[i] = k1[1][0], k1[3][0]
                k2 = deriv(k0 + 1, q + h / 2 * k1[0], qd + h / 2 * k1[1],
                           e_int + h / 2 * k1[2], held)
                k3 = deriv(k0 + 1, q + h / 2 * k2[0], qd + h / 2 * k2[1],
                           e_int + h / 2 * k2[2], held)
                k4 = deriv(k0 + 2, q + h * k3[0], qd + h * k3[1], e_int + h * k3[2], held)
                q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
                qd = qd + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
                e_int = e_int + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
                step += 1
                if not (np.abs(q).max() < _DIVERGED and np.abs(qd).max() < _DIVERGED):
                    raise ValueError(
                        f"the simulation diverged at t = {step * h:.4g} s (|q| or |qd| beyond "
                        f"{_DIVERGED:g}): the control law is too stiff for RK4 with "
                        f"{ratio * nsub} steps per sample at fs={fs:g} Hz; raise substeps "
                        "or fs, or lower the gains")
    t_out = np.arange(n, dtype=float) * Ts
    q_ref = trajectory.evaluate(t_out)[0]
    return SimulationData(t=t_out, q=out_q, tau=out_tau, qd=out_qd, qdd=out_qdd, q_ref=q_ref,
                          fs=fs)
