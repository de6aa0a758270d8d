"""Models of the EMPS (LS2N electro-mechanical positioning system, one prismatic joint).

* :class:`EMPSRigid` — the rigid model (3.23) of the source with a force offset, as in
  the benchmark: ``M qdd + Fv qd + Fc sign(qd) + OF = F``; optionally with asymmetric
  (direction-dependent) viscous and Coulomb friction.
* :class:`EMPSMotorOnly` — the flexible model written with the motor position and force
  only (3.29)-(3.33), its 7 identifiable combinations ``o1..o7`` and the recovery of the
  physical parameters (3.34)-(3.36).

Units are SI on the load side: positions in m, forces in N, ``M`` in kg.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .base import Array
from .one_joint import SingleAxis

#: Published IDIM-OLS estimates of the benchmark (Janot, Gautier, Brunot 2019):
#: ``M`` (kg), ``Fv`` (N s/m), ``Fc`` (N), ``OF`` (N).
PUBLISHED_PARAMETERS: dict[str, float] = {"M": 95.1089, "Fv": 203.5034, "Fc": 20.3935,
                                          "OF": -3.1648}


class EMPSRigid(SingleAxis):
    """Rigid EMPS model: ``M qdd + Fv qd + Fc sign(qd) + OF = F`` (N).

    Parameters
    ----------
    asymmetric : bool, default False
        Direction-dependent friction: ``X = [M, Fv_pos, Fv_neg, Fc_pos, Fc_neg]`` with
        ``F = M qdd + Fv_pos qd [qd > 0] + Fv_neg qd [qd < 0] + Fc_pos [qd > 0]
        - Fc_neg [qd < 0]``. A constant offset is then not identifiable separately (its
        column equals ``[qd > 0] + [qd < 0]`` wherever the velocity is non-zero): it is
        absorbed, ``OF = (Fc_pos - Fc_neg) / 2`` and the symmetric Coulomb level is
        ``(Fc_pos + Fc_neg) / 2`` (see :meth:`symmetric_equivalent`).
    offset : bool, optional
        Include the force offset ``OF``; default ``True`` for the symmetric model and
        ``False`` (the only valid choice) for the asymmetric one.

    Examples
    --------
    >>> robot = EMPSRigid()
    >>> robot.parameter_names
    ('M', 'Fv', 'Fc', 'OF')
    >>> robot.torque([95.0, 200.0, 20.0, -3.0], [0.1], [0.05], [1.0]).tolist()
    [[122.0]]
    """

    n_joints = 1

    def __init__(self, asymmetric: bool = False, offset: bool | None = None) -> None:
        self.asymmetric = bool(asymmetric)
        if offset is None:
            offset = not self.asymmetric
        if self.asymmetric and offset:
            raise ValueError("offset=True with asymmetric=True: a constant offset is not "
                             "identifiable separately from asymmetric Coulomb friction (its "
                             "column equals [qd > 0] + [qd < 0]); Fc_pos and Fc_neg absorb it")
        self.offset = bool(offset)
        if self.asymmetric:
            self.parameter_names = ("M", "Fv_pos", "Fv_neg", "Fc_pos", "Fc_neg")
            self.parameter_units = ("kg", "N s/m", "N s/m", "N", "N")
        else:
            self.parameter_names = ("M", "Fv", "Fc") + (("OF",) if self.offset else ())
            self.parameter_units = ("kg", "N s/m", "N") + (("N",) if self.offset else ())

    @property
    def reference_parameters(self) -> Array:
        """Published benchmark estimates (kg, N s/m, N, N), mapped to this parametrization."""
        p = PUBLISHED_PARAMETERS
        if self.asymmetric:
            return np.array([p["M"], p["Fv"], p["Fv"], p["Fc"] + p["OF"], p["Fc"] - p["OF"]])
        return np.array([p["M"], p["Fv"], p["Fc"]] + ([p["OF"]] if self.offset else []))

    def symmetric_equivalent(self, X: ArrayLike) -> dict[str, float]:
        """For the asymmetric model: mean viscous/Coulomb levels and the implied offset.

        Returns ``{"Fv": (Fv_pos + Fv_neg)/2, "Fc": (Fc_pos + Fc_neg)/2,
        "OF": (Fc_pos - Fc_neg)/2}`` (N s/m, N, N).
        """
        if not self.asymmetric:
            raise ValueError("symmetric_equivalent applies to EMPSRigid(asymmetric=True)")
        _M, fvp, fvn, fcp, fcn = self._params(X)
        return {"Fv": 0.5 * (fvp + fvn), "Fc": 0.5 * (fcp + fcn), "OF": 0.5 * (fcp - fcn)}

    def friction_regressor(self, qd: ArrayLike) -> Array:
        """Friction and offset columns, ``(samples, 1, c)``; ``sign(0) = 0``."""
        (qda,) = self.as_states(qd)
        v = qda[:, 0]
        F = np.zeros((v.size, 1, self.n_parameters))
        if self.asymmetric:
            pos, neg = v > 0, v < 0
            F[:, 0, 1] = np.where(pos, v, 0.0)
            F[:, 0, 2] = np.where(neg, v, 0.0)
            F[:, 0, 3] = pos.astype(float)
            F[:, 0, 4] = -neg.astype(float)
        else:
            F[:, 0, 1] = v
            F[:, 0, 2] = np.sign(v)
            if self.offset:
                F[:, 0, 3] = 1.0
        return F


@dataclass(frozen=True)
class FlexibleParameters:
    """Physical parameters of the two-mass EMPS model (3.24), recovered by (3.34)-(3.36).

    Attributes
    ----------
    ZZ1, ZZ2 : float
        Motor-side and load-side masses, kg.
    Fv1 : float
        Motor-side viscous friction, N s/m.
    Fs1 : float
        Motor-side Coulomb friction, N.
    K12 : float
        Stiffness, N/m.
    Foff : float
        Force offset, N.
    """

    ZZ1: float
    ZZ2: float
    Fv1: float
    Fs1: float
    K12: float
    Foff: float


class EMPSMotorOnly:
    """Flexible EMPS identified from the motor position and force only (3.29)-(3.33).

    The load friction is dropped (3.29)-(3.30) and the elastic deflection is eliminated,
    which gives the linear model ``F = D2 X2`` with

        D2 = [-F'', q^(4), q^(3), q'', q', sign(q'), 1],
        X2 = [o1, ..., o7] = [ZZ2/K12, ZZ1 ZZ2/K12, ZZ2 Fv1/K12, ZZ1 + ZZ2, Fv1, Fs1, Foff].

    Derivatives up to order 4 of the position and order 2 of the force are needed.
    """

    parameter_names: tuple[str, ...] = ("o1", "o2", "o3", "o4", "o5", "o6", "o7")
    parameter_units: tuple[str, ...] = ("s^2", "kg s^2", "N s^3/m", "kg", "N s/m", "N", "N")

    def regressor(self, qd: ArrayLike, qdd: ArrayLike, q3: ArrayLike, q4: ArrayLike,
                  force_dd: ArrayLike) -> Array:
        """Rows of ``D2``, shape ``(samples, 7)``, from the derivative series (1-D, SI)."""
        cols = [np.asarray(a, dtype=float) for a in (force_dd, q4, q3, qdd, qd)]
        shapes = {c.shape for c in cols}
        if len(shapes) != 1 or cols[0].ndim != 1:
            raise ValueError(f"derivative series must be 1-D of equal length, got shapes "
                             f"{[c.shape for c in cols]}")
        fdd, d4, d3, d2, d1 = cols
        return np.column_stack([-fdd, d4, d3, d2, d1, np.sign(d1), np.ones_like(d1)])

    @staticmethod
    def physical_parameters(o: ArrayLike) -> FlexibleParameters:
        """Recover ``ZZ1, ZZ2, Fv1, Fs1, K12, Foff`` from ``o1..o7`` by (3.34)-(3.36).

        ``o3`` (``ZZ2 Fv1 / K12``) is redundant with ``o1`` and ``o5`` and is not used.
        """
        oa = np.asarray(o, dtype=float)
        if oa.shape != (7,):
            raise ValueError(f"o must hold the 7 parameters o1..o7, got shape {oa.shape}")
        o1, o2, _o3, o4, o5, o6, o7 = oa
        if o1 == 0:
            raise ValueError("o1 = ZZ2/K12 must be non-zero to recover the physical parameters")
        zz1 = o2 / o1
        zz2 = o4 - zz1
        return FlexibleParameters(ZZ1=float(zz1), ZZ2=float(zz2), Fv1=float(o5), Fs1=float(o6),
                                  K12=float(zz2 / o1), Foff=float(o7))
