"""Banks of modulating functions: matrices of window integrals for identification.

``Bank.integrals`` returns ``M[w, j, ...] = integral_{t_a}^{t_b} g_j^(d)(t - t_a) x(t) dt``
(quadrature on the samples) for many functions ``g_j`` and many windows ``[t_a, t_b]`` at
once, by convolution (sliding windows) or by vectorized gathers (given intervals).
The time origin of every ``g_j`` is the start ``t_a`` of its window (the oldest sample).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as sfft

from jacobidiff import _validation as check

from .base import GRID_TOL, RULES, ModulatingFunction, Rule, quadrature_weights, window_intervals
from .jmf import NormalizedJMF

#: Up to this many taps the sliding integrals are computed by direct (BLAS) products of
#: the window matrix with the sampled functions; above, by FFT convolution.
DIRECT_MAX_TAPS = 160

#: Largest sliding-window step in samples (window starts stay within int64).
MAX_STEP = 2**40

#: Elements of a gathered window block processed at once (bounds memory, not a loop over
#: windows: each block holds many thousands of windows).
_BLOCK_ELEMENTS = 2_000_000


class Bank:
    """An ordered collection of modulating functions applied together to signals.

    Parameters
    ----------
    functions : iterable of ModulatingFunction
        At least one; each keeps its own window ``T`` (seconds).

    Examples
    --------
    >>> import numpy as np
    >>> from modfunc import Bank, JMF, SMF
    >>> bank = Bank([JMF(3, 3, T=0.1), SMF(4, T=0.1)])
    >>> x = np.ones(1001)                          # 1 s at 1 kHz
    >>> M = bank.integrals(x, fs=1000.0)           # sliding windows, every sample
    >>> M.shape
    (901, 2)
    """

    def __init__(self, functions: Iterable[ModulatingFunction]) -> None:
        fns = tuple(functions)
        if not fns:
            raise ValueError("a Bank needs at least one modulating function, got none")
        for i, fn in enumerate(fns):
            if not isinstance(fn, ModulatingFunction):
                raise TypeError(f"functions[{i}] must be a ModulatingFunction, got "
                                f"{type(fn).__name__}")
        self._functions = fns

    # --- construction -----------------------------------------------------------------
    @classmethod
    def normalized_jmf(cls, T: float, l: Iterable[int] = range(10, 21),  # noqa: E741
                       k: Iterable[int] = (0, 1, 2)) -> Bank:
        """The source's (2.9) bank: ``NormalizedJMF(l, k, T)`` for every ``l`` then ``k``.

        The default (``l = 10 .. 20``, ``k = 0, 1, 2``) has 33 functions ordered
        ``(l=10,k=0), (l=10,k=1), (l=10,k=2), (l=11,k=0), ...``.
        """
        ks = tuple(k)
        return cls(NormalizedJMF(li, ki, T) for li in l for ki in ks)

    # --- container protocol -------------------------------------------------------------
    @property
    def functions(self) -> tuple[ModulatingFunction, ...]:
        """The functions, in column order of :meth:`integrals`."""
        return self._functions

    def __len__(self) -> int:
        return len(self._functions)

    def __iter__(self) -> Iterator[ModulatingFunction]:
        return iter(self._functions)

    def __getitem__(self, index: int) -> ModulatingFunction:
        return self._functions[index]

    def __repr__(self) -> str:
        return f"Bank([{', '.join(fn.label for fn in self._functions)}])"

    @property
    def order(self) -> int:
        """Smallest modulating order in the bank (highest usable ``derivative``)."""
        return min(fn.order for fn in self._functions)

    @property
    def T(self) -> float | None:
        """Common window length in seconds, or ``None`` if the functions differ."""
        first = self._functions[0].T
        return first if all(fn.T == first for fn in self._functions) else None

    def with_window(self, T: float) -> Bank:
        """The same functions (shape parameters) on a common window of ``T`` seconds."""
        return Bank(fn.with_window(T) for fn in self._functions)

    @property
    def is_complex(self) -> bool:
        """Whether any function is complex valued."""
        return any(fn.is_complex for fn in self._functions)

    # --- sampled functions --------------------------------------------------------------
    def weights(self, fs: float, derivative: int = 0, rule: Rule = "trapezoidal") -> NDArray[Any]:
        """Quadrature-weighted samples ``W[j, m] = c_m T g_j^(d)(m / fs)``, oldest sample first.

        All functions must share one window (see :meth:`integrals`). Shape
        ``(n_functions, N + 1)``.
        """
        T = self._common_window()
        return self._weights(T, fs, derivative, rule)

    def _weights(self, T: float, fs: float, derivative: int, rule: str) -> NDArray[Any]:
        rows = [fn.with_window(T).samples(derivative, fs, rule)  # type: ignore[arg-type]
                for fn in self._functions]
        return np.asarray(np.stack(rows))

    def _common_window(self) -> float:
        T = self.T
        if T is None:
            windows = sorted({fn.T for fn in self._functions})
            raise ValueError(f"sliding windows need one common window T for all functions; "
                             f"got T values {windows} s (use intervals=..., or "
                             "bank.with_window(T))")
        return T

    # --- sliding windows ----------------------------------------------------------------
    def n_windows(self, n_samples: int, fs: float, *, step: int = 1) -> int:
        """Number of complete sliding windows over ``n_samples`` samples."""
        n_samples = check.integer("n_samples", n_samples, low=0)
        step = check.integer("step", step, low=1, high=MAX_STEP)
        fs = check.sampling_rate(fs)
        n_int = window_intervals(self._common_window(), fs)
        return 0 if n_samples < n_int + 1 else (n_samples - 1 - n_int) // step + 1

    def window_starts(self, n_samples: int, fs: float, *, step: int = 1) -> NDArray[np.float64]:
        """Start times ``t_a = w * step / fs`` (s; first sample at ``t = 0``) of sliding windows.

        Row ``w`` of ``integrals(x, fs, step=step)`` integrates over
        ``[t_a, t_a + T]``, i.e. samples ``w * step .. w * step + N``.
        """
        count = self.n_windows(n_samples, fs, step=step)
        return np.asarray(np.arange(count) * (step / fs), dtype=np.float64)

    def integrals(self, x: ArrayLike, fs: float, derivative: int = 0, *, step: int = 1,
                  intervals: ArrayLike | None = None, rule: Rule = "trapezoidal",
                  axis: int = 0) -> NDArray[Any]:
        """Window integrals of every function's ``derivative``-th derivative against ``x``.

        Parameters
        ----------
        x : array_like
            Samples at ``fs`` Hz, time along ``axis``, first sample at ``t = 0``. Other axes
            (several signals, products of signals, ...) are carried through.
        fs : float
            Sampling rate in Hz.
        derivative : int, default 0
            Order ``d`` of the derivative of each ``g_j`` used, ``0 <= d <= order`` of every
            function (order reduction ``integral g x^(d) = (-1)^d integral g^(d) x``).
        step : int, default 1
            Sliding mode: samples between consecutive window starts.
        intervals : array_like of shape (m, 2), optional
            Interval mode: rows ``[t_a, t_b]`` in seconds, on the sample grid (``t * fs``
            whole to 1e-9 relative), ``0 <= t_a < t_b <= (len - 1) / fs``. Each function is
            rescaled to each interval, ``fn.with_window(t_b - t_a)`` (same shape parameters).
        rule : {"trapezoidal", "simpson", "exact"}, default "trapezoidal"
            Quadrature on the samples (``"simpson"``: even sample count per window).
        axis : int, default 0
            Time axis of ``x``.

        Returns
        -------
        ndarray
            Shape ``(n_windows or m, n_functions) + x.shape without axis``;
            ``M[w, j, ...] = integral_{t_a}^{t_b} g_j^(d)(t - t_a) x(t) dt``.
            Sliding mode: ``t_a = w * step / fs`` (:meth:`window_starts`) and
            ``t_b = t_a + T``; all functions must share ``T`` (else ``ValueError``).
            Complex if a function (FMF) or ``x`` is complex.

        Notes
        -----
        Sliding windows: one product of the window matrix with the sampled functions
        (``<= DIRECT_MAX_TAPS`` taps) or one FFT convolution of all functions at once.
        Intervals: grouped by length; one vectorized gather and product per distinct length.
        No Python loop over windows, intervals or samples.
        """
        fs = check.sampling_rate(fs)
        rule = check.choice("rule", rule, RULES)  # type: ignore[assignment]
        derivative = check.integer("derivative", derivative, low=0)
        if derivative > self.order:
            raise ValueError(f"derivative={derivative} exceeds the smallest modulating order "
                             f"K={self.order} in the bank; need 0 <= derivative <= {self.order}")
        arr = check.signal("x", x, axis=axis)
        rest = arr.shape[:axis % arr.ndim] + arr.shape[axis % arr.ndim + 1:]
        x2 = np.moveaxis(arr, axis, 0).reshape(arr.shape[axis], -1)
        if intervals is None:
            step = check.integer("step", step, low=1, high=MAX_STEP)
            out = self._sliding(x2, fs, derivative, step, rule)
        else:
            if step != 1:
                raise ValueError(f"step={step!r} applies to sliding windows only; with "
                                 "intervals=... give the intervals themselves")
            out = self._intervals(x2, fs, derivative, intervals, rule)
        return out.reshape(out.shape[:2] + rest)

    def _sliding(self, x2: NDArray[Any], fs: float, derivative: int, step: int,
                 rule: str) -> NDArray[Any]:
        T = self._common_window()
        n_int = window_intervals(T, fs)
        length, width = x2.shape
        G = self._weights(T, fs, derivative, rule)  # (J, N+1), oldest first
        dtype = np.result_type(x2.dtype, G.dtype)
        if length < n_int + 1:
            return np.empty((0, len(self), width), dtype=dtype)
        n_w = (length - 1 - n_int) // step + 1
        if n_int + 1 <= DIRECT_MAX_TAPS:
            starts = np.arange(n_w) * step
            return _gather_dot(x2, starts, G)
        return _fft_correlate(x2, G, step, n_w)

    def _intervals(self, x2: NDArray[Any], fs: float, derivative: int, intervals: ArrayLike,
                   rule: str) -> NDArray[Any]:
        try:
            iv = np.asarray(intervals, dtype=float)
        except (OverflowError, ValueError, TypeError) as exc:
            raise TypeError(f"intervals must be an (m, 2) array of finite times in s: "
                            f"{exc}") from None
        if iv.ndim != 2 or iv.shape[1] != 2:
            raise ValueError(f"intervals must have shape (m, 2) of [t_a, t_b] rows, got shape "
                             f"{iv.shape}")
        if not np.all(np.isfinite(iv)):
            raise ValueError("intervals must be finite")
        length, width = x2.shape
        scaled = iv * fs
        idx = np.rint(scaled)
        off = np.abs(scaled - idx) > GRID_TOL * np.maximum(np.abs(scaled), 1.0)
        if np.any(off):
            r = int(np.flatnonzero(off.any(axis=1))[0])
            raise ValueError(f"intervals[{r}] = {iv[r].tolist()} s is not on the sample grid at "
                             f"fs={fs!r} Hz (t*fs = {scaled[r].tolist()})")
        a, b = idx[:, 0].astype(np.intp), idx[:, 1].astype(np.intp)
        bad = (a < 0) | (b <= a) | (b > length - 1)
        if np.any(bad):
            r = int(np.flatnonzero(bad)[0])
            raise ValueError(f"intervals[{r}] = {iv[r].tolist()} s must satisfy 0 <= t_a < t_b "
                             f"<= {(length - 1) / fs!r} s (signal of {length} samples at "
                             f"{fs!r} Hz)")
        n = b - a
        if rule == "simpson" and np.any(n % 2):
            r = int(np.flatnonzero(n % 2)[0])
            raise ValueError(f"rule 'simpson' needs an even number of sampling intervals; "
                             f"intervals[{r}] spans {int(n[r])}")
        dtype = np.result_type(x2.dtype, np.complex128 if self.is_complex else np.float64)
        out = np.empty((iv.shape[0], len(self), width), dtype=dtype)
        lengths, inverse = np.unique(n, return_inverse=True)
        weights = self._weights_for_lengths(lengths, fs, derivative, rule)
        for g, G in enumerate(weights):  # one gather per distinct interval length
            sel = np.flatnonzero(inverse == g)
            out[sel] = _gather_dot(x2, a[sel], G)
        return out

    def _weights_for_lengths(self, lengths: NDArray[np.intp], fs: float, derivative: int,
                             rule: str) -> list[NDArray[Any]]:
        """Weights of every function rescaled to windows of ``lengths`` intervals.

        One evaluation per function for all lengths together, using the homogeneity
        ``g_T^(d)(t) = (T / T0)^(p - d) g_T0^(d)(t T0 / T)``: ``W[j, m] = c_m T g_j,T^(d)(m/fs)``.
        """
        if rule == "exact":  # the moment correction depends on each function and length
            return [np.stack([fn.with_window(int(m) / fs).samples(derivative, fs, "exact")
                              for fn in self._functions]) for m in lengths]
        counts = lengths + 1
        u = np.concatenate([np.arange(c) / (c - 1) for c in counts])
        c = np.concatenate([quadrature_weights(int(m), rule) for m in lengths])
        window = np.repeat(lengths / fs, counts)
        rows = []
        for fn in self._functions:
            vals = fn.derivative(derivative, fn.T * u)
            scale = (window / fn.T) ** (fn._homogeneity - derivative)
            rows.append(window * c * scale * vals)
        W = np.stack(rows)
        edges = np.concatenate([[0], np.cumsum(counts)])
        return [W[:, edges[i]:edges[i + 1]] for i in range(lengths.size)]


def _gather_dot(x2: NDArray[Any], starts: NDArray[np.intp], G: NDArray[Any]) -> NDArray[Any]:
    """``out[w, j, r] = sum_m G[j, m] x2[starts[w] + m, r]`` in large vectorized blocks."""
    n_taps = G.shape[1]
    width = x2.shape[1]
    dtype = np.result_type(x2.dtype, G.dtype)
    out = np.empty((starts.size, G.shape[0], width), dtype=dtype)
    block = max(1, _BLOCK_ELEMENTS // (n_taps * width))
    offsets = np.arange(n_taps)
    Gt = G.T
    for s in range(0, starts.size, block):  # blocks of many windows (memory bound only)
        st = starts[s:s + block]
        windows = x2[st[:, None] + offsets]  # (b, n_taps, width)
        prod = np.matmul(np.swapaxes(windows, 1, 2), Gt)  # (b, width, J)
        out[s:s + block] = np.swapaxes(prod, 1, 2)
    return out


def _fft_correlate(x2: NDArray[Any], G: NDArray[Any], step: int, n_w: int) -> NDArray[Any]:
    """Sliding integrals by one FFT convolution of every column with every function."""
    length = x2.shape[0]
    n_taps = G.shape[1]
    nfft = sfft.next_fast_len(length + n_taps - 1, real=True)
    kern = G[:, ::-1]  # correlation = convolution with the reversed samples
    real = not (np.iscomplexobj(x2) or np.iscomplexobj(G))
    if real:
        X = sfft.rfft(x2, nfft, axis=0)  # (F, width)
        H = sfft.rfft(kern, nfft, axis=1)  # (J, F)
        full = sfft.irfft(H[:, :, None] * X[None, :, :], nfft, axis=1)
    else:
        X = sfft.fft(x2, nfft, axis=0)
        H = sfft.fft(kern, nfft, axis=1)
        full = sfft.ifft(H[:, :, None] * X[None, :, :], nfft, axis=1)
    # full[j, n_taps - 1 + i, r] = sum_m G[j, m] x2[i + m, r]
    valid = full[:, n_taps - 1:n_taps - 1 + (n_w - 1) * step + 1:step, :]
    return np.ascontiguousarray(np.transpose(valid, (1, 0, 2)))

