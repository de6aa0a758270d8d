"""Every identification model and differentiator on the EMPS runs, with one result type.

* ``model="idim"`` uses the benchmark's own processing (:func:`robid.pipelines.emps.identify`:
  MATLAB-compatible filtering and decimation when asked, first 49 samples dropped);
* ``"energy"``, ``"power"`` and ``"mf-power"`` use :func:`robid.identify.build_system`
  (scipy decimation, edges trimmed by ``trim`` seconds) with the same differentiators.

Differentiators: ``"butterworth"`` (the benchmark's Butterworth 4 @ 100 Hz + central
differences; :class:`jacobidiff.ButterworthDifference` for the non-IDIM models) or
``"jacobi"`` (central Jacobi ``kappa = mu = 2``, ``q = 2``, windows tuned to the same
cutoffs, :func:`robid.pipelines.emps.jacobi_bank`) or ``"jacobi-source"`` (the same
differentiators with the source's windows 0.1 / 0.2 / 0.24 s, :data:`SOURCE_WINDOWS`).
The force is never pre-filtered (identity filter), as in the benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jacobidiff import _validation as check

from ..datasets.emps import EMPSRun
from ..robots.emps import EMPSRigid
from .emps import (
    ButterworthCentralDifference,
    Differentiation,
    EMPSIdentification,
    FilterBank,
    identify,
    idim_system,
    jacobi_bank,
)

Array = NDArray[np.float64]

MODELS: tuple[str, ...] = ("idim", "energy", "power", "mf-power")
DIFFERENTIATORS: tuple[str, ...] = ("butterworth", "jacobi", "jacobi-source")
#: Windows (s) of the source's central Jacobi differentiators on the EMPS, orders 0..2
#: (§3.5.6, chosen there for a 60 Hz Butterworth).
SOURCE_WINDOWS: tuple[float, ...] = (0.1, 0.2, 0.24)

#: Interval of the energy model and of the modulating functions, s (10 samples at 1 kHz:
#: the decimation period, as in the source).
ENERGY_INTERVAL = 0.01
MF_INTERVAL = 0.1
#: Seconds dropped at both ends by the non-IDIM models (edge transients of the filters).
TRIM = 0.05


@dataclass(frozen=True)
class Prediction:
    """A parameter vector applied to another run's system of the same model.

    ``relative_residual_percent = 100 ||Y2 - W2 X|| / ||Y2||``; ``cond = cond(W2)``.
    """

    relative_residual_percent: float
    cond: float
    n_equations: int


@dataclass(frozen=True)
class EMPSModelResult:
    """Estimates and statistics of one (model, differentiator) identification of a run.

    Attributes
    ----------
    model, differentiator : str
        What was run; ``label`` describes the differentiator in full.
    names, units : tuple of str
        Parameters.
    estimates, std, relative_std_percent : ndarray
        Estimates (SI), standard deviations and relative standard deviations (%).
    residual_scale : str
        ``"std"`` (the benchmark's ``std(e)``) or ``"spec"`` (``||e|| / sqrt(r - c)``).
    cond, relative_residual_percent : float
        ``cond(W)`` and ``100 ||Y - W X|| / ||Y||``.
    n_equations : int
        Rows of ``W``.
    """

    model: str
    differentiator: str
    label: str
    names: tuple[str, ...]
    units: tuple[str, ...]
    estimates: Array
    std: Array
    relative_std_percent: Array
    residual_scale: str
    cond: float
    relative_residual_percent: float
    n_equations: int

    def parameters(self) -> dict[str, dict[str, Any]]:
        """``{name: {"estimate", "std", "relative_std_percent", "unit"}}`` (plain floats)."""
        return {n: {"estimate": float(v), "std": float(s), "relative_std_percent": float(r),
                    "unit": u}
                for n, v, s, r, u in zip(self.names, self.estimates, self.std,
                                         self.relative_std_percent, self.units, strict=True)}


@dataclass(frozen=True)
class EMPSStudy:
    """The configuration of an identification on EMPS runs; :meth:`fit`, :meth:`predict`.

    Parameters
    ----------
    model : {"idim", "energy", "power", "mf-power"}
    differentiator : {"butterworth", "jacobi", "jacobi-source"}
    matlab_compat : bool
        IDIM only: MATLAB ``filtfilt``/``decimate`` conventions and the ``std(e)``
        residual scale (reproduces the published values); otherwise scipy defaults and
        ``||e|| / sqrt(r - c)``.
    asymmetric : bool
        Direction-dependent friction (:class:`~robid.robots.emps.EMPSRigid`).
    method : {"ols", "wls", "lsmr"}
        Least squares.
    """

    model: str = "idim"
    differentiator: str = "butterworth"
    matlab_compat: bool = True
    asymmetric: bool = False
    method: str = "ols"

    def __post_init__(self) -> None:
        check.choice("model", self.model, MODELS)
        check.choice("differentiator", self.differentiator, DIFFERENTIATORS)
        check.choice("method", self.method, ("ols", "wls", "lsmr"))

    @property
    def robot(self) -> EMPSRigid:
        """The model identified."""
        return EMPSRigid(asymmetric=self.asymmetric)

    def _differentiation(self, fs: float) -> Differentiation:
        if self.differentiator == "butterworth":
            return ButterworthCentralDifference(matlab_compat=self.matlab_compat)
        return self._jacobi(fs)

    def _jacobi(self, fs: float) -> FilterBank:
        if self.differentiator == "jacobi-source":
            return jacobi_bank(fs, windows_s=SOURCE_WINDOWS).bank
        return jacobi_bank(fs).bank

    def _filter_set(self, fs: float) -> Any:
        from jacobidiff import ButterworthDifference, Filter, FIRFilter

        from ..models import FilterSet

        identity = FIRFilter([1.0], fs, order=0, delay=0.0, label="identity")
        filters: list[Filter]
        if self.differentiator == "butterworth":
            filters = [ButterworthDifference(n, 4, 100.0).realize(fs) for n in range(3)]
        else:
            filters = list(self._jacobi(fs).filters)
        return FilterSet(filters[0], filters[1], filters[2], torque=identity)

    def _system(self, run: EMPSRun) -> Any:
        from ..identify import build_system

        m = run.measurement()
        kwargs: dict[str, Any] = {"decimation": 10, "trim": TRIM}
        if self.model == "energy":
            kwargs["intervals"] = ENERGY_INTERVAL
        if self.model == "mf-power":
            from modfunc.bank import Bank

            kwargs["bank"] = Bank.normalized_jmf(MF_INTERVAL, l=range(10, 21), k=(0,))
            kwargs["intervals"] = MF_INTERVAL
            kwargs["rule"] = "trapezoidal"
        return build_system(m, self.robot, self.model, filters=self._filter_set(m.fs),
                            **kwargs)

    def label(self, fs: float) -> str:
        """Description of the differentiator at ``fs``."""
        return self._differentiation(fs).label

    def fit(self, run: EMPSRun) -> EMPSModelResult:
        """Identify the parameters from ``run``."""
        if self.model == "idim":
            ident = self._idim(run)
            res = ident.result
            return EMPSModelResult(
                model=self.model, differentiator=self.differentiator,
                label=ident.differentiator, names=tuple(res.names),
                units=tuple(self.robot.parameter_units), estimates=res.estimates,
                std=ident.std, relative_std_percent=ident.relative_std_percent,
                residual_scale=ident.residual_scale, cond=float(res.cond),
                relative_residual_percent=float(res.relative_residual_percent),
                n_equations=int(res.n_equations))
        system = self._system(run)
        res = system.solve(self.method)
        return EMPSModelResult(
            model=self.model, differentiator=self.differentiator, label=self.label(run.fs),
            names=tuple(res.names), units=tuple(system.units), estimates=res.estimates,
            std=res.std, relative_std_percent=res.relative_std, residual_scale="spec",
            cond=float(res.cond), relative_residual_percent=float(res.relative_residual_percent),
            n_equations=int(res.n_equations))

    def _idim(self, run: EMPSRun) -> EMPSIdentification:
        return identify(run, robot=self.robot, differentiator=self._differentiation(run.fs),
                        matlab_compat=self.matlab_compat, method=self.method,
                        residual_scale="std" if self.matlab_compat else "spec")

    def predict(self, fitted: EMPSModelResult, run: EMPSRun) -> Prediction:
        """Apply ``fitted``'s parameters to ``run``'s system of the same model (cross test)."""
        if fitted.names != tuple(self.robot.parameter_names):
            raise ValueError(f"fitted parameters {fitted.names} do not belong to this study's "
                             f"robot {self.robot.parameter_names}")
        if self.model == "idim":
            idim = idim_system(run, self.robot, self._differentiation(run.fs),
                               matlab_compat=self.matlab_compat)
            W, Y = idim.W, idim.Y
        else:
            system = self._system(run)
            W, Y = system.W, system.Y
        e = Y - W @ fitted.estimates
        return Prediction(relative_residual_percent=float(100 * np.linalg.norm(e)
                                                          / np.linalg.norm(Y)),
                          cond=float(np.linalg.cond(W)), n_equations=int(Y.size))

