"""Speed of the analysis layer: tuning a window, continuous response, cutoff, bounds.

Run: ``python benchmarks/bench_analysis.py`` (writes the ``analysis`` section of
RESULTS.md). Targets from issue 3: ``design`` <= 20 ms per single-window design and the
continuous-kernel response <= 10 ms for 1000 frequencies. AlgDiff's continuous response
(mpmath ``hyp1f1``) is timed side by side when it is installed.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from _report import machine_line, median_time, write_section

from jacobidiff import CausalJacobi, CentralJacobi, design
from jacobidiff.bounds import continuous_bounds
from jacobidiff.continuous import continuous_complex


def bench_design(repeat: int) -> list[str]:
    rows = []
    cases = [(0, "causal", 100.0, 8.0), (2, "causal", 1000.0, 25.0), (2, "central", 100.0, 8.0),
             (4, "central", 1000.0, 40.0), (2, "causal", 10000.0, 25.0)]
    for order, kind, fs, fc in cases:
        def run(order: int = order, kind: str = kind, fs: float = fs, fc: float = fc) -> None:
            design(order=order, cutoff=fc, fs=fs, kind=kind, kappa=2.0, mu=2.0, q=2)  # type: ignore[arg-type]

        first = median_time(run, repeat=1, warmup=0)  # includes the per-family cache fill
        t = median_time(run, repeat=repeat)
        d = design(order=order, cutoff=fc, fs=fs, kind=kind, kappa=2.0, mu=2.0, q=2)  # type: ignore[arg-type]
        rows.append(f"| design n={order} {kind} fs={fs:g} Hz -> {fc:g} Hz (N={d.N}) | "
                    f"{t * 1e3:.2f} | first call {first * 1e3:.2f} | target <= 20 |")
    return rows


def bench_continuous(repeat: int) -> list[str]:
    rows = []
    cases = [("causal n=2 κ=μ=2 q=1 T=0.054 s", CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1,
                                                             T=0.054)),
             ("central n=2 κ=μ=12 q=6 T=0.21 s", CentralJacobi(order=2, kappa=12.0, mu=12.0, q=6,
                                                               T=0.21))]
    f = np.linspace(0.0, 500.0, 1000)
    for label, d in cases:
        t = median_time(lambda d=d: continuous_complex(d, f), repeat=repeat)
        tb = median_time(lambda d=d: continuous_bounds(d), repeat=max(3, repeat // 3))
        rows.append(f"| continuous response, {label}, 1000 freqs 0-500 Hz | {t * 1e3:.2f} | "
                    f"continuous bounds {tb * 1e3:.1f} | target <= 10 |")
    try:
        from AlgDiff.algebraicDifferentiator import AlgebraicDifferentiator
    except ImportError:
        rows.append("| AlgDiff get_ampAndPhaseFilter | not installed | | |")
        return rows
    ad = AlgebraicDifferentiator(ts=0.001, alpha=4.0, beta=4.0, N=1, T=0.054, display=False)
    w = 2 * np.pi * np.linspace(1.0, 500.0, 20)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        ta = median_time(lambda: ad.get_ampAndPhaseFilter(w), repeat=1, warmup=0)
    d = cases[0][1]
    ours = median_time(lambda: continuous_complex(d, w / (2 * np.pi)), repeat=repeat)
    rows.append(f"| AlgDiff get_ampAndPhaseFilter (mpmath hyp1f1), same causal kernel, 20 freqs | "
                f"{ta * 1e3:.1f} | ours on the same 20: {ours * 1e3:.3f} ({ta / ours:.0f}x faster) "
                "| |")
    return rows


def bench_cutoff(repeat: int) -> list[str]:
    rows = []
    for label, filt in (
            ("causal n=2 T=0.054 s @1 kHz, 55 taps",
             CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054).fir(1000.0, "exact")),
            ("central n=2 κ=μ=12 q=6 T=0.21 s @1 kHz, 211 taps",
             CentralJacobi(order=2, kappa=12.0, mu=12.0, q=6, T=0.21).fir(1000.0, "exact")),
            ("causal n=1 T=1 s @10 kHz, 10001 taps",
             CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=1.0).fir(10000.0, "exact"))):
        t = median_time(filt.cutoff, repeat=repeat)
        tb = median_time(filt.error_bounds, repeat=repeat)
        fr = median_time(lambda filt=filt: filt.frequency_response(np.linspace(0, 500, 1000)),
                         repeat=max(3, repeat // 3))
        rows.append(f"| {label} | cutoff {t * 1e3:.2f} | error_bounds {tb * 1e3:.3f} | "
                    f"frequency_response(1000) {fr * 1e3:.2f} |")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    repeat = 3 if args.quick else 15
    lines = ["## Analysis layer (issue 3)", "", machine_line(("numpy", "scipy")), "",
             "Median wall time in ms.", "",
             "| case | ms | notes | target (ms) |", "|---|---|---|---|",
             *bench_design(repeat), *bench_continuous(repeat), "",
             "| filter | | | |", "|---|---|---|---|", *bench_cutoff(repeat)]
    body = "\n".join(lines)
    write_section("analysis", body)
    print(body)


if __name__ == "__main__":
    main()
