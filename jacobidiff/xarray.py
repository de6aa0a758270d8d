"""Labeled arrays: the ``jd`` accessor on xarray objects (``import jacobidiff.xarray``).

Importing this module registers ``.jd`` on :class:`xarray.DataArray` and
:class:`xarray.Dataset`::

    import jacobidiff.xarray  # noqa: F401  (registers .jd)
    dx = da.jd.differentiate(dim="time", order=1, cutoff=8.0)
    y = da.jd.apply(filt, dim="time")

Conventions (SPEC §13):

* the sampling rate comes from the coordinate of ``dim``, which must be uniform: float or
  integer seconds, ``timedelta64`` or ``datetime64`` (steps may differ by at most
  :data:`UNIFORM_RTOL` of the mean step; a non-uniform coordinate raises an error naming
  the worst step);
* ``y[i]`` estimates the derivative at ``t_i - delay`` (SPEC §0). By default the output's
  coordinate is the instants estimated: the input coordinate minus the delay (for
  ``datetime64``, the delay rounded to the nanosecond). Non-index coordinates along
  ``dim`` label input samples, so they are dropped when the delay is not zero. With
  ``align=True`` the output keeps the input coordinate instead: ``y[i]`` estimates the
  derivative at ``t_i`` and the last ``delay * fs`` samples (whose estimate would need
  samples after the record) are NaN; this needs a whole number of samples of delay;
* attrs record the design under ``jd_*`` keys (order, kind, κ, μ, q, N, cutoff, delay,
  exactness degree, fs, ...), and a ``units`` attribute ``u`` becomes ``u s-n``.

The accessor only forwards to the functions of this module (:func:`apply`,
:func:`differentiate`, :func:`sampling_rate`), which call the library: dask-backed (and so
zarr-backed) variables stay lazy (:mod:`jacobidiff.chunked`).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any, Literal, TypeVar

import numpy as np
import xarray as xr

from .filters import EDGE_MODES, Filter, FIRFilter

__all__ = ["UNIFORM_RTOL", "JacobiDiffAccessor", "apply", "differentiate", "sampling_rate"]

#: Largest relative deviation of a coordinate step from the mean step of a uniform grid.
UNIFORM_RTOL = 1e-6

#: Largest distance (samples) of ``delay * fs`` from a whole number for ``align=True``.
_WHOLE_TOL = 1e-9

Obj = TypeVar("Obj", xr.DataArray, xr.Dataset)


def _seconds(coord: xr.DataArray) -> np.ndarray:
    """Coordinate values as float seconds from the first one."""
    v = np.asarray(coord.values)
    if np.issubdtype(v.dtype, np.datetime64) or np.issubdtype(v.dtype, np.timedelta64):
        return np.asarray((v - v[0]) / np.timedelta64(1, "ns"), dtype=float) * 1e-9
    if v.dtype == bool or not np.issubdtype(v.dtype, np.number) or np.iscomplexobj(v):
        raise TypeError(f"coordinate {coord.name!r} must hold seconds (real numbers), "
                        f"timedelta64 or datetime64 values, got dtype {v.dtype}")
    return np.asarray(v - v[0], dtype=float)


def _time_coordinate(obj: xr.DataArray | xr.Dataset, dim: Hashable) -> xr.DataArray:
    if dim not in obj.dims:
        raise ValueError(f"dim {dim!r} is not a dimension of this {type(obj).__name__}; "
                         f"its dimensions are {tuple(obj.dims)}")
    if dim not in obj.coords:
        raise ValueError(f"dimension {dim!r} has no coordinate: the sampling rate comes from "
                         f"a uniform time coordinate (assign one, e.g. "
                         f"obj.assign_coords({dim}=np.arange(n) / fs))")
    return obj.coords[dim]


def sampling_rate(obj: xr.DataArray | xr.Dataset, dim: Hashable = "time") -> float:
    """Sampling rate (Hz) from the uniform coordinate of ``dim``.

    Parameters
    ----------
    obj : DataArray or Dataset
        With a coordinate on ``dim``: seconds (float or int), ``timedelta64`` or
        ``datetime64``, strictly increasing, at least 2 values.
    dim : hashable, default "time"
        Time dimension.

    Returns
    -------
    float
        ``(n - 1) / (t[-1] - t[0])`` in Hz.

    Raises
    ------
    ValueError
        If ``dim`` is not a dimension, has no coordinate, fewer than 2 values, or the
        coordinate is not uniform (the message names the worst step).
    TypeError
        For a coordinate that is not numbers or times.

    Examples
    --------
    >>> import numpy as np
    >>> import xarray as xr
    >>> import jacobidiff.xarray as jx
    >>> t = np.datetime64("2024-01-01T00:00:00") + np.arange(5) * np.timedelta64(10, "ms")
    >>> jx.sampling_rate(xr.DataArray(np.zeros(5), coords={"time": t}), "time")
    100.0
    """
    coord = _time_coordinate(obj, dim)
    if coord.size < 2:  # before _seconds, which subtracts the first value
        raise ValueError(f"coordinate {dim!r} needs at least 2 values to give a sampling "
                         f"rate, got {coord.size}")
    s = _seconds(coord)
    mean_step = (s[-1] - s[0]) / (s.size - 1)
    steps = np.diff(s)
    worst = int(np.argmax(np.abs(steps - mean_step)))
    if not mean_step > 0 or abs(steps[worst] - mean_step) > UNIFORM_RTOL * abs(mean_step):
        v = np.asarray(coord.values)
        raise ValueError(f"coordinate {dim!r} is not uniform: step {worst} (from {v[worst]} "
                         f"to {v[worst + 1]}) is {steps[worst]:.9g} s, the mean step is "
                         f"{mean_step:.9g} s (steps must agree within {UNIFORM_RTOL:g}, "
                         "increasing)")
    return float(1.0 / mean_step)


def _shifted(values: np.ndarray, delay: float) -> np.ndarray:
    """Coordinate values minus ``delay`` seconds."""
    if np.issubdtype(values.dtype, np.datetime64) or np.issubdtype(values.dtype, np.timedelta64):
        return values - np.timedelta64(round(delay * 1e9), "ns")
    return np.asarray(values, dtype=float) - delay


def _design_attrs(filt: Filter, edges: str, align: bool) -> dict[str, Any]:
    from .cutoff import cutoff

    attrs: dict[str, Any] = {"jd_filter": filt.name, "jd_order": filt.order,
                             "jd_fs_hz": filt.fs, "jd_delay_s": filt.delay}
    if isinstance(filt, FIRFilter):
        attrs["jd_ntaps"] = filt.ntaps
        attrs["jd_lead"] = filt.lead
        if filt.exactness_degree is not None:
            attrs["jd_exactness_degree"] = filt.exactness_degree
        d = filt.design
        if d is not None and all(hasattr(d, a) for a in ("kappa", "mu", "q")):
            attrs["jd_kind"] = "causal" if hasattr(d, "xi") else "central"
            attrs["jd_kappa"] = float(d.kappa)
            attrs["jd_mu"] = float(d.mu)
            attrs["jd_q"] = int(d.q)
            attrs["jd_N"] = filt.ntaps - 1
            if hasattr(d, "xi_value"):
                attrs["jd_xi"] = float(d.xi_value)
    attrs["jd_cutoff_hz"] = float(cutoff(filt))
    attrs["jd_edges"] = edges
    attrs["jd_time"] = ("aligned: y[i] estimates the derivative at the coordinate t[i]"
                        if align else "the coordinate is the instant estimated, t - delay")
    return attrs


def _whole_shift(filt: Filter) -> int:
    lag = filt.delay * filt.fs
    m = round(lag)
    if abs(lag - m) > _WHOLE_TOL:
        raise ValueError(f"align=True needs a delay of a whole number of samples; "
                         f"{filt.name} has delay {filt.delay:.9g} s = {lag:.6g} samples "
                         "(use align=False: the coordinate then carries the delay)")
    return int(m)


def _label(obj: xr.DataArray, y: Any, filt: Filter, dim: Hashable, edges: str, align: bool,
           samples: Any = None, extra: dict[str, Any] | None = None) -> xr.DataArray:
    """``y`` (the filter output of ``obj`` along ``dim``) as a labeled DataArray."""
    coord = np.asarray(obj.coords[dim].values)
    base = obj
    if samples is not None:
        base = obj.isel({dim: slice(int(samples[0]), int(samples[-1]) + 1)} if samples.size
                        else {dim: slice(0, 0)})
    out = base.copy(data=y)
    if align:
        m = _whole_shift(filt)
        if samples is None:
            out = out.shift({dim: -m})
        else:
            if samples.size and not 0 <= samples[0] - m <= samples[-1] - m < coord.size:
                raise ValueError(f"align=True: the estimated instants of {filt.name} fall "
                                 "outside the record; use align=False")
            out = out.assign_coords({dim: coord[samples - m]})
    elif filt.delay != 0.0:
        aux = [name for name, c in out.coords.items() if dim in c.dims and name != dim]
        out = out.drop_vars(aux).assign_coords({dim: _shifted(out.coords[dim].values,
                                                              filt.delay)})
    attrs = dict(obj.attrs)
    if "units" in attrs and filt.order > 0:
        attrs["units"] = f"{attrs['units']} s-{filt.order}"
    attrs.update(_design_attrs(filt, edges, align))
    attrs.update(extra or {})
    out.attrs = attrs
    return out


def _check_fs(filt: Filter, fs: float, dim: Hashable) -> None:
    if abs(filt.fs - fs) > UNIFORM_RTOL * fs:
        raise ValueError(f"{filt.name} is realized at {filt.fs:g} Hz but coordinate {dim!r} "
                         f"is sampled at {fs:.9g} Hz")


def _per_variable(obj: xr.Dataset, dim: Hashable, fn: Any) -> xr.Dataset:
    """``fn`` on every data variable along ``dim``; the others are kept."""
    done = {name: fn(var) for name, var in obj.data_vars.items() if dim in var.dims}
    if not done:
        raise ValueError(f"no data variable of the Dataset has dimension {dim!r}")
    kept = {name: var for name, var in obj.data_vars.items() if dim not in var.dims}
    first = next(iter(done.values()))
    coords = {name: c for name, c in obj.coords.items() if dim not in c.dims}
    coords.update({name: c for name, c in first.coords.items() if dim in c.dims})
    return xr.Dataset({**done, **kept}, coords=coords, attrs=dict(obj.attrs))


def apply(obj: Obj, filt: Filter, dim: Hashable = "time", *,
          edges: Literal["nan", "shrink", "trim"] = "nan", align: bool = False) -> Obj:
    """``filt.apply`` along ``dim`` of a DataArray or of every variable of a Dataset.

    Parameters
    ----------
    obj : DataArray or Dataset
        Real samples with a uniform coordinate on ``dim`` (numpy-, dask- or zarr-backed).
    filt : Filter
        Any filter of the project (:class:`~jacobidiff.FIRFilter`, comparators) realized at
        the coordinate's rate.
    dim : hashable, default "time"
        Time dimension.
    edges : {"nan", "shrink", "trim"}, default "nan"
        As in :meth:`jacobidiff.FIRFilter.apply`; ``"trim"`` keeps only the samples with
        a complete window (the coordinate is cut accordingly).
    align : bool, default False
        ``False``: the output coordinate is the instants estimated, ``t - delay``.
        ``True``: the output keeps the input coordinate, shifted by the delay (a whole
        number of samples) and NaN-padded at the end.

    Returns
    -------
    DataArray or Dataset
        Same dims; attrs of the input plus the design (``jd_*``). Lazy when the input is.

    Examples
    --------
    >>> import numpy as np
    >>> import xarray as xr
    >>> import jacobidiff.xarray  # registers .jd
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(1, 2.0, 2.0, 0, N=20, xi=0.5).fir(100.0, "exact")
    >>> t = np.arange(300) / 100.0
    >>> x = xr.DataArray(t ** 2, coords={"time": t}, dims="time", attrs={"units": "m"})
    >>> v = x.jd.apply(f, dim="time")
    >>> round(float(v.time[40]), 9), round(float(v[40]), 9), v.attrs["units"]  # d(t^2)/dt
    (0.3, 0.6, 'm s-1')
    >>> w = x.jd.apply(f, dim="time", align=True)
    >>> float(w.time[30]), round(float(w[30]), 9), bool(np.isnan(w[-1]))
    (0.3, 0.6, True)
    """
    if edges not in EDGE_MODES:
        raise ValueError(f"edges must be one of {', '.join(map(repr, EDGE_MODES))}; got "
                         f"{edges!r}")
    if not isinstance(align, bool):
        raise TypeError(f"align must be a bool, got {align!r}")
    if not isinstance(filt, Filter):
        raise TypeError(f"filt must be a jacobidiff Filter, got {type(filt).__name__}")
    _check_fs(filt, sampling_rate(obj, dim), dim)
    if isinstance(obj, xr.Dataset):
        return _per_variable(obj, dim, lambda v: apply(v, filt, dim, edges=edges, align=align))
    result = filt.apply(obj.data, axis=obj.get_axis_num(dim), edges=edges)
    if edges == "trim":
        return _label(obj, result.y, filt, dim, edges, align,
                      samples=np.asarray(result.samples))
    return _label(obj, result, filt, dim, edges, align)


def differentiate(obj: Obj, dim: Hashable = "time", order: int = 1, *,
                  cutoff: float | None = None, kind: Literal["central", "causal"] = "central",
                  noise: Any = None, max_delay: float | None = None,
                  reject: Sequence[float] | None = None, align: bool = False) -> Obj:
    """:func:`jacobidiff.differentiate` along ``dim``, labeled (every variable of a Dataset).

    Parameters
    ----------
    obj : DataArray or Dataset
        Real samples with a uniform coordinate on ``dim``; ``fs`` comes from it.
    dim : hashable, default "time"
        Time dimension.
    order, cutoff, kind, noise, max_delay, reject
        As in :func:`jacobidiff.differentiate` (each variable of a Dataset gets its own
        automatic design).
    align : bool, default False
        As in :func:`apply`.

    Returns
    -------
    DataArray or Dataset
        An estimate at every sample (nested edges), coordinate ``t - delay`` (or aligned);
        attrs record the design (``jd_*``, with ``jd_band_hz`` the band used).

    Examples
    --------
    >>> import numpy as np
    >>> import xarray as xr
    >>> import jacobidiff.xarray  # registers .jd
    >>> t = np.arange(2000) / 1000.0
    >>> x = xr.DataArray(np.sin(2 * np.pi * 5 * t), coords={"time": t}, dims="time")
    >>> v = x.jd.differentiate(dim="time", order=1, cutoff=20.0)
    >>> err = v - 2 * np.pi * 5 * np.cos(2 * np.pi * 5 * v.time)
    >>> bool(abs(err).max() < 1e-3 * 2 * np.pi * 5), v.attrs["jd_kind"]
    (True, 'central')
    """
    from .differentiate import differentiate as _differentiate

    if not isinstance(align, bool):
        raise TypeError(f"align must be a bool, got {align!r}")
    fs = sampling_rate(obj, dim)
    if isinstance(obj, xr.Dataset):
        return _per_variable(obj, dim, lambda v: differentiate(
            v, dim, order, cutoff=cutoff, kind=kind, noise=noise, max_delay=max_delay,
            reject=reject, align=align))
    d = _differentiate(obj.data, fs, order, cutoff=cutoff, kind=kind,
                       axis=obj.get_axis_num(dim), noise=noise, max_delay=max_delay,
                       reject=reject)
    return _label(obj, d.y, d.filter, dim, "shrink", align, extra={"jd_band_hz": d.cutoff})


@xr.register_dataarray_accessor("jd")
@xr.register_dataset_accessor("jd")
class JacobiDiffAccessor:
    """``obj.jd``: :func:`apply`, :func:`differentiate` and :func:`sampling_rate` of ``obj``."""

    def __init__(self, obj: xr.DataArray | xr.Dataset) -> None:
        self._obj: Any = obj

    def sampling_rate(self, dim: Hashable = "time") -> float:
        """Sampling rate (Hz) of ``dim``; see :func:`jacobidiff.xarray.sampling_rate`."""
        return sampling_rate(self._obj, dim)

    def apply(self, filt: Filter, dim: Hashable = "time", *,
              edges: Literal["nan", "shrink", "trim"] = "nan", align: bool = False) -> Any:
        """Filter along ``dim``; see :func:`jacobidiff.xarray.apply`."""
        return apply(self._obj, filt, dim, edges=edges, align=align)

    def differentiate(self, dim: Hashable = "time", order: int = 1, *,
                      cutoff: float | None = None,
                      kind: Literal["central", "causal"] = "central", noise: Any = None,
                      max_delay: float | None = None, reject: Sequence[float] | None = None,
                      align: bool = False) -> Any:
        """Differentiate along ``dim``; see :func:`jacobidiff.xarray.differentiate`."""
        return differentiate(self._obj, dim, order, cutoff=cutoff, kind=kind, noise=noise,
                             max_delay=max_delay, reject=reject, align=align)

