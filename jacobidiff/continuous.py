"""Frequency response of the continuous Jacobi kernel (SPEC §5), before discretization.

For a causal design, ``y(t) = (-T)^(-n) integral_0^1 Q(tau) x(t - T tau) dtau``, so

    H_c(w) = (-T)^(-n) integral_0^1 Q(tau) e^{-j w T tau} dtau;

a central design is applied ``T/2`` earlier (as its FIR has ``lead = N/2``), which
multiplies this by ``e^{+j w T / 2}``. The response is therefore aligned exactly like
:meth:`jacobidiff.Filter.frequency_response` of the realized filter, and the difference of
the two is the discretization error.

The integral is computed by Gauss–Jacobi quadrature with the kernel's own weight
``(1 - tau)^mu tau^kappa``: the remaining factor ``p(tau) e^{-j w T tau}`` is entire, so
the rule converges exponentially once it has more nodes than about ``w T / 4 +
(n + q) / 2``; the node count is chosen from the largest ``w T`` requested. Relative
accuracy is about ``1e-12`` of ``max |Q|`` (checked against mpmath in the tests).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from . import _validation as check

if TYPE_CHECKING:
    from .designs import _JacobiBase
    from .frequency import FrequencyResponse


@functools.lru_cache(maxsize=64)
def _gauss_jacobi(m: int, mu: float, kappa: float) -> tuple[NDArray[np.float64],
                                                            NDArray[np.float64]]:
    """Nodes ``tau`` on (0, 1) and ``log`` weights for ``integral (1-tau)^mu tau^kappa f``."""
    x, w = special.roots_jacobi(m, mu, kappa)
    tau = (x + 1.0) / 2.0
    logw = np.log(w) - (mu + kappa + 1.0) * math.log(2.0)
    tau.setflags(write=False)
    logw.setflags(write=False)
    return tau, logw


def _node_count(order: int, q: int, omega_t_max: float) -> int:
    half = omega_t_max / 2.0
    m = (order + q) / 2.0 + half / 2.0 + 4.0 * max(half, 1.0) ** (1.0 / 3.0) + 24.0
    return int(min(max(32, math.ceil(m)), 20000))


def _exp_sum(wt: NDArray[np.float64], nodes: NDArray[np.float64],
             coef: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``sum_i coef_i exp(-j wt_k nodes_i)`` for every ``k``.

    On a uniform grid the exponentials of each block of 64 frequencies are obtained from the
    previous block by one complex multiplication (no transcendental calls), which makes 1000
    frequencies cheap even with a few hundred nodes; otherwise they are evaluated directly.
    The sums use ``einsum`` rather than BLAS: many small threaded ``gemv`` calls can stall
    for milliseconds each on a loaded machine.
    """
    out = np.empty(wt.shape, dtype=np.complex128)
    size = wt.size
    step = np.diff(wt)
    uniform = size > 128 and np.ptp(step) <= 1e-9 * max(abs(float(step[0])), 1e-300)
    if not uniform:
        block = max(1, 4_000_000 // max(nodes.size, 1))
        for s in range(0, size, block):
            out[s:s + block] = np.einsum("ij,j->i", np.exp(-1j * np.outer(wt[s:s + block], nodes)),
                                         coef)
        return out
    b = 64
    first = np.exp(-1j * np.outer(wt[:b], nodes))
    rot = np.exp(-1j * (b * float(step[0])) * nodes)
    cur = first
    for s in range(0, size, b):
        m = min(b, size - s)
        out[s:s + m] = np.einsum("ij,j->i", cur[:m], coef)
        cur = cur * rot
        if (s // b) % 8 == 7:  # re-anchor now and then so rounding cannot accumulate
            cur = np.exp(-1j * np.outer(wt[s + b:s + 2 * b], nodes)) if s + b < size else cur
    return out


def window_seconds(design: _JacobiBase, fs: float | None = None) -> float:
    """Window length ``T`` in seconds of ``design`` (``fs`` needed when it was built with N)."""
    if design.T is not None:
        return float(design.T)
    if fs is None:
        raise ValueError(f"the design was given N={design.N} sampling intervals: pass fs (Hz) "
                         "to fix its window length in seconds")
    return design.window(check.real("fs", fs, low=0.0, low_open=True))


def continuous_complex(design: _JacobiBase, f_hz: ArrayLike,
                       fs: float | None = None) -> NDArray[np.complex128]:
    """Complex response ``H_c`` of the continuous kernel at ``f_hz`` (Hz), aligned as applied.

    Parameters
    ----------
    design : CausalJacobi or CentralJacobi
        The design; its window is ``T`` (or ``N / fs``).
    f_hz : array_like
        Frequencies in Hz.
    fs : float, optional
        Only needed for a design given by ``N``.
    """
    from .designs import CentralJacobi

    f = np.asarray(f_hz, dtype=float)
    T = window_seconds(design, fs)
    n = design.order
    spec = design.kernel_spec
    omega_t = 2.0 * np.pi * f.ravel() * T
    m = _node_count(n, design.q, float(np.max(np.abs(omega_t), initial=0.0)))
    tau, logw = _gauss_jacobi(m, float(design.mu), float(design.kappa))
    terms = spec.poly_terms(tau)  # (q + 1, m)
    coef = np.sum(np.exp(spec.log_scale[:, None] + logw[None, :]) * terms, axis=0)
    shift = 0.5 if isinstance(design, CentralJacobi) else 0.0
    out = _exp_sum(omega_t, tau - shift, coef)
    return np.asarray(out.reshape(f.shape) * (-T) ** (-n))


def continuous_response(design: _JacobiBase, f_hz: ArrayLike,
                        fs: float | None = None) -> FrequencyResponse:
    """Continuous-kernel response as a :class:`~jacobidiff.FrequencyResponse` (``fs = inf``).

    ``delay`` is ``T xi`` for a causal design and ``0`` for a central one.

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff import CausalJacobi
    >>> from jacobidiff.continuous import continuous_response
    >>> d = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054)
    >>> r = continuous_response(d, np.array([0.1, 1.0]))
    >>> bool(np.allclose(r.normalized_amplitude, 1.0, atol=1e-3))
    True
    """
    from .designs import CausalJacobi
    from .frequency import FrequencyResponse

    f = np.asarray(f_hz, dtype=float)
    T = window_seconds(design, fs)
    delay = T * design.xi_value if isinstance(design, CausalJacobi) else 0.0
    label = f"continuous {type(design).__name__} n={design.order} κ={design.kappa:g} " \
            f"μ={design.mu:g} q={design.q} T={T:g}s"
    return FrequencyResponse(f_hz=f, complex=continuous_complex(design, f, fs), fs=math.inf,
                             order=design.order, delay=delay, label=label)


def continuous_cutoff(design: _JacobiBase, fs: float | None = None) -> float:
    """``-3dB`` cutoff in Hz of the continuous kernel (``A(0+) = 1`` exactly).

    The continuous cutoff scales as ``1/T``: it is ``c / T`` with ``c`` depending on
    ``(n, kappa, mu, q, xi)`` only.
    """
    from scipy import optimize

    T = window_seconds(design, fs)
    level = 1.0 / math.sqrt(2.0)
    n = design.order

    def a(f: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(np.abs(continuous_complex(design, f, fs)) / (2 * np.pi * f) ** n)

    top = 4.0
    while True:  # expanding search: most designs cut off below ~5 / T
        grid = np.geomspace(top / 400.0, top, 96) / T
        vals = a(grid)
        below = np.flatnonzero(vals < level)
        if below.size and below[0] > 0:
            break
        if below.size and below[0] == 0:
            raise ValueError("the continuous kernel is below -3 dB at the lowest frequency")
        if top > 1e4:
            raise ValueError("no -3 dB point of the continuous kernel found below 1e4 / T Hz")
        top *= 8.0
    i = int(below[0])
    return float(optimize.brentq(lambda x: float(a(np.array([x]))[0] - level),
                                 float(grid[i - 1]), float(grid[i]), rtol=1e-12))
