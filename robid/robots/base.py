"""The abstract robot model every closed-form model of :mod:`robid.robots` implements.

A robot model is linear in its base parameters ``X`` (one vector, SI units):

* inverse dynamics (IDIM):   ``tau = regressor(q, qd, qdd) @ X``;
* total energy (Hamiltonian): ``H = energy_functions(q, qd) @ X`` — the columns of the
  parameters that do not enter the energy (friction, offsets) are zero;
* dissipative / offset torques: ``tau_f = friction_regressor(qd) @ X`` — zero columns
  for inertial and gravity parameters.

They are related by the energy theorem ``dH/dt = qd^T (tau - tau_f)``, which the
energy, power and modulating-function models use, and by ``regressor(q, qd, qdd) =
rigid-body part + friction_regressor(qd)``.

Arrays: ``q``, ``qd``, ``qdd`` have shape ``(samples, n_joints)`` (a 1-D array is
accepted for a single sample of a multi-joint robot or for a series of a 1-joint
robot; see :meth:`RobotModel.as_states`). Angles in rad, torques in N m.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


class RobotModel(abc.ABC):
    """Abstract base of a robot model linear in its base parameters.

    Subclasses set :attr:`parameter_names`, :attr:`parameter_units`, :attr:`n_joints`,
    :attr:`reference_parameters` and implement :meth:`regressor`,
    :meth:`energy_functions` and :meth:`friction_regressor`. :meth:`acceleration`
    (direct dynamics) has a generic implementation that builds the inertia matrix from
    the regressor, which is linear in ``qdd``; models may override it.
    """

    #: Parameter names, in the order of ``X``.
    parameter_names: tuple[str, ...]
    #: SI units of the parameters (same order).
    parameter_units: tuple[str, ...]
    #: Number of joints ``n``.
    n_joints: int

    @property
    @abc.abstractmethod
    def reference_parameters(self) -> Array:
        """The "true" parameter vector used by the source's simulations (SI units)."""

    @property
    def n_parameters(self) -> int:
        """Number of base parameters ``c``."""
        return len(self.parameter_names)

    def parameter_index(self, name: str) -> int:
        """Column of the parameter called ``name``."""
        try:
            return self.parameter_names.index(name)
        except ValueError:
            raise KeyError(f"{type(self).__name__} has no parameter {name!r}; parameters "
                           f"are {self.parameter_names}") from None

    @property
    def energy_parameters(self) -> NDArray[np.bool_]:
        """Boolean mask of the parameters that multiply an energy function."""
        probe = self.energy_functions(*self._probe_states())
        return np.asarray(np.any(probe != 0, axis=0))

    @property
    def friction_parameters(self) -> NDArray[np.bool_]:
        """Boolean mask of the parameters that multiply a friction/offset column."""
        _, qd = self._probe_states()
        probe = self.friction_regressor(qd)
        return np.asarray(np.any(probe != 0, axis=(0, 1)))

    def _probe_states(self) -> tuple[Array, Array]:
        rng = np.random.default_rng(12345)
        q = rng.uniform(-3.0, 3.0, (16, self.n_joints))
        qd = rng.uniform(-3.0, 3.0, (16, self.n_joints))
        return q, qd

    def as_states(self, *arrays: ArrayLike) -> tuple[Array, ...]:
        """Return the arrays as float arrays of shape ``(samples, n_joints)``.

        A 1-D array is a time series for a 1-joint robot and a single sample otherwise.
        """
        out = []
        for name, a in zip(("q", "qd", "qdd", "tau"), arrays, strict=False):
            arr = np.asarray(a, dtype=float)
            if arr.ndim == 1:
                arr = arr[:, None] if self.n_joints == 1 else arr[None, :]
            if arr.ndim != 2 or arr.shape[1] != self.n_joints:
                raise ValueError(f"{name} must have shape (samples, {self.n_joints}), got "
                                 f"{np.shape(a)}")
            out.append(arr)
        shapes = {a.shape for a in out}
        if len(shapes) > 1:
            raise ValueError(f"state arrays must have equal shapes, got {sorted(shapes)}")
        return tuple(out)

    @abc.abstractmethod
    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """IDIM regressor ``D(q, qd, qdd)``, shape ``(samples, n_joints, n_parameters)``.

        ``tau[i] = regressor(q, qd, qdd)[i] @ X`` (N m).
        """

    @abc.abstractmethod
    def energy_functions(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Energy functions ``h(q, qd)``, shape ``(samples, n_parameters)``.

        The total energy (kinetic + potential, J) is ``H = h @ X``; friction and offset
        columns are zero.
        """

    @abc.abstractmethod
    def friction_regressor(self, qd: ArrayLike) -> Array:
        """Friction (and offset) columns, shape ``(samples, n_joints, n_parameters)``.

        ``tau_f = friction_regressor(qd) @ X``; other columns are zero. The sign of a
        zero velocity is ``0``.
        """

    def torque(self, X: ArrayLike, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """Inverse dynamics ``tau = D(q, qd, qdd) X``, shape ``(samples, n_joints)``."""
        return np.asarray(self.regressor(q, qd, qdd) @ self._params(X))

    def energy(self, X: ArrayLike, q: ArrayLike, qd: ArrayLike) -> Array:
        """Total energy ``H = h(q, qd) X`` in J, shape ``(samples,)``."""
        return np.asarray(self.energy_functions(q, qd) @ self._params(X))

    def inertia_matrix(self, X: ArrayLike, q: ArrayLike) -> Array:
        """Inertia matrix ``M(q)``, shape ``(samples, n_joints, n_joints)``."""
        (qa,) = self.as_states(q)
        Xa = self._params(X)
        zero = np.zeros_like(qa)
        base = self.regressor(qa, zero, zero) @ Xa
        cols = []
        for k in range(self.n_joints):
            e = np.zeros_like(qa)
            e[:, k] = 1.0
            cols.append(self.regressor(qa, zero, e) @ Xa - base)
        return np.stack(cols, axis=-1)

    def acceleration(self, X: ArrayLike, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array:
        """Direct dynamics: ``qdd = M(q)^-1 (tau - D(q, qd, 0) X)``.

        Parameters
        ----------
        X : array_like, shape (n_parameters,)
            Parameters (SI units).
        q, qd, tau : array_like, shape (samples, n_joints)
            Positions (rad), velocities (rad/s) and applied torques (N m).

        Returns
        -------
        ndarray, shape (samples, n_joints)
            Accelerations in rad/s^2.
        """
        qa, qda, taua = self.as_states(q, qd, tau)
        Xa = self._params(X)
        bias = self.regressor(qa, qda, np.zeros_like(qa)) @ Xa
        M = self.inertia_matrix(Xa, qa)
        return np.asarray(np.linalg.solve(M, (taua - bias)[..., None])[..., 0])

    def _params(self, X: ArrayLike) -> Array:
        Xa = np.asarray(X, dtype=float)
        if Xa.shape != (self.n_parameters,):
            raise ValueError(f"X must have shape ({self.n_parameters},) for "
                             f"{type(self).__name__} ({', '.join(self.parameter_names)}), got "
                             f"{Xa.shape}")
        return Xa

    def describe(self) -> list[tuple[str, str, float]]:
        """``(name, unit, reference value)`` for every parameter."""
        names, units, ref = self.parameter_names, self.parameter_units, self.reference_parameters
        return [(n, u, float(v)) for n, u, v in zip(names, units, ref, strict=True)]


def parameter_vector(model: RobotModel, values: dict[str, float] | Sequence[float]) -> Array:
    """Build ``X`` from a mapping name -> value (all names required) or a sequence."""
    if isinstance(values, dict):
        missing = [n for n in model.parameter_names if n not in values]
        extra = [n for n in values if n not in model.parameter_names]
        if missing or extra:
            raise ValueError(f"parameter values: missing {missing}, unknown {extra}")
        return np.array([float(values[n]) for n in model.parameter_names])
    return model._params(values)
