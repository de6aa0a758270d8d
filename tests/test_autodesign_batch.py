"""The batched computation of the family profiles equals the one-family-at-a-time one.

The automatic search screens about a thousand families from their normalized profiles
(jacobidiff.autodesign); the profiles, their roots and their taps are computed in batches.
Each batch is checked here against an independent per-family computation: SciPy's roots
one polynomial at a time, the per-family exact-rule solve (constrained_taps) and a direct
FFT of its taps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jacobidiff import autodesign, design
from jacobidiff.discretization import fit_weights, tap_positions
from jacobidiff.polynomials import shifted_jacobi_roots
from jacobidiff.rejection import batch_taps, constrained_taps


@pytest.mark.parametrize("order", [0, 1, 2, 4])
def test_batched_roots_equal_scipy_one_at_a_time(order: int) -> None:
    pairs = [(k, m) for k in autodesign.KAPPAS for m in autodesign.KAPPAS]
    a = np.array([m + order for _, m in pairs])
    b = np.array([k + order for k, _ in pairs])
    for n in range(1, 32):
        got = autodesign.shifted_roots_batch(n, a, b)
        for row, (k, m) in zip(got, pairs, strict=True):
            ref = shifted_jacobi_roots(n, m + order, k + order)
            np.testing.assert_allclose(row, ref, rtol=0, atol=2e-15)


@pytest.mark.parametrize("kind", ["central", "causal"])
@pytest.mark.parametrize("order", [0, 1, 3])
def test_family_meta_equals_degree_and_xi_of_the_design(kind: str, order: int) -> None:
    xis: tuple[float | str, ...] = ("optimal",) if kind == "central" else ("optimal", 0.0, 0.3)
    fams = [(k, m, q, x) for k in autodesign.KAPPAS for m in (0.0, 1.0, 4.0)
            for q in range(0, 31, 3) for x in xis]
    fams.append((-7.0, 1.0, 2, "optimal"))  # not a valid design: no entry
    autodesign.clear_profile_cache()
    for fam, meta in zip(fams, autodesign._family_meta(kind, order, fams), strict=True):
        try:
            degree = autodesign._degree(kind, order, *fam)
        except ValueError:
            assert meta is None
            continue
        assert meta is not None
        assert meta[0] == degree
        assert meta[1] == pytest.approx(autodesign._xi_value(kind, order, *fam), abs=1e-15)


def _reference_profile(kind: str, order: int, fam: tuple[float, float, int, float | str]
                       ) -> tuple[float, float, float, np.ndarray, np.ndarray]:
    n_ref, m = autodesign.N_REF, autodesign.PROFILE_GRID
    taps, lag = autodesign.fast_taps(kind, order, *fam, n_ref, float(n_ref))
    k = np.arange(m // 2 + 1)
    nu = k * n_ref / m
    resp = np.fft.rfft(taps, n=m) * np.exp(2j * np.pi * lag * k / m)
    err2 = np.abs(resp - (2j * np.pi * nu) ** order) ** 2
    gain2 = np.abs(resp) ** 2
    amp = np.sqrt(gain2[1:]) / (2 * np.pi * nu[1:]) ** order
    j = int(np.flatnonzero(amp < 1 / math.sqrt(2))[0])  # first point below -3 dB
    a0 = amp[j - 1] if j >= 1 else 1.0
    nu_c = nu[j] + (a0 - 1 / math.sqrt(2)) / (a0 - amp[j]) * (nu[1] - nu[0])
    s = autodesign._SCREEN_STRIDE
    return nu_c, float(taps @ taps), float(np.abs(taps).sum()), err2[::s], gain2[::s]


def test_batched_profiles_equal_the_per_family_computation() -> None:
    rng = np.random.default_rng(12)
    cases = []
    for kind, qs, xis in (("central", autodesign.QS_CENTRAL, ("optimal",)),
                          ("causal", autodesign.QS_CAUSAL, ("optimal", 0.0))):
        for order in range(5):
            grid = [(k, k if kind == "central" else m, q, x) for k in autodesign.KAPPAS
                    for m in autodesign.KAPPAS for q in qs for x in xis]
            grid = list(dict.fromkeys(grid))
            autodesign.clear_profile_cache()
            autodesign._compute_profiles(kind, order, grid)  # the whole grid in one batch
            for i in rng.choice(len(grid), size=6, replace=False):
                cases.append((kind, order, grid[int(i)],
                              autodesign.profile(kind, order, *grid[int(i)])))
    for kind, order, fam, prof in cases:
        if prof is None:  # not realizable, or never below -3 dB: so is the reference
            with pytest.raises((ValueError, IndexError)):
                _reference_profile(kind, order, fam)
            continue
        nu_c, l2sq, l1, err2, gain2 = _reference_profile(kind, order, fam)
        # the ill-conditioned exact-rule solves (q ~ 30, kappa = 4) agree to ~1e-10 only
        tol = 1e-12 if fam[2] <= 20 else 1e-9
        assert prof.nu_c == pytest.approx(nu_c, rel=tol)
        assert prof.l2sq == pytest.approx(l2sq, rel=tol)
        assert prof.l1 == pytest.approx(l1, rel=tol)
        np.testing.assert_allclose(prof.err2, err2, rtol=0, atol=tol * err2.max())
        np.testing.assert_allclose(prof.gain2, gain2, rtol=0, atol=tol * gain2.max())


def test_batch_taps_equal_constrained_taps() -> None:
    pos = tap_positions(64, "exact")
    weights = np.stack([fit_weights(pos, 0.5 / 64, mu, kappa)
                        for kappa, mu in ((0.0, 0.0), (2.0, 0.5), (4.0, 4.0))])
    lags = np.array([32.0, 5.3, 0.0])
    got = batch_taps(weights, 2, 6, lags, 1000.0)
    for w, lag, row in zip(weights, lags, got, strict=True):
        ref = constrained_taps(w, 2, 6, float(lag), 1000.0)
        np.testing.assert_allclose(row, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_cold_and_warm_searches_give_the_same_design() -> None:
    kw = dict(order=2, cutoff=40.0, fs=1000.0, kind="causal", max_delay=0.01)
    autodesign.clear_profile_cache()
    autodesign._stack.cache_clear()
    cold = design(**kw)  # type: ignore[arg-type]
    warm = design(**kw)  # type: ignore[arg-type]
    assert cold.N == warm.N
    np.testing.assert_array_equal(cold.filter.taps, warm.filter.taps)
