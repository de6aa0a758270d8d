"""§1.4: DIDIM — closed-loop output-error identification using only the torque.

The actual robot and a simulated one (direct dynamics with the current parameters
``X_k``) track the same reference with the same control law. The simulated torque is,
by construction of the direct dynamics, ``tau_s = D(q_s, qd_s, qdd_s) X_k`` with the
*simulated* (noise-free) states; DIDIM (Gautier et al., 2013) uses the IDIM regressor of
the simulated states as the Jacobian of ``tau_s`` with respect to ``X`` (the analytical
IDIM Jacobian: the dependence of ``q_s`` on ``X`` is neglected), so each Gauss–Newton
step is an ordinary least squares

    X_{k+1} = argmin_X || tau_measured - D(q_s(X_k), qd_s(X_k), qdd_s(X_k)) X ||^2.

Stopping rules: the relative change of ``X`` below ``step_tol`` and either the relative
*decrease* of the residual norm below ``residual_tol`` (it stalls, or grows, at the noise
level: the friction switching makes the simulated torque slightly non-smooth in ``X``,
so with noise the iterates end in a small limit cycle instead of a fixed point) or the
relative residual ``||r|| / ||tau||`` below ``residual_tol`` (exact data), or
``max_iterations``. The returned estimate is the simulated iterate with the smallest
torque residual. No derivative of the measured position is needed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from jacobidiff import _validation as check

from ..robots.base import RobotModel
from ..simulate import Controller, SimulationData, simulate
from ..trajectories import Trajectory
from .loop import Array


@dataclass(frozen=True)
class DIDIMIteration:
    """One Gauss–Newton step: the parameters used, the torque residual norm, the step."""

    X: Array
    residual_norm: float
    relative_residual: float
    step_norm: float


@dataclass(frozen=True)
class DIDIMResult:
    """Final estimate, every iteration and why the iterations stopped."""

    estimates: Array
    iterations: tuple[DIDIMIteration, ...]
    converged: bool
    reason: str

    @property
    def n_iterations(self) -> int:
        """Number of Gauss–Newton steps taken."""
        return len(self.iterations)


def identify_didim(robot: RobotModel, tau_measured: ArrayLike, trajectory: Trajectory, fs: float,
          controller_factory: Callable[[], Controller], X0: ArrayLike, *,
          max_iterations: int = 20, residual_tol: float = 1e-4, step_tol: float = 1e-4,
          skip: float = 0.0, substeps: int = 2) -> DIDIMResult:
    """Identify ``X`` by DIDIM from the measured torque of a closed-loop experiment.

    Parameters
    ----------
    robot : RobotModel
        Model structure.
    tau_measured : array_like, shape (samples, n_joints)
        Measured torque at ``t_i = i / fs`` (N m).
    trajectory : Trajectory
        The reference of the experiment.
    fs : float
        Sampling rate (Hz).
    controller_factory : callable
        Returns the experiment's control law (same structure and gains; the simulated
        robot uses exactly this controller).
    X0 : array_like
        Initial parameters (must give a stable simulated closed loop).
    max_iterations : int
        Upper bound on Gauss–Newton steps.
    residual_tol, step_tol : float
        Stop when ``||X_{k+1} - X_k|| / ||X_{k+1}|| < step_tol`` and
        (``(r_{k-1} - r_k) / r_k < residual_tol`` or ``r_k / ||tau|| < residual_tol``).
    skip : float
        Seconds discarded at the start (closed-loop transient).
    substeps : int
        RK4 steps per period of the simulated closed loop.

    Returns
    -------
    DIDIMResult
    """
    fs = check.real("fs", fs, low=0.0, low_open=True)
    itmax = check.integer("max_iterations", max_iterations, low=1)
    rtol = check.real("residual_tol", residual_tol, low=0.0)
    stol = check.real("step_tol", step_tol, low=0.0)
    tau = np.asarray(tau_measured, dtype=float)
    n = tau.shape[0]
    if tau.ndim != 2 or tau.shape[1] != robot.n_joints:
        raise ValueError(f"tau_measured must have shape (samples, {robot.n_joints}), got "
                         f"{tau.shape}")
    first = round(check.real("skip", skip, low=0.0) * fs)
    if first >= n - robot.n_parameters:
        raise ValueError(f"skip={skip} s leaves too few samples of {n}")
    X = robot._params(X0).copy()
    Y = tau[first:].T.reshape(-1)
    its: list[DIDIMIteration] = []
    prev_r = np.inf
    for _ in range(itmax):
        sim: SimulationData = simulate(robot, X, trajectory, fs, n_samples=n,
                                       controller=controller_factory(), substeps=substeps)
        D = robot.regressor(sim.q, sim.qd, sim.qdd)[first:]
        W = np.transpose(D, (1, 0, 2)).reshape(-1, robot.n_parameters)
        r = float(np.linalg.norm(Y - sim.tau[first:].T.reshape(-1)))
        X_new = np.linalg.lstsq(W, Y, rcond=None)[0]
        step = float(np.linalg.norm(X_new - X)) / max(float(np.linalg.norm(X_new)), 1e-300)
        its.append(DIDIMIteration(X.copy(), r, r / float(np.linalg.norm(Y)), step))
        decrease = (prev_r - r) / max(r, 1e-300)
        X, prev_r = X_new, r
        if step < stol and (decrease < rtol or its[-1].relative_residual < rtol):
            if its[-1].relative_residual < rtol:
                return DIDIMResult(X, tuple(its), True, "residual and parameter change below "
                                   "tolerance")
            return DIDIMResult(_best(its), tuple(its), True, "parameter change below "
                               "tolerance, residual no longer decreasing")
    return DIDIMResult(_best(its), tuple(its), False, f"max_iterations={itmax} reached")


def _best(its: list[DIDIMIteration]) -> Array:
    """The simulated iterate with the smallest torque residual."""
    return min(its, key=lambda it: it.residual_norm).X.copy()
