"""Automatic differentiation from data: ``jacobidiff.differentiate`` against PyNumDiff's tuning.

Run: ``python benchmarks/bench_autodesign_peers.py [--refresh] [--suggest short,smooth]``.
Writes the ``autodesign-peers`` section of ``benchmarks/RESULTS.md`` and of
``docs/automatic-design.md``. PyNumDiff's tuning is slow (minutes per record), so its results
(parameters and wall times) are cached in ``benchmarks/autodesign_peers_cache.json`` and
reused unless ``--refresh`` is given; our side is always recomputed.

Protocol
--------
* Signals: ``benchmarks/autodesign_signals.py`` (seed 0 of each): the source's §3.2.2 and
  §3.3.3 records, smooth, with corners, chaotic (Lorenz), a 400-sample record and a band
  near ``fs/4``. The band limit ``B`` of each (Hz) is given to both sides.
* Ours, band given: ``differentiate(x, fs, order, cutoff=B)``; fully automatic:
  ``differentiate(x, fs, order)`` (the band estimated from the record). Central designs,
  every sample estimated (nested edges).
* PyNumDiff: ``pynumdiff.optimize.optimize(method, x, dt, bandlimit=B, parallel=False)``
  (its default search spaces and total-variation cost, ``tvgamma`` from ``B``) for
  ``butterdiff``, ``savgoldiff``, ``kerneldiff``, ``spectraldiff`` and ``rtsdiff``, then the
  method with the parameters found; ``splinediff`` is left out (about 5 minutes per
  2000-sample record here). ``suggest_method(x, dt, bandlimit=B)`` on the records named by
  ``--suggest`` (default: the 400-sample one). PyNumDiff tunes first derivatives only: for
  order 2 the tuned method is applied twice.
* RMSE against the exact derivative over the whole record and over the interior (without
  10 % of the record at each end). Wall time: median of 5 runs for ours (design included),
  one run for PyNumDiff's tuning.
"""

from __future__ import annotations

import argparse
import json
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from _report import machine_line, median_time, write_section
from autodesign_signals import CASES, Case, rmse

from jacobidiff import differentiate

CACHE = Path(__file__).with_name("autodesign_peers_cache.json")
DOCS = Path(__file__).resolve().parents[1] / "docs" / "automatic-design.md"
SECTION = "autodesign-peers"
METHODS = ("butterdiff", "savgoldiff", "kerneldiff", "spectraldiff", "rtsdiff")


def _jsonable(params: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in params.items():
        if isinstance(v, (np.floating, np.integer)):
            v = v.item()
        out[k] = v
    return out


def _load_cache() -> dict[str, Any]:
    if CACHE.exists():
        return json.loads(CACHE.read_text())
    return {"optimize": {}, "suggest": {}}


def _save_cache(cache: dict[str, Any]) -> None:
    """Merge ``cache`` into the file under a lock (several runs may share it: ``--cases``)."""
    import fcntl
    import tempfile

    with open(Path(tempfile.gettempdir()) / "autodesign_peers_cache.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        merged = _load_cache()
        for part in ("optimize", "suggest"):
            merged[part].update(cache[part])
        cache.update(merged)
        CACHE.write_text(json.dumps(merged, indent=1, sort_keys=True) + "\n")


def _peer_tuning(case: Case, cache: dict[str, Any], refresh: bool, suggest: bool) -> None:
    import pynumdiff
    from pynumdiff.optimize import optimize, suggest_method

    dt = 1.0 / case.fs
    for name in METHODS:
        key = f"{case.name}|{name}"
        if key in cache["optimize"] and not refresh:
            continue
        start = time.perf_counter()
        params, _ = optimize(getattr(pynumdiff, name), case.x, dt, bandlimit=case.band,
                             parallel=False)
        cache["optimize"][key] = {"params": _jsonable(params),
                                  "seconds": time.perf_counter() - start}
        _save_cache(cache)
    if suggest and (case.name not in cache["suggest"] or refresh):
        start = time.perf_counter()
        method, params = suggest_method(case.x, dt, bandlimit=case.band)
        cache["suggest"][case.name] = {"method": method.__name__, "params": _jsonable(params),
                                       "seconds": time.perf_counter() - start}
        _save_cache(cache)


def _peer_estimate(name: str, params: dict[str, Any], case: Case, order: int) -> np.ndarray:
    import pynumdiff

    method = getattr(pynumdiff, name)
    y = np.asarray(case.x)
    for _ in range(order):
        y = np.asarray(method(y, 1.0 / case.fs, **params)[1])
    return y


def _errors(y: np.ndarray, case: Case, order: int) -> tuple[float, float]:
    margin = case.x.size // 10
    return rmse(y, case.truth[order]), rmse(y, case.truth[order], interior=margin)


def evaluate(cache: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for order in (1, 2):
        for make in CASES.values():
            case = make(0)
            row: dict[str, Any] = {"case": case.name, "order": order, "fs": case.fs,
                                   "n": case.x.size, "band": case.band}
            given = differentiate(case.x, case.fs, order, cutoff=case.band)
            auto = differentiate(case.x, case.fs, order)
            row["ours"] = _errors(given.y, case, order)
            row["auto"] = _errors(auto.y, case, order)
            row["auto_cutoff"] = auto.cutoff
            d = given.design.design
            row["design"] = f"κ={d.kappa:g} μ={d.mu:g} q={d.q} N={given.design.N}"
            row["t_ours"] = median_time(
                lambda c=case, o=order: differentiate(c.x, c.fs, o, cutoff=c.band),
                repeat=5, warmup=1)
            row["t_auto"] = median_time(lambda c=case, o=order: differentiate(c.x, c.fs, o),
                                        repeat=5, warmup=1)
            peers = {}
            for name in METHODS:
                entry = cache["optimize"].get(f"{case.name}|{name}")
                if entry is None:
                    continue
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    y = _peer_estimate(name, entry["params"], case, order)
                peers[name] = (*_errors(y, case, order), entry["seconds"])
            row["peers"] = peers
            sug = cache["suggest"].get(case.name)
            if sug is not None:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    y = _peer_estimate(sug["method"], sug["params"], case, order)
                row["suggest"] = (sug["method"], *_errors(y, case, order), sug["seconds"])
            rows.append(row)
    return rows


def naive_band(x: np.ndarray, fs: float, keep: float = 0.99) -> float:
    """The frequency (Hz) below which ``keep`` of the noisy record's power lies (a baseline)."""
    spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size))) ** 2
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    cum = np.cumsum(spec) / spec.sum()
    return float(min(max(f[int(np.searchsorted(cum, keep))], f[1]), 0.45 * fs))


def band_study(seeds: int = 3) -> list[dict[str, Any]]:
    """RMSE with the estimated band and with the naive 99 % band, relative to band given."""
    out = []
    for order in (1, 2):
        for make in CASES.values():
            for seed in range(seeds):
                case = make(seed)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # a relaxed naive request still runs
                    ref = rmse(differentiate(case.x, case.fs, order, cutoff=case.band).y,
                               case.truth[order])
                    auto = differentiate(case.x, case.fs, order)
                    naive = differentiate(case.x, case.fs, order,
                                          cutoff=naive_band(case.x, case.fs))
                out.append({"case": case.name, "order": order, "seed": seed,
                            "auto": rmse(auto.y, case.truth[order]) / ref,
                            "naive": rmse(naive.y, case.truth[order]) / ref,
                            "cutoff": auto.cutoff, "band": case.band})
    return out


def band_report(study: list[dict[str, Any]]) -> str:
    lines = ["Estimated band (`differentiate` without `cutoff`) and the naive 99 %-power band "
             "of the noisy record, RMSE relative to the band given, seeds 0-"
             f"{max(r['seed'] for r in study)}:", "",
             "| order | signal | B (Hz) | estimated cutoff (Hz), median | auto / B given: "
             "geo. mean, worst | naive / B given: geo. mean |", "|---|---|---|---|---|---|"]
    keys = sorted({(r["order"], r["case"]) for r in study},
                  key=lambda k: (k[0], list(CASES).index(k[1])))
    for order, name in keys:
        rows = [r for r in study if r["order"] == order and r["case"] == name]
        lines.append(f"| {order} | {name} | {rows[0]['band']:.3g} | "
                     f"{float(np.median([r['cutoff'] for r in rows])):.3g} | "
                     f"{_geomean([r['auto'] for r in rows]):.2f}, "
                     f"{max(r['auto'] for r in rows):.2f} | "
                     f"{_geomean([r['naive'] for r in rows]):.2f} |")
    lines += ["", f"All {len(study)} records: auto / B given geometric mean "
              f"{_geomean([r['auto'] for r in study]):.2f}, worst "
              f"{max(r['auto'] for r in study):.2f}; naive / B given geometric mean "
              f"{_geomean([r['naive'] for r in study]):.2f}.", ""]
    return "\n".join(lines)


def _geomean(values: list[float]) -> float:
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else math.nan


def report(rows: list[dict[str, Any]]) -> str:
    lines = ["## Automatic differentiation against PyNumDiff's tuning (issue 12)", "",
             machine_line(("numpy", "scipy", "pynumdiff")), "",
             "RMSE whole record / interior (10 % trimmed at each end); band limit B given to "
             "both sides except in the *auto* column; PyNumDiff: the best of its tuned "
             "methods (`optimize(..., bandlimit=B)`) on the whole-record RMSE. "
             "Ratios < 1: ours better.", "",
             "| order | signal | fs (Hz), n | B (Hz) | ours, B given | auto (estimated band) "
             "| best PyNumDiff | ours / best | auto / ours | our design (B given) "
             "| ours (ms) | PyNumDiff tuning (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    vs_peer, auto_ratio = [], []
    for r in rows:
        ours_w, ours_i = r["ours"]
        auto_w, auto_i = r["auto"]
        if r["peers"]:
            name, (pw, pi, _) = min(r["peers"].items(), key=lambda kv: kv[1][0])
            tuning = sum(v[2] for v in r["peers"].values())
            peer = f"{name} {pw:.4g} / {pi:.4g}"
            ratio = ours_w / pw
            vs_peer.append(ratio)
            ratio_s = f"{ratio:.2f}"
            tuning_s = f"{tuning:.0f}"
        else:
            peer, ratio_s, tuning_s = "not run", "", ""
        auto_ratio.append(auto_w / ours_w)
        lines.append(
            f"| {r['order']} | {r['case']} | {r['fs']:g}, {r['n']} | {r['band']:.3g} | "
            f"{ours_w:.4g} / {ours_i:.4g} | {auto_w:.4g} / {auto_i:.4g} "
            f"(f_c {r['auto_cutoff']:.3g}) | {peer} | {ratio_s} | {auto_w / ours_w:.2f} | "
            f"{r['design']} | {1e3 * r['t_ours']:.0f} | {tuning_s} |")
    lines.append("")
    suggested = [r for r in rows if "suggest" in r]
    if suggested:
        lines += ["`suggest_method` (all its methods without cvxpy, bandlimit B):", "",
                  "| order | signal | method chosen | RMSE whole / interior | its time (s) "
                  "| ours auto (ms) | speed-up |", "|---|---|---|---|---|---|---|"]
        for r in suggested:
            name, sw, si, secs = r["suggest"]
            lines.append(f"| {r['order']} | {r['case']} | {name} | {sw:.4g} / {si:.4g} | "
                         f"{secs:.0f} | {1e3 * r['t_auto']:.0f} | "
                         f"{secs / r['t_auto']:.0f}× |")
        lines.append("")
    worst = max(vs_peer) if vs_peer else math.nan
    lines += [
        "Summary: ours (B given) / best PyNumDiff, whole record: geometric mean "
        f"{_geomean(vs_peer):.2f}, worst {worst:.2f} over {len(vs_peer)} signal-orders; "
        f"auto / B given: geometric mean {_geomean(auto_ratio):.2f}, worst "
        f"{max(auto_ratio):.2f}.", ""]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--refresh", action="store_true", help="re-run PyNumDiff's tuning")
    parser.add_argument("--suggest", default="short",
                        help="comma-separated signals on which suggest_method runs")
    parser.add_argument("--no-peers", action="store_true",
                        help="do not run PyNumDiff's tuning (use the cache only)")
    parser.add_argument("--cases", default=",".join(CASES),
                        help="comma-separated signals whose PyNumDiff tuning runs (default "
                        "all); with --tune-only, runs on disjoint subsets can share the cache")
    parser.add_argument("--tune-only", action="store_true",
                        help="run PyNumDiff's tuning into the cache and stop")
    args = parser.parse_args()
    cache = _load_cache()
    suggest = set(filter(None, args.suggest.split(",")))
    if not args.no_peers:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for name in filter(None, args.cases.split(",")):
                case = CASES[name](0)
                _peer_tuning(case, cache, args.refresh, case.name in suggest)
    if args.tune_only:
        return
    body = report(evaluate(_load_cache())) + "\n" + band_report(band_study())
    write_section(SECTION, body)
    if DOCS.exists():
        begin, end = f"<!-- BEGIN {SECTION} -->", f"<!-- END {SECTION} -->"
        text = DOCS.read_text()
        if begin in text and end in text:
            head, rest = text.split(begin, 1)
            table = body.split("\n", 2)[2].strip()
            DOCS.write_text(head + begin + "\n" + table + "\n" + end + rest.split(end, 1)[1])
    print(body)


if __name__ == "__main__":
    main()
