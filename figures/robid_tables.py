"""Regenerate the comparison tables of docs/robid.md and figures/robid_{table_4x,noisy}.png.

Runs the full reproductions of :mod:`robid.reproduce` and rewrites the text between the
``<!-- BEGIN GENERATED -->`` / ``<!-- END GENERATED -->`` markers of ``docs/robid.md``::

    .venv/bin/python figures/robid_tables.py            # full studies (~2 min)
    .venv/bin/python figures/robid_tables.py --quick    # reduced versions
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robid.reproduce import MODEL_ROWS, PARAMS_2R, STUDIES  # noqa: E402

BEGIN, END = "<!-- BEGIN GENERATED -->", "<!-- END GENERATED -->"


def _md_4x(res: dict[str, Any]) -> str:
    lines = [f"**{res['differentiator']}**", "",
             "| parameter | X | " + " | ".join(f"{m} ours / source (err %)" for m in MODEL_ROWS)
             + " |", "|" + "---|" * (2 + len(MODEL_ROWS))]
    for i, p in enumerate(PARAMS_2R):
        cells = []
        for m in MODEL_ROWS:
            r = res["models"][m]["rows"][i]
            cells.append(f"{r['error_percent']:.4f} / {r['source_error_percent']:.4f}")
        true = res["models"][MODEL_ROWS[0]]["rows"][i]["true"]
        lines.append(f"| {p} | {true:g} | " + " | ".join(cells) + " |")
    agg = [f"{res['models'][m]['aggregate']:.4f} / {res['models'][m]['source_aggregate']:.4f}"
           for m in MODEL_ROWS]
    lines.append("| \\|(X-X̂)/X\\| | | " + " | ".join(agg) + " |")
    cond = [f"{res['models'][m]['cond']:.4g}" for m in MODEL_ROWS]
    lines.append("| cond(W) (ours) | | " + " | ".join(cond) + " |")
    neq = [str(res["models"][m]["n_equations"]) for m in MODEL_ROWS]
    lines.append("| equations (ours) | | " + " | ".join(neq) + " |")
    return "\n".join(lines)


def _md_2_2(res: dict[str, Any]) -> str:
    lines = ["| parameter | X | X̂ ours | err % ours | rel. std % ours | X̂ source | "
             "rel. std % source |", "|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['parameter']} | {r['true']:g} | {r['estimate']:.6f} | "
                     f"{r['error_percent']:.4f} | {r['relative_std_percent']:.4f} | "
                     f"{r['source_estimate']:.4f} | {r['source_relative_std_percent']:.4f} |")
    lines.append(f"\nmax |error| = {res['max_abs_error_percent']:.4f} %, cond(W) = "
                 f"{res['cond']:.4g}, {res['n_equations']} equations.")
    return "\n".join(lines)


def _md_2_1(res: dict[str, Any]) -> str:
    lines = [f"{res['n_seeds']} noise realizations, 30 dB amplitude SNR on q and τ.", "",
             "| parameter | real | MF mean | IDIM mean | MF var | IDIM var | source MF | "
             "source IDIM | source MF var | source IDIM var |", "|" + "---|" * 10]
    for r in res["rows"]:
        lines.append(f"| {r['parameter']} | {r['true']:g} | {r['mf_mean']:.4f} | "
                     f"{r['idim_mean']:.4f} | {r['mf_variance']:.3g} | "
                     f"{r['idim_variance']:.3g} | {r['source_mf_mean']:.4f} | "
                     f"{r['source_idim_mean']:.4f} | {r['source_mf_variance']:.4f} | "
                     f"{r['source_idim_variance']:.4f} |")
    return "\n".join(lines)


def _md_pendulum(res: dict[str, Any]) -> str:
    lines = ["| parameter | true | mean estimate | error % | std over time | source |",
             "|---|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['parameter']} | {r['true']:g} | {r['estimate']:.4f} | "
                     f"{r['error_percent']:.3f} | {r['std']:.4f} | "
                     f"{r['source_estimate']:.4f} |")
    lines.append(f"\nObserved velocity: rms error {res['velocity_rms_error']:.4g} rad/s for "
                 f"an rms velocity of {res['velocity_rms']:.3g} rad/s.")
    return "\n".join(lines)


def _md_noisy(res: dict[str, Any]) -> str:
    out = [f"{res['n_seeds']} noise realizations, 30 dB amplitude SNR on q and τ; bias = "
           "mean error %, spread = standard deviation of the error % over the seeds; "
           "score = rms of the errors % over parameters and seeds; rel. std = mean of the "
           "relative standard deviations % the solver reports (the source's criterion)."]
    for label, table in res["differentiators"].items():
        out += ["", f"**{label}**", "",
                "| model | " + " | ".join(PARAMS_2R) + " | score | rel. std |",
                "|" + "---|" * (len(PARAMS_2R) + 3)]
        for m, v in table.items():
            cells = [f"{b:.2f} ± {s:.2f}" for b, s in
                     zip(v["bias_percent"], v["spread_percent"], strict=True)]
            out.append(f"| {m} | " + " | ".join(cells) + f" | {v['score']:.2f} | "
                       f"{v['mean_relative_std_percent']:.3g} |")
        rk = res["ranking"][label]
        out.append(f"\nRanking by true error (best first): {' > '.join(rk['order'])} — "
                   f"source: {' > '.join(res['source_ranking'])}; confirmed: "
                   f"**{'yes' if rk['confirms_source'] else 'no'}**. Ranking by the "
                   f"reported relative std: {' > '.join(rk['order_by_relative_std'])}.")
    return "\n".join(out)


def _plot(res42: dict[str, Any], res43: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = np.arange(len(MODEL_ROWS))
    for ax, res in zip(axes, (res42, res43), strict=True):
        ours = [res["models"][m]["aggregate"] for m in MODEL_ROWS]
        src = [res["models"][m]["source_aggregate"] for m in MODEL_ROWS]
        ax.bar(x - 0.2, ours, 0.4, label="ours")
        ax.bar(x + 0.2, src, 0.4, label="source")
        ax.set_yscale("log")
        ax.set_xticks(x, MODEL_ROWS, rotation=30, ha="right")
        ax.set_title(f"{res['study']}: " + ("difference + Butterworth"
                                            if "Butterworth" in res["differentiator"]
                                            else "central Jacobi"))
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("||(X - X̂)/X||  (noise-free)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_noisy(res: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = np.arange(len(MODEL_ROWS))
    for ax, (label, table) in zip(axes, res["differentiators"].items(), strict=True):
        true = [table[m]["score"] for m in MODEL_ROWS]
        rep = [table[m]["mean_relative_std_percent"] for m in MODEL_ROWS]
        ax.bar(x - 0.2, true, 0.4, label="true rms error %")
        ax.bar(x + 0.2, rep, 0.4, label="reported relative std %")
        ax.set_yscale("log")
        ax.set_xticks(x, MODEL_ROWS, rotation=30, ha="right")
        ax.set_title(f"30 dB noise, {res['n_seeds']} seeds: {label}")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("error or std, %")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="reduced studies; the docs tables are then left alone")
    parser.add_argument("--out", type=Path, default=ROOT / "figures",
                        help="output directory of the PNGs (default figures/)")
    args = parser.parse_args()
    res = {n: STUDIES[n].run(quick=args.quick) for n in
           ("table-2.2", "table-4.2", "table-4.3", "table-2.1", "pendulum", "noisy-4.2-4.3")}
    quick = " (quick versions)" if args.quick else ""
    body = "\n\n".join([
        f"_Generated by `figures/robid_tables.py`{quick}._",
        "### Table 2.2 — MF + power, noise-free", _md_2_2(res["table-2.2"]),
        "### Table 4.2 — difference + Butterworth, noise-free (signed errors %)",
        _md_4x(res["table-4.2"]),
        "### Table 4.3 — central Jacobi, noise-free (signed errors %)",
        _md_4x(res["table-4.3"]),
        "### Table 2.1 — 1R, 30 dB", _md_2_1(res["table-2.1"]),
        "### Pendulum (§2.2.3)", _md_pendulum(res["pendulum"]),
        "### Noisy Tables 4.2 / 4.3", _md_noisy(res["noisy-4.2-4.3"]),
    ])
    if not args.quick:  # the published tables are the full studies
        doc = ROOT / "docs" / "robid.md"
        text = doc.read_text()
        a, b = text.index(BEGIN) + len(BEGIN), text.index(END)
        doc.write_text(text[:a] + "\n\n" + body + "\n\n" + text[b:])
    args.out.mkdir(parents=True, exist_ok=True)
    _plot(res["table-4.2"], res["table-4.3"], args.out / "robid_table_4x.png")
    _plot_noisy(res["noisy-4.2-4.3"], args.out / "robid_noisy.png")


if __name__ == "__main__":
    main()
