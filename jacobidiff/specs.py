"""Filters described as text or JSON/TOML: ``"kind:key=value,..."`` and spec files.

The same specification is read by ``jacobidiff compare --filter/--spec``, written by the
exports and the GUI, and realized by :meth:`FilterSpec.build`. Errors are
:class:`SpecError` (a ``ValueError``) with a one-line message naming the key and the value.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .comparators import ButterworthDifference, FIRDifference, SavitzkyGolay
from .designs import CausalJacobi, CentralJacobi
from .filters import Filter
from .tuning import design

FILTER_KINDS = ("causal", "central", "butterworth", "fir", "savgol")


class SpecError(ValueError):
    """A malformed filter specification (one-line message)."""


def to_bool(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "yes", "1", "false", "no", "0"):
        return value.lower() in ("true", "yes", "1")
    raise SpecError(f"{name} must be true or false, got {value!r}")


def to_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise SpecError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise SpecError(f"{name} must be a number, got {value!r}") from None


def to_int(name: str, value: Any) -> int:
    v = to_float(name, value)
    if not v.is_integer():
        raise SpecError(f"{name} must be an integer, got {value!r}")
    return int(v)


def to_str(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise SpecError(f"{name} must be a string, got {value!r}")
    return value


def to_xi(name: str, value: Any) -> float | str:
    return "optimal" if value == "optimal" else to_float(name, value)


_JACOBI_KEYS: dict[str, Callable[[str, Any], Any]] = {
    "order": to_int, "kappa": to_float, "mu": to_float, "q": to_int, "T": to_float,
    "N": to_int, "xi": to_xi, "rule": to_str, "cutoff": to_float, "label": to_str}
_KEYS: dict[str, dict[str, Callable[[str, Any], Any]]] = {
    "causal": _JACOBI_KEYS,
    "central": {k: v for k, v in _JACOBI_KEYS.items() if k != "xi"},
    "butterworth": {"order": to_int, "filter_order": to_int, "cutoff": to_float,
                    "zero_phase": to_bool, "label": to_str},
    "fir": {"order": to_int, "numtaps": to_int, "cutoff": to_float, "window": to_str,
            "central": to_bool, "label": to_str},
    "savgol": {"order": to_int, "window_length": to_int, "polyorder": to_int,
               "pos": to_int, "label": to_str},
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


def check_rule(kind: str, rule: str) -> None:
    """Reject rule/kind pairs the tuner cannot realize, with the reason."""
    # the library's tuner would only report "no realizable window" for this combination
    if kind == "central" and rule == "midpoint":
        raise SpecError("rule 'midpoint' is not available for central differentiators (its "
                       "taps sit between samples); use trapezoidal, simpson, product or exact")


def _build(kind: str, p: dict[str, Any], fs: float) -> Filter:
    if kind in ("causal", "central"):
        kappa = p.get("kappa", 2.0)
        mu = p.get("mu", kappa)
        q = p.get("q", 1)
        rule = p.get("rule", "exact")
        check_rule(kind, rule)
        xi = p.get("xi", "optimal")
        windows = [k for k in ("T", "N", "cutoff") if k in p]
        if len(windows) != 1:
            raise SpecError(f"a {kind} Jacobi filter needs exactly one of T (s), N (samples) "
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
        raise SpecError(f"filter kind must be one of {', '.join(FILTER_KINDS)}; got {kind!r} "
                       f"in {text!r}")
    keys = _KEYS[kind]
    params: list[tuple[str, Any]] = []
    for key, value in raw.items():
        if key not in keys:
            raise SpecError(f"unknown parameter {key!r} for a {kind} filter in {text!r}; "
                           f"valid: {', '.join(keys)}")
        params.append((key, keys[key](key, value)))
    missing = [k for k in _REQUIRED.get(kind, ()) if k not in raw]
    if missing:
        raise SpecError(f"a {kind} filter needs {', '.join(missing)} (in {text!r})")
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
    SpecError
        For an unknown kind or key, a malformed item or a value of the wrong type.

    Examples
    --------
    >>> from jacobidiff.specs import parse_filter_spec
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
            raise SpecError(f"filter parameter {item!r} in {text!r} is not key=value")
        if key.strip() in raw:
            raise SpecError(f"parameter {key.strip()!r} given twice in {text!r}")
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
        raise SpecError(f"cannot read spec file {path}: {exc.strerror or exc}") from None
    try:
        if p.suffix.lower() == ".toml":
            import tomllib

            data = tomllib.loads(data_bytes.decode())
        elif p.suffix.lower() == ".json":
            data = json.loads(data_bytes.decode())
        else:
            raise SpecError(f"spec file {path} must end in .toml or .json")
    except (UnicodeDecodeError, ValueError) as exc:
        if isinstance(exc, SpecError):
            raise
        raise SpecError(f"malformed spec file {path}: {exc}") from None
    if not isinstance(data, dict):
        raise SpecError(f"spec file {path} must hold a table/object with 'filters'")
    unknown = set(data) - {"fs", "order", "filters"}
    if unknown:
        raise SpecError(f"unknown key(s) {', '.join(sorted(unknown))} in spec file {path}; "
                       "valid: fs, order, filters")
    entries = data.get("filters")
    if not isinstance(entries, list) or not entries:
        raise SpecError(f"spec file {path} needs a non-empty list 'filters' of tables")
    specs = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or "kind" not in entry:
            raise SpecError(f"filters[{i}] in {path} must be a table with a 'kind'")
        raw = {k: v for k, v in entry.items() if k != "kind"}
        specs.append(_make_spec(entry["kind"], raw, f"{path}: filters[{i}]"))
    settings: dict[str, Any] = {k: data[k] for k in ("fs", "order") if k in data}
    return settings, specs

