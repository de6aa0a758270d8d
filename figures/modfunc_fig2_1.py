"""Regenerate the source's Fig. 2.1 and the pass-band shift of §2.2.2 (modulating functions).

Fig. 2.1: magnitude of the FIR filters of the second derivatives ``g''`` of the four
families at ``Ts = 1 ms``, ``T = 0.1 s``, ``l = 10``: SMF ``sin(pi t/T)^10``, JMF
``t^10 (T - t)^10``, FMF ``K = 2`` (``alpha = 0``) and HMF ``n = 2`` (the smallest
modulating orders that allow a second derivative; the source does not state them). Panel
(b) repeats FMF/HMF with ``K = n = 10``. FMF taps are complex: its response is drawn for
positive and negative frequencies. Each curve is normalized to its own peak.

Pass-band shift: ``SMF l = 10`` with ``T = 0.05, 0.1, 0.2, 0.4 s`` for ``g`` (k = 0) and
``g''`` (k = 2): the band moves down as ``1/T``; the gain scales as ``T^(1 - k)``.

Usage::

    python figures/modfunc_fig2_1.py            # writes figures/modfunc_fig2_1.png and
                                                # figures/modfunc_passband_shift.png
    python figures/modfunc_fig2_1.py --quick --outdir /tmp/figs
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

# run from a checkout without relying on how the package was installed
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jacobidiff import FIRFilter
from modfunc import FMF, HMF, JMF, SMF, ModulatingFunction

FS = 1000.0  # Ts = 1 ms
T = 0.1
L = 10


def fig2_1_functions(order: int = 2) -> dict[str, ModulatingFunction]:
    """The four families of Fig. 2.1; ``order`` is K of FMF and n of HMF."""
    return {"SMF": SMF(L, T), "JMF": JMF(L, L, T), "FMF": FMF(order, L, 0.0, T),
            "HMF": HMF(order, L, T)}


def magnitude_db(h: FIRFilter, f: NDArray[np.float64]) -> NDArray[np.float64]:
    """``20 log10 |H(f)|`` relative to the peak over ``+-f``, floored at -300 dB."""
    pos, neg = np.abs(h.response(f)), np.abs(h.response(-f))
    peak = max(pos.max(), neg.max())
    return np.asarray(20 * np.log10(np.maximum(pos / peak, 1e-15)))


def main(argv: list[str] | None = None) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse grid, low resolution")
    parser.add_argument("--outdir", type=Path, default=Path(__file__).resolve().parent)
    args = parser.parse_args(argv)
    points = 400 if args.quick else 6000
    dpi = 60 if args.quick else 150
    args.outdir.mkdir(parents=True, exist_ok=True)
    f = np.geomspace(0.5, FS / 2, points)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for ax, order in zip(axes, (2, 10), strict=True):
        for name, g in fig2_1_functions(order).items():
            h = g.fir(2, FS)
            (line,) = ax.semilogx(f, magnitude_db(h, f), label=g.label)
            if g.is_complex:
                ax.semilogx(f, magnitude_db(h, -f), ls=":", color=line.get_color(),
                            label=f"{name} at -f")
        ax.set_title(f"g'' filters, Ts = 1 ms, T = {T} s, l = {L}; FMF K = HMF n = {order}")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylim(-200, 5)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("|H| relative to its peak (dB)")
    fig.tight_layout()
    out1 = args.outdir / "modfunc_fig2_1.png"
    fig.savefig(out1, dpi=dpi)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, k in zip(axes, (0, 2), strict=True):
        for window in (0.05, 0.1, 0.2, 0.4):
            h = SMF(L, window).fir(k, FS)
            mag = np.abs(h.response(f))
            ax.semilogx(f, 20 * np.log10(np.maximum(mag, 1e-300)), label=f"T = {window} s")
        ax.set_title(f"SMF l = {L}: filter of g^({k}) for several windows")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("|H| (dB)")
        ax.set_ylim(-150 if k == 0 else -100, 20 if k == 0 else 60)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    out2 = args.outdir / "modfunc_passband_shift.png"
    fig.savefig(out2, dpi=dpi)
    plt.close(fig)
    return [out1, out2]


if __name__ == "__main__":
    for path in main():
        print(path)
