"""Generate the EMPS comparison table (all models x differentiators) into docs/emps.md.

Run from the repository root::

    .venv/bin/python figures/emps_comparison.py          # rewrite the table in docs/emps.md
    .venv/bin/python figures/emps_comparison.py --print  # only print it

The table sits between the markers ``<!-- BEGIN EMPS TABLE -->`` and
``<!-- END EMPS TABLE -->`` of docs/emps.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from robid.datasets import find_emps_file, load_emps
from robid.pipelines.emps_models import DIFFERENTIATORS, MODELS, EMPSModelResult, EMPSStudy

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "emps.md"
BEGIN, END = "<!-- BEGIN EMPS TABLE -->", "<!-- END EMPS TABLE -->"


def _cell(fit: EMPSModelResult, i: int) -> str:
    return f"{fit.estimates[i]:.4f} ({fit.relative_std_percent[i]:.3f} %)"


def build_table() -> str:
    """Markdown tables of every configuration on the two benchmark runs."""
    run1 = load_emps(find_emps_file("DATA_EMPS.mat"))
    run2 = load_emps(find_emps_file("DATA_EMPS_PULSES.mat"))
    configs = [EMPSStudy("idim", "butterworth", matlab_compat=True),
               EMPSStudy("idim", "butterworth", matlab_compat=False)]
    configs += [EMPSStudy(m, d, matlab_compat=False) for m in MODELS for d in DIFFERENTIATORS
                if not (m == "idim" and d == "butterworth")]
    head = ("| model | differentiator | processing | M kg | Fv N s/m | Fc N | OF N | cond(W) "
            "| residual % | equations | cross test % | cond(W2) |")
    lines = [head, "|" + "---|" * 12]
    for study in configs:
        fit = study.fit(run1)
        pred = study.predict(fit, run2)
        proc = ("MATLAB-compatible, std(e)" if study.matlab_compat and study.model == "idim"
                else "scipy defaults, ‖e‖/√(r−c)")
        diff = "Butterworth + central diff." if study.differentiator == "butterworth" else (
            "central Jacobi (" + fit.label.split("T=")[1] + (
                ", source's" if study.differentiator == "jacobi-source" else ", tuned") + ")")
        lines.append(
            f"| {study.model} | {diff} | {proc} | " + " | ".join(_cell(fit, i) for i in range(4))
            + f" | {fit.cond:.4f} | {fit.relative_residual_percent:.4f} | {fit.n_equations} | "
            f"{pred.relative_residual_percent:.4f} | {pred.cond:.4f} |")
    asym = []
    for model in MODELS:
        study = EMPSStudy(model, "butterworth", matlab_compat=model == "idim", asymmetric=True)
        fit = study.fit(run1)
        pred = study.predict(fit, run2)
        asym.append(f"| {model} | " + " | ".join(
            f"{fit.estimates[i]:.4f} ({fit.relative_std_percent[i]:.3f} %)" for i in range(5))
            + f" | {fit.cond:.4f} | {fit.relative_residual_percent:.4f} | "
              f"{pred.relative_residual_percent:.4f} |")
    flex = []
    from robid.pipelines.emps_flexible import (
        butterworth_filters,
        identify_motor_only,
        jacobi_filters,
        tuned_jacobi_filters,
    )

    for name, run in (("DATA_EMPS", run1), ("DATA_EMPS_PULSES", run2)):
        for label, filt in (("Butterworth 6 @ 100 Hz", butterworth_filters(run.fs)),
                            ("central Jacobi, tuned", tuned_jacobi_filters(run.fs)),
                            ("central Jacobi, source's windows", jacobi_filters(run.fs))):
            mo = identify_motor_only(run, filt)
            o, rs, p = mo.result.estimates, mo.result.relative_std, mo.physical
            flex.append(f"| {name} | {label} | " + " | ".join(
                f"{o[i]:.4g} ({rs[i]:.2g} %)" for i in range(7))
                + f" | {mo.result.relative_residual_percent:.3f} | {p.ZZ1:.2f} | {p.ZZ2:.2f} "
                  f"| {p.K12:.3g} |")
    flex_head = ("| run | differentiator | o1 s² | o2 kg s² | o3 N s³/m | o4 kg | o5 N s/m "
                 "| o6 N | o7 N | residual % | ZZ1 kg | ZZ2 kg | K12 N/m |")
    asym_head = ("| model | M kg | Fv_pos N s/m | Fv_neg N s/m | Fc_pos N | Fc_neg N | cond(W) "
                 "| residual % | cross test % |")
    return ("Estimates with their relative standard deviation in parentheses. Estimation run "
            "`DATA_EMPS.mat`; cross test = the same model's system built on "
            "`DATA_EMPS_PULSES.mat`, predicted with the estimation run's parameters. "
            "Residuals of different models are relative to different left-hand sides "
            "(force for IDIM, power for the power model, energy increments for the energy "
            "model, modulated power for MF + power) and are comparable only within a model.\n\n"
            + "\n".join(lines) + "\n\nAsymmetric friction (Butterworth differentiator; the "
            "offset is absorbed by `Fc_pos`, `Fc_neg`):\n\n" + asym_head + "\n|" + "---|" * 9
            + "\n" + "\n".join(asym) + "\n\nFlexible model with the motor position and "
            "force only (3.33), `o1..o7` with relative standard deviations, and the physical "
            "parameters recovered by (3.34)-(3.36):\n\n" + flex_head + "\n|" + "---|" * 13
            + "\n" + "\n".join(flex) + "\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--print", action="store_true", help="print only, do not edit docs")
    args = parser.parse_args(argv)
    table = build_table()
    if args.print:
        print(table)
        return 0
    text = DOC.read_text()
    if BEGIN not in text or END not in text:
        print(f"{DOC}: markers {BEGIN} / {END} not found", file=sys.stderr)
        return 2
    pre, rest = text.split(BEGIN, 1)
    _, post = rest.split(END, 1)
    DOC.write_text(pre + BEGIN + "\n" + table + END + post)
    print(f"wrote the table into {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
