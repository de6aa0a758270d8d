"""Zero-phase filtering, decimation and differences with optional MATLAB conventions.

The EMPS reference results were computed in MATLAB. Two conventions differ from
scipy's defaults and change the 4th significant digit of the estimates:

* ``filtfilt`` padding: MATLAB pads both ends by odd reflection with
  ``3 * (max(len(a), len(b)) - 1)`` samples; :func:`scipy.signal.filtfilt` pads with
  ``3 * max(len(a), len(b))`` samples. (Both start each pass with the filter's
  steady-state initial conditions scaled by the first padded sample.)
* ``decimate`` sample phase: MATLAB's ``decimate(x, r)`` keeps samples starting at the
  1-based index ``r - (r * ceil(n / r) - n)`` (so that the *last* sample is always
  kept); :func:`scipy.signal.decimate` keeps samples ``0, r, 2r, ...``. MATLAB filters
  with ``filtfilt`` on the transfer function of a Chebyshev type I low-pass of order 8,
  0.05 dB ripple and cutoff ``0.8 / r`` of Nyquist; scipy (>= 1.2) uses the same design
  as second-order sections with its own padding.

With ``matlab_compat=False`` the scipy functions are called with their defaults.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check


def zero_phase(b: ArrayLike, a: ArrayLike, x: ArrayLike, *, axis: int = 0,
               matlab_compat: bool = True) -> NDArray[np.float64]:
    """Forward-backward (zero-phase) IIR filtering of ``x`` along ``axis``.

    Parameters
    ----------
    b, a : array_like
        Transfer-function coefficients.
    x : array_like
        Signal; finite.
    axis : int, default 0
        Time axis.
    matlab_compat : bool, default True
        Pad like MATLAB's ``filtfilt`` (odd reflection of ``3 (max(len(a), len(b)) - 1)``
        samples) instead of scipy's default (``3 max(len(a), len(b))``).
    """
    from scipy import signal

    arr = check.signal("x", x, axis=axis)
    if matlab_compat:
        pad = 3 * (max(np.size(a), np.size(b)) - 1)
        return np.asarray(signal.filtfilt(b, a, arr, axis=axis, padtype="odd", padlen=pad))
    return np.asarray(signal.filtfilt(b, a, arr, axis=axis))


def decimate(x: ArrayLike, factor: int, *, axis: int = 0,
             matlab_compat: bool = True) -> NDArray[np.float64]:
    """Zero-phase Chebyshev I low-pass (order 8, 0.05 dB, ``0.8/factor``), keep 1 in ``factor``.

    Parameters
    ----------
    x : array_like
        Signal; finite.
    factor : int
        Decimation ratio ``r >= 1`` (``1`` returns a copy).
    axis : int, default 0
        Time axis.
    matlab_compat : bool, default True
        ``True``: MATLAB ``decimate(x, r)`` — transfer-function ``filtfilt`` with MATLAB
        padding and kept samples starting at 1-based index ``r - (r ceil(n/r) - n)``.
        ``False``: :func:`scipy.signal.decimate` with ``ftype="iir", zero_phase=True``
        (kept samples ``0, r, 2r, ...``).

    Returns
    -------
    ndarray
        ``ceil(n / r)`` samples along ``axis``.
    """
    from scipy import signal

    r = check.integer("factor", factor, low=1)
    arr = check.signal("x", x, axis=axis)
    if r == 1:
        return np.array(arr, dtype=float)
    if not matlab_compat:
        return np.asarray(signal.decimate(arr, r, ftype="iir", axis=axis, zero_phase=True))
    b, a = signal.cheby1(8, 0.05, 0.8 / r)
    y = zero_phase(b, a, arr, axis=axis, matlab_compat=True)
    n = arr.shape[axis]
    first = r - (r * math.ceil(n / r) - n) - 1  # 0-based
    index = [slice(None)] * arr.ndim
    index[axis] = slice(first, None, r)
    return np.asarray(y[tuple(index)])


def central_difference(x: ArrayLike, Ts: float, *, axis: int = 0) -> NDArray[np.float64]:
    """First derivative by central differences, one-sided (first order) at both ends.

    ``(x[i+1] - x[i-1]) / (2 Ts)`` inside, ``(x[1] - x[0]) / Ts`` and
    ``(x[-1] - x[-2]) / Ts`` at the ends (MATLAB ``gradient``, numpy ``gradient``).
    """
    step = check.real("Ts", Ts, low=0.0, low_open=True)
    arr = check.signal("x", x, axis=axis, min_length=2)
    return np.asarray(np.gradient(arr, step, axis=axis, edge_order=1))
