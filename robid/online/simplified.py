"""Chapter 5: the simplified ("ultra-local") model, its real-time estimator, adaptive control.

On a short window the dynamics ``tau = M(q) qdd + N(q, qd)`` are replaced by (5.6)

    tau(v) = M qdd(v) + N0 + N1 (v - t),     v in [t - T, t],

with a constant symmetric ``M`` (``n(n+1)/2`` unknowns) and a per-joint affine ``N``
(``2n`` unknowns): 7 parameters for the 2R. Multiplying by modulating functions ``g``
of order ``>= 2`` and integrating by parts removes the acceleration (5.7)-(5.8):

    int g tau_j = sum_k M_jk int g'' q_k + N0_j int g + N1_j int g (v - t).

The functions are the JMF family (5.9), ``g = ((v-t+T)/T)^l ((v-t)/T)^(l+k)``,
``k = 0, 1``, ``l = 10..30`` (:class:`modfunc.NormalizedJMF`), each equation divided by
``int |g|`` so that every function weighs alike. Only the measured position and torque
enter: no velocity or acceleration.

Here the time origin of ``N1`` is the newest sample, so ``N0`` is the estimate of ``N``
at the current instant, which the controller uses. The least-squares problem is solved
exactly by eliminating ``(N0, N1)`` first (Frisch–Waugh: project on the complement of
the constant columns ``int g``, ``int g (v - t)``, which are fixed), then a
``n(n+1)/2``-unknown problem for ``M``. Every projection is folded into precomputed tap
matrices, so an update costs four small matrix products and one tiny least squares.

The update step is bounded (§5.4.1): ``theta <- theta + clip(theta_LS - theta, -d, d)``
per parameter, which damps wrong estimates from badly exciting windows (robot nearly at
rest); a window whose ``M`` subsystem is numerically rank deficient leaves ``M``
unchanged.

The adaptive controller (5.2) is ``tau = M_hat (qdd_r + Kd ed + Kp e + Ki int e) + N_hat``
with ``e = q_r - q`` (the source writes ``e = q - q_r`` and minus signs; same law).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

from .loop import Array, BackwardDifference

if TYPE_CHECKING:
    from modfunc import Bank


def jmf_family(T: float, l: Sequence[int] = range(10, 31),  # noqa: E741
               k: Sequence[int] = (0, 1)) -> list[object]:
    """The modulating functions (5.9): :class:`modfunc.NormalizedJMF` for every ``(l, k)``."""
    from modfunc import NormalizedJMF

    return [NormalizedJMF(int(li), int(ki), T) for li in l for ki in k]


def _step_bound(name: str, value: float) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == np.inf:
        return float("inf")
    return check.real(name, value, low=0.0, low_open=True)


def _cell_integrals(bank: Bank, fs: float, n_window: int) -> Array:
    """``int_{t_k}^{t_k + Ts} g`` for every function and sample of the window (last: 0)."""
    x, w = np.polynomial.legendre.leggauss(8)
    Ts = 1.0 / fs
    T = (n_window - 1) * Ts
    left = np.arange(n_window - 1) * Ts
    nodes = np.clip(left[:, None] + 0.5 * Ts * (x + 1.0), 0.0, T)    # (cells, 8)
    out = np.zeros((len(bank.functions), n_window))
    for r, g in enumerate(bank.functions):
        out[r, :-1] = 0.5 * Ts * (np.real(g(nodes)) @ w)
    return out


@dataclass(frozen=True)
class SimplifiedEstimate:
    """One estimate of the simplified model: ``M`` (n x n), ``N0``, ``N1`` (n,)."""

    M: Array
    N0: Array
    N1: Array


@dataclass(eq=False)
class SimplifiedModelEstimator:
    """Sliding-window estimator of ``tau = M qdd + N0 + N1 t`` from position and torque.

    Parameters
    ----------
    n_joints : int
        Number of joints ``n``.
    fs : float
        Sampling rate in Hz.
    T : float
        Window length in s (a whole number of periods; 0.1 s in the source).
    l : sequence of int
        Exponents of the JMF family (5.9); ``10..30`` in the source (each ``>= 2``).
    k : sequence of int
        Extra powers at the newest end; ``(0, 1)`` in (5.9).
    max_step_M, max_step_N : float
        Bound of the change of each ``M`` entry (kg m^2) and each ``N0`` / ``N1`` entry
        (N m, N m/s) per update; ``inf`` disables the bound.
    rcond : float
        Windows whose ``M`` subsystem has ``s_min / s_max < rcond`` keep the previous
        ``M`` (insufficient excitation).
    min_excitation : float
        Windows whose ``M`` subsystem has ``s_min < min_excitation`` keep the previous
        ``M`` too (absolute, in the units of the normalized integrals ``int g'' q /
        int |g|``, rad/s^2). ``0`` (default) is the source's estimator; with noisy
        positions use a multiple of :meth:`excitation_floor`.
    rule : {"trapezoidal", "simpson"}
        Quadrature of the window integrals.
    held_torque : bool
        The torque samples are commands held over ``[t_k, t_k + Ts)`` (a digital loop):
        ``int g tau`` is then computed exactly as ``sum_k tau_k int_{t_k}^{t_k+Ts} g``
        (Gauss–Legendre per cell) instead of by ``rule``, which would treat the samples
        as point values and misplace the torque by half a period.

    Notes
    -----
    Call :meth:`step` (bounded) or :meth:`solve` (plain least squares) with the newest
    ``N + 1`` samples of ``q`` and ``tau`` (oldest first). The weight of the newest
    torque sample is exactly zero (``g(t) = 0``), so the torque being computed at the
    current sample is not needed.

    References
    ----------
    Q. Guo, *Online identification and control of robots using algebraic
    differentiators*, PhD thesis, Ecole Centrale de Lille, 2015, §5.3.

    Examples
    --------
    Exact data ``tau = M qdd + N0`` on one window; only ``q`` and ``tau`` are used:

    >>> import numpy as np
    >>> est = SimplifiedModelEstimator(2, fs=1000.0, T=0.1)
    >>> est.n_functions, est.n_window, est.n_parameters
    (42, 101, 7)
    >>> s = (np.arange(101) - 100) / 1000.0
    >>> q = np.column_stack([np.sin(40 * s), np.cos(63 * s)])
    >>> M = np.array([[3.8, 0.18], [0.18, 0.06]])
    >>> tau = (-np.array([40.0, 63.0]) ** 2 * q) @ M.T + [0.7, -0.2]
    >>> e, ok = est.solve(q, tau)
    >>> ok, np.round(e.M, 3).tolist(), np.round(e.N0, 2).tolist()
    (True, [[3.8, 0.18], [0.18, 0.06]], [0.7, -0.2])
    """

    n_joints: int
    fs: float
    T: float = 0.1
    l: Sequence[int] = tuple(range(10, 31))  # noqa: E741
    k: Sequence[int] = (0, 1)
    max_step_M: float = float("inf")
    max_step_N: float = float("inf")
    rcond: float = 1e-6
    min_excitation: float = 0.0
    rule: str = "trapezoidal"
    held_torque: bool = False
    _pairs: list[tuple[int, int]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        from modfunc import Bank

        self.n_joints = check.integer("n_joints", self.n_joints, low=1)
        self.fs = check.real("fs", self.fs, low=0.0, low_open=True)
        self.T = check.real("T", self.T, low=0.0, low_open=True)
        self.max_step_M = _step_bound("max_step_M", self.max_step_M)
        self.max_step_N = _step_bound("max_step_N", self.max_step_N)
        self.rcond = check.real("rcond", self.rcond, low=0.0)
        self.min_excitation = check.real("min_excitation", self.min_excitation, low=0.0)
        check.choice("rule", self.rule, ("trapezoidal", "simpson"))
        ls = [check.integer("l", li, low=2) for li in self.l]
        ks = [check.integer("k", ki, low=0) for ki in self.k]
        if not ls or not ks:
            raise ValueError("l and k must not be empty")
        bank = Bank(jmf_family(self.T, ls, ks))  # type: ignore[arg-type]
        rule: Literal["trapezoidal", "simpson"] = (
            "simpson" if self.rule == "simpson" else "trapezoidal")
        G0 = np.asarray(bank.weights(self.fs, 0, rule))        # (m, N+1), oldest first
        G2 = np.asarray(bank.weights(self.fs, 2, rule))
        scale = 1.0 / np.sum(np.abs(G0), axis=1, keepdims=True)
        G0, G2 = G0 * scale, G2 * scale
        Gt = _cell_integrals(bank, self.fs, G0.shape[1]) * scale if self.held_torque else G0
        n_win = G0.shape[1]
        s = (np.arange(n_win) - (n_win - 1)) / self.fs          # local time, 0 = newest
        C = np.column_stack([G0.sum(axis=1), G0 @ s])           # (m, 2) fixed columns
        Cp = np.linalg.pinv(C)                                   # (2, m)
        P = np.eye(C.shape[0]) - C @ Cp
        self._G0, self._G2, self._Gt = G0, G2, Gt
        self._PGt, self._PG2 = P @ Gt, P @ G2
        self._CGt, self._CG2 = Cp @ Gt, Cp @ G2
        self.n_window = n_win
        self.n_functions = G0.shape[0]
        n = self.n_joints
        self._pairs = [(i, j) for i in range(n) for j in range(i, n)]

    @property
    def n_parameters(self) -> int:
        """``n(n+1)/2 + 2n`` (7 for two joints)."""
        n = self.n_joints
        return n * (n + 1) // 2 + 2 * n

    def excitation_floor(self, q_std: float) -> float:
        """Expected ``||Phi w||``-size of white position noise of std ``q_std`` (rad).

        The root-sum-square of the projected ``g''`` taps times ``q_std``: a window whose
        smallest singular value is of this size is dominated by noise.
        """
        sd = check.real("q_std", q_std, low=0.0)
        return float(sd * np.sqrt(np.sum(self._PG2**2)))

    def system(self, q_window: ArrayLike, tau_window: ArrayLike
               ) -> tuple[Array, Array]:
        """The full linear system (5.8) ``A theta = B`` of one window (for checks).

        ``theta = [upper triangle of M (row-major), N0, N1]``; rows joint by joint.
        """
        qw, tw = self._windows(q_window, tau_window)
        Aq = self._G2 @ qw                     # (m, n): int g'' q_k
        B = self._Gt @ tw                      # (m, n): int g tau_j
        m, n = self.n_functions, self.n_joints
        c0, c1 = self._G0.sum(axis=1), self._G0 @ ((np.arange(self.n_window)
                                                   - (self.n_window - 1)) / self.fs)
        A = np.zeros((m * n, self.n_parameters))
        for p, (i, j) in enumerate(self._pairs):
            A[i * m:(i + 1) * m, p] = Aq[:, j]
            if i != j:
                A[j * m:(j + 1) * m, p] = Aq[:, i]
        off = len(self._pairs)
        for j in range(n):
            A[j * m:(j + 1) * m, off + j] = c0
            A[j * m:(j + 1) * m, off + n + j] = c1
        return A, B.T.reshape(-1)

    def _windows(self, q_window: ArrayLike, tau_window: ArrayLike) -> tuple[Array, Array]:
        qw = np.asarray(q_window, dtype=float)
        tw = np.asarray(tau_window, dtype=float)
        shape = (self.n_window, self.n_joints)
        if qw.shape != shape or tw.shape != shape:
            raise ValueError(f"q_window and tau_window must have shape {shape} (the newest "
                             f"N + 1 samples, oldest first), got {qw.shape} and {tw.shape}")
        return qw, tw

    def solve(self, q_window: ArrayLike, tau_window: ArrayLike
              ) -> tuple[SimplifiedEstimate, bool]:
        """Unbounded least-squares estimate of one window and whether ``M`` was identifiable."""
        qw, tw = self._windows(q_window, tau_window)
        At = self._PG2 @ qw                    # projected int g'' q
        Bt = self._PGt @ tw                    # projected int g tau
        m, n = self.n_functions, self.n_joints
        Phi = np.zeros((m * n, len(self._pairs)))
        for p, (i, j) in enumerate(self._pairs):
            Phi[i * m:(i + 1) * m, p] = At[:, j]
            if i != j:
                Phi[j * m:(j + 1) * m, p] = At[:, i]
        theta, _, _, sv = np.linalg.lstsq(Phi, Bt.T.reshape(-1), rcond=None)
        ok = bool(sv.size and sv[-1] > self.rcond * sv[0] and sv[-1] >= self.min_excitation)
        self.last_singular_values = sv
        M = np.empty((n, n))
        for p, (i, j) in enumerate(self._pairs):
            M[i, j] = M[j, i] = theta[p]
        # (N0, N1) of joint j: pinv(C) (B_j - Aq M_j^T)
        NN = self._CGt @ tw - (self._CG2 @ qw) @ M.T     # (2, n)
        return SimplifiedEstimate(M, NN[0].copy(), NN[1].copy()), ok

    def step(self, previous: SimplifiedEstimate, q_window: ArrayLike, tau_window: ArrayLike
             ) -> SimplifiedEstimate:
        """Bounded update from ``previous`` towards the window's least-squares estimate.

        If ``M`` is not identifiable in the window, ``M`` is kept and ``N`` is the least
        squares fit with that ``M``.
        """
        est, ok = self.solve(q_window, tau_window)
        qw, tw = self._windows(q_window, tau_window)
        if ok:
            M = previous.M + np.clip(est.M - previous.M, -self.max_step_M, self.max_step_M)
        else:
            M = previous.M.copy()
        NN = self._CGt @ tw - (self._CG2 @ qw) @ M.T
        dN = self.max_step_N
        N0 = previous.N0 + np.clip(NN[0] - previous.N0, -dN, dN)
        N1 = previous.N1 + np.clip(NN[1] - previous.N1, -dN / self.T, dN / self.T)
        return SimplifiedEstimate(M, N0, N1)


@dataclass(eq=False)
class AdaptiveController:
    """Adaptive controller (5.2) with the real-time simplified-model estimator.

    ``tau = M_hat v + N_hat``, ``v = qdd_r + Kd (qd_r - qd_b) + Kp (q_r - q) + Ki sum e Ts``
    with ``qd_b`` the one-step backward difference of the measured position (§5.4).
    ``(M_hat, N_hat)`` is re-estimated every ``update_every`` samples once a full window
    of measurements exists; before that the initial guess is used.

    Parameters
    ----------
    estimator : SimplifiedModelEstimator
    kp, kd, ki : array_like
        Per-joint gains (Appendix A.4; see :func:`robid.online.loop.pid_gains`).
    M0 : array_like, shape (n, n)
        Initial inertia guess.
    N0 : array_like, shape (n,), optional
        Initial ``N`` guess (default zero).
    update_every : int
        Samples between estimator updates (1: every sample; 10 at 1 kHz: the source's
        100 Hz adaptation).
    velocity_steps : {1, 2}
        Backward difference used for the velocity feedback.
    """

    estimator: SimplifiedModelEstimator
    kp: ArrayLike
    kd: ArrayLike
    ki: ArrayLike
    M0: ArrayLike
    N0: ArrayLike | None = None
    update_every: int = 1
    velocity_steps: int = 1

    def __post_init__(self) -> None:
        n = self.estimator.n_joints
        self._kp = np.broadcast_to(np.asarray(self.kp, dtype=float), (n,)).copy()
        self._kd = np.broadcast_to(np.asarray(self.kd, dtype=float), (n,)).copy()
        self._ki = np.broadcast_to(np.asarray(self.ki, dtype=float), (n,)).copy()
        M0 = np.asarray(self.M0, dtype=float)
        if M0.shape != (n, n):
            raise ValueError(f"M0 must have shape ({n}, {n}), got {M0.shape}")
        N0 = np.zeros(n) if self.N0 is None else np.asarray(self.N0, dtype=float)
        self.update_every = check.integer("update_every", self.update_every, low=1)
        self.estimate = SimplifiedEstimate(M0.copy(), N0.copy(), np.zeros(n))
        self._vel = BackwardDifference(self.estimator.fs, self.velocity_steps)
        self._eint = np.zeros(n)
        nw = self.estimator.n_window
        self._qbuf = np.zeros((nw, n))
        self._tbuf = np.zeros((nw, n))
        self._count = 0
        self.history_t: list[float] = []
        self.history_M: list[Array] = []
        self.history_N: list[Array] = []

    def control(self, k: int, t: float, q_meas: Array, ref: tuple[Array, Array, Array]
                ) -> Array:
        """Update the estimate (when due) and return the torque of sample ``k``."""
        nw = self.estimator.n_window
        self._qbuf = np.roll(self._qbuf, -1, axis=0)
        self._qbuf[-1] = q_meas
        self._tbuf = np.roll(self._tbuf, -1, axis=0)
        self._tbuf[-1] = 0.0          # weight g(t) = 0: the torque being computed
        self._count += 1
        if self._count >= nw and (self._count - nw) % self.update_every == 0:
            self.estimate = self.estimator.step(self.estimate, self._qbuf, self._tbuf)
        self.history_t.append(t)
        self.history_M.append(self.estimate.M.copy())
        self.history_N.append(self.estimate.N0.copy())
        qd = self._vel(q_meas)
        e = ref[0] - q_meas
        v = ref[2] + self._kd * (ref[1] - qd) + self._kp * e + self._ki * self._eint
        self._eint = self._eint + e / self.estimator.fs
        return np.asarray(self.estimate.M @ v + self.estimate.N0)

    def observe_torque(self, k: int, tau_meas: Array) -> None:
        """Store the measured torque of the sample just computed."""
        self._tbuf[-1] = tau_meas

    def history(self) -> tuple[Array, Array, Array]:
        """``(t, M_hat, N_hat)`` used at every sample: shapes (s,), (s, n, n), (s, n)."""
        return (np.asarray(self.history_t), np.asarray(self.history_M),
                np.asarray(self.history_N))


def true_simplified_terms(robot: object, X: ArrayLike, q: ArrayLike, qd: ArrayLike
                          ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``M(q)`` and ``N(q, qd) = D(q, qd, 0) X`` of a :class:`~robid.robots.RobotModel`."""
    from ..robots.base import RobotModel

    if not isinstance(robot, RobotModel):
        raise TypeError(f"robot must be a RobotModel, got {type(robot).__name__}")
    qa, qda = robot.as_states(q, qd)
    Xa = np.asarray(X, dtype=float)
    return robot.inertia_matrix(Xa, qa), robot.torque(Xa, qa, qda, np.zeros_like(qa))
