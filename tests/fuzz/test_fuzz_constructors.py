"""Fuzz the public constructors and realizations: Jacobi designs, ``fir``, ``design``, the
modulating-function families and banks. Only ValueError / TypeError may escape; whatever
is accepted must give finite taps and finite output (see ``_wild``)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
from _wild import EXPECTED, FUZZ_MAX_TAPS, budget, mostly
from hypothesis import given, settings
from hypothesis import strategies as st

import jacobidiff
from jacobidiff import CausalJacobi, CentralJacobi
from jacobidiff.autodesign import DesignRelaxedWarning
from modfunc import FMF, HMF, JMF, SMF, Bank, NormalizedJMF

EXPONENTS = st.floats(min_value=-1.0, max_value=1000.0, exclude_min=True)
RATES = st.sampled_from([1.0, 100.0, 1000.0, 48000.0, 1e6])


def _smooth_signal(n: int, fs: float) -> np.ndarray:
    t = np.arange(n) / fs
    return np.sin(2 * np.pi * 0.01 * fs * t) + 0.1 * t * fs / max(n, 1)


def _check_filter(f: jacobidiff.FIRFilter) -> None:
    assert np.all(np.isfinite(f.taps)), "accepted design with non-finite taps"
    assert f.ntaps <= FUZZ_MAX_TAPS
    x = _smooth_signal(f.ntaps + 40, f.fs)
    y = f.apply(x, edges="shrink" if f.edge_fit is not None else "trim")
    assert np.all(np.isfinite(y)), "finite input gave non-finite output"


@settings(max_examples=budget(60), deadline=None)
@given(data=st.data())
def test_jacobi_designs_raise_only_value_or_type_errors(data: st.DataObject) -> None:
    draw = data.draw
    central = draw(st.booleans())
    kwargs: dict[str, Any] = {
        "order": draw(mostly(st.integers(0, 20))),
        "kappa": draw(mostly(EXPONENTS)),
        "mu": draw(mostly(EXPONENTS)),
        "q": draw(mostly(st.integers(0, 50))),
    }
    fs = draw(mostly(RATES))
    n_valid = st.integers(1, 3000).map(lambda n: 2 * n if central else n)
    if draw(st.booleans()):
        kwargs["N"] = draw(mostly(n_valid))
    else:
        ratio = fs if isinstance(fs, float) and np.isfinite(fs) and fs > 0 else 1000.0
        kwargs["T"] = draw(mostly(n_valid.map(lambda n: n / ratio)))
    if not central:
        kwargs["xi"] = draw(mostly(st.one_of(st.just("optimal"), st.floats(0.0, 1.0))))
    rule = draw(mostly(st.sampled_from(["trapezoidal", "midpoint", "simpson", "product",
                                        "exact"])))
    cls = CentralJacobi if central else CausalJacobi
    try:
        d = cls(**kwargs, max_taps=FUZZ_MAX_TAPS)
        f = d.fir(fs, rule=rule)
    except EXPECTED:
        return
    _check_filter(f)


@pytest.mark.parametrize("make", [
    lambda: CausalJacobi(order=3, kappa=200, mu=1e308, q=1, N=100),
    lambda: CausalJacobi(order=1, kappa=1, mu=1, q=2.5e15, N=100),
    lambda: CausalJacobi(order=1, kappa=1, mu=1, q=1, N=10**12),
    lambda: CentralJacobi(order=1, kappa=1, mu=1, q=1, T=1e308).fir(1e308),
    lambda: CausalJacobi(order=4, kappa=1, mu=1, q=1, N=100).fir(1e308),
    lambda: SMF(l=1e300, T=0.1),
    lambda: SMF(l=4, T=1e300).fir(2, 1000.0),
    lambda: JMF(l1=3, l2=3, T=1e300).integral(),
    lambda: JMF(l1=300, l2=300, T=10.0).fir(2, 100.0),
    lambda: HMF(n=2, l=10**300, T=0.1),
    lambda: FMF(K=2, l=1e300, alpha=1e300, T=0.1),
    lambda: FMF(K=3000, l=1, alpha=1, T=0.1),
], ids=["mu=1e308", "q=2.5e15", "N=1e12", "T=fs=1e308", "fs**4", "SMF l", "SMF T",
        "JMF T", "JMF l and T", "HMF l", "FMF alpha l", "FMF K"])
def test_the_issue_reproducers_give_value_errors_naming_the_parameter(make: Any) -> None:
    with pytest.raises(ValueError, match=r"(kappa|mu|q|N|T|fs|l|l1|K|alpha \* l|g\^|integral)"
                                         r"\b.*(must be|more than|range|beyond)"):
        make()


@settings(max_examples=budget(15), deadline=None)
@given(order=mostly(st.integers(0, 3)), cutoff=mostly(st.floats(0.5, 45.0)),
       fs=mostly(st.sampled_from([100.0, 1000.0])),
       kind=mostly(st.sampled_from(["causal", "central"])),
       family=mostly(st.tuples(st.floats(0.0, 6.0), st.floats(0.0, 6.0), st.integers(0, 6))))
def test_design_raises_only_value_or_type_errors(order: Any, cutoff: Any, fs: Any, kind: Any,
                                                  family: Any) -> None:
    kappa, mu, q = family if isinstance(family, tuple) else (family, family, family)
    try:
        with warnings.catch_warnings():
            # design() warns (on purpose) when it relaxes an infeasible request
            warnings.simplefilter("ignore", DesignRelaxedWarning)
            d = jacobidiff.design(order=order, cutoff=cutoff, fs=fs, kind=kind, kappa=kappa,
                                  mu=mu, q=q)
    except EXPECTED:
        return
    assert np.isfinite(d.cutoff) and np.all(np.isfinite(d.filter.taps))


@pytest.mark.parametrize("kwargs", [
    {"order": 4, "cutoff": 1e-299, "fs": 1e308},
    {"order": 0, "cutoff": 1e-300, "fs": 1e300, "kappa": 1.0, "mu": 1.0, "q": 1},
    {"order": 1, "cutoff": 1e-3, "fs": 1e6, "kappa": 1.0, "mu": 1.0, "q": 1},
    {"order": 1, "cutoff": 8.0, "fs": 100.0, "kappa": 1e308, "mu": 1.0, "q": 1},
    {"order": 1, "cutoff": 8.0, "fs": 100.0, "kappa": 1.0, "mu": 1.0, "q": 2.5e15},
])
def test_design_extremes_give_value_errors(kwargs: dict[str, Any]) -> None:
    with pytest.raises(ValueError, match=r"(cutoff|fs|N|kappa|q)\b"):
        jacobidiff.design(**kwargs)


SHAPES = st.floats(0.0, 1000.0)


def _families(draw: Any) -> Any:
    T = draw(mostly(st.integers(1, 2000).map(lambda n: n / 1000.0)))
    which = draw(st.sampled_from(["SMF", "JMF", "NJMF", "HMF", "FMF"]))
    if which == "SMF":
        return SMF(l=draw(mostly(SHAPES)), T=T)
    if which == "JMF":
        return JMF(l1=draw(mostly(SHAPES)), l2=draw(mostly(SHAPES)), T=T)
    if which == "NJMF":
        return NormalizedJMF(l=draw(mostly(st.integers(0, 1000))),
                             k=draw(mostly(st.integers(0, 3))), T=T)
    if which == "HMF":
        return HMF(n=draw(mostly(st.integers(0, 100))),
                   l=draw(mostly(st.integers(-(10**6), 10**6))), T=T)
    return FMF(K=draw(mostly(st.integers(0, 100))), l=draw(mostly(st.floats(-1e6, 1e6))),
               alpha=draw(mostly(st.floats(-1e6, 1e6))), T=T)


@settings(max_examples=budget(60), deadline=None)
@given(data=st.data())
def test_modulating_functions_raise_only_value_or_type_errors(data: st.DataObject) -> None:
    draw = data.draw
    try:
        g = _families(draw)
        k = draw(mostly(st.integers(0, 20)))
        fs = draw(mostly(st.sampled_from([1000.0, 2000.0])))
        rule = draw(mostly(st.sampled_from(["trapezoidal", "simpson", "exact"])))
        normalized = draw(mostly(st.booleans()))
        f = g.fir(k, fs, rule=rule, normalized=normalized, max_taps=FUZZ_MAX_TAPS)
    except EXPECTED:
        return
    assert np.all(np.isfinite(f.taps)), f"{g.label}: non-finite taps for k={k}"
    if not g.is_complex:
        assert np.isfinite(g.integral())


@settings(max_examples=budget(30), deadline=None)
@given(data=st.data())
def test_bank_integrals_raise_only_value_or_type_errors(data: st.DataObject) -> None:
    draw = data.draw
    T = 0.05
    bank = Bank([SMF(l=draw(st.floats(2.0, 30.0)), T=T), JMF(3, 4, T=T)])
    n = draw(st.integers(0, 400))
    values = draw(st.sampled_from([0.0, 1.0, 1e16, 1e150, 1e300, np.nan, np.inf]))
    x: Any = np.sin(np.arange(n) / 7.0) * (values if np.isfinite(values) else 1.0)
    if not np.isfinite(values) and n:
        x[draw(st.integers(0, n - 1))] = values
    if draw(st.booleans()):
        x = x[:, None] * np.ones(draw(st.integers(1, 3)))
    kwargs: dict[str, Any] = {
        "fs": draw(mostly(st.just(1000.0))),
        "derivative": draw(mostly(st.integers(0, 2))),
        "rule": draw(mostly(st.sampled_from(["trapezoidal", "simpson", "exact"]))),
    }
    if draw(st.booleans()):
        kwargs["intervals"] = draw(mostly(st.lists(
            st.tuples(st.integers(0, 200), st.integers(1, 200)).map(
                lambda ab: [ab[0] / 1000.0, (ab[0] + ab[1]) / 1000.0]), min_size=1,
            max_size=5)))
    else:
        kwargs["step"] = draw(mostly(st.integers(1, 50)))
    try:
        M = bank.integrals(x, **kwargs)
    except EXPECTED:
        return
    assert np.all(np.isfinite(M)), "finite input gave non-finite window integrals"
