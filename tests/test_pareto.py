"""pareto(): the non-dominated designs, their figures checked independently, and the plot."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import CausalJacobi, CentralJacobi, ParetoFront, pareto
from jacobidiff.pareto import ParetoPoint, non_dominated
from jacobidiff.plotting import pareto_plot


@pytest.fixture(scope="module")
def central() -> ParetoFront:
    return pareto(1, 20.0, 1000.0, "central", kappas=(0.0, 1.0, 2.0, 4.0), qs=(0, 1, 2, 4, 8))


@pytest.fixture(scope="module")
def causal() -> ParetoFront:
    return pareto(1, 20.0, 1000.0, "causal", kappas=(0.0, 2.0), qs=(0, 1, 2))


def _dominates(a: ParetoPoint, b: ParetoPoint) -> bool:
    oa, ob = a.objectives(), b.objectives()
    return all(x <= y for x, y in zip(oa, ob, strict=True)) and oa != ob


def test_table_is_exactly_the_non_dominated_set(central: ParetoFront,
                                                causal: ParetoFront) -> None:
    for front in (central, causal):
        table = set(front.table)
        assert table <= set(front.candidates)
        for p in front.candidates:
            dominated = any(_dominates(o, p) for o in front.candidates)
            assert dominated == (p not in table)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 1), st.floats(0, 80),
                          st.integers(2, 400)), min_size=1, max_size=25))
def test_non_dominated_against_brute_force(rows: list[tuple[float, float, float, int]]) -> None:
    points = [ParetoPoint("causal", 0.0, 0.0, i, 0.0, n - 1, n, 1.0, d, g, g, a)
              for i, (g, d, a, n) in enumerate(rows)]
    kept = non_dominated(points)
    want = [p for p in points if not any(_dominates(o, p) for o in points)]
    assert kept == want


def test_each_row_is_the_design_it_names(central: ParetoFront, causal: ParetoFront) -> None:
    for front in (central, causal):
        for p in front.table[:4]:
            cls = CentralJacobi if p.kind == "central" else CausalJacobi
            f = cls(order=1, kappa=p.kappa, mu=p.mu, q=p.q, N=p.N).fir(1000.0, "exact")
            assert f.ntaps == p.ntaps
            assert math.sqrt(float(np.sum(f.taps ** 2))) == pytest.approx(p.noise_l2, rel=1e-9)
            assert float(np.sum(np.abs(f.taps))) == pytest.approx(p.noise_l1, rel=1e-9)
            assert f.delay == pytest.approx(p.delay, abs=1e-12)
            assert f.cutoff() == pytest.approx(p.cutoff, rel=1e-6)
            # attenuation: brute force on a dense grid of the direct sum over the taps
            grid = np.linspace(front.stopband, 500.0, 20001)
            k = np.arange(f.ntaps)
            amp = np.abs(np.exp(-2j * np.pi * np.outer(grid, k) / 1000.0) @ f.taps)
            worst = float(np.max(amp / (2 * np.pi * grid)))
            assert p.attenuation == pytest.approx(-20 * math.log10(worst), abs=0.01)


def test_cutoffs_delays_and_windows(central: ParetoFront, causal: ParetoFront) -> None:
    for p in central.candidates:
        assert abs(p.cutoff - 20.0) < 0.05 * 20.0
        assert p.delay == 0.0 and p.N % 2 == 0 and p.kappa == p.mu
    assert {(p.kappa, p.mu) for p in causal.candidates} >= {(0.0, 2.0), (2.0, 0.0)}
    for p in causal.candidates:
        assert p.delay == pytest.approx(p.xi * p.N / 1000.0)
    # the table is sorted by noise gain and has the quietest and the shortest designs
    gains = [p.noise_l2 for p in central.table]
    assert gains == sorted(gains)
    assert min(p.noise_l2 for p in central.candidates) == gains[0]
    assert min(p.ntaps for p in central.candidates) == min(p.ntaps for p in central.table)


def test_samples_limit_the_window() -> None:
    front = pareto(1, 20.0, 1000.0, "central", kappas=(1.0, 2.0), qs=(1, 4, 8), samples=120)
    assert front.candidates and all(p.ntaps <= 120 for p in front.candidates)
    with pytest.raises(ValueError, match="within 10 samples"):
        pareto(1, 20.0, 1000.0, "central", kappas=(2.0,), qs=(8,), samples=10)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"order": -1}, "order"),
    ({"cutoff": 0.0}, "cutoff"),
    ({"cutoff": 600.0}, "cutoff"),
    ({"fs": 0.0}, "fs"),
    ({"kind": "both"}, "kind"),
    ({"stopband": 10.0}, "stopband"),
    ({"kappas": (-1.0,)}, "kappas"),
    ({"qs": (-1,)}, "qs"),
    ({"qs": ()}, "must not be empty"),
])
def test_bad_input(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"order": 1, "cutoff": 20.0, "fs": 1000.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        pareto(**args)  # type: ignore[arg-type]


def test_plot(central: ParetoFront, causal: ParetoFront) -> None:
    import matplotlib.pyplot as plt

    for front in (central, causal):
        fig, ax = pareto_plot(front)
        assert len(ax.collections) == 2
        plt.close(fig)
    fig, ax = plt.subplots()
    assert pareto_plot(central, ax=ax)[1] is ax
    plt.close(fig)
    with pytest.raises(TypeError, match="ParetoFront"):
        pareto_plot([1, 2])  # type: ignore[arg-type]
