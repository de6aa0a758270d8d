"""Tests of robid.lsq: OLS/WLS/LSMR against independent solutions and statistics."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from robid.lsq import IdentifiabilityError, solve


def _system(seed: int = 0, r: int = 200, c: int = 4, noise: float = 0.1):
    rng = np.random.default_rng(seed)
    W = rng.normal(size=(r, c)) * np.logspace(0, 2, c)
    X = rng.normal(size=c)
    Y = W @ X + noise * rng.normal(size=r)
    return W, X, Y


def test_ols_matches_lstsq_and_textbook_statistics():
    W, _, Y = _system()
    res = solve(W, Y, ["a", "b", "c", "d"])
    X_ref = np.linalg.lstsq(W, Y, rcond=None)[0]
    np.testing.assert_allclose(res.estimates, X_ref, rtol=1e-12)
    r, c = W.shape
    rho = Y - W @ X_ref
    s2 = rho @ rho / (r - c)
    cov = s2 * np.linalg.inv(W.T @ W)
    np.testing.assert_allclose(res.std, np.sqrt(np.diag(cov)), rtol=1e-9)
    np.testing.assert_allclose(res.relative_std, 100 * np.sqrt(np.diag(cov)) / np.abs(X_ref),
                               rtol=1e-9)
    assert res.residual_norm == pytest.approx(np.linalg.norm(rho), rel=1e-12)
    assert res.relative_residual == pytest.approx(np.linalg.norm(rho) / np.linalg.norm(Y))
    assert res.relative_residual_percent == pytest.approx(100 * res.relative_residual)
    assert res.sigma_rho == pytest.approx(math.sqrt(s2))
    assert res.cond == pytest.approx(np.linalg.cond(W), rel=1e-9)
    assert res.max_relative_residual == pytest.approx(np.abs(rho).max() / np.abs(Y).max())
    assert res.n_equations == r


def test_lsmr_agrees_with_ols():
    W, _, Y = _system(1)
    a = solve(W, Y, list("abcd"), "ols")
    b = solve(W, Y, list("abcd"), "lsmr")
    np.testing.assert_allclose(b.estimates, a.estimates, rtol=1e-8)


def test_wls_weights_each_group_by_first_pass_sigma():
    rng = np.random.default_rng(3)
    W, X, _ = _system(2, r=400, noise=0.0)
    groups = np.repeat([0, 1], 200)
    Y = W @ X + np.where(groups == 0, 0.01, 1.0) * rng.normal(size=400)
    res = solve(W, Y, list("abcd"), "wls", row_groups=groups)
    # independent computation of (4.1)-(4.3)
    X0 = np.linalg.lstsq(W, Y, rcond=None)[0]
    rho = Y - W @ X0
    sig = [np.linalg.norm(rho[groups == g]) / np.sqrt(200 - 4) for g in (0, 1)]
    w = np.where(groups == 0, 1 / sig[0], 1 / sig[1])
    Xw = np.linalg.lstsq(W * w[:, None], Y * w, rcond=None)[0]
    np.testing.assert_allclose(res.estimates, Xw, rtol=1e-10)
    np.testing.assert_allclose(res.group_sigma, sig, rtol=1e-10)
    # heteroscedastic data: WLS is closer to the truth than OLS here
    ols = solve(W, Y, list("abcd"))
    assert np.linalg.norm(res.estimates - X) < np.linalg.norm(ols.estimates - X)


def test_rank_deficiency_names_the_dependent_parameter():
    rng = np.random.default_rng(0)
    W = rng.normal(size=(50, 4))
    W[:, 3] = 2 * W[:, 1] - W[:, 0]
    with pytest.raises(IdentifiabilityError, match="rank 3") as info:
        solve(W, W @ np.ones(4), ["ZZ", "Fv", "Fs", "LMX"])
    assert len(info.value.unidentifiable) == 1
    assert isinstance(info.value, ValueError)


def test_zero_column_is_reported():
    W = np.column_stack([np.arange(10.0), np.zeros(10)])
    with pytest.raises(IdentifiabilityError, match="zero columns: b"):
        solve(W, np.arange(10.0), ["a", "b"])


@pytest.mark.parametrize("kwargs, match", [
    (dict(W=np.ones(3), Y=np.ones(3), parameter_names=["a"]), "2-D"),
    (dict(W=np.ones((3, 1)), Y=np.ones(4), parameter_names=["a"]), "Y must be 1-D"),
    (dict(W=np.ones((3, 1)), Y=np.ones(3), parameter_names=["a", "b"]), "names"),
    (dict(W=np.ones((1, 1)), Y=np.ones(1), parameter_names=["a"]), "more equations"),
    (dict(W=np.full((3, 1), np.nan), Y=np.ones(3), parameter_names=["a"]), "finite"),
    (dict(W=np.ones((3, 1)), Y=np.ones(3), parameter_names=["a"], method="svd"), "method"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve(**kwargs)


def test_table_and_dict_render():
    W, X, Y = _system(4)
    res = solve(W, Y, list("abcd"), units=["kg", "m", "s", "N"])
    txt = res.table(true_values=X)
    assert "error %" in txt and "cond(W)" in txt
    md = res.table("markdown")
    assert md.startswith("| parameter")
    d = json.loads(json.dumps(res.to_dict()))
    assert d["estimates"] == [float(v) for v in res.estimates]
    assert res["b"] == res.estimates[1]
    with pytest.raises(KeyError):
        res["zz"]


@given(st.integers(0, 10_000), st.floats(0.5, 3.0))
def test_noise_free_recovers_exactly_and_scaling_invariance(seed, scale):
    W, X, _ = _system(seed, r=30, c=3)
    Y = W @ X
    res = solve(W, Y, list("abc"))
    np.testing.assert_allclose(res.estimates, X, rtol=1e-8, atol=1e-10)
    # scaling a column by s divides its estimate by s
    W2 = W.copy()
    W2[:, 0] *= scale
    res2 = solve(W2, Y, list("abc"))
    np.testing.assert_allclose(res2.estimates[0] * scale, res.estimates[0], rtol=1e-8)


def test_lsmr_damping_is_tikhonov_on_scaled_columns():
    W, _, Y = _system(5)
    lam = 0.3
    res = solve(W, Y, list("abcd"), "lsmr", damp=lam)
    n = np.linalg.norm(W, axis=0)
    Ws = W / n
    z = np.linalg.solve(Ws.T @ Ws + lam**2 * np.eye(4), Ws.T @ Y)
    np.testing.assert_allclose(res.estimates, z / n, rtol=1e-7)
    with pytest.raises(ValueError, match="damp"):
        solve(W, Y, list("abcd"), "lsmr", damp=-1.0)
