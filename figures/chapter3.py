"""Regenerate the source's Figures 3.1–3.7 and 4.1 (PNG) with jacobidiff.

Run from the repository root::

    python -m figures.chapter3            # full resolution, into figures/
    python -m figures.chapter3 --quick    # small and fast (CI), same content
    python -m figures.chapter3 --out DIR  # elsewhere

Configurations (thesis §3.2.2, §3.3.3, §4.1.1, SPEC errata):

* test signal ``sin(2 pi 4 t) + sin(2 pi 9 t) + sin(2 pi 15 t)`` at 1 kHz;
* causal: Jacobi ``n = 2, kappa = mu = 2, q = 1`` (the source's "q = 2", see SPEC §2
  errata), ``T = 0.054 s``, optimal ``xi`` (delay 0.0189 s), trapezoidal rule; against a
  linear-phase FIR (``N_f = 39``, 25 Hz) and a forward Butterworth (order 4, 25 Hz), both
  followed by two backward differences ``(1 - z^-2) / (2 Ts)``; noise uniform in
  ``[-0.3, 0.3]`` plus ``0.2 sin(2 pi 200 t)``;
* central: Jacobi ``kappa = mu = 12, q = 6, T = 0.21 s`` (trapezoidal; ``edges="shrink"``)
  against a zero-phase Butterworth (order 6 per pass, 25 Hz) and central differences; noise
  normal (std 0.2) plus ``0.2 sin(2 pi 200 t)`` plus ``0.2 * Poisson(0.1)``;
* Figure 4.1: central ``kappa = mu = 2, q = 2`` at 100 Hz against the zero-phase
  Butterworth (order 6 per pass, 8 Hz) + central differences for orders 0, 1, 2, with the
  windows the source picked by eye (0.16 / 0.24 / 0.28 s) and with
  :func:`jacobidiff.design` tuned to the Butterworth's own ``-3dB`` cutoff.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
FS = 1000.0
FREQS = (4.0, 9.0, 15.0)


@dataclass(frozen=True)
class Settings:
    """Resolution knobs: the quick mode only lowers these, never the configurations."""

    duration: float
    dpi: int
    points: int


FULL = Settings(duration=2.0, dpi=120, points=3000)
QUICK = Settings(duration=0.6, dpi=50, points=400)


def signal_and_derivatives(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The test signal and its exact first and second derivatives."""
    x = sum(np.sin(2 * np.pi * f * t) for f in FREQS)
    dx = sum(2 * np.pi * f * np.cos(2 * np.pi * f * t) for f in FREQS)
    ddx = sum(-((2 * np.pi * f) ** 2) * np.sin(2 * np.pi * f * t) for f in FREQS)
    return np.asarray(x), np.asarray(dx), np.asarray(ddx)


def noise_causal(t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """§3.2.2: uniform noise of amplitude 0.3 plus a 200 Hz sinusoid of amplitude 0.2."""
    return rng.uniform(-0.3, 0.3, t.size) + 0.2 * np.sin(2 * np.pi * 200 * t)


def noise_central(t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """§3.3.3: normal (0.2) + 200 Hz sinusoid (0.2) + Poisson (lambda 0.1, amplitude 0.2)."""
    return (0.2 * rng.normal(size=t.size) + 0.2 * np.sin(2 * np.pi * 200 * t)
            + 0.2 * rng.poisson(0.1, t.size))


def causal_filters() -> list[Any]:
    """The three on-line second-derivative estimators of Figures 3.1–3.2."""
    from jacobidiff import ButterworthDifference, CausalJacobi, FIRDifference

    jac = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054, xi="optimal")
    return [jac.fir(FS, rule="trapezoidal"),
            FIRDifference(order=2, numtaps=39, cutoff=25.0).realize(FS),
            ButterworthDifference(order=2, filter_order=4, cutoff=25.0,
                                  zero_phase=False).realize(FS)]


def central_filters(order: int = 2) -> list[Any]:
    """Central Jacobi and the zero-phase Butterworth baseline of Figures 3.4–3.6."""
    from jacobidiff import ButterworthDifference, CentralJacobi

    return [CentralJacobi(order=order, kappa=12.0, mu=12.0, q=6, T=0.21).fir(FS, "trapezoidal"),
            ButterworthDifference(order=order, filter_order=6, cutoff=25.0).realize(FS)]


def _rmse(a: np.ndarray, b: np.ndarray) -> float:
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2)))


def fig3_1(s: Settings, out: Path) -> Path:
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(31)
    t = np.arange(int(s.duration * FS) + 1) / FS
    x, _, ddx = signal_and_derivatives(t)
    meas = x + noise_causal(t, rng)
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(t, meas, lw=0.6, label="measured")
    ax[0].plot(t, x, "k", lw=1, label="signal")
    ax[1].plot(t, ddx, "k", lw=1.2, label="true acceleration")
    ax[2].plot(t, ddx, "k", lw=1.2, label="true acceleration")
    for filt in causal_filters():
        y = filt.apply(meas)
        truth_delayed = np.interp(t - filt.delay, t, ddx, left=np.nan)
        err = _rmse(y, truth_delayed)
        ax[1].plot(t, y, lw=0.8, label=f"{filt.name}")
        ax[2].plot(t - filt.delay, y, lw=0.8,
                   label=f"shifted by {1e3 * filt.delay:.1f} ms, RMSE {err:.0f}")
    ax[0].set_title("Fig. 3.1 — causal acceleration estimates (1 kHz, uniform 0.3 + 200 Hz 0.2)")
    ax[1].set_ylabel("x'' (raw time stamps)")
    ax[2].set_ylabel("x'' (shifted by delay)")
    ax[2].set_xlabel("time (s)")
    for a in ax:
        a.legend(fontsize=7, loc="upper right")
        a.grid(alpha=0.3)
    return _save(fig, out / "fig3_1_causal_acceleration.png", s)


def fig3_2(s: Settings, out: Path) -> Path:
    from jacobidiff import CausalJacobi, bode_plot
    from jacobidiff.continuous import continuous_response

    f = np.geomspace(0.1, FS / 2, s.points)
    cont = continuous_response(CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054), f)
    fig, _ = bode_plot([*causal_filters(), cont], f, log_frequency=True,
                       title="Fig. 3.2 — Bode plots of the causal second-order differentiators")
    return _save(fig, out / "fig3_2_causal_bode.png", s)


def fig3_3(s: Settings, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from jacobidiff import CausalJacobi

    base = {"kappa": 2.0, "mu": 2.0, "q": 1, "T": 0.054}
    sweeps: list[tuple[str, Sequence[float]]] = [
        ("kappa", (0.0, 0.5, 0.94, 2.0, 4.0)), ("mu", (0.0, 1.0, 2.0, 4.0, 6.0)),
        ("q", (0, 1, 2, 3)), ("T", (0.03, 0.054, 0.1, 0.2))]
    f = np.geomspace(0.5, FS / 2, s.points)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True, sharey=True)
    for ax, (name, values) in zip(axes.ravel(), sweeps, strict=True):
        for v in values:
            par = dict(base)
            par[name] = v
            filt = CausalJacobi(order=2, kappa=float(par["kappa"]), mu=float(par["mu"]),
                                q=int(par["q"]), T=float(par["T"])).fir(FS, "trapezoidal")
            r = filt.frequency_response(f)
            ax.semilogx(f, r.magnitude_db, lw=0.9,
                        label=f"{name}={v:g}: fc={filt.cutoff():.1f} Hz")
        ax.semilogx(f, 40 * np.log10(2 * np.pi * f), "k--", lw=0.8, label="ideal s²")
        ax.set_title(f"varying {name} (others κ=μ=2, q=1, T=0.054 s)", fontsize=9)
        ax.set_ylim(-40, 120)
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("frequency (Hz)")
    for ax in axes[:, 0]:
        ax.set_ylabel("magnitude (dB)")
    fig.suptitle("Fig. 3.3 — causal Jacobi parameters (n = 2, Ts = 1 ms, trapezoidal)")
    return _save(fig, out / "fig3_3_causal_parameters.png", s)


def fig3_4(s: Settings, out: Path) -> Path:
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(34)
    t = np.arange(int(max(s.duration, 0.5) * FS) + 1) / FS
    x, dx, ddx = signal_and_derivatives(t)
    meas = x + noise_central(t, rng)
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for row, (order, truth) in enumerate(((1, dx), (2, ddx))):
        jac, bw = central_filters(order)
        yj = jac.apply(meas)  # NaN where the window is incomplete (first / last T/2)
        yb = bw.apply(meas, edges="shrink")
        inner = np.isfinite(yj)
        for filt, y in ((jac, yj), (bw, yb)):
            ax[row].plot(t, y - truth, lw=0.7, label=(
                f"{filt.name}: RMSE {_rmse(y[inner], truth[inner]):.2f} (interior), "
                f"{_rmse(y, truth):.2f} (all defined)"))
        span = np.nanmax(np.abs(yj - truth))
        ax[row].set_ylim(-1.5 * span, 1.5 * span)
        ax[row].set_ylabel(["velocity error", "acceleration error"][row])
        ax[row].legend(fontsize=7)
        ax[row].grid(alpha=0.3)
    ax[0].set_title("Fig. 3.4 — central estimates, errors (normal + 200 Hz + Poisson noise); "
                    "Jacobi only where its window is complete", fontsize=9)
    ax[1].set_xlabel("time (s)")
    return _save(fig, out / "fig3_4_central_errors.png", s)


def fig3_5_6(s: Settings, out: Path) -> list[Path]:
    from jacobidiff import CentralJacobi, bode_plot
    from jacobidiff.continuous import continuous_response

    f = np.geomspace(0.1, FS / 2, s.points)
    cont = continuous_response(CentralJacobi(order=2, kappa=12.0, mu=12.0, q=6, T=0.21), f)
    fig, _ = bode_plot([*central_filters(), cont], f, log_frequency=True, phase=False,
                       title="Fig. 3.5 — magnitude, central second-order differentiators")
    p5 = _save(fig, out / "fig3_5_central_magnitude.png", s)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6))
    for filt in central_filters():
        ax.semilogx(f, filt.frequency_response(f).phase_deg, lw=0.9, label=filt.name)
    ax.axhline(180.0, color="k", ls="--", lw=0.8, label="ideal s²")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("phase (deg, unwrapped)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("Fig. 3.6 — phase, central second-order differentiators")
    return [p5, _save(fig, out / "fig3_6_central_phase.png", s)]


def fig3_7(s: Settings, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from jacobidiff import CentralJacobi

    sweeps: list[tuple[str, Sequence[float]]] = [
        ("kappa=mu", (2.0, 6.0, 12.0, 20.0)), ("q", (2, 4, 6, 8)), ("T", (0.1, 0.21, 0.3, 0.4))]
    f = np.geomspace(0.5, FS / 2, s.points)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for ax, (name, values) in zip(axes, sweeps, strict=True):
        for v in values:
            k = float(v) if name == "kappa=mu" else 12.0
            q = int(v) if name == "q" else 6
            T = float(v) if name == "T" else 0.21
            filt = CentralJacobi(order=2, kappa=k, mu=k, q=q, T=T).fir(FS, "trapezoidal")
            ax.semilogx(f, filt.frequency_response(f).magnitude_db, lw=0.9,
                        label=f"{name}={v:g}: fc={filt.cutoff():.1f} Hz")
        ax.semilogx(f, 40 * np.log10(2 * np.pi * f), "k--", lw=0.8, label="ideal s²")
        ax.set_title(f"varying {name} (others κ=μ=12, q=6, T=0.21 s)", fontsize=9)
        ax.set_ylim(-60, 120)
        ax.set_xlabel("frequency (Hz)")
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("magnitude (dB)")
    fig.suptitle("Fig. 3.7 — central Jacobi parameters (n = 2, Ts = 1 ms, trapezoidal)")
    return _save(fig, out / "fig3_7_central_parameters.png", s)


def fig4_1(s: Settings, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from jacobidiff import ButterworthDifference, CentralJacobi, design

    fs = 100.0
    f = np.geomspace(0.05, fs / 2, s.points)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for order, source_T, ax in zip((0, 1, 2), (0.16, 0.24, 0.28), axes, strict=True):
        source = CentralJacobi(order=order, kappa=2.0, mu=2.0, q=2, T=source_T).fir(
            fs, "trapezoidal")
        bw = ButterworthDifference(order=order, filter_order=6, cutoff=8.0).realize(fs)
        # tuned to the Butterworth's own -3 dB point (of |H| / w^n), which is below 8 Hz
        tuned = design(order=order, cutoff=bw.cutoff(), fs=fs, kind="central", kappa=2.0,
                       mu=2.0, q=2, rule="trapezoidal")
        for filt, label in ((source, f"Jacobi T={source_T:g} s (source)"),
                            (tuned.filter, f"Jacobi T={tuned.T:g} s (design)"),
                            (bw, "Butterworth 6x2 @8 Hz + diff")):
            ax.semilogx(f, filt.frequency_response(f).magnitude_db, lw=0.9,
                        label=f"{label}: fc={filt.cutoff():.2f} Hz")
        with np.errstate(divide="ignore"):
            ax.semilogx(f, 20 * order * np.log10(2 * np.pi * f), "k--", lw=0.8,
                        label=f"ideal s^{order}")
        ax.axvline(8.0, color="grey", lw=0.6)
        ax.set_ylim(-80, 20 * order * np.log10(2 * np.pi * 50) + 10)
        ax.set_title(["position", "velocity", "acceleration"][order], fontsize=9)
        ax.set_xlabel("frequency (Hz)")
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("magnitude (dB)")
    fig.suptitle("Fig. 4.1 — central Jacobi (κ=μ=2, q=2) tuned to 8 Hz at 100 Hz")
    return _save(fig, out / "fig4_1_tuning_8hz.png", s)


def _save(fig: Any, path: Path, s: Settings) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=s.dpi)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Write every figure; prints one line per file."""
    import matplotlib

    matplotlib.use("Agg")
    parser = argparse.ArgumentParser(prog="python -m figures.chapter3", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="small, fast figures (CI)")
    parser.add_argument("--out", default=str(HERE), help="output directory (default figures/)")
    args = parser.parse_args(argv)
    s = QUICK if args.quick else FULL
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [fig3_1(s, out), fig3_2(s, out), fig3_3(s, out), fig3_4(s, out), *fig3_5_6(s, out),
             fig3_7(s, out), fig4_1(s, out)]
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
