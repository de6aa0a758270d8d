"""Zero-phase Butterworth low-pass + Euler central difference (the source's baseline).

A private stand-in for ``jacobidiff.ButterworthDifference`` (written concurrently in
``jacobidiff/comparators.py``): it implements the part of the filter protocol robid uses
(``fs``, ``order``, ``delay``, ``apply(x, axis)``, ``name``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check


@dataclass(frozen=True)
class ZeroPhaseButterworthDifference:
    """Forward-backward Butterworth, then ``order`` central differences (2.12).

    Parameters
    ----------
    order : int
        Derivative order ``n >= 0`` (``0``: the low-pass alone).
    filter_order : int
        Total order of the forward-backward pass (even): a Butterworth of order
        ``filter_order / 2`` run forward then backward; the source's is 12 (6 + 6).
    cutoff : float
        Cutoff of the Butterworth in Hz (the source: 8 Hz at 100 Hz). The
        forward-backward magnitude is ``1 / (1 + (f / cutoff)^filter_order)``.
    fs : float
        Sampling rate in Hz.

    Notes
    -----
    Output ``y[i]`` estimates ``x^(n)(t_i)`` (``delay = 0``); the first and last ``n``
    samples are NaN (the difference needs neighbours). The forward-backward pass uses
    scipy's default odd-extension padding, so a few windows at each end are less
    accurate: trim them.
    """

    order: int
    filter_order: int
    cutoff: float
    fs: float

    def __post_init__(self) -> None:
        check.integer("order", self.order, low=0)
        fo = check.integer("filter_order", self.filter_order, low=2)
        if fo % 2:
            raise ValueError(f"filter_order must be even (forward + backward), got {fo}")
        fs = check.real("fs", self.fs, low=0.0, low_open=True)
        check.real("cutoff", self.cutoff, low=0.0, high=fs / 2, low_open=True, high_open=True)

    @property
    def delay(self) -> float:
        """``0.0`` s (zero phase)."""
        return 0.0

    @property
    def name(self) -> str:
        """Label for tables."""
        return (f"Butterworth {self.filter_order} ({self.filter_order // 2}+"
                f"{self.filter_order // 2}) {self.cutoff:g} Hz + central difference^{self.order}")

    def apply(self, x: ArrayLike, axis: int = 0) -> NDArray[np.float64]:
        """Filter then differentiate along ``axis``; NaN at the ``order`` edge samples."""
        from scipy import signal

        arr = check.signal("x", x, axis=axis, min_length=3 * self.filter_order + 3)
        sos = signal.butter(self.filter_order // 2, self.cutoff, fs=self.fs, output="sos")
        y = np.moveaxis(signal.sosfiltfilt(sos, arr, axis=axis), axis, 0)
        for _ in range(self.order):
            d = np.full_like(y, np.nan)
            d[1:-1] = (y[2:] - y[:-2]) * (0.5 * self.fs)
            y = d
        return np.moveaxis(y, 0, axis)

    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """``(j sin(w Ts) / Ts)^n / (1 + (f / cutoff)^filter_order)`` (zero phase)."""
        f = np.asarray(f_hz, dtype=float)
        w = 2 * np.pi * f / self.fs
        lp = 1.0 / (1.0 + (f / self.cutoff) ** self.filter_order)
        return np.asarray((1j * np.sin(w) * self.fs) ** self.order * lp, dtype=complex)
