"""Redraw time of the designer in headless Chromium: control change -> redrawn plots.

``python benchmarks/bench_gui.py`` serves the designer on 127.0.0.1 and drives it with the
browser test's driver (tests/gui_browser.py): kappa is changed through its Bokeh model and
the page measures (``performance.now()``) the time until the plots' data sources have
changed and been painted (two animation frames), and until the table has. The baseline
is a bare Panel page whose one number field redraws one, or five, 600-point lines (the
framework's own round trip on this machine). Medians over the runs; the machine's load
average is recorded because the numbers are wall times of a browser and a server sharing
the cores.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from _report import machine_line, write_section

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from gui_browser import Browser, free_port, served_designer, skip_reason  # noqa: E402

PLOTS = ("magnitude", "phase", "group-delay", "amplitude", "taps")
RUNS = 7
CASES = (
    ("central, tuned to 8 Hz at 100 Hz (21 taps)", ""),
    ("same + Butterworth, Savitzky-Golay, FIR overlays", "?comparators=%5B%22butterworth%22"
     "%2C%22savgol%22%2C%22fir%22%5D"),
    ("central, N = 1000 at 1 kHz (1001 taps)", "?fs=1000&window=N&N=1000"),
    ("causal, N = 10000 at 10 kHz (10001 taps)", "?kind=causal&fs=10000&window=N&N=10000"),
    ("central, N = 10000 at 10 kHz (10001 taps)", "?fs=10000&window=N&N=10000"),
    ("central, tuned to 1.5 Hz at 10 kHz (about 10001 taps)", "?fs=10000&cutoff=1.5"),
)


@contextmanager
def served_baseline(plots: int) -> Iterator[str]:
    """A bare Panel page: one number field redraws ``plots`` 600-point lines (one source
    each, the first named ``magnitude``)."""
    import numpy as np
    import panel as pn
    from bokeh.models import ColumnDataSource
    from bokeh.plotting import figure

    def make() -> object:
        f = np.geomspace(0.05, 50, 600)
        sources = [ColumnDataSource({"f": f, "y": np.zeros(600)},
                                    name="magnitude" if i == 0 else f"line-{i}")
                   for i in range(plots)]
        figs = []
        for src in sources:
            fig = figure(height=220, x_axis_type="log", sizing_mode="stretch_width")
            fig.line("f", "y", source=src)
            figs.append(fig)
        field = pn.widgets.FloatInput(value=2.0, css_classes=["jd-kappa"])

        def redraw(value: float) -> None:
            with pn.io.hold():
                for i, src in enumerate(sources):
                    src.data = {"f": f, "y": np.full(600, value + i)}

        pn.bind(redraw, field, watch=True)
        return pn.Row(field, pn.Column(*figs, sizing_mode="stretch_width"),
                      sizing_mode="stretch_width")

    port = free_port()
    server = pn.serve({"baseline": make}, port=port, address="127.0.0.1", threaded=True,
                      show=False, websocket_origin=[f"127.0.0.1:{port}"])
    time.sleep(1.0)
    try:
        yield f"http://127.0.0.1:{port}/baseline"
    finally:
        server.stop()


def kappa_changes(b: Browser, watch: tuple[str, ...]) -> list[list[float]]:
    return [b.set_timed("jd-kappa", "value", 2.0 + 0.25 * (i + 1), watch) for i in range(RUNS)]


def main() -> int:
    reason = skip_reason()
    if reason:
        print(f"skipped: {reason}")
        return 0
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        b = Browser(Path(tmp))
        try:
            for plots in (1, 5):
                with served_baseline(plots) as url:
                    b.open(url)
                    watch = ("magnitude", *(f"line-{i}" for i in range(1, plots)))
                    base = [max(t) for t in kappa_changes(b, watch)]
                rows.append((f"bare Panel page, {plots} plot(s) of 600 points",
                             statistics.median(base), None))
            with served_designer() as url:
                for name, query in CASES:
                    b.open(url + query)
                    times = kappa_changes(b, (*PLOTS, "summary"))
                    plots = statistics.median(max(t[:-1]) for t in times)
                    table = statistics.median(t[-1] for t in times)
                    rows.append((name, plots, table))
                    print(f"{name}: plots {plots:.0f} ms, table {table:.0f} ms", flush=True)
        finally:
            b.quit()
    load = os.getloadavg()
    lines = ["## Designer in the browser: control change to redrawn plots "
             "(`python benchmarks/bench_gui.py`)", "",
             f"Machine: {machine_line(('numpy', 'scipy', 'panel', 'bokeh', 'selenium'))}; "
             f"headless Chromium on the same cores; load average {load[0]:.1f} / "
             f"{load[1]:.1f} / {load[2]:.1f} (1 / 5 / 15 min) at the end of the run.", "",
             f"Median of {RUNS} changes of κ, measured in the page from the change of the "
             "field's value to the second animation frame after the new data arrived.", "",
             "| page | plots redrawn (ms) | table updated (ms) | plots / bare page |",
             "|---|---:|---:|---:|"]
    floor = rows[0][1]
    for name, plots, table in rows:
        t = "-" if table is None else f"{table:.0f}"
        lines.append(f"| {name} | {plots:.0f} | {t} | {plots / floor:.1f} |")
    write_section("bench_gui", "\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
