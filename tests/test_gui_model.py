"""The designer's computations (jacobidiff.gui.model / signals / state), without a browser.

Oracles are independent of the library's response and analysis code: the frequency
response is the explicit sum ``sum_k h_k e^{-j w (k - lead) Ts}``, the group delay its
closed form ``Re(sum k h_k z^-k / sum h_k z^-k)``, the cutoff a bracketed root of that
amplitude, the phase a dense linear-grid unwrap.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from jacobidiff import CausalJacobi, CentralJacobi, design
from jacobidiff.gui import model
from jacobidiff.gui.model import DesignSettings, SettingsError, field_of_error, realize
from jacobidiff.gui.signals import builtin_signal, csv_signal, derivative, estimate


def direct_response(taps: np.ndarray, lead: int, fs: float, f: np.ndarray) -> np.ndarray:
    k = np.arange(taps.size) - lead
    return np.exp(-2j * np.pi * np.outer(f, k) / fs) @ taps


def direct_group_delay(taps: np.ndarray, lead: int, fs: float, f: np.ndarray) -> np.ndarray:
    k = np.arange(taps.size)
    z = np.exp(-2j * np.pi * np.outer(f, k) / fs)
    return np.real((z @ (k * taps)) / (z @ taps)) / fs - lead / fs


def direct_cutoff(taps: np.ndarray, lead: int, fs: float, order: int) -> float:
    def amp(f: float) -> float:
        h = direct_response(taps, lead, fs, np.array([f]))[0]
        return abs(h) / (2 * np.pi * f) ** order

    # A(0+) from the n-th moment (the response itself cancels badly as f -> 0)
    u = (lead - np.arange(taps.size)) / fs
    a0 = abs(float(np.sum(taps * u ** order))) / math.factorial(order)
    grid = np.linspace(fs * 1e-6, fs / 2, 4001)
    vals = np.abs(direct_response(taps, lead, fs, grid)) / (2 * np.pi * grid) ** order
    i = int(np.argmax(vals < a0 / math.sqrt(2)))
    return float(optimize.brentq(lambda f: amp(f) - a0 / math.sqrt(2), grid[i - 1], grid[i],
                                 xtol=1e-12))


CASES = [
    DesignSettings(),
    DesignSettings(kind="causal", order=2, fs=1000.0, cutoff=25.0, kappa=1.0, mu=3.0, q=1),
    DesignSettings(kind="causal", window="N", N=400, fs=1000.0, kappa=2.0, mu=0.5, q=2),
    DesignSettings(kind="central", window="T", T=0.3, fs=200.0, order=0, q=3),
]


@pytest.mark.parametrize("s", CASES)
def test_realize_is_the_library_design(s: DesignSettings) -> None:
    r = realize(s)
    if s.window == "cutoff":
        ref = design(s.order, s.cutoff, s.fs, kind=s.kind, kappa=s.kappa, mu=s.mu, q=s.q,
                     xi="optimal", rule=s.rule).filter  # type: ignore[arg-type]
    elif s.kind == "central":
        ref = CentralJacobi(s.order, s.kappa, s.mu, s.q, T=s.T).fir(s.fs, "exact")
    else:
        ref = CausalJacobi(s.order, s.kappa, s.mu, s.q, N=s.N).fir(s.fs, "exact")
    np.testing.assert_array_equal(r.filter.taps, ref.taps)
    assert r.filter.delay == ref.delay


@pytest.mark.parametrize("s", CASES)
def test_curves_equal_independent_response(s: DesignSettings) -> None:
    f = realize(s).filter
    c = model.curves(f)
    h = direct_response(f.taps, f.lead, f.fs, c.f)
    np.testing.assert_allclose(10 ** (c.magnitude_db / 20), np.abs(h), rtol=1e-9,
                               atol=1e-12 * np.abs(h).max())
    w = 2 * np.pi * c.f
    np.testing.assert_allclose(c.normalized_amplitude, np.abs(h) / w ** f.order, rtol=1e-9,
                               atol=1e-12 * np.abs(h).max() / w.min() ** f.order)
    np.testing.assert_allclose(c.ideal_db, 20 * f.order * np.log10(w))
    fc = direct_cutoff(f.taps, f.lead, f.fs, f.order)
    passband = c.f < fc
    gd = direct_group_delay(f.taps, f.lead, f.fs, c.f[passband])
    # the plotted group delay is a centred difference of the phase on the log grid
    np.testing.assert_allclose(c.group_delay[passband], gd, atol=2e-3 / f.fs + 1e-3 * abs(gd).max())
    # the phase, unwrapped on a dense linear grid from the first plotted frequency
    dense = np.linspace(c.f[0], fc, 20 * f.ntaps + 2000)
    ph = np.unwrap(np.angle(direct_response(f.taps, f.lead, f.fs, dense)))
    start = f.order * np.pi / 2 - 2 * np.pi * dense[0] * f.delay
    ph += 2 * np.pi * np.round((start - ph[0]) / (2 * np.pi))
    np.testing.assert_allclose(c.phase_deg[passband],
                               np.degrees(np.interp(c.f[passband], dense, ph)), atol=0.5)


@pytest.mark.parametrize("s", CASES)
def test_summary_row_values(s: DesignSettings) -> None:
    f = realize(s).filter
    row = model.summary_row(f)
    taps = np.asarray(f.taps)
    assert row.cutoff_hz == pytest.approx(direct_cutoff(taps, f.lead, f.fs, f.order), rel=1e-7)
    assert row.noise_l1 == pytest.approx(float(np.sum(np.abs(taps))), rel=1e-12)
    assert row.noise_l2 == pytest.approx(float(np.sqrt(np.sum(taps ** 2))), rel=1e-12)
    assert row.ntaps == taps.size and row.delay_s == f.delay
    # exact on t^d, not on t^(d+1) (moments about the estimated instant, plain numpy sums)
    u = (f.lag_samples - np.arange(taps.size)) / f.fs
    d = row.exactness_degree
    assert d is not None

    def moment(m: int) -> float:
        return float(np.sum(taps * u ** m) / math.factorial(m)) * (-1) ** (m - f.order)

    scale = float(np.sum(np.abs(taps) * np.abs(u) ** f.order)) / math.factorial(f.order)
    for m in range(d + 1):
        assert moment(m) == pytest.approx(1.0 if m == f.order else 0.0, abs=1e-8 * scale)
    top = float(np.sum(np.abs(taps) * np.abs(u) ** (d + 1))) / math.factorial(d + 1)
    assert abs(moment(d + 1)) > 1e-6 * top
    assert row.truncation_moment == pytest.approx(top, rel=1e-9)


@pytest.mark.parametrize("kind", ["central", "causal"])
def test_comparators_tuned_to_the_design_cutoff(kind: str) -> None:
    from jacobidiff import SavitzkyGolay
    from jacobidiff.cutoff import cutoff

    r = realize(DesignSettings(kind=kind, comparators=model.COMPARATORS))
    target = cutoff(r.filter)
    bw, sg, fir = model.comparators(r)
    assert cutoff(bw) == pytest.approx(target, rel=1e-6)
    assert cutoff(fir) == pytest.approx(target, rel=1e-6)
    assert ("zero-phase" in bw.name) == (kind == "central")
    assert (fir.lead > 0) == (kind == "central") and fir.ntaps == r.filter.ntaps + 2
    # Savitzky-Golay: the window whose cutoff is closest on the odd-window lattice
    wl = sg.ntaps
    po = r.filter.order + 2

    def sg_cut(n: int) -> float:
        return cutoff(SavitzkyGolay(r.filter.order, n, po, pos=None if kind == "central"
                                    else n - 1).realize(r.filter.fs))

    here = abs(cutoff(sg) - target)
    assert here <= abs(sg_cut(wl + 2) - target) and here <= abs(sg_cut(wl - 2) - target)


def test_spec_json_round_trip_through_the_spec_reader_and_cli(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    from jacobidiff.cli import main
    from jacobidiff.specs import load_spec_file

    for s in CASES:
        r = realize(s)
        path = tmp_path / "spec.json"
        path.write_text(model.spec_json(r))
        glob, specs = load_spec_file(str(path))
        assert glob == {"fs": s.fs, "order": s.order}
        rebuilt = specs[0].build(glob["fs"], glob["order"])
        np.testing.assert_allclose(rebuilt.taps, r.filter.taps, rtol=0, atol=1e-12 * np.abs(
            r.filter.taps).max())
        assert main(["compare", "--spec", str(path), "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert json.dumps(out)  # the CLI read it and reported the filter


@settings(max_examples=12, deadline=None)
@given(kind=st.sampled_from(["causal", "central"]), order=st.integers(0, 3),
       kappa=st.floats(-0.5, 6.0), mu=st.floats(-0.5, 6.0), q=st.integers(0, 4),
       half=st.integers(8, 80))
def test_spec_and_snippet_rebuild_any_window_design(kind: str, order: int, kappa: float,
                                                    mu: float, q: int, half: int) -> None:
    import tempfile

    from jacobidiff.specs import load_spec_file

    s = DesignSettings(kind=kind, order=order, fs=500.0, window="N", N=2 * half,
                       kappa=kappa, mu=mu, q=q)
    r = realize(s)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "d.json"
        path.write_text(model.spec_json(r))
        glob, specs = load_spec_file(str(path))
    rebuilt = specs[0].build(glob["fs"], glob["order"])
    scale = np.abs(r.filter.taps).max()
    np.testing.assert_allclose(rebuilt.taps, r.filter.taps, rtol=0, atol=1e-11 * scale)
    namespace: dict[str, object] = {}
    exec(model.python_snippet(r), namespace)
    np.testing.assert_array_equal(namespace["filt"].taps, r.filter.taps)  # type: ignore[attr-defined]


def test_automatic_design_is_the_library_choice_with_its_runners_up() -> None:
    s = DesignSettings(kind="central", automatic=True, reject=(20.0,))
    r = realize(s)
    ref = design(s.order, s.cutoff, s.fs, kind="central", rule="exact", reject=[20.0])
    np.testing.assert_array_equal(r.filter.taps, ref.filter.taps)
    columns, rows = model.runners_up(r)
    assert columns[:4] == ["kind", "kappa", "mu", "q"] and len(rows) >= 2
    assert rows[0][1:4] == [ref.design.kappa, ref.design.mu, ref.design.q]
    h = direct_response(r.filter.taps, r.filter.lead, s.fs, np.array([20.0, 1.0]))
    assert abs(h[0]) <= 1e-6 * abs(h[1])  # the rejected frequency is a zero
    namespace: dict[str, object] = {}
    exec(model.python_snippet(r), namespace)
    np.testing.assert_array_equal(namespace["filt"].taps, r.filter.taps)  # type: ignore[attr-defined]
    assert model.runners_up(realize(DesignSettings())) == ([], [])


def test_c_export_holds_the_taps() -> None:
    r = realize(DesignSettings(kind="causal"))
    header, source = model.c_header(r), model.c_source(r)
    assert f"#define JD_FILTER_NTAPS {r.filter.ntaps}" in header
    body = source.split("jd_filter_taps[JD_FILTER_NTAPS] = {")[1].split("};")[0]
    g = np.array([float(v) for v in re.findall(r"[-+0-9.e]+", body)])
    np.testing.assert_allclose(g * r.filter.fs ** r.filter.order, r.filter.taps, rtol=1e-15,
                               atol=1e-15 * np.abs(r.filter.taps).max())


def test_figure_export_formats() -> None:
    r = realize(DesignSettings(comparators=("butterworth",)))
    png = model.figure_bytes([r.filter, *model.comparators(r)], "png")
    svg = model.figure_bytes([r.filter], "svg")
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and b"<svg" in svg[:400]
    with pytest.raises(ValueError, match="fmt must be 'png' or 'svg'"):
        model.figure_bytes([r.filter], "gif")


def _library_message(call: object) -> str:
    try:
        call()  # type: ignore[operator]
    except (ValueError, TypeError) as exc:
        return str(exc)
    raise AssertionError("the library accepted the value")


INVALID = [
    ("kappa", {"kappa": -3.0}, lambda: design(1, 8.0, 100.0, kind="central", kappa=-3.0,
                                              mu=2.0, q=2, xi="optimal")),
    ("mu", {"mu": -1.0, "window": "N"}, lambda: CentralJacobi(1, 2.0, -1.0, 2, N=20)),
    ("q", {"q": -1, "window": "N"}, lambda: CentralJacobi(1, 2.0, 2.0, -1, N=20)),
    ("order", {"order": -1}, lambda: design(-1, 8.0, 100.0, kind="central", kappa=2.0,
                                            mu=2.0, q=2, xi="optimal")),
    ("fs", {"fs": 0.0}, lambda: design(1, 8.0, 0.0, kind="central", kappa=2.0, mu=2.0, q=2,
                                       xi="optimal")),
    ("cutoff", {"cutoff": 60.0}, lambda: design(1, 60.0, 100.0, kind="central", kappa=2.0,
                                                mu=2.0, q=2, xi="optimal")),
    ("T", {"window": "T", "T": 0.123}, lambda: CentralJacobi(1, 2.0, 2.0, 2, T=0.123)
     .fir(100.0, "exact")),
    ("N", {"window": "N", "N": 21}, lambda: CentralJacobi(1, 2.0, 2.0, 2, N=21)
     .fir(100.0, "exact")),
    ("xi", {"kind": "causal", "window": "N", "xi": "1.5"},
     lambda: CausalJacobi(1, 2.0, 2.0, 2, N=20, xi=1.5)),
]


@pytest.mark.parametrize(("field", "change", "call"), INVALID, ids=[c[0] for c in INVALID])
def test_invalid_values_give_the_library_message_and_its_field(field: str, change: dict,
                                                                call: object) -> None:
    s = replace(DesignSettings(), **change)
    with pytest.raises((ValueError, TypeError)) as info:
        realize(s)
    assert str(info.value) == _library_message(call)
    assert (getattr(info.value, "field", "") or field_of_error(str(info.value))) == field


def test_designer_specific_errors_name_their_field() -> None:
    for change, field in (({"xi": "soon"}, "xi"), ({"rule": "midpoint"}, "rule"),
                          ({"reject": (50.0,)}, "reject"),
                          ({"automatic": True, "window": "N"}, "cutoff")):
        with pytest.raises(SettingsError) as info:
            realize(replace(DesignSettings(), **change))
        assert info.value.field == field
    with pytest.raises(SettingsError, match="reject must be frequencies"):
        model.parse_frequencies("50, abc")
    assert model.parse_frequencies(" 50 100,150 ") == (50.0, 100.0, 150.0)


def test_windows_too_long_to_draw_are_refused_before_realization() -> None:
    for change, field in (({"window": "N", "N": 2_000_000}, "N"),
                          ({"window": "T", "T": 1e4}, "T"),
                          ({"fs": 1e7, "cutoff": 1.0}, "cutoff")):
        with pytest.raises(SettingsError, match="up to 200000 sampling intervals") as info:
            realize(replace(DesignSettings(), **change))
        assert info.value.field == field


@settings(max_examples=40, deadline=None)
@given(kind=st.sampled_from(["causal", "central", "other"]),
       order=st.integers(-2, 25), fs=st.floats(-10.0, 1e5) | st.just(math.nan),
       window=st.sampled_from(["cutoff", "T", "N"]),
       cutoff=st.floats(-1.0, 1e4) | st.sampled_from([math.nan, math.inf]),
       T=st.floats(-1.0, 50.0) | st.just(math.nan), N=st.integers(-5, 300_000),
       kappa=st.floats(-3.0, 2000.0) | st.just(math.nan), q=st.integers(-2, 60),
       xi=st.sampled_from(["optimal", "0", "0.3", "1.5", "x", ""]),
       rule=st.sampled_from(["exact", "trapezoidal", "midpoint", "simpson", "product", "bad"]))
def test_any_input_realizes_or_gives_a_readable_error(kind: str, order: int, fs: float,
                                                      window: str, cutoff: float, T: float,
                                                      N: int, kappa: float, q: int, xi: str,
                                                      rule: str) -> None:
    s = DesignSettings(kind=kind, order=order, fs=fs, window=window, cutoff=cutoff, T=T, N=N,
                       kappa=kappa, mu=2.0, q=q, xi=xi, rule=rule)
    try:
        r = realize(s)
    except (ValueError, TypeError) as exc:
        message = str(exc)
        assert message and "\n" not in message and "Traceback" not in message
        return
    assert r.filter.ntaps <= model.MAX_INTERVALS + 1
    assert np.all(np.isfinite(r.filter.taps))


def test_builtin_signals_and_estimate() -> None:
    fine = builtin_signal("clean", 1e5, 1, duration=0.01)
    np.testing.assert_allclose(np.gradient(fine.x, fine.t)[1:-1], fine.truth[1:-1], rtol=0,
                               atol=1e-4 * np.abs(fine.truth).max())
    noisy = builtin_signal("3.2.2", 1000.0, 1)
    assert 0.15 < np.std(noisy.x - builtin_signal("clean", 1000.0, 1).x) < 0.3
    f = realize(DesignSettings(kind="causal", fs=1000.0, cutoff=50.0)).filter
    clean = builtin_signal("clean", 1000.0, 1)
    e = estimate(f, clean, "nan")
    np.testing.assert_allclose(e.t, clean.t - f.delay)
    np.testing.assert_array_equal(e.y, f.apply(clean.x))
    ok = np.isfinite(e.y)
    assert e.rmse == pytest.approx(float(np.sqrt(np.mean((e.y[ok] - derivative(e.t[ok], 1))
                                                          ** 2))))
    assert e.rmse < 0.02 * np.abs(clean.truth).max()
    trimmed = estimate(f, clean, "trim")
    assert trimmed.t.size == clean.t.size - f.ntaps + 1 and np.all(np.isfinite(trimmed.y))


def test_csv_signals() -> None:
    one = csv_signal(b"x\n1\n2\n4\n", 10.0)
    np.testing.assert_array_equal(one.t, [0.0, 0.1, 0.2])
    two = csv_signal(b"t,x\n0,1\n0.01,2\n0.02,3\n", 100.0)
    np.testing.assert_array_equal(two.x, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="sampled at 50 Hz, not at fs = 100 Hz"):
        csv_signal(b"t,x\n0,1\n0.02,2\n0.04,3\n", 100.0)
    with pytest.raises(ValueError, match=r"^upload.csv: data row 3, column 1: 'a' is not"):
        csv_signal(b"x\n1\na\n", 100.0)
    with pytest.raises(ValueError, match="1 column"):
        csv_signal(b"1,2,3\n4,5,6\n", 100.0)


def test_import_jacobidiff_and_its_gui_package_do_not_import_panel() -> None:
    code = ("import sys, jacobidiff, jacobidiff.gui, jacobidiff.gui.model; "
            "bad = [m for m in ('panel', 'bokeh') if m in sys.modules]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_state_settings_and_saved_designs() -> None:
    pytest.importorskip("param", reason="the designer's state needs param (jacobidiff[gui])")
    from jacobidiff.gui.state import URL_PARAMETERS, DesignerState

    st_ = DesignerState(kind="causal", window="N", N=50, reject="50, 60", comparators=["fir"])
    s = st_.settings()
    assert (s.kind, s.N, s.reject, s.comparators) == ("causal", 50, (50.0, 60.0), ("fir",))
    assert set(URL_PARAMETERS) <= set(st_.param) and "saved" not in URL_PARAMETERS
    st_.save_design()
    st_.save_design()
    assert st_.saved == [replace(s, comparators=())]
    st_.clear_saved()
    assert st_.saved == []
