"""Accuracy of differentiators tuned to one cutoff: ours and the peers, in one run.

Run: ``python benchmarks/accuracy_table.py [--quick]``. Writes ``benchmarks/ACCURACY.md``,
the ``accuracy`` section of ``benchmarks/RESULTS.md`` and the table of ``docs/analysis.md``.

Protocol
--------
* Signal ``sin(2 pi 4 t) + sin(2 pi 9 t) + sin(2 pi 15 t)`` at 1 kHz for 2 s, with the two
  noises of the source (§3.2.2: uniform 0.3 + 200 Hz 0.2; §3.3.3: normal 0.2 + 200 Hz 0.2
  + 0.2 Poisson(0.1)); RMSE averaged (root of the mean square) over several noise seeds.
* Every method is tuned, separately for each derivative order, so that its ``-3dB``
  cutoff (``jacobidiff.cutoff``: ``|H| / w^n`` at ``A(0+)/sqrt 2``) is as close as its
  parameter lattice allows to the same target. For black-box peers the response is that
  of their impulse response (they are linear in the interior).
* *interior*: samples at least 0.3 s from both ends (every window complete);
  *whole*: all samples. Jacobi and our Savitzky–Golay filters use ``edges="shrink"``
  (one-sided boundary kernels of the same exactness degree), the Butterworth comparators
  their one-sided differences (2.12) after ``sosfiltfilt``; peers their own end handling.
* Second derivatives of ``pynumdiff`` (first-derivative methods) apply the method twice.
* † ``kappa = mu = 2, q = 20`` (first derivative) and ``kappa = mu = 1, q = 20`` (second)
  were picked by grid searches of the interior RMSE on noise 1 with seeds 0-2 and 1 s
  signals, which the table does not use (its seeds are 1000-1007 and 2000-2007):
  ``kappa = mu`` in {2, 4, 8, 12, 20} x ``q`` in {2, 4, 6, 8, 10}, then ``kappa = mu`` in
  {1, 2, 4, 6} x ``q`` in {10, 12, 14, 16, 20}. A high ``q`` flattens the pass band at a
  fixed cutoff (the window grows to keep the cutoff), so less of the 15 Hz component is
  lost while the noise gain stays comparable.
* Boundary estimates of the Jacobi filters (``edges="shrink"``) are the uniformly
  weighted polynomial fits of the same window and degree (see docs/concepts.md, *Edges*),
  except in the ‡ rows: the † filter with the boundary samples estimated by a shorter
  central Jacobi design at the same cutoff (``FIRFilter.with_edges``), from its complete
  windows where they exist and its own boundary fit in its own edge zone. The shorter
  design (``kappa = mu = 1, q = 4`` for the first derivative, ``kappa = mu = 4, q = 2``
  for the second) was picked by a grid search of the *whole-signal* RMSE on the tuning
  seeds 0-2 (noise 1, 1 s): ``kappa = mu`` in {0, 0.5, 1, 2, 4} x ``q`` in {0, ..., 4}.
"""

from __future__ import annotations

import argparse
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from _report import machine_line, write_section
from scipy import signal

from jacobidiff import (
    ButterworthDifference,
    FIRFilter,
    SavitzkyGolay,
    design,
    match_cutoff,
)

FS = 1000.0
FREQS = (4.0, 9.0, 15.0)
OUT = Path(__file__).with_name("ACCURACY.md")
DOCS = Path(__file__).resolve().parents[1] / "docs" / "analysis.md"
Estimator = Callable[[np.ndarray], np.ndarray]
#: † (kappa = mu, q) per derivative order, from the grid search described in the docstring
TUNED = {1: (2.0, 20), 2: (1.0, 20)}
#: ‡ (kappa = mu, q) of the shorter design that estimates the † filter's boundary samples
TUNED_EDGES = {1: (1.0, 4), 2: (4.0, 2)}


def truth(t: np.ndarray, order: int) -> np.ndarray:
    w = [2 * np.pi * f for f in FREQS]
    return np.asarray(sum(wi ** order * np.sin(wi * t + order * np.pi / 2) for wi in w))


def noise(kind: int, t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    tone = 0.2 * np.sin(2 * np.pi * 200 * t)
    if kind == 1:
        return rng.uniform(-0.3, 0.3, t.size) + tone
    return 0.2 * rng.normal(size=t.size) + tone + 0.2 * rng.poisson(0.1, t.size)


@dataclass
class Method:
    name: str
    params: str
    cutoff: float
    run: Estimator


def impulse_filter(run: Estimator, order: int, length: int = 4001) -> FIRFilter:
    """Effective centred FIR of a linear estimator (its response to a unit impulse)."""
    x = np.zeros(length)
    mid = length // 2
    x[mid] = 1.0
    y = run(x)
    keep = np.flatnonzero(np.abs(y) > 1e-14 * np.max(np.abs(y)))
    lo, hi = keep[0], keep[-1]
    half = max(mid - lo, hi - mid)
    taps = y[mid - half:mid + half + 1][::-1]  # y[i] = sum taps[k] x[i + half - k]
    return FIRFilter(taps, FS, order, 0.0, lead=half, exactness_degree=-1)


def ours(order: int, target: float) -> list[Method]:
    out = []
    for label, kw in (("central Jacobi κ=μ=2 q=2 (exact)", {"kappa": 2.0, "mu": 2.0, "q": 2}),
                      ("central Jacobi κ=μ=1 q=1 (exact)", {"kappa": 1.0, "mu": 1.0, "q": 1}),
                      ("central Jacobi κ=μ=0 q=2 (exact; SG-like)",
                       {"kappa": 0.0, "mu": 0.0, "q": 2}),
                      ("central Jacobi κ=μ=12 q=6 (exact)", {"kappa": 12.0, "mu": 12.0, "q": 6}),
                      (f"central Jacobi κ=μ={TUNED[order][0]:g} q={TUNED[order][1]} (exact)†",
                       {"kappa": TUNED[order][0], "mu": TUNED[order][0], "q": TUNED[order][1]})):
        d = design(order=order, cutoff=target, fs=FS, kind="central", rule="exact", **kw)
        out.append(Method(label, f"T={d.T:g} s", d.cutoff,
                          lambda x, f=d.filter: f.apply(x, edges="shrink")))
    (kt, qt), (ke, qe) = TUNED[order], TUNED_EDGES[order]
    tuned = design(order=order, cutoff=target, fs=FS, kind="central", rule="exact",
                   kappa=kt, mu=kt, q=qt)
    edge = design(order=order, cutoff=target, fs=FS, kind="central", rule="exact",
                  kappa=ke, mu=ke, q=qe)
    nested = tuned.filter.with_edges(edge.filter)
    out.append(Method(f"central Jacobi κ=μ={kt:g} q={qt}, edges by κ=μ={ke:g} q={qe} "
                      "(exact)‡", f"T={tuned.T:g} s / {edge.T:g} s", tuned.cutoff,
                      lambda x, f=nested: f.apply(x, edges="shrink")))
    best = design(order=order, cutoff=target, fs=FS, kind="central", rule="exact",
                  minimize="noise_l2", kappas=(0.0, 0.5, 1.0, 2.0, 4.0), qs=(0, 1, 2, 3))
    dd = best.design
    out.append(Method("central Jacobi, least noise_l2 with cutoff >= target",
                      f"κ=μ={dd.kappa:g} q={dd.q} T={best.T:g} s", best.cutoff,
                      lambda x, f=best.filter: f.apply(x, edges="shrink")))
    bw = match_cutoff(lambda fb: ButterworthDifference(order, 6, fb).realize(FS), target,
                      0.3 * target, min(3 * target, 0.45 * FS))
    out.append(Method("ours: zero-phase Butterworth 6 + central diff",
                      f"f_b={bw.parameter:.3f} Hz", bw.cutoff,
                      lambda x, f=bw.filter: f.apply(x, edges="shrink")))
    po = order + 2

    def sg(wl: float) -> FIRFilter:
        return SavitzkyGolay(order, int(wl), po).realize(FS)

    s = match_cutoff(sg, target, po + 3 + (po % 2), 801, integer_step=2, increasing=False)
    out.append(Method(f"ours: Savitzky-Golay deg {po}", f"window {int(s.parameter)}", s.cutoff,
                      lambda x, f=s.filter: f.apply(x, edges="shrink")))
    return out


def peers(order: int, target: float) -> list[Method]:
    out: list[Method] = []
    po = order + 2

    def scipy_sg(wl: int) -> Estimator:
        return lambda x: signal.savgol_filter(x, wl, po, deriv=order, delta=1 / FS,
                                              mode="interp")

    s = match_cutoff(lambda wl: impulse_filter(scipy_sg(int(wl)), order), target,
                     po + 3 + (po % 2), 801, integer_step=2, increasing=False)
    out.append(Method(f"scipy savgol_filter deg {po} (mode interp)",
                      f"window {int(s.parameter)}", s.cutoff, scipy_sg(int(s.parameter))))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import pynumdiff
    except ImportError:
        return out

    def twice(first: Callable[[np.ndarray], np.ndarray]) -> Estimator:
        return (lambda x: first(first(x))) if order == 2 else first

    def butter(fb: float) -> Estimator:
        def first(x: np.ndarray) -> np.ndarray:
            return np.asarray(pynumdiff.butterdiff(x, 1 / FS, filter_order=6,
                                                   cutoff_freq=fb / (FS / 2))[1])
        return twice(first)

    b = match_cutoff(lambda fb: impulse_filter(butter(fb), order), target, 0.3 * target,
                     min(3 * target, 0.45 * FS))
    out.append(Method("pynumdiff butterdiff (order 6)" + (", applied twice" if order == 2 else ""),
                      f"f_b={b.parameter:.3f} Hz", b.cutoff, butter(b.parameter)))

    def savgol(wl: int) -> Estimator:
        def first(x: np.ndarray) -> np.ndarray:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return np.asarray(pynumdiff.savgoldiff(x, 1 / FS, degree=3, window_size=wl,
                                                       smoothing_win=max(3, wl // 2 | 1))[1])
        return twice(first)

    g = match_cutoff(lambda wl: impulse_filter(savgol(int(wl)), order), target, 7, 801,
                     integer_step=2, increasing=False)
    out.append(Method("pynumdiff savgoldiff deg 3, gaussian window/2"
                      + (", applied twice" if order == 2 else ""),
                      f"window {int(g.parameter)}", g.cutoff, savgol(int(g.parameter))))
    return out


def evaluate(methods: list[Method], order: int, kind: int, seeds: int,
             duration: float) -> list[tuple[float, float]]:
    t = np.arange(int(duration * FS) + 1) / FS
    x0 = truth(t, 0)
    want = truth(t, order)
    inner = (t >= 0.3) & (t <= t[-1] - 0.3)
    sums = np.zeros((len(methods), 2))
    for seed in range(seeds):
        rng = np.random.default_rng(1000 * kind + seed)
        x = x0 + noise(kind, t, rng)
        for i, m in enumerate(methods):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                e = m.run(x) - want
            sums[i, 0] += np.mean(e[inner] ** 2)
            sums[i, 1] += np.mean(e ** 2)
    return [(math.sqrt(a / seeds), math.sqrt(b / seeds)) for a, b in sums]


def table(target: float, seeds: int, duration: float) -> str:
    lines = []
    for kind, title in ((1, "uniform 0.3 + 200 Hz 0.2 (§3.2.2)"),
                        (2, "normal 0.2 + 200 Hz 0.2 + Poisson 0.2 (§3.3.3)")):
        lines += [f"### Noise {kind}: {title}", "",
                  "| order | method | parameters | cutoff (Hz) | RMSE interior | RMSE whole |",
                  "|---|---|---|---|---|---|"]
        for order in (1, 2):
            methods = ours(order, target) + peers(order, target)
            res = evaluate(methods, order, kind, seeds, duration)
            best_int = min(r[0] for r in res)
            best_whole = min(r[1] for r in res)
            for m, (ri, rw) in zip(methods, res, strict=True):
                bi = "**" if ri == best_int else ""
                bw = "**" if rw == best_whole else ""
                lines.append(f"| {order} | {m.name} | {m.params} | {m.cutoff:.2f} | "
                             f"{bi}{ri:.4g}{bi} | {bw}{rw:.4g}{bw} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="one seed, 1 s signals")
    parser.add_argument("--cutoff", type=float, default=25.0, help="target cutoff in Hz")
    args = parser.parse_args()
    seeds, duration = (1, 1.0) if args.quick else (8, 2.0)
    body = "\n".join([
        "## Accuracy at a common cutoff (issue 3)", "",
        f"Target `-3dB` cutoff {args.cutoff:g} Hz at 1 kHz, {seeds} noise seed(s), "
        f"{duration:g} s signals; best value of each column in bold.", "",
        machine_line(("numpy", "scipy", "pynumdiff")), "",
        table(args.cutoff, seeds, duration)])
    OUT.write_text("# Differentiator accuracy (generated by benchmarks/accuracy_table.py)\n\n"
                   + (__doc__ or "").split("Protocol", 1)[1].replace("--------", "## Protocol", 1)
                   + "\n" + body + "\n")
    write_section("accuracy", body)
    if DOCS.exists():
        begin, end = "<!-- BEGIN accuracy -->", "<!-- END accuracy -->"
        text = DOCS.read_text()
        if begin in text and end in text:
            head, rest = text.split(begin, 1)
            DOCS.write_text(head + begin + "\n" + body.split("\n", 2)[2].strip() + "\n" + end
                            + rest.split(end, 1)[1])
    print(body)


if __name__ == "__main__":
    main()
