"""Cost of the exported C filter per sample, and of quantization, side by side in one run.

``python benchmarks/bench_export.py`` writes the ``bench_export`` section of RESULTS.md.
For causal Jacobi differentiators of 31, 101 and 1001 taps it exports the ``c`` format in
each dtype, compiles it with ``cc -std=c99 -O2`` (the flags of the tests, without
``-Werror``) and times ``process_block`` over 200 000 samples inside C (``clock_gettime``),
median of 7 runs. In the same process it times the two Python baselines of issue 13 with
scalar pushes: a 10-line numpy ring buffer and ``scipy.signal.lfilter`` with ``zi``.
Ratios are C time / ring-buffer time. Then the time of ``quantize`` (round and moment).
"""

from __future__ import annotations

import ctypes
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _report import machine_line, median_time, write_section
from scipy import signal

from jacobidiff import CausalJacobi
from jacobidiff.fixedpoint import quantize

TAPS = (31, 101, 1001)
DTYPES = ("double", "float", "q15", "q31")
C_TYPES = {"double": "double", "float": "float", "q15": "int16_t", "q31": "int32_t"}
SAMPLES = 200_000

_DRIVER = """#define _POSIX_C_SOURCE 199309L
#include <stdlib.h>
#include <time.h>
#include "{name}.h"
double bench(size_t n)
{{
    {name}_state s;
    struct timespec a, b;
    size_t i;
    {ct} *x = malloc(n * sizeof *x);
    {ct} *y = malloc(n * sizeof *y);
    double sink = 0;
    for (i = 0; i < n; ++i) {{
        x[i] = ({ct})((i * 2654435761u) % 2001u) - ({ct})1000;
    }}
    {name}_init(&s);
    clock_gettime(CLOCK_MONOTONIC, &a);
    {name}_process_block(&s, x, y, n);
    clock_gettime(CLOCK_MONOTONIC, &b);
    for (i = 0; i < n; i += 997) {{
        sink += (double)y[i];
    }}
    free(x);
    free(y);
    return ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / (double)n
           + 0.0 * sink;
}}
"""


def filter_of(ntaps: int):  # type: ignore[no-untyped-def]
    return CausalJacobi(order=1, kappa=2, mu=2, q=1, N=ntaps - 1).fir(1000.0, rule="exact")


def c_ns_per_sample(ntaps: int, dtype: str, cc: str, tmp: Path) -> float:
    name = f"b{ntaps}_{dtype}"
    filt = filter_of(ntaps)
    filt.export("c", dtype=dtype, name=name, input_range=0.03).write(tmp)
    (tmp / f"{name}_drv.c").write_text(_DRIVER.format(name=name, ct=C_TYPES[dtype]))
    lib = tmp / f"lib{name}.so"
    subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-O2", "-shared", "-fPIC", "-o",
                    str(lib), str(tmp / f"{name}.c"), str(tmp / f"{name}_drv.c")], check=True)
    dll = ctypes.CDLL(str(lib))
    dll.bench.restype = ctypes.c_double
    dll.bench.argtypes = [ctypes.c_size_t]
    dll.bench(SAMPLES // 10)  # warm up
    return statistics.median(dll.bench(SAMPLES) for _ in range(7))


def ring_buffer_ns(ntaps: int, n: int = 20_000) -> float:
    """The issue's bare numpy ring buffer, scalar pushes (doubled buffer, one dot)."""
    h = filter_of(ntaps).taps
    buf = np.zeros(2 * ntaps)
    x = np.random.default_rng(0).normal(size=n).tolist()

    def run() -> None:
        pos = 0
        for v in x:
            pos = (pos - 1) % ntaps
            buf[pos] = v
            buf[pos + ntaps] = v
            float(h @ buf[pos:pos + ntaps])

    return median_time(run, repeat=5, warmup=1) / n * 1e9


def lfilter_ns(ntaps: int, n: int = 5_000) -> float:
    h = filter_of(ntaps).taps
    x = np.random.default_rng(0).normal(size=n)

    def run() -> None:
        zi = np.zeros(ntaps - 1)
        for i in range(n):
            _, zi = signal.lfilter(h, [1.0], x[i:i + 1], zi=zi)

    return median_time(run, repeat=5, warmup=1) / n * 1e9


def main() -> int:
    cc = shutil.which("cc")
    if cc is None:
        print("no C compiler (cc): nothing to measure", file=sys.stderr)
        return 1
    lines = ["| taps | numpy ring (µs) | lfilter zi (µs) | " +
             " | ".join(f"C {d} (ns)" for d in DTYPES) + " | C double / ring |",
             "|---|---|---|" + "---|" * len(DTYPES) + "---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for ntaps in TAPS:
            ring = ring_buffer_ns(ntaps)
            lf = lfilter_ns(ntaps)
            cs = {d: c_ns_per_sample(ntaps, d, cc, Path(tmp)) for d in DTYPES}
            lines.append(f"| {ntaps} | {ring / 1e3:.2f} | {lf / 1e3:.1f} | "
                         + " | ".join(f"{cs[d]:.0f}" for d in DTYPES)
                         + f" | {cs['double'] / ring:.4f} |")
            print(lines[-1], flush=True)
    qlines = ["| taps | quantize q15 round (ms) | quantize q15 moment (ms) | "
              "quantize q31 moment (ms) |", "|---|---|---|---|"]
    for ntaps in (31, 301, 3001):
        f = filter_of(ntaps)
        times = []
        for dtype, method in (("q15", "round"), ("q15", "moment"), ("q31", "moment")):
            start = time.perf_counter()
            quantize(f, dtype, method=method)  # type: ignore[arg-type]
            times.append((time.perf_counter() - start) * 1e3)
        qlines.append(f"| {ntaps} | " + " | ".join(f"{t:.1f}" for t in times) + " |")
        print(qlines[-1], flush=True)
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    body = (
        "## Exported C filter per sample, and quantization (`python benchmarks/"
        "bench_export.py`)\n\n"
        f"Machine: {machine_line()}; compiler: {version.splitlines()[0]}."
        "\n\nCausal Jacobi n=1 κ=μ=2 q=1 (exact taps). C: `process_block` over 200 000 "
        "samples, timed inside C, median of 7, `cc -std=c99 -O2`; Python baselines with "
        "scalar pushes in the same process (numpy: the 10-line doubled ring buffer and one "
        "dot product per sample; lfilter: one call with `zi` per sample).\n\n"
        + "\n".join(lines) + "\n\n" + "\n".join(qlines) + "\n")
    write_section("bench_export", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
