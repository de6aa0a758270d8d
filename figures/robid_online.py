"""Figures of the online studies (tracking error and estimated parameters over time).

* ``robid_online_iterative.png`` — §3.4 IDIM-ILIC: tracking error of both joints and the
  estimates of ``ZZ1R``, ``ZZ2``, ``LMX2``, ``LMY2`` used by the controller (full: the
  abrupt change ``ZZ1R -> 8`` at 9 s; cf. the source's Figs. 3.9, 3.10, 3.12, 3.13);
* ``robid_online_simplified.png`` — chapter 5: tracking error and ``M_hat`` vs the true
  ``M(q(t))`` with the inertia changes at 2 s and 5 s, and the 30 dB run with high gains
  (cf. Figs. 5.7-5.9);
* ``robid_online_didim.png`` — §1.4 DIDIM: parameter errors and torque residual per
  Gauss–Newton iteration, with the IDIM-OLS errors on the same noisy data;
* ``robid_online_payload.png`` — §2.3.3: tracking error of the 4R carrying the unknown
  payload and the errors of the payload estimates (vs Table 2.5).

Run from the repository root: ``.venv/bin/python figures/robid_online.py [--quick]``
(``--quick``: reduced lengths, as in the default test run).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent


def _save(fig: Any, path: Path, quick: bool) -> Path:
    """Lay out, write (lower resolution in quick mode) and close ``fig``."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=90 if quick else 120)
    plt.close(fig)
    return path


def iterative_figure(quick: bool, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from robid.online.studies import iterative_run
    from robid.robots import TwoR

    run, ctrl = iterative_run(9.0 if quick else 18.0, jump=not quick)
    t, Xh = ctrl.history()
    X = run.plant_parameters
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for j in range(2):
        axes[0, j].plot(run.t, run.tracking_error[:, j], lw=0.8)
        axes[0, j].axhline(0.02, color="k", ls=":", lw=0.8)
        axes[0, j].axhline(-0.02, color="k", ls=":", lw=0.8)
        axes[0, j].set_ylim(-0.1, 0.1)
        axes[0, j].set_title(f"tracking error q{j + 1} (rad); +-0.02 dotted")
    names = TwoR().parameter_names
    for k, ax in zip(range(4), axes[1:].ravel(), strict=True):
        ax.plot(t, Xh[:, k], label="estimate used by the controller")
        ax.plot(run.t, X[:, k], "k--", lw=0.8, label="true")
        for r in ctrl.records:
            ax.axvline(r.t, color="0.8", lw=0.6, zorder=0)
        ax.set_title(names[k])
        if k == 0:
            ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle("IDIM-ILIC (§3.4): IDIM at 4.5 s, then every 3 s on the last 4.5 s; causal "
                 "Jacobi kappa=0.94, mu=0, q=3, T=0.05/0.1/0.15 s")
    return _save(fig, out / "robid_online_iterative.png", quick)


def simplified_figure(quick: bool, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from robid.online.simplified import true_simplified_terms
    from robid.online.studies import simplified_run
    from robid.robots import TwoR

    dur = 6.0 if quick else 8.0
    run, ctrl = simplified_run(dur)
    noisy, _ = simplified_run(4.0 if quick else dur, jumps=False, w=(20.0, 20.0),
                                  snr_db=30.0)
    _, Mh, _ = ctrl.history()
    robot = TwoR()
    Mt = np.concatenate([true_simplified_terms(robot, run.plant_parameters[k], run.q[k:k + 1],
                                               run.qd[k:k + 1])[0] for k in range(run.t.size)])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    axes[0, 0].plot(run.t, run.tracking_error, lw=0.8)
    axes[0, 0].set_title("tracking error (rad), ZZ1R 3.5 -> 5 (2 s) -> 4 (5 s)")
    axes[0, 1].plot(run.t, Mh[:, 0, 0], label="M11 estimate")
    axes[0, 1].plot(run.t, Mt[:, 0, 0], "k--", lw=0.8, label="true M11(q(t))")
    axes[0, 1].set_ylim(0, 7)
    axes[0, 1].legend(fontsize=8)
    axes[0, 1].set_title("inertia estimate")
    axes[1, 0].plot(run.t, Mh[:, 0, 1], label="M12 estimate")
    axes[1, 0].plot(run.t, Mt[:, 0, 1], "k--", lw=0.8, label="true M12")
    axes[1, 0].plot(run.t, Mh[:, 1, 1], label="M22 estimate")
    axes[1, 0].plot(run.t, Mt[:, 1, 1], "k:", lw=0.8, label="true M22")
    axes[1, 0].set_ylim(-0.2, 0.6)
    axes[1, 0].legend(fontsize=8)
    axes[1, 1].plot(noisy.t, noisy.tracking_error, lw=0.6)
    axes[1, 1].set_title("30 dB noise, gains w = 20 rad/s: tracking error (rad)")
    for ax in axes.ravel():
        ax.set_xlabel("t (s)")
    fig.suptitle("Chapter 5: simplified model, 0.1 s JMF (5.9) estimator, adaptive control")
    return _save(fig, out / "robid_online_simplified.png", quick)


def didim_figure(quick: bool, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from robid.online.studies import PARAMS, didim_experiment

    r = didim_experiment(quick)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    x = np.arange(len(PARAMS))
    ax1.bar(x - 0.2, np.abs(r["didim_error_percent"]), 0.4, label="DIDIM")
    ax1.bar(x + 0.2, np.abs(r["idim_error_percent"]), 0.4, label="IDIM-OLS")
    ax1.set_xticks(x, PARAMS)
    ax1.set_yscale("log")
    ax1.set_ylabel("|relative error| (%)")
    ax1.legend()
    ax1.set_title("2R, 30 dB, same data")
    ax2.semilogy(np.arange(1, r["iterations"] + 1), r["relative_residuals"], "o-")
    ax2.set_xlabel("Gauss-Newton iteration")
    ax2.set_ylabel("||tau - tau_sim|| / ||tau||")
    ax2.set_title(f"DIDIM from 0.5 X: {r['iterations']} Gauss-Newton steps")
    return _save(fig, out / "robid_online_didim.png", quick)


def payload_figure(quick: bool, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from robid.online.payload import PAYLOAD_DELTA, SOURCE_2_5, identify_payload, payload_experiment

    robot, X, clean = payload_experiment(4.0 if quick else 10.0, snr_db=None)
    noisy = clean.with_noise(30.0, seed=0)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4), gridspec_kw={"width_ratios": [1, 2]})
    ax1.plot(clean.t, clean.q_ref - clean.q, lw=0.8)
    ax1.set_xlabel("t (s)")
    ax1.set_title("tracking error (rad): controller ignores the payload", fontsize=9)
    names = ["XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M"]
    x = np.arange(10)
    rows = [("IDIM-OLS, 10 Hz", identify_payload(noisy, robot, X, "idim", q_cutoff=10.0)),
            ("MF + power, 10 Hz", identify_payload(noisy, robot, X, "mf-power", q_cutoff=10.0)),
            ("IDIM-OLS, source filters", identify_payload(noisy, robot, X, "idim"))]
    width = 0.2
    for i, (label, res) in enumerate(rows):
        ax2.bar(x + (i - 1.5) * width, res.estimates - PAYLOAD_DELTA, width, label=label)
    ax2.bar(x + 1.5 * width, np.array(SOURCE_2_5["IDIM-OLS"]) - PAYLOAD_DELTA, width,
            label="Table 2.5 IDIM-OLS", color="0.6")
    ax2.axhline(0, color="k", lw=0.6)
    ax2.set_xticks(x, [f"d{n}" for n in names])
    ax2.set_ylabel("estimate - true (SI)")
    ax2.legend(fontsize=8)
    ax2.set_title("payload of the 4R at 30 dB (one noise seed)", fontsize=9)
    return _save(fig, out / "robid_online_payload.png", quick)


def main(argv: Sequence[str] | None = None) -> int:
    """Write every figure; prints one path per line."""
    import matplotlib

    matplotlib.use("Agg")
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="reduced lengths (CI)")
    parser.add_argument("--out", default=str(HERE), help="output directory (default figures/)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for p in (iterative_figure(args.quick, out), simplified_figure(args.quick, out),
              didim_figure(args.quick, out), payload_figure(args.quick, out)):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
