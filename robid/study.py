"""Reproducible studies and their one registry, below both the offline and online studies.

A study module builds :class:`Study` objects and :func:`register` s them;
:mod:`robid.reproduce` imports the study modules (``robid.studies.offline``,
``robid.online.studies``) and exposes :func:`registered` as ``STUDIES``. A noisy study
also carries :class:`SeededRuns`: its experiment as :class:`~robid.montecarlo.Trials`
(one task per noise seed), so ``reproduce`` and :func:`robid.montecarlo.run` repeat it
through the same executor.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from .executor import Executor
    from .montecarlo import Trials


@dataclass(frozen=True)
class SeededRuns:
    """The noise-seed part of a study.

    Attributes
    ----------
    trials : callable
        ``trials(quick) -> Trials``: the experiment, one task per seed.
    default_seeds : callable
        ``default_seeds(quick) -> list[SeedSequence]``: the seeds of the published study
        (``SeedSequence(s)`` draws what ``default_rng(s)`` draws).
    summarize : callable, optional
        ``summarize(trials, samples, quick) -> dict``: the study's result from the samples
        ``(seeds, groups, quantities)``. ``None``: the study's result is not a seed
        aggregate (it runs :attr:`Study.runner`); only Monte-Carlo runs use the trials.
    """

    trials: Callable[[bool], Trials]
    default_seeds: Callable[[bool], list[np.random.SeedSequence]]
    summarize: Callable[[Trials, NDArray[np.float64], bool], dict[str, Any]] | None = None


@dataclass(frozen=True)
class Study:
    """A reproducible study: ``run(quick)`` returns data, ``render(result)`` a table."""

    name: str
    description: str
    runner: Callable[[bool], dict[str, Any]] | None
    renderer: Callable[[dict[str, Any]], str]
    seeded: SeededRuns | None = None

    def __post_init__(self) -> None:
        if self.runner is None and (self.seeded is None or self.seeded.summarize is None):
            raise ValueError(f"study {self.name!r} needs a runner or seeded runs that "
                             f"summarize")

    @property
    def noisy(self) -> bool:
        """Whether the study repeats over noise seeds (Monte-Carlo capable)."""
        return self.seeded is not None

    def trials(self, quick: bool = False) -> Trials:
        """The seeded experiment of a noisy study, for :func:`robid.montecarlo.run`."""
        if self.seeded is None:
            raise ValueError(f"study {self.name!r} has no noise seeds; Monte-Carlo runs "
                             f"apply to the noisy studies")
        return self.seeded.trials(bool(quick))

    def run(self, quick: bool = False, *, executor: Executor | None = None,
            seeds: Sequence[np.random.SeedSequence] | None = None,
            progress: Callable[[int], None] | None = None) -> dict[str, Any]:
        """Run the study (``quick``: reduced version) and return a JSON-serialisable dict.

        ``executor`` runs the noise seeds of a noisy study (default: this process);
        ``seeds`` replaces the study's own seeds (e.g. :func:`robid.montecarlo.spawn_seeds`).
        """
        quick = bool(quick)
        s = self.seeded
        if s is not None and s.summarize is not None:
            from .montecarlo import run_trials

            trials = s.trials(quick)
            use = s.default_seeds(quick) if seeds is None else list(seeds)
            out = s.summarize(trials, run_trials(trials, use, executor, progress=progress),
                              quick)
        else:
            if seeds is not None:
                raise ValueError(f"study {self.name!r} runs one fixed experiment; seeds "
                                 f"apply to its Monte-Carlo runs (robid montecarlo)")
            assert self.runner is not None
            out = self.runner(quick)
        return {"study": self.name, "description": self.description, "quick": quick, **out}

    def render(self, result: dict[str, Any]) -> str:
        """Readable text tables of a :meth:`run` result."""
        return self.renderer(result)


_REGISTRY: dict[str, Study] = {}


def register(study: Study) -> Study:
    """Add ``study`` to the registry (a name registers once) and return it."""
    if study.name in _REGISTRY and _REGISTRY[study.name] is not study:
        raise ValueError(f"a study named {study.name!r} is already registered")
    _REGISTRY[study.name] = study
    return study


def registered() -> dict[str, Study]:
    """Name -> study of every registered study, in registration order."""
    return dict(_REGISTRY)


__all__ = ["SeededRuns", "Study", "register", "registered"]
