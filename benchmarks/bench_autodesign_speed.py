"""Speed of the automatic design (issue 12: <= 50 ms typical, <= 200 ms worst, fs <= 10 kHz).

``python benchmarks/bench_autodesign_speed.py [--quick]`` times ``design()`` with every
parameter free on several requests, side by side in one run:

* **warm**: median of repeated calls (the per-family profiles cached, as in a session that
  designs more than one filter);
* **cold**: median over calls after clearing every cache of the search (the first design of
  a process for that kind and order);
* the baseline: the widened search of the previous tuner, every ``kappa = mu`` of the grid
  and ``q <= 24`` tuned to the cutoff one by one (``design(..., kappa=k, mu=k, q=q)``), on
  the source's request only (it takes seconds).

The load average is printed with the numbers: the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _report import machine_line, median_time, write_section

from jacobidiff import autodesign, design, designs, discretization, rejection
from jacobidiff.spectra import estimate_spectra


def _clear_caches() -> None:
    autodesign.clear_profile_cache()
    for fn in (autodesign._stack, autodesign._degree,
               designs.optimal_xi, discretization._log_end_mean, rejection.legendre_design,
               rejection._derivative_matrix):
        fn.cache_clear()


def _source_models() -> tuple[object, object]:
    from figures.chapter3 import noise_causal, signal_and_derivatives

    t = np.arange(0, 5, 1e-3)
    x, _, _ = signal_and_derivatives(t)
    return estimate_spectra(x + noise_causal(t, np.random.default_rng(1)), 1000.0, 20.0)


def cases() -> list[tuple[str, dict[str, object]]]:
    sig, noi = _source_models()
    return [
        ("central n=1, 20 Hz @ 1 kHz (source §3.2.2)", dict(order=1, cutoff=20.0, fs=1000.0,
                                                             kind="central")),
        ("same, Welch models of the record", dict(order=1, cutoff=20.0, fs=1000.0,
                                                  kind="central", signal=sig, noise=noi)),
        ("causal n=1, 20 Hz @ 1 kHz", dict(order=1, cutoff=20.0, fs=1000.0, kind="causal")),
        ("causal n=2, 100 Hz @ 10 kHz, max_delay 2 ms",
         dict(order=2, cutoff=100.0, fs=10000.0, kind="causal", max_delay=0.002)),
        ("central n=2, 5 Hz @ 100 Hz, 400 samples",
         dict(order=2, cutoff=5.0, fs=100.0, kind="central", samples=400)),
        ("causal n=2, 5 Hz @ 100 Hz, 400 samples",
         dict(order=2, cutoff=5.0, fs=100.0, kind="causal", samples=400)),
        ("central n=1, 20 Hz @ 1 kHz, reject 50 Hz",
         dict(order=1, cutoff=20.0, fs=1000.0, kind="central", reject=[50.0])),
        ("central n=1, 29.75 Hz @ 100 Hz", dict(order=1, cutoff=29.75, fs=100.0,
                                                kind="central")),
        ("central n=0, 5 Hz @ 10 kHz (long window)", dict(order=0, cutoff=5.0, fs=10000.0,
                                                          kind="central")),
    ]


def _cold(call: Callable[[], object], repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        _clear_caches()
        start = time.perf_counter()
        call()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def old_widened_search() -> float:
    """The previous tuner's widened search on the source's request (one run, seconds)."""
    start = time.perf_counter()
    for k in autodesign.KAPPAS:
        for q in range(25):
            design(1, 20.0, 1000.0, kind="central", kappa=k, mu=k, q=q)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions, no record")
    args = parser.parse_args(argv)
    warm_repeat, cold_repeat = (3, 1) if args.quick else (9, 3)
    warnings.simplefilter("ignore", autodesign.DesignRelaxedWarning)
    rows = []
    for label, kw in cases():
        def call(kw: dict[str, object] = kw) -> object:
            return design(**kw)  # type: ignore[arg-type]

        cold = _cold(call, cold_repeat)
        warm = median_time(call, repeat=warm_repeat, warmup=1)
        d = call()
        rows.append((label, warm, cold, d.N + 1))  # type: ignore[attr-defined]
    base = None if args.quick else old_widened_search()
    load = os.getloadavg()
    lines = ["| request | warm (ms) | cold (ms) | taps |", "|---|---:|---:|---:|"]
    lines += [f"| {label} | {w * 1e3:.1f} | {c * 1e3:.1f} | {n} |" for label, w, c, n in rows]
    warm_all = [w for _, w, _, _ in rows]
    summary = (f"Median of the warm medians {statistics.median(warm_all) * 1e3:.1f} ms, "
               f"worst warm {max(warm_all) * 1e3:.1f} ms, worst cold "
               f"{max(c for _, _, c, _ in rows) * 1e3:.1f} ms.")
    if base is not None:
        summary += (f" The previous tuner's widened search (6 κ = μ × q ≤ 24, each tuned to the "
                    f"cutoff) on the first request: {base:.2f} s, "
                    f"{base / rows[0][1]:.0f}× the warm automatic design.")
    text = "\n".join(lines) + "\n\n" + summary
    print(text)
    print(f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}")
    if not args.quick:
        body = ("## Automatic design (`python benchmarks/bench_autodesign_speed.py`)\n\n"
                f"Machine: {machine_line()}; load average during the run {load[0]:.1f} "
                "(shared machine: wall times are inflated accordingly).\n\n"
                "`design()` with every parameter free; warm = median of repeated calls with "
                "the per-family profiles cached, cold = after clearing every cache of the "
                "search.\n\n" + text)
        write_section("autodesign_speed", body)


if __name__ == "__main__":
    main()
