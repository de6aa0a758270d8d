"""Command-line interface of jacobidiff (``python -m jacobidiff`` / ``jacobidiff``).

Commands: ``design`` (tune a Jacobi differentiator to a cutoff and report it), ``compare``
(several filters: one Bode plot and a metrics table), ``apply`` (differentiate CSV/NPY
signals) and ``demo`` (the README's first command). Errors are one line on stderr with
exit status 2.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from .comparators import ButterworthDifference
    from .filters import Filter
    from .tuning import Design, Match

DEFAULT_OUT = Path("figures") / "demo_bode.png"
RULE_CHOICES = ["trapezoidal", "midpoint", "simpson", "product", "exact"]
FILTER_KINDS = ("causal", "central", "butterworth", "fir", "savgol")
#: Points of the frequency grid used for the Parseval noise gain and the stopband level.
_GRID = 2**15 + 1


class CLIError(ValueError):
    """A user error reported as one line on stderr (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line on stderr, exit status 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {_one_line(message)}", file=sys.stderr)
        raise SystemExit(2)


def _one_line(message: object) -> str:
    return " ".join(str(message).split())


# --------------------------------------------------------------------------------------
# filter specifications: "kind:key=value,key=value"
# --------------------------------------------------------------------------------------
def _to_bool(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "yes", "1", "false", "no", "0"):
        return value.lower() in ("true", "yes", "1")
    raise CLIError(f"{name} must be true or false, got {value!r}")


def _to_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise CLIError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise CLIError(f"{name} must be a number, got {value!r}") from None


def _to_int(name: str, value: Any) -> int:
    v = _to_float(name, value)
    if not v.is_integer():
        raise CLIError(f"{name} must be an integer, got {value!r}")
    return int(v)


def _to_str(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise CLIError(f"{name} must be a string, got {value!r}")
    return value


def _to_xi(name: str, value: Any) -> float | str:
    return "optimal" if value == "optimal" else _to_float(name, value)


_JACOBI_KEYS: dict[str, Callable[[str, Any], Any]] = {
    "order": _to_int, "kappa": _to_float, "mu": _to_float, "q": _to_int, "T": _to_float,
    "N": _to_int, "xi": _to_xi, "rule": _to_str, "cutoff": _to_float, "label": _to_str}
_KEYS: dict[str, dict[str, Callable[[str, Any], Any]]] = {
    "causal": _JACOBI_KEYS,
    "central": {k: v for k, v in _JACOBI_KEYS.items() if k != "xi"},
    "butterworth": {"order": _to_int, "filter_order": _to_int, "cutoff": _to_float,
                    "zero_phase": _to_bool, "label": _to_str},
    "fir": {"order": _to_int, "numtaps": _to_int, "cutoff": _to_float, "window": _to_str,
            "central": _to_bool, "label": _to_str},
    "savgol": {"order": _to_int, "window_length": _to_int, "polyorder": _to_int,
               "pos": _to_int, "label": _to_str},
}
_REQUIRED = {"butterworth": ("cutoff",), "fir": ("numtaps", "cutoff"),
             "savgol": ("window_length", "polyorder")}


@dataclass(frozen=True)
class FilterSpec:
    """A filter described on the command line or in a spec file, realized by :meth:`build`.

    Attributes
    ----------
    kind : str
        One of ``causal``, ``central`` (Jacobi), ``butterworth``, ``fir``, ``savgol``.
    params : tuple of (str, value)
        Converted parameters, in the order given.
    text : str
        The specification as the user wrote it (for error messages).
    """

    kind: str
    params: tuple[tuple[str, Any], ...]
    text: str

    @property
    def label(self) -> str | None:
        """The ``label`` parameter, if given."""
        return dict(self.params).get("label")

    def build(self, fs: float, order: int) -> Filter:
        """The filter at ``fs`` Hz; ``order`` is the default derivative order."""
        p = dict(self.params)
        p.setdefault("order", order)
        p.pop("label", None)
        return _build(self.kind, p, fs)


def _check_rule(kind: str, rule: str) -> None:
    # the library's tuner would only report "no realizable window" for this combination
    if kind == "central" and rule == "midpoint":
        raise CLIError("rule 'midpoint' is not available for central differentiators (its "
                       "taps sit between samples); use trapezoidal, simpson, product or exact")


def _build(kind: str, p: dict[str, Any], fs: float) -> Filter:
    from .comparators import ButterworthDifference, FIRDifference, SavitzkyGolay
    from .designs import CausalJacobi, CentralJacobi
    from .tuning import design

    if kind in ("causal", "central"):
        kappa = p.get("kappa", 2.0)
        mu = p.get("mu", kappa)
        q = p.get("q", 1)
        rule = p.get("rule", "exact")
        _check_rule(kind, rule)
        xi = p.get("xi", "optimal")
        windows = [k for k in ("T", "N", "cutoff") if k in p]
        if len(windows) != 1:
            raise CLIError(f"a {kind} Jacobi filter needs exactly one of T (s), N (samples) "
                           f"or cutoff (Hz, tuned), got {', '.join(windows) or 'none'}")
        if "cutoff" in p:
            return design(p["order"], p["cutoff"], fs, kind=kind,  # type: ignore[arg-type]
                          kappa=kappa,
                          mu=mu, q=q, xi=xi, rule=rule).filter
        win = {k: p[k] for k in ("T", "N") if k in p}
        if kind == "central":
            return CentralJacobi(p["order"], kappa, mu, q, **win).fir(fs, rule)
        return CausalJacobi(p["order"], kappa, mu, q, xi=xi, **win).fir(fs, rule)
    if kind == "butterworth":
        return ButterworthDifference(p["order"], p.get("filter_order", 6), p["cutoff"],
                                     zero_phase=p.get("zero_phase", True)).realize(fs)
    if kind == "fir":
        return FIRDifference(p["order"], p["numtaps"], p["cutoff"],
                             window=p.get("window", "hamming"),
                             central=p.get("central", False)).realize(fs)
    return SavitzkyGolay(p["order"], p["window_length"], p["polyorder"],
                         pos=p.get("pos")).realize(fs)


def _make_spec(kind: Any, raw: dict[str, Any], text: str) -> FilterSpec:
    if kind not in FILTER_KINDS:
        raise CLIError(f"filter kind must be one of {', '.join(FILTER_KINDS)}; got {kind!r} "
                       f"in {text!r}")
    keys = _KEYS[kind]
    params: list[tuple[str, Any]] = []
    for key, value in raw.items():
        if key not in keys:
            raise CLIError(f"unknown parameter {key!r} for a {kind} filter in {text!r}; "
                           f"valid: {', '.join(keys)}")
        params.append((key, keys[key](key, value)))
    missing = [k for k in _REQUIRED.get(kind, ()) if k not in raw]
    if missing:
        raise CLIError(f"a {kind} filter needs {', '.join(missing)} (in {text!r})")
    return FilterSpec(kind=kind, params=tuple(params), text=text)


def parse_filter_spec(text: str) -> FilterSpec:
    """Parse ``"kind:key=value,key=value"`` (e.g. ``"savgol:window_length=21,polyorder=3"``).

    Parameters
    ----------
    text : str
        ``kind`` is one of ``causal``, ``central``, ``butterworth``, ``fir``, ``savgol``;
        the keys are the constructor parameters of the matching design (Jacobi filters
        also accept ``cutoff`` in Hz to tune the window, and ``rule``); ``label`` sets the
        legend entry.

    Returns
    -------
    FilterSpec

    Raises
    ------
    CLIError
        For an unknown kind or key, a malformed item or a value of the wrong type.

    Examples
    --------
    >>> from jacobidiff.cli import parse_filter_spec
    >>> spec = parse_filter_spec("central:kappa=2,q=2,T=0.2")
    >>> spec.kind, spec.params
    ('central', (('kappa', 2.0), ('q', 2), ('T', 0.2)))
    >>> spec.build(fs=100.0, order=1).ntaps
    21
    """
    kind, _, rest = text.partition(":")
    raw: dict[str, Any] = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise CLIError(f"filter parameter {item!r} in {text!r} is not key=value")
        if key.strip() in raw:
            raise CLIError(f"parameter {key.strip()!r} given twice in {text!r}")
        raw[key.strip()] = value.strip()
    return _make_spec(kind.strip(), raw, text)


def load_spec_file(path: str) -> tuple[dict[str, Any], list[FilterSpec]]:
    """Read a TOML (``.toml``) or JSON spec file: ``fs``, ``order`` and ``filters``.

    Each entry of ``filters`` is a table with ``kind`` and the parameters of
    :func:`parse_filter_spec`. Returns the global settings and the filter specs.
    """
    p = Path(path)
    try:
        data_bytes = p.read_bytes()
    except OSError as exc:
        raise CLIError(f"cannot read spec file {path}: {exc.strerror or exc}") from None
    try:
        if p.suffix.lower() == ".toml":
            import tomllib

            data = tomllib.loads(data_bytes.decode())
        elif p.suffix.lower() == ".json":
            data = json.loads(data_bytes.decode())
        else:
            raise CLIError(f"spec file {path} must end in .toml or .json")
    except (UnicodeDecodeError, ValueError) as exc:
        if isinstance(exc, CLIError):
            raise
        raise CLIError(f"malformed spec file {path}: {exc}") from None
    if not isinstance(data, dict):
        raise CLIError(f"spec file {path} must hold a table/object with 'filters'")
    unknown = set(data) - {"fs", "order", "filters"}
    if unknown:
        raise CLIError(f"unknown key(s) {', '.join(sorted(unknown))} in spec file {path}; "
                       "valid: fs, order, filters")
    entries = data.get("filters")
    if not isinstance(entries, list) or not entries:
        raise CLIError(f"spec file {path} needs a non-empty list 'filters' of tables")
    specs = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or "kind" not in entry:
            raise CLIError(f"filters[{i}] in {path} must be a table with a 'kind'")
        raw = {k: v for k, v in entry.items() if k != "kind"}
        specs.append(_make_spec(entry["kind"], raw, f"{path}: filters[{i}]"))
    settings: dict[str, Any] = {k: data[k] for k in ("fs", "order") if k in data}
    return settings, specs


# --------------------------------------------------------------------------------------
# metrics
# --------------------------------------------------------------------------------------
def _finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def noise_l2_parseval(filt: Filter) -> float:
    """``sqrt(sum_k h_k^2)`` of any filter from its response (Parseval), ``Ts = 1 / fs``.

    ``sum h_k^2 = (2 / fs) integral_0^{fs/2} |H(f)|^2 df`` for real impulse responses;
    evaluated with Simpson's rule on a uniform grid of ``2^15 + 1`` points.
    """
    import numpy as np
    from scipy import integrate

    f = np.linspace(0.0, filt.fs / 2, _GRID)
    power = np.abs(filt.response(f)) ** 2
    return float(math.sqrt(2.0 / filt.fs * integrate.simpson(power, x=f)))


def noise_l1_impulse(filt: Filter, *, tol: float = 1e-12, max_length: int = 2**22) -> float:
    """``sum_k |h_k|`` of any linear filter from its response to a unit impulse.

    The impulse sits in the middle of a zero signal of length ``L``; ``L`` grows (x4 from
    4096) until the response outside the central half holds less than ``tol`` of its
    energy, so neither the truncation nor the filter's end handling (padding of a
    forward-backward pass) reaches the sum. Units ``s^-n``.

    Raises
    ------
    ValueError
        If the response has not decayed within ``max_length`` samples.
    """
    import numpy as np

    length = 4096
    while True:
        x = np.zeros(length)
        x[length // 2] = 1.0
        h = np.nan_to_num(np.asarray(filt.apply(x), dtype=float), nan=0.0)
        quarter = length // 4
        energy = float(np.sum(h * h))
        tail = energy - float(np.sum(h[quarter:length - quarter] ** 2))
        if tail <= tol * energy:
            return float(np.sum(np.abs(h)))
        if length >= max_length:
            raise ValueError(f"the impulse response of {filt.name} has not decayed within "
                             f"{max_length} samples")
        length *= 4


def stopband_max_db(filt: Filter, cutoff: float) -> float:
    """Largest normalized amplitude ``|H| / (2 pi f)^n / A(0+)`` in dB on ``[2 fc, fs/2]``.

    ``nan`` when ``2 fc >= fs/2``.
    """
    import numpy as np

    from .cutoff import reference_gain

    lo, hi = 2.0 * cutoff, filt.fs / 2
    if lo >= hi:
        return math.nan
    f = np.linspace(lo, hi, _GRID)
    a = np.abs(filt.response(f)) / (2 * np.pi * f) ** filt.order / reference_gain(filt)
    peak = float(np.max(a))
    return -math.inf if peak == 0 else 20.0 * math.log10(peak)


@dataclass(frozen=True)
class FilterMetrics:
    """Figures of merit of one filter, as reported by ``compare`` (``None``: not defined).

    Attributes
    ----------
    name : str
        Label of the filter.
    order : int
        Derivative order ``n``.
    fs : float
        Sampling rate in Hz.
    cutoff_hz : float
        ``-3dB`` cutoff in Hz (:func:`jacobidiff.cutoff.cutoff`).
    delay_s : float
        Seconds between an output's time stamp and the instant it estimates.
    ntaps, lead : int or None
        Number of taps and of future samples (``None`` for IIR filters).
    exactness_degree : int or None
        Largest polynomial degree reproduced exactly (FIR only).
    noise_l1 : float
        ``sum |h_k|``, units ``s^-n``: from the taps, or from the impulse response for IIR
        filters (:func:`noise_l1_impulse`).
    noise_l2 : float
        ``sqrt(sum h_k^2)``: from the taps, or by Parseval for IIR filters
        (:func:`noise_l2_parseval`).
    noise_l2_method : {"taps", "parseval"}
        How :attr:`noise_l2` was obtained.
    stopband_max_db : float or None
        :func:`stopband_max_db` at :attr:`cutoff_hz`.
    first_lobe_db, first_lobe_hz, rolloff_db_per_decade, overshoot_db : float or None
        From :func:`jacobidiff.shape_metrics` (dB relative to ``A(0+)``).
    """

    name: str
    order: int
    fs: float
    cutoff_hz: float
    delay_s: float
    ntaps: int | None
    lead: int | None
    exactness_degree: int | None
    noise_l1: float
    noise_l2: float
    noise_l2_method: str
    stopband_max_db: float | None
    first_lobe_db: float | None
    first_lobe_hz: float | None
    rolloff_db_per_decade: float | None
    overshoot_db: float | None

    def as_dict(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict (``None`` for undefined values)."""
        return dataclasses.asdict(self)


def filter_metrics(filt: Filter, name: str | None = None) -> FilterMetrics:
    """Cutoff, delay, taps, exactness, noise gains and stopband figures of ``filt``.

    Parameters
    ----------
    filt : Filter
        Any filter of the project (FIR or IIR).
    name : str, optional
        Label (default ``filt.name``).

    Returns
    -------
    FilterMetrics
        Non-finite values (e.g. the first lobe of a monotone stopband) are ``None``.

    Examples
    --------
    >>> from jacobidiff import SavitzkyGolay
    >>> from jacobidiff.cli import filter_metrics
    >>> m = filter_metrics(SavitzkyGolay(1, 21, 3).realize(100.0))
    >>> m.ntaps, m.exactness_degree, round(m.cutoff_hz, 3), m.noise_l2_method
    (21, 4, 5.992, 'taps')
    """
    from .cutoff import shape_metrics
    from .filters import FIRFilter

    fc = filt.cutoff()
    shape = shape_metrics(filt)
    ntaps: int | None
    lead: int | None
    degree: int | None
    if isinstance(filt, FIRFilter):
        b = filt.error_bounds()
        ntaps, lead, degree = filt.ntaps, filt.lead, b.exactness_degree
        l1, l2, method = b.noise_l1, b.noise_l2, "taps"
    else:
        ntaps = lead = degree = None
        l1, l2, method = noise_l1_impulse(filt), noise_l2_parseval(filt), "parseval"
    return FilterMetrics(
        name=name or filt.name, order=filt.order, fs=filt.fs, cutoff_hz=fc,
        delay_s=filt.delay, ntaps=ntaps, lead=lead, exactness_degree=degree, noise_l1=l1,
        noise_l2=l2, noise_l2_method=method,
        stopband_max_db=_finite_or_none(stopband_max_db(filt, fc)),
        first_lobe_db=_finite_or_none(shape.first_lobe_db),
        first_lobe_hz=_finite_or_none(shape.first_lobe_hz),
        rolloff_db_per_decade=_finite_or_none(shape.rolloff_db_per_decade),
        overshoot_db=_finite_or_none(shape.overshoot_db))


def _fmt(x: Any, spec: str = ".6g") -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return format(x, spec)
    return str(x)


# --------------------------------------------------------------------------------------
# plotting
# --------------------------------------------------------------------------------------
def _matched_butterworth(order: int, butter_order: int, target: float, fs: float,
                         zero_phase: bool) -> Match:
    from .comparators import ButterworthDifference
    from .tuning import match_cutoff

    def butter(fb: float) -> ButterworthDifference:
        return ButterworthDifference(order, butter_order, fb, zero_phase=zero_phase)

    return match_cutoff(lambda fb: butter(fb).realize(fs), target, target * 0.2,
                        min(fs / 2 * 0.999, target * 5))


def _save_bode(filters: Sequence[Filter], out: str, title: str,
               labels: Sequence[str] | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .plotting import bode_plot

    fs_max = max(f.fs for f in filters)
    grid = np.geomspace(fs_max / 2e4, fs_max / 2, 2000)
    fig, _ = bode_plot(list(filters), grid, log_frequency=True, title=title,
                       labels=labels)
    path = Path(out)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
    return path


# --------------------------------------------------------------------------------------
# design
# --------------------------------------------------------------------------------------
def _design_from_args(args: argparse.Namespace, fs: float) -> Design:
    from .tuning import design

    if args.cutoff is None:
        raise CLIError("--cutoff is required (target -3 dB cutoff in Hz)")
    _check_rule(args.kind, args.rule)
    xi: float | str = args.xi if args.xi == "optimal" else _to_float("--xi", args.xi)
    mu = args.kappa if args.mu is None else args.mu
    return design(args.order, args.cutoff, fs, kind=args.kind, kappa=args.kappa, mu=mu,
                  q=args.q, xi=xi, rule=args.rule, minimize=args.minimize,  # type: ignore[arg-type]
                  kappas=args.kappas, qs=args.qs)


def design_report(d: Design) -> dict[str, Any]:
    """Machine-readable description of a :class:`~jacobidiff.Design` (``design --json``)."""
    from .designs import CausalJacobi

    dj = d.design
    m = filter_metrics(d.filter)
    return {
        "name": d.filter.name, "kind": "causal" if isinstance(dj, CausalJacobi) else "central",
        "order": dj.order, "kappa": dj.kappa, "mu": dj.mu, "q": dj.q,
        "xi": dj.xi_value if isinstance(dj, CausalJacobi) else 0.5,
        "rule": d.rule, "fs": d.fs, "target_hz": d.target, "cutoff_hz": d.cutoff,
        "relative_error": d.relative_error,
        "neighbour_cutoffs_hz": [_finite_or_none(c) for c in d.step_cutoffs],
        "asymptotic_cutoff_hz": _finite_or_none(d.asymptotic_cutoff),
        "T_s": d.T, "N": d.N, "ntaps": d.filter.ntaps, "lead": d.filter.lead,
        "delay_s": d.delay, "exactness_degree": m.exactness_degree,
        "noise_l1": m.noise_l1, "noise_l2": m.noise_l2,
        "truncation_moment": d.bounds.truncation_moment(),
        "stopband_max_db": m.stopband_max_db, "first_lobe_db": m.first_lobe_db,
        "first_lobe_hz": m.first_lobe_hz, "rolloff_db_per_decade": m.rolloff_db_per_decade,
        "overshoot_db": m.overshoot_db,
    }


def _cmd_design(args: argparse.Namespace) -> int:
    d = _design_from_args(args, args.fs)
    rep = design_report(d)
    if args.plot:
        match = _matched_butterworth(rep["order"], args.butter_order, d.cutoff, d.fs,
                                     zero_phase=rep["kind"] == "central")
        path = _save_bode([d.filter, match.filter], args.plot, title=(
            f"order {rep['order']}: both at a -3 dB cutoff of {d.cutoff:.4g} Hz, "
            f"fs = {d.fs:g} Hz"))
        rep["comparison"] = {"name": match.filter.name, "butterworth_cutoff_hz":
                             match.parameter, "cutoff_hz": match.cutoff,
                             "delay_s": match.filter.delay}
        rep["plot"] = str(path)
    if args.json:
        print(json.dumps(rep, indent=2, allow_nan=False))
        return 0
    nb = rep["neighbour_cutoffs_hz"]
    rows = [
        ("design", rep["name"]),
        ("window", f"T = {rep['T_s']:g} s, N = {rep['N']} intervals, {rep['ntaps']} taps"
                   f" ({rep['lead']} future)"),
        ("cutoff", f"{rep['cutoff_hz']:.6g} Hz (target {rep['target_hz']:g} Hz, "
                   f"{100 * rep['relative_error']:+.2f} %)"),
        ("neighbours", f"N+step: {_fmt(nb[0])} Hz, N-step: {_fmt(nb[1])} Hz"),
        ("asymptotic", f"{_fmt(rep['asymptotic_cutoff_hz'])} Hz (continuous kernel)"),
        ("delay", f"{rep['delay_s']:.6g} s (xi = {rep['xi']:.6g})"),
        ("exactness", f"polynomials of degree <= {rep['exactness_degree']}"),
        ("noise l1", f"{rep['noise_l1']:.6g} (sum|h|)"),
        ("noise l2", f"{rep['noise_l2']:.6g} (sqrt(sum h^2))"),
        ("truncation", f"{rep['truncation_moment']:.6g} (bound = M * this)"),
        ("stopband", f"max {_fmt(rep['stopband_max_db'], '.2f')} dB above 2 fc, first lobe "
                     f"{_fmt(rep['first_lobe_db'], '.2f')} dB at "
                     f"{_fmt(rep['first_lobe_hz'], '.4g')} Hz, roll-off "
                     f"{_fmt(rep['rolloff_db_per_decade'], '.1f')} dB/decade"),
    ]
    if "comparison" in rep:
        c = rep["comparison"]
        rows.append(("compare", f"{c['name']} (-3 dB at {c['cutoff_hz']:.6g} Hz)"))
        rows.append(("plot", rep["plot"]))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}} : {v}")
    return 0


# --------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------
def _cmd_compare(args: argparse.Namespace) -> int:
    specs: list[FilterSpec] = []
    settings: dict[str, Any] = {}
    if args.spec:
        settings, specs = load_spec_file(args.spec)
    specs += [parse_filter_spec(s) for s in args.filter or []]
    if not specs:
        raise CLIError("give at least one --filter or a --spec file")
    fs = args.fs if args.fs is not None else settings.get("fs")
    if fs is None:
        raise CLIError("the sampling rate is missing: give --fs or 'fs' in the spec file")
    fs = _to_float("fs", fs)
    order = args.order if args.order is not None else _to_int("order", settings.get("order", 1))
    filters = [s.build(fs, order) for s in specs]
    labels = [s.label or f.name for s, f in zip(specs, filters, strict=True)]
    rows = [filter_metrics(f, name) for f, name in zip(filters, labels, strict=True)]
    result: dict[str, Any] = {"fs": fs, "filters": [r.as_dict() for r in rows]}
    if args.plot:
        result["plot"] = str(_save_bode(filters, args.plot, title=f"fs = {fs:g} Hz",
                                           labels=labels))
    if args.json:
        print(json.dumps(result, indent=2, allow_nan=False))
        return 0
    head = ["#", "cutoff Hz", "delay s", "taps", "exact", "noise l1", "noise l2",
            "stop dB", "lobe dB", "dB/dec"]
    table = [head]
    for i, r in enumerate(rows, 1):
        table.append([str(i), _fmt(r.cutoff_hz, ".5g"), _fmt(r.delay_s, ".5g"),
                      _fmt(r.ntaps), _fmt(r.exactness_degree),
                      _fmt(r.noise_l1, ".5g") + ("*" if r.noise_l2_method == "parseval" else ""),
                      _fmt(r.noise_l2, ".5g") + ("*" if r.noise_l2_method == "parseval" else ""),
                      _fmt(r.stopband_max_db, ".1f"), _fmt(r.first_lobe_db, ".1f"),
                      _fmt(r.rolloff_db_per_decade, ".1f")])
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    for row in table:
        print("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
    for i, r in enumerate(rows, 1):
        print(f"{i}: {r.name}")
    if any(r.noise_l2_method == "parseval" for r in rows):
        print("*: IIR filter, noise l1 from its impulse response, noise l2 from its response "
              "(Parseval)")
    if args.plot:
        print(f"wrote {result['plot']}")
    return 0


# --------------------------------------------------------------------------------------
# apply
# --------------------------------------------------------------------------------------
#: The input name that reads CSV text from standard input.
STDIN = "-"


def _read_csv(path: str) -> tuple[list[str] | None, NDArray[np.float64]]:
    import numpy as np

    try:
        text = sys.stdin.read() if path == STDIN else Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise CLIError(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    if path == STDIN:
        path = "<stdin>"
    rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    rows = [r for r in rows if not r[0].lstrip().startswith("#")]
    if not rows:
        raise CLIError(f"{path} holds no data rows")
    header: list[str] | None = None
    try:
        [float(c) for c in rows[0]]
    except ValueError:
        header = [c.strip() for c in rows[0]]
        rows = rows[1:]
        if len(set(header)) != len(header):
            raise CLIError(f"{path}: duplicate column names in the header {header}") from None
    if not rows:
        raise CLIError(f"{path} holds a header but no data rows")
    width = len(header) if header is not None else len(rows[0])
    values = np.empty((len(rows), width))
    first_data_line = 2 if header is not None else 1
    for i, r in enumerate(rows):
        if len(r) != width:
            raise CLIError(f"{path}: data row {i + first_data_line} has {len(r)} fields, "
                           f"expected {width}")
        for j, c in enumerate(r):
            try:
                values[i, j] = float(c)
            except ValueError:
                raise CLIError(f"{path}: data row {i + first_data_line}, column {j + 1}: "
                               f"{c.strip()!r} is not a number") from None
    return header, values


def _read_npy(path: str) -> NDArray[np.float64]:
    import numpy as np

    try:
        arr = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise CLIError(f"cannot read {path}: no such file") from None
    except (OSError, ValueError, EOFError) as exc:
        raise CLIError(f"{path} is not a valid .npy file: {_one_line(exc)}") from None
    if not isinstance(arr, np.ndarray):
        raise CLIError(f"{path} must hold one array (.npy), not an archive")
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise CLIError(f"{path} must hold real numbers, got dtype {arr.dtype}")
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise CLIError(f"{path} must hold a 1-D signal or a 2-D (samples, columns) array, "
                       f"got shape {arr.shape}")
    return np.asarray(arr, dtype=float)


def _column_index(sel: str, header: list[str] | None, width: int) -> int:
    if header is not None and sel in header:
        return header.index(sel)
    try:
        j = int(sel)
    except ValueError:
        names = f"; columns: {', '.join(header)}" if header else ""
        raise CLIError(f"column {sel!r} not found{names}") from None
    if not 0 <= j < width:
        raise CLIError(f"column index {j} out of range [0, {width - 1}]")
    return j


def _sampling(t: NDArray[np.float64], path: str) -> float:
    import numpy as np

    if t.size < 2:
        raise CLIError(f"{path}: at least two samples are needed to read fs from the time "
                       "column (or give --fs)")
    if not np.all(np.isfinite(t)):
        raise CLIError(f"{path}: the time column holds non-finite values")
    dt = np.diff(t)
    mean = (t[-1] - t[0]) / (t.size - 1)
    if mean <= 0 or np.max(np.abs(dt - mean)) > 1e-3 * mean:
        raise CLIError(f"{path}: the time column is not uniformly increasing (steps "
                       f"{dt.min():.6g} .. {dt.max():.6g} s); resample or give --fs")
    return float(1.0 / mean)


def _write_table(out: str | None, names: list[str], data: NDArray[np.float64]) -> None:
    import numpy as np

    if out is None:
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(names)
        for row in data:
            w.writerow([repr(float(v)) for v in row])
        return
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npy"):
        raise CLIError(f"--out {out} must end in .csv or .npy")
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".npy":
        np.save(path, data)
        return
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(names)
        for row in data:
            w.writerow([repr(float(v)) for v in row])


def _cmd_apply(args: argparse.Namespace) -> int:
    import numpy as np

    path = args.input
    suffix = Path(path).suffix.lower()
    if path == STDIN:
        header, values = _read_csv(path)
        path = "<stdin>"
    elif suffix == ".csv":
        header, values = _read_csv(path)
    elif suffix == ".npy":
        header, values = None, _read_npy(path)
    else:
        raise CLIError(f"input {path} must end in .csv or .npy (or be - for CSV on stdin)")
    width = values.shape[1]
    if args.fs is not None and args.time is not None:
        raise CLIError("give either --fs or --time, not both")
    if args.fs is not None:
        fs = _to_float("--fs", args.fs)
        if not (math.isfinite(fs) and fs > 0):
            raise CLIError(f"--fs must be a positive number, got {args.fs}")
        tcol: int | None = None
        t0 = 0.0
    else:
        tcol = _column_index(args.time if args.time is not None else "0", header, width)
        fs = _sampling(values[:, tcol], path)
        t0 = float(values[0, tcol])
    if args.column:
        cols = [_column_index(c, header, width) for c in args.column]
    else:
        cols = [j for j in range(width) if j != tcol]
    if not cols:
        raise CLIError(f"{path} has no signal column besides the time column")
    if args.filter is not None:
        for name in _APPLY_DEFAULTS:
            if getattr(args, name) != _APPLY_DEFAULTS[name]:
                raise CLIError(f"--filter and --{name} cannot be combined (put it in the "
                               "filter spec)")
        filt = parse_filter_spec(args.filter).build(fs, args.order)
    else:
        filt = _design_from_args(args, fs).filter
    x = values[:, cols]
    result = filt.apply(x, axis=0, edges=args.edges)
    if args.edges == "trim":
        t, y = np.asarray(result.t) + t0, np.asarray(result.y)
    else:
        y = np.asarray(result)
        t = t0 + np.arange(x.shape[0]) / fs - filt.delay
    base = [header[j] if header is not None else f"x{j}" for j in cols]
    names = ["t", *(f"d{filt.order}_{b}" for b in base)]
    _write_table(args.out, names, np.column_stack([t, y]))
    if args.out is not None:
        print(f"{filt.name}: {y.shape[0]} estimates of {len(cols)} column(s), delay "
              f"{filt.delay:.6g} s, fs {fs:.6g} Hz -> {args.out}", file=sys.stderr)
    return 0


# --------------------------------------------------------------------------------------
# demo (the README's first command)
# --------------------------------------------------------------------------------------
def _cmd_demo(args: argparse.Namespace) -> int:
    from .tuning import design

    fs, target = args.fs, args.cutoff
    dsg = design(order=args.order, cutoff=target, fs=fs, kind=args.kind, kappa=args.kappa,
                 mu=args.kappa, q=args.q, rule=args.rule)
    match = _matched_butterworth(args.order, args.butter_order, target, fs,
                                 zero_phase=args.kind == "central")
    bw = match.filter
    out = _save_bode([dsg.filter, bw], args.out, title=(
        f"order {args.order}, both tuned to a -3 dB cutoff of {target:g} Hz at fs = {fs:g} Hz"))
    b = dsg.filter.error_bounds()
    print(f"design : {dsg.filter.name}")
    print(f"taps   : {dsg.filter.ntaps} (window N = {dsg.N}, T = {dsg.T:g} s)")
    print(f"cutoff : {dsg.cutoff:.4f} Hz (target {target:g} Hz)")
    print(f"delay  : {dsg.delay:.6f} s")
    print(f"exact  : degree {dsg.filter.exactness_degree}")
    print(f"noise  : sum|h| = {b.noise_l1:.6g}, sqrt(sum h^2) = {b.noise_l2:.6g}")
    print(f"compare: {bw.name} (Butterworth cutoff {match.parameter:.4f} Hz, -3 dB at "
          f"{match.cutoff:.4f} Hz)")
    print(f"wrote  : {out}")
    return 0


# --------------------------------------------------------------------------------------
# parser
# --------------------------------------------------------------------------------------
_APPLY_DEFAULTS: dict[str, Any] = {"cutoff": None, "kind": "causal", "kappa": 2.0, "mu": None,
                                   "q": 1, "xi": "optimal", "rule": "exact", "minimize": None,
                                   "kappas": None, "qs": None}

_MAIN_EPILOG = """examples (each command has its own --help):
  jacobidiff design --order 1 --cutoff 8 --fs 100 --kind central --json
  jacobidiff compare --fs 100 --filter "central:q=2,T=0.2" --filter "savgol:window_length=21,\
polyorder=3"
  jacobidiff apply signal.csv --order 1 --cutoff 8 --out dx.csv
  jacobidiff demo
"""
_DESIGN_EPILOG = """examples:
  jacobidiff design --order 1 --cutoff 8 --fs 100 --kind central --q 2
  jacobidiff design --order 2 --cutoff 5 --fs 1000 --kind causal --kappa 1 --json
  jacobidiff design --order 1 --cutoff 8 --fs 100 --minimize noise_l2 --plot bode.png
"""
_COMPARE_EPILOG = """examples:
  jacobidiff compare --fs 100 --order 1 \\
      --filter "central:kappa=2,mu=2,q=2,T=0.2" \\
      --filter "butterworth:filter_order=6,cutoff=8" \\
      --filter "savgol:window_length=21,polyorder=3" --plot compare.png
  jacobidiff compare --spec filters.toml --json

filter kinds and keys (kind:key=value,...):
  causal       order kappa mu q xi rule label and one of T (s), N (intervals), cutoff (Hz)
  central      order kappa mu q rule label and one of T, N, cutoff
  butterworth  order filter_order cutoff zero_phase label
  fir          order numtaps cutoff window central label
  savgol       order window_length polyorder pos label
spec file (.toml or .json): fs, order, and a list 'filters' of tables with 'kind'.
"""
_APPLY_EPILOG = """examples:
  jacobidiff apply signal.csv --order 1 --cutoff 8 --kind central --edges trim
  jacobidiff apply signal.csv --column x --filter "central:kappa=2,q=2,T=0.2" --out dx.csv
  jacobidiff apply samples.npy --fs 1000 --order 2 --cutoff 20 --out d2x.npy
  python make_signal.py | jacobidiff apply - --order 1 --cutoff 8 > dx.csv

input: CSV (optional header) or NPY (1-D, or 2-D samples x columns), or - for CSV on
standard input; the time column
(--time, default the first) gives fs unless --fs is given. Output columns: t (the instant
each estimate refers to, t_i - delay) then one derivative estimate per signal column.
"""


def _wrap(text: str) -> str:
    import textwrap

    return textwrap.fill(text, width=88)


def _add_jacobi_options(p: argparse.ArgumentParser, *, cutoff_required: bool) -> None:
    g = p.add_argument_group("Jacobi design (tuned to --cutoff)")
    g.add_argument("--order", type=int, default=1, help="derivative order n (default 1)")
    g.add_argument("--cutoff", type=float, required=cutoff_required, default=None,
                   help="target -3 dB cutoff in Hz")
    g.add_argument("--kind", default="causal", choices=["causal", "central"],
                   help="causal (on-line, delayed) or central (off-line, zero delay)")
    g.add_argument("--kappa", type=float, default=2.0, help="weight exponent at the newest "
                   "(future) end (default 2)")
    g.add_argument("--mu", type=float, default=None, help="weight exponent at the oldest end "
                   "(default: kappa)")
    g.add_argument("--q", type=int, default=1, help="truncation order (default 1)")
    g.add_argument("--xi", default="optimal", help="delay ratio of causal designs: 'optimal' "
                   "or a number in [0, 1]")
    g.add_argument("--rule", default="exact", choices=RULE_CHOICES,
                   help="discretization rule (default exact)")
    g.add_argument("--minimize", default=None, choices=["noise_l2", "noise_l1", "delay"],
                   help="also search kappa = mu and q for the smallest objective")
    g.add_argument("--kappas", type=float, nargs="+", default=None,
                   help="kappa = mu values searched with --minimize")
    g.add_argument("--qs", type=int, nargs="+", default=None,
                   help="q values searched with --minimize")


def build_parser() -> argparse.ArgumentParser:
    """The ``jacobidiff`` argument parser (subcommands design, compare, apply, demo)."""
    raw = argparse.RawDescriptionHelpFormatter
    parser = _Parser(prog="jacobidiff", description=__doc__, epilog=_MAIN_EPILOG,
                     formatter_class=raw)
    sub = parser.add_subparsers(dest="command", required=True)

    design = sub.add_parser(
        "design", help="tune a Jacobi differentiator to a cutoff and print its design table",
        description=_wrap("Choose the window of a Jacobi differentiator so that its realized "
                    "-3 dB cutoff is closest to --cutoff, and report window, taps, delay, "
                    "exactness, noise gains and stopband level."),
        epilog=_DESIGN_EPILOG, formatter_class=raw)
    design.add_argument("--fs", type=float, required=True, help="sampling rate in Hz")
    _add_jacobi_options(design, cutoff_required=True)
    design.add_argument("--butter-order", type=int, default=6,
                        help="Butterworth order per pass of the --plot comparison (6)")
    design.add_argument("--json", action="store_true", help="machine-readable output")
    design.add_argument("--plot", metavar="FILE", help="write the Bode comparison with a "
                        "Butterworth + difference tuned to the same cutoff")
    design.set_defaults(func=_cmd_design)

    compare = sub.add_parser(
        "compare", help="compare several filters: metrics table and one Bode plot",
        description=_wrap("Realize the filters given by --filter and/or --spec at --fs and "
                    "report cutoff, delay, taps, exactness, noise gains and stopband level."),
        epilog=_COMPARE_EPILOG, formatter_class=raw)
    compare.add_argument("--filter", action="append", metavar="SPEC",
                         help='filter spec "kind:key=value,..." (repeatable)')
    compare.add_argument("--spec", metavar="FILE", help="TOML or JSON file of filters")
    compare.add_argument("--fs", type=float, default=None, help="sampling rate in Hz")
    compare.add_argument("--order", type=int, default=None,
                         help="default derivative order of the filters (1)")
    compare.add_argument("--json", action="store_true", help="machine-readable output")
    compare.add_argument("--plot", metavar="FILE", help="write the Bode plot of all filters")
    compare.set_defaults(func=_cmd_compare)

    apply = sub.add_parser(
        "apply", help="differentiate the columns of a CSV/NPY file",
        description=_wrap("Estimate the derivative of each signal column; the output has the "
                    "instants the estimates refer to and the estimates."),
        epilog=_APPLY_EPILOG, formatter_class=raw)
    apply.add_argument("input", help="input .csv or .npy file, or - for CSV on stdin")
    apply.add_argument("--fs", type=float, default=None,
                       help="sampling rate in Hz (instead of a time column)")
    apply.add_argument("--time", default=None, metavar="COL",
                       help="time column, by name or index (default 0 when --fs is absent)")
    apply.add_argument("--column", action="append", metavar="COL",
                       help="signal column by name or index (repeatable; default all others)")
    apply.add_argument("--edges", default="nan", choices=["nan", "shrink", "trim"],
                       help="incomplete windows: NaN, one-sided kernels, or dropped")
    apply.add_argument("--filter", metavar="SPEC", default=None,
                       help='filter spec "kind:key=value,..." instead of --cutoff tuning')
    apply.add_argument("--out", metavar="FILE", default=None,
                       help="output .csv or .npy (default: CSV on stdout)")
    _add_jacobi_options(apply, cutoff_required=False)
    apply.set_defaults(func=_cmd_apply)

    demo = sub.add_parser(
        "demo", help="tune a differentiator to a cutoff and write its Bode comparison PNG",
        description=_wrap("Design a Jacobi differentiator for a target -3 dB cutoff, tune a "
                    "Butterworth + difference to the same cutoff, and write both Bode plots."),
        epilog="example:\n  jacobidiff demo --order 1 --cutoff 5 --out bode.png",
        formatter_class=raw)
    demo.add_argument("--order", type=int, default=2, help="derivative order (default 2)")
    demo.add_argument("--cutoff", type=float, default=8.0, help="target cutoff in Hz (8)")
    demo.add_argument("--fs", type=float, default=100.0, help="sampling rate in Hz (100)")
    demo.add_argument("--kind", default="central", choices=["causal", "central"])
    demo.add_argument("--kappa", type=float, default=2.0, help="kappa = mu (default 2)")
    demo.add_argument("--q", type=int, default=2, help="truncation order (default 2)")
    demo.add_argument("--butter-order", type=int, default=6,
                      help="Butterworth order per pass (default 6)")
    demo.add_argument("--rule", default="exact", choices=RULE_CHOICES)
    demo.add_argument("--out", default=str(DEFAULT_OUT),
                      help=f"output PNG (default {DEFAULT_OUT})")
    demo.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return the exit status; errors are one line on stderr, status 2."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, already printed)
        return exc.code if isinstance(exc.code, int) else 2
    try:
        return int(args.func(args))
    except BrokenPipeError:  # e.g. piped into `head`: stop quietly
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (ValueError, TypeError, OSError, LookupError, ArithmeticError,
            NotImplementedError) as exc:
        print(f"jacobidiff: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # never a traceback on the command line
        print(f"jacobidiff: error: unexpected {type(exc).__name__}: {_one_line(exc)}",
              file=sys.stderr)
        return 2
