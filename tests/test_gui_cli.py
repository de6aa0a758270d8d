"""``jacobidiff gui``: serves the designer on 127.0.0.1 (subprocess), one-line errors."""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from jacobidiff.cli import main

pytest.importorskip("panel", reason="jacobidiff gui needs Panel (pip install 'jacobidiff[gui]')")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_gui_serves_the_designer_with_local_resources_only() -> None:
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "jacobidiff", "gui", "--no-browser",
                             "--port", str(port)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        page = None
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/jacobidiff",
                                            timeout=10) as resp:
                    page = resp.read().decode()
                break
            except OSError:
                time.sleep(0.2)
        assert page is not None, proc.stderr.read() if proc.poll() is not None else "timeout"
        sources = re.findall(r'(?:src|href)="([^"]+)"', page)
        assert any("bokeh" in s for s in sources)
        assert [s for s in sources if s.startswith(("http:", "https:", "//"))
                and not s.startswith(f"http://127.0.0.1:{port}/")] == []
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=30)
    assert f"http://127.0.0.1:{port}/jacobidiff" in out


def test_gui_bad_port_and_busy_port_exit_2_with_one_line(capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    assert main(["gui", "--port", "0", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--port must be in [1, 65535], got 0" in err
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["gui", "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"cannot serve on 127.0.0.1:{port}" in err


def test_gui_help_has_examples(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["gui", "--help"]) == 0
    out = capsys.readouterr().out
    assert "jacobidiff gui --port 8080 --no-browser" in out and "offline" in out
