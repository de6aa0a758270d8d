"""General serial chain of revolute joints from a modified Denavit–Hartenberg table.

Frames follow Khalil's modified DH convention (the source's DHM, Table 2.4): frame
``j`` is obtained from frame ``j-1`` by ``Rot(x, alpha_j) Trans(x, d_j) Rot(z, theta_j)
Trans(z, r_j)`` with ``theta_j = q_j + theta_offset_j`` for a revolute joint. The
dynamics are linear in the *standard* inertial parameters of every link ``j``, written in
frame ``j`` about its origin ``O_j``:

    [XXj, XYj, XZj, YYj, YZj, ZZj, MXj, MYj, MZj, Mj]   (kg m^2, kg m, kg)

plus, per joint, the rotor inertia ``Iaj`` (optional), viscous ``Fvj`` and Coulomb
``Fsj`` friction. The parameter vector is these standard parameters, not a minimal base
set: the regressor is rank deficient in general (the 2R test shows the grouping to the
base parameters ``ZZ1R = ZZ1 + M2 L^2``, ``LMX2 = L MX2``...), which is what payload
identification (1.35) needs — the 10 columns of the last link.

Implementation choice: numerical recursive Newton–Euler written directly on the
parameter-linear form (Khalil & Dombre, *Modeling, identification and control of
robots*, §9.3/§10): each link's wrench is a ``6 x 10`` matrix times its parameters,
propagated backwards through the joints; everything is vectorized over samples. It needs
no extra dependency (pinocchio's ``pin`` would add a compiled library and its own DH
conversion, and still lacks friction/armature columns) and no symbolic expansion (a
sympy Lagrangian of 4 links x 10 parameters is slow to derive and lambdify and would be
regenerated per DH table). :meth:`torque_newton_euler` (direct RNEA with numeric
parameters) makes the direct dynamics fast enough for 1 kHz simulation. Tests compare the
chain with the closed-form 2R, with ``K = qd' M qd / 2`` from the independent energy
functions, and with the energy theorem along simulated motion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from jacobidiff import _validation as check

from .base import Array, RobotModel

LINK_PARAMETERS: tuple[str, ...] = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")
LINK_UNITS: tuple[str, ...] = ("kg m^2",) * 6 + ("kg m",) * 3 + ("kg",)


@dataclass(frozen=True)
class DHRow:
    """One row of a modified DH table (revolute joint): ``alpha`` (rad), ``d`` (m),
    ``theta_offset`` (rad), ``r`` (m)."""

    alpha: float = 0.0
    d: float = 0.0
    theta_offset: float = 0.0
    r: float = 0.0

    def __post_init__(self) -> None:
        for name in ("alpha", "d", "theta_offset", "r"):
            object.__setattr__(self, name, check.real(name, getattr(self, name)))


def _cross(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _add(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _skew(v: Array) -> Array:
    """``S(v)`` with ``S(v) w = v x w``; ``v`` of shape (s, 3) -> (s, 3, 3)."""
    z = np.zeros(v.shape[0])
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1),
                     np.stack([v[:, 2], z, -v[:, 0]], -1),
                     np.stack([-v[:, 1], v[:, 0], z], -1)], axis=1)


def _inertia_map(w: Array) -> Array:
    """``L(w)`` (s, 3, 6) with ``I w = L(w) [XX, XY, XZ, YY, YZ, ZZ]``."""
    z = np.zeros(w.shape[0])
    x, y, c = w[:, 0], w[:, 1], w[:, 2]
    return np.stack([np.stack([x, y, c, z, z, z], -1),
                     np.stack([z, x, z, y, c, z], -1),
                     np.stack([z, z, x, z, y, c], -1)], axis=1)


class SerialChain(RobotModel):
    """Serial chain of revolute joints (modified DH), linear in standard parameters.

    Parameters
    ----------
    table : sequence of DHRow
        One row per joint, base to tip.
    gravity : array_like, shape (3,)
        Gravity acceleration in the base frame (m/s^2); default ``(0, 0, -9.81)``.
    armature : bool
        Include the rotor inertias ``Iaj`` (``tau_j += Ia_j qdd_j``).
    friction : bool
        Include ``Fvj qd_j + Fsj sign(qd_j)``.
    X_reference : array_like, optional
        Parameter vector returned by :attr:`reference_parameters` (default: zeros).

    Notes
    -----
    Parameter order: link 1's ten inertial parameters, link 2's, ..., then per joint
    ``Ia`` (if ``armature``), then ``Fv1, Fs1, Fv2, Fs2, ...`` (if ``friction``). Names are
    suffixed with the joint number, e.g. ``"ZZ2"``, ``"Fv1"``.

    References
    ----------
    W. Khalil and E. Dombre, *Modeling, identification and control of robots*, Hermes
    Penton, 2002 (modified DH frames, Newton–Euler linear in the standard parameters).

    Examples
    --------
    The planar 2R (vertical joint axes) gives the closed-form model's torques:

    >>> import numpy as np
    >>> chain = SerialChain([DHRow(), DHRow(d=0.5)])
    >>> chain.n_parameters, chain.parameter_names[10:13]
    (24, ('XX2', 'XY2', 'XZ2'))
    >>> X = np.zeros(24); X[5], X[15], X[16], X[19] = 1.0, 0.2, 0.3, 2.0
    >>> from robid.robots import TwoR
    >>> Xb = [1.0 + 2.0 * 0.5**2, 0.2, 0.5 * 0.3, 0.0, 0, 0, 0, 0]
    >>> q, qd, qdd = [[0.3, -1.0]], [[0.5, 2.0]], [[1.0, -3.0]]
    >>> bool(np.allclose(chain.torque(X, q, qd, qdd), TwoR().torque(Xb, q, qd, qdd)))
    True
    """

    def __init__(self, table: Sequence[DHRow], *, gravity: ArrayLike = (0.0, 0.0, -9.81),
                 armature: bool = False, friction: bool = True,
                 X_reference: ArrayLike | None = None) -> None:
        rows = list(table)
        if not rows or not all(isinstance(r, DHRow) for r in rows):
            raise TypeError("table must be a non-empty sequence of DHRow")
        self.table = tuple(rows)
        self.n_joints = len(rows)
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be 3 finite numbers, got {gravity!r}")
        self.gravity = g
        self.armature = bool(armature)
        self.friction = bool(friction)
        names: list[str] = []
        units: list[str] = []
        for j in range(1, self.n_joints + 1):
            names += [f"{p}{j}" for p in LINK_PARAMETERS]
            units += list(LINK_UNITS)
        if self.armature:
            names += [f"Ia{j}" for j in range(1, self.n_joints + 1)]
            units += ["kg m^2"] * self.n_joints
        if self.friction:
            for j in range(1, self.n_joints + 1):
                names += [f"Fv{j}", f"Fs{j}"]
                units += ["N m s/rad", "N m"]
        self.parameter_names = tuple(names)
        self.parameter_units = tuple(units)
        self._trig = [(math.cos(r.alpha), math.sin(r.alpha)) for r in rows]
        self._P = [(r.d, -r.r * math.sin(r.alpha), r.r * math.cos(r.alpha)) for r in rows]
        self._Xref = (np.zeros(len(names)) if X_reference is None
                      else self._params(X_reference).copy())

    @property
    def reference_parameters(self) -> Array:
        """The vector given as ``X_reference`` (zeros by default)."""
        return self._Xref.copy()

    def link_columns(self, j: int) -> slice:
        """Columns of link ``j``'s ten inertial parameters (``j`` from 1)."""
        jj = check.integer("j", j, low=1, high=self.n_joints)
        return slice(10 * (jj - 1), 10 * jj)

    # ---- kinematics ------------------------------------------------------------------
    def _transforms(self, q: Array) -> tuple[list[Array], list[Array]]:
        """``R_j = ^{j-1}R_j`` (s, 3, 3) and ``P_j = ^{j-1}P_j`` (3,) for every joint."""
        Rs, Ps = [], []
        for j, row in enumerate(self.table):
            th = q[:, j] + row.theta_offset
            ct, st = np.cos(th), np.sin(th)
            ca, sa = np.cos(row.alpha), np.sin(row.alpha)
            R = np.empty((q.shape[0], 3, 3))
            R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = ct, -st, 0.0
            R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = ca * st, ca * ct, -sa
            R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = sa * st, sa * ct, ca
            Rs.append(R)
            Ps.append(np.array([row.d, -row.r * sa, row.r * ca]))
        return Rs, Ps

    def _forward(self, q: Array, qd: Array, qdd: Array | None, gravity: bool
                 ) -> tuple[list[Array], ...]:
        """Angular velocity/acceleration and origin velocity/acceleration in each frame."""
        s = q.shape[0]
        Rs, Ps = self._transforms(q)
        w = np.zeros((s, 3))
        wd = np.zeros((s, 3))
        v = np.zeros((s, 3))
        vd = np.tile(-self.gravity if gravity else np.zeros(3), (s, 1))
        W, WD, V, VD = [], [], [], []
        z = np.array([0.0, 0.0, 1.0])
        for j in range(self.n_joints):
            RT = np.swapaxes(Rs[j], 1, 2)
            P = Ps[j]
            vd = np.einsum("sij,sj->si", RT, vd + np.cross(wd, P) + np.cross(w, np.cross(w, P)))
            v = np.einsum("sij,sj->si", RT, v + np.cross(w, P))
            w_prev = np.einsum("sij,sj->si", RT, w)
            wd_prev = np.einsum("sij,sj->si", RT, wd)
            w = w_prev + qd[:, j:j + 1] * z
            a = np.zeros((s, 1)) if qdd is None else qdd[:, j:j + 1]
            wd = wd_prev + a * z + np.cross(w_prev, qd[:, j:j + 1] * z)
            W.append(w)
            WD.append(wd)
            V.append(v)
            VD.append(vd)
        return W, WD, V, VD, Rs, [np.broadcast_to(P, (s, 3)) for P in Ps]

    # ---- RobotModel ------------------------------------------------------------------
    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """IDIM regressor (Newton–Euler on the parameter-linear form), ``(s, n, c)``."""
        qa, qda, qdda = self.as_states(q, qd, qdd)
        s, n = qa.shape
        W, WD, _, VD, Rs, Ps = self._forward(qa, qda, qdda, gravity=True)
        D = self.friction_regressor(qda)
        for j in range(n):
            Sw, Swd = _skew(W[j]), _skew(WD[j])
            F = np.zeros((s, 3, 10))
            N = np.zeros((s, 3, 10))
            N[:, :, :6] = _inertia_map(WD[j]) + Sw @ _inertia_map(W[j])
            F[:, :, 6:9] = Swd + Sw @ Sw
            N[:, :, 6:9] = -_skew(VD[j])
            F[:, :, 9] = VD[j]
            cols = self.link_columns(j + 1)
            for i in range(j, -1, -1):
                D[:, i, cols] += N[:, 2, :]
                if i == 0:
                    break
                R, P = Rs[i], Ps[i]
                F = R @ F
                N = R @ N + np.cross(P[:, :, None], F, axis=1)
        if self.armature:
            off = 10 * n
            for j in range(n):
                D[:, j, off + j] = qdda[:, j]
        return D

    def energy_functions(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Kinetic + potential energy functions, ``(s, c)`` (friction columns zero)."""
        qa, qda = self.as_states(q, qd)
        s, n = qa.shape
        W, _, V, _, Rs, Ps = self._forward(qa, qda, None, gravity=False)
        h = np.zeros((s, self.n_parameters))
        R0 = np.tile(np.eye(3), (s, 1, 1))
        p0 = np.zeros((s, 3))
        for j in range(n):
            p0 = p0 + np.einsum("sij,sj->si", R0, Ps[j])
            R0 = R0 @ Rs[j]
            w, v = W[j], V[j]
            g_j = np.einsum("sji,j->si", R0, self.gravity)       # R0^T g
            c = self.link_columns(j + 1)
            h[:, c.start + 0] = 0.5 * w[:, 0] ** 2
            h[:, c.start + 1] = w[:, 0] * w[:, 1]
            h[:, c.start + 2] = w[:, 0] * w[:, 2]
            h[:, c.start + 3] = 0.5 * w[:, 1] ** 2
            h[:, c.start + 4] = w[:, 1] * w[:, 2]
            h[:, c.start + 5] = 0.5 * w[:, 2] ** 2
            h[:, c.start + 6:c.start + 9] = np.cross(v, w) - g_j
            h[:, c.start + 9] = 0.5 * np.sum(v * v, axis=1) - p0 @ self.gravity
        if self.armature:
            h[:, 10 * n:11 * n] = 0.5 * qda**2
        return h

    def friction_regressor(self, qd: ArrayLike) -> Array:
        """Columns of ``Fv_j qd_j + Fs_j sign(qd_j)``, ``(s, n, c)``."""
        (qda,) = self.as_states(qd)
        s, n = qda.shape
        F = np.zeros((s, n, self.n_parameters))
        if self.friction:
            off = 10 * n + (n if self.armature else 0)
            for j in range(n):
                F[:, j, off + 2 * j] = qda[:, j]
                F[:, j, off + 2 * j + 1] = np.sign(qda[:, j])
        return F

    # ---- fast numeric dynamics -------------------------------------------------------
    def torque_newton_euler(self, X: ArrayLike, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                            *, gravity: bool = True) -> Array:
        """Inverse dynamics by recursive Newton–Euler with numeric parameters, ``(s, n)``.

        Equals ``regressor(q, qd, qdd) @ X`` (``gravity=False`` drops the gravity
        torques) but costs one pass instead of ``c`` columns.
        """
        Xa = self._params(X)
        qa, qda, qdda = self.as_states(q, qd, qdd)
        s, n = qa.shape
        if s == 1:
            t1 = np.array(self._ne_point(Xa.tolist(), qa[0].tolist(), qda[0].tolist(),
                                         qdda[0].tolist(), gravity))[None, :]
            if self.armature:
                t1 = t1 + qdda * Xa[10 * n:11 * n]
            return np.asarray(t1 + self.friction_regressor(qda) @ Xa)
        W, WD, _, VD, Rs, Ps = self._forward(qa, qda, qdda, gravity=gravity)
        f = np.zeros((s, 3))
        m = np.zeros((s, 3))
        tau = np.empty((s, n))
        for j in range(n - 1, -1, -1):
            p = Xa[10 * j:10 * j + 10]
            Ij = np.array([[p[0], p[1], p[2]], [p[1], p[3], p[4]], [p[2], p[4], p[5]]])
            MS, M = p[6:9], p[9]
            w, wd, vd = W[j], WD[j], VD[j]
            Fj = M * vd + np.cross(wd, MS) + np.cross(w, np.cross(w, MS))
            Nj = wd @ Ij.T + np.cross(w, w @ Ij.T) + np.cross(MS, vd)
            if j < n - 1:
                R, P = Rs[j + 1], Ps[j + 1]
                fr = np.einsum("sij,sj->si", R, f)
                m = Nj + np.einsum("sij,sj->si", R, m) + np.cross(P, fr)
                f = Fj + fr
            else:
                f, m = Fj, Nj
            tau[:, j] = m[:, 2]
        if self.armature:
            tau = tau + qdda * Xa[10 * n:11 * n]
        return np.asarray(tau + self.friction_regressor(qda) @ Xa)

    def _ne_point(self, p: Sequence[float], q: Sequence[float], qd: Sequence[float],
                  qdd: Sequence[float], gravity: bool) -> list[float]:
        """Newton–Euler for one sample on plain floats (no friction/armature terms).

        The batched numpy path costs ~1 ms per call for one sample (array overhead);
        this scalar path is what makes closed-loop simulation at 1 kHz practical.
        """
        n = self.n_joints
        w = (0.0, 0.0, 0.0)
        wd = (0.0, 0.0, 0.0)
        g = self.gravity
        vd = (-g[0], -g[1], -g[2]) if gravity else (0.0, 0.0, 0.0)
        rot = []
        links = []
        for j, row in enumerate(self.table):
            th = q[j] + row.theta_offset
            ct, st = math.cos(th), math.sin(th)
            ca, sa = self._trig[j]
            P = self._P[j]
            # acceleration of O_j in frame j-1, then rotate into frame j
            a = _add(_add(vd, _cross(wd, P)), _cross(w, _cross(w, P)))
            vd = (ct * a[0] + ca * st * a[1] + sa * st * a[2],
                  -st * a[0] + ca * ct * a[1] + sa * ct * a[2], -sa * a[1] + ca * a[2])
            wr = (ct * w[0] + ca * st * w[1] + sa * st * w[2],
                  -st * w[0] + ca * ct * w[1] + sa * ct * w[2], -sa * w[1] + ca * w[2])
            wdr = (ct * wd[0] + ca * st * wd[1] + sa * st * wd[2],
                   -st * wd[0] + ca * ct * wd[1] + sa * ct * wd[2], -sa * wd[1] + ca * wd[2])
            w = (wr[0], wr[1], wr[2] + qd[j])
            wd = (wdr[0] + wr[1] * qd[j], wdr[1] - wr[0] * qd[j], wdr[2] + qdd[j])
            rot.append((ct, st, ca, sa))
            links.append((w, wd, vd))
        f = (0.0, 0.0, 0.0)
        m = (0.0, 0.0, 0.0)
        tau = [0.0] * n
        for j in range(n - 1, -1, -1):
            k = 10 * j
            XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M = p[k:k + 10]
            w, wd, vd = links[j]
            MS = (MX, MY, MZ)
            Iw = (XX * w[0] + XY * w[1] + XZ * w[2], XY * w[0] + YY * w[1] + YZ * w[2],
                  XZ * w[0] + YZ * w[1] + ZZ * w[2])
            Iwd = (XX * wd[0] + XY * wd[1] + XZ * wd[2], XY * wd[0] + YY * wd[1] + YZ * wd[2],
                   XZ * wd[0] + YZ * wd[1] + ZZ * wd[2])
            F = _add(_add((M * vd[0], M * vd[1], M * vd[2]), _cross(wd, MS)),
                     _cross(w, _cross(w, MS)))
            N = _add(_add(Iwd, _cross(w, Iw)), _cross(MS, vd))
            if j < n - 1:
                ct, st, ca, sa = rot[j + 1]
                fr = (ct * f[0] - st * f[1], ca * st * f[0] + ca * ct * f[1] - sa * f[2],
                      sa * st * f[0] + sa * ct * f[1] + ca * f[2])
                mr = (ct * m[0] - st * m[1], ca * st * m[0] + ca * ct * m[1] - sa * m[2],
                      sa * st * m[0] + sa * ct * m[1] + ca * m[2])
                m = _add(_add(N, mr), _cross(self._P[j + 1], fr))
                f = _add(F, fr)
            else:
                f, m = F, N
            tau[j] = m[2]
        return tau

    def _point_dynamics(self, Xa: Array, q: Array, qd: Array) -> tuple[Array, Array]:
        """``(M(q), N(q, qd))`` of one sample through :meth:`_ne_point` (with friction)."""
        n = self.n_joints
        p = Xa.tolist()
        qs, qds = q.tolist(), qd.tolist()
        zero = [0.0] * n
        bias = np.array(self._ne_point(p, qs, qds, zero, True))
        M = np.empty((n, n))
        for k in range(n):
            e = [0.0] * n
            e[k] = 1.0
            M[:, k] = self._ne_point(p, qs, zero, e, False)
        if self.armature:
            M[np.diag_indices(n)] += Xa[10 * n:11 * n]
        if self.friction:
            off = 10 * n + (n if self.armature else 0)
            bias = bias + Xa[off::2][:n] * qd + Xa[off + 1::2][:n] * np.sign(qd)
        return M, bias

    def inertia_matrix(self, X: ArrayLike, q: ArrayLike) -> Array:
        """``M(q)`` from ``n`` Newton–Euler passes without gravity/velocity, ``(s, n, n)``."""
        (qa,) = self.as_states(q)
        s, n = qa.shape
        qq = np.repeat(qa, n, axis=0)
        E = np.tile(np.eye(n), (s, 1))
        cols = self.torque_newton_euler(X, qq, np.zeros_like(qq), E, gravity=False)
        return np.asarray(np.swapaxes(cols.reshape(s, n, n), 1, 2))

    def acceleration(self, X: ArrayLike, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array:
        """Direct dynamics ``M^-1 (tau - N(q, qd))`` with Newton–Euler passes."""
        qa, qda, taua = self.as_states(q, qd, tau)
        if qa.shape[0] == 1:
            M1, b1 = self._point_dynamics(self._params(X), qa[0], qda[0])
            return np.linalg.solve(M1, taua[0] - b1)[None, :]
        bias = self.torque_newton_euler(X, qa, qda, np.zeros_like(qa))
        M = self.inertia_matrix(X, qa)
        return np.asarray(np.linalg.solve(M, (taua - bias)[..., None])[..., 0])


def four_r(L2: float = 0.5, L3: float = 0.4) -> SerialChain:
    """The 4R of Table 2.4 (``alpha_2 = -pi/2``, ``d_3 = L2``, ``d_4 = L3``).

    The source gives neither the lengths nor the robot's parameters; ``L2``, ``L3`` and
    the reference parameters (masses 6 / 4 / 3 / 1.5 kg, first moments and inertias of
    slender links, friction ``Fv = 0.3``, ``Fs = 0.4``) are ours. Gravity along
    ``-z_0`` (joint 1 vertical).
    """
    table = [DHRow(0.0, 0.0), DHRow(-np.pi / 2, 0.0), DHRow(0.0, L2), DHRow(0.0, L3)]
    links = [
        [0.10, 0.0, 0.0, 0.10, 0.0, 0.30, 0.0, 0.0, 0.0, 6.0],
        [0.05, 0.0, 0.01, 0.40, 0.0, 0.40, 1.0, 0.05, 0.02, 4.0],
        [0.03, 0.0, 0.0, 0.20, 0.0, 0.20, 0.60, 0.02, 0.0, 3.0],
        [0.01, 0.0, 0.0, 0.05, 0.0, 0.05, 0.15, 0.01, 0.0, 1.5],
    ]
    X = np.concatenate([np.ravel(links), np.tile([0.3, 0.4], 4)])
    return SerialChain(table, X_reference=X)

