"""A 1000-seed ``table-2.1`` Monte-Carlo in this process and on 1 and 2 dask workers.

Run: ``python benchmarks/bench_montecarlo.py`` (writes the ``montecarlo`` section of
RESULTS.md; ``--no-write`` only prints; ``--seeds N`` for another count). The study's
noise-free 1R simulation (20 s at 1 kHz) is computed once in this process and sent to the
workers once per block; each seed is one task (30 dB noise on q and tau, MF (2.10) and
IDIM identifications). The seeds are split in blocks and the serial, 1-worker and
2-worker runs take turns block by block, so that a shared machine's changing load weighs
on all three alike. Timed: the trials only (each cluster is started before its block and
closed after it, the simulation is cached).
Checked: the samples of the three runs are bit-identical (and, for up to 50 seeds, equal to
``robid.montecarlo.run``). The load average is recorded because the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from _report import machine_line, write_section

from robid.executor import open_executor
from robid.montecarlo import run, run_trials, spawn_seeds
from robid.reproduce import STUDIES


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--no-write", action="store_true", help="print only")
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=4,
                    help="the seeds in this many blocks, the three runs interleaved block by "
                         "block (a shared machine's load then weighs on all three alike)")
    args = ap.parse_args(argv)
    study = STUDIES["table-2.1"]
    trials = study.trials(False)
    t0 = time.perf_counter()
    trials.setup()  # the cached noise-free simulation
    t_setup = time.perf_counter() - t0
    seeds = spawn_seeds(2015, args.seeds)
    blocks = [list(b) for b in np.array_split(np.array(seeds, dtype=object), args.rounds)]
    load0 = os.getloadavg()
    times = {"serial": 0.0, "1 worker": 0.0, "2 workers": 0.0}
    parts: dict[str, list[np.ndarray]] = {k: [] for k in times}
    # one cluster open at a time (two clients in one process race in distributed's client)
    for block in blocks:
        for key, scheduler, n in (("serial", "serial", None), ("1 worker", "local", 1),
                                  ("2 workers", "local", 2)):
            with open_executor(scheduler, n_workers=n) as ex:
                t0 = time.perf_counter()
                parts[key].append(run_trials(trials, block, ex))
                times[key] += time.perf_counter() - t0
    load1 = os.getloadavg()
    samples = {k: np.concatenate(v) for k, v in parts.items()}
    reference = run(study, seeds=args.seeds, root_seed=2015, scheduler="serial").samples \
        if args.seeds <= 50 else samples["serial"]
    identical = all(np.array_equal(v, reference) for v in samples.values())
    speedup = times["1 worker"] / times["2 workers"]
    lines = [f"{args.seeds} seeds from SeedSequence(2015), table-2.1 (1R, 20 s at 1 kHz, 30 dB, "
             f"MF + IDIM per seed), {args.rounds} interleaved blocks; setup (noise-free "
             f"simulation, once): {t_setup:.2f} s",
             f"{'run':<12s}{'wall s':>9s}{'ms/seed':>9s}"]
    for k, t in times.items():
        lines.append(f"{k:<12s}{t:9.2f}{1000 * t / args.seeds:9.2f}")
    lines.append(f"speed-up 2 workers vs 1 worker: {speedup:.2f}x; vs serial: "
                 f"{times['serial'] / times['2 workers']:.2f}x")
    lines.append(f"samples bit-identical across the three runs: {identical}")
    lines.append(f"load average (1, 5, 15 min) before: {', '.join(f'{v:.2f}' for v in load0)}"
                 f"; after: {', '.join(f'{v:.2f}' for v in load1)} (2 cores)")
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("montecarlo", "## Monte-Carlo on dask.distributed "
                      "(`python benchmarks/bench_montecarlo.py`)\n\n"
                      f"Machine: {machine_line(('numpy', 'scipy', 'dask', 'distributed'))}."
                      f"\n\n```\n{text}\n```")


if __name__ == "__main__":
    main()
