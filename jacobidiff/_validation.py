"""Argument checks that raise errors naming the parameter, the value and the valid range.

The documented domain of the package lives here, so every public entry states and checks
the same limits (see the constants below). Every check runs before any large allocation.
"""

from __future__ import annotations

import math
import numbers
import operator
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Largest weight exponent ``kappa``, ``mu`` (domain ``[MIN_EXPONENT, MAX_EXPONENT]``).
MAX_EXPONENT = 1000.0
#: Smallest weight exponent: ``-1 + 1e-6``. Closer to ``-1`` the weight's integral
#: (about ``1 / (1 + kappa)``) defeats the Gauss–Jacobi rules of the realizations.
MIN_EXPONENT = -0.999999
#: Largest truncation order ``q`` of a Jacobi differentiator.
MAX_Q = 50
#: Largest derivative order of a differentiator.
MAX_ORDER = 20
#: Default largest tap count (window length ``N + 1``); a ``max_taps=`` parameter lifts it.
MAX_TAPS = 10**7
#: Largest ``|log10|`` of a scale factor such as ``fs**order`` or ``T**p``: far enough
#: inside the float64 range (1e±308) that the kernel's own constants still fit.
MAX_LOG10_SCALE = 150.0
#: Smallest sampling rate in Hz (and ``1 / MIN_RATE`` the largest).
MIN_RATE = 1e-300


def real(name: str, value: Any, *, low: float | None = None, high: float | None = None,
         low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as a finite float inside the given range, or raise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    try:
        v = float(value)
    except OverflowError:  # an int beyond the float range
        raise ValueError(f"{name} must be finite, got an integer of {len(str(abs(value)))} "
                         "digits") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v!r}")
    lo_ok = low is None or (v > low if low_open else v >= low)
    hi_ok = high is None or (v < high if high_open else v <= high)
    if not (lo_ok and hi_ok):
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        bracket = ("(" if low_open or low is None else "[") + f"{lo}, {hi}" + (
            ")" if high_open or high is None else "]")
        raise ValueError(f"{name} must be in {bracket}, got {v!r}")
    return v


def integer(name: str, value: Any, *, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as an int inside ``[low, high]``, or raise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer():
            value = int(float(value))
        else:
            raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    v = operator.index(value)
    if (low is not None and v < low) or (high is not None and v > high):
        lo = "-inf" if low is None else str(low)
        hi = "inf" if high is None else str(high)
        shown = str(v) if abs(v) < 10**15 else f"{'-' if v < 0 else ''}~1e{len(str(abs(v))) - 1}"
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {shown}")
    return v


def choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``options``, or raise."""
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}; got {value!r}")
    return value


def signal(name: str, x: Any, *, axis: int, min_length: int = 1) -> NDArray[np.float64]:
    """Return ``x`` as a finite float (or complex) array with a valid time ``axis``."""
    try:
        arr = np.asarray(x)
    except Exception as exc:  # pragma: no cover - numpy raises many kinds
        raise TypeError(f"{name} must be array-like of numbers: {exc}") from exc
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise TypeError(f"{name} must be an array of real numbers, got dtype {arr.dtype}")
    if arr.ndim == 0:
        raise ValueError(f"{name} must have at least one dimension, got a scalar")
    if isinstance(axis, bool) or not isinstance(axis, numbers.Integral):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    if not -arr.ndim <= axis < arr.ndim:
        raise ValueError(f"axis must be in [{-arr.ndim}, {arr.ndim - 1}] for a {arr.ndim}-D "
                         f"{name}, got {axis}")
    if not np.iscomplexobj(arr):
        arr = arr.astype(np.float64, copy=False)
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr.ravel()))[0]
        raise ValueError(f"{name} must be finite; found {arr.ravel()[bad].item()!r} at flat "
                         f"index {bad}")
    if arr.shape[axis] < min_length:
        raise ValueError(f"{name} needs at least {min_length} samples along axis {axis}, "
                         f"got {arr.shape[axis]}")
    return arr


def whole_intervals(name: str, seconds: float, fs: float, *, tol: float = 1e-9,
                    max_taps: int | None = None) -> int:
    """``seconds * fs`` as a whole number ``N >= 1`` of sampling intervals, or raise.

    The product must be within ``tol`` (relative) of an integer: a window or interval that
    does not fall on the sample grid is rejected rather than silently rounded. With
    ``max_taps``, ``N + 1`` must not exceed it (checked before anything is allocated).
    """
    ratio = seconds * fs
    if not math.isfinite(ratio) or (max_taps is not None and ratio > max_taps - 0.5):
        limit = "float64 holds" if max_taps is None else f"max_taps={max_taps} taps allow"
        raise ValueError(
            f"{name}={seconds!r} s at fs={fs!r} Hz is {name}*fs = {ratio!r} sampling intervals, "
            f"more than {limit}; shorten {name}, lower fs or raise max_taps")
    count = round(ratio)
    if count < 1 or abs(ratio - count) > tol * max(ratio, 1.0):
        raise ValueError(
            f"{name}={seconds!r} s is not a whole number of sampling periods at fs={fs!r} Hz "
            f"({name}*fs = {ratio!r}); choose {name} = N/fs with integer N >= 1")
    return int(count)


def exponent(name: str, value: Any) -> float:
    """A weight exponent (``kappa``, ``mu``) in ``[MIN_EXPONENT, MAX_EXPONENT]``, or raise."""
    return real(name, value, low=MIN_EXPONENT, high=MAX_EXPONENT)


def tap_limit(value: Any) -> int:
    """The ``max_taps`` parameter itself: an integer ``>= 2``."""
    return integer("max_taps", value, low=2)


def interval_count(name: str, value: Any, *, max_taps: int = MAX_TAPS) -> int:
    """A window length ``N`` in sampling intervals, ``1 <= N <= max_taps - 1``, or raise."""
    n = integer(name, value, low=1)
    if n > max_taps - 1:
        raise ValueError(f"{name}={n} sampling intervals gives {n + 1} taps, more than "
                         f"max_taps={max_taps}; pass a larger max_taps to lift the limit")
    return n


def scale_exponent(what: str, base_name: str, base: float, power: float) -> None:
    """Raise unless ``base**power`` (``base > 0``) stays within ``10**±MAX_LOG10_SCALE``.

    ``what`` names the quantity (e.g. ``"the taps scale as fs**order"``) for the message.
    """
    magnitude = abs(power * math.log10(base))
    if magnitude > MAX_LOG10_SCALE:
        raise ValueError(
            f"{base_name}={base!r} with exponent {power:g}: {what} = "
            f"1e{power * math.log10(base):+.0f}, outside the supported range "
            f"1e±{MAX_LOG10_SCALE:g} (need |{power:g} * log10({base_name})| <= "
            f"{MAX_LOG10_SCALE:g}); rescale the time unit")


def sampling_rate(value: Any, *, order: int = 0) -> float:
    """A sampling rate ``fs`` in Hz in ``[MIN_RATE, 1 / MIN_RATE]``, with ``fs**order``
    inside ``10**±MAX_LOG10_SCALE`` (the scale of an ``order``-th derivative's taps)."""
    fs = real("fs", value, low=0.0, low_open=True)
    if not MIN_RATE <= fs <= 1.0 / MIN_RATE:
        raise ValueError(f"fs must be in [{MIN_RATE:g}, {1.0 / MIN_RATE:g}] Hz (so that the "
                         f"sampling period and window lengths are finite), got {fs!r}")
    scale_exponent("the taps scale as fs**order", "fs", fs, order)
    return fs


def cutoff_frequency(value: Any, fs: float, *, max_taps: int = MAX_TAPS) -> float:
    """A cutoff in Hz in ``[fs / max_taps, fs / 2)``.

    Below ``fs / max_taps`` the window of any differentiator with that cutoff (about
    ``fs / cutoff`` samples or more) would exceed ``max_taps`` taps, so the request is
    rejected before a search starts.
    """
    fc = real("cutoff", value, low=0.0, high=fs / 2, low_open=True, high_open=True)
    if fc < fs / max_taps:
        raise ValueError(f"cutoff={fc!r} Hz at fs={fs!r} Hz needs a window of about "
                         f"fs/cutoff = {fs / fc:.3g} samples or more, beyond max_taps={max_taps}; "
                         f"need cutoff >= fs/max_taps = {fs / max_taps:.6g} Hz")
    return fc


#: Largest finite float64.
FLOAT_MAX = float(np.finfo(np.float64).max)


def within_gain(name: str, x: NDArray[Any], gain: float) -> None:
    """Raise unless ``max|x| * gain <= FLOAT_MAX``.

    ``gain`` is the filter's ``sum |h|``: below this bound no partial sum of a convolution
    can overflow, so finite samples always give finite estimates.
    """
    if not gain > 0:
        return
    peak = float(np.max(np.abs(x), initial=0.0))
    if peak > FLOAT_MAX / gain:
        raise ValueError(f"{name} reaches {peak:.3g}: with the filter's gain sum|h| = "
                         f"{gain:.3g} the estimates could exceed the float64 maximum; rescale "
                         f"{name} to |{name}| <= {FLOAT_MAX / gain:.3g}")


def gain_limit(gain: float) -> float:
    """Largest ``|sample|`` accepted by :func:`within_gain` for a filter of ``gain``."""
    return FLOAT_MAX / gain if gain > 0 else FLOAT_MAX


def bounded(name: str, x: NDArray[Any], limit: float) -> None:
    """Raise unless ``max|x| <= limit`` (e.g. ``1e150`` where squares are summed)."""
    peak = float(np.max(np.abs(x), initial=0.0))
    if peak > limit:
        raise ValueError(f"{name} reaches {peak:.3g}; values up to {limit:.3g} are supported "
                         f"here (their squares are summed): rescale {name}")
