"""Deployable forms of an FIR differentiator: C99, CMSIS-DSP arrays, JSON spec, NPZ, CSV.

The generated code is data (the taps) in a small fixed template read from the package's
``templates/`` directory at export time. Conventions shared by every format:

* taps in ``lfilter`` order (``h[0]`` multiplies the newest sample); the C ``step`` is the
  **causal** realization, so for a filter with ``lead`` future samples its output at sample
  ``i`` estimates the instant ``t_i - (delay + lead / fs)``;
* the stored taps are the normalized ``g[k] = h[k] Ts^n``; the derivative scale ``fs^n``
  is a separate factor: multiplied inside ``step`` for ``double``/``float``; for ``q15``
  and ``q31`` the integer output times ``OUTPUT_LSB`` (and the input full scale) is the
  derivative, see :mod:`jacobidiff.fixedpoint` for the arithmetic and its rounding;
* CMSIS-DSP ``arm_fir_*`` takes the coefficients time-reversed,
  ``pCoeffs[numTaps-1-k] = h[k]``, and a state of ``numTaps + blockSize - 1`` samples
  (``numTaps + blockSize`` is generated, enough for every variant); Q15 needs an even
  ``numTaps >= 4``: the window is padded with zero taps at its **oldest** end, which keeps
  the delay.
"""

from __future__ import annotations

import io
import json
import os
import re
import string
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from . import _validation as check
from ._extensions import register_filter_extension
from .cutoff import cutoff
from .filters import FIRFilter
from .fixedpoint import QuantizedFilter, quantize

if TYPE_CHECKING:
    from .specs import FilterSpec

Format = Literal["c", "cmsis", "json", "npz", "csv"]
FORMATS: tuple[str, ...] = ("c", "cmsis", "json", "npz", "csv")
EXPORT_DTYPES: tuple[str, ...] = ("double", "float", "q15", "q31")
_ALIASES = {"float64": "double", "float32": "float", "f64": "double", "f32": "float"}
_C_TYPES = {"double": "double", "float": "float", "q15": "int16_t", "q31": "int32_t"}
_CMSIS = {"double": ("float64_t", "f64"), "float": ("float32_t", "f32"),
          "q15": ("q15_t", "q15"), "q31": ("q31_t", "q31")}
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_MAX_CMSIS_TAPS = 65535  # numTaps is a uint16_t

__all__ = ["EXPORT_DTYPES", "FORMATS", "ExportedFilter", "export_filter", "spec_entry"]


@dataclass(frozen=True)
class ExportedFilter:
    """The files of one export: ``files`` maps a file name to its text (or bytes for NPZ).

    Attributes
    ----------
    format : str
    dtype : str
    files : mapping of str to str or bytes
    quantized : QuantizedFilter or None
        The quantization behind the stored taps (``None`` for ``double`` and ``json``).
    """

    format: str
    dtype: str
    files: Mapping[str, str | bytes]
    quantized: QuantizedFilter | None = None

    def write(self, directory: str | os.PathLike[str]) -> list[Path]:
        """Write every file into ``directory``; nothing is half-written.

        All files are first written to a temporary directory beside (or inside) the
        target, then moved into place with atomic renames; a new ``directory`` appears
        whole or not at all. Its parent must exist.

        Returns
        -------
        list of Path
            The written files.

        Raises
        ------
        OSError
            With the path and the reason when the directory cannot be written.
        """
        out = Path(directory)
        if out.exists() and not out.is_dir():
            raise NotADirectoryError(f"output path {out} exists and is not a directory")
        fresh = not out.exists()
        parent = out.absolute().parent if fresh else out
        if fresh and not parent.is_dir():
            raise FileNotFoundError(f"cannot create output directory {out}: its parent "
                                    f"{parent} does not exist")
        try:
            tmp = Path(tempfile.mkdtemp(prefix=".jacobidiff-export-", dir=parent))
        except OSError as exc:
            raise OSError(f"cannot write to output directory {out}: "
                          f"{exc.strerror or exc}") from None
        try:
            for fname, content in self.files.items():
                if isinstance(content, bytes):
                    (tmp / fname).write_bytes(content)
                else:
                    with open(tmp / fname, "w", encoding="utf-8", newline="\n") as fh:
                        fh.write(content)
            if fresh:
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(tmp, 0o777 & ~umask)
                os.rename(tmp, out)
            else:
                for fname in self.files:
                    os.replace(tmp / fname, out / fname)
                tmp.rmdir()
        except OSError as exc:
            for leftover in tmp.glob("*") if tmp.exists() else ():
                leftover.unlink()
            if tmp.exists():
                tmp.rmdir()
            raise OSError(f"cannot write to output directory {out}: "
                          f"{exc.strerror or exc}") from None
        return [out / fname for fname in self.files]


# --- helpers -------------------------------------------------------------------------------
def _template(name: str) -> string.Template:
    text = resources.files("jacobidiff").joinpath("templates", name).read_text("utf-8")
    return string.Template(text)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("jacobidiff")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def _literal(value: float, dtype: str) -> str:
    if dtype == "float":
        return f"{float(np.float32(value)):.9e}f"
    if dtype == "double":
        return f"{float(value):.17e}"
    return str(int(value))


def _array_body(values: list[str], per_line: int = 4) -> str:
    lines = []
    for i in range(0, len(values), per_line):
        lines.append("    " + ", ".join(values[i:i + per_line]) + ",")
    return "\n".join(lines)


def _cutoff_text(filt: FIRFilter) -> str:
    try:
        return f"{cutoff(filt):.6g} Hz (-3 dB: A(f) = |H| / |2 pi f|^n falls to A(0+)/sqrt(2))"
    except (ValueError, ArithmeticError) as exc:
        return f"not found ({exc})"


def _comment(filt: FIRFilter, fmt: str, dtype: str, lines: list[str]) -> str:
    causal_delay = filt.delay + filt.lead / filt.fs
    body = [
        f"{filt.name}",
        f"generated by jacobidiff {_version()} (format {fmt}, dtype {dtype}); do not edit",
        f"fs       : {filt.fs:.17g} Hz (Ts = {1.0 / filt.fs:.17g} s); derivative order "
        f"n = {filt.order}",
        f"taps     : {filt.ntaps}, h[0] multiplies the newest sample",
        f"delay    : the output of a step estimates x^(n) {causal_delay:.17g} s before the "
        "newest sample" + (f" ({filt.delay:.17g} s + {filt.lead} future samples of the "
                           "offline filter)" if filt.lead else ""),
        f"cutoff   : {_cutoff_text(filt)}",
        *lines,
    ]
    safe = [line.replace("*/", "* /") for line in body]
    return "/*\n" + "\n".join(f" * {line}".rstrip() for line in safe) + "\n */"


def _degree_line(filt: FIRFilter, q: QuantizedFilter | None) -> str:
    if q is None:
        return (f"exact    : polynomials of degree <= {filt.exactness_degree} are "
                "differentiated exactly (double taps)")
    if q.dtype != "float32" and q.exactness_degree < 0:
        worst = float(np.max(q.moment_defects[: max(q.source_degree, 0) + 1]))
        return (f"exact    : no moment condition survives the integer taps exactly (largest "
                f"relative defect {worst:.2g}; double design: degree {q.source_degree}; "
                f"method {q.method!r}, 'moment' keeps the low ones)")
    if q.dtype == "float32":
        worst = float(np.max(q.moment_defects[: max(q.source_degree, 0) + 1]))
        return (f"exact    : degree {q.source_degree} in double; the float32 taps keep the "
                f"moment conditions to a relative defect of {worst:.2g}")
    return (f"exact    : polynomials of degree <= {q.exactness_degree} are differentiated "
            f"exactly by the integer taps (exact arithmetic; double design: degree "
            f"{q.source_degree}; quantization method {q.method!r})")


def _fixed_lines(q: QuantizedFilter, rounding: str = "round_half_away") -> list[str]:
    f = q.fraction_bits
    return [
        f"scaling  : c[k] = round(h[k] Ts^n * {q.scale_multiplier} * 2^{q.shift}) (nearest, "
        "half away from zero)",
        f"input    : x_int = x / X * 2^{f} for a full scale X; valid for |x_int| <= "
        f"{q.input_max} (input_range {q.input_range:g})",
        f"output   : y_int = saturate({rounding}(sum_k c[k] x_int[i-k] / 2^"
        f"{q.output_shift})); derivative = y_int * OUTPUT_LSB * X",
        f"headroom : accumulator {q.accumulator_headroom_bits:.2f} bits (int64), output "
        f"{q.output_headroom_bits:.2f} bits",
    ]


def _resolve_dtype(dtype: str) -> str:
    if not isinstance(dtype, str):
        raise TypeError(f"dtype must be a string, got {type(dtype).__name__}")
    return check.choice("dtype", _ALIASES.get(dtype, dtype), EXPORT_DTYPES)


def _quantized(filt: FIRFilter, dtype: str, method: str, input_range: float,
               output_shift: int | None) -> QuantizedFilter | None:
    if dtype == "double":
        if method != "round":
            raise ValueError(f"method={method!r} needs dtype q15 or q31; double taps are "
                             "stored as designed")
        return None
    qdtype = "float32" if dtype == "float" else dtype
    return quantize(filt, qdtype, method=method,  # type: ignore[arg-type]
                    input_range=input_range, output_shift=output_shift)


# --- formats ------------------------------------------------------------------------------
def _c_files(filt: FIRFilter, dtype: str, name: str, q: QuantizedFilter | None
             ) -> dict[str, str]:
    ctype = _C_TYPES[dtype]
    macro = name.upper()
    header = f"{name}.h"
    fscale = float(filt.fs) ** filt.order
    lines = [_degree_line(filt, q)]
    if dtype in ("double", "float"):
        coeffs = (filt.taps / fscale) if q is None else q.coefficients
        taps = [_literal(v, dtype) for v in np.asarray(coeffs, dtype=float)]
        scale_name, scale_value = "DERIVATIVE_SCALE", _literal(fscale, dtype)
        scale_doc = ("fs^n: step multiplies the dot product of the normalized taps by it, "
                     "so its output is the derivative in units of x per s^n.")
        lines.append(f"scale    : step returns DERIVATIVE_SCALE * sum_k g[k] x[i-k], "
                     f"DERIVATIVE_SCALE = fs^n = {fscale:.17g}")
        src_name = "fir_float.c.in"
        extra: dict[str, str] = {}
    else:
        assert q is not None
        taps = [str(int(v)) for v in q.coefficients]
        scale_name, scale_value = "OUTPUT_LSB", f"{q.output_lsb:.17e}"
        scale_doc = ("derivative (units of x per s^n, per unit of input full scale) of one "
                     "output LSB: derivative = step(...) * OUTPUT_LSB * full scale.")
        lines += _fixed_lines(q)
        src_name = "fir_fixed.c.in"
        lim = "INT16" if dtype == "q15" else "INT32"
        r = q.output_shift
        extra = {"tap_scale": f"{q.scale_multiplier} * 2^{q.shift}", "shift": str(r),
                 "half": f"INT64_C({(1 << r) >> 1})", "out_max": f"{lim}_MAX",
                 "out_min": f"{lim}_MIN", "acc_bound": str(q.accumulator_bound),
                 "input_max": str(q.input_max)}
    comment = _comment(filt, "c", dtype, lines)
    causal_delay = filt.delay + filt.lead / filt.fs
    fields = {"comment": comment, "guard": f"{macro}_H", "macro": macro, "name": name,
              "ntaps": str(filt.ntaps), "delay": f"{causal_delay:.17e}",
              "scale_doc": scale_doc, "scale_name": scale_name, "scale_value": scale_value,
              "sample_t": ctype, "out_t": ctype, "header": header, "order": str(filt.order),
              "taps": _array_body(taps), **extra}
    return {header: _template("fir.h.in").substitute(fields),
            f"{name}.c": _template(src_name).substitute(fields)}


def _cmsis_files(filt: FIRFilter, dtype: str, name: str, q: QuantizedFilter | None,
                 block_size: int) -> dict[str, str]:
    ctype, suffix = _CMSIS[dtype]
    macro = name.upper()
    header = f"{name}_cmsis.h"
    fscale = float(filt.fs) ** filt.order
    lines = [_degree_line(filt, q)]
    if dtype in ("double", "float"):
        coeffs = np.asarray((filt.taps / fscale) if q is None else q.coefficients, dtype=float)
        lit = [_literal(v, dtype) for v in coeffs]
        scale_name, scale_value = "DERIVATIVE_SCALE", _literal(fscale, dtype)
        scale_doc = ("fs^n: multiply each arm_fir output by it to get the derivative in "
                     "units of x per s^n.")
        lines.append(f"scale    : derivative = arm_fir output * DERIVATIVE_SCALE "
                     f"(fs^n = {fscale:.17g})")
    else:
        assert q is not None
        lit = [str(int(v)) for v in q.coefficients]
        scale_name, scale_value = "OUTPUT_LSB", f"{q.output_lsb:.17e}"
        scale_doc = ("derivative (units of x per s^n, per unit of input full scale) of one "
                     "arm_fir output LSB.")
        lines += _fixed_lines(q, rounding="floor")
        lines.append(f"cmsis    : arm_fir_{suffix} shifts the 64-bit accumulator right by "
                     f"{q.fraction_bits} (truncation, not rounding) and saturates")
    pad = 0
    if dtype == "q15":
        pad = max(4, filt.ntaps + filt.ntaps % 2) - filt.ntaps
    reversed_lit = ["0"] * pad + lit[::-1]  # pCoeffs[numTaps-1-k] = h[k]; zeros = oldest
    ntaps = len(reversed_lit)
    if ntaps > _MAX_CMSIS_TAPS:
        raise ValueError(f"CMSIS-DSP numTaps is a uint16_t: at most {_MAX_CMSIS_TAPS} taps, "
                         f"this filter has {ntaps}")
    pad_doc = (f" ({filt.ntaps} taps padded with {pad} zero tap(s) at the oldest end: "
               "arm_fir_q15 needs an even numTaps >= 4)") if pad else ""
    lines.append(f"layout   : pCoeffs[numTaps-1-k] = h[k]; state of numTaps + blockSize "
                 f"samples; blockSize {block_size}")
    if dtype == "q15":
        init_type = "arm_status"
        init_body = (f"return arm_fir_init_{suffix}(S, {macro}_NUM_TAPS, {name}_coeffs, "
                     f"{name}_state, {macro}_BLOCK_SIZE);")
    else:
        init_type = "void"
        init_body = (f"arm_fir_init_{suffix}(S, {macro}_NUM_TAPS, {name}_coeffs, "
                     f"{name}_state, {macro}_BLOCK_SIZE);")
    causal_delay = filt.delay + filt.lead / filt.fs
    fields = {"comment": _comment(filt, "cmsis", dtype, lines), "guard": f"{macro}_CMSIS_H",
              "macro": macro, "name": name, "ntaps": str(ntaps), "block_size": str(block_size),
              "delay": f"{causal_delay:.17e}", "scale_doc": scale_doc,
              "scale_name": scale_name, "scale_value": scale_value, "ctype": ctype,
              "suffix": suffix, "pad_doc": pad_doc, "header": header,
              "taps": _array_body(reversed_lit), "init_type": init_type,
              "init_body": init_body}
    return {header: _template("cmsis.h.in").substitute(fields),
            f"{name}_cmsis.c": _template("cmsis.c.in").substitute(fields)}


def spec_entry(filt: FIRFilter) -> dict[str, Any]:
    """The spec-file entry (``kind`` and parameters) that rebuilds ``filt`` exactly.

    Only filters realized from a :class:`~jacobidiff.CausalJacobi` or
    :class:`~jacobidiff.CentralJacobi` design carry what a spec needs; the discretization
    rule is recovered by realizing the design with each rule and keeping the one whose
    taps agree to 1e-12 of the largest tap (realizations may differ in the last bit).

    Raises
    ------
    ValueError
        When ``filt`` has no Jacobi design, or no rule reproduces its taps.
    """
    from .designs import CausalJacobi, CentralJacobi
    from .discretization import RULES

    d = filt.design
    if not isinstance(d, (CausalJacobi, CentralJacobi)):
        raise ValueError(f"format 'json' records a Jacobi design; {filt.name} was not realized "
                         "from CausalJacobi/CentralJacobi (export its taps as 'npz' or 'csv')")
    entry: dict[str, Any] = {"kind": "causal" if isinstance(d, CausalJacobi) else "central",
                             "order": d.order, "kappa": d.kappa, "mu": d.mu, "q": d.q}
    entry.update({"T": d.T} if d.T is not None else {"N": d.N})
    if isinstance(d, CausalJacobi):
        entry["xi"] = d.xi
    for rule in RULES:
        try:
            again = d.fir(filt.fs, rule)  # type: ignore[arg-type]
        except ValueError:
            continue
        if (again.ntaps == filt.ntaps and again.lead == filt.lead
                and np.allclose(again.taps, filt.taps, rtol=0,
                                atol=1e-12 * float(np.max(np.abs(filt.taps))))):
            entry["rule"] = rule
            return entry
    raise ValueError(f"no discretization rule of its design reproduces the taps of "
                     f"{filt.name}; export them as 'npz' or 'csv'")


def _json_file(filt: FIRFilter, name: str, spec: FilterSpec | None) -> dict[str, str]:
    if spec is not None:
        entry = {"kind": spec.kind, **dict(spec.params)}
    else:
        entry = spec_entry(filt)
    order = entry.pop("order", filt.order)
    doc = {"fs": filt.fs, "order": order, "filters": [entry]}
    return {f"{name}.json": json.dumps(doc, indent=2) + "\n"}


def _metadata(filt: FIRFilter, dtype: str, q: QuantizedFilter | None) -> dict[str, Any]:
    fscale = float(filt.fs) ** filt.order
    meta: dict[str, Any] = {"fs": filt.fs, "order": filt.order, "delay": filt.delay,
                            "lead": filt.lead, "dtype": dtype, "derivative_scale": fscale,
                            "exactness_degree": (filt.exactness_degree if q is None
                                                 else q.exactness_degree)}
    if q is not None and q.dtype != "float32":
        meta.update({"fraction_bits": q.fraction_bits, "shift": q.shift,
                     "scale_multiplier": q.scale_multiplier, "output_shift": q.output_shift,
                     "output_lsb": q.output_lsb, "method": q.method})
    return meta


def _stored(filt: FIRFilter, q: QuantizedFilter | None) -> tuple[np.ndarray, np.ndarray]:
    """Physical taps (dequantized) and the coefficients as stored."""
    if q is None:
        return filt.taps, filt.taps / float(filt.fs) ** filt.order
    return q.filter.taps, q.coefficients


def _npz_file(filt: FIRFilter, dtype: str, name: str, q: QuantizedFilter | None
              ) -> dict[str, bytes]:
    taps, coeffs = _stored(filt, q)
    buf = io.BytesIO()
    meta = {k: np.asarray(v) for k, v in _metadata(filt, dtype, q).items()}
    np.savez(buf, taps=taps, coefficients=coeffs, **meta)  # type: ignore[arg-type]
    return {f"{name}.npz": buf.getvalue()}


def _csv_file(filt: FIRFilter, dtype: str, name: str, q: QuantizedFilter | None
              ) -> dict[str, str]:
    taps, coeffs = _stored(filt, q)
    lines = [f"# {key}: {value}" for key, value in _metadata(filt, dtype, q).items()]
    lines.append("# h: physical taps (lfilter order, h[0] on the newest sample); coefficient: "
                 "as stored (normalized h Ts^n, times the tap scale for q15/q31)")
    lines.append("k,h,coefficient")
    integer = q is not None and q.dtype != "float32"
    for k, (h, c) in enumerate(zip(taps, coeffs, strict=True)):
        cell = str(int(c)) if integer else f"{float(c):.17g}"
        lines.append(f"{k},{float(h):.17g},{cell}")
    return {f"{name}.csv": "\n".join(lines) + "\n"}


# --- the public function --------------------------------------------------------------------
def export_filter(filt: FIRFilter, format: Format, *, dtype: str = "double",
                  name: str = "jd_filter", out_dir: str | os.PathLike[str] | None = None,
                  block_size: int = 32, method: str = "round", input_range: float = 1.0,
                  spec: FilterSpec | None = None) -> ExportedFilter:
    """Export ``filt`` as C99, CMSIS-DSP arrays, a JSON spec, NPZ or CSV.

    Parameters
    ----------
    filt : FIRFilter
        A real FIR filter.
    format : {"c", "cmsis", "json", "npz", "csv"}
        ``"c"``: ``<name>.h`` / ``<name>.c`` with the taps, a ring-buffer state struct and
        ``<name>_init``, ``_reset``, ``_step``, ``_process_block``. ``"cmsis"``:
        ``<name>_cmsis.h`` / ``.c`` with the coefficient and state arrays for
        ``arm_fir_init_f64/_f32/_q15/_q31`` and an ``<name>_init``. ``"json"``: the spec file
        (``fs``, ``order``, ``filters``) that ``jacobidiff compare --spec`` and
        :func:`jacobidiff.specs.load_spec_file` read back. ``"npz"``/``"csv"``: the taps and
        their metadata.
    dtype : {"double", "float", "q15", "q31"}, default "double"
        Storage of the taps (``"float64"``/``"float32"`` are accepted as aliases);
        ignored by ``"json"``, which records the design.
    name : str, default "jd_filter"
        C identifier used for file names, functions and macros.
    out_dir : path, optional
        If given, the files are also written there (see :meth:`ExportedFilter.write`).
    block_size : int, default 32
        Samples per ``arm_fir_*`` call (``"cmsis"`` only; a multiple of 4 suits every
        variant).
    method : {"round", "moment"}, default "round"
        Quantization of Q15/Q31 taps (:func:`jacobidiff.fixedpoint.quantize`).
    input_range : float in (0, 1], default 1
        Largest input magnitude (fraction of full scale) the fixed-point code must accept
        without overflow or saturation.
    spec : FilterSpec, optional
        For ``"json"``: the specification to record (as parsed from ``--filter``); by
        default it is rebuilt from ``filt.design``.

    Returns
    -------
    ExportedFilter

    Examples
    --------
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(order=1, kappa=2, mu=2, q=1, T=0.03).fir(fs=1000.0, rule="exact")
    >>> out = export_filter(f, "c", dtype="q15", name="velocity")
    >>> sorted(out.files)
    ['velocity.c', 'velocity.h']
    >>> "int16_t velocity_step(velocity_state *s, int16_t x);" in out.files["velocity.h"]
    True
    >>> import json
    >>> json.loads(export_filter(f, "json").files["jd_filter.json"])["filters"][0]["rule"]
    'exact'
    """
    if not isinstance(filt, FIRFilter):
        raise TypeError(f"filt must be an FIRFilter, got {type(filt).__name__}")
    if np.iscomplexobj(filt.taps):
        raise ValueError("export needs real taps; this filter's taps are complex")
    fmt = check.choice("format", format, FORMATS)
    dt = _resolve_dtype(dtype)
    if not isinstance(name, str) or not _IDENTIFIER.match(name):
        raise ValueError(f"name must be a C identifier ([A-Za-z_][A-Za-z0-9_]*), got {name!r}")
    block = check.integer("block_size", block_size, low=1, high=2**16)
    method = check.choice("method", method, ("round", "moment"))
    rng = check.real("input_range", input_range, low=0.0, high=1.0, low_open=True)
    files: dict[str, Any]
    q: QuantizedFilter | None = None
    if fmt == "json":
        if dt != "double":
            raise ValueError(f"format 'json' records the design, not stored taps: dtype="
                             f"{dtype!r} does not apply (use c, cmsis, npz or csv)")
        files = _json_file(filt, name, spec)
    else:
        shift = None
        if fmt == "cmsis" and dt in ("q15", "q31"):
            shift = 15 if dt == "q15" else 31  # arm_fir_q15/_q31 shift the accumulator by f
        q = _quantized(filt, dt, method, rng, shift)
        if fmt == "c":
            files = _c_files(filt, dt, name, q)
        elif fmt == "cmsis":
            files = _cmsis_files(filt, dt, name, q, block)
        elif fmt == "npz":
            files = _npz_file(filt, dt, name, q)
        else:
            files = _csv_file(filt, dt, name, q)
    result = ExportedFilter(format=fmt, dtype=dt, files=files, quantized=q)
    if out_dir is not None:
        result.write(out_dir)
    return result


register_filter_extension("export", export_filter)
