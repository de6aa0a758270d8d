"""Validation plots of the EMPS identification (writes figures/emps_*.png).

* ``emps_cross_test.png`` — force of the validation run (``DATA_EMPS_PULSES.mat``)
  predicted by the IDIM parameters of the estimation run, and the error;
* ``emps_resimulation.png`` — closed-loop re-simulation of both runs with the identified
  parameters and the benchmark's controller: position, velocity, acceleration and force,
  measured vs simulated, with the relative errors in the titles.

Run from the repository root: ``.venv/bin/python figures/emps_validation.py``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from robid.datasets import find_emps_file, load_emps
from robid.pipelines.emps import ButterworthCentralDifference, cross_test, identify
from robid.pipelines.emps_simulation import simulate_closed_loop, simulation_errors

OUT = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--out", type=Path, default=OUT, help="output directory (figures/)")
    out = parser.parse_args(argv).out
    out.mkdir(parents=True, exist_ok=True)
    run1 = load_emps(find_emps_file("DATA_EMPS.mat"))
    run2 = load_emps(find_emps_file("DATA_EMPS_PULSES.mat"))
    ident = identify(run1)
    X = ident.estimates
    ct = cross_test(ident, run2)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    t2 = run2.t[ct.system.first:ct.system.last + 1][-1::-10][::-1]
    pred = ct.system.W @ X
    ax1.plot(t2, ct.system.Y, lw=0.8, label="measured gtau·vir (decimated)")
    ax1.plot(t2, pred, lw=0.8, label="predicted with run-1 parameters")
    ax1.set_ylabel("force (N)")
    ax1.set_title(f"Cross test on DATA_EMPS_PULSES: ‖Y2−W2X‖/‖Y2‖ = "
                  f"{ct.relative_residual_percent:.2f} %, cond(W2) = {ct.cond:.2f}")
    ax1.legend(loc="upper right", fontsize=8)
    ax2.plot(t2, ct.system.Y - pred, lw=0.6, color="C3")
    ax2.set_ylabel("error (N)")
    ax2.set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out / "emps_cross_test.png", dpi=120)
    plt.close(fig)

    ref = ButterworthCentralDifference()
    fig, axes = plt.subplots(4, 2, figsize=(12, 10), sharex=True)
    for col, (name, run) in enumerate((("DATA_EMPS (estimation)", run1),
                                       ("DATA_EMPS_PULSES (validation)", run2))):
        sim = simulate_closed_loop(run, X)
        err = simulation_errors(sim, run, ref)
        _, qd, qdd = ref.derivatives(run.qm, run.fs, 2)
        rows = [("position (m)", run.qm, sim.q, err.position),
                ("velocity (m/s)", qd, sim.qd, err.velocity),
                ("acceleration (m/s²)", qdd, sim.qdd, err.acceleration),
                ("force (N)", run.force, sim.force, err.force)]
        for row, (label, meas, simv, e) in enumerate(rows):
            ax = axes[row, col]
            ax.plot(run.t, meas, lw=0.7, label="measured")
            ax.plot(run.t, simv, lw=0.7, alpha=0.8, label="re-simulated")
            ax.set_title(f"{name}: {label.split(' ')[0]} error {e:.3g} %", fontsize=9)
            if col == 0:
                ax.set_ylabel(label)
        axes[0, col].legend(loc="upper right", fontsize=8)
        axes[-1, col].set_xlabel("time (s)")
    fig.suptitle("Closed-loop re-simulation with the IDIM-OLS parameters "
                 f"M={X[0]:.2f} kg, Fv={X[1]:.2f} N s/m, Fc={X[2]:.2f} N, OF={X[3]:.2f} N")
    fig.tight_layout()
    fig.savefig(out / "emps_resimulation.png", dpi=110)
    plt.close(fig)
    print(f"cross test {ct.relative_residual_percent:.4f} %, cond {ct.cond:.4f}")
    for name, run in (("estimation", run1), ("validation", run2)):
        e = simulation_errors(simulate_closed_loop(run, X), run, ref)
        print(name, {k: round(v, 4) for k, v in e.as_dict().items()})
    print(f"wrote {out / 'emps_cross_test.png'} and {out / 'emps_resimulation.png'}")
    return 0 if np.isfinite(ct.relative_residual) else 1


if __name__ == "__main__":
    sys.exit(main())
