"""Data processing shared by the identification models.

* :class:`FilterSet` — the differentiator used for each derivative order (passed in,
  never built here: any object with ``fs``, ``order``, ``delay`` and
  ``apply(x, axis=0)`` following the jacobidiff alignment convention, i.e. ``y[i]``
  estimates ``x^(order)(t_i - delay)`` with NaN where the window is incomplete);
* :func:`estimate_states` — filter position and torque, time-align differently delayed
  estimates, keep the span where every estimate exists;
* :func:`decimate` — the parallel decimation of the source (§1.1.5): zero-phase
  low-pass (the filter of ``scipy.signal.decimate``) and down-sampling of every column;
* :func:`trim_edges` — drop a duration at both ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

Array = NDArray[np.float64]


@runtime_checkable
class DerivativeFilter(Protocol):
    """What robid needs from a filter (jacobidiff's :class:`~jacobidiff.Filter` has it)."""

    @property
    def fs(self) -> float:
        """Sampling rate in Hz."""
        ...

    @property
    def order(self) -> int:
        """Derivative order."""
        ...

    @property
    def delay(self) -> float:
        """Seconds between an output's time stamp and the instant it estimates."""
        ...

    def apply(self, x: ArrayLike, axis: int = ...) -> Any:
        """Filter along ``axis``; NaN where the window is incomplete."""
        ...


class MeasuredData(Protocol):
    """Uniformly sampled data: ``t`` (s), ``q`` and ``tau`` of shape (samples, joints)."""

    @property
    def t(self) -> Array:
        """Time stamps (s)."""
        ...

    @property
    def q(self) -> Array:
        """Joint positions."""
        ...

    @property
    def tau(self) -> Array:
        """Joint torques."""
        ...


@dataclass(frozen=True)
class FilterSet:
    """The filters an identification model applies to the measured signals.

    Parameters
    ----------
    position : filter of order 0
        Smooths ``q`` (the joint position used in the regressors).
    velocity : filter of order 1
        Estimates ``qd`` from ``q``.
    acceleration : filter of order 2, optional
        Estimates ``qdd`` from ``q`` (IDIM only).
    torque : filter of order 0, optional
        Smooths ``tau``; defaults to ``position``.
    energy_derivative : filter of order 1, optional
        Differentiates the energy functions ``h`` in the power model; defaults to the
        central difference (2.12) the source uses (a 3-tap FIR).

    Examples
    --------
    >>> from jacobidiff import CentralJacobi
    >>> fs = 100.0
    >>> fset = FilterSet(CentralJacobi(0, 2, 2, 2, T=0.16).fir(fs),
    ...                  CentralJacobi(1, 2, 2, 2, T=0.24).fir(fs),
    ...                  CentralJacobi(2, 2, 2, 2, T=0.28).fir(fs))
    >>> fset.fs
    100.0
    """

    position: DerivativeFilter
    velocity: DerivativeFilter
    acceleration: DerivativeFilter | None = None
    torque: DerivativeFilter | None = None
    energy_derivative: DerivativeFilter | None = None

    def __post_init__(self) -> None:
        for name, want in (("position", 0), ("velocity", 1), ("acceleration", 2),
                           ("torque", 0), ("energy_derivative", 1)):
            f = getattr(self, name)
            if f is None:
                continue
            if not isinstance(f, DerivativeFilter):
                raise TypeError(f"{name} must be a filter with fs, order, delay and apply(); "
                                f"got {type(f).__name__}")
            if f.order != want:
                raise ValueError(f"{name} filter must estimate derivative order {want}, got "
                                 f"order {f.order} ({getattr(f, 'name', type(f).__name__)})")
        rates = {float(getattr(self, n).fs) for n in ("position", "velocity", "acceleration",
                                                       "torque", "energy_derivative")
                 if getattr(self, n) is not None}
        if len(rates) > 1:
            raise ValueError(f"all filters must share one sampling rate, got {sorted(rates)} Hz")

    @property
    def fs(self) -> float:
        """Common sampling rate (Hz)."""
        return float(self.position.fs)

    @property
    def torque_filter(self) -> DerivativeFilter:
        """The filter applied to ``tau``."""
        return self.torque if self.torque is not None else self.position

    def energy_derivative_filter(self) -> DerivativeFilter:
        """The filter applied to ``h`` (default: central difference)."""
        if self.energy_derivative is not None:
            return self.energy_derivative
        return central_difference(self.fs)


@dataclass(frozen=True, eq=False)
class HeldInput:
    """A filter applied to a zero-order-hold signal: the same taps, delay less ``Ts / 2``.

    A digital controller holds its command ``u_k`` over ``[t_k, t_k + Ts)``, so the
    applied torque is a staircase. The taps of a differentiator approximate its integral
    against a continuous kernel; on a staircase that integral is
    ``sum_k u_k int_{t_k}^{t_k+Ts} g``, the sample sum moved by half a period. An estimate
    computed from held samples therefore refers to the instant ``Ts / 2`` later than the
    wrapped filter's delay says. Ignoring it misaligns the torque with the states by half
    a sample, which is enough to bias the small parameters of a 1 kHz closed-loop IDIM by
    more than 10 % (``tests/test_robid_online_iterative.py``).

    Parameters
    ----------
    filter : DerivativeFilter
        The filter applied to the held samples.

    Examples
    --------
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(0, 0.94, 0.0, 1, T=0.1).fir(1000.0)
    >>> round((f.delay - HeldInput(f).delay) * 1000.0, 12)
    0.5
    """

    filter: DerivativeFilter

    def __post_init__(self) -> None:
        if not isinstance(self.filter, DerivativeFilter):
            raise TypeError(f"filter must be a filter with fs, order, delay and apply(); got "
                            f"{type(self.filter).__name__}")

    @property
    def fs(self) -> float:
        """Sampling rate in Hz."""
        return float(self.filter.fs)

    @property
    def order(self) -> int:
        """Derivative order."""
        return int(self.filter.order)

    @property
    def delay(self) -> float:
        """Delay of the wrapped filter less half a sampling period (s)."""
        return float(self.filter.delay) - 0.5 / self.fs

    @property
    def ntaps(self) -> int:
        """Taps of the wrapped filter (1 if it does not say)."""
        return int(getattr(self.filter, "ntaps", 1))

    def apply(self, x: ArrayLike, axis: int = 0) -> Any:
        """The wrapped filter's output (only the time stamp differs)."""
        return self.filter.apply(x, axis=axis)


def central_difference(fs: float) -> DerivativeFilter:
    """The Euler central difference ``(x[i+1] - x[i-1]) / (2 Ts)`` (2.12) as a FIR filter."""
    from jacobidiff import FIRFilter

    fs = check.real("fs", fs, low=0.0, low_open=True)
    return FIRFilter([0.5 * fs, 0.0, -0.5 * fs], fs, order=1, delay=0.0, lead=1,
                     label="central difference")


@dataclass(frozen=True, eq=False)
class States:
    """Aligned estimates on a common grid (time on axis 0).

    ``t[i]`` is the instant every estimate at row ``i`` refers to.
    """

    t: Array
    q: Array
    qd: Array
    qdd: Array | None
    tau: Array
    fs: float


def data_rate(data: MeasuredData) -> float:
    """Sampling rate of ``data`` (Hz) from its uniformly spaced time stamps."""
    t = np.asarray(data.t, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise ValueError(f"data.t must be 1-D with at least 3 samples, got shape {t.shape}")
    d = np.diff(t)
    Ts = float(np.mean(d))
    if not (Ts > 0 and np.max(np.abs(d - Ts)) <= 1e-6 * Ts):
        raise ValueError("data.t must be uniformly spaced and increasing")
    return 1.0 / Ts


def _as_2d(name: str, x: ArrayLike, n: int) -> Array:
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] != n:
        raise ValueError(f"data.{name} must have shape (samples={n}, joints), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"data.{name} must be finite")
    return a


def _shift(y: Array, samples: float) -> Array:
    """``z[i] = y[i - samples]`` (delay by ``samples``), NaN outside; linear if fractional."""
    n = y.shape[0]
    k = round(samples)
    if abs(samples - k) < 1e-9:
        out = np.full_like(y, np.nan)
        if k >= 0:
            out[k:] = y[:n - k] if k else y
        else:
            out[:n + k] = y[-k:]
        return out
    src = np.arange(n) - samples
    out = np.empty_like(y)
    for j in range(y.shape[1]):
        out[:, j] = np.interp(src, np.arange(n), y[:, j], left=np.nan, right=np.nan)
    return out


def estimate_states(data: MeasuredData, filters: FilterSet, *, acceleration: bool = True
                    ) -> States:
    """Filter ``q`` and ``tau`` of ``data`` and align every estimate in time.

    Each estimate ``y_k`` (filter delay ``d_k``) is delayed by ``d - d_k`` with
    ``d = max d_k``, so that row ``i`` of every output refers to ``t_i - d``
    (fractional shifts by linear interpolation). Rows where any estimate is NaN
    (incomplete windows) are dropped: the result covers the longest common span.

    Raises
    ------
    ValueError
        If the filters' rate differs from the data's, or ``acceleration`` is requested
        without an acceleration filter, or nothing is left after trimming.
    """
    fs = data_rate(data)
    if abs(fs - filters.fs) > 1e-6 * fs:
        raise ValueError(f"filters are realized at {filters.fs:g} Hz but the data are sampled "
                         f"at {fs:g} Hz")
    n = np.asarray(data.t).size
    q = _as_2d("q", data.q, n)
    tau = _as_2d("tau", data.tau, n)
    if tau.shape != q.shape:
        raise ValueError(f"data.tau must have the shape of data.q {q.shape}, got {tau.shape}")
    used: list[tuple[DerivativeFilter, Array]] = [(filters.position, q), (filters.velocity, q),
                                                  (filters.torque_filter, tau)]
    if acceleration:
        if filters.acceleration is None:
            raise ValueError("this model needs an acceleration (order 2) filter in FilterSet")
        used.append((filters.acceleration, q))
    d = max(float(f.delay) for f, _ in used)
    outs = []
    for f, x in used:
        y = np.asarray(f.apply(x, axis=0), dtype=float)
        if y.shape != x.shape:
            raise ValueError(f"filter {getattr(f, 'name', f)!r} returned shape {y.shape} for "
                             f"input {x.shape}; apply(x, axis=0) must keep the shape (NaN edges)")
        outs.append(_shift(y, (d - float(f.delay)) * fs))
    ok = np.all(np.stack([np.all(np.isfinite(o), axis=1) for o in outs]), axis=0)
    idx = np.flatnonzero(ok)
    if idx.size < 3:
        raise ValueError("no samples left where every filter has a complete window: the data "
                         "are shorter than the filters")
    sel = slice(int(idx[0]), int(idx[-1]) + 1)
    if not np.all(ok[sel]):
        raise ValueError("filter outputs contain NaN inside the data span")
    t0 = np.asarray(data.t, dtype=float)[0]
    t = t0 + np.arange(n, dtype=float)[sel] / fs - d
    qh, qdh, tauh = outs[0][sel], outs[1][sel], outs[2][sel]
    qddh = outs[3][sel] if acceleration else None
    return States(t=t, q=qh, qd=qdh, qdd=qddh, tau=tauh, fs=fs)


def decimate(x: ArrayLike, factor: int, axis: int = 0) -> Array:
    """Parallel decimation: zero-phase anti-aliasing low-pass, then every ``factor``-th sample.

    The filter is the one of :func:`scipy.signal.decimate` (Chebyshev I, order 8,
    0.05 dB ripple, cut at ``0.8 fs / (2 factor)``), run forward-backward in
    second-order sections with a long odd-extension padding (``30 factor`` samples) so
    that the start-up transients stay short; factors above 13 are applied in stages
    (e.g. 100 = 10 x 10). ``factor = 1`` returns ``x`` unchanged. Output sample ``m`` is
    input sample ``m * factor``. The same linear filter is applied to every column, so a
    relation linear in the columns (``Y = W X``) is preserved away from the ends.
    """
    k = check.integer("factor", factor, low=1)
    a = np.asarray(x, dtype=float)
    for stage in _stages(k):
        a = np.take(lowpass(a, stage, axis=axis), np.arange(0, a.shape[axis], stage), axis=axis)
    return a


def _stages(k: int) -> list[int]:
    """Split a decimation factor into factors ``<= 13`` (prime factors, greedily merged)."""
    primes, n, p = [], k, 2
    while n > 1:
        while n % p == 0:
            primes.append(p)
            n //= p
        p += 1
    if any(f > 13 for f in primes):
        raise ValueError(f"decimation factor {k} has a prime factor > 13; choose another")
    stages: list[int] = []
    for f in sorted(primes, reverse=True):
        for i, s in enumerate(stages):
            if s * f <= 13:
                stages[i] = s * f
                break
        else:
            stages.append(f)
    return stages


def lowpass(x: ArrayLike, factor: int, axis: int = 0) -> Array:
    """The zero-phase anti-aliasing filter of :func:`decimate` (``factor <= 13``), no
    down-sampling."""
    from scipy import signal

    k = check.integer("factor", factor, low=1)
    a = np.asarray(x, dtype=float)
    if k == 1:
        return a
    if k > 13:
        raise ValueError(f"lowpass factor must be <= 13, got {k}")
    sos = signal.cheby1(8, 0.05, 0.8 / k, output="sos")
    padlen = min(a.shape[axis] - 1, 30 * k)
    return np.asarray(signal.sosfiltfilt(sos, a, axis=axis, padlen=padlen))


def trim_edges(n: int, fs: float, trim: float) -> slice:
    """Slice dropping ``trim`` seconds (rounded up to whole samples) at both ends of ``n``."""
    tr = check.real("trim", trim, low=0.0)
    if tr * fs > n:  # removes everything; also keeps tr * fs finite before it is rounded
        raise ValueError(f"trim={tr:g} s removes all {n} samples at {fs:g} Hz")
    k = math.ceil(tr * fs - 1e-9)
    if n - 2 * k < 2:
        raise ValueError(f"trim={tr:g} s removes all {n} samples at {fs:g} Hz")
    return slice(k, n - k)
