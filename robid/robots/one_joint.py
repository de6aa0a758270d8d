"""One-joint robots: the 1R with viscous and Coulomb friction (2.8) and the pendulum (2.3)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .base import Array, RobotModel


class SingleAxis(RobotModel):
    """One axis ``X[0] qdd + friction(qd) = tau``, the inertia first in ``X``.

    Subclasses give :meth:`friction_regressor` with a zero first column; the IDIM rows
    and the energy functions follow from it.
    """

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """Rows ``[qdd, friction columns...]``, shape ``(samples, 1, n_parameters)``."""
        _qa, qda, qdda = self.as_states(q, qd, qdd)
        D = self.friction_regressor(qda)
        D[:, 0, 0] = qdda[:, 0]
        return D

    def energy_functions(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """``h = [qd^2/2, 0, ...]``: kinetic energy only (no gravity on the axis)."""
        qa, qda = self.as_states(q, qd)
        h = np.zeros((qa.shape[0], self.n_parameters))
        h[:, 0] = 0.5 * qda[:, 0] ** 2
        return h


class OneR(SingleAxis):
    """One revolute joint without gravity (2.8): ``ZZ qdd + Fv qd + Fc sign(qd) = tau``.

    Parameters ``X = [ZZ, Fv, Fc]`` (kg m^2, N m s/rad, N m), plus ``Toff`` (N m, a
    constant torque offset) when ``offset=True``. The reference values are those of the
    source's Table 2.1: ``ZZ = 3``, ``Fv = 0.4``, ``Fc = 0.5`` (offset ``0.05``, ours).

    Examples
    --------
    >>> robot = OneR()
    >>> robot.torque(robot.reference_parameters, [0.0], [1.0], [2.0]).tolist()
    [[6.9]]
    """

    n_joints = 1

    def __init__(self, offset: bool = False) -> None:
        self.offset = bool(offset)
        names = ["ZZ", "Fv", "Fc"] + (["Toff"] if self.offset else [])
        units = ["kg m^2", "N m s/rad", "N m"] + (["N m"] if self.offset else [])
        self.parameter_names = tuple(names)
        self.parameter_units = tuple(units)

    @property
    def reference_parameters(self) -> Array:
        """``[3, 0.4, 0.5]`` (Table 2.1), with ``Toff = 0.05`` if enabled."""
        return np.array([3.0, 0.4, 0.5] + ([0.05] if self.offset else []))

    def friction_regressor(self, qd: ArrayLike) -> Array:
        """``[0, qd, sign(qd)(, 1)]``, shape ``(samples, 1, n_parameters)``."""
        (qda,) = self.as_states(qd)
        F = np.zeros((qda.shape[0], 1, self.n_parameters))
        F[:, 0, 1] = qda[:, 0]
        F[:, 0, 2] = np.sign(qda[:, 0])
        if self.offset:
            F[:, 0, 3] = 1.0
        return F


class Pendulum(RobotModel):
    """One revolute joint with gravity (2.3): ``ZZ qdd + Fv qd + MX sin(q) = tau``.

    Parameters ``X = [ZZ, Fv, MX]`` (kg m^2, N m s/rad, N m; ``MX`` includes ``g``).
    ``q = 0`` is the stable (hanging) equilibrium. The normalized form (2.4) is
    ``qdd + alpha qd + beta sin(q) = gamma tau`` with ``alpha = Fv/ZZ``,
    ``beta = MX/ZZ``, ``gamma = 1/ZZ`` (:meth:`normalized`).

    The reference values give ``alpha = 2``, ``beta = 3``, ``gamma = 1.5``: the source
    (§2.2.3) reports estimates 1.966, 3.0572, 1.4666 "with errors 0.034, 0.0572 and
    0.0533"; the first two errors fix ``alpha = 2``, ``beta = 3``; ``gamma`` is not
    stated and 1.5 is our reading (error 0.0334).
    """

    n_joints = 1
    parameter_names = ("ZZ", "Fv", "MX")
    parameter_units = ("kg m^2", "N m s/rad", "N m")

    @property
    def reference_parameters(self) -> Array:
        """``ZZ = 2/3``, ``Fv = 4/3``, ``MX = 2`` (``alpha = 2``, ``beta = 3``, ``gamma = 1.5``)."""
        return np.array([2.0 / 3.0, 4.0 / 3.0, 2.0])

    @staticmethod
    def normalized(X: ArrayLike) -> Array:
        """``[alpha, beta, gamma] = [Fv/ZZ, MX/ZZ, 1/ZZ]`` of (2.4)."""
        ZZ, Fv, MX = np.asarray(X, dtype=float)
        return np.array([Fv / ZZ, MX / ZZ, 1.0 / ZZ])

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """Rows ``[qdd, qd, sin(q)]``, shape ``(samples, 1, 3)``."""
        qa, qda, qdda = self.as_states(q, qd, qdd)
        return np.stack([qdda[:, 0], qda[:, 0], np.sin(qa[:, 0])], axis=-1)[:, None, :]

    def energy_functions(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """``h = [qd^2/2, 0, 1 - cos(q)]`` (kinetic + potential energy)."""
        qa, qda = self.as_states(q, qd)
        return np.stack([0.5 * qda[:, 0] ** 2, np.zeros(qa.shape[0]), 1.0 - np.cos(qa[:, 0])],
                        axis=-1)

    def friction_regressor(self, qd: ArrayLike) -> Array:
        """``[0, qd, 0]``, shape ``(samples, 1, 3)``."""
        (qda,) = self.as_states(qd)
        F = np.zeros((qda.shape[0], 1, 3))
        F[:, 0, 1] = qda[:, 0]
        return F
