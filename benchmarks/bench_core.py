"""Speed of the jacobidiff core, side by side with scipy, numpy and AlgDiff in one run.

Run: ``python benchmarks/bench_core.py`` (writes the ``core`` section of RESULTS.md).
AlgDiff is optional (``pip install -e '.[benchmarks]'``).
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from _report import machine_line, median_time, write_section
from scipy import signal

from jacobidiff import CausalJacobi, FIRFilter


def _scipy_best(x: np.ndarray, h: np.ndarray) -> tuple[str, float]:
    """Fastest of scipy's ways to get the same causal output."""
    candidates = {
        "signal.convolve(direct)": lambda: signal.convolve(x, h, mode="valid", method="direct"),
        "signal.convolve(fft)": lambda: signal.convolve(x, h, mode="valid", method="fft"),
        "signal.oaconvolve": lambda: signal.oaconvolve(x, h, mode="valid"),
        "signal.lfilter": lambda: signal.lfilter(h, 1.0, x),
    }
    timed = {name: median_time(fn, repeat=7) for name, fn in candidates.items()}
    best = min(timed, key=lambda k: timed[k])
    return best, timed[best]


def bench_apply(ntaps: int, length: int) -> list[str]:
    rng = np.random.default_rng(0)
    x = rng.standard_normal(length)
    d = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=2, N=ntaps - 1)
    f = d.fir(1000.0, rule="exact")
    ours = median_time(lambda: f.apply(x), repeat=9)
    oa = median_time(lambda: signal.oaconvolve(x, f.taps, mode="valid"), repeat=9)
    npc = median_time(lambda: np.convolve(x, f.taps, mode="valid"), repeat=5)
    best_name, best = _scipy_best(x, f.taps)
    rows = [f"| apply, {ntaps} taps, {length:.0e} samples | {ours * 1e3:.2f} | "
            f"oaconvolve {oa * 1e3:.2f} ({ours / oa:.2f}x) | np.convolve {npc * 1e3:.2f} "
            f"({ours / npc:.2f}x) | best scipy: {best_name} {best * 1e3:.2f} "
            f"({ours / best:.2f}x) |"]
    try:
        from AlgDiff.algebraicDifferentiator import AlgebraicDifferentiator
    except ImportError:
        rows.append(f"| AlgDiff estimateDer, {ntaps} taps | not installed | | | |")
        return rows
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        alg = AlgebraicDifferentiator(ts=1e-3, alpha=3.0, beta=3.0, N=2, T=(ntaps - 1) * 1e-3,
                                      display=False, corr=False)
        alg.discretize(1, method="trapezoidal")
        t_alg = median_time(lambda: alg.estimateDer(1, x, method="trapezoidal", conv="valid"),
                            repeat=5)
    rows.append(f"| AlgDiff estimateDer, {ntaps} taps, {length:.0e} samples | "
                f"{t_alg * 1e3:.2f} | AlgDiff / ours = {t_alg / ours:.2f} (above 1: we are "
                "faster) | | |")
    return rows


def bench_taps() -> list[str]:
    rows = []
    for rule in ("trapezoidal", "simpson", "midpoint", "exact", "product"):
        d = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=5, N=10_000)
        t = median_time(lambda d=d, rule=rule: d.fir(1.0, rule=rule), repeat=15)
        rows.append(f"| taps N=1e4, q=5, n=2, rule={rule} | {t * 1e3:.2f} | | | |")
    return rows


def bench_stream() -> list[str]:
    x = np.random.default_rng(1).standard_normal(100_000)
    f: FIRFilter = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, N=100).fir(1000.0, "exact")

    def run() -> None:
        s = f.stream()
        for chunk in np.split(x, 100):
            s.push(chunk)

    t = median_time(run, repeat=7)
    return [f"| stream, 101 taps, 100 chunks of 1000 | {t * 1e3:.2f} | "
            f"{t / 100 * 1e6:.1f} µs per push | | |"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller signals (smoke test)")
    args = parser.parse_args()
    length = 100_000 if args.quick else 1_000_000
    rows = ["| case | ours (ms) | vs | vs | vs |", "|---|---|---|---|---|"]
    for ntaps in (31, 101, 1001):
        rows += bench_apply(ntaps, length)
    rows += bench_taps() + bench_stream()
    body = "\n".join([
        "## jacobidiff core (`python benchmarks/bench_core.py`)",
        "",
        f"Machine: {machine_line(('numpy', 'scipy', 'AlgDiff'))}. Medians of repeated runs;",
        "ratios are ours / theirs (below 1: we are faster).",
        "",
        *rows,
    ])
    if args.quick:
        print(body)
    else:
        write_section("core", body)
        print(body)


if __name__ == "__main__":
    main()
