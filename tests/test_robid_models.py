"""Identification models: (W, Y) against direct computations, alignment, exactness."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

from jacobidiff import CausalJacobi, CentralJacobi
from modfunc import SMF, Bank, NormalizedJMF
from robid import FilterSet, identify, robots, simulate
from robid.models import central_difference, estimate_states
from robid.models.energy import energy_system
from robid.models.mf_power import mf_power_system
from robid.models.processing import _stages, decimate, trim_edges
from robid.simulate import SimulationData
from robid.trajectories import QuinticViaPoints

FS = 100.0


class Exact:
    """Test double of the filter protocol returning a known signal (the true derivative)."""

    def __init__(self, order: int, value: np.ndarray, delay: float = 0.0) -> None:
        self.order, self.value, self.fs, self.delay = order, value, FS, delay

    def apply(self, x, axis=0):
        return self.value


@lru_cache(maxsize=1)
def _data() -> SimulationData:
    robot = robots.TwoR()
    traj = QuinticViaPoints.random(9, 2, duration=16.0, seed=3)
    return simulate(robot, robot.reference_parameters, traj, fs=FS, substeps=4)


def _exact_filters(data: SimulationData) -> FilterSet:
    return FilterSet(Exact(0, data.q), Exact(1, data.qd), Exact(2, data.qdd),
                     torque=Exact(0, data.tau))


def test_filterset_validation():
    c0 = CentralJacobi(0, 2, 2, 2, T=0.16).fir(FS)
    c1 = CentralJacobi(1, 2, 2, 2, T=0.24).fir(FS)
    with pytest.raises(ValueError, match="velocity filter must estimate derivative order 1"):
        FilterSet(c0, c0)
    with pytest.raises(ValueError, match="one sampling rate"):
        FilterSet(c0, CentralJacobi(1, 2, 2, 2, T=0.24).fir(200.0))
    with pytest.raises(TypeError, match="position must be a filter"):
        FilterSet("butterworth", c1)  # type: ignore[arg-type]
    assert FilterSet(c0, c1).energy_derivative_filter().order == 1


def test_alignment_of_differently_delayed_causal_estimates():
    """Causal filters with different delays: aligned outputs refer to the same instants."""
    t = np.arange(600) / FS
    poly = np.array([0.3, -0.2, 0.5, 0.1])  # cubic: every filter below is exact on it
    q = np.polyval(poly, t)[:, None]
    qd = np.polyval(np.polyder(poly), t)[:, None]
    data = SimulationData(t=t, q=q, tau=q * 2.0, qd=qd, qdd=qd, q_ref=q, fs=FS)
    # delays of 5, 9 and 5 samples; exact on cubics (degree n + q = 3)
    f0 = CausalJacobi(0, 1, 1, 3, T=0.1, xi=0.5).fir(FS, "exact")
    f1 = CausalJacobi(1, 1, 1, 2, T=0.3, xi=0.3).fir(FS, "exact")
    f2 = CausalJacobi(2, 1, 1, 1, T=0.2, xi=0.25).fir(FS, "exact")
    assert [round(f.delay * FS, 9) for f in (f0, f1, f2)] == [5, 9, 5]
    st = estimate_states(data, FilterSet(f0, f1, f2))
    np.testing.assert_allclose(st.q[:, 0], np.polyval(poly, st.t), atol=1e-9)
    np.testing.assert_allclose(st.qd[:, 0], np.polyval(np.polyder(poly), st.t), atol=1e-7)
    np.testing.assert_allclose(st.qdd[:, 0], np.polyval(np.polyder(poly, 2), st.t), atol=1e-5)
    np.testing.assert_allclose(st.tau, 2 * st.q, atol=1e-9)
    assert st.t[0] == pytest.approx(0.3 - 0.09)
    # fractional relative delays (optimal xi) are aligned by linear interpolation
    g = [CausalJacobi(n, 1, 1, q, T=T).fir(FS, "exact") for n, q, T in
         ((0, 3, 0.1), (1, 2, 0.3), (2, 1, 0.2))]
    st2 = estimate_states(data, FilterSet(*g))
    # linear interpolation error bound h^2/8 max|x''| (h = one sample)
    bound0 = (1 / FS) ** 2 / 8 * np.abs(np.polyval(np.polyder(poly, 2), t)).max()
    bound1 = (1 / FS) ** 2 / 8 * np.abs(np.polyval(np.polyder(poly, 3), t)).max()
    err0 = np.abs(st2.q[:, 0] - np.polyval(poly, st2.t)).max()
    err1 = np.abs(st2.qd[:, 0] - np.polyval(np.polyder(poly), st2.t)).max()
    assert 0 < err0 <= 1.0001 * bound0 and err1 <= 1.0001 * bound1 + 1e-9


def test_energy_rows_against_direct_computation():
    data = _data()
    robot = robots.TwoR()
    sys_ = energy_system(data, robot, _exact_filters(data), interval=0.1, decimation=1)
    h = robot.energy_functions(data.q, data.qd)
    f = np.einsum("sj,sjc->sc", data.qd, robot.friction_regressor(data.qd))
    p = np.einsum("sj,sj->s", data.qd, data.tau)
    for row, a in ((0, 0), (7, 70), (40, 400)):
        b = a + 10
        want_w = h[b] - h[a] + simpson(f[a:b + 1], dx=1 / FS, axis=0)
        np.testing.assert_allclose(sys_.W[row], want_w, rtol=1e-12, atol=1e-14)
        assert sys_.Y[row] == pytest.approx(simpson(p[a:b + 1], dx=1 / FS), rel=1e-12)


def test_mf_power_rows_against_direct_computation():
    data = _data()
    robot = robots.TwoR()
    bank = Bank([NormalizedJMF(10, 1, 1.0), SMF(12.0, 1.0)])
    sys_ = mf_power_system(data, robot, _exact_filters(data), bank, intervals=0.5, step=0.3)
    h = robot.energy_functions(data.q, data.qd)
    f = np.einsum("sj,sjc->sc", data.qd, robot.friction_regressor(data.qd))
    p = np.einsum("sj,sj->s", data.qd, data.tau)
    s = np.arange(51) / FS
    for interval in (0, 3):
        a = 30 * interval
        for j, fn in enumerate(bank):
            g = fn.with_window(0.5)
            row = sys_.W[interval * 2 + j]
            want = (-np.trapezoid(g.derivative(1, s)[:, None] * h[a:a + 51], s, axis=0)
                    + np.trapezoid(g.derivative(0, s)[:, None] * f[a:a + 51], s, axis=0))
            np.testing.assert_allclose(row, want, rtol=1e-10, atol=1e-16)
            assert sys_.Y[interval * 2 + j] == pytest.approx(
                np.trapezoid(g.derivative(0, s) * p[a:a + 51], s), rel=1e-10)


@pytest.mark.parametrize("model, kwargs, tol", [
    ("idim", {}, 1e-3),
    ("power", {}, 2.0),          # dh/dt by central difference: O(Ts^2) bias
    ("energy", {}, 0.1),
    ("mf-power", {"intervals": [0.5, 1.0]}, 0.1),
])
def test_models_recover_parameters_from_exact_signals(model, kwargs, tol):
    data = _data()
    robot = robots.TwoR()
    bank = Bank.normalized_jmf(1.0)
    res = identify(data, robot, model, filters=_exact_filters(data), bank=bank, trim=2.0,
                   **kwargs)
    err = res.errors_percent(robot.reference_parameters)
    assert np.max(np.abs(err)) < tol, err


def test_models_with_jacobi_differentiators_noise_free():
    data = _data()
    robot = robots.TwoR()
    fset = FilterSet(*(CentralJacobi(n, 2, 2, 2, T=T).fir(FS, "exact")
                       for n, T in ((0, 0.16), (1, 0.24), (2, 0.28))))
    X = robot.reference_parameters
    # IDIM: the smoothed acceleration at the via-points (jerk jumps) biases the small
    # friction parameters by a few %; the scalar models are far less sensitive
    for model, tol in (("idim", 15.0), ("power", 2.0), ("energy", 1.0)):
        res = identify(data, robot, model, filters=fset, trim=1.0)
        assert np.max(np.abs(res.errors_percent(X))) < tol, (model, res.errors_percent(X))
    res = identify(data, robot, "mf-power", filters=fset, bank=Bank.normalized_jmf(1.0),
                   intervals=[0.5, 1.0], trim=1.0)
    assert np.max(np.abs(res.errors_percent(X))) < 0.5
    # WLS groups the IDIM rows by joint
    wls = identify(data, robot, "idim", filters=fset, lsq="wls", trim=1.0)
    assert set(wls.system.row_groups.tolist()) == {0, 1}
    assert wls.lsq.group_sigma is not None and wls.lsq.group_sigma.shape == (2,)


def test_identify_errors():
    data = _data()
    robot = robots.TwoR()
    fset = _exact_filters(data)
    with pytest.raises(ValueError, match="model must be one of"):
        identify(data, robot, "dnn", filters=fset)
    with pytest.raises(ValueError, match="needs a modulating-function bank"):
        identify(data, robot, "mf-power", filters=fset)
    with pytest.raises(TypeError, match="FilterSet"):
        identify(data, robot, "idim", filters={"q": None})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="acceleration"):
        identify(data, robot, "idim", filters=FilterSet(Exact(0, data.q), Exact(1, data.qd)))
    with pytest.raises(ValueError, match="whole number of sampling periods"):
        identify(data, robot, "energy", filters=fset, intervals=0.105)
    wrong_rate = FilterSet(*(CentralJacobi(n, 2, 2, 2, T=0.2).fir(50.0) for n in (0, 1)))
    with pytest.raises(ValueError, match="sampled at 100 Hz"):
        identify(data, robot, "power", filters=wrong_rate)


def test_decimation_helpers():
    assert _stages(100) == [10, 10] and _stages(7) == [7] and _stages(1) == []
    with pytest.raises(ValueError, match="prime factor"):
        _stages(17)
    x = np.sin(np.arange(4000) / 200.0)
    y = decimate(x, 20)
    assert y.shape == (200,)
    # parallel decimation is linear: same filter on every column
    np.testing.assert_allclose(decimate(np.column_stack([x, 3 * x]), 20)[:, 1], 3 * y)
    assert trim_edges(100, 10.0, 0.25) == slice(3, 97)
    with pytest.raises(ValueError, match="removes all"):
        trim_edges(10, 10.0, 1.0)
    cd = central_difference(FS)
    t = np.arange(50) / FS
    np.testing.assert_allclose(cd.apply(t**2, axis=0)[1:-1], 2 * t[1:-1], atol=1e-12)


@settings(max_examples=8, deadline=None)
@given(st.floats(0.2, 5.0), st.sampled_from(["idim", "power", "energy", "mf-power"]))
def test_estimates_are_linear_in_the_measured_torque(scale, model):
    """Y is linear in tau and W does not depend on it: scaling tau scales X_hat."""
    data = _data()
    robot = robots.TwoR()
    fset = FilterSet(*(CentralJacobi(n, 2, 2, 2, T=T).fir(FS, "exact")
                       for n, T in ((0, 0.16), (1, 0.24), (2, 0.28))))
    scaled = SimulationData(t=data.t, q=data.q, tau=scale * data.tau, qd=data.qd,
                            qdd=data.qdd, q_ref=data.q_ref, fs=FS)
    bank = Bank.normalized_jmf(1.0, l=(10, 12))
    a = identify(data, robot, model, filters=fset, bank=bank, intervals=0.5, trim=1.0)
    b = identify(scaled, robot, model, filters=fset, bank=bank, intervals=0.5, trim=1.0)
    np.testing.assert_allclose(b.estimates, scale * a.estimates, rtol=1e-8)
    assert b.relative_residual == pytest.approx(a.relative_residual, rel=1e-6)
    assert a.n_equations == b.n_equations and a.cond == pytest.approx(b.cond)


def test_identification_result_rendering():
    data = _data()
    robot = robots.TwoR()
    res = identify(data, robot, "energy", filters=_exact_filters(data), trim=2.0)
    d = res.to_dict()
    assert d["model"] == "energy" and d["names"] == list(robot.parameter_names)
    txt = res.table(true_values=robot.reference_parameters)
    assert "ZZ1R" in txt and "error %" in txt
    assert res.names == list(robot.parameter_names)
    np.testing.assert_allclose(res.std, res.lsq.std)


def test_unexcited_joint_is_reported_as_unidentifiable():
    """Joint 2 never moves: its friction columns vanish and identify names them."""
    from robid import IdentifiabilityError

    robot = robots.TwoR()
    pts = np.array([[0.0, 0.4], [1.5, 0.4], [-1.0, 0.4], [0.5, 0.4]])
    traj = QuinticViaPoints(pts, [0.0, 2.0, 4.0, 6.0])
    t = np.arange(601) / FS
    q, qd, qdd = traj.evaluate(t)
    tau = robot.torque(robot.reference_parameters, q, qd, qdd)
    data = SimulationData(t=t, q=q, tau=tau, qd=qd, qdd=qdd, q_ref=q, fs=FS)
    with pytest.raises(IdentifiabilityError) as info:
        identify(data, robot, "idim", filters=_exact_filters(data), trim=0.5)
    assert {"Fv2", "Fs2"} <= set(info.value.unidentifiable)
    assert "Fv2" in str(info.value)


def test_identification_exposes_every_statistic():
    data = _data()
    robot = robots.TwoR()
    res = identify(data, robot, "power", filters=_exact_filters(data), trim=2.0)
    for name in ("relative_residual_percent", "residual_norm", "sigma_rho",
                 "max_relative_residual", "cond", "n_equations", "relative_residual"):
        assert getattr(res, name) == getattr(res.lsq, name)
