"""Fast FIR convolution along an axis, aligned as the filters need it.

``aligned_convolve`` returns ``y[i] = sum_k h[k] x[i + lead - k]`` for every ``i`` (zeros
assumed outside the signal, so the first ``K - lead`` and last ``lead`` outputs are partial
sums the caller masks). The method is picked from the tap count, as measured in
``benchmarks/``: a direct loop for short filters, batched overlap-add FFT for long ones.
Computing the aligned output directly avoids an extra copy of the signal.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import fft as sp_fft
from scipy import ndimage, signal

#: Above this many taps overlap-add FFT beats a direct loop (see benchmarks/RESULTS.md).
DIRECT_MAX_TAPS = 96

#: FFT length as a multiple of the tap count for overlap-add (measured best near 8).
OLA_FACTOR = 8


def aligned_convolve(x: NDArray, h: NDArray, lead: int, axis: int) -> NDArray:
    """``y[i] = sum_k h[k] x[i + lead - k]`` along ``axis``, same length as ``x``."""
    x = np.moveaxis(x, axis, -1)
    length, ntaps = x.shape[-1], h.shape[0]
    complex_data = np.iscomplexobj(x) or np.iscomplexobj(h)
    if length == 0:
        y = np.zeros(x.shape, dtype=np.result_type(x, h))
    elif ntaps <= DIRECT_MAX_TAPS and x.ndim == 1:
        y = np.convolve(x, h, mode="full")[lead:lead + length]
    elif ntaps <= DIRECT_MAX_TAPS and not complex_data:
        y = ndimage.convolve1d(x, h, axis=-1, mode="constant", origin=lead - ntaps // 2)
    elif not complex_data:
        y = _overlap_add_full(x, h)[..., lead:lead + length]
    else:
        full = signal.oaconvolve(x, h.reshape((1,) * (x.ndim - 1) + (ntaps,)), mode="full",
                                 axes=-1)
        y = full[..., lead:lead + length]
    return np.moveaxis(y, -1, axis)


def valid_convolve(x: NDArray, h: NDArray, axis: int) -> NDArray:
    """The outputs with a complete window: ``y[j] = sum_k h[k] x[j + K - k]``, ``j = 0..L-1-K``."""
    k = h.shape[0] - 1
    y = aligned_convolve(x, h, 0, axis)
    index = [slice(None)] * y.ndim
    index[axis] = slice(k, None)
    return y[tuple(index)]


def _overlap_add_full(x: NDArray, h: NDArray) -> NDArray:
    """Overlap-add FFT convolution of real data along the last axis (at least ``L + K`` long).

    All blocks are transformed in one batched real FFT, so the cost is a few passes
    over the data whatever the number of blocks.
    """
    ntaps, length = h.size, x.shape[-1]
    nfft = sp_fft.next_fast_len(OLA_FACTOR * ntaps, real=True)
    block = nfft - ntaps + 1
    nblocks = max(1, -(-length // block))
    lead = x.shape[:-1]
    padded = np.zeros((*lead, nblocks * block))
    padded[..., :length] = x
    spectrum = sp_fft.rfft(padded.reshape((*lead, nblocks, block)), n=nfft, axis=-1)
    spectrum *= sp_fft.rfft(h, n=nfft)
    pieces = sp_fft.irfft(spectrum, n=nfft, axis=-1)
    full = np.zeros((*lead, nblocks + 1, block))
    full[..., :nblocks, :] = pieces[..., :block]
    full[..., 1:, :ntaps - 1] += pieces[..., block:]
    return full.reshape((*lead, (nblocks + 1) * block))
