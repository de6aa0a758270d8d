"""IDIM identification of the EMPS benchmark: the reference procedure and our variants.

The reference procedure of the benchmark (Janot, Gautier, Brunot 2019) is reproduced by
:func:`identify` with its defaults:

1. zero-phase 4th-order Butterworth low-pass at 100 Hz on the measured position ``qm``;
2. velocity and acceleration by central differences (one-sided at the ends), each a
   central difference of the previous derivative;
3. the first 49 samples are dropped (rows kept from the 50th sample);
4. every column of the observation matrix and the force are decimated by 10
   (Chebyshev I low-pass, zero-phase; see :mod:`robid.pipelines.signal_ops`);
5. ordinary least squares; standard deviations with the residual scale ``std(e)``
   (sample standard deviation, ``ddof = 1``) as the benchmark's script does.

``matlab_compat=True`` (default) uses MATLAB's ``filtfilt`` padding and ``decimate``
sample phase, which reproduces the published values to the 4th decimal;
``matlab_compat=False`` uses scipy's defaults (estimates differ in the 4th significant
digit). Differentiators are pluggable: :class:`ButterworthCentralDifference` (the
reference) or :class:`FilterBank` (any :class:`jacobidiff.Filter` per derivative order,
e.g. central Jacobi differentiators, see :func:`jacobi_bank`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from jacobidiff import _validation as check
from jacobidiff.filters import Filter, FIRFilter

from ..datasets.emps import EMPSRun
from ..lsq import LSQResult, solve
from ..robots.emps import EMPSRigid
from .signal_ops import central_difference, decimate, zero_phase

Array = NDArray[np.float64]

#: Residual scales for the standard deviations: the benchmark's ``std(e)`` (ddof = 1, mean
#: removed) or the project's ``||e|| / sqrt(r - c)`` (SPEC §10).
RESIDUAL_SCALES: tuple[str, ...] = ("std", "spec")


class Differentiation(Protocol):
    """Estimates ``q, q', q''`` (as many orders as asked) from a sampled position."""

    @property
    def label(self) -> str:
        """Short description for tables."""
        ...

    def derivatives(self, q: Array, fs: float, max_order: int) -> list[Array]:
        """Return ``[q^(0), ..., q^(max_order)]`` (NaN where an estimate is unavailable)."""
        ...


@dataclass(frozen=True)
class ButterworthCentralDifference:
    """Zero-phase Butterworth low-pass on ``q``, then repeated central differences.

    Parameters
    ----------
    order : int, default 4
        Butterworth order (each pass); the forward-backward magnitude is
        ``1 / (1 + (f / cutoff)^(2 order))`` (3.37).
    cutoff : float, default 100.0
        Cutoff of each pass in Hz.
    matlab_compat : bool, default True
        MATLAB ``filtfilt`` padding (see :func:`~robid.pipelines.signal_ops.zero_phase`).
    """

    order: int = 4
    cutoff: float = 100.0
    matlab_compat: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", check.integer("order", self.order, low=1))
        object.__setattr__(self, "cutoff", check.real("cutoff", self.cutoff, low=0.0,
                                                      low_open=True))

    @property
    def label(self) -> str:
        """E.g. ``"Butterworth 4 @ 100 Hz + central difference"``."""
        return f"Butterworth {self.order} @ {self.cutoff:g} Hz + central difference"

    def derivatives(self, q: Array, fs: float, max_order: int) -> list[Array]:
        """Filtered position and its repeated central differences (``Ts = 1/fs``)."""
        from scipy import signal

        fs = check.real("fs", fs, low=2.0 * self.cutoff, low_open=True)
        b, a = signal.butter(self.order, self.cutoff / (fs / 2.0))
        out = [zero_phase(b, a, q, matlab_compat=self.matlab_compat)]
        for _ in range(max_order):
            out.append(central_difference(out[-1], 1.0 / fs))
        return out

    def amplitude(self, f_hz: Array, fs: float, n: int) -> Array:
        """Normalized amplitude ``|H(f)| / (2 pi f)^n`` of the ``n``-th derivative estimate."""
        f = np.asarray(f_hz, dtype=float)
        w = 2 * np.pi * f
        lowpass = 1.0 / (1.0 + (f / self.cutoff) ** (2 * self.order))
        with np.errstate(divide="ignore", invalid="ignore"):
            diff = np.where(w > 0, np.sin(w / fs) * fs / w, 1.0)
        return np.asarray(lowpass * np.abs(diff) ** n)


@dataclass(frozen=True)
class FilterBank:
    """One :class:`jacobidiff.Filter` per derivative order (order ``k`` at index ``k``).

    The filters must have zero delay (central/zero-phase filters); their NaN edges are
    trimmed by the pipeline.
    """

    filters: tuple[Filter, ...]
    name: str = "filter bank"

    def __post_init__(self) -> None:
        for k, f in enumerate(self.filters):
            if f.order != k:
                raise ValueError(f"filters[{k}] must estimate derivative order {k}, "
                                 f"got order {f.order}")
            if abs(f.delay) > 1e-12:
                raise ValueError(f"filters[{k}] must have zero delay (a central filter), got "
                                 f"delay {f.delay!r} s")

    @property
    def label(self) -> str:
        """The bank's name."""
        return self.name

    def derivatives(self, q: Array, fs: float, max_order: int) -> list[Array]:
        """Apply each filter to ``q`` (``edges="nan"``)."""
        if max_order >= len(self.filters):
            raise ValueError(f"the model needs derivatives up to order {max_order}; this bank "
                             f"has filters up to order {len(self.filters) - 1}")
        out = []
        for f in self.filters[: max_order + 1]:
            if not math.isclose(f.fs, fs, rel_tol=1e-9):
                raise ValueError(f"filter {f.name} is designed for fs={f.fs:g} Hz, data are "
                                 f"at {fs:g} Hz")
            out.append(np.asarray(f.apply(q, axis=0), dtype=float))
        return out


def cutoff_hz(amplitude: Array, f_hz: Array) -> float:
    """Smallest frequency where ``amplitude`` falls to ``amplitude[0] / sqrt(2)`` (linear interp).

    ``f_hz`` must start near 0 Hz (the amplitude there is the reference ``A(0+)``).
    """
    a = np.asarray(amplitude, dtype=float)
    level = a[0] / math.sqrt(2.0)
    below = np.flatnonzero(a <= level)
    if below.size == 0:
        raise ValueError("amplitude never falls below A(0+)/sqrt(2) on the grid")
    i = int(below[0])
    f0, f1, a0, a1 = f_hz[i - 1], f_hz[i], a[i - 1], a[i]
    return float(f0 + (level - a0) * (f1 - f0) / (a1 - a0))


@dataclass(frozen=True)
class TunedJacobi:
    """A central Jacobi differentiator bank tuned to a reference bandwidth.

    Attributes
    ----------
    bank : FilterBank
        The filters, order ``k`` at index ``k``.
    windows_s : tuple of float
        Window length ``T`` (s) of each order.
    cutoffs_hz : tuple of float
        Achieved -3 dB cutoff of the normalized amplitude of each filter (Hz).
    targets_hz : tuple of float
        Target cutoffs (those of the reference differentiator, Hz).
    """

    bank: FilterBank
    windows_s: tuple[float, ...]
    cutoffs_hz: tuple[float, ...]
    targets_hz: tuple[float, ...]


def jacobi_bank(fs: float, *, max_order: int = 2, kappa: float = 2.0, mu: float = 2.0,
                q: int = 2, reference: ButterworthCentralDifference | None = None,
                windows_s: Sequence[float] | None = None) -> TunedJacobi:
    """Central Jacobi differentiators (``rule="exact"``) with the reference's bandwidth.

    For each order ``n = 0..max_order`` the target is the -3 dB cutoff of the normalized
    amplitude (SPEC §5, :meth:`jacobidiff.Filter.cutoff`) of the reference differentiator
    realized digitally (:class:`jacobidiff.ButterworthDifference`, zero phase); the window
    is then tuned by :func:`jacobidiff.design` (even interval count, achieved cutoff
    closest to the target). Give ``windows_s`` to skip the tuning.

    Parameters
    ----------
    fs : float
        Sampling rate, Hz.
    max_order : int
        Highest derivative order.
    kappa, mu : float
        Jacobi weights (future / past end of the window).
    q : int
        Truncation order.
    reference : ButterworthCentralDifference, optional
        Bandwidth reference (default: the benchmark's Butterworth 4 @ 100 Hz).
    windows_s : sequence of float, optional
        Fixed windows (s), one per order ``0..max_order``.
    """
    from jacobidiff import ButterworthDifference, CentralJacobi, design

    fs = check.real("fs", fs, low=0.0, low_open=True)
    max_order = check.integer("max_order", max_order, low=0)
    ref = reference or ButterworthCentralDifference()
    if windows_s is not None and len(windows_s) != max_order + 1:
        raise ValueError(f"windows_s needs {max_order + 1} windows (orders 0..{max_order}), "
                         f"got {len(windows_s)}")
    targets, filters, chosen, achieved = [], [], [], []
    for n in range(max_order + 1):
        target = ButterworthDifference(n, ref.order, ref.cutoff).realize(fs).cutoff()
        fir: FIRFilter
        if windows_s is not None:
            fir = CentralJacobi(order=n, kappa=kappa, mu=mu, q=q, T=float(windows_s[n])).fir(
                fs, rule="exact")
            cut = fir.cutoff()
        else:
            tuned = design(order=n, cutoff=target, fs=fs, kind="central", kappa=kappa, mu=mu,
                           q=q, rule="exact")
            fir, cut = tuned.filter, tuned.cutoff
        targets.append(float(target))
        filters.append(fir)
        chosen.append((fir.ntaps - 1) / fs)
        achieved.append(float(cut))
    label = (f"central Jacobi κ={kappa:g} μ={mu:g} q={q} T="
             + "/".join(f"{T:g}" for T in chosen) + " s")
    return TunedJacobi(bank=FilterBank(tuple(filters), name=label), windows_s=tuple(chosen),
                       cutoffs_hz=tuple(achieved), targets_hz=tuple(targets))


@dataclass(frozen=True)
class IDIMSystem:
    """The decimated IDIM system ``Y = W X`` of one run.

    Attributes
    ----------
    W : ndarray, shape (rows, c)
        Decimated observation matrix.
    Y : ndarray, shape (rows,)
        Decimated force, N.
    first, last : int
        Range of samples (inclusive) used before decimation.
    derivatives : list of ndarray
        The undecimated ``q, q', q''`` estimates on the whole run (NaN at unavailable edges).
    """

    W: Array
    Y: Array
    first: int
    last: int
    derivatives: list[Array] = field(repr=False)


def idim_system(run: EMPSRun, robot: EMPSRigid, differentiator: Differentiation, *,
                skip: int = 49, decimation: int = 10, matlab_compat: bool = True) -> IDIMSystem:
    """Build the decimated IDIM system of ``run``.

    Rows start at sample ``skip`` (0-based; the benchmark keeps from the 50th sample) or
    at the first sample where every derivative is available, whichever is later, and end
    at the last available sample. Every column and the force are then decimated by
    ``decimation`` (:func:`~robid.pipelines.signal_ops.decimate`).
    """
    skip = check.integer("skip", skip, low=0)
    decimation = check.integer("decimation", decimation, low=1)
    derivs = differentiator.derivatives(run.qm, run.fs, 2)
    D = robot.regressor(derivs[0], derivs[1], derivs[2])[:, 0, :]
    ok = np.all(np.isfinite(D), axis=1)
    good = np.flatnonzero(ok)
    if good.size == 0:
        raise ValueError(f"{run.source}: no sample has every derivative estimate (run of "
                         f"{run.n_samples} samples is shorter than the differentiator windows)")
    first, last = max(skip, int(good[0])), int(good[-1])
    if not np.all(ok[first:last + 1]):
        raise ValueError("derivative estimates have NaN inside the run")
    rows = slice(first, last + 1)
    if last + 1 - first < 3 * decimation * 9:
        raise ValueError(f"{run.source}: {last + 1 - first} usable samples are too few to "
                         f"decimate by {decimation}")
    W = decimate(D[rows], decimation, axis=0, matlab_compat=matlab_compat)
    Y = decimate(run.force[rows], decimation, axis=0, matlab_compat=matlab_compat)
    return IDIMSystem(W=W, Y=Y, first=first, last=last, derivatives=derivs)


@dataclass(frozen=True)
class EMPSIdentification:
    """Result of an EMPS identification.

    Attributes
    ----------
    result : LSQResult
        The least-squares result (its ``std`` uses ``||e|| / sqrt(r - c)``, SPEC §10).
    std : ndarray
        Standard deviations with the chosen ``residual_scale``; equal to ``result.std``
        for ``"spec"``, rescaled by ``std(e, ddof=1) / sigma_rho`` for ``"std"``.
    residual_scale : str
        ``"std"`` (the benchmark's) or ``"spec"``.
    system : IDIMSystem
        The solved system.
    robot : EMPSRigid
        The model.
    differentiator : str
        Label of the differentiator used.
    """

    result: LSQResult
    std: Array
    residual_scale: str
    system: IDIMSystem
    robot: EMPSRigid
    differentiator: str

    @property
    def names(self) -> list[str]:
        """Parameter names."""
        return list(self.result.names)

    @property
    def estimates(self) -> Array:
        """Estimates (SI units, see ``robot.parameter_units``)."""
        return self.result.estimates

    @property
    def relative_std_percent(self) -> Array:
        """``100 std / |estimate|`` with the chosen residual scale."""
        return np.asarray(100.0 * self.std / np.abs(self.result.estimates))


def identify(run: EMPSRun, *, robot: EMPSRigid | None = None,
             differentiator: Differentiation | None = None, skip: int = 49,
             decimation: int = 10, matlab_compat: bool = True, method: str = "ols",
             residual_scale: str = "std") -> EMPSIdentification:
    """Identify the rigid EMPS model from one run by IDIM least squares.

    Parameters
    ----------
    run : EMPSRun
        The measured run.
    robot : EMPSRigid, optional
        Model (default: symmetric friction with offset, ``[M, Fv, Fc, OF]``).
    differentiator : Differentiation, optional
        Default: :class:`ButterworthCentralDifference` with the same ``matlab_compat``.
    skip, decimation : int
        First sample kept (0-based) and decimation ratio (benchmark: 49 and 10).
    matlab_compat : bool
        MATLAB ``filtfilt``/``decimate`` conventions (module docstring).
    method : {"ols", "wls", "lsmr"}
        Least-squares method (:func:`robid.lsq.solve`).
    residual_scale : {"std", "spec"}
        Residual scale of the standard deviations: the benchmark's ``std(e)`` or
        ``||e|| / sqrt(r - c)``.

    Examples
    --------
    >>> from robid.datasets import find_emps_file, load_emps
    >>> ident = identify(load_emps(find_emps_file("DATA_EMPS.mat")))  # doctest: +SKIP
    >>> [round(v, 4) for v in ident.estimates]  # doctest: +SKIP
    [95.1089, 203.5034, 20.3935, -3.1648]
    """
    check.choice("residual_scale", residual_scale, RESIDUAL_SCALES)
    robot = robot or EMPSRigid()
    diff = differentiator or ButterworthCentralDifference(matlab_compat=matlab_compat)
    system = idim_system(run, robot, diff, skip=skip, decimation=decimation,
                         matlab_compat=matlab_compat)
    res = solve(system.W, system.Y, robot.parameter_names, method=method,
                units=robot.parameter_units)
    std = res.std
    if residual_scale == "std":
        e = system.Y - system.W @ res.estimates
        std = res.std * (float(np.std(e, ddof=1)) / res.sigma_rho)
    return EMPSIdentification(result=res, std=np.asarray(std), residual_scale=residual_scale,
                              system=system, robot=robot, differentiator=diff.label)


@dataclass(frozen=True)
class CrossTest:
    """Prediction of another run's force with identified parameters.

    Attributes
    ----------
    relative_residual : float
        ``||Y2 - W2 X1|| / ||Y2||`` (fraction) on the decimated system of the second run.
    cond : float
        ``cond(W2)``.
    n_equations : int
        Rows of ``W2``.
    system : IDIMSystem
        The second run's system.
    """

    relative_residual: float
    cond: float
    n_equations: int
    system: IDIMSystem

    @property
    def relative_residual_percent(self) -> float:
        """``100 ||Y2 - W2 X1|| / ||Y2||``."""
        return 100.0 * self.relative_residual


def cross_test(identification: EMPSIdentification, run: EMPSRun,
               differentiator: Differentiation | None = None, *, skip: int = 49,
               decimation: int = 10, matlab_compat: bool = True) -> CrossTest:
    """Predict ``run``'s force with the parameters of ``identification`` (same processing)."""
    diff = differentiator or ButterworthCentralDifference(matlab_compat=matlab_compat)
    system = idim_system(run, identification.robot, diff, skip=skip, decimation=decimation,
                         matlab_compat=matlab_compat)
    e = system.Y - system.W @ identification.estimates
    return CrossTest(relative_residual=float(np.linalg.norm(e) / np.linalg.norm(system.Y)),
                     cond=float(np.linalg.cond(system.W)), n_equations=int(system.Y.size),
                     system=system)
