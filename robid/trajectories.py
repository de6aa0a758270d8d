"""Reference trajectories: quintic point-to-point through via-points and Fourier series.

Both kinds are objects with :meth:`evaluate` returning position, velocity and
acceleration at arbitrary instants, so simulations and controllers can sample them at
any rate (a computed-torque controller also needs the reference acceleration).

* :class:`QuinticViaPoints` — successive 5th-order polynomial moves, each starting and
  ending at rest (zero velocity and acceleration), the source's "classic 5th order
  polynomial trajectory generator" (§4.1: 30 random points in ``[-pi, pi]``);
* :class:`FourierTrajectory` — the finite Fourier series (1.19)-(1.21);
* :func:`optimize_fourier` — choose its coefficients to minimize
  ``lambda1 cond(W) + lambda2 / sigma_min(W)`` (1.22) of the IDIM observation matrix,
  with :func:`scipy.optimize.minimize`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

if TYPE_CHECKING:
    from .robots.base import RobotModel

Array = NDArray[np.float64]


class Trajectory(Protocol):
    """Anything that gives ``(q, qd, qdd)`` of shape ``(len(t), n_joints)`` at times ``t``."""

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        ...

    @property
    def duration(self) -> float:
        """Length in seconds (the trajectory is defined on ``[0, duration]``)."""
        ...

    def evaluate(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Position (rad), velocity (rad/s), acceleration (rad/s^2) at ``t`` (s)."""
        ...


@dataclass(frozen=True)
class QuinticViaPoints:
    """Rest-to-rest quintic moves through ``points`` at the instants ``times``.

    Between ``times[k]`` and ``times[k+1]`` joint ``j`` follows
    ``q = p_k + (p_{k+1} - p_k) s(u)``, ``u = (t - t_k)/(t_{k+1} - t_k)``, with the
    minimum-jerk profile ``s(u) = 10 u^3 - 15 u^4 + 6 u^5`` (zero velocity and
    acceleration at both ends). Before ``times[0]`` / after ``times[-1]`` the position is
    held.

    Parameters
    ----------
    points : array_like, shape (m, n_joints)
        Via-points in rad (``m >= 2``).
    times : array_like, shape (m,)
        Strictly increasing instants in s.
    """

    points: Array
    times: Array

    def __post_init__(self) -> None:
        p = np.asarray(self.points, dtype=float)
        if p.ndim == 1:
            p = p[:, None]
        t = np.asarray(self.times, dtype=float)
        if p.ndim != 2 or p.shape[0] < 2:
            raise ValueError(f"points must have shape (m >= 2, n_joints), got {np.shape(p)}")
        if t.shape != (p.shape[0],):
            raise ValueError(f"times must have shape ({p.shape[0]},), got {t.shape}")
        if not np.all(np.diff(t) > 0):
            raise ValueError("times must be strictly increasing")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(t))):
            raise ValueError("points and times must be finite")
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "times", t)

    @classmethod
    def random(cls, n_points: int = 30, n_joints: int = 2, duration: float = 50.0, *,
               low: float = -math.pi, high: float = math.pi,
               seed: int | np.random.Generator | None = 0) -> QuinticViaPoints:
        """``n_points`` uniform random via-points in ``[low, high]``, equally spaced in time.

        The source's §4.1 set-up is ``n_points=30`` in ``[-pi, pi]`` over 5000 samples at
        100 Hz (``duration=50``; the first point is reached at ``t = 0``).
        """
        n = check.integer("n_points", n_points, low=2)
        nj = check.integer("n_joints", n_joints, low=1)
        dur = check.real("duration", duration, low=0.0, low_open=True)
        rng = np.random.default_rng(seed)
        pts = rng.uniform(low, high, (n, nj))
        return cls(pts, np.linspace(0.0, dur, n))

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.points.shape[1])

    @property
    def duration(self) -> float:
        """``times[-1]`` in s."""
        return float(self.times[-1])

    def evaluate(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """``(q, qd, qdd)`` at ``t``, each of shape ``(len(t), n_joints)``."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.clip(np.searchsorted(self.times, ta, side="right") - 1, 0, self.times.size - 2)
        t0, t1 = self.times[k], self.times[k + 1]
        dt = t1 - t0
        u = np.clip((ta - t0) / dt, 0.0, 1.0)
        s = u**3 * (10 - 15 * u + 6 * u**2)
        ds = 30 * u**2 * (1 - u) ** 2
        dds = 60 * u * (1 - u) * (1 - 2 * u)
        inside = ((ta >= self.times[0]) & (ta <= self.times[-1]))[:, None]
        delta = self.points[k + 1] - self.points[k]
        q = self.points[k] + delta * s[:, None]
        qd = np.where(inside, delta * (ds / dt)[:, None], 0.0)
        qdd = np.where(inside, delta * (dds / dt**2)[:, None], 0.0)
        return q, qd, qdd


@dataclass(frozen=True)
class FourierTrajectory:
    """Finite Fourier series (1.19)-(1.21) of fundamental pulsation ``wf``.

    ``q_i(t) = q0_i + sum_j [a_ij sin(j wf t) - b_ij cos(j wf t)]``, ``j = 1..N``.

    Parameters
    ----------
    q0 : array_like, shape (n_joints,)
        Offsets in rad.
    a, b : array_like, shape (n_joints, N)
        Sine and cosine coefficients in rad.
    wf : float
        Fundamental pulsation in rad/s.
    duration : float, optional
        Length in s; one period ``2 pi / wf`` by default.
    """

    q0: Array
    a: Array
    b: Array
    wf: float
    duration_s: float | None = None

    def __post_init__(self) -> None:
        a = np.atleast_2d(np.asarray(self.a, dtype=float))
        b = np.atleast_2d(np.asarray(self.b, dtype=float))
        q0 = np.atleast_1d(np.asarray(self.q0, dtype=float))
        if a.shape != b.shape or a.shape[0] != q0.size:
            raise ValueError(f"a and b must have shape (n_joints={q0.size}, N), got {a.shape} "
                             f"and {b.shape}")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "q0", q0)
        object.__setattr__(self, "wf", check.real("wf", self.wf, low=0.0, low_open=True))
        if self.duration_s is not None:
            object.__setattr__(self, "duration_s",
                               check.real("duration", self.duration_s, low=0.0, low_open=True))

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.q0.size)

    @property
    def n_harmonics(self) -> int:
        """Number of harmonics ``N``."""
        return int(self.a.shape[1])

    @property
    def duration(self) -> float:
        """Length in s."""
        return float(self.duration_s) if self.duration_s is not None else 2 * math.pi / self.wf

    def evaluate(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """(1.19)-(1.21) at ``t``: arrays of shape ``(len(t), n_joints)``."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        jw = self.wf * np.arange(1, self.n_harmonics + 1)
        ph = ta[:, None] * jw[None, :]
        s, c = np.sin(ph), np.cos(ph)
        q = self.q0 + s @ self.a.T - c @ self.b.T
        qd = (c * jw) @ self.a.T + (s * jw) @ self.b.T
        qdd = -(s * jw**2) @ self.a.T + (c * jw**2) @ self.b.T
        return q, qd, qdd


def excitation_cost(robot: RobotModel, trajectory: Trajectory, t: ArrayLike,
                    lambda1: float = 1.0, lambda2: float = 1.0) -> float:
    """Criterion (1.22): ``lambda1 cond(W) + lambda2 / sigma_min(W)``.

    ``W`` stacks the IDIM regressor of ``robot`` evaluated on the reference trajectory at
    the instants ``t`` (s). Returns ``inf`` for a rank-deficient ``W``.
    """
    q, qd, qdd = trajectory.evaluate(t)
    W = robot.regressor(q, qd, qdd).reshape(-1, robot.n_parameters)
    s = np.linalg.svd(W, compute_uv=False)
    if s[-1] <= 1e-12 * s[0]:
        return math.inf
    return float(lambda1 * s[0] / s[-1] + lambda2 / s[-1])


@dataclass(frozen=True)
class FourierOptimization:
    """Result of :func:`optimize_fourier`: the trajectory and the criterion values."""

    trajectory: FourierTrajectory
    cost: float
    initial_cost: float
    cond: float
    success: bool
    n_evaluations: int


def optimize_fourier(robot: RobotModel, n_harmonics: int = 5, wf: float = 2 * math.pi / 10,
                     *, fs: float = 100.0, amplitude: float = 1.0, lambda1: float = 1.0,
                     lambda2: float = 1.0, max_position: float | None = math.pi,
                     seed: int | None = 0, maxiter: int = 200) -> FourierOptimization:
    """Exciting Fourier trajectory minimizing (1.22) over one period.

    Starts from random coefficients of size ``amplitude / (n_joints N)`` and runs
    :func:`scipy.optimize.minimize` (Nelder–Mead on the coefficients ``q0, a, b``). A
    quadratic penalty keeps ``|q| <= max_position`` on the sampled period.

    Parameters
    ----------
    robot : RobotModel
        Model whose IDIM regressor defines ``W``.
    n_harmonics : int
        Number of harmonics ``N``.
    wf : float
        Fundamental pulsation in rad/s (period ``2 pi / wf``).
    fs : float
        Rate (Hz) at which the period is sampled to build ``W``.
    amplitude, lambda1, lambda2, max_position, seed, maxiter
        Initial coefficient scale (rad), weights of (1.22), joint limit (rad, ``None`` for
        none), random seed and iteration limit.

    Returns
    -------
    FourierOptimization
    """
    from scipy.optimize import minimize

    nh = check.integer("n_harmonics", n_harmonics, low=1)
    fs = check.real("fs", fs, low=0.0, low_open=True)
    nj = robot.n_joints
    period = 2 * math.pi / check.real("wf", wf, low=0.0, low_open=True)
    t = np.arange(0.0, period, 1.0 / fs)
    rng = np.random.default_rng(seed)

    def unpack(z: Array) -> FourierTrajectory:
        q0 = z[:nj]
        a = z[nj:nj + nj * nh].reshape(nj, nh)
        b = z[nj + nj * nh:].reshape(nj, nh)
        return FourierTrajectory(q0, a, b, wf)

    def cost(z: Array) -> float:
        traj = unpack(z)
        c = excitation_cost(robot, traj, t, lambda1, lambda2)
        if max_position is not None:
            q, _, _ = traj.evaluate(t)
            excess = np.clip(np.abs(q) - max_position, 0.0, None)
            c += 1e3 * float(np.sum(excess**2))
        return c if math.isfinite(c) else 1e12

    z0 = rng.normal(scale=amplitude / (nj * nh), size=nj + 2 * nj * nh)
    c0 = cost(z0)
    out = minimize(cost, z0, method="Nelder-Mead",
                   options={"maxiter": int(maxiter), "xatol": 1e-6, "fatol": 1e-6})
    traj = unpack(np.asarray(out.x))
    q, qd, qdd = traj.evaluate(t)
    W = robot.regressor(q, qd, qdd).reshape(-1, robot.n_parameters)
    return FourierOptimization(trajectory=traj, cost=float(out.fun), initial_cost=c0,
                               cond=float(np.linalg.cond(W)), success=bool(out.success),
                               n_evaluations=int(out.nfev))
