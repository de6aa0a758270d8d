"""Monte-Carlo runs over noise seeds: any noisy study, or a model x differentiator x noise grid.

A noisy experiment is a :class:`Trials`: a ``setup()`` computed once (e.g. the
noise-free simulation) and a ``trial(context, seed)`` that adds noise drawn from
``numpy.random.default_rng(seed)`` and returns the estimates of every *group* (a model,
a differentiator, a noise level ...) for every *quantity* (the parameters, and possibly
diagnostics). :func:`run` spawns the seeds with ``numpy.random.SeedSequence(root_seed)
.spawn(n)`` (SPEC §13), runs one task per seed through an :class:`~robid.executor.Executor`
(in this process, a local cluster or an existing one) and returns a
:class:`MonteCarloSummary`. Each trial depends on its seed only, so the samples are
bit-identical whatever runs them.

Examples
--------
A 3-seed grid of IDIM with Butterworth filters on a short 1R run, in this process:

>>> s = run(Grid(robot="1r", models=("idim",), differentiators=("butterworth",),
...              snr_db=(30.0,), duration=6.0), seeds=3, root_seed=1)
>>> s.samples.shape                       # seeds x groups x parameters
(3, 1, 3)
>>> s.groups, s.quantities
(('idim/butterworth/30dB',), ('ZZ', 'Fv', 'Fc'))
>>> bool(abs(s.mean()[0, 0] - 3.0) < 0.1)  # ZZ = 3 kg m^2 (2 s left after trimming)
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .executor import Executor, check_scheduler, open_executor

if TYPE_CHECKING:
    from .models import FilterSet

#: Quantiles of the summary table.
QUANTILES: tuple[float, ...] = (0.05, 0.5, 0.95)
#: Most seeds of one run.
MAX_SEEDS = 10**6


@dataclass(frozen=True)
class Trials:
    """Seeded repetitions of one noisy experiment.

    Attributes
    ----------
    name : str
        What is repeated (a study name, or ``"grid"``).
    groups : tuple of str
        Row labels of one trial's result (e.g. ``"MF"``, ``"IDIM"``).
    quantities : tuple of str
        Column labels of one trial's result (the parameters first).
    truth : tuple of float
        True value of each quantity, ``nan`` where there is none.
    setup : callable
        ``setup() -> context``, computed once per run (in the calling process).
    trial : callable
        ``trial(context, seed) -> array (len(groups), len(quantities))``, a pure function
        of the seed (a :class:`numpy.random.SeedSequence`). Must be picklable (a
        module-level function or a :func:`functools.partial` of one) to run on a cluster.
    """

    name: str
    groups: tuple[str, ...]
    quantities: tuple[str, ...]
    truth: tuple[float, ...]
    setup: Callable[[], Any]
    trial: Callable[[Any, np.random.SeedSequence], NDArray[np.float64]]

    def __post_init__(self) -> None:
        if len(self.truth) != len(self.quantities):
            raise ValueError(f"truth has {len(self.truth)} values for "
                             f"{len(self.quantities)} quantities")


class HasTrials(Protocol):
    """Anything :func:`run` repeats: a noisy :class:`~robid.study.Study`, a :class:`Grid`."""

    def trials(self, quick: bool = False) -> Trials:
        """The seeded experiment (``quick``: the reduced version)."""
        ...


def spawn_seeds(root_seed: int, n: int) -> list[np.random.SeedSequence]:
    """``numpy.random.SeedSequence(root_seed).spawn(n)``, with the domain checked.

    Examples
    --------
    >>> [s.spawn_key for s in spawn_seeds(7, 3)]
    [(0,), (1,), (2,)]
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_SEEDS:
        raise ValueError(f"seeds must be an integer in [1, {MAX_SEEDS}], got {n!r}")
    if (isinstance(root_seed, bool) or not isinstance(root_seed, (int, np.integer))
            or root_seed < 0):
        raise ValueError(f"root_seed must be a non-negative integer, got {root_seed!r}")
    return np.random.SeedSequence(int(root_seed)).spawn(int(n))


def _checked_trial(trials: Trials, context: Any, seed: np.random.SeedSequence
                   ) -> NDArray[np.float64]:
    out = np.asarray(trials.trial(context, seed), dtype=float)
    shape = (len(trials.groups), len(trials.quantities))
    if out.shape != shape:
        raise ValueError(f"trial of {trials.name} returned shape {out.shape}, expected {shape}")
    return out


def run_trials(trials: Trials, seeds: Sequence[np.random.SeedSequence],
               executor: Executor | None = None, *,
               progress: Callable[[int], None] | None = None) -> NDArray[np.float64]:
    """Samples ``(len(seeds), len(groups), len(quantities))``: one trial per seed.

    ``executor``: default :class:`~robid.executor.SerialExecutor`. ``progress(k)`` is
    called as tasks finish.
    """
    from functools import partial

    from .executor import SerialExecutor

    ex = executor if executor is not None else SerialExecutor()
    context = trials.setup()
    out = ex.map(partial(_checked_trial, trials), context, list(seeds), progress=progress)
    return np.stack(out) if out else np.empty((0, len(trials.groups), len(trials.quantities)))


@dataclass(frozen=True, eq=False)
class MonteCarloSummary:
    """The samples of a Monte-Carlo run and their statistics.

    Attributes
    ----------
    name : str
        The study (or ``"grid"``).
    groups, quantities : tuple of str
        Axes 1 and 2 of ``samples``.
    truth : ndarray, shape (quantities,)
        True values (``nan``: none).
    samples : ndarray, shape (seeds, groups, quantities)
        One row per seed, in the order of the spawned seeds.
    root_seed : int
        ``SeedSequence(root_seed).spawn(seeds)`` gave the seeds.
    quick : bool
        Whether the reduced experiment ran.
    scheduler : str
        What ran the trials (not part of the numbers).
    quantiles : tuple of float
        Quantiles of :meth:`rows` and :meth:`table`.
    """

    name: str
    groups: tuple[str, ...]
    quantities: tuple[str, ...]
    truth: NDArray[np.float64]
    samples: NDArray[np.float64]
    root_seed: int
    quick: bool = False
    scheduler: str = "serial"
    quantiles: tuple[float, ...] = field(default=QUANTILES)

    @property
    def n_seeds(self) -> int:
        """Number of trials."""
        return int(self.samples.shape[0])

    def mean(self) -> NDArray[np.float64]:
        """Mean over seeds, ``(groups, quantities)``."""
        return np.asarray(self.samples.mean(axis=0))

    def std(self) -> NDArray[np.float64]:
        """Sample standard deviation over seeds (``ddof=1``; 0 for one seed)."""
        if self.n_seeds < 2:
            return np.zeros(self.samples.shape[1:])
        return np.asarray(self.samples.std(axis=0, ddof=1))

    def quantile(self, p: float) -> NDArray[np.float64]:
        """Quantile ``p`` in ``[0, 1]`` over seeds (linear interpolation)."""
        if not 0.0 <= p <= 1.0:
            raise ValueError(f"quantile p must be in [0, 1], got {p!r}")
        return np.asarray(np.quantile(self.samples, p, axis=0))

    def rows(self) -> list[dict[str, Any]]:
        """One row per group and quantity: true, mean, std, quantiles, bias in %."""
        mean, std = self.mean(), self.std()
        qs = {p: self.quantile(p) for p in self.quantiles}
        out = []
        for g, group in enumerate(self.groups):
            for k, name in enumerate(self.quantities):
                x = float(self.truth[k])
                row: dict[str, Any] = {
                    "group": group, "quantity": name,
                    "true": x if math.isfinite(x) else None,
                    "mean": float(mean[g, k]), "std": float(std[g, k]),
                    "quantiles": {f"{p:g}": float(q[g, k]) for p, q in qs.items()},
                    "bias_percent": (float(100.0 * (mean[g, k] - x) / x)
                                     if math.isfinite(x) and x != 0 else None)}
                out.append(row)
        return out

    def table(self) -> str:
        """The summary as a readable text table."""
        qh = "".join(f"{'q' + format(p, 'g'):>12s}" for p in self.quantiles)
        lines = [f"{self.name}: {self.n_seeds} seeds from SeedSequence({self.root_seed}), "
                 f"{self.scheduler}" + (" (quick)" if self.quick else ""),
                 f"{'group':28s} {'quantity':14s}{'true':>10s}{'mean':>12s}{'std':>11s}{qh}"
                 f"{'bias %':>9s}"]
        for r in self.rows():
            true = f"{r['true']:10.4g}" if r["true"] is not None else f"{'-':>10s}"
            bias = f"{r['bias_percent']:9.3f}" if r["bias_percent"] is not None else f"{'-':>9s}"
            qv = "".join(f"{v:12.6g}" for v in r["quantiles"].values())
            lines.append(f"{r['group']:28s} {r['quantity']:14s}{true}{r['mean']:12.6g}"
                         f"{r['std']:11.4g}{qv}{bias}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable: the run, the summary rows and every sample."""
        return {"name": self.name, "n_seeds": self.n_seeds, "root_seed": self.root_seed,
                "seeds": f"numpy.random.SeedSequence({self.root_seed}).spawn({self.n_seeds})",
                "quick": self.quick, "scheduler": self.scheduler,
                "groups": list(self.groups), "quantities": list(self.quantities),
                "summary": self.rows(), "samples": self.samples.tolist()}

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON."""
        return json.dumps(self.to_dict(), indent=indent)


def run(study_or_grid: HasTrials, *, seeds: int = 100, root_seed: int = 0,
        scheduler: str | Executor = "serial", quick: bool = False,
        n_workers: int | None = None,
        progress: Callable[[int], None] | None = None) -> MonteCarloSummary:
    """Monte-Carlo over ``seeds`` noise seeds spawned from ``root_seed``.

    Parameters
    ----------
    study_or_grid : Study or Grid
        A noisy study of the registry (``noisy-4.2-4.3``, ``table-2.1``, ``payload-4r``,
        ``didim``) or a :class:`Grid`: anything with ``trials(quick) -> Trials``.
    seeds : int
        Number of trials, in ``[1, 10**6]``.
    root_seed : int
        Root of ``numpy.random.SeedSequence(root_seed).spawn(seeds)``.
    scheduler : {"serial", "local"}, ``"tcp://HOST:PORT"`` or Executor
        Where the trials run (:func:`robid.executor.open_executor`); an open executor is
        used as is. The samples do not depend on it.
    quick : bool
        The study's reduced experiment (shorter data).
    n_workers : int, optional
        Workers of a ``local`` cluster (default: the CPUs available).
    progress : callable, optional
        ``progress(k)``: ``k`` more trials finished.

    Returns
    -------
    MonteCarloSummary
    """
    seed_list = spawn_seeds(root_seed, seeds)
    trials = study_or_grid.trials(bool(quick))
    if isinstance(scheduler, str):
        check_scheduler(scheduler)
        with open_executor(scheduler, n_workers=n_workers) as ex:
            samples = run_trials(trials, seed_list, ex, progress=progress)
            label = ex.label
    else:
        samples = run_trials(trials, seed_list, scheduler, progress=progress)
        label = scheduler.label
    return MonteCarloSummary(trials.name, trials.groups, trials.quantities,
                             np.asarray(trials.truth, dtype=float), samples, int(root_seed),
                             bool(quick), label)


# --------------------------------------------------------------------------------------
# the general grid

GRID_ROBOTS: tuple[str, ...] = ("1r", "pendulum", "2r", "emps")
GRID_MODELS: tuple[str, ...] = ("idim", "energy", "power", "mf-power")
GRID_DIFFERENTIATORS: tuple[str, ...] = ("butterworth", "jacobi")


@dataclass(frozen=True)
class Grid:
    """Every identification model x differentiator x noise level, on one simulated robot.

    The robot (with its reference parameters) tracks rest-to-rest quintics through random
    via-points (one every 2 s, ``trajectory_seed``) under the computed-torque PID of
    Appendix A.4 (``w = 10`` rad/s), sampled at ``fs``; each trial adds white Gaussian
    noise at every ``snr_db`` (amplitude SNR, on ``q`` and ``tau``, all levels drawn from
    the trial's generator in order) and identifies with every model and differentiator.

    Differentiators, tuned to ``cutoff`` (default ``fs / 20``): ``butterworth`` — a
    zero-phase Butterworth of order 4 per pass + central differences; ``jacobi`` — central
    Jacobi ``kappa = mu = 2``, ``q = 2``, exact taps, tuned to the cutoff (as
    ``robid identify``). ``mf-power`` uses the normalized JMF ``l = 10..20``,
    ``k = 0, 1, 2`` on 0.5 s and 1 s intervals; decimation 10 and 2 s trimmed at both ends.

    Parameters
    ----------
    robot : {"1r", "pendulum", "2r", "emps"}
    models : tuple of {"idim", "energy", "power", "mf-power"}
    differentiators : tuple of {"butterworth", "jacobi"}
    snr_db : tuple of float
        Noise levels in dB, finite.
    duration : float
        Seconds of data, in ``[4, 3600]``; ``quick`` halves it (at least 4 s).
    fs : float
        Sampling rate in Hz, in ``[10, 10**5]``.
    cutoff : float, optional
        Filter cutoff in Hz, in ``(0, fs / 4]``.
    trajectory_seed : int
        Seed of the via-points (the reference, not the noise).
    """

    robot: str = "2r"
    models: tuple[str, ...] = ("idim", "power")
    differentiators: tuple[str, ...] = GRID_DIFFERENTIATORS
    snr_db: tuple[float, ...] = (30.0,)
    duration: float = 20.0
    fs: float = 100.0
    cutoff: float | None = None
    trajectory_seed: int = 0

    def __post_init__(self) -> None:
        if self.robot not in GRID_ROBOTS:
            raise ValueError(f"robot must be one of {', '.join(GRID_ROBOTS)}, got "
                             f"{self.robot!r}")
        for name, values, allowed in (("models", self.models, GRID_MODELS),
                                      ("differentiators", self.differentiators,
                                       GRID_DIFFERENTIATORS)):
            if not values or any(v not in allowed for v in values) or \
                    len(set(values)) != len(values):
                raise ValueError(f"{name} must be distinct values among "
                                 f"{', '.join(allowed)}, got {values!r}")
        if not self.snr_db or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                      and -60.0 <= v <= 200.0 for v in self.snr_db):
            raise ValueError(f"snr_db must be finite noise levels in [-60, 200] dB, got "
                             f"{self.snr_db!r}")
        if not (isinstance(self.fs, (int, float)) and 10.0 <= self.fs <= 1e5):
            raise ValueError(f"fs must be a sampling rate in [10, 1e5] Hz, got {self.fs!r}")
        if not (isinstance(self.duration, (int, float)) and 4.0 <= self.duration <= 3600.0):
            raise ValueError(f"duration must be in [4, 3600] s, got {self.duration!r}")
        if self.cutoff is not None and not (isinstance(self.cutoff, (int, float))
                                            and 0.0 < self.cutoff <= self.fs / 4):
            raise ValueError(f"cutoff must be in (0, fs/4] = (0, {self.fs / 4:g}] Hz, got "
                             f"{self.cutoff!r}")

    @property
    def groups(self) -> tuple[str, ...]:
        """``"model/differentiator/SNRdB"`` for every cell, models outermost."""
        return tuple(f"{m}/{d}/{s:g}dB" for m in self.models for d in self.differentiators
                     for s in self.snr_db)

    def trials(self, quick: bool = False) -> Trials:
        """The seeded experiment (``quick``: half the duration, at least 4 s)."""
        from functools import partial

        robot = _grid_robot(self.robot)
        return Trials("grid", self.groups, tuple(robot.parameter_names),
                      tuple(float(v) for v in robot.reference_parameters),
                      partial(_grid_setup, self, bool(quick)), _grid_trial)


def _grid_robot(name: str) -> Any:
    from . import robots

    return {"1r": robots.OneR, "pendulum": robots.Pendulum, "2r": robots.TwoR,
            "emps": robots.EMPSRigid}[name]()


@dataclass(frozen=True)
class _GridContext:
    grid: Grid
    clean: Any
    filters: dict[str, FilterSet]
    bank: Any


def _grid_setup(grid: Grid, quick: bool) -> _GridContext:
    from jacobidiff import ButterworthDifference, design
    from modfunc import Bank

    from .models import FilterSet
    from .simulate import ComputedTorquePID, simulate
    from .trajectories import QuinticViaPoints

    robot = _grid_robot(grid.robot)
    X = robot.reference_parameters
    duration = max(4.0, grid.duration / 2) if quick else float(grid.duration)
    amp = 0.1 if grid.robot == "emps" else math.pi
    traj = QuinticViaPoints.random(max(2, round(duration / 2.0) + 1), robot.n_joints,
                                   duration, low=-amp, high=amp, seed=grid.trajectory_seed)
    clean = simulate(robot, X, traj, fs=grid.fs,
                     controller=ComputedTorquePID.from_poles(robot, X, w=10.0, xi=0.8))
    cutoff = grid.cutoff if grid.cutoff is not None else grid.fs / 20.0
    filters: dict[str, FilterSet] = {}
    for d in grid.differentiators:
        if d == "butterworth":
            filters[d] = FilterSet(*(ButterworthDifference(n, 4, cutoff).realize(grid.fs)
                                     for n in (0, 1, 2)))
        else:
            filters[d] = FilterSet(*(design(n, cutoff, grid.fs, kind="central", kappa=2.0,
                                            mu=2.0, q=2, rule="exact").filter
                                     for n in (0, 1, 2)))
    bank = Bank.normalized_jmf(1.0) if "mf-power" in grid.models else None
    return _GridContext(grid, clean, filters, bank)


def _grid_trial(ctx: _GridContext, seed: np.random.SeedSequence) -> NDArray[np.float64]:
    from .identify import identify

    grid = ctx.grid
    robot = _grid_robot(grid.robot)
    rng = np.random.default_rng(seed)
    noisy = {s: ctx.clean.with_noise(s, kind="amplitude", seed=rng) for s in grid.snr_db}
    out = []
    for m in grid.models:
        for d in grid.differentiators:
            for s in grid.snr_db:
                intervals = [0.5, 1.0] if m == "mf-power" else None
                res = identify(noisy[s], robot, m, filters=ctx.filters[d],
                               bank=ctx.bank if m == "mf-power" else None,
                               decimation=10, intervals=intervals, trim=2.0)
                out.append(res.estimates)
    return np.array(out)


__all__ = ["Grid", "HasTrials", "MonteCarloSummary", "Trials", "run", "run_trials",
           "spawn_seeds"]
