"""Fuzz robid's entries: ``Measurement``, ``simulate``, ``add_noise``, ``identify`` and the
least-squares solver, with hostile arrays and parameters (see ``_wild``)."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from _wild import EXPECTED, budget, junk, mostly
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobidiff import CentralJacobi
from robid import FilterSet, identify
from robid.datasets import Measurement
from robid.lsq import solve
from robid.robots import OneR
from robid.simulate import add_noise, simulate
from robid.trajectories import QuinticViaPoints


def _column(n: int, kind: str) -> Any:
    t = np.arange(n) / 100.0
    base = np.sin(t)
    return {"ok": base, "nan": np.where(t > 0.5, np.nan, base), "inf": base + np.inf,
            "huge": base * 1.7e308, "2d": np.column_stack([base, base]),
            "short": base[: max(n - 1, 0)], "text": ["a"] * n, "none": None}[kind]


KINDS = st.sampled_from(["ok", "ok", "ok", "nan", "inf", "huge", "2d", "short", "text",
                         "none"])


@settings(max_examples=budget(40), deadline=None)
@given(n=st.integers(0, 50), tkind=st.sampled_from(["uniform", "jitter", "reverse", "nan"]),
       qkind=KINDS, taukind=KINDS, units=mostly(st.just(("rad",))))
def test_measurement_raises_only_value_or_type_errors(n: int, tkind: str, qkind: str,
                                                      taukind: str, units: Any) -> None:
    t = np.arange(n) / 100.0
    if tkind == "jitter" and n > 2:
        t[1] += 0.004
    elif tkind == "reverse":
        t = t[::-1]
    elif tkind == "nan" and n:
        t[0] = np.nan
    try:
        m = Measurement(t=t, q=_column(n, qkind), tau=_column(n, taukind), q_units=units,
                        tau_units=units)
    except EXPECTED:
        return
    assert np.all(np.isfinite(m.q)) and np.all(np.isfinite(m.tau)) and m.fs > 0


@functools.cache
def _trajectory() -> QuinticViaPoints:
    return QuinticViaPoints.random(4, 1, duration=2.0, seed=1)


@settings(max_examples=budget(15), deadline=None)
@given(fs=mostly(st.sampled_from([50.0, 100.0, 200.0])),
       n_samples=mostly(st.one_of(st.none(), st.integers(2, 300))),
       substeps=mostly(st.integers(1, 4)),
       control_rate=mostly(st.one_of(st.none(), st.sampled_from([200.0, 400.0, 150.0]))),
       X=mostly(st.just([3.0, 0.4, 0.5])))
def test_simulate_raises_only_value_or_type_errors(fs: Any, n_samples: Any, substeps: Any,
                                                   control_rate: Any, X: Any) -> None:
    robot = OneR()
    try:
        data = simulate(robot, X, _trajectory(), fs, n_samples=n_samples, substeps=substeps,
                        control_rate=control_rate)
    except EXPECTED:
        return
    assert np.all(np.isfinite(data.q)) and np.all(np.isfinite(data.tau))


@settings(max_examples=budget(30), deadline=None)
@given(kind=KINDS, snr_db=mostly(st.floats(-20.0, 80.0)),
       snr_kind=mostly(st.sampled_from(["amplitude", "power"])),
       distribution=mostly(st.sampled_from(["gaussian", "uniform"])),
       seed=mostly(st.integers(0, 2**32 - 1)))
def test_add_noise_raises_only_value_or_type_errors(kind: str, snr_db: Any, snr_kind: Any,
                                                    distribution: Any, seed: Any) -> None:
    try:
        y = add_noise(_column(40, kind), snr_db, kind=snr_kind, distribution=distribution,
                      seed=seed)
    except EXPECTED:
        return
    assert np.all(np.isfinite(y))


@functools.cache
def _identification_data() -> Any:
    robot = OneR()
    data = simulate(robot, robot.reference_parameters,
                    QuinticViaPoints.random(6, 1, duration=6.0, seed=2), 100.0)
    filters = FilterSet(*(CentralJacobi(n, 2, 2, 2, T=T).fir(100.0, "exact")
                          for n, T in ((0, 0.16), (1, 0.24), (2, 0.28))))
    return robot, data, filters


@settings(max_examples=budget(6), deadline=None)
@given(model=mostly(st.sampled_from(["idim", "energy", "power"])),
       lsq=mostly(st.sampled_from(["ols", "wls", "lsmr"])),
       # decimation is checked against [1, samples] by name, huge integers included
       decimation=mostly(st.integers(1, 20), wild=st.one_of(st.integers(-5, 10**6),
                                                            st.just(10**400), junk())),
       trim=mostly(st.floats(0.0, 2.0)),
       intervals=mostly(st.one_of(st.none(), st.floats(0.05, 1.0))))
def test_identify_raises_only_value_or_type_errors(model: Any, lsq: Any, decimation: Any,
                                                   trim: Any, intervals: Any) -> None:
    robot, data, filters = _identification_data()
    try:
        res = identify(data, robot, model, filters=filters, lsq=lsq, decimation=decimation,
                       trim=trim, intervals=intervals if model == "energy" else None)
    except EXPECTED:
        return
    assert np.all(np.isfinite(res.lsq.estimates))


@settings(max_examples=budget(30), deadline=None)
@given(rows=st.integers(0, 12), cols=st.integers(0, 4),
       values=st.sampled_from(["ok", "nan", "inf", "huge", "rank"]),
       method=mostly(st.sampled_from(["ols", "wls", "lsmr"])))
def test_lsq_solve_raises_only_value_or_type_errors(rows: int, cols: int, values: str,
                                                    method: Any) -> None:
    rng = np.random.default_rng(rows * 7 + cols)
    W = rng.standard_normal((rows, cols))
    if values == "nan" and W.size:
        W[0, 0] = np.nan
    elif values == "inf" and W.size:
        W[-1, -1] = np.inf
    elif values == "huge":
        W = W * 1e300
    elif values == "rank" and cols > 1:
        W[:, 1] = W[:, 0]
    Y = rng.standard_normal(rows)
    try:
        res = solve(W, Y, [f"p{i}" for i in range(cols)], method)
    except EXPECTED:
        return
    assert np.all(np.isfinite(res.estimates))
