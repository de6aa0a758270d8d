"""The designer in a real browser: headless Chromium driven by selenium (tests/gui_browser.py).

The server runs on 127.0.0.1 inside the test. Controls are changed as a user would (typing
into a field) or through their Bokeh models; the plotted data are read back from the page's
``ColumnDataSource`` objects and compared with the library's filters, computed here
independently. Screenshots go to ``$JACOBIDIFF_GUI_SCREENSHOTS`` (the docs use
``docs/_static/gui``) or to the test's temporary directory. The redraw time is measured in
the page and logged, never asserted.
"""

from __future__ import annotations

import html
import json
import os
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from gui_browser import Browser, served_designer, skip_reason

_REASON = skip_reason()
pytestmark = pytest.mark.skipif(_REASON is not None, reason=_REASON or "")

PLOT_SOURCES = ("magnitude", "phase", "group-delay", "amplitude", "taps")


@pytest.fixture(scope="module")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    target = os.environ.get("JACOBIDIFF_GUI_SCREENSHOTS")
    path = Path(target) if target else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Browser, str]]:
    with served_designer() as url:
        browser = Browser(tmp_path_factory.mktemp("chromium"))
        try:
            yield browser, url
        finally:
            browser.quit()


def _text(b: Browser, cls: str) -> str:
    raw = b.model(cls, "text") or ""
    return html.unescape(re.sub(r"<[^>]+>", "", html.unescape(raw))).strip()


def _assert_plots_equal_filter(b: Browser, filt: object) -> None:
    from test_gui_model import direct_response

    from jacobidiff.gui import model

    ref = model.curves(filt)  # type: ignore[arg-type]
    mag = b.source("magnitude")
    np.testing.assert_allclose(mag["f"], ref.f, rtol=1e-12)
    h = direct_response(filt.taps, filt.lead, filt.fs, mag["f"])  # type: ignore[attr-defined]
    lib = filt.frequency_response(mag["f"]).magnitude  # type: ignore[attr-defined]
    plotted = 10 ** (mag["y"] / 20)
    for other in (lib, np.abs(h)):  # the library's response, and the explicit sum
        np.testing.assert_allclose(plotted, other, rtol=1e-9, atol=1e-12 * other.max())
    for name, values in (("phase", ref.phase_deg), ("group-delay", ref.group_delay),
                         ("amplitude", ref.normalized_amplitude)):
        np.testing.assert_allclose(b.source(name)["y"], values, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(b.source("taps")["h"], filt.taps, rtol=0, atol=0)  # type: ignore[attr-defined]


def _assert_table_row(b: Browser, filt: object, row: int = 0) -> None:
    from jacobidiff.bounds import error_bounds
    from jacobidiff.cutoff import cutoff

    table = b.source("summary")
    bounds = error_bounds(filt)  # type: ignore[arg-type]
    assert table["cutoff_hz"][row] == pytest.approx(cutoff(filt), rel=1e-12)  # type: ignore[arg-type]
    assert table["delay_s"][row] == pytest.approx(filt.delay, abs=1e-15)  # type: ignore[attr-defined]
    assert table["ntaps"][row] == filt.ntaps  # type: ignore[attr-defined]
    assert table["exactness_degree"][row] == bounds.exactness_degree
    assert table["noise_l1"][row] == pytest.approx(np.sum(np.abs(filt.taps)), rel=1e-12)  # type: ignore[attr-defined]
    assert table["noise_l2"][row] == pytest.approx(np.sqrt(np.sum(filt.taps ** 2)), rel=1e-12)  # type: ignore[attr-defined]
    assert table["truncation_moment"][row] == pytest.approx(bounds.truncation_moment(), rel=1e-12)


def test_page_is_offline_and_draws_the_default_design(page: tuple[Browser, str],
                                                      shots: Path) -> None:
    from jacobidiff import design

    b, url = page
    b.open(url)
    origin = url.split("/jacobidiff")[0]
    urls = b.resource_urls()
    assert any("bokeh" in u for u in urls)
    outside = [u for u in urls if not (u.startswith(origin + "/") or u.startswith(("data:",
                                                                                   "blob:")))]
    assert outside == [], f"the page loaded resources from outside {origin}: {outside}"
    ref = design(1, 8.0, 100.0, kind="central", kappa=2.0, mu=2.0, q=2, xi="optimal").filter
    _assert_plots_equal_filter(b, ref)
    _assert_table_row(b, ref)
    assert b.js("return Bokeh.documents[0].get_model_by_name('cutoff-span').location") == \
        pytest.approx(b.source("summary")["cutoff_hz"][0], rel=1e-12)
    b.screenshot(shots / "frequency.png")


def test_typing_and_controls_redraw_with_the_library_response(page: tuple[Browser, str],
                                                              shots: Path) -> None:
    from jacobidiff import CausalJacobi
    from jacobidiff.cutoff import cutoff

    b, url = page
    b.open(url)
    before = b.source("magnitude")["y"]
    b.type_into("jd-kappa", "3")  # a user typing into the field
    b.wait("return Math.abs(Bokeh.documents[0].get_model_by_name('summary').data"
           ".cutoff_hz[0] - arguments[0]) > 1e-9", float(b.source("summary")["cutoff_hz"][0]))
    assert not np.array_equal(before, b.source("magnitude")["y"])
    b.set("jd-kind", "active", 0, ("magnitude", "summary"))  # causal
    b.set("jd-window", "active", 2, ("summary",))  # window by N
    b.set("jd-N", "value", 50, ("magnitude", "summary"))
    ref = CausalJacobi(1, 3.0, 2.0, 2, N=50, xi="optimal").fir(100.0, "exact")
    _assert_plots_equal_filter(b, ref)
    _assert_table_row(b, ref)
    # overlays: the three comparators tuned to the same cutoff, one table row each
    b.set("jd-comparators", "active", [0, 1, 2], ("summary", "overlay-magnitude"))
    table = b.source("summary")
    assert len(table["name"]) == 4
    np.testing.assert_allclose(table["cutoff_hz"][[1, 3]], cutoff(ref), rtol=1e-6)
    assert "Butterworth" in table["name"][1] and "Savitzky" in table["name"][2]
    assert len(b.source("overlay-magnitude")["label"]) == 3
    # a saved design stays as an overlay after the next change
    b.click("jd-save")
    b.wait("return Bokeh.documents[0].get_model_by_name('summary').data.name.length == 5")
    b.set("jd-q", "value", 3, ("magnitude", "summary"))
    table = b.source("summary")
    assert len(table["name"]) == 5 and "q=2" in table["name"][4] and "q=3" in table["name"][0]
    b.screenshot(shots / "overlays.png")
    b.show_tab(1)
    b.screenshot(shots / "table.png")


def test_invalid_value_shows_the_library_message_and_the_app_stays_alive(
        page: tuple[Browser, str], shots: Path) -> None:
    from jacobidiff import design

    b, url = page
    b.open(url)
    good = b.source("magnitude")["y"]
    b.set("jd-kappa", "value", -3.0, ("jd-error-kappa",))
    try:
        design(1, 8.0, 100.0, kind="central", kappa=-3.0, mu=2.0, q=2, xi="optimal")
    except ValueError as exc:
        message = str(exc)
    assert _text(b, "jd-error-kappa") == message
    assert b.model("jd-error-kappa", "visible") is True
    np.testing.assert_array_equal(b.source("magnitude")["y"], good)  # last good plot kept
    b.screenshot(shots / "error.png")
    b.set("jd-kappa", "value", 2.5, ("jd-error-kappa", "magnitude", "summary"))
    assert b.model("jd-error-kappa", "visible") is False
    # a text field: xi of a causal design
    b.set("jd-kind", "active", 0, ("magnitude", "summary"))
    b.set("jd-xi", "value", "1.5", ("jd-error-xi",))
    try:
        design(1, 8.0, 100.0, kind="causal", kappa=2.5, mu=2.0, q=2, xi=1.5)
    except ValueError as exc:
        message = str(exc)
    assert _text(b, "jd-error-xi") == message
    b.set("jd-xi", "value", "0", ("jd-error-xi", "magnitude", "summary"))
    assert b.source("summary")["delay_s"][0] == 0.0  # xi = 0: the delay-free estimate


def test_state_is_in_the_url(page: tuple[Browser, str]) -> None:
    from jacobidiff import CausalJacobi

    b, url = page
    b.open(url + "?kind=causal&order=2&window=N&N=60&kappa=1.5&q=1")
    ref = CausalJacobi(2, 1.5, 2.0, 1, N=60, xi="optimal").fir(100.0, "exact")
    b.wait("return Bokeh.documents[0].get_model_by_name('taps').data.h.length == 61")
    _assert_plots_equal_filter(b, ref)
    b.set("jd-mu", "value", 3.0, ("magnitude", "summary"))
    b.wait("return window.location.search.includes('mu=3')")
    assert "kind=causal" in b.driver.current_url and "N=60" in b.driver.current_url


def test_exports(page: tuple[Browser, str], shots: Path) -> None:
    from jacobidiff import CentralJacobi
    from jacobidiff.specs import load_spec_file

    b, url = page
    b.open(url + "?window=N&N=30&q=3")
    ref = CentralJacobi(1, 2.0, 2.0, 3, N=30).fir(100.0, "exact")
    b.show_tab(3)
    b.wait("return jdModel('jd-spec').value.includes('filters')")
    spec = b.download("jd-download-spec", "design.json")
    path = b.downloads / "design.json"
    glob, specs = load_spec_file(str(path))
    assert json.loads(spec) == json.loads(b.model("jd-spec", "value"))
    np.testing.assert_allclose(specs[0].build(glob["fs"], glob["order"]).taps, ref.taps,
                               rtol=0, atol=1e-12 * np.abs(ref.taps).max())
    namespace: dict[str, object] = {}
    exec(b.download("jd-download-python", "design.py").decode(), namespace)
    np.testing.assert_array_equal(namespace["filt"].taps, ref.taps)  # type: ignore[attr-defined]
    header = b.download("jd-download-header", "jd_filter.h").decode()
    assert "#define JD_FILTER_NTAPS 31" in header
    assert b.download("jd-download-png", "bode.png").startswith(b"\x89PNG")
    assert b"<svg" in b.download("jd-download-svg", "bode.svg")[:400]
    b.screenshot(shots / "export.png")


def test_time_domain_builtin_signal_and_csv(page: tuple[Browser, str], shots: Path,
                                            tmp_path: Path) -> None:
    from jacobidiff import design
    from jacobidiff.gui.signals import builtin_signal

    b, url = page
    b.open(url + "?kind=causal&fs=1000&cutoff=25")
    ref = design(1, 25.0, 1000.0, kind="causal", kappa=2.0, mu=2.0, q=2, xi="optimal").filter
    b.show_tab(2)
    b.wait("return Bokeh.documents[0].get_model_by_name('estimate').data.y.length > 0")
    sig = builtin_signal("3.2.2", 1000.0, 1)
    est = b.source("estimate")
    np.testing.assert_allclose(est["t"], sig.t - ref.delay)
    np.testing.assert_allclose(est["y"], ref.apply(sig.x, edges="shrink"), rtol=1e-12,
                               atol=1e-9)
    np.testing.assert_allclose(b.source("truth")["y"], sig.truth)
    assert f"delay {ref.delay:.6g} s" in _text(b, "jd-signal-status")
    b.screenshot(shots / "time-domain.png")
    t = np.arange(500) / 1000.0
    x = np.sin(2 * np.pi * 3 * t) + t ** 2
    csv = tmp_path / "ramp.csv"
    csv.write_text("t,x\n" + "".join(f"{a!r},{v!r}\n" for a, v in zip(t.tolist(), x.tolist(),
                                                                      strict=True)))
    b.set("jd-signal", "value", "csv", ("jd-error-signal",))  # no file yet: a message
    assert "load a CSV file" in _text(b, "jd-error-signal")
    field = b.js("const hosts = jdFindAll(document, 'jd-csv', []);"
                 "for (const h of hosts) { const i = jdFindTag(h.shadowRoot || h, 'input');"
                 " if (i) return i; } return null;")
    field.send_keys(str(csv))
    b.wait("return Bokeh.documents[0].get_model_by_name('signal').data.t.length == 500")
    np.testing.assert_allclose(b.source("estimate")["y"], ref.apply(x, edges="shrink"),
                               rtol=1e-12, atol=1e-9)


def test_automatic_design_shows_its_runners_up(page: tuple[Browser, str], shots: Path) -> None:
    from jacobidiff import design

    b, url = page
    b.open(url)
    b.set("jd-reject", "value", "20", ("jd-error-reject",))  # needs 'automatic'
    assert "automatic" in _text(b, "jd-error-reject")
    b.set("jd-automatic", "active", True, ("summary", "runners-up"))
    ref = design(1, 8.0, 100.0, kind="central", rule="exact", reject=[20.0])
    _assert_plots_equal_filter(b, ref.filter)
    ranking = b.source("runners-up")
    columns, rows = ref.runner_up_table()
    assert len(ranking["kappa"]) == len(rows) >= 2
    np.testing.assert_allclose(ranking["q"], [r[columns.index("q")] for r in rows])
    b.show_tab(1)
    b.screenshot(shots / "automatic.png")


def redraw_times(b: Browser, values: tuple[float, ...] = (2.5, 3.0, 3.5)
                 ) -> tuple[list[float], list[float]]:
    """ms from a change of kappa to the redrawn plots, and to the updated table."""
    plots, tables = [], []
    for k in values:
        times = b.set_timed("jd-kappa", "value", k, (*PLOT_SOURCES, "summary"))
        plots.append(max(times[:-1]))
        tables.append(times[-1])
    return plots, tables


def test_redraw_time_up_to_1e4_taps_is_measured(page: tuple[Browser, str]) -> None:
    from jacobidiff import CentralJacobi

    b, url = page
    b.open(url + "?fs=10000&window=N&N=10000")
    b.wait("return Bokeh.documents[0].get_model_by_name('taps').data.h.length == 10001")
    plots, tables = redraw_times(b)
    print(f"\n10001 taps, kappa changed: plots redrawn after {plots} ms (median "
          f"{np.median(plots):.0f}), table after {tables} ms (median {np.median(tables):.0f})")
    assert min(plots) > 0 and min(tables) > 0  # every change redrawn (durations are logged)
    _assert_plots_equal_filter(b, CentralJacobi(1, 3.5, 2.0, 2, N=10000).fir(10000.0, "exact"))
