"""Speed of robid: the full Tables 4.2 + 4.3 study and the MF + power system build.

Run from the repository root::

    .venv/bin/python benchmarks/bench_robid.py [--repeat 3]

Reports (wall-clock seconds, best of ``--repeat``):

* ``simulate``: the §4.1 closed-loop simulation (5000 samples at 100 Hz, RK4);
* ``tables``: Tables 4.2 + 4.3 (12 identifications) on that data; ``study`` = both
  (goal < 10 s);
* ``mf_build``: building the MF + power system from 5000 samples with 33 modulating
  functions on 500 intervals (goal: well under 1 s).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robid import reproduce
from robid.models.mf_power import mf_power_system
from robid.robots import TwoR


def _best(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    def sim() -> None:
        reproduce.two_r_data.cache_clear()
        reproduce.two_r_data(False)

    def tables() -> None:
        reproduce.STUDIES["table-4.2"].run()
        reproduce.STUDIES["table-4.3"].run()

    t_sim = _best(sim, args.repeat)
    reproduce.two_r_data(False)  # cached for the table timing
    t_tab = _best(tables, args.repeat)

    data = reproduce.two_r_data(False)
    filters = reproduce.butterworth_filters()
    bank = reproduce.source_bank(smf=False)  # 33 functions
    holder = {}

    def build() -> None:
        holder["s"] = mf_power_system(data, TwoR(), filters, bank, intervals=0.1, step=0.1)

    t_mf = _best(build, args.repeat)
    n_int = holder["s"].n_equations // len(bank)
    out = {"simulate_s": t_sim, "tables_s": t_tab, "study_s": t_sim + t_tab,
           "mf_build_s": t_mf, "mf_samples": int(data.t.size), "mf_functions": len(bank),
           "mf_intervals": int(n_int)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
