"""The design space at one cutoff: the Pareto front of central and causal Jacobi designs.

``python figures/pareto.py [--quick] [--out DIR]`` writes ``pareto.png``: first derivative,
20 Hz at 1 kHz (the source's §3.2.2 target). Left: central designs (``kappa = mu``); right:
causal designs against their delay (every ``kappa, mu`` pair, optimal ``xi``; marker
size grows with the window). Grey: dominated candidates; coloured: the non-dominated ones
by their attenuation beyond 40 Hz. ``--quick`` uses a coarser grid (CI).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from jacobidiff import pareto
from jacobidiff.plotting import pareto_plot

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="coarser grid")
    parser.add_argument("--out", type=Path, default=HERE, help="output directory")
    args = parser.parse_args()
    qs = (0, 2, 4, 8, 16) if args.quick else None
    kappas = (0.0, 1.0, 2.0, 4.0) if args.quick else None
    fig, axes = plt.subplots(1, 2, figsize=(13.0, 4.6))
    for ax, kind in zip(axes, ("central", "causal"), strict=True):
        front = pareto(1, 20.0, 1000.0, kind, kappas=kappas,
                       qs=qs if kind == "central" or args.quick else (0, 1, 2, 4, 8))
        pareto_plot(front, ax=ax)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "pareto.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
