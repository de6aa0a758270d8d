"""Drive the designer in headless Chromium (shared by tests/test_gui_browser.py and
benchmarks/bench_gui.py).

The server is started on 127.0.0.1 in a thread (:func:`served_designer`); :class:`Browser`
wraps selenium with the operations the tests need: read a Bokeh ``ColumnDataSource`` through
``Bokeh.documents[0]``, change a control (through its Bokeh model, or by typing into its
``<input>``), time the redraw in the page, list the resources the page loaded.
"""

from __future__ import annotations

import contextlib
import importlib.util
import shutil
import socket
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1400,1000")

# Deep search through shadow roots (Panel renders every component in its own shadow DOM).
_FIND = """
function jdFindAll(root, cls, out) {
  for (const el of root.querySelectorAll('*')) {
    if (el.classList && el.classList.contains(cls)) out.push(el);
    if (el.shadowRoot) jdFindAll(el.shadowRoot, cls, out);
  }
  return out;
}
function jdFindTag(root, tag) {
  for (const el of root.querySelectorAll('*')) {
    if (el.tagName.toLowerCase() === tag) return el;
    if (el.shadowRoot) { const f = jdFindTag(el.shadowRoot, tag); if (f) return f; }
  }
  return null;
}
function jdModel(cls) {
  for (const m of Bokeh.documents[0].all_models)
    if (m.css_classes && m.css_classes.includes(cls)) return m;
  return null;
}
"""

_SET_AND_TIME = _FIND + """
const [cls, prop, value, watch, done] = arguments;
const doc = Bokeh.documents[0];
const srcs = watch.map(n => doc.get_model_by_name(n) || jdModel(n));
const before = srcs.map(s => s.data !== undefined ? s.data : s.visible);
const now = () => srcs.map(s => s.data !== undefined ? s.data : s.visible);
const arrived = srcs.map(() => null);
const t0 = performance.now();
jdModel(cls)[prop] = value;
// after a change arrives, two animation frames: the second runs once the first is painted
const painted = (i) => requestAnimationFrame(() => requestAnimationFrame(() => {
  arrived[i] = performance.now() - t0;
  if (arrived.every(a => a !== null)) done(arrived);
}));
const seen = srcs.map(() => false);
function poll() {
  const cur = now();
  cur.forEach((v, i) => { if (!seen[i] && v !== before[i]) { seen[i] = true; painted(i); } });
  if (seen.every(x => x)) return;
  if (performance.now() - t0 > 30000) done(arrived.map(a => (a === null ? -1 : a)));
  else setTimeout(poll, 1);
}
poll();
"""


def skip_reason() -> str | None:
    """Why the browser tests cannot run here, or ``None``."""
    for module in ("panel", "bokeh", "selenium"):
        if importlib.util.find_spec(module) is None:
            return f"{module} is not installed (pip install 'jacobidiff[gui,test]')"
    for exe in (CHROMIUM, CHROMEDRIVER):
        if not Path(exe).exists() and shutil.which(Path(exe).name) is None:
            return f"{exe} is absent (apt-get install chromium chromium-driver)"
    return None


def free_port() -> int:
    """A TCP port free on 127.0.0.1 right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def served_designer() -> Iterator[str]:
    """Serve the designer on 127.0.0.1 in a thread; yields its URL; stops it afterwards."""
    from jacobidiff.gui import serve

    port = free_port()
    server = serve(port, show=False, threaded=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                break
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}/jacobidiff"
    finally:
        server.stop()


class Browser:
    """Headless Chromium with a fresh profile under ``workdir``."""

    def __init__(self, workdir: Path) -> None:
        from selenium import webdriver
        from selenium.webdriver.chrome.options import Options
        from selenium.webdriver.chrome.service import Service

        opts = Options()
        for flag in FLAGS:
            opts.add_argument(flag)
        opts.add_argument(f"--user-data-dir={workdir / 'profile'}")
        opts.binary_location = CHROMIUM
        opts.set_capability("goog:loggingPrefs", {"performance": "ALL", "browser": "ALL"})
        self.downloads = workdir / "downloads"
        self.downloads.mkdir(parents=True, exist_ok=True)
        self.driver = webdriver.Chrome(options=opts, service=Service(CHROMEDRIVER))
        self.driver.execute_cdp_cmd("Browser.setDownloadBehavior", {
            "behavior": "allow", "downloadPath": str(self.downloads)})

    def quit(self) -> None:
        """Close the browser."""
        self.driver.quit()

    def js(self, script: str, *args: Any) -> Any:
        """Run ``script`` in the page (with the shadow-DOM helpers defined)."""
        return self.driver.execute_script(_FIND + script, *args)

    def open(self, url: str, timeout: float = 60.0) -> None:
        """Load ``url`` and wait until the design's magnitude curve is there."""
        self.driver.get_log("performance")  # forget the requests of earlier pages
        self.driver.get(url)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.js("return !!(window.Bokeh && Bokeh.documents.length && "
                       "Bokeh.documents[0].get_model_by_name('magnitude') && "
                       "Bokeh.documents[0].get_model_by_name('magnitude').data.f.length)"):
                return
            time.sleep(0.1)
        raise TimeoutError(f"the designer did not render at {url}")

    def source(self, name: str) -> dict[str, np.ndarray]:
        """The columns of the Bokeh ``ColumnDataSource`` called ``name``, as arrays."""
        data = self.js("const d = Bokeh.documents[0].get_model_by_name(arguments[0]).data;"
                       "const out = {}; for (const k of Object.keys(d)) "
                       "out[k] = Array.from(d[k], v => (v === null ? NaN : v)); return out;",
                       name)
        out = {}
        for k, v in data.items():
            try:
                out[k] = np.asarray(v, dtype=float)
            except (TypeError, ValueError):  # text columns
                out[k] = np.asarray(v, dtype=object)
        return out

    def model(self, cls: str, prop: str) -> Any:
        """Property ``prop`` of the Bokeh model with CSS class ``cls``."""
        return self.js("return jdModel(arguments[0])[arguments[1]];", cls, prop)

    def set(self, cls: str, prop: str, value: Any, watch: tuple[str, ...]) -> float:
        """Set a control's model property and return the ms until every ``watch`` source
        (or pane's visibility) changed and was painted (``-1`` on a 30 s timeout)."""
        times = self.set_timed(cls, prop, value, watch)
        return -1.0 if min(times) < 0 else max(times)

    def set_timed(self, cls: str, prop: str, value: Any, watch: tuple[str, ...]) -> list[float]:
        """Like :meth:`set`, with the time (ms) of each ``watch`` item, in order."""
        self.driver.set_script_timeout(60)
        return [float(t) for t in self.driver.execute_async_script(
            _SET_AND_TIME, cls, prop, value, list(watch))]

    def type_into(self, cls: str, text: str) -> None:
        """Type ``text`` (replacing the content) into the ``<input>`` of control ``cls``."""
        from selenium.webdriver.common.keys import Keys

        el = self.js("const hosts = jdFindAll(document, arguments[0], []);"
                     "for (const h of hosts) { const i = jdFindTag(h.shadowRoot || h, 'input');"
                     " if (i) return i; } return null;", cls)
        if el is None:
            raise LookupError(f"no input for control {cls}")
        el.send_keys(Keys.CONTROL, "a")
        el.send_keys(Keys.BACKSPACE)
        el.send_keys(text, Keys.ENTER)

    def click(self, cls: str, tag: str = "button") -> None:
        """Click the ``<tag>`` element inside the component with CSS class ``cls``."""
        el = self.js("const hosts = jdFindAll(document, arguments[0], []);"
                     "for (const h of hosts) { const b = jdFindTag(h.shadowRoot || h, "
                     "arguments[1]); if (b) return b; } return null;", cls, tag)
        if el is None:
            raise LookupError(f"no {tag} in component {cls}")
        el.click()

    def show_tab(self, index: int) -> None:
        """Show tab ``index`` of the designer and let it paint."""
        self.js("jdModel('jd-tabs').active = arguments[0];", index)
        time.sleep(0.5)

    def wait(self, script: str, *args: Any, timeout: float = 30.0) -> Any:
        """Poll ``script`` until it returns a truthy value."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.js(script, *args)
            if value:
                return value
            time.sleep(0.05)
        raise TimeoutError(f"condition not met: {script}")

    def download(self, cls: str, filename: str, timeout: float = 30.0) -> bytes:
        """Click the download button ``cls`` and return the saved file's bytes."""
        target = self.downloads / filename
        if target.exists():
            target.unlink()
        self.click(cls)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if target.exists() and not list(self.downloads.glob("*.crdownload")):
                data = target.read_bytes()
                if data:
                    return data
            time.sleep(0.1)
        raise TimeoutError(f"{filename} was not downloaded")

    def resource_urls(self) -> list[str]:
        """Every resource URL the page loaded (Performance API) or requested (CDP log)."""
        urls = list(self.js("return performance.getEntriesByType('resource')"
                            ".map(e => e.name);"))
        import json

        for entry in self.driver.get_log("performance"):
            msg = json.loads(entry["message"])["message"]
            if msg.get("method") == "Network.requestWillBeSent":
                urls.append(msg["params"]["request"]["url"])
        return urls

    def screenshot(self, path: Path) -> None:
        """Save a PNG of the page."""
        path.parent.mkdir(parents=True, exist_ok=True)
        self.driver.save_screenshot(str(path))
