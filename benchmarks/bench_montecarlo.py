"""A 1000-seed ``table-2.1`` Monte-Carlo in this process and on 1 and 2 dask workers.

Run: ``python benchmarks/bench_montecarlo.py`` (writes the ``montecarlo`` section of
RESULTS.md; ``--no-write`` only prints; ``--seeds N`` for another count). The study's
noise-free 1R simulation (20 s at 1 kHz) is computed once in this process and sent to the
workers once; each seed is one task (30 dB noise on q and tau, MF (2.10) and IDIM
identifications). Timed: the trials only (clusters already started, the simulation
cached), one run each, serial first. Checked: the samples of the three runs are
bit-identical. The load average is recorded because the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from _report import machine_line, write_section

from robid.executor import open_executor
from robid.montecarlo import run
from robid.reproduce import STUDIES


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--no-write", action="store_true", help="print only")
    ap.add_argument("--seeds", type=int, default=1000)
    args = ap.parse_args(argv)
    study = STUDIES["table-2.1"]
    t0 = time.perf_counter()
    study.trials(False).setup()  # the cached noise-free simulation
    t_setup = time.perf_counter() - t0
    load0 = os.getloadavg()
    times: dict[str, float] = {}
    samples: dict[str, np.ndarray] = {}
    t0 = time.perf_counter()
    samples["serial"] = run(study, seeds=args.seeds, root_seed=2015).samples
    times["serial"] = time.perf_counter() - t0
    for n in (1, 2):
        with open_executor("local", n_workers=n) as ex:
            t0 = time.perf_counter()
            samples[f"{n} worker(s)"] = run(study, seeds=args.seeds, root_seed=2015,
                                            scheduler=ex).samples
            times[f"{n} worker(s)"] = time.perf_counter() - t0
    load1 = os.getloadavg()
    identical = all(np.array_equal(s, samples["serial"]) for s in samples.values())
    speedup = times["1 worker(s)"] / times["2 worker(s)"]
    lines = [f"{args.seeds} seeds from SeedSequence(2015), table-2.1 (1R, 20 s at 1 kHz, 30 dB, "
             f"MF + IDIM per seed); setup (noise-free simulation, once): {t_setup:.2f} s",
             f"{'run':<14s}{'wall s':>9s}{'ms/seed':>9s}"]
    for k, t in times.items():
        lines.append(f"{k:<14s}{t:9.2f}{1000 * t / args.seeds:9.2f}")
    lines.append(f"speed-up 2 workers vs 1 worker: {speedup:.2f}x; vs serial: "
                 f"{times['serial'] / times['2 worker(s)']:.2f}x")
    lines.append(f"samples bit-identical across the three runs: {identical}")
    lines.append(f"load average (1, 5, 15 min) before: {', '.join(f'{v:.2f}' for v in load0)}"
                 f"; after: {', '.join(f'{v:.2f}' for v in load1)}")
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("montecarlo", "## Monte-Carlo on dask.distributed "
                      "(`python benchmarks/bench_montecarlo.py`)\n\n"
                      f"Machine: {machine_line(('numpy', 'scipy', 'dask', 'distributed'))}."
                      f"\n\n```\n{text}\n```")


if __name__ == "__main__":
    main()
