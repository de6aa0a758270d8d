"""The benchmark's IDIM-OLS on the real EMPS data: published values to the 4th decimal."""

from __future__ import annotations

import numpy as np
import pytest

from robid.datasets import EMPSRun
from robid.pipelines.emps import (
    ButterworthCentralDifference,
    EMPSIdentification,
    FilterBank,
    TunedJacobi,
    cross_test,
    cutoff_hz,
    identify,
    jacobi_bank,
)
from robid.robots.emps import EMPSRigid

PUBLISHED = {"estimates": [95.1089, 203.5034, 20.3935, -3.1648],
             "relative_std": [0.1141, 0.5631, 0.4964, 1.4021],
             "cond": 25.9883, "relative_residual_percent": 4.0834}





@pytest.fixture(scope="module")
def reference(run1: EMPSRun) -> EMPSIdentification:
    return identify(run1)


def test_published_values_to_the_fourth_decimal(reference: EMPSIdentification) -> None:
    res = reference.result
    assert res.names == ["M", "Fv", "Fc", "OF"]
    assert np.round(res.estimates, 4).tolist() == PUBLISHED["estimates"]
    assert np.round(reference.relative_std_percent, 4).tolist() == PUBLISHED["relative_std"]
    assert round(res.cond, 4) == PUBLISHED["cond"]
    assert round(res.relative_residual_percent, 4) == PUBLISHED["relative_residual_percent"]
    assert res.n_equations == 2480
    assert reference.system.first == 49 and reference.system.last == 24840


def test_statistics_against_an_independent_solve(reference: EMPSIdentification) -> None:
    """numpy lstsq + explicit (W'W)^-1 + std(e, ddof=1), as the benchmark script computes them."""
    W, Y = reference.system.W, reference.system.Y
    X, *_ = np.linalg.lstsq(W, Y, rcond=None)
    e = Y - W @ X
    std = np.std(e, ddof=1) * np.sqrt(np.diag(np.linalg.inv(W.T @ W)))
    np.testing.assert_allclose(reference.estimates, X, rtol=1e-10)
    np.testing.assert_allclose(reference.std, std, rtol=1e-8)
    spec = np.linalg.norm(e) / np.sqrt(W.shape[0] - W.shape[1])
    np.testing.assert_allclose(reference.result.std,
                               spec * np.sqrt(np.diag(np.linalg.inv(W.T @ W))), rtol=1e-8)
    assert reference.result.cond == pytest.approx(np.linalg.cond(W), rel=1e-10)
    assert reference.result.relative_residual == pytest.approx(
        np.linalg.norm(e) / np.linalg.norm(Y), rel=1e-10)


def test_residual_scale_spec_changes_the_fourth_decimal(run1: EMPSRun) -> None:
    spec = identify(run1, residual_scale="spec")
    rel = np.round(spec.relative_std_percent, 4).tolist()
    assert rel[0] == PUBLISHED["relative_std"][0]  # M agrees ...
    assert rel[1:] != PUBLISHED["relative_std"][1:]  # ... the others do not
    with pytest.raises(ValueError, match="residual_scale must be one of"):
        identify(run1, residual_scale="mad")


def test_scipy_defaults_differ_in_the_fourth_significant_digit(run1: EMPSRun) -> None:
    plain = identify(run1, matlab_compat=False)
    est = plain.estimates
    assert round(est[0], 2) == pytest.approx(95.10)  # the README's "M about 95.10"
    assert est[0] != pytest.approx(95.1089, abs=5e-5)
    assert abs(est[1] - 203.5034) > 0.1  # Fv moves in the 4th significant digit
    np.testing.assert_allclose(est, PUBLISHED["estimates"], rtol=5e-3)


def test_butterworth_reference_cutoff_is_analytic() -> None:
    ref = ButterworthCentralDifference()
    f = np.arange(1e-3, 500.0, 0.01)
    # order 0: forward-backward magnitude 1 / (1 + (f/fc)^8) reaches 1/sqrt(2) here
    assert cutoff_hz(ref.amplitude(f, 1000.0, 0), f) == pytest.approx(
        100.0 * (np.sqrt(2.0) - 1.0) ** (1 / 8), rel=1e-6)


@pytest.fixture(scope="module")
def tuned(run1: EMPSRun) -> TunedJacobi:
    return jacobi_bank(run1.fs)


def test_jacobi_bank_matches_the_reference_bandwidth(tuned: TunedJacobi) -> None:
    f = np.arange(1e-3, 500.0, 0.01)
    for n, fir in enumerate(tuned.bank.filters):
        assert fir.order == n and fir.delay == 0.0 and fir.lead == (fir.ntaps - 1) // 2
        # independent DTFT of the taps (centred), normalized amplitude, -3 dB crossing
        k = np.arange(fir.ntaps) - fir.lead
        H = np.abs(np.exp(-2j * np.pi * np.outer(f, k) / fir.fs) @ fir.taps)
        amp = H / (2 * np.pi * f) ** n
        assert cutoff_hz(amp, f) == pytest.approx(tuned.cutoffs_hz[n], rel=2e-3)
        # the closest achievable even window: within one step of the target
        assert abs(tuned.cutoffs_hz[n] - tuned.targets_hz[n]) < 0.06 * tuned.targets_hz[n]


def test_jacobi_identification_is_close_to_the_reference(
        run1: EMPSRun, tuned: TunedJacobi, reference: EMPSIdentification) -> None:
    jac = identify(run1, differentiator=tuned.bank)
    np.testing.assert_allclose(jac.estimates[:3], reference.estimates[:3], rtol=5e-3)
    assert jac.estimates[3] == pytest.approx(reference.estimates[3], abs=0.05)
    assert jac.result.relative_residual_percent < 4.2
    assert jac.result.cond == pytest.approx(reference.result.cond, rel=1e-2)
    # rows start where every central window is complete, never before the 50th sample
    assert jac.system.first == max(49, max(f.lead for f in tuned.bank.filters))


def test_filter_bank_validation(tuned: TunedJacobi) -> None:
    with pytest.raises(ValueError, match=r"filters\[0\] must estimate derivative order 0"):
        FilterBank(tuned.bank.filters[1:])
    bank = FilterBank(tuned.bank.filters[:2])
    with pytest.raises(ValueError, match="derivatives up to order 2"):
        bank.derivatives(np.zeros(100), 1000.0, 2)


def test_cross_test_on_the_validation_run(reference: EMPSIdentification, run2: EMPSRun) -> None:
    ct = cross_test(reference, run2)
    W2, Y2 = ct.system.W, ct.system.Y
    e = Y2 - W2 @ reference.estimates
    assert ct.relative_residual == pytest.approx(np.linalg.norm(e) / np.linalg.norm(Y2))
    assert ct.cond == pytest.approx(np.linalg.cond(W2))
    assert ct.n_equations == 2480
    # the pulses are outside the rigid model's bandwidth: the prediction error is larger
    # than the fit residual of run 1, but the parameters still explain most of the force
    assert 4.0834 < ct.relative_residual_percent < 8.0


def test_asymmetric_friction_on_realemps_file(run1: EMPSRun, reference: EMPSIdentification) -> None:
    robot = EMPSRigid(asymmetric=True)
    asym = identify(run1, robot=robot)
    assert asym.result.names == list(robot.parameter_names)
    eq = robot.symmetric_equivalent(asym.estimates)
    assert asym.estimates[0] == pytest.approx(reference.estimates[0], rel=5e-3)
    # the mean friction levels agree with the symmetric model ...
    assert eq["Fv"] == pytest.approx(reference.estimates[1], rel=0.02)
    assert eq["Fc"] == pytest.approx(reference.estimates[2], rel=0.02)
    # ... but the viscous friction is direction dependent (Fv_neg > Fv_pos by > 30 %), and
    # the symmetric model's offset mostly stood in for that asymmetry
    assert asym.estimates[2] > 1.3 * asym.estimates[1]
    assert abs(eq["OF"]) < 0.25 * abs(reference.estimates[3])
    assert asym.result.relative_residual < 0.8 * reference.result.relative_residual


def test_wls_with_one_group_equals_ols(run1: EMPSRun, reference: EMPSIdentification) -> None:
    wls = identify(run1, method="wls")
    np.testing.assert_allclose(wls.estimates, reference.estimates, rtol=1e-10)


def test_short_run_is_rejected(run1: EMPSRun) -> None:
    short = EMPSRun(t=run1.t[:200], qm=run1.qm[:200], qg=run1.qg[:200], vir=run1.vir[:200],
                    gtau=run1.gtau, kp=run1.kp, kv=run1.kv, source="short")
    with pytest.raises(ValueError, match="too few to decimate"):
        identify(short)
