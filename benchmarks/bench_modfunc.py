"""Speed of modfunc.Bank.integrals (target: <= 50 ms for 33 functions over 5000 samples).

Cases (all with the source's 33-function bank, normalized JMF (2.9), l = 10..20,
k = 0, 1, 2, derivative 2, signal of 5000 samples):

* sliding windows, T = 0.1 s at 100 Hz (11 taps) and at 1 kHz (101 taps, direct path),
  step 1 (every window);
* sliding windows, T = 0.5 s at 1 kHz (501 taps, FFT path), step 1;
* 4 signals at once (q, qd, sign(qd), tau-like), T = 0.1 s at 100 Hz, step 1;
* interval mode, 499 intervals of 0.1 s (step 10 at 100 Hz, the source's decimation);
* interval mode, 500 intervals of 50 distinct lengths at 1 kHz.

Times are the best of ``--repeat`` runs (the taps are recomputed inside every call).
Run: ``.venv/bin/python benchmarks/bench_modfunc.py [--repeat 20]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from modfunc import Bank


def best_ms(fn: Callable[[], object], repeat: int) -> float:
    fn()  # warm up
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * min(times)


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    n = 5000
    results: dict[str, float] = {}

    def signal(fs: float, width: int = 0) -> np.ndarray:
        t = np.arange(n) / fs
        base = np.sin(2 * np.pi * 0.7 * t) + 0.01 * rng.standard_normal(n)
        return base if width == 0 else np.stack([base * (i + 1) for i in range(width)], axis=1)

    cases: list[tuple[str, Callable[[], object]]] = []
    b100 = Bank.normalized_jmf(0.1)
    x100, x1k = signal(100.0), signal(1000.0)
    cases.append(("sliding T=0.1 s @100 Hz (11 taps), step 1",
                  lambda: b100.integrals(x100, 100.0, derivative=2)))
    cases.append(("sliding T=0.1 s @1 kHz (101 taps), step 1",
                  lambda: b100.integrals(x1k, 1000.0, derivative=2)))
    b05 = Bank.normalized_jmf(0.5)
    cases.append(("sliding T=0.5 s @1 kHz (501 taps, FFT), step 1",
                  lambda: b05.integrals(x1k, 1000.0, derivative=2)))
    x4 = signal(100.0, width=4)
    cases.append(("sliding T=0.1 s @100 Hz, 4 signals, step 1",
                  lambda: b100.integrals(x4, 100.0, derivative=2)))
    starts = b100.window_starts(n, 100.0, step=10)
    iv = np.stack([starts, starts + 0.1], axis=1)
    cases.append((f"intervals: {len(iv)} x 0.1 s @100 Hz",
                  lambda: b100.integrals(x100, 100.0, derivative=2, intervals=iv)))
    lengths = 50 + 2 * (np.arange(500) % 50)  # 50 distinct lengths, 50..148 samples
    a = rng.integers(0, n - 200, size=500)
    iv2 = np.stack([a, a + lengths], axis=1) / 1000.0
    cases.append(("intervals: 500, 50 distinct lengths @1 kHz",
                  lambda: b100.integrals(x1k, 1000.0, derivative=2, intervals=iv2)))
    for name, fn in cases:
        results[name] = best_ms(fn, args.repeat)
        print(f"{name:55s} {results[name]:8.2f} ms")
    return results


if __name__ == "__main__":
    main()
