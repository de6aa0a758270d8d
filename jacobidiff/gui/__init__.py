"""The interactive designer in the browser (optional extra ``jacobidiff[gui]``: Panel, Bokeh).

``jacobidiff gui`` serves it on 127.0.0.1; in Jupyter, ``pn.extension()`` then
``jacobidiff.gui.app()``. The computations live in :mod:`jacobidiff.gui.model` and
:mod:`jacobidiff.gui.signals` (no Panel needed), the state in
:mod:`jacobidiff.gui.state` (``param``), the layout in :mod:`jacobidiff.gui.layout` (Panel,
imported only when :func:`app` or :func:`serve` is called).
"""

from __future__ import annotations

from typing import Any

__all__ = ["app", "serve"]


def app(*args: Any, **kwargs: Any) -> Any:
    """The designer's Panel layout; see :func:`jacobidiff.gui.layout.app`."""
    from .layout import app as _app

    return _app(*args, **kwargs)


def serve(*args: Any, **kwargs: Any) -> Any:
    """Serve the designer on 127.0.0.1; see :func:`jacobidiff.gui.layout.serve`."""
    from .layout import serve as _serve

    return _serve(*args, **kwargs)
