"""One entry point: build an identification model's system from data and solve it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

from .lsq import LSQResult
from .models.energy import energy_system
from .models.idim import idim_system
from .models.mf_power import mf_power_system
from .models.power import power_system
from .models.processing import FilterSet, MeasuredData
from .models.system import LinearSystem

if TYPE_CHECKING:
    from modfunc import Bank

    from .robots.base import RobotModel

MODELS: tuple[str, ...] = ("idim", "energy", "power", "mf-power")


@dataclass(frozen=True, eq=False)
class Identification:
    """An identification: the linear system that was built and its least-squares solution.

    The statistics of :class:`robid.lsq.LSQResult` are exposed directly
    (``estimates``, ``std``, ``relative_std``, ``cond``, ``relative_residual``,
    ``n_equations``, ...).
    """

    system: LinearSystem
    lsq: LSQResult

    @property
    def names(self) -> list[str]:
        """Parameter names."""
        return self.lsq.names

    @property
    def estimates(self) -> NDArray[np.float64]:
        """Estimated parameters (SI)."""
        return self.lsq.estimates

    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviations ``sigma_X``."""
        return self.lsq.std

    @property
    def relative_std(self) -> NDArray[np.float64]:
        """Relative standard deviations in %."""
        return self.lsq.relative_std

    @property
    def cond(self) -> float:
        """``cond(W)`` of the solved system."""
        return self.lsq.cond

    @property
    def relative_residual(self) -> float:
        """``||Y - W X|| / ||Y||`` (fraction)."""
        return self.lsq.relative_residual

    @property
    def n_equations(self) -> int:
        """Number of equations."""
        return self.lsq.n_equations

    @property
    def relative_residual_percent(self) -> float:
        """``100 ||Y - W X|| / ||Y||``."""
        return self.lsq.relative_residual_percent

    @property
    def residual_norm(self) -> float:
        """``||Y - W X||``."""
        return self.lsq.residual_norm

    @property
    def sigma_rho(self) -> float:
        """``||Y - W X|| / sqrt(r - c)``."""
        return self.lsq.sigma_rho

    @property
    def max_relative_residual(self) -> float:
        """``max |Y - W X| / max |Y|``."""
        return self.lsq.max_relative_residual

    def errors_percent(self, true_values: ArrayLike) -> NDArray[np.float64]:
        """``100 (X_hat - X) / X`` for each parameter."""
        X = np.asarray(true_values, dtype=float)
        return np.asarray(100.0 * (self.estimates - X) / X)

    def table(self, fmt: str = "text", *, true_values: ArrayLike | None = None) -> str:
        """See :meth:`robid.lsq.LSQResult.table`."""
        return self.lsq.table(fmt, true_values=true_values)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (model name plus :meth:`LSQResult.to_dict`)."""
        return {"model": self.system.model, **self.lsq.to_dict()}


def build_system(data: MeasuredData, robot: RobotModel, model: str = "mf-power", *,
                 filters: FilterSet, bank: Bank | None = None, decimation: int = 10,
                 intervals: float | Sequence[float] | None = None,
                 step: float | None = None, trim: float = 0.0,
                 rule: str | None = None) -> LinearSystem:
    """Build the linear system of ``model`` (see :func:`identify` for the parameters)."""
    check.choice("model", model, MODELS)
    if not isinstance(filters, FilterSet):
        raise TypeError(f"filters must be a robid.models.FilterSet, got "
                        f"{type(filters).__name__}")
    # a decimation beyond the record would leave no row
    decimation = check.integer("decimation", decimation, low=1,
                               high=max(1, int(np.shape(data.q)[0])))
    if model == "idim":
        return idim_system(data, robot, filters, decimation=decimation, trim=trim)
    if model == "power":
        return power_system(data, robot, filters, decimation=decimation, trim=trim)
    fs = filters.fs
    if model == "energy":
        length = decimation / fs if intervals is None else intervals
        if not isinstance(length, (int, float)):
            raise ValueError(f"the energy model takes one interval length, got {length!r}")
        return energy_system(data, robot, filters, interval=float(length),
                             step=step, decimation=decimation, trim=trim,
                             rule="simpson" if rule is None else rule)
    if bank is None:
        raise ValueError("model 'mf-power' needs a modulating-function bank (bank=...)")
    return mf_power_system(data, robot, filters, bank,
                           intervals=decimation / fs if intervals is None else intervals,
                           step=step, decimation=decimation, trim=trim,
                           rule="trapezoidal" if rule is None else rule)


def automatic_filters(data: MeasuredData, model: str = "mf-power", *,
                      cutoff: float | None = None) -> FilterSet:
    """The :class:`FilterSet` the automatic design chooses for ``data`` and ``model``.

    The choice (used by :func:`identify` when ``filters`` is None):

    * the rate ``fs`` from the time stamps ``data.t``;
    * one cutoff for every filter, so that position, velocity, acceleration and torque
      keep the same band (the linear relation between them holds for the filtered
      signals): the ``cutoff`` given, or the band of the joint positions ``data.q``
      estimated by :func:`jacobidiff.bandwidth.estimate_band` for the highest derivative
      order the model uses (2 for ``"idim"``, else 1);
    * for each order, the central Jacobi differentiator :func:`jacobidiff.design` chooses
      at that cutoff (every parameter free, minimum predicted mean square error with the
      noise spectrum of ``data.q`` estimated by :func:`jacobidiff.spectra.estimate_spectra`
      and the default band-limited signal model, window fitting the record); without a
      signal model the window stays matched to the cutoff, so every order keeps the band;
    * the torque is smoothed by the position filter (the default of :class:`FilterSet`).

    Parameters
    ----------
    data : object with ``t`` (s), ``q`` and ``tau`` (samples x joints)
        Measured data.
    model : {"idim", "energy", "power", "mf-power"}
        The identification model the filters are for.
    cutoff : float, optional
        Band in Hz, ``0 < cutoff < fs/2``; estimated from ``data.q`` when omitted.

    Returns
    -------
    FilterSet
    """
    import warnings

    from jacobidiff import design
    from jacobidiff.bandwidth import estimate_band
    from jacobidiff.spectra import estimate_spectra

    from .datasets.measurement import uniform_period

    check.choice("model", model, MODELS)
    fs = 1.0 / uniform_period(data.t)
    q = np.asarray(data.q, dtype=float)
    top = 2 if model == "idim" else 1
    band = estimate_band(q, fs, top, axis=0).cutoff if cutoff is None else check.real(
        "cutoff", cutoff, low=0.0, high=fs / 2, low_open=True, high_open=True)
    _, noise = estimate_spectra(q, fs, band, axis=0)
    filters = []
    with warnings.catch_warnings():
        # a relaxed design is still the best available; its record says what was relaxed
        warnings.simplefilter("ignore", UserWarning)
        for n in range(top + 1):
            filters.append(design(n, band, fs, "central", noise=noise,
                                  samples=q.shape[0]).filter)
    return FilterSet(*filters)


def identify(data: MeasuredData, robot: RobotModel, model: str = "mf-power", *,
             filters: FilterSet | None = None, bank: Bank | None = None, lsq: str = "ols",
             decimation: int = 10, intervals: float | Sequence[float] | None = None,
             step: float | None = None, trim: float = 0.0,
             rule: str | None = None) -> Identification:
    """Identify the base parameters of ``robot`` from measured position and torque.

    Parameters
    ----------
    data : object with ``t`` (s), ``q`` and ``tau`` (samples x joints)
        E.g. :class:`robid.simulate.SimulationData` or
        :class:`robid.datasets.Measurement`.
    robot : RobotModel
        Model linear in its parameters.
    model : {"idim", "energy", "power", "mf-power"}
        Identification model: inverse dynamics (1.13), energy (1.31), power (1.34),
        modulating functions + power (2.19).
    filters : FilterSet, optional
        Filter for each derivative order (and the torque); any jacobidiff filter.
        Default: :func:`automatic_filters` (central Jacobi differentiators chosen by the
        automatic design for the data's rate and band, one cutoff for all orders).
    bank : modfunc.Bank, optional
        Modulating functions (``"mf-power"`` only).
    lsq : {"ols", "wls", "lsmr"}
        Solver; WLS weights the row groups (joints for IDIM; a single group otherwise,
        where WLS equals OLS).
    decimation : int
        ``n_d`` in ``[1, samples]``: decimation factor (IDIM, power), anti-aliasing
        low-pass and default
        interval length ``n_d / fs`` (energy), default interval length and step (MF).
    intervals : float or sequence of float, optional
        Interval length(s) in s for energy / MF + power.
    step : float, optional
        Seconds between interval starts (energy: default = interval; MF: ``n_d / fs``).
    trim : float
        Seconds dropped at both ends (the source drops 2 s). Besides the filters' own
        windows, the zero-phase decimation filter has start-up transients: at 100 Hz with
        ``n_d = 10`` keep ``trim >= 2`` s.
    rule : {"simpson", "trapezoidal"}, optional
        Quadrature of the interval integrals. Defaults: Simpson for the energy model
        (its plain integrals of smooth signals), trapezoidal for MF + power (the
        modulating functions vanish with their derivatives at both ends, where the
        trapezoidal rule is the accurate one; Simpson's alternating weights break the
        discrete integration by parts on short windows). Simpson needs an even number of
        sampling intervals per interval.

    Returns
    -------
    Identification

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff import CentralJacobi
    >>> from robid import FilterSet, identify, robots, simulate
    >>> from robid.trajectories import QuinticViaPoints
    >>> robot = robots.TwoR()
    >>> traj = QuinticViaPoints.random(12, duration=20.0, seed=1)
    >>> data = simulate(robot, robot.reference_parameters, traj, fs=100.0)
    >>> fs = 100.0
    >>> fset = FilterSet(*(CentralJacobi(n, 2, 2, 2, T=T).fir(fs, "exact")
    ...                    for n, T in ((0, 0.16), (1, 0.24), (2, 0.28))))
    >>> res = identify(data, robot, "energy", filters=fset, trim=2.0)
    >>> bool(np.all(np.abs(res.errors_percent(robot.reference_parameters)) < 1.0))
    True
    >>> auto = identify(data.with_noise(60.0, seed=2), robot, "energy", trim=2.0)
    >>> bool(np.all(np.abs(auto.errors_percent(robot.reference_parameters)) < 1.0))
    True
    """
    if filters is None:
        filters = automatic_filters(data, model)
    system = build_system(data, robot, model, filters=filters, bank=bank,
                          decimation=decimation, intervals=intervals, step=step, trim=trim,
                          rule=rule)
    return Identification(system=system, lsq=system.solve(lsq))
