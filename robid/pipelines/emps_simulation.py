"""Closed-loop re-simulation of an EMPS run with identified parameters.

The benchmark's position loop is digital at the sampling rate (1 kHz):

    vir[k] = sat( kp kv (qg[k] - qm[k]) - kv v_f[k] + pulses[k] ),   |vir| <= 10 V,

where ``v_f`` is a filtered backward difference of the measured position and the drive
force over ``[t_k, t_(k+1))`` is ``gtau * vir[k]`` (zero-order hold: the command computed
from ``qm[k]`` first shows in ``qm[k+1]``, the loop's one-sample delay). The velocity
filter is not documented with the data; a 2nd-order Butterworth low-pass at 300 Hz on the
backward difference reproduces the recorded ``vir`` of ``DATA_EMPS.mat`` from its
recorded ``qm`` and ``qg`` to 0.7 % (relative 2-norm), of ``DATA_EMPS_PULSES.mat`` to 3 %
(see the tests): that is the default. The pulses of the validation run are added
before the saturation (this matches the recorded ``vir``; adding them after does not).

The plant is the rigid model integrated with a semi-implicit Euler scheme on
``substeps`` steps per sample, with a stick-slip treatment of Coulomb friction: the
velocity stops at zero when it would change sign, and stays zero while the driving force
lies inside the static friction band.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

from ..datasets.emps import EMPSRun
from ..robots.emps import EMPSRigid
from .emps import ButterworthCentralDifference, Differentiation

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BenchmarkController:
    """The EMPS position controller (gains from the run file).

    Parameters
    ----------
    kp : float
        Position gain, 1/s.
    kv : float
        Velocity gain, V/(m/s).
    gtau : float
        Drive gain, N/V.
    saturation : float, default 10.0
        Output limit, V.
    velocity_cutoff : float, default 300.0
        Cutoff (Hz) of the 2nd-order Butterworth low-pass on the backward difference.
    delay_samples : int, default 0
        Extra samples between the computation of ``vir[k]`` and its application. With
        ``0``, ``vir[k]`` (computed from ``qm[k]``) is held over ``[t_k, t_(k+1))`` and
        first shows in ``qm[k+1]``: the loop's one-sample delay. An extra delay raises
        the re-simulation errors on both benchmark runs (force error 5.8 % instead of
        4.6 % on the estimation run, 17 % instead of 5.3 % on the validation run).
    """

    kp: float
    kv: float
    gtau: float
    saturation: float = 10.0
    velocity_cutoff: float = 300.0
    delay_samples: int = 0

    def __post_init__(self) -> None:
        for name in ("kp", "kv", "gtau", "saturation", "velocity_cutoff"):
            object.__setattr__(self, name, check.real(name, getattr(self, name), low=0.0,
                                                      low_open=True))
        object.__setattr__(self, "delay_samples",
                           check.integer("delay_samples", self.delay_samples, low=0))

    @classmethod
    def from_run(cls, run: EMPSRun, **kwargs: float) -> BenchmarkController:
        """Controller with the gains stored in ``run`` (other settings as keywords)."""
        return cls(kp=run.kp, kv=run.kv, gtau=run.gtau, **kwargs)  # type: ignore[arg-type]

    def velocity_filter(self, fs: float) -> tuple[Array, Array]:
        """``(b, a)`` of the velocity low-pass at ``fs`` Hz."""
        from scipy import signal

        b, a = signal.butter(2, self.velocity_cutoff, fs=fs)
        return np.asarray(b), np.asarray(a)

    def replay(self, run: EMPSRun) -> Array:
        """Controller output (V) computed from the *recorded* positions of ``run``."""
        from scipy import signal

        b, a = self.velocity_filter(run.fs)
        v0 = np.concatenate([[0.0], np.diff(run.qm)]) * run.fs
        vf = signal.lfilter(b, a, v0)
        pulses = run.pulses if run.pulses is not None else 0.0
        u = self.kp * self.kv * (run.qg - run.qm) - self.kv * vf + pulses
        return np.asarray(np.clip(u, -self.saturation, self.saturation))


@dataclass(frozen=True)
class ClosedLoopSimulation:
    """Simulated run, sampled like the measurement.

    Attributes
    ----------
    t : ndarray
        Time, s.
    q, qd, qdd : ndarray
        Position (m), velocity (m/s) and acceleration (m/s^2) at the sampling instants
        (the acceleration is the one acting just after ``t_k``).
    vir : ndarray
        Controller output, V.
    force : ndarray
        Drive force applied over ``[t_k, t_(k+1))``, N.
    """

    t: Array
    q: Array
    qd: Array
    qdd: Array
    vir: Array
    force: Array


def _friction_law(robot: EMPSRigid, X: Array) -> tuple[float, float, float, float, float]:
    """``(f0, cp, vp, cn, vn)``: friction ``f0 + cp + vp v`` (v > 0), ``f0 + cn + vn v`` (v < 0)."""
    probe = np.array([0.0, 1.0, 2.0, -1.0, -2.0])
    f = robot.friction_regressor(probe)[:, 0, :] @ X
    f0 = float(f[0])
    vp = float(f[2] - f[1])
    cp = float(f[1] - f0 - vp)
    vn = float(f[3] - f[4])
    cn = float(f[3] - f0 + vn)
    return f0, cp, vp, cn, vn


def simulate_closed_loop(run: EMPSRun, X: ArrayLike, *, robot: EMPSRigid | None = None,
                         controller: BenchmarkController | None = None,
                         substeps: int = 10) -> ClosedLoopSimulation:
    """Re-simulate ``run`` in closed loop with the parameters ``X`` of ``robot``.

    The reference ``qg`` and the pulses of ``run`` drive the simulated loop; the initial
    position is ``qm[0]`` at rest.

    Parameters
    ----------
    run : EMPSRun
        Supplies ``t``, ``qg``, ``pulses`` and the initial position.
    X : array_like
        Parameters of ``robot`` (SI units).
    robot : EMPSRigid, optional
        Default: symmetric with offset.
    controller : BenchmarkController, optional
        Default: :meth:`BenchmarkController.from_run`.
    substeps : int, default 10
        Integration steps per sampling period.
    """
    robot = robot or EMPSRigid()
    Xa = robot._params(X)
    ctrl = controller or BenchmarkController.from_run(run)
    substeps = check.integer("substeps", substeps, low=1)
    mass = float(Xa[0])
    if not mass > 0:
        raise ValueError(f"the mass M must be positive to simulate, got {mass!r}")
    f0, cp, vp, cn, vn = _friction_law(robot, Xa)
    fs, n = run.fs, run.n_samples
    h = 1.0 / (fs * substeps)
    b, a = ctrl.velocity_filter(fs)
    b0, b1, b2 = (float(v) for v in b)
    a1, a2 = float(a[1]), float(a[2])
    qg = run.qg.tolist()
    pulses = run.pulses.tolist() if run.pulses is not None else [0.0] * n
    kpkv, kv, sat, gtau = ctrl.kp * ctrl.kv, ctrl.kv, ctrl.saturation, ctrl.gtau
    delay = ctrl.delay_samples
    q_out = np.empty(n)
    v_out = np.empty(n)
    a_out = np.empty(n)
    u_out = np.empty(n)
    f_out = np.empty(n)
    x, v = float(run.qm[0]), 0.0
    prev_y = x
    x1 = x2 = y1 = y2 = 0.0  # velocity filter state (direct form I)
    pending = [0.0] * delay

    def accel(force: float, vel: float) -> float:
        if vel > 0:
            return (force - f0 - cp - vp * vel) / mass
        if vel < 0:
            return (force - f0 - cn - vn * vel) / mass
        drive = force - f0
        if drive > cp:
            return (drive - cp) / mass
        if drive < cn:
            return (drive - cn) / mass
        return 0.0

    for k in range(n):
        y = x
        raw = (y - prev_y) * fs if k else 0.0
        prev_y = y
        vf = b0 * raw + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2
        x2, x1, y2, y1 = x1, raw, y1, vf
        u = kpkv * (qg[k] - y) - kv * vf + pulses[k]
        u = sat if u > sat else (-sat if u < -sat else u)
        pending.append(u)
        applied = pending.pop(0)
        force = gtau * applied
        q_out[k], v_out[k], u_out[k], f_out[k] = x, v, u, force
        a_out[k] = accel(force, v)
        for _ in range(substeps):
            acc = accel(force, v)
            v_new = v + h * acc
            if v != 0.0 and v_new * v < 0.0:
                v_new = 0.0
            x += 0.5 * h * (v + v_new)
            v = v_new
    return ClosedLoopSimulation(t=run.t.copy(), q=q_out, qd=v_out, qdd=a_out, vir=u_out,
                                force=f_out)


@dataclass(frozen=True)
class SimulationErrors:
    """Relative errors (%) of a re-simulation against the measurement.

    ``100 ||sim - meas|| / ||meas||`` over samples ``skip ..`` of the run for position,
    velocity, acceleration (measured ones estimated by ``differentiator``) and force.
    Because the loop tracks the same reference in both, the position error is tiny; the
    tracking error ``qg - q`` is the sharper test: ``tracking`` is
    ``100 ||(qg - q_sim) - (qg - qm)|| / ||qg - qm||``.
    """

    position: float
    velocity: float
    acceleration: float
    force: float
    tracking: float

    def as_dict(self) -> dict[str, float]:
        """``{"position", "velocity", "acceleration", "force", "tracking"}`` (%)."""
        return {"position": self.position, "velocity": self.velocity,
                "acceleration": self.acceleration, "force": self.force,
                "tracking": self.tracking}


def simulation_errors(sim: ClosedLoopSimulation, run: EMPSRun,
                      differentiator: Differentiation | None = None, *,
                      skip: int = 49) -> SimulationErrors:
    """Compare ``sim`` with ``run`` (see :class:`SimulationErrors`)."""
    diff = differentiator or ButterworthCentralDifference()
    _q, qd, qdd = diff.derivatives(run.qm, run.fs, 2)
    ok = np.isfinite(qd) & np.isfinite(qdd)
    ok[:skip] = False

    def rel(a: Array, b: Array) -> float:
        return 100.0 * float(np.linalg.norm(a[ok] - b[ok]) / np.linalg.norm(b[ok]))

    return SimulationErrors(position=rel(sim.q, run.qm), velocity=rel(sim.qd, qd),
                            acceleration=rel(sim.qdd, qdd), force=rel(sim.force, run.force),
                            tracking=rel(run.qg - sim.q, run.qg - run.qm))
