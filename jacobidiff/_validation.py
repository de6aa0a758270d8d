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

#: Largest weight exponent ``kappa``, ``mu`` (domain ``(-1, MAX_EXPONENT]``).
MAX_EXPONENT = 1000.0
#: Largest truncation order ``q`` of a Jacobi differentiator.
MAX_Q = 50
#: Largest derivative order of a differentiator.
MAX_ORDER = 20
#: Default largest tap count (window length ``N + 1``); a ``max_taps=`` parameter lifts it.
MAX_TAPS = 10**7
#: Largest ``|log10|`` of a scale factor such as ``fs**order`` or ``T**p``: far enough
#: inside the float64 range (1e±308) that the kernel's own constants still fit.
MAX_LOG10_SCALE = 150.0


def real(name: str, value: Any, *, low: float | None = None, high: float | None = None,
         low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as a finite float inside the given range, or raise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    v = float(value)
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
    """A weight exponent (``kappa``, ``mu``) in ``(-1, MAX_EXPONENT]``, or raise."""
    return real(name, value, low=-1.0, high=MAX_EXPONENT, low_open=True)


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
