"""MATLAB-compatible zero-phase filtering and decimation, against independent re-implementations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

from robid.pipelines.signal_ops import central_difference, decimate, zero_phase


def _matlab_filtfilt(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """MATLAB's filtfilt written out: odd reflection of 3(nfilt-1) samples, steady-state zi."""
    nfilt = max(len(a), len(b))
    nfact = 3 * (nfilt - 1)
    bb = np.zeros(nfilt)
    aa = np.zeros(nfilt)
    bb[: len(b)] = b / a[0]
    aa[: len(a)] = a / a[0]
    # zi solves (I - A) zi = B with the companion form used by MATLAB (Gustafsson's method)
    A = np.zeros((nfilt - 1, nfilt - 1))
    A[:, 0] = -aa[1:]
    A[:-1, 1:] += np.eye(nfilt - 2)
    B = bb[1:] - aa[1:] * bb[0]
    zi = np.linalg.solve(np.eye(nfilt - 1) - A, B)
    head = 2 * x[0] - x[nfact:0:-1]
    tail = 2 * x[-1] - x[-2:-nfact - 2:-1]
    y = np.concatenate([head, x, tail])

    def run(u: np.ndarray) -> np.ndarray:
        out = np.empty_like(u)
        z = zi * u[0]
        for i, ui in enumerate(u):  # transposed direct form II, one sample at a time
            yi = bb[0] * ui + z[0]
            z = np.append(z[1:], 0.0) + bb[1:] * ui - aa[1:] * yi
            out[i] = yi
        return out

    y = run(y)[::-1]
    y = run(y)[::-1]
    return y[nfact:-nfact]


def _matlab_decimate_indices(n: int, r: int) -> np.ndarray:
    nout = math.ceil(n / r)
    nbeg = r - (r * nout - n)  # 1-based, as in MATLAB's decimate.m
    return np.arange(nbeg, n + 1, r) - 1


@pytest.mark.parametrize("order,wn", [(4, 0.2), (2, 0.05), (8, 0.08)])
def test_zero_phase_matches_matlab_algorithm(order: int, wn: float) -> None:
    rng = np.random.default_rng(order)
    x = np.cumsum(rng.normal(size=400))
    if order == 8:
        b, a = signal.cheby1(8, 0.05, wn)
    else:
        b, a = signal.butter(order, wn)
    np.testing.assert_allclose(zero_phase(b, a, x), _matlab_filtfilt(b, a, x), rtol=1e-9,
                               atol=1e-9 * np.abs(x).max())


def test_zero_phase_default_is_scipy_and_differs_at_the_edges() -> None:
    b, a = signal.butter(4, 0.2)
    x = np.linspace(0, 1, 300) ** 3
    plain = zero_phase(b, a, x, matlab_compat=False)
    np.testing.assert_array_equal(plain, signal.filtfilt(b, a, x))
    compat = zero_phase(b, a, x)
    assert np.max(np.abs(plain - compat)) > 1e-9
    # the difference is confined to the edges
    np.testing.assert_allclose(plain[100:200], compat[100:200], atol=1e-9)


def test_zero_phase_columns_and_constant() -> None:
    b, a = signal.butter(4, 0.2)
    rng = np.random.default_rng(1)
    X = np.column_stack([np.full(100, 3.0), rng.normal(size=100)])
    Y = zero_phase(b, a, X, axis=0)
    np.testing.assert_allclose(Y[:, 0], 3.0, rtol=1e-12)  # steady-state initial conditions
    np.testing.assert_allclose(Y[:, 1], zero_phase(b, a, X[:, 1]), rtol=1e-12)


@given(n=st.integers(30, 400), r=st.integers(2, 12))
def test_decimate_keeps_matlab_phase(n: int, r: int) -> None:
    x = np.sin(np.arange(n) * 0.01) + 0.1 * np.arange(n) / n
    y = decimate(x, r)
    idx = _matlab_decimate_indices(n, r)
    assert y.size == idx.size == math.ceil(n / r)
    assert idx[-1] == n - 1  # MATLAB always keeps the last sample
    b, a = signal.cheby1(8, 0.05, 0.8 / r)
    np.testing.assert_allclose(y, _matlab_filtfilt(b, a, x)[idx], rtol=1e-8, atol=1e-10)


def test_decimate_scipy_default_and_identity() -> None:
    x = np.sin(np.arange(1000) * 0.003)
    np.testing.assert_array_equal(decimate(x, 10, matlab_compat=False),
                                  signal.decimate(x, 10, ftype="iir", zero_phase=True))
    np.testing.assert_array_equal(decimate(x, 1), x)
    with pytest.raises(ValueError, match="factor must be an integer in"):
        decimate(x, 0)


def test_central_difference_is_gradient_with_first_order_ends() -> None:
    x = np.array([0.0, 1.0, 4.0, 9.0, 16.0])
    d = central_difference(x, 0.5)
    np.testing.assert_allclose(d, [2.0, 4.0, 8.0, 12.0, 14.0])
    with pytest.raises(ValueError, match="Ts must be in"):
        central_difference(x, 0.0)
