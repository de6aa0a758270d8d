"""What the designer computes, as pure functions of its settings (no Panel, no browser).

The browser app (:mod:`jacobidiff.gui.layout`) only displays what these functions return, so
every number it shows can be tested here against the library directly:

* :func:`realize` turns :class:`DesignSettings` into the filter (tuned to a cutoff, or
  with a given window ``T`` / ``N``, or chosen automatically);
* :func:`curves` gives the plotted frequency-domain quantities, :func:`summary_rows` the
  table, :func:`comparators` the peers tuned to the same cutoff;
* :func:`spec_json` and :func:`python_snippet` export the design, :func:`figure_bytes`
  draws the Bode plot as PNG or SVG; :func:`field_of_error` says which control a library
  error message is about.
"""

from __future__ import annotations

import functools
import io
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..designs import CausalJacobi, CentralJacobi
from ..discretization import RULES
from ..filters import EDGE_MODES, Filter, FIRFilter
from ..tuning import KINDS, Design, design, match_cutoff

WindowMode = Literal["cutoff", "T", "N"]
WINDOW_MODES: tuple[str, ...] = ("cutoff", "T", "N")
#: Comparators that can be overlaid, tuned to the design's achieved cutoff.
COMPARATORS: tuple[str, ...] = ("butterworth", "savgol", "fir")
#: Fields of :class:`DesignSettings` a library error can be attributed to (in this order).
FIELDS: tuple[str, ...] = ("kind", "order", "fs", "cutoff", "T", "N", "kappa", "mu", "q",
                           "xi", "rule", "edges", "reject")
#: Longest window (sampling intervals) the designer realizes and draws.
MAX_INTERVALS = 200_000
#: Points of the logarithmic frequency grid of the plots.
GRID_POINTS = 600


@dataclass(frozen=True)
class DesignSettings:
    """Everything the designer's controls set (the state of the app, as plain data).

    Attributes
    ----------
    kind : {"causal", "central"}
        Causal (on-line, delay ``T xi``) or central (off-line, zero phase) Jacobi design.
    order : int
        Derivative order ``n``.
    fs : float
        Sampling rate in Hz.
    window : {"cutoff", "T", "N"}
        How the window is chosen: tuned to :attr:`cutoff` (Hz), or given as :attr:`T`
        (seconds) or :attr:`N` (sampling intervals).
    cutoff, T, N : float, float, int
        The target ``-3dB`` cutoff (Hz), window length (s) and interval count.
    kappa, mu : float
        Weight exponents (``kappa`` at the newest / future end).
    q : int
        Truncation order.
    xi : str
        ``"optimal"`` or a number in ``[0, 1]`` (causal designs only).
    rule : str
        Discretization rule.
    edges : {"nan", "shrink", "trim"}
        Edge handling of the time-domain estimate.
    automatic : bool
        Let :func:`jacobidiff.design` choose ``kappa``, ``mu``, ``q`` (and ``xi``) for the
        cutoff (needs ``window="cutoff"``).
    reject : tuple of float
        Frequencies (Hz) where the automatic design's response must vanish.
    comparators : tuple of str
        Peers of :data:`COMPARATORS` overlaid, tuned to the same cutoff.
    """

    kind: str = "central"
    order: int = 1
    fs: float = 100.0
    window: str = "cutoff"
    cutoff: float = 8.0
    T: float = 0.2
    N: int = 20
    kappa: float = 2.0
    mu: float = 2.0
    q: int = 2
    xi: str = "optimal"
    rule: str = "exact"
    edges: str = "shrink"
    automatic: bool = False
    reject: tuple[float, ...] = ()
    comparators: tuple[str, ...] = field(default=())


class SettingsError(ValueError):
    """A value the designer cannot use, with the control it belongs to.

    Attributes
    ----------
    field : str
        Name of the control (one of :data:`FIELDS`, or ``""`` when no single one).
    """

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


def field_of_error(message: str) -> str:
    """The control a library error message is about (``""`` if none can be told).

    The library's messages name the parameter first (``"kappa must be in (-1, inf), got
    -2.0"``, ``"T=0.123 s is not a whole number ..."``, ``"cutoff 60 Hz is too high ..."``,
    ``"... an even number of sampling intervals ..., got N=21 (T=0.21 s)"``): the field
    named earliest in the message.

    Examples
    --------
    >>> field_of_error("kappa must be in (-1, 1000], got -2.0")
    'kappa'
    >>> field_of_error("T=0.0123 s is not a whole number of sampling periods")
    'T'
    >>> field_of_error("a central differentiator needs an even number, got N=21 (T=0.21 s)")
    'N'
    """
    hits = [(m.start(), name) for name in FIELDS
             for m in [re.search(rf"(?<![A-Za-z_]){name}(?![A-Za-z_])", message)] if m]
    return min(hits)[1] if hits else ""


def parse_xi(text: str) -> float | Literal["optimal"]:
    """``"optimal"`` or the number written in ``text`` (range checked by the design)."""
    t = text.strip()
    if t == "optimal":
        return "optimal"
    try:
        return float(t)
    except ValueError:
        raise SettingsError("xi", f"xi must be 'optimal' or a number in [0, 1], got {text!r}"
                            ) from None


def parse_frequencies(text: str) -> tuple[float, ...]:
    """Frequencies in Hz from a comma- or space-separated list (``""``: none).

    Examples
    --------
    >>> parse_frequencies("50, 100")
    (50.0, 100.0)
    """
    out = []
    for item in re.split(r"[,\s]+", text.strip()):
        if not item:
            continue
        try:
            value = float(item)
        except ValueError:
            raise SettingsError("reject", f"reject must be frequencies in Hz separated by "
                                f"commas, got {item!r}") from None
        if not math.isfinite(value) or value <= 0:
            raise SettingsError("reject", f"reject frequencies must be finite and > 0 Hz, "
                                f"got {item}")
        out.append(value)
    return tuple(out)


@dataclass(frozen=True)
class Realized:
    """The filter of a :class:`DesignSettings` and, when tuned, its :class:`Design`."""

    settings: DesignSettings
    filter: FIRFilter
    design: Design | None

    @property
    def N(self) -> int:
        """Window length in sampling intervals."""
        return self.filter.ntaps - 1

    @property
    def params(self) -> tuple[float, float, int, float | str]:
        """``(kappa, mu, q, xi)`` of the realized design (the chosen ones when automatic)."""
        d = self.filter.design
        if isinstance(d, CausalJacobi):
            return d.kappa, d.mu, d.q, d.xi
        assert isinstance(d, CentralJacobi)
        return d.kappa, d.mu, d.q, 0.5


def _check_size(s: DesignSettings) -> None:
    """Refuse windows too long to draw, before realizing them (numbers checked later)."""
    def finite(*values: Any) -> bool:
        return all(isinstance(v, (int, float)) and math.isfinite(v) and v > 0 for v in values)

    if s.window == "N" and isinstance(s.N, int) and s.N > MAX_INTERVALS:
        field_, count = "N", float(s.N)
    elif s.window == "T" and finite(s.T, s.fs) and s.T * s.fs > MAX_INTERVALS:
        field_, count = "T", s.T * s.fs
    elif s.window == "cutoff" and finite(s.cutoff, s.fs) and s.fs / s.cutoff > MAX_INTERVALS:
        field_, count = "cutoff", s.fs / s.cutoff
    else:
        return
    raise SettingsError(field_, f"the designer draws windows of up to {MAX_INTERVALS} sampling "
                        f"intervals; this one needs about {count:.3g} (design it with the "
                        "library: jacobidiff.design, CausalJacobi, CentralJacobi)")


@functools.lru_cache(maxsize=64)
def realize(s: DesignSettings) -> Realized:
    """The filter described by ``s``; library errors pass through unchanged.

    Raises
    ------
    ValueError, TypeError
        The library's own message for an invalid value (see :func:`field_of_error`), or a
        :class:`SettingsError` for a combination the designer does not offer.
    """
    if s.kind not in KINDS:
        raise SettingsError("kind", f"kind must be one of {', '.join(KINDS)}, got {s.kind!r}")
    if s.window not in WINDOW_MODES:
        raise SettingsError("", f"window must be one of {', '.join(WINDOW_MODES)}, "
                            f"got {s.window!r}")
    if s.rule not in RULES:
        raise SettingsError("rule", f"rule must be one of {', '.join(RULES)}, got {s.rule!r}")
    if s.edges not in EDGE_MODES:
        raise SettingsError("edges", f"edges must be one of {', '.join(EDGE_MODES)}, "
                            f"got {s.edges!r}")
    xi = parse_xi(s.xi)
    _check_size(s)
    if s.kind == "central" and s.rule == "midpoint":
        raise SettingsError("rule", "rule 'midpoint' is not available for central "
                            "differentiators (its taps sit between samples)")
    if s.automatic:
        if s.window != "cutoff":
            raise SettingsError("cutoff", "the automatic design is tuned to a cutoff: choose "
                                "the window by cutoff")
        d = design(s.order, s.cutoff, s.fs, kind=s.kind, kappa=None,  # type: ignore[arg-type]
                   mu=None, q=None, xi=None, rule=s.rule, reject=s.reject or None)
        return Realized(s, d.filter, d)
    if s.reject:
        raise SettingsError("reject", "rejected frequencies need the automatic design "
                            "(tick 'automatic')")
    if s.window == "cutoff":
        d = design(s.order, s.cutoff, s.fs, kind=s.kind, kappa=s.kappa,  # type: ignore[arg-type]
                   mu=s.mu, q=s.q, xi=xi, rule=s.rule)
        return Realized(s, d.filter, d)
    win: dict[str, Any] = {"T": s.T} if s.window == "T" else {"N": s.N}
    obj: CausalJacobi | CentralJacobi
    if s.kind == "central":
        obj = CentralJacobi(s.order, s.kappa, s.mu, s.q, **win)
    else:
        obj = CausalJacobi(s.order, s.kappa, s.mu, s.q, xi=xi, **win)
    return Realized(s, obj.fir(s.fs, s.rule), None)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------
# frequency-domain curves
# --------------------------------------------------------------------------------------
def frequency_grid(fs: float, points: int = GRID_POINTS) -> NDArray[np.float64]:
    """Logarithmic grid from ``fs / 2 * 1e-3`` to the Nyquist frequency (Hz)."""
    return np.geomspace(fs / 2 * 1e-3, fs / 2, points)


@dataclass(frozen=True)
class Grid:
    """Frequencies (Hz) of the plots, and the FFT length they fall on (``0``: none).

    For long FIR filters the logarithmic grid is moved to the nearest bins of an
    ``nfft``-point FFT, ``k fs / nfft``, where one ``rfft`` of the taps gives the response
    at every point; the bins are at most 0.8 % apart relative to their frequency there, so
    no two grid points share one.
    """

    f: NDArray[np.float64]
    nfft: int


#: Filters with at least this many taps are evaluated on FFT bins (:class:`Grid`).
FFT_TAPS = 1000


def plot_grid(filt: Filter) -> Grid:
    """The plotting grid of ``filt`` (see :class:`Grid`)."""
    f = frequency_grid(filt.fs)
    if not isinstance(filt, FIRFilter) or filt.ntaps < FFT_TAPS:
        return Grid(f, 0)
    nfft = max(2 ** 18, 2 ** math.ceil(math.log2(16 * filt.ntaps)))
    bins = np.unique(np.round(f * nfft / filt.fs).astype(np.int64))
    return Grid(bins * filt.fs / nfft, nfft)


def _response(filt: Filter, grid: Grid) -> NDArray[np.complex128]:
    """``H`` on ``grid``: one ``rfft`` for an FIR on FFT bins, else ``filt.response``."""
    if grid.nfft and isinstance(filt, FIRFilter) and not np.iscomplexobj(filt.taps) and \
            filt.ntaps <= grid.nfft:
        bins = np.round(grid.f * grid.nfft / filt.fs).astype(np.int64)
        if np.allclose(bins * filt.fs / grid.nfft, grid.f, rtol=1e-12, atol=0.0):
            spectrum = np.fft.rfft(filt.taps, grid.nfft)[bins]
            return np.asarray(spectrum * np.exp(2j * np.pi * grid.f * filt.lead / filt.fs))
    return filt.response(grid.f)


@dataclass(frozen=True)
class Curves:
    """The plotted frequency-domain quantities of one filter on a grid ``f`` (Hz).

    Attributes
    ----------
    f : ndarray
        Frequencies in Hz.
    magnitude_db, ideal_db : ndarray
        ``20 log10 |H|`` and ``20 log10 |(j w)^n|``.
    phase_deg : ndarray
        Unwrapped phase in degrees (see :func:`curves`).
    group_delay : ndarray
        Group delay in seconds.
    normalized_amplitude : ndarray
        ``|H| / |w|^n``; the ideal differentiator's is 1.
    label : str
        Name of the filter.
    """

    f: NDArray[np.float64]
    magnitude_db: NDArray[np.float64]
    ideal_db: NDArray[np.float64]
    phase_deg: NDArray[np.float64]
    group_delay: NDArray[np.float64]
    normalized_amplitude: NDArray[np.float64]
    label: str


def curves(filt: Filter, grid: Grid | None = None) -> Curves:
    """Magnitude, phase, group delay and normalized amplitude of ``filt`` on ``grid``.

    ``grid`` defaults to :func:`plot_grid` of ``filt``; overlays use the design's grid.

    The phase and group delay are computed from ``H(w) e^{j w d}`` (``d`` = the filter's
    delay) and the linear part ``-w d`` added back: on a logarithmic grid the raw phase of
    a long window turns by more than ``pi`` between points and cannot be unwrapped, while
    the residual around the ideal delayed differentiator varies slowly. Both are the
    library's :class:`~jacobidiff.FrequencyResponse` quantities of that residual.

    Examples
    --------
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, N=50).fir(1000.0, rule="exact")
    >>> c = curves(f)
    >>> round(float(c.group_delay[0]), 4) == round(f.delay, 4)
    True
    """
    from ..frequency import FrequencyResponse

    g = plot_grid(filt) if grid is None else grid
    resp = FrequencyResponse(f_hz=g.f, complex=_response(filt, g), fs=filt.fs, order=filt.order,
                             delay=filt.delay, label=filt.name)
    w = 2 * np.pi * g.f
    residual = FrequencyResponse(f_hz=g.f, complex=resp.complex * np.exp(1j * w * filt.delay),
                                 fs=filt.fs, order=filt.order, delay=0.0)
    with np.errstate(divide="ignore"):
        ideal_db = np.asarray(20.0 * filt.order * np.log10(w))
    return Curves(f=g.f, magnitude_db=resp.magnitude_db, ideal_db=ideal_db,
                  phase_deg=np.degrees(residual.phase - w * filt.delay),
                  group_delay=residual.group_delay + filt.delay,
                  normalized_amplitude=resp.normalized_amplitude, label=filt.name)


# --------------------------------------------------------------------------------------
# comparators
# --------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=64)
def _comparator(name: str, kind: str, order: int, fs: float, target: float,
                ntaps: int) -> Filter:
    from ..comparators import ButterworthDifference, FIRDifference, SavitzkyGolay

    central = kind == "central"
    top = min(0.499 * fs, 5.0 * target)
    if name == "butterworth":
        return match_cutoff(lambda fb: ButterworthDifference(order, 6, fb, zero_phase=central)
                            .realize(fs), target, 0.2 * target, top).filter
    if name == "fir":
        numtaps = max(ntaps, 3) | (1 if central else 0)
        return match_cutoff(lambda fc: FIRDifference(order, numtaps, fc, central=central)
                            .realize(fs), target, 0.2 * target, top).filter
    po = order + 2
    start = po + 3 + (po % 2)

    def savgol(wl: float) -> FIRFilter:
        n = int(wl)
        return SavitzkyGolay(order, n, po, pos=None if central else n - 1).realize(fs)

    return match_cutoff(savgol, target, start, max(4 * ntaps + 1, start + 2), integer_step=2,
                        increasing=False).filter


def comparators(r: Realized, target: float | None = None) -> list[Filter]:
    """The peers in ``r.settings.comparators``, each tuned to the design's achieved cutoff.

    Butterworth (6th order per pass) + difference, zero-phase and central for a central
    design, forward and backward otherwise; Savitzky–Golay of degree ``n + 2`` (centred,
    or the end-point fit for causal designs) with the window tuned; ``firwin`` low-pass of
    as many taps as the design + difference, with its cutoff tuned.

    ``target`` is the design's cutoff in Hz when already known.

    Raises
    ------
    ValueError
        When a comparator cannot reach the cutoff (its message names it).
    """
    from ..cutoff import cutoff

    out: list[Filter] = []
    if not r.settings.comparators:
        return out
    if target is None:
        target = cutoff(r.filter)
    for name in r.settings.comparators:
        if name not in COMPARATORS:
            raise SettingsError("", f"comparator must be one of {', '.join(COMPARATORS)}, "
                                f"got {name!r}")
        try:
            out.append(_comparator(name, r.settings.kind, r.filter.order, r.filter.fs, target,
                                   r.filter.ntaps))
        except ValueError as exc:
            raise SettingsError("", f"{name} comparator: {exc}") from None
    return out


# --------------------------------------------------------------------------------------
# table
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Row:
    """One line of the summary table: the filter's figures of merit.

    Attributes
    ----------
    name : str
        Filter label.
    cutoff_hz : float
        ``-3dB`` cutoff (Hz, :func:`jacobidiff.cutoff.cutoff`).
    delay_s : float
        Delay in seconds.
    ntaps : int or None
        Number of taps (``None`` for IIR comparators).
    exactness_degree : int or None
        Largest polynomial degree reproduced exactly (FIR only).
    noise_l1, noise_l2 : float
        Bounded-noise and white-noise gains ``sum |h|`` and ``sqrt(sum h^2)`` (``s^-n``).
    truncation_moment : float or None
        Coefficient of ``M = max |x^(d+1)|`` in the truncation bound (FIR only).
    """

    name: str
    cutoff_hz: float
    delay_s: float
    ntaps: int | None
    exactness_degree: int | None
    noise_l1: float
    noise_l2: float
    truncation_moment: float | None


def summary_row(filt: Filter, cutoff_hz: float | None = None) -> Row:
    """Figures of merit of ``filt`` (SPEC §5–6); ``cutoff_hz`` when already known."""
    from ..bounds import error_bounds
    from ..cutoff import cutoff

    fc = cutoff(filt) if cutoff_hz is None else cutoff_hz
    if isinstance(filt, FIRFilter):
        b = error_bounds(filt)
        trunc = b.truncation_moment() if b.exactness_degree >= filt.order else None
        return Row(filt.name, fc, filt.delay, filt.ntaps, b.exactness_degree, b.noise_l1,
                   b.noise_l2, trunc)
    from ..metrics import noise_l1_impulse, noise_l2_parseval

    return Row(filt.name, fc, filt.delay, None, None, noise_l1_impulse(filt),
               noise_l2_parseval(filt), None)


def design_row(r: Realized) -> Row:
    """:func:`summary_row` of the design (its cutoff taken from the tuner when tuned)."""
    return summary_row(r.filter, None if r.design is None else r.design.cutoff)


def summary_rows(filters: Sequence[Filter]) -> list[Row]:
    """:func:`summary_row` of each filter."""
    return [summary_row(f) for f in filters]


# --------------------------------------------------------------------------------------
# exports
# --------------------------------------------------------------------------------------
def spec_json(r: Realized) -> str:
    """The spec file (JSON) ``jacobidiff compare --spec`` reads, rebuilding this filter.

    Written by the library's JSON export (:func:`jacobidiff.export.export_filter`), with
    the window as ``N`` (the realized interval count), so it rebuilds the same taps
    whichever way the window was chosen.

    Raises
    ------
    ValueError
        When the spec format cannot express the filter (rejected frequencies).
    """
    from ..export import export_filter

    files = export_filter(r.filter, "json").files
    return str(next(iter(files.values())))


def python_snippet(r: Realized) -> str:
    """Python code that rebuilds the filter (``filt``) with the public API.

    An automatic design is rebuilt by the same call to :func:`jacobidiff.design`; others
    by their design object with the realized window ``N``.
    """
    s = r.settings
    kappa, mu, q, xi = r.params
    if s.automatic:
        reject = f", reject={list(s.reject)!r}" if s.reject else ""
        lines = ["from jacobidiff import design", "",
                 f"dsg = design(order={s.order}, cutoff={s.cutoff!r}, fs={s.fs!r}, "
                 f"kind={s.kind!r}, rule={s.rule!r}{reject})",
                 "filt = dsg.filter"]
    elif s.kind == "central":
        lines = ["from jacobidiff import CentralJacobi", "",
                 f"design = CentralJacobi(order={s.order}, kappa={kappa!r}, mu={mu!r}, "
                 f"q={q}, N={r.N})",
                 f"filt = design.fir(fs={s.fs!r}, rule={s.rule!r})"]
    else:
        lines = ["from jacobidiff import CausalJacobi", "",
                 f"design = CausalJacobi(order={s.order}, kappa={kappa!r}, mu={mu!r}, "
                 f"q={q}, N={r.N}, xi={xi!r})",
                 f"filt = design.fir(fs={s.fs!r}, rule={s.rule!r})"]
    lines.append("# y[i] estimates the derivative at t[i] - filt.delay:")
    lines.append(f"# y = filt.apply(x, edges={s.edges!r})")
    return "\n".join(lines) + "\n"


def c_header(r: Realized) -> str:
    """The C99 header ``jd_filter.h`` from :func:`jacobidiff.export.export_filter`."""
    return _c_file(r, ".h")


def c_source(r: Realized) -> str:
    """The C99 source ``jd_filter.c`` (the taps and the filter functions)."""
    return _c_file(r, ".c")


def _c_file(r: Realized, suffix: str) -> str:
    from ..export import export_filter

    files = export_filter(r.filter, "c").files
    return "".join(str(v) for k, v in files.items() if k.endswith(suffix))


def figure_bytes(filters: Sequence[Filter], fmt: str) -> bytes:
    """Bode plot (magnitude in dB on a log frequency axis, phase) of ``filters``.

    Parameters
    ----------
    filters : sequence of Filter
        The design first, then the overlays.
    fmt : {"png", "svg"}
        Image format.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plotting import bode_plot

    if fmt not in ("png", "svg"):
        raise ValueError(f"fmt must be 'png' or 'svg', got {fmt!r}")
    grid = frequency_grid(filters[0].fs)
    fig, _ = bode_plot(list(filters), grid, log_frequency=True)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt)
    plt.close(fig)
    return buf.getvalue()


def saved_filters(saved: Sequence[DesignSettings]) -> list[FIRFilter]:
    """The filters of the saved designs (each at its own settings), for the overlays."""
    return [realize(replace(item, comparators=())).filter for item in saved]


def runners_up(r: Realized) -> tuple[list[str], list[list[Any]]]:
    """Column names and rows of an automatic design's candidates, the chosen one first.

    From :meth:`jacobidiff.tuning.Design.runner_up_table`; empty unless
    ``r.settings.automatic``.
    """
    if not r.settings.automatic or r.design is None:
        return [], []
    columns, rows = r.design.runner_up_table()
    return list(columns), [list(row) for row in rows]
