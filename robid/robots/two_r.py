"""The 2R planar SCARA robot (no gravity) with the base parameters (1.12) of the source."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .base import Array, RobotModel

#: Parameter vector actually used by the source's Tables 2.2, 4.2, 4.3 (SPEC errata b).
REFERENCE_X = np.array([3.5, 0.06, 0.12, 0.005, 0.05, 0.5, 0.01, 0.1])
#: The vector printed in §4.1's text (not the one behind the tables; SPEC errata b).
TEXT_X_SECTION_4_1 = np.array([3.5, 0.06, 0.15, 0.1, 0.3, 0.4, 0.2, 0.12])


class TwoR(RobotModel):
    """Two-joint planar SCARA robot moving in a horizontal plane (§1.1.1).

    Base parameters (1.12) ``X = [ZZ1R, ZZ2, LMX2, LMY2, Fv1, Fs1, Fv2, Fs2]`` with
    ``ZZ1R = ZZ1 + M2 L^2`` and ``LMX2 = L MX2``, ``LMY2 = L MY2``; with
    ``offsets=True`` the torque offsets ``Toff1, Toff2`` (1.11) are appended.
    The IDIM rows are (1.16); the kinetic energy (1.5) is
    ``h @ X`` with ``h = [q1d^2/2, (q1d+q2d)^2/2, cos(q2) q1d (q1d+q2d),
    -sin(q2) q1d (q1d+q2d)]``.

    Parameters
    ----------
    offsets : bool
        Include the friction offsets ``Toff1``, ``Toff2`` (N m; reference values 0.05
        and -0.02 are ours, the source neglects them).
    """

    n_joints = 2

    def __init__(self, offsets: bool = False) -> None:
        self.offsets = bool(offsets)
        names = ["ZZ1R", "ZZ2", "LMX2", "LMY2", "Fv1", "Fs1", "Fv2", "Fs2"]
        units = ["kg m^2", "kg m^2", "kg m^2", "kg m^2", "N m s/rad", "N m", "N m s/rad",
                 "N m"]
        if self.offsets:
            names += ["Toff1", "Toff2"]
            units += ["N m", "N m"]
        self.parameter_names = tuple(names)
        self.parameter_units = tuple(units)

    @property
    def reference_parameters(self) -> Array:
        """``[3.5, 0.06, 0.12, 0.005, 0.05, 0.5, 0.01, 0.1]`` (SPEC errata b)."""
        X = REFERENCE_X.copy()
        return np.concatenate([X, [0.05, -0.02]]) if self.offsets else X

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """IDIM rows (1.16), shape ``(samples, 2, n_parameters)``."""
        qa, qda, qdda = self.as_states(q, qd, qdd)
        c2, s2 = np.cos(qa[:, 1]), np.sin(qa[:, 1])
        d1, d2 = qda[:, 0], qda[:, 1]
        a1, a2 = qdda[:, 0], qdda[:, 1]
        D = self.friction_regressor(qda)
        D[:, 0, 0] = a1
        D[:, 0, 1] = a1 + a2
        D[:, 0, 2] = (2 * a1 + a2) * c2 - d2 * (d2 + 2 * d1) * s2
        D[:, 0, 3] = -(2 * a1 + a2) * s2 - d2 * (d2 + 2 * d1) * c2
        D[:, 1, 1] = a1 + a2
        D[:, 1, 2] = a1 * c2 + d1 * d1 * s2
        D[:, 1, 3] = -a1 * s2 + d1 * d1 * c2
        return D

    def energy_functions(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Kinetic-energy functions of (1.32), shape ``(samples, n_parameters)``."""
        qa, qda = self.as_states(q, qd)
        d1, d2 = qda[:, 0], qda[:, 1]
        s = d1 + d2
        h = np.zeros((qa.shape[0], self.n_parameters))
        h[:, 0] = 0.5 * d1**2
        h[:, 1] = 0.5 * s**2
        h[:, 2] = np.cos(qa[:, 1]) * d1 * s
        h[:, 3] = -np.sin(qa[:, 1]) * d1 * s
        return h

    def friction_regressor(self, qd: ArrayLike) -> Array:
        """Columns of ``Fv_j qd_j + Fs_j sign(qd_j) (+ Toff_j)``."""
        (qda,) = self.as_states(qd)
        F = np.zeros((qda.shape[0], 2, self.n_parameters))
        F[:, 0, 4] = qda[:, 0]
        F[:, 0, 5] = np.sign(qda[:, 0])
        F[:, 1, 6] = qda[:, 1]
        F[:, 1, 7] = np.sign(qda[:, 1])
        if self.offsets:
            F[:, 0, 8] = 1.0
            F[:, 1, 9] = 1.0
        return F

    def inertia_matrix(self, X: ArrayLike, q: ArrayLike) -> Array:
        """``M(q)`` of (1.7), shape ``(samples, 2, 2)``."""
        (qa,) = self.as_states(q)
        Xa = self._params(X)
        c2, s2 = np.cos(qa[:, 1]), np.sin(qa[:, 1])
        m12 = Xa[1] + Xa[2] * c2 - Xa[3] * s2
        M = np.empty((qa.shape[0], 2, 2))
        M[:, 0, 0] = Xa[0] + Xa[1] + 2 * (Xa[2] * c2 - Xa[3] * s2)
        M[:, 0, 1] = M[:, 1, 0] = m12
        M[:, 1, 1] = Xa[1]
        return M

    def acceleration(self, X: ArrayLike, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array:
        """Direct dynamics in closed form: ``M(q)^-1 (tau - C(q, qd) qd - tau_f)`` (1.7)-(1.10)."""
        qa, qda, taua = self.as_states(q, qd, tau)
        Xa = self._params(X)
        c2, s2 = np.cos(qa[:, 1]), np.sin(qa[:, 1])
        d1, d2 = qda[:, 0], qda[:, 1]
        g = Xa[3] * c2 + Xa[2] * s2
        # C(q, qd) qd of (1.9) and the friction torques of (1.10)
        b1 = -d2 * g * d1 - (d1 + d2) * g * d2 + Xa[4] * d1 + Xa[5] * np.sign(d1)
        b2 = d1 * g * d1 + Xa[6] * d2 + Xa[7] * np.sign(d2)
        if self.offsets:
            b1 = b1 + Xa[8]
            b2 = b2 + Xa[9]
        m12 = Xa[1] + Xa[2] * c2 - Xa[3] * s2
        m11 = Xa[0] + Xa[1] + 2 * (Xa[2] * c2 - Xa[3] * s2)
        m22 = Xa[1]
        r1, r2 = taua[:, 0] - b1, taua[:, 1] - b2
        det = m11 * m22 - m12 * m12
        return np.stack([(m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det], axis=-1)
