"""``differentiate`` of a larger-than-memory dask record: peak memory and throughput per core.

``python benchmarks/bench_differentiate_dask.py`` (8 channels x 2e8 samples, 12.8 GB of
float64, generated lazily; several minutes) or ``--samples 20000000`` for a quick run. It
prints a Markdown table (nothing is written to RESULTS.md).

Each measurement runs in a fresh subprocess reporting its wall and CPU time
(``time.process_time``, all threads) and peak resident memory (VmHWM):

* ``differentiate (call)``: ``jacobidiff.differentiate(x, fs)`` on the lazy record, the band
  and noise estimated from its excerpt, the design made for the whole length; no filtering;
* ``differentiate (compute)``: the result ``.y`` reduced to one sum of squares per channel
  (``einsum``, so nothing is kept), threaded scheduler, 1 and 2 workers;
* ``numpy``: the same filter's in-memory ``apply(..., edges="shrink")`` on an
  ``(8, memory_samples)`` array (median of 3 after a warm-up), the per-core baseline.

The record: one stored block of a 4 Hz sine (a whole number of periods) plus standard normal
noise of 0.05, repeated with a per-block gain (cheap on purpose: the benchmark measures the
differentiation, not a generator). Rate 1 kHz, chunks of 1 channel x 2 000 000 samples.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
FS = 1000.0
CHUNK = 2_000_000


def _peak_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return float(line.split()[1]) / 1024.0
    return float("nan")


def _lazy_record(channels: int, samples: int) -> Any:
    import dask.array as da

    i = np.arange(CHUNK)
    base = np.sin(2 * np.pi * 4 * i / FS) + 0.05 * np.random.default_rng(0).standard_normal(
        CHUNK)

    def block(block_info: Any = None) -> np.ndarray:
        (c0, _), (s0, s1) = block_info[None]["array-location"]
        return (base[: s1 - s0] * (1.0 + 1e-3 * (c0 + s0 // CHUNK)))[None, :]

    time_chunks = (CHUNK,) * (samples // CHUNK) + ((samples % CHUNK,) if samples % CHUNK
                                                   else ())
    return da.map_blocks(block, chunks=((1,) * channels, time_chunks), dtype=float,
                         meta=np.empty((0, 0)))


def run_child(kind: str, channels: int, samples: int, memory_samples: int,
              workers: int) -> dict[str, Any]:
    import dask
    import dask.array as da

    from jacobidiff import differentiate

    x = _lazy_record(channels, samples)
    start, start_cpu = time.perf_counter(), time.process_time()
    d = differentiate(x, FS, 1, axis=1)
    out: dict[str, Any] = {"call_s": time.perf_counter() - start,
                           "call_cpu_s": time.process_time() - start_cpu,
                           "cutoff_hz": d.cutoff, "ntaps": d.filter.ntaps,
                           "lazy": type(d.y).__module__.startswith("dask")}
    if kind == "compute":
        total = da.einsum("ij,ij->i", d.y, d.y)
        with dask.config.set(scheduler="threads", num_workers=workers):
            start, start_cpu = time.perf_counter(), time.process_time()
            value = total.compute()
            out["seconds"] = time.perf_counter() - start
            out["cpu_seconds"] = time.process_time() - start_cpu
        if not np.all(np.isfinite(value)):
            raise RuntimeError("non-finite result")
        out["samples"] = float(channels * samples)
    elif kind == "numpy":
        xs = np.random.default_rng(1).standard_normal((channels, memory_samples))
        d.filter.apply(xs[:, : memory_samples // 8], axis=1, edges="shrink")
        times, cpu = [], []
        for _ in range(3):
            start, start_cpu = time.perf_counter(), time.process_time()
            d.filter.apply(xs, axis=1, edges="shrink")
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        out.update(seconds=float(np.median(times)), cpu_seconds=float(np.median(cpu)),
                   samples=float(xs.size))
    out["peak_mb"] = _peak_mb()
    return out


def _child(args: list[str]) -> dict[str, Any]:
    done = subprocess.run([sys.executable, __file__, *args], capture_output=True, text=True,
                          check=True, cwd=HERE.parent)
    return dict(json.loads(done.stdout.strip().splitlines()[-1]))


def main() -> int:
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("--channels", type=int, default=8)
    p.add_argument("--samples", type=int, default=200_000_000)
    p.add_argument("--memory-samples", type=int, default=1 << 23)
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    p.add_argument("--child", choices=["call", "compute", "numpy"], help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.child is not None:
        print(json.dumps(run_child(a.child, a.channels, a.samples, a.memory_samples,
                                   a.workers[0])))
        return 0
    common = ["--channels", str(a.channels), "--samples", str(a.samples),
              "--memory-samples", str(a.memory_samples)]
    load = os.getloadavg()[0]
    call = _child([*common, "--child", "call"])
    numpy_run = _child([*common, "--child", "numpy"])
    base = numpy_run["samples"] / numpy_run["cpu_seconds"]
    lines = [f"load average {load:.1f}; band {call['cutoff_hz']:.3f} Hz, "
             f"{call['ntaps']} taps, result lazy: {call['lazy']}", "",
             "| run | wall (s) | CPU (s) | Msamples per CPU s | vs numpy per CPU s "
             "| peak RSS (MB) |", "|---|---:|---:|---:|---:|---:|",
             f"| differentiate (call: excerpt, band, design) | {call['call_s']:.1f} | "
             f"{call['call_cpu_s']:.1f} | | | {call['peak_mb']:.0f} |",
             f"| numpy filter.apply, {a.channels} x {a.memory_samples} | "
             f"{numpy_run['seconds']:.1f} | {numpy_run['cpu_seconds']:.1f} | "
             f"{base / 1e6:.1f} | 1 | {numpy_run['peak_mb']:.0f} |"]
    for w in a.workers:
        r = _child([*common, "--child", "compute", "--workers", str(w)])
        rate = r["samples"] / r["cpu_seconds"]
        lines.append(f"| differentiate + compute, {a.channels} x {a.samples}, {w} worker(s) | "
                     f"{r['seconds']:.1f} | {r['cpu_seconds']:.1f} | {rate / 1e6:.1f} | "
                     f"{rate / base:.2f} | {r['peak_mb']:.0f} |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
