"""Differentiating larger-than-memory records with dask: peak memory and throughput per core.

``python benchmarks/bench_chunked.py`` (full size: 8 channels x 2e8 samples, 12.8 GB of
float64, generated lazily; several minutes) or ``--samples 20000000`` for a quick run;
``--record`` writes the section of benchmarks/RESULTS.md.

Each measurement runs in a fresh subprocess that reports its wall time and its peak resident
memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``):

* ``numpy``: the in-memory path, ``FIRFilter.apply`` on an ``(8, memory_samples)`` array
  (median of 3 runs after a warm-up), one core, run before and after the dask runs (the
  baseline is their mean: the machine may be shared);
* ``generate``: the lazy generator and the reduction alone (no filter), for reference;
* ``dask``: the same filter on the lazily generated ``(channels, samples)`` dask array
  (chunks of one channel x ``chunk`` samples), ``edges="shrink"``, reduced to one sum of
  squares per channel (``einsum``) so that nothing is kept, on the threaded scheduler
  with 1 and with 2 workers.

The generator is cheap on purpose (one stored block of standard normal noise, scaled and
offset per block): the benchmark measures the chunked filtering, not a random generator.
Throughput per core is samples per CPU second of the process (``time.process_time``, all
threads): on a shared machine the wall time also counts other processes' use of the cores,
the CPU time does not. The filter is the central Jacobi
differentiator of order 1 tuned to 25 Hz at 1 kHz (kappa = mu = 2, q = 2).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _filter():  # type: ignore[no-untyped-def]
    from jacobidiff import design

    return design(order=1, cutoff=25.0, fs=1000.0, kind="central", kappa=2.0, mu=2.0,
                  q=2).filter


def _peak_mb() -> float:
    """Peak resident memory of this process (VmHWM; ``ru_maxrss`` survives ``exec``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return float(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _lazy_record(channels: int, samples: int, chunk: int):  # type: ignore[no-untyped-def]
    import dask.array as da

    base = np.random.default_rng(0).standard_normal(chunk)

    def block(block_info=None):  # type: ignore[no-untyped-def]
        (c0, _), (s0, s1) = block_info[None]["array-location"]
        i = c0 * 1000 + s0 // chunk
        return (base[: s1 - s0] * (1.0 + 1e-3 * i) + i)[None, :]

    time_chunks = (chunk,) * (samples // chunk) + ((samples % chunk,) if samples % chunk else ())
    return da.map_blocks(block, chunks=((1,) * channels, time_chunks), dtype=float,
                         meta=np.empty((0, 0)))


def run_numpy(channels: int, samples: int) -> dict[str, float]:
    f = _filter()
    x = np.random.default_rng(1).standard_normal((channels, samples))
    f.apply(x[:, : samples // 8], axis=1, edges="shrink")
    times, cpu = [], []
    for _ in range(3):
        start, start_cpu = time.perf_counter(), time.process_time()
        f.apply(x, axis=1, edges="shrink")
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return {"seconds": float(np.median(times)), "cpu_seconds": float(np.median(cpu)),
            "samples": float(x.size), "workers": 1}


def run_dask(channels: int, samples: int, chunk: int, workers: int,
             filtered: bool = True) -> dict[str, float]:
    import dask
    import dask.array as da

    x = _lazy_record(channels, samples, chunk)
    y = _filter().apply(x, axis=1, edges="shrink") if filtered else x
    total = da.einsum("ij,ij->i", y, y)
    with dask.config.set(scheduler="threads", num_workers=workers):
        start, start_cpu = time.perf_counter(), time.process_time()
        value = total.compute()
        seconds = time.perf_counter() - start
        cpu_seconds = time.process_time() - start_cpu
    if not np.all(np.isfinite(value)):
        raise RuntimeError("non-finite result")
    return {"seconds": seconds, "cpu_seconds": cpu_seconds,
            "samples": float(channels * samples), "workers": workers}


def check_equal(channels: int, samples: int, chunk: int) -> float:
    """Largest |dask - numpy| / max|numpy| on a record that fits in memory."""
    import dask

    f = _filter()
    x = _lazy_record(channels, samples, chunk)
    with dask.config.set(scheduler="threads"):
        xs = x.compute()
        got = f.apply(x, axis=1, edges="shrink").compute()
    want = f.apply(xs, axis=1, edges="shrink")
    return float(np.max(np.abs(got - want)) / np.max(np.abs(want)))


#: glibc keeps freed blocks up to 32 MB for reuse instead of returning them to the kernel:
#: a fresh block costs a page fault per 4 kB, which on this VM is a large part of a pass.
MALLOC_ENV = {"MALLOC_MMAP_THRESHOLD_": str(32 << 20), "MALLOC_TRIM_THRESHOLD_": str(4 << 30)}


def _child(args: list[str], malloc_default: bool) -> dict[str, float]:
    env = dict(os.environ, **({} if malloc_default else MALLOC_ENV))
    out = subprocess.run([sys.executable, __file__, *args], capture_output=True, text=True,
                         check=True, cwd=HERE.parent, env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--channels", type=int, default=8)
    p.add_argument("--samples", type=int, default=200_000_000)
    p.add_argument("--chunk", type=int, default=1 << 21)
    p.add_argument("--memory-samples", type=int, default=1 << 23,
                   help="samples per channel of the in-memory numpy baseline")
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    p.add_argument("--record", action="store_true", help="write the RESULTS.md section")
    p.add_argument("--malloc-default", action="store_true",
                   help="run without the MALLOC_* settings (see MALLOC_ENV)")
    p.add_argument("--child", choices=["numpy", "dask", "generate"], help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.child == "numpy":
        result = run_numpy(a.channels, a.memory_samples)
    elif a.child is not None:
        result = run_dask(a.channels, a.samples, a.chunk, a.workers[0],
                          filtered=a.child == "dask")
    if a.child is not None:
        result["peak_mb"] = _peak_mb()
        print(json.dumps(result))
        return 0

    from _report import machine_line, write_section

    f = _filter()
    common = ["--channels", str(a.channels), "--samples", str(a.samples), "--chunk",
              str(a.chunk), "--memory-samples", str(a.memory_samples)]
    md = a.malloc_default
    load = os.getloadavg()[0]
    rows = []
    before = _child([*common, "--child", "numpy"], md)
    rows.append(("numpy in memory (before)", f"{a.channels} x {a.memory_samples}", before))
    gen = _child([*common, "--child", "generate", "--workers", str(max(a.workers))], md)
    rows.append(("generator + reduction only", f"{a.channels} x {a.samples}", gen))
    for w in a.workers:
        rows.append((f"dask, {w} worker{'s' if w > 1 else ''}", f"{a.channels} x {a.samples}",
                     _child([*common, "--child", "dask", "--workers", str(w)], md)))
    after = _child([*common, "--child", "numpy"], md)
    rows.append(("numpy in memory (after)", f"{a.channels} x {a.memory_samples}", after))
    # per core = per CPU second of the process (all its threads): on a shared machine the
    # wall time also counts the other processes' share of the cores
    base_rate = (before["samples"] / before["cpu_seconds"]
                 + after["samples"] / after["cpu_seconds"]) / 2
    error = check_equal(a.channels, min(a.samples, 4 * a.chunk + 12345), a.chunk)
    lines = ["| run | shape | wall (s) | CPU (s) | Msamples/s (wall) | Msamples per CPU s "
             "| vs numpy per CPU s | peak RSS (MB) |", "|---|---|---:|---:|---:|---:|---:|---:|"]
    for name, shape, r in rows:
        per_core = r["samples"] / r["cpu_seconds"]
        lines.append(f"| {name} | {shape} | {r['seconds']:.1f} | {r['cpu_seconds']:.1f} | "
                     f"{r['samples'] / r['seconds'] / 1e6:.1f} | {per_core / 1e6:.1f} | "
                     f"{per_core / base_rate:.2f} | {r['peak_mb']:.0f} |")
    gb = a.channels * a.samples * 8 / 1e9
    command = "python benchmarks/bench_chunked.py" + (
        "" if a.samples == 200_000_000 and a.channels == 8 else
        f" --channels {a.channels} --samples {a.samples}") + " --record"
    body = "\n".join([
        f"## Chunked (dask) differentiation of a {gb:.1f} GB record (`{command}`)",
        "",
        f"Machine: {machine_line(('numpy', 'scipy', 'dask'))}; load average "
        f"{load:.1f} at the start (the machine is shared: wall times are upper bounds); "
        + ("default glibc malloc." if md else
           "children run with " + ", ".join(f"`{k}={v}`" for k, v in MALLOC_ENV.items())
           + " (freed blocks are reused instead of faulted in again)."),
        "",
        f"Filter: {f.name}, {f.ntaps} taps, `edges=\"shrink\"`; dask chunks of 1 channel x "
        f"{a.chunk} samples, lazily generated, reduced to a sum of squares per channel. "
        f"dask == numpy on {a.channels} x {min(a.samples, 4 * a.chunk + 12345)} samples: "
        f"max relative difference {error:.1e}. Peak RSS is that of the whole process "
        "(Python, numpy, dask included).",
        "",
        *lines,
    ])
    print(body)
    if a.record:
        write_section("bench_chunked", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
