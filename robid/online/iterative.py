"""§3.4: IDIM with iterative learning and computed-torque PID control (IDIM-ILIC).

The controller is the computed torque (3.18) with the *current* estimate ``X_hat``:

    tau = D(q_m, qd_b, w) X_hat,   w = qdd_r + Kd (qd_r - qd_b) + Kp e + Ki int e,

``e = q_r - q_m``, ``qd_b`` the two-step backward difference of the measured position
(§3.4.2). Every ``period`` seconds the IDIM is re-solved by ordinary least squares on the
last ``window`` seconds of measurements, with causal Jacobi differentiators for ``q``,
``qd``, ``qdd`` and the torque, and the estimates shifted onto one time line by their
known delays (:func:`robid.models.processing.estimate_states`). A solve at ``t`` uses
the measurements of ``[t - window, t]``; the filters need their own window of history,
so its rows are the estimated instants ``[t - window + T_max - d, t - d]`` (``T_max`` the
longest filter window, ``d`` the largest delay). The first solve is at ``first``
(default: ``window``, the first instant with a whole window of measurements; the source
drives the robot "for the previous 4.5 seconds" with the initial estimate), then every
``period``: 4.5, 7.5, 10.5, 13.5 s ... with the source's 4.5 s / 3 s. An abrupt change
at 9 s is then seen alone by the window ``[9, 13.5]``: one estimation window after it.

:func:`causal_jacobi_filters` builds the source's set: ``kappa = 0.94``, ``mu = 0``,
windows 0.1 / 0.5 / 0.9 s for orders 0 / 1 / 2, ``q = 1`` at the optimal ``xi``: the
delays 0.0348 / 0.182 / 0.339 s that the source quotes for "q = 2" (SPEC §2 errata).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from jacobidiff import _validation as check

from ..models.processing import FilterSet, HeldInput, estimate_states
from ..models.system import LinearSystem
from ..robots.base import RobotModel
from .loop import Array, BackwardDifference, MeasuredRun


def causal_jacobi_filters(fs: float, kappa: float = 0.94, mu: float = 0.0, q: int = 1,
                          windows: tuple[float, float, float] = (0.1, 0.5, 0.9),
                          rule: str = "exact") -> FilterSet:
    """Causal Jacobi differentiators for orders 0 / 1 / 2 (§3.4.2), torque = position filter.

    ``rule="exact"``: taps satisfying the discrete moment conditions (no low-frequency
    bias; SPEC §4). Delays ``T xi`` with ``xi`` optimal for ``q``.
    """
    from jacobidiff import CausalJacobi

    f = [CausalJacobi(n, kappa, mu, q, T=T).fir(fs, rule)  # type: ignore[arg-type]
         for n, T in zip((0, 1, 2), windows, strict=True)]
    return FilterSet(f[0], f[1], f[2])


@dataclass(frozen=True)
class IdentificationRecord:
    """One re-identification: when, on which estimated instants, and the result."""

    t: float
    t_first: float
    t_last: float
    estimate: Array
    n_equations: int
    cond: float
    accepted: bool


@dataclass(eq=False)
class IterativeIDIMController:
    """Computed-torque PID whose model is re-identified periodically (IDIM-ILIC).

    Parameters
    ----------
    robot : RobotModel
        Model structure used by the controller and the identification.
    X0 : array_like
        Initial estimate (the source: ``ZZ1R = 1``, ``ZZ2 = 0.5``, others 0).
    kp, kd, ki : array_like
        Per-joint gains (Appendix A.4).
    filters : FilterSet
        Causal differentiators (see :func:`causal_jacobi_filters`).
    period : float
        Seconds between identifications (3 s).
    window : float
        Identification window in s (4.5 s).
    velocity_steps : {1, 2}
        Backward difference of the velocity feedback (2 in §3.4).
    lsq : {"ols", "wls"}
        Least-squares method.
    exclude_updates : bool
        Drop the rows whose estimates see a previous parameter update (ours): the torque,
        hence the acceleration, jumps when ``X_hat`` changes, and every filter window
        covering that instant is wrong (for the 0.9 s acceleration window by up to
        several rad/s^2). The estimated instants ``[t_u - max d, t_u + max(T - d)]``
        around each update ``t_u`` are removed (``d``, ``T``: delay and window of each
        filter). ``False`` is the source's procedure.
    min_speed : float
        Drop the equation of joint ``j`` at the samples where its estimated speed is
        below this (rad/s; ours, a usual IDIM data selection): near a stop the Coulomb
        friction switches sign from sample to sample (stick-slip chattering of the
        simulated robot) and ``Fs_j sign(qd_j)`` with the estimated velocity is wrong.
        ``0`` keeps every sample (the source's procedure).
    reversal_guard : float
        Also drop the equation of joint ``j`` within this many seconds of every sign
        change of its estimated velocity and of every sample dropped by ``min_speed``
        (ours). The Coulomb torque ``Fs_j sign(qd_j)`` jumps by ``2 Fs_j`` there; the
        filtered torque spreads the jump over the torque filter's window while the
        regressor switches at one instant, so every row within a filter window of the
        reversal is inconsistent. A guard of the longest filter window removes them all.
        ``0`` keeps them (the source's procedure).
    first : float, optional
        Instant of the first identification in s (default ``window``).
    held_torque : bool
        The recorded torque is the command held over each period (a digital loop), so its
        estimates refer to half a period later than the torque filter's delay
        (:class:`robid.models.processing.HeldInput`). ``True`` (default) corrects the time
        line; ``False`` treats the samples as instantaneous values (the source says
        nothing). On the 2R at 1 kHz the half-sample misalignment alone puts the worst
        parameter more than 10 % off (under 1 % corrected;
        ``test_held_torque_alignment_removes_the_half_sample_bias``).
    reject_non_physical : bool
        Keep the previous estimate when the new one gives an inertia matrix that is not
        positive definite on a grid of configurations (a safeguard of ours: such a model
        makes the computed torque unstable; the source does not mention one).
    reset_integral : bool
        Zero the integral of the tracking error at each accepted update (ours; default
        off). The integral term was compensating the error of the *previous* model; with
        a good new model it only adds a transient.
    """

    robot: RobotModel
    X0: ArrayLike
    kp: ArrayLike
    kd: ArrayLike
    ki: ArrayLike
    filters: FilterSet
    period: float = 3.0
    window: float = 4.5
    velocity_steps: int = 2
    lsq: str = "ols"
    exclude_updates: bool = True
    min_speed: float = 0.0
    reject_non_physical: bool = True
    reversal_guard: float = 0.0
    first: float | None = None
    held_torque: bool = True
    reset_integral: bool = False

    def __post_init__(self) -> None:
        n = self.robot.n_joints
        self.fs = float(self.filters.fs)
        self.period = check.real("period", self.period, low=0.0, low_open=True)
        self.min_speed = check.real("min_speed", self.min_speed, low=0.0)
        self.window = check.real("window", self.window, low=0.0, low_open=True)
        self.reversal_guard = check.real("reversal_guard", self.reversal_guard, low=0.0)
        self.first = check.real("first", self.window if self.first is None else self.first,
                                low=0.0)
        check.choice("lsq", self.lsq, ("ols", "wls"))
        self.X_hat = self.robot._params(self.X0).copy()
        self._kp = np.broadcast_to(np.asarray(self.kp, dtype=float), (n,)).copy()
        self._kd = np.broadcast_to(np.asarray(self.kd, dtype=float), (n,)).copy()
        self._ki = np.broadcast_to(np.asarray(self.ki, dtype=float), (n,)).copy()
        self._id_filters = (replace(self.filters, torque=HeldInput(self.filters.torque_filter))
                            if self.held_torque else self.filters)
        self._vel = BackwardDifference(self.fs, self.velocity_steps)
        self._eint = np.zeros(n)
        taps = [getattr(f, "ntaps", 1) for f in (self.filters.position, self.filters.velocity,
                                                  self.filters.acceleration)]
        self._history_len = round(self.window * self.fs)
        if self._history_len < max(taps) + 3:
            raise ValueError(f"window must exceed the longest filter window "
                             f"({(max(taps) - 1) / self.fs:g} s) by a few samples, got "
                             f"{self.window:g} s")
        self._first = round(self.first * self.fs)
        self._every = round(self.period * self.fs)
        self._q: list[Array] = []
        self._tau: list[Array] = []
        self.records: list[IdentificationRecord] = []
        self.history_t: list[float] = []
        self.history_X: list[Array] = []

    def control(self, k: int, t: float, q_meas: Array, ref: tuple[Array, Array, Array]
                ) -> Array:
        """Re-identify when due, then the computed torque of sample ``k``."""
        if (k >= self._first and (k - self._first) % self._every == 0
                and len(self._q) >= self._history_len):
            self._identify(t)
        self.history_t.append(t)
        self.history_X.append(self.X_hat.copy())
        qd = self._vel(q_meas)
        e = ref[0] - q_meas
        w = ref[2] + self._kd * (ref[1] - qd) + self._kp * e + self._ki * self._eint
        self._eint = self._eint + e / self.fs
        self._q.append(np.array(q_meas, dtype=float))
        return np.asarray(self.robot.regressor(q_meas[None, :], qd[None, :], w[None, :])[0]
                          @ self.X_hat)

    def observe_torque(self, k: int, tau_meas: Array) -> None:
        """Store the measured torque of sample ``k``."""
        self._tau.append(np.array(tau_meas, dtype=float))

    def _identify(self, t: float) -> None:
        from ..models.idim import idim_system_from_states

        m = self._history_len
        q = np.asarray(self._q[-m:])
        tau = np.asarray(self._tau[-m:])
        tt = t - (np.arange(m)[::-1] + 1) / self.fs       # samples k-m .. k-1
        data = MeasuredRun(tt, q, tau)
        st = estimate_states(data, self._id_filters, acceleration=True)
        sys_ = idim_system_from_states(st, self.robot, decimation=1)
        keep_j = friction_rows(st.qd, self.fs, min_speed=self.min_speed,
                               guard=self.reversal_guard)          # (samples, joints)
        keep_s = np.ones(st.t.size, dtype=bool)
        if self.exclude_updates:
            before, after = self._transient_span()
            for r in self.records:
                if r.accepted:
                    keep_s &= ~((st.t >= r.t - before) & (st.t <= r.t + after))
        keep = (keep_j & keep_s[:, None]).T.reshape(-1)         # rows joint by joint
        if keep.size != sys_.Y.size:  # pragma: no cover - idim_system keeps every sample
            raise RuntimeError("row layout of idim_system changed")
        if not np.all(keep):
            sys_ = LinearSystem(W=sys_.W[keep], Y=sys_.Y[keep], names=sys_.names,
                                units=sys_.units, row_groups=sys_.row_groups[keep],
                                t=sys_.t[keep], model=sys_.model)
        res = sys_.solve(self.lsq)
        X_new = np.asarray(res.estimates, dtype=float).copy()
        accepted = not self.reject_non_physical or _positive_definite(self.robot, X_new)
        if accepted:
            self.X_hat = X_new
            if self.reset_integral:
                self._eint = np.zeros_like(self._eint)
        self.records.append(IdentificationRecord(t, float(sys_.t.min()), float(sys_.t.max()),
                                                 X_new, res.n_equations, float(res.cond),
                                                 accepted))

    def _transient_span(self) -> tuple[float, float]:
        fl = [f for f in (self.filters.position, self.filters.velocity,
                          self.filters.acceleration, self.filters.torque_filter)
              if f is not None]
        windows = [(getattr(f, "ntaps", 1) - 1) / self.fs for f in fl]
        delays = [float(f.delay) for f in fl]
        return max(delays), max(T - d for T, d in zip(windows, delays, strict=True))

    def history(self) -> tuple[Array, Array]:
        """``(t, X_hat)`` used at every sample."""
        return np.asarray(self.history_t), np.asarray(self.history_X)


def friction_rows(qd: ArrayLike, fs: float, *, min_speed: float = 0.0, guard: float = 0.0
                  ) -> Array:
    """Which samples of each joint to keep, away from slow motion and velocity reversals.

    Parameters
    ----------
    qd : array_like, shape (samples, joints)
        Estimated joint velocities (rad/s).
    fs : float
        Sampling rate (Hz).
    min_speed : float
        Samples with ``|qd| < min_speed`` are dropped.
    guard : float
        Seconds dropped on both sides of every sign change of ``qd`` and of every sample
        dropped by ``min_speed``.

    Returns
    -------
    ndarray of bool, shape (samples, joints)

    Examples
    --------
    >>> qd = np.array([[1.0], [0.5], [-0.5], [-1.0], [-1.0], [-1.0]])
    >>> friction_rows(qd, 1000.0, guard=0.001)[:, 0].tolist()
    [True, False, False, False, True, True]
    """
    v = check.signal("qd", qd, axis=0)
    if v.ndim == 1:
        v = v[:, None]
    fs = check.real("fs", fs, low=0.0, low_open=True)
    check.real("min_speed", min_speed, low=0.0)
    check.real("guard", guard, low=0.0)
    bad = np.abs(v) < min_speed
    if guard > 0:
        flip = np.zeros_like(bad)
        flip[1:] = np.signbit(v[1:]) != np.signbit(v[:-1])
        bad = bad | flip
        g = round(guard * fs)
        if g > 0 and np.any(bad):
            # dilate by g samples on both sides with a cumulative count
            c = np.concatenate([np.zeros((1, bad.shape[1])), np.cumsum(bad, axis=0)])
            n = bad.shape[0]
            hi = np.minimum(np.arange(n) + g + 1, n)
            lo = np.maximum(np.arange(n) - g, 0)
            bad = (c[hi] - c[lo]) > 0
    return np.asarray(~bad)


def _positive_definite(robot: RobotModel, X: Array) -> bool:
    """Whether ``M(q)`` is positive definite on a grid of configurations."""
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (32, robot.n_joints))
    M = robot.inertia_matrix(X, q)
    return bool(np.all(np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2))) > 0))
