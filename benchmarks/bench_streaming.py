"""Per-sample cost of streaming: FIRStream and StreamBank against bare numpy and scipy.

Run: ``python benchmarks/bench_streaming.py`` (writes the ``streaming`` section of
RESULTS.md; ``--no-write`` only prints). Everything runs in one process; the methods are
timed in interleaved rounds (each round times every method once, in turn), so a load
change on the machine hits all of them alike, and the table reports the median over the
rounds of the time per sample.

Single filter, scalar pushes (31, 101, 1001 random taps):

* ``FIRStream.push(v)`` with a Python float (the scalar fast path);
* ``FIRStream.push(np.array([v]))`` (a one-sample chunk, how the issue measured it);
* a 10-line numpy ring buffer stored twice (the floor for a Python call + ``np.dot``);
* ``scipy.signal.lfilter(b, [1], [v], zi=zi)`` carrying the state between calls;
* for scale, ``FIRStream.push`` of 10 000-sample chunks (the batched path), per sample.

Bank: 7 channels x 3 filters (central Jacobi of orders 0, 1, 2, 101 / 201 / 301 taps,
aligned to the slowest): ``StreamBank.push`` against the same stacked product in bare
numpy, three ``lfilter`` calls with ``zi`` and three FIRStreams fed one-sample chunks.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
from _report import machine_line, write_section
from scipy import signal

from jacobidiff import CentralJacobi, FIRFilter, StreamBank

Pusher = Callable[[], object]


def numpy_ring(taps: np.ndarray) -> Callable[[float], float]:
    """The baseline: a ring buffer stored twice and one ``np.dot`` per sample."""
    n = taps.size
    rtaps, buf, pos = taps[::-1].copy(), np.zeros(2 * n), [0]

    def push(v: float) -> float:
        i = pos[0]
        buf[i] = v
        buf[i + n] = v
        i = i + 1 if i + 1 < n else 0
        pos[0] = i
        return float(rtaps.dot(buf[i:i + n]))

    return push


def lfilter_zi(taps: np.ndarray) -> Callable[[float], float]:
    zi = [np.zeros(taps.size - 1)]
    one = np.ones(1)

    def push(v: float) -> float:
        y, zi[0] = signal.lfilter(taps, one, [v], zi=zi[0])
        return float(y[0])

    return push


def interleaved(methods: dict[str, Callable[[int], object]], samples: int, rounds: int
                ) -> dict[str, float]:
    """Median over ``rounds`` of the seconds per sample of each method (one round: each
    method pushes ``samples`` samples, in turn)."""
    times: dict[str, list[float]] = {name: [] for name in methods}
    for _ in range(rounds):
        for name, run in methods.items():
            start = time.perf_counter()
            count = run(samples)
            times[name].append((time.perf_counter() - start) / float(count or samples))
    return {name: statistics.median(v) for name, v in times.items()}


def loop(push: Callable[[float], object], values: np.ndarray) -> Callable[[int], int]:
    data = values.tolist()

    def run(samples: int) -> int:
        for v in data[:samples]:
            push(v)
        return samples

    return run


def single_filter_rows(rounds: int) -> list[tuple[int, dict[str, float]]]:
    rng = np.random.default_rng(0)
    values = rng.standard_normal(20_000)
    rows = []
    for ntaps in (31, 101, 1001):
        taps = rng.standard_normal(ntaps)
        fir = FIRFilter(taps, fs=1000.0, order=0, delay=0.0)
        scalar, chunked, big = fir.stream(), fir.stream(), fir.stream()
        arrays = [np.array([v]) for v in values[:2000]]
        block = rng.standard_normal(10_000)

        def one_sample_chunks(samples: int, s=chunked, arrays=arrays) -> int:
            for a in arrays[:min(samples, len(arrays))]:
                s.push(a)
            return min(samples, len(arrays))

        def big_chunks(samples: int, s=big, block=block) -> int:
            s.push(block)
            return block.size

        methods: dict[str, Callable[[int], object]] = {
            "stream scalar": loop(scalar.push, values),
            "stream 1-sample chunk": one_sample_chunks,
            "numpy ring": loop(numpy_ring(taps), values),
            "lfilter zi": loop(lfilter_zi(taps), values),
            "stream 10k chunk": big_chunks,
        }
        for run in methods.values():  # warm up, and fill every window
            run(2 * ntaps)
        rows.append((ntaps, interleaved(methods, 200, rounds)))
    return rows


def bank_row(rounds: int) -> tuple[StreamBank, dict[str, float]]:
    fs, channels = 1000.0, 7
    fl = [CentralJacobi(n, 2.0, 2.0, 2, N=N).fir(fs, rule="exact")
          for n, N in ((0, 100), (1, 200), (2, 300))]
    bank = StreamBank(fl, channels=channels)
    rng = np.random.default_rng(1)
    xs = [rng.standard_normal(channels) for _ in range(3000)]
    matrix, n = bank.matrix, bank.ntaps
    ring, pos = np.zeros((2 * n, channels)), [0]

    def bare(x: np.ndarray) -> np.ndarray:
        i = pos[0]
        ring[i] = x
        ring[i + n] = x
        i = i + 1 if i + 1 < n else 0
        pos[0] = i
        return np.asarray(matrix.dot(ring[i:i + n]))

    aligned = [g.taps for g in bank.aligned_filters]
    zis = [np.zeros((channels, g.size - 1)) for g in aligned]
    one = np.ones(1)

    def lfilters(x: np.ndarray) -> np.ndarray:
        col = x[:, None]
        out = []
        for j, g in enumerate(aligned):
            y, zis[j] = signal.lfilter(g, one, col, axis=-1, zi=zis[j])
            out.append(y[:, 0])
        return np.array(out)

    streams = [g.stream() for g in bank.aligned_filters]

    def fir_streams(x: np.ndarray) -> np.ndarray:
        col = x[:, None]
        return np.array([s.push(col)[:, 0] for s in streams])

    def over(fn: Callable[[np.ndarray], object]) -> Callable[[int], int]:
        def run(samples: int) -> int:
            for x in xs[:samples]:
                fn(x)
            return samples
        return run

    methods: dict[str, Callable[[int], object]] = {
        "bank push": over(bank.push), "numpy stacked ring": over(bare),
        "3 x lfilter zi": over(lfilters), "3 x FIRStream chunk": over(fir_streams)}
    for run in methods.values():
        run(2 * n)
    return bank, interleaved(methods, 200, rounds)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--no-write", action="store_true", help="print only")
    ap.add_argument("--rounds", type=int, default=101, help="interleaved rounds (default 101)")
    args = ap.parse_args(argv)
    us = 1e6
    rows = single_filter_rows(args.rounds)
    lines = ["## Streaming: per-sample cost (`python benchmarks/bench_streaming.py`)", "",
             f"Machine: {machine_line()}.", "",
             f"Median over {args.rounds} interleaved rounds of 200 pushes (one process). "
             "Goal (issue 13): scalar push <= 2 us for 1001 taps and within 2x of the numpy "
             "ring buffer.", "",
             "| taps | FIRStream.push(float) | push(np.array([v])) | numpy ring | "
             "lfilter + zi | push(10k chunk) per sample | scalar / ring | scalar / lfilter |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for ntaps, t in rows:
        lines.append(
            f"| {ntaps} | {us * t['stream scalar']:.2f} us | "
            f"{us * t['stream 1-sample chunk']:.2f} us | {us * t['numpy ring']:.2f} us | "
            f"{us * t['lfilter zi']:.2f} us | {us * t['stream 10k chunk']:.3f} us | "
            f"{t['stream scalar'] / t['numpy ring']:.2f} | "
            f"{t['stream scalar'] / t['lfilter zi']:.2f} |")
    bank, b = bank_row(args.rounds)
    sizes = ", ".join(str(f.ntaps) for f in bank.filters)
    lines += ["", f"Bank: {len(bank.filters)} filters ({sizes}"
              f" taps, aligned to the slowest: shared window {bank.ntaps} samples, "
              f"delay {1e3 * bank.delay:g} ms) x {bank.channels[0]} channels, one push per "
              "sample. Goal: <= 10 us per push.", "",
              "| method | per push | ratio to bank |", "|---|---:|---:|"]
    for name in ("bank push", "numpy stacked ring", "3 x lfilter zi", "3 x FIRStream chunk"):
        lines.append(f"| {name} | {us * b[name]:.2f} us | {b[name] / b['bank push']:.2f} |")
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section("streaming", body)


if __name__ == "__main__":
    main()
