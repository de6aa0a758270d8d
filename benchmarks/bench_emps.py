"""Speed of the EMPS pipelines on the benchmark runs (24841 samples at 1 kHz).

Run from the repository root (needs the EMPS files, see docs/emps.md)::

    .venv/bin/python benchmarks/bench_emps.py [--repeat 5]

Reports the median wall-clock time (s) of:

* ``load``: reading ``DATA_EMPS.mat`` with validation;
* ``reference``: the benchmark's IDIM-OLS (filter, differences, decimation, OLS);
* ``jacobi_bank``: tuning the three central Jacobi differentiators to the reference
  bandwidth (``jacobidiff.design``);
* ``jacobi_idim``: IDIM-OLS with the tuned Jacobi bank;
* ``mf_power``: the MF + power model (11 functions, 2480 intervals);
* ``simulation``: closed-loop re-simulation of one run (10 substeps per sample);
* ``flexible``: the motor-position-only flexible model (4th derivatives).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robid.datasets import find_emps_file, load_emps
from robid.pipelines.emps import identify, jacobi_bank
from robid.pipelines.emps_flexible import identify_motor_only, tuned_jacobi_filters
from robid.pipelines.emps_models import EMPSStudy
from robid.pipelines.emps_simulation import simulate_closed_loop


def _median(fn: Callable[[], object], repeat: int) -> float:
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    path = find_emps_file("DATA_EMPS.mat")
    run = load_emps(path)
    bank = jacobi_bank(run.fs).bank
    X = identify(run).estimates
    flex = tuned_jacobi_filters(run.fs)
    cases: dict[str, Callable[[], object]] = {
        "load": lambda: load_emps(path),
        "reference": lambda: identify(run),
        "jacobi_bank": lambda: jacobi_bank(run.fs),
        "jacobi_idim": lambda: identify(run, differentiator=bank),
        "mf_power": lambda: EMPSStudy("mf-power", "butterworth").fit(run),
        "simulation": lambda: simulate_closed_loop(run, X),
        "flexible": lambda: identify_motor_only(run, flex),
    }
    for name, fn in cases.items():
        print(f"{name:<12} {_median(fn, args.repeat):8.4f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
