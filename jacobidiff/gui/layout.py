"""The Panel layout of the designer: controls bound to one state, Bokeh plots, tables, exports.

Everything shown is computed by :mod:`jacobidiff.gui.model` and
:mod:`jacobidiff.gui.signals` from :class:`~jacobidiff.gui.state.DesignerState`; the
controls are generated from its parameters (``from_param``), and functions of the state
bound with ``pn.bind(..., watch=True)`` (:meth:`Designer.refresh` for the design,
:meth:`Designer.refresh_signal` for the time domain) push the new data into the Bokeh
sources (named, so the browser test reads them:
``Bokeh.documents[0].get_model_by_name("magnitude")``). A value the library rejects shows
its message next to its control and leaves the last good plots in place.

Panel and Bokeh are imported here, never by ``import jacobidiff``.
"""

from __future__ import annotations

import functools
import io
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource
from bokeh.models.annotations import Span
from bokeh.models.widgets.tables import (
    DataTable,
    ScientificFormatter,
    StringFormatter,
    TableColumn,
)
from bokeh.palettes import Category10
from bokeh.plotting import figure

from ..filters import Filter
from . import model
from .signals import Signal, builtin_signal, csv_signal, estimate
from .state import URL_PARAMETERS, DesignerState

#: Parameters whose change recomputes the design and its plots.
DESIGN_PARAMETERS: tuple[str, ...] = ("kind", "order", "fs", "window", "cutoff", "T", "N",
                                      "kappa", "mu", "q", "xi", "rule", "automatic",
                                      "reject", "comparators", "saved")
#: Parameters whose change recomputes only the time-domain tab.
SIGNAL_PARAMETERS: tuple[str, ...] = ("edges", "signal", "csv")
#: Controls that can show an error message, in the order of the sidebar.
LABELS: dict[str, str] = {
    "kind": "kind", "order": "order n", "fs": "fs (Hz)", "window": "window by",
    "cutoff": "cutoff (Hz)", "T": "T (s)", "N": "N (intervals)", "kappa": "κ (newest end)",
    "mu": "μ (oldest end)", "q": "q", "xi": "ξ ('optimal' or 0..1)", "rule": "rule",
    "edges": "edges", "reject": "reject (Hz, automatic)",
}
_COLORS = Category10[10]
#: Longest window drawn as stems (longer ones as a line).
STEM_TAPS = 400
#: Indices of the tabs computed only while shown.
TABLE_TAB, TIME_TAB, EXPORT_TAB = 1, 2, 3
_TABLE_FIELDS: tuple[tuple[str, str], ...] = (
    ("name", "filter"), ("cutoff_hz", "cutoff (Hz)"), ("delay_s", "delay (s)"),
    ("ntaps", "taps"), ("exactness_degree", "exact degree"), ("noise_l1", "Σ|h| (s^-n)"),
    ("noise_l2", "√Σh² (s^-n)"), ("truncation_moment", "truncation coeff."))


def _finite(values: Any) -> np.ndarray:
    """A float array with ``nan`` where not finite (sent to the page as a binary buffer)."""
    a = np.asarray(values, dtype=float)
    return np.where(np.isfinite(a), a, np.nan)


def _update(source: ColumnDataSource, data: dict[str, Any]) -> None:
    """Replace ``source.data`` unless every column is already equal (saves a round trip)."""
    old = source.data
    if set(old) == set(data) and all(_same(old[k], v) for k, v in data.items()):
        return
    source.data = data


def _same(a: Any, b: Any) -> bool:
    """Equal columns (numbers with nan equal to nan, text, or lists of arrays)."""
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype.kind in "fciu" \
            and b.dtype.kind in "fciu":
        return bool(np.array_equal(a, b, equal_nan=True))
    a, b = list(a), list(b)
    return len(a) == len(b) and all(
        np.array_equal(np.asarray(x), np.asarray(y)) if isinstance(x, np.ndarray)
        or isinstance(y, np.ndarray) else bool(x == y) for x, y in zip(a, b, strict=True))


def _columns(fields: Sequence[tuple[str, str]]) -> list[TableColumn]:
    """Table columns: text for names and kinds, numbers with 6 significant digits."""
    return [TableColumn(field=key, title=title, width=420 if key == "name" else 100,
                        formatter=StringFormatter() if key in ("name", "kind", "feasible")
                        else ScientificFormatter(precision=6))
            for key, title in fields]


def _text(export: Any, r: model.Realized) -> str:
    """An export's text, or the library's reason why this filter cannot be exported so."""
    try:
        return str(export(r))
    except ValueError as exc:
        return f"not available: {exc}"


def _cell(value: Any) -> Any:
    if value is None:
        return math.nan
    return value


class Designer:
    """One session of the designer: its state, Bokeh sources, plots and layout.

    Parameters
    ----------
    state : DesignerState, optional
        The state to show (a new default one if omitted).
    """

    def __init__(self, state: DesignerState | None = None) -> None:
        self.state = state or DesignerState()
        initial: dict[str, dict[str, list[Any]]] = {
            "magnitude": {"f": [], "y": [], "ideal": []},
            "phase": {"f": [], "y": []},
            "group-delay": {"f": [], "y": []},
            "amplitude": {"f": [], "y": [], "ideal": []},
            "taps": {"k": [], "t": [], "h": []},
            "overlay-magnitude": {"xs": [], "ys": [], "label": [], "color": []},
            "overlay-phase": {"xs": [], "ys": [], "label": [], "color": []},
            "overlay-group-delay": {"xs": [], "ys": [], "label": [], "color": []},
            "overlay-amplitude": {"xs": [], "ys": [], "label": [], "color": []},
            "summary": {key: [] for key, _ in _TABLE_FIELDS},
            "runners-up": {},
            "signal": {"t": [], "x": []},
            "estimate": {"t": [], "y": []},
            "truth": {"t": [], "y": []},
        }
        self.sources = {name: ColumnDataSource(data, name=name)
                        for name, data in initial.items()}
        self.cutoff_span = Span(location=0.0, dimension="height", line_dash="dashed",
                                line_color="#d62728", name="cutoff-span")
        self.errors = {name: pn.pane.Alert("", alert_type="danger", visible=False,
                                           css_classes=[f"jd-error-{name}"], margin=(0, 5))
                       for name in (*LABELS, "general", "signal")}
        self.status = pn.pane.Markdown("", css_classes=["jd-status"], margin=(5, 5, 0, 5))
        self.cutoff_status = pn.pane.Markdown("", css_classes=["jd-cutoff-status"],
                                              margin=(5, 5, 0, 5))
        self.signal_status = pn.pane.Markdown("", css_classes=["jd-signal-status"])
        self.realized: model.Realized | None = None
        self._stale: set[int] = set()
        self.widgets: dict[str, Any] = {}
        self.overlays: list[Filter] = []
        self.plots = self._frequency_plots()
        self.time_plots = self._time_plots()
        self.layout = self._layout()
        bind: Any = pn.bind
        bind(self.refresh, **{p: self.state.param[p] for p in DESIGN_PARAMETERS}, watch=True)
        bind(self.refresh_signal, **{p: self.state.param[p] for p in SIGNAL_PARAMETERS},
             watch=True)
        bind(self.refresh_tab, self.tabs.param.active, watch=True)
        bind(self.enable, self.state.param.automatic, self.state.param.window,
             self.state.param.kind, watch=True)
        self.enable(self.state.automatic, self.state.window, self.state.kind)
        self.refresh()

    # --- construction --------------------------------------------------------------------
    def _frequency_plots(self) -> list[Any]:
        tools = "pan,wheel_zoom,box_zoom,reset,save"
        mag = figure(height=320, sizing_mode="stretch_width", x_axis_type="log", tools=tools,
                     title="magnitude (dB), cutoff dashed", x_axis_label="f (Hz)",
                     y_axis_label="|H| (dB)")
        xr = mag.x_range
        phase = figure(height=220, sizing_mode="stretch_width", x_axis_type="log", x_range=xr,
                       tools=tools, title="unwrapped phase (°)", x_axis_label="f (Hz)")
        gd = figure(height=220, sizing_mode="stretch_width", x_axis_type="log", x_range=xr,
                    tools=tools, title="group delay (s)", x_axis_label="f (Hz)")
        amp = figure(height=220, sizing_mode="stretch_width", x_axis_type="log", x_range=xr,
                     tools=tools, title="normalized amplitude |H|/|ω|^n against the ideal",
                     x_axis_label="f (Hz)")
        taps = figure(height=220, sizing_mode="stretch_width", tools=tools,
                      title="taps h[k] (impulse response)", x_axis_label="k (0 = newest)")
        for fig, key in ((mag, "magnitude"), (phase, "phase"), (gd, "group-delay"),
                         (amp, "amplitude")):
            over = self.sources[f"overlay-{key}"]
            labels: dict[str, Any] = ({"legend_field": "label"} if fig is mag else {})
            fig.multi_line("xs", "ys", source=over, line_color="color", line_width=1.5,
                           **labels)
            design_label: dict[str, Any] = {"legend_label": "design"} if fig is mag else {}
            fig.line("f", "y", source=self.sources[key], line_width=2.5, color=_COLORS[0],
                     **design_label)
        mag.line("f", "ideal", source=self.sources["magnitude"], color="black",
                 line_dash="dotted", legend_label="ideal (jω)^n")
        amp.line("f", "ideal", source=self.sources["amplitude"], color="black",
                 line_dash="dotted")
        # one legend for the linked plots, below the magnitude so it hides no curve and the
        # plots keep the same width
        legend = mag.legend[0]
        legend.label_text_font_size = "8pt"
        legend.click_policy = "hide"
        legend.orientation = "horizontal"
        legend.ncols = 3
        mag.add_layout(legend, "below")
        mag.add_layout(self.cutoff_span)
        # stems for short windows; a line for long ones (10^4 stems are slow to paint)
        stems = taps.segment("k", 0, "k", "h", source=self.sources["taps"], color=_COLORS[0])
        marks = taps.scatter("k", "h", source=self.sources["taps"], size=3, color=_COLORS[0])
        self.stems: list[Any] = [stems, marks]
        self.taps_line = taps.line("k", "h", source=self.sources["taps"], color=_COLORS[0],
                                   visible=False)
        return [mag, phase, gd, amp, taps]

    def _time_plots(self) -> list[Any]:
        tools = "pan,wheel_zoom,box_zoom,reset,save"
        sig = figure(height=220, sizing_mode="stretch_width", tools=tools, title="signal",
                     x_axis_label="t (s)")
        sig.line("t", "x", source=self.sources["signal"], color="#7f7f7f")
        est = figure(height=260, sizing_mode="stretch_width", tools=tools, x_range=sig.x_range,
                     title="estimate (at t - delay) and truth", x_axis_label="t (s)")
        est.line("t", "y", source=self.sources["truth"], color="black", line_dash="dashed",
                 legend_label="truth")
        est.line("t", "y", source=self.sources["estimate"], color=_COLORS[0], line_width=1.5,
                 legend_label="estimate")
        est.legend.location = "top_left"
        return [sig, est]

    def _control(self, name: str, **kwargs: Any) -> pn.Column:
        factory = kwargs.pop("widget")
        w = factory.from_param(self.state.param[name], name=LABELS.get(name, name),
                               css_classes=[f"jd-{name}"], **kwargs)
        self.widgets[name] = w
        return pn.Column(w, self.errors[name], margin=0)

    def enable(self, automatic: bool, window: str, kind: str) -> None:
        """Grey out the fields that the current choices ignore (a view of the state)."""
        ignored = {m for m in model.WINDOW_MODES if m != window}
        if automatic:
            ignored |= {"kappa", "mu", "q", "xi"}
        if kind == "central":
            ignored.add("xi")
        for name in ("cutoff", "T", "N", "kappa", "mu", "q", "xi"):
            self.widgets[name].disabled = name in ignored

    def _layout(self) -> Any:
        st = self.state
        w = pn.widgets
        controls = pn.Column(
            self._control("kind", widget=w.RadioButtonGroup),
            self._control("order", widget=w.IntInput),
            self._control("fs", widget=w.FloatInput),
            self._control("window", widget=w.RadioButtonGroup),
            self._control("cutoff", widget=w.FloatInput),
            self._control("T", widget=w.FloatInput),
            self._control("N", widget=w.IntInput),
            self._control("kappa", widget=w.FloatInput),
            self._control("mu", widget=w.FloatInput),
            self._control("q", widget=w.IntInput),
            self._control("xi", widget=w.TextInput),
            self._control("rule", widget=w.Select),
            w.Checkbox.from_param(st.param.automatic, name="automatic (choose κ, μ, q, ξ)",
                                  css_classes=["jd-automatic"]),
            self._control("reject", widget=w.TextInput),
            pn.pane.Markdown("**overlays**: comparators tuned to the same cutoff"),
            w.CheckBoxGroup.from_param(st.param.comparators, name="comparators",
                                       css_classes=["jd-comparators"]),
            pn.Row(w.Button.from_param(st.param.save, name="save design",
                                       css_classes=["jd-save"]),
                   w.Button.from_param(st.param.clear, name="clear saved",
                                       css_classes=["jd-clear"])),
            self.errors["general"],
            width=300)
        mag, phase, gd, amp, taps = self.plots
        runners = self._table("runners-up", [])
        self.runners_table = runners
        self.summary_table = self._table("summary", _TABLE_FIELDS)
        frequency = pn.Column(pn.Row(self.status, self.cutoff_status), pn.pane.Bokeh(mag),
                              pn.pane.Bokeh(phase), pn.pane.Bokeh(gd), pn.pane.Bokeh(amp),
                              pn.pane.Bokeh(taps), sizing_mode="stretch_width")
        table = pn.Column(
            pn.pane.Markdown("Figures of merit of the design and its overlays (cutoff: "
                             "-3 dB of the normalized amplitude; noise gains in s^-n; the "
                             "truncation bound is the coefficient times max|x^(d+1)|)."),
            pn.pane.Bokeh(self.summary_table),
            pn.pane.Markdown("**Runners-up of the automatic design** (best first)"),
            pn.pane.Bokeh(runners), sizing_mode="stretch_width")
        time = pn.Column(
            pn.Row(w.Select.from_param(st.param.signal, name="signal",
                                       css_classes=["jd-signal"]),
                   w.FileInput.from_param(st.param.csv, name="CSV", accept=".csv,.txt",
                                          css_classes=["jd-csv"]),
                   self._control("edges", widget=w.Select)),
            self.errors["signal"], self.signal_status,
            pn.pane.Bokeh(self.time_plots[0]), pn.pane.Bokeh(self.time_plots[1]),
            sizing_mode="stretch_width")
        wide = {"disabled": True, "sizing_mode": "stretch_width"}
        self.spec_text = w.TextAreaInput(label="spec JSON (jacobidiff compare --spec)",
                                         height=240, css_classes=["jd-spec"], **wide)
        self.snippet_text = w.TextAreaInput(label="Python", height=160,
                                            css_classes=["jd-snippet"], **wide)
        self.header_text = w.TextAreaInput(label="C header", height=240,
                                           css_classes=["jd-header"], **wide)
        downloads = pn.Row(
            w.FileDownload(callback=self._download("spec"), filename="design.json",
                           label="spec JSON", css_classes=["jd-download-spec"]),
            w.FileDownload(callback=self._download("python"), filename="design.py",
                           label="Python", css_classes=["jd-download-python"]),
            w.FileDownload(callback=self._download("header"), filename="jd_filter.h",
                           label="C header", css_classes=["jd-download-header"]),
            w.FileDownload(callback=self._download("source"), filename="jd_filter.c",
                           label="C source", css_classes=["jd-download-source"]),
            w.FileDownload(callback=self._download("png"), filename="bode.png",
                           label="PNG", css_classes=["jd-download-png"]),
            w.FileDownload(callback=self._download("svg"), filename="bode.svg",
                           label="SVG", css_classes=["jd-download-svg"]))
        exports = pn.Column(downloads, self.spec_text, self.snippet_text, self.header_text,
                            sizing_mode="stretch_width")
        self.tabs = pn.Tabs(("Frequency", frequency), ("Table", table), ("Time domain", time),
                            ("Export", exports), sizing_mode="stretch_width",
                            css_classes=["jd-tabs"])
        return pn.Row(controls, self.tabs, sizing_mode="stretch_width")

    def _table(self, name: str, fields: Sequence[tuple[str, str]]) -> DataTable:
        return DataTable(source=self.sources[name], columns=_columns(fields), height=160,
                         sizing_mode="stretch_width", index_position=None, name=f"table-{name}")

    def _download(self, what: str) -> Any:
        def content() -> io.BytesIO | io.StringIO:
            r = self.realized
            if r is None:
                return io.StringIO("")
            if what == "spec":
                return io.StringIO(_text(model.spec_json, r))
            if what == "python":
                return io.StringIO(model.python_snippet(r))
            if what == "header":
                return io.StringIO(_text(model.c_header, r))
            if what == "source":
                return io.StringIO(_text(model.c_source, r))
            return io.BytesIO(model.figure_bytes([r.filter, *self.overlays], what))

        return content

    # --- updates ---------------------------------------------------------------------------
    def _show_error(self, field: str, message: str) -> None:
        target = field if field in self.errors else "general"
        for name, pane in self.errors.items():
            if name == "signal":
                continue
            show = bool(message) and name == target
            if pane.visible != show or (show and pane.object != message):
                pane.object = message if show else ""
                pane.visible = show

    def _fail(self, exc: Exception) -> None:
        message = str(exc) if isinstance(exc, (ValueError, TypeError)) else (
            f"unexpected {type(exc).__name__}: {exc}")
        field = getattr(exc, "field", None) or model.field_of_error(message)
        if field in model.WINDOW_MODES:  # the window is set by one control at a time
            field = self.state.window
        self._show_error(field, message)

    def refresh(self, **_: Any) -> None:
        """Recompute the design from the state and redraw every view.

        Two batches of events: first the design's own curves and taps (what the user is
        looking at), then what needs its cutoff (table, cutoff marker, comparators tuned to
        it, saved overlays, runners-up) and the shown tab. In a served page the second is
        computed on the next tick of the server's loop, after the first has been sent.
        """
        try:
            r = model.realize(self.state.settings())
            grid = model.plot_grid(r.filter)
            main = model.curves(r.filter, grid)
        except Exception as exc:  # any failure is shown; the page must never go blank
            self._fail(exc)
            return
        self.realized = r
        with pn.io.hold():
            self._show_error("", "")
            self._draw_design(r, main)
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            doc.add_next_tick_callback(lambda: self._refresh_analysis(r, grid))
        else:
            self._refresh_analysis(r, grid)

    def _refresh_analysis(self, r: model.Realized, grid: model.Grid) -> None:
        if r is not self.realized:  # a newer design is already on its way
            return
        try:
            first = model.design_row(r)
            overlays = [*model.comparators(r, first.cutoff_hz),
                        *model.saved_filters(self.state.saved)]
            over = [model.curves(f, grid) for f in overlays]
            rows = [first, *model.summary_rows(overlays)]
            columns, ranking = model.runners_up(r)
        except Exception as exc:
            self._fail(exc)
            return
        self.overlays = overlays
        with pn.io.hold():
            self._draw_analysis(r, over, rows, columns, ranking)
            self._stale = {TIME_TAB, EXPORT_TAB}
            self._draw_tab(self.tabs.active)

    def refresh_tab(self, active: int) -> None:
        """Bring the newly shown tab up to date (the time domain and exports are computed
        only while their tab is shown)."""
        with pn.io.hold():
            self._draw_tab(active)

    def _draw_tab(self, active: int) -> None:
        if active == TABLE_TAB:  # a DataTable updated while hidden shows stale rows: new
            # columns make it draw again
            self.summary_table.columns = _columns(_TABLE_FIELDS)
            self.runners_table.columns = _columns(
                [(c.field, c.title or c.field) for c in self.runners_table.columns])
        if active not in self._stale or self.realized is None:
            return
        self._stale.discard(active)
        if active == TIME_TAB:
            self._draw_signal()
        else:
            r = self.realized
            self.spec_text.value = _text(model.spec_json, r)
            self.snippet_text.value = model.python_snippet(r)
            self.header_text.value = _text(model.c_header, r)

    def _draw_design(self, r: model.Realized, main: model.Curves) -> None:
        s = self.sources
        taps = np.asarray(r.filter.taps, dtype=float)
        _update(s["magnitude"], {"f": main.f, "y": _finite(main.magnitude_db),
                                 "ideal": _finite(main.ideal_db)})
        _update(s["phase"], {"f": main.f, "y": _finite(main.phase_deg)})
        _update(s["group-delay"], {"f": main.f, "y": _finite(main.group_delay)})
        _update(s["amplitude"], {"f": main.f, "y": _finite(main.normalized_amplitude),
                                 "ideal": np.ones(main.f.size)})
        _update(s["taps"], {"k": np.arange(taps.size), "h": taps,
                            "t": (r.filter.lag_samples - np.arange(taps.size)) / r.filter.fs})
        stems = taps.size <= STEM_TAPS
        if self.taps_line.visible == stems:
            self.taps_line.visible = not stems
            for glyph in self.stems:
                glyph.visible = stems
        kappa, mu, q, xi = r.params
        xi_txt = f"{xi:.4g}" if isinstance(xi, float) else str(xi)
        self.status.object = (f"**{r.filter.name}** — {r.filter.ntaps} taps, delay "
                              f"{r.filter.delay:.6g} s, κ={kappa:g} μ={mu:g} q={q} ξ={xi_txt}")

    def _draw_analysis(self, r: model.Realized, over: list[model.Curves],
                       rows: list[model.Row], columns: list[str],
                       ranking: list[list[Any]]) -> None:
        s = self.sources
        colors = [_COLORS[(i + 1) % 10] for i in range(len(over))]
        labels = [c.label for c in over]
        for key, attr in (("magnitude", "magnitude_db"), ("phase", "phase_deg"),
                          ("group-delay", "group_delay"), ("amplitude", "normalized_amplitude")):
            _update(s[f"overlay-{key}"], {"xs": [c.f for c in over],
                                          "ys": [_finite(getattr(c, attr)) for c in over],
                                          "label": labels, "color": colors})
        _update(s["summary"], {key: [_cell(getattr(row, key)) for row in rows]
                               for key, _ in _TABLE_FIELDS})
        self.cutoff_span.location = rows[0].cutoff_hz
        if [c.field for c in self.runners_table.columns] != columns:
            self.runners_table.columns = _columns([(c, c) for c in columns])
        _update(s["runners-up"], {c: [_cell(row[i]) for row in ranking]
                                  for i, c in enumerate(columns)})
        self.cutoff_status.object = f"cutoff {rows[0].cutoff_hz:.6g} Hz (-3 dB)"

    def _signal(self) -> Signal:
        st = self.state
        if st.signal == "csv":
            if not st.csv:
                raise ValueError("load a CSV file (one column x, or two columns t, x)")
            return csv_signal(st.csv, float(st.fs))
        return _builtin(st.signal, float(st.fs), int(st.order))

    def refresh_signal(self, **_: Any) -> None:
        """Recompute the time-domain tab (signal, estimate, truth) for the current design."""
        self._stale.add(TIME_TAB)
        self.refresh_tab(self.tabs.active)

    def _draw_signal(self) -> None:
        r = self.realized
        pane = self.errors["signal"]
        if r is None:
            return
        try:
            sig = self._signal()
            est = estimate(r.filter, sig, self.state.edges)
        except Exception as exc:  # shown in the tab, never raised into the page
            pane.object = str(exc) if isinstance(exc, (ValueError, TypeError)) else (
                f"unexpected {type(exc).__name__}: {exc}")
            pane.visible = True
            return
        if pane.visible:
            pane.object, pane.visible = "", False
        _update(self.sources["signal"], {"t": sig.t, "x": sig.x})
        _update(self.sources["estimate"], {"t": est.t, "y": _finite(est.y)})
        truth = sig.truth if sig.truth is not None else np.array([])
        _update(self.sources["truth"], {"t": sig.t[:truth.size], "y": truth})
        rmse = "" if est.rmse is None else f", RMSE against the truth {est.rmse:.4g}"
        self.signal_status.object = (f"{sig.name}: {sig.t.size} samples at {sig.fs:g} Hz; "
                                     f"delay {est.delay:.6g} s{rmse}")


@functools.lru_cache(maxsize=8)
def _builtin(name: str, fs: float, order: int) -> Signal:
    # 2 s of the source's signal, or fewer seconds at high rates (at most 200000 samples)
    return builtin_signal(name, fs, order, duration=min(2.0, 200_000 / fs))


def app(state: DesignerState | None = None) -> Any:
    """The designer as a Panel layout (servable, or displayed in Jupyter).

    In a served page the state is kept in the URL query (share the address to share the
    design). In Jupyter, run ``pn.extension()`` first.

    Parameters
    ----------
    state : DesignerState, optional
        Initial state (defaults: central, first derivative, 8 Hz at 100 Hz).

    Returns
    -------
    panel.layout.Row
    """
    designer = Designer(state)
    location = pn.state.location
    if location is not None:
        location.sync(designer.state, {p: p for p in URL_PARAMETERS})
    return designer.layout


def serve(port: int = 5006, *, show: bool = True, threaded: bool = False) -> Any:
    """Serve the designer at ``http://127.0.0.1:port/jacobidiff`` with local resources.

    Every JavaScript and CSS file comes from the installed Panel and Bokeh packages (no
    CDN). With ``threaded=True`` the server runs in a thread and is returned (call
    ``.stop()``); otherwise this blocks until interrupted.

    Returns
    -------
    The Bokeh/Panel server (or its thread when ``threaded``).
    """
    return pn.serve({"jacobidiff": app}, port=port, address="127.0.0.1", show=show,
                    threaded=threaded, title="jacobidiff designer",
                    websocket_origin=[f"127.0.0.1:{port}", f"localhost:{port}"])
