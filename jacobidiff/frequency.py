"""Frequency responses of filters as plain result objects."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex frequency response of a filter on a grid of frequencies.

    Attributes
    ----------
    f_hz : ndarray
        Frequencies in Hz.
    complex : ndarray
        Complex response ``H(e^{j 2 pi f / fs})`` of the filter as applied.
    fs : float
        Sampling rate in Hz.
    order : int
        Derivative order of the filter.
    delay : float
        The filter's delay in seconds.
    label : str
        Name of the filter, for legends.
    """

    f_hz: NDArray[np.float64]
    complex: NDArray[np.complex128]
    fs: float
    order: int
    delay: float
    label: str = ""

    @property
    def omega(self) -> NDArray[np.float64]:
        """Angular frequencies in rad/s."""
        return 2.0 * np.pi * self.f_hz

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """``|H|``."""
        return np.abs(self.complex)
