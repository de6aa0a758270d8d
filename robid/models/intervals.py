"""Integration intervals ``[t_a, t_b]`` on the sample grid, for the energy and MF models."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jacobidiff import _validation as check


def interval_indices(n: int, fs: float, length: float, step: float, trim: float = 0.0
                     ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Start and end sample indices of intervals of ``length`` s every ``step`` s.

    Intervals lie inside ``[trim, (n - 1)/fs - trim]`` (seconds from the first sample);
    ``length`` and ``step`` must be whole numbers of sampling periods.
    """
    L = _samples("interval", length, fs)
    S = _samples("step", step, fs)
    k = int(np.ceil(check.real("trim", trim, low=0.0) * fs - 1e-9))
    last = n - 1 - k
    a = np.arange(k, last - L + 1, S, dtype=np.intp)
    if a.size == 0:
        raise ValueError(f"no interval of {length:g} s fits in {n} samples at {fs:g} Hz "
                         f"after trimming {trim:g} s")
    return a, a + L


def _samples(name: str, seconds: float, fs: float) -> int:
    v = check.real(name, seconds, low=0.0, low_open=True) * fs
    k = round(v)
    if k < 1 or abs(v - k) > 1e-9 * max(v, 1.0):
        raise ValueError(f"{name} must be a positive whole number of sampling periods "
                         f"(1/{fs:g} s), got {seconds!r} s")
    return k
