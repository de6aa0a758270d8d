"""The designer's state: one ``param.Parameterized`` object that every view is a function of.

:class:`DesignerState` holds what the controls set. Its :meth:`~DesignerState.settings`
is the plain :class:`~jacobidiff.gui.model.DesignSettings` the pure model functions take;
:data:`URL_PARAMETERS` are the parameters mirrored in the page's URL query (so a design
can be shared), and :meth:`~DesignerState.save_design` keeps the current design as an
overlay. Values are not range-checked here: the library checks them and the app shows its
message next to the control.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import param

from ..discretization import RULES
from ..filters import EDGE_MODES
from ..tuning import KINDS
from .model import COMPARATORS, WINDOW_MODES, DesignSettings, SettingsError, parse_frequencies
from .signals import BUILTIN

#: Parameters of :class:`DesignerState` kept in the URL query.
URL_PARAMETERS: tuple[str, ...] = ("kind", "order", "fs", "window", "cutoff", "T", "N",
                                   "kappa", "mu", "q", "xi", "rule", "edges", "automatic",
                                   "reject", "comparators", "signal")
_DEFAULT = DesignSettings()
_NUMBERS = ("order", "fs", "cutoff", "T", "N", "kappa", "mu", "q")


_action: Any = param.Action  # its stubs expect a callable without the object argument


def _save(state: DesignerState) -> None:
    state.save_design()


def _clear(state: DesignerState) -> None:
    state.clear_saved()


class DesignerState(param.Parameterized):
    """What the designer's controls set (see :class:`~jacobidiff.gui.model.DesignSettings`).

    Examples
    --------
    >>> s = DesignerState(kind="causal", window="N", N=50)
    >>> s.settings().N, s.settings().kind
    (50, 'causal')
    """

    kind: Any = param.Selector(objects=list(KINDS), default=_DEFAULT.kind,
                               doc="causal (on-line) or central (off-line) Jacobi design")
    order: Any = param.Integer(default=_DEFAULT.order, allow_None=True,
                               doc="derivative order n")
    fs: Any = param.Number(default=_DEFAULT.fs, allow_None=True,
                           doc="sampling rate (Hz)")
    window: Any = param.Selector(objects=list(WINDOW_MODES), default=_DEFAULT.window,
                                 doc="choose the window by cutoff (Hz), T (s) or N (intervals)")
    cutoff: Any = param.Number(default=_DEFAULT.cutoff, allow_None=True,
                               doc="target -3dB cutoff (Hz)")
    T: Any = param.Number(default=_DEFAULT.T, allow_None=True,
                          doc="window length (s)")
    N: Any = param.Integer(default=_DEFAULT.N, allow_None=True,
                           doc="window length (sampling intervals)")
    kappa: Any = param.Number(default=_DEFAULT.kappa, allow_None=True,
                              doc="weight exponent at the newest end")
    mu: Any = param.Number(default=_DEFAULT.mu, allow_None=True,
                           doc="weight exponent at the oldest end")
    q: Any = param.Integer(default=_DEFAULT.q, allow_None=True,
                           doc="truncation order")
    xi = param.String(default=_DEFAULT.xi, doc="'optimal' or delay ratio in [0, 1]")
    rule: Any = param.Selector(objects=list(RULES), default=_DEFAULT.rule,
                               doc="discretization rule")
    edges: Any = param.Selector(objects=list(EDGE_MODES), default=_DEFAULT.edges,
                                doc="edge handling of the time-domain estimate")
    automatic = param.Boolean(default=_DEFAULT.automatic,
                              doc="let jacobidiff.design choose kappa, mu, q, xi")
    reject = param.String(default="", doc="frequencies (Hz) to reject, comma separated")
    comparators = param.ListSelector(default=[], objects=list(COMPARATORS),
                                     doc="comparators tuned to the same cutoff")
    signal: Any = param.Selector(objects=[*BUILTIN, "csv"], default="3.2.2",
                                 doc="time-domain signal: a built-in one or the loaded CSV")
    csv = param.Bytes(default=None, allow_None=True,
                      doc="content of the loaded CSV file (time-domain tab)")
    saved = param.List(default=[], item_type=DesignSettings,
                       doc="designs kept as overlays")

    save: Any = _action(_save, doc="keep the design as an overlay")
    clear: Any = _action(_clear, doc="drop the saved overlays")

    def settings(self) -> DesignSettings:
        """The current values as :class:`DesignSettings` (``reject`` parsed).

        Raises
        ------
        SettingsError
            When a numeric field is empty, or ``reject`` is not a list of positive
            frequencies.
        """
        for name in _NUMBERS:
            if getattr(self, name) is None:
                raise SettingsError(name, f"{name} needs a value")
        return DesignSettings(
            kind=self.kind, order=self.order, fs=self.fs, window=self.window,
            cutoff=self.cutoff, T=self.T, N=self.N, kappa=self.kappa, mu=self.mu, q=self.q,
            xi=self.xi, rule=self.rule, edges=self.edges, automatic=self.automatic,
            reject=parse_frequencies(self.reject), comparators=tuple(self.comparators))

    def save_design(self) -> None:
        """Keep the current design (without its comparators) as an overlay."""
        current = replace(self.settings(), comparators=())
        if current not in self.saved:
            self.saved = [*self.saved, current]

    def clear_saved(self) -> None:
        """Drop every saved overlay."""
        self.saved = []
