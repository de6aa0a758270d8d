"""Every identification model x differentiator on the EMPS runs (EMPSStudy)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from emps_data import emps_file

from robid.datasets import EMPSRun, load_emps
from robid.pipelines.emps_models import DIFFERENTIATORS, MODELS, EMPSModelResult, EMPSStudy

REFERENCE = np.array([95.1089, 203.5034, 20.3935, -3.1648])




@pytest.fixture(scope="module")
def fits(run1: EMPSRun) -> dict[tuple[str, str], EMPSModelResult]:
    return {(m, d): EMPSStudy(m, d).fit(run1) for m in MODELS for d in DIFFERENTIATORS
            if d != "jacobi-source"}


def test_study_reproduces_the_reference_idim(fits: dict[tuple[str, str], EMPSModelResult]
                                             ) -> None:
    ref = fits[("idim", "butterworth")]
    assert np.round(ref.estimates, 4).tolist() == REFERENCE.tolist()
    assert ref.residual_scale == "std"


def test_all_models_agree_on_the_inertia_and_friction(
        fits: dict[tuple[str, str], EMPSModelResult]) -> None:
    for (model, diff), fit in fits.items():
        assert fit.names == ("M", "Fv", "Fc", "OF"), (model, diff)
        assert fit.estimates[0] == pytest.approx(REFERENCE[0], rel=0.01), (model, diff)
        assert fit.estimates[1] == pytest.approx(REFERENCE[1], rel=0.06), (model, diff)
        assert fit.estimates[2] == pytest.approx(REFERENCE[2], rel=0.06), (model, diff)
        assert np.all(fit.relative_std_percent < 2.0)
        assert 20.0 < fit.cond < 50.0 and fit.relative_residual_percent < 5.0
        np.testing.assert_allclose(fit.relative_std_percent,
                                   100 * fit.std / np.abs(fit.estimates), rtol=1e-12)
        # the differentiator matters little once both have the same bandwidth
        other = fits[(model, "jacobi" if diff == "butterworth" else "butterworth")]
        np.testing.assert_allclose(fit.estimates[:3], other.estimates[:3], rtol=2e-3)


@pytest.mark.parametrize("model", MODELS)
def test_predicting_the_fitted_run_gives_the_fit_residual(run1: EMPSRun, model: str,
                                                          fits: dict[tuple[str, str],
                                                                     EMPSModelResult]) -> None:
    study = EMPSStudy(model, "butterworth")
    fit = fits[(model, "butterworth")]
    pred = study.predict(fit, run1)
    assert pred.relative_residual_percent == pytest.approx(fit.relative_residual_percent,
                                                           rel=1e-9)
    assert pred.cond == pytest.approx(fit.cond, rel=1e-9)
    assert pred.n_equations == fit.n_equations


def test_cross_test_on_the_validation_run(fits: dict[tuple[str, str], EMPSModelResult]) -> None:
    run2 = load_emps(emps_file("DATA_EMPS_PULSES.mat"))
    for model in MODELS:
        pred = EMPSStudy(model, "butterworth").predict(fits[(model, "butterworth")], run2)
        assert 2.0 < pred.relative_residual_percent < 8.0
        assert 20.0 < pred.cond < 50.0


def test_source_windows_are_too_long_for_thisemps_file(
        run1: EMPSRun, fits: dict[tuple[str, str], EMPSModelResult]) -> None:
    """The source's windows (0.1/0.2/0.24 s) cut at 7-14 Hz: the 100 Hz dynamics are lost."""
    from robid.pipelines.emps import jacobi_bank
    from robid.pipelines.emps_models import SOURCE_WINDOWS

    tuned = jacobi_bank(run1.fs, windows_s=SOURCE_WINDOWS)
    assert max(tuned.cutoffs_hz) < 15.0
    src = EMPSStudy("idim", "jacobi-source").fit(run1)
    assert src.relative_residual_percent > 5 * fits[("idim", "jacobi")].relative_residual_percent
    assert abs(src.estimates[0] / REFERENCE[0] - 1) > 0.05


def test_study_validation(run1: EMPSRun, fits: dict[tuple[str, str], EMPSModelResult]) -> None:
    with pytest.raises(ValueError, match="model must be one of"):
        EMPSStudy("dnn")
    with pytest.raises(ValueError, match="differentiator must be one of"):
        EMPSStudy("idim", "euler")
    with pytest.raises(ValueError, match="do not belong to this study's robot"):
        EMPSStudy("idim", asymmetric=True).predict(fits[("idim", "butterworth")], run1)


def test_docs_table_is_the_generated_one() -> None:
    """docs/emps.md holds exactly what figures/emps_comparison.py generates."""
    import importlib.util

    emps_file("DATA_EMPS.mat")
    emps_file("DATA_EMPS_PULSES.mat")
    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("emps_comparison",
                                                  root / "figures" / "emps_comparison.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    text = (root / "docs" / "emps.md").read_text()
    block = text.split(module.BEGIN, 1)[1].split(module.END, 1)[0]
    assert block == "\n" + module.build_table()
