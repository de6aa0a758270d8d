"""The motor-position-only flexible EMPS model (3.29)-(3.36): synthetic recovery, real data."""

from __future__ import annotations

import numpy as np
import pytest
from emps_data import emps_file

from robid.datasets import EMPSRun, load_emps
from robid.pipelines.emps import identify
from robid.pipelines.emps_flexible import (
    MotorOnlyFilters,
    butterworth_filters,
    identify_motor_only,
    jacobi_filters,
    tuned_jacobi_filters,
)

TRUE = {"ZZ1": 60.0, "ZZ2": 35.0, "Fv1": 190.0, "K12": 8.0e4, "Foff": -5.0}



@pytest.fixture(scope="module")
def synthetic() -> EMPSRun:
    """Analytic two-mass motion (3.29)-(3.30), no Coulomb friction (so the force is smooth).

    The load position is a sum of sines (1.3 - 15 Hz); the deflection follows from
    (3.30), ``q2 = -ZZ2 q12'' / K12``, the motor position is ``q1 = q12 - q2`` and the
    force comes from (3.29).
    """
    fs = 1000.0
    t = np.arange(6001) / fs
    freqs = np.array([1.3, 3.7, 7.9, 15.1])
    amps = np.array([0.02, 0.004, 0.001, 0.0002])

    def load(k: int) -> np.ndarray:
        return sum(a * (2 * np.pi * f) ** k * np.sin(2 * np.pi * f * t + k * np.pi / 2)
                   for a, f in zip(amps, freqs, strict=True))

    zz1, zz2, fv1, k12, foff = (TRUE[k] for k in ("ZZ1", "ZZ2", "Fv1", "K12", "Foff"))
    q2 = [-zz2 / k12 * load(k + 2) for k in range(3)]
    q1 = [load(k) - q2[k] for k in range(3)]
    force = zz1 * q1[2] + fv1 * q1[1] - k12 * q2[0] + foff
    return EMPSRun(t=t, qm=q1[0], qg=q1[0], vir=force / 35.0, gtau=35.0, kp=1.0, kv=1.0,
                   source="synthetic two-mass")


@pytest.mark.parametrize("family", ["tuned-jacobi", "butterworth"])
def test_synthetic_two_mass_recovery(synthetic: EMPSRun, family: str) -> None:
    filters = (tuned_jacobi_filters(synthetic.fs) if family == "tuned-jacobi"
               else butterworth_filters(synthetic.fs))
    ident = identify_motor_only(synthetic, filters)
    p = ident.physical
    for name, value in TRUE.items():
        assert getattr(p, name) == pytest.approx(value, rel=0.01), name
    assert abs(p.Fs1) < 0.05
    assert ident.result.relative_residual_percent < 0.05


def test_source_windows_miss_the_15_hz_component(synthetic: EMPSRun) -> None:
    """The source's 0.1-0.52 s windows cut below 15 Hz: the flexible terms are lost."""
    ident = identify_motor_only(synthetic, jacobi_filters(synthetic.fs))
    assert ident.result.relative_residual_percent > 10.0
    assert abs(ident.physical.K12 / TRUE["K12"] - 1) > 0.5


def test_edge_margin_matters_for_forward_backward_filters(synthetic: EMPSRun) -> None:
    bw = butterworth_filters(synthetic.fs)
    no_margin = identify_motor_only(synthetic, bw, margin=0).physical
    assert abs(no_margin.K12 / TRUE["K12"] - 1) > 0.05


def test_filter_validation(synthetic: EMPSRun) -> None:
    f = tuned_jacobi_filters(synthetic.fs)
    with pytest.raises(ValueError, match=r"orders 1\.\.4"):
        MotorOnlyFilters(position=f.position[:3], force_dd=f.force_dd, label="x")
    with pytest.raises(ValueError, match="zero-delay filter of order 1"):
        MotorOnlyFilters(position=(f.position[1], *f.position[1:]), force_dd=f.force_dd,
                         label="x")
    with pytest.raises(ValueError, match="force_dd must be"):
        MotorOnlyFilters(position=f.position, force_dd=f.position[0], label="x")
    with pytest.raises(ValueError, match="5 position windows"):
        jacobi_filters(1000.0, position_windows=(0.1, 0.2))


def test_real_runs_do_not_determine_the_flexibility() -> None:
    """On the benchmark runs the rigid part is found again but not the flexible one.

    ``o4 = ZZ1 + ZZ2``, ``o5 = Fv1``, ``o6 = Fs1``, ``o7 = Foff`` match the rigid IDIM
    estimates; ``o1 = ZZ2/K12`` and ``o2 = ZZ1 ZZ2/K12`` have relative standard deviations
    of 8-9 %, and the recovered load mass differs by a factor two between the two runs.
    """
    runs = [load_emps(emps_file(n)) for n in ("DATA_EMPS.mat", "DATA_EMPS_PULSES.mat")]
    rigid = identify(runs[0])
    zz2 = []
    for run in runs:
        ident = identify_motor_only(run, tuned_jacobi_filters(run.fs))
        o = ident.result.estimates
        np.testing.assert_allclose(o[3:6], rigid.estimates[:3], rtol=0.07)
        assert o[6] == pytest.approx(rigid.estimates[3], abs=0.2)
        assert np.all(ident.result.relative_std[:2] > 5.0)
        # the extra terms do explain part of the force: lower residual than the rigid model
        assert ident.result.relative_residual_percent < rigid.result.relative_residual_percent
        zz2.append(ident.physical.ZZ2)
    assert max(zz2) > 1.5 * min(zz2) and max(zz2) < 0.2 * rigid.estimates[0]
