"""Fast causal FIR convolution along an axis: ``y[i] = sum_k h[k] x[i - k]``.

The method is picked from the tap count, as measured in ``benchmarks/``:
a direct loop for short filters, overlap-add FFT for long ones.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage, signal

#: Above this many taps overlap-add FFT beats a direct loop (see benchmarks/RESULTS.md).
DIRECT_MAX_TAPS = 64


def valid_convolve(x: NDArray, h: NDArray, axis: int) -> NDArray:
    """Return ``y[j] = sum_k h[k] x[j + K - k]`` for ``j = 0 .. L-1-K`` along ``axis``.

    That is the part of the causal output whose window is complete, ``K = len(h) - 1``.
    """
    x = np.moveaxis(x, axis, -1)
    length, ntaps = x.shape[-1], h.shape[0]
    if length < ntaps:
        return np.moveaxis(np.empty((*x.shape[:-1], 0), np.result_type(x, h)), -1, axis)
    complex_data = np.iscomplexobj(x) or np.iscomplexobj(h)
    if ntaps <= DIRECT_MAX_TAPS and x.ndim == 1:
        y = np.convolve(x, h, mode="valid")
    elif ntaps <= DIRECT_MAX_TAPS and not complex_data:
        full = ndimage.convolve1d(x, h, axis=-1, mode="constant", origin=-(ntaps // 2))
        y = full[..., ntaps - 1:]
    else:
        y = signal.oaconvolve(x, h.reshape((1,) * (x.ndim - 1) + (ntaps,)), mode="valid", axes=-1)
    return np.moveaxis(y, -1, axis)
