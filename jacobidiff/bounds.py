"""Error bounds of differentiators realized as taps, and their continuous counterparts (SPEC §6).

Let ``d`` be the exactness degree of the taps ``h`` and ``u_k = (lag - k) Ts`` the time of
tap ``k`` relative to the estimated instant (``lag`` samples before the newest sample,
``lag = lead + delay * fs``). The error of the estimate of ``x^(n)(t - delay)`` splits into

* noise, for ``|w| <= delta``: ``|e| <= delta * sum_k |h_k|`` (``noise_l1``);
* white noise of standard deviation ``sigma``: ``std(e) = sigma * sqrt(sum_k h_k^2)``
  (``noise_l2``);
* truncation, for ``|x^(d+1)| <= M`` on the window:
  ``|e| <= M / (d+1)! * sum_k |h_k| |u_k|^(d+1)`` (Taylor's theorem with the Lagrange
  remainder around the estimated instant; exact moments cancel every lower term).

All three are true inequalities for the realized taps (the property tests check them).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from . import _validation as check
from ._extensions import register_filter_extension

if TYPE_CHECKING:
    from .designs import _JacobiBase
    from .filters import Filter, FIRFilter


@dataclass(frozen=True)
class ErrorBounds:
    """Noise, truncation and delay figures of a filter realized as taps.

    Attributes
    ----------
    noise_l1 : float
        ``sum_k |h_k|`` (units ``s^-n``): worst-case gain of bounded noise.
    noise_l2 : float
        ``sqrt(sum_k h_k^2)``: standard-deviation gain of white noise.
    delay : float
        Seconds between an output's time stamp and the instant it estimates.
    exactness_degree : int
        Largest polynomial degree ``d`` reproduced exactly (``-1``: none).
    order : int
        Derivative order ``n``.
    fs : float
        Sampling rate in Hz.
    """

    noise_l1: float
    noise_l2: float
    delay: float
    exactness_degree: int
    order: int
    fs: float
    _taps: NDArray[np.float64] = field(repr=False)
    _u: NDArray[np.float64] = field(repr=False)
    _filter: FIRFilter = field(repr=False)

    def bounded_noise(self, delta: float) -> float:
        """Bound of ``|error|`` for noise with ``|w_k| <= delta``: ``delta * noise_l1``."""
        return check.real("delta", delta, low=0.0) * self.noise_l1

    def white_noise_std(self, sigma: float) -> float:
        """Error standard deviation for white noise of std ``sigma``: ``sigma * noise_l2``."""
        return check.real("sigma", sigma, low=0.0) * self.noise_l2

    def truncation_moment(self) -> float:
        """``sum_k |h_k| |u_k|^(d+1) / (d+1)!`` (units ``s^(d+1-n)``)."""
        d = self.exactness_degree
        weighted = np.abs(self._taps) * np.abs(self._u) ** (d + 1)
        return float(np.sum(weighted) / math.factorial(d + 1))

    def truncation(self, M: float) -> float:
        """Bound of the truncation error when ``|x^(d+1)| <= M`` on the window.

        Parameters
        ----------
        M : float
            Bound of the ``(d+1)``-th derivative of the signal (``d`` =
            :attr:`exactness_degree`), in signal units per ``s^(d+1)``.
        """
        if self.exactness_degree < self.order:
            raise ValueError(f"the taps are not exact up to the derivative order (degree "
                             f"{self.exactness_degree} < n={self.order}): no truncation bound")
        return check.real("M", M, low=0.0) * self.truncation_moment()

    def total(self, M: float, delta: float) -> float:
        """``truncation(M) + bounded_noise(delta)``: bound of the whole error."""
        return self.truncation(M) + self.bounded_noise(delta)

    def discretization_error(self, design: _JacobiBase, f_max: float) -> float:
        """Discretization error of these taps against ``design``'s continuous kernel.

        See :func:`discretization_error` (normalized-amplitude units, band ``(0, f_max]``).
        """
        return discretization_error(design, self._filter, f_max)

    def bias(self, f_max: float, delay: float | None = None) -> float:
        """Worst-case bias over ``[0, f_max]`` Hz: ``max |H(w) - (j w)^n e^{-j w d}|``.

        The maximum of ``|H - ideal|`` on a grid of 2049 points refined by a bounded scalar
        search around the best point; for a unit sinusoid of any frequency in the band, it
        bounds the amplitude of the error.
        """
        return worst_case_bias(self._filter, f_max, delay)


def _tap_times(filt: FIRFilter) -> NDArray[np.float64]:
    return np.asarray((filt.lag_samples - np.arange(filt.ntaps)) / filt.fs)


def error_bounds(filt: Filter) -> ErrorBounds:
    """Noise gains, truncation bound, delay and exactness of an FIR filter.

    Parameters
    ----------
    filt : FIRFilter
        A filter with real taps (every Jacobi design, FIR comparator and Savitzky–Golay
        filter). IIR comparators have no finite taps: a ``TypeError`` is raised.

    Returns
    -------
    ErrorBounds

    Examples
    --------
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(order=1, kappa=1.0, mu=1.0, q=1, T=0.05).fir(1000.0, rule="exact")
    >>> b = f.error_bounds()
    >>> b.exactness_degree, round(b.delay, 4)
    (3, 0.0156)
    """
    from .filters import FIRFilter

    if not isinstance(filt, FIRFilter):
        raise TypeError(f"error bounds need FIR taps; {filt.name} ({type(filt).__name__}) is not "
                        "an FIRFilter")
    if np.iscomplexobj(filt.taps):
        raise TypeError(f"error bounds need real taps; {filt.name} has complex taps")
    h = np.asarray(filt.taps, dtype=float)
    degree = filt.exactness_degree
    if degree is None:  # pragma: no cover - FIRFilter always computes it for real taps
        degree = -1
    return ErrorBounds(noise_l1=float(np.sum(np.abs(h))), noise_l2=float(np.sqrt(np.sum(h * h))),
                       delay=filt.delay, exactness_degree=int(degree), order=filt.order,
                       fs=filt.fs, _taps=h, _u=_tap_times(filt), _filter=filt)


def worst_case_bias(filt: Filter, f_max: float, delay: float | None = None) -> float:
    """``max_{0 <= f <= f_max} |H(f) - (j 2 pi f)^n e^{-j 2 pi f d}|`` (``d`` = filter delay)."""
    from scipy import optimize

    f_max = check.real("f_max", f_max, low=0.0, low_open=True)
    d = filt.delay if delay is None else check.real("delay", delay)
    n = filt.order

    def err(f: NDArray[np.float64]) -> NDArray[np.float64]:
        w = 2.0 * np.pi * f
        return np.asarray(np.abs(filt.response(f) - (1j * w) ** n * np.exp(-1j * w * d)))

    grid = np.linspace(0.0, f_max, 2049)
    vals = err(grid)
    i = int(np.argmax(vals))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = optimize.minimize_scalar(lambda x: -float(err(np.array([x]))[0]), bounds=(lo, hi),
                                   method="bounded", options={"xatol": 1e-10 * max(f_max, 1.0)})
    return float(max(vals[i], -res.fun))


@dataclass(frozen=True)
class ContinuousBounds:
    """Continuous-time counterparts of :class:`ErrorBounds` for a Jacobi design.

    Attributes
    ----------
    T : float
        Window length in seconds.
    noise_l1 : float
        ``T^(-n) integral_0^1 |Q(tau)| dtau``: bounded-noise gain of the continuous
        estimator (limit of ``sum |h_k|`` as the sampling rate grows).
    q_l2 : float
        ``T^(-n) sqrt(integral_0^1 Q^2 dtau)`` (``inf`` when ``kappa`` or ``mu <= -1/2``):
        white noise of std ``sigma`` sampled at ``fs`` gives an error std close to
        ``sigma * q_l2 / sqrt(T fs)``.
    truncation_moment : float
        ``T^(d+1-n) / (d+1)! integral_0^1 |Q(tau)| |xi - tau|^(d+1) dtau``, ``d`` the
        continuous exactness degree: ``M`` times this bounds the truncation error.
    delay : float
        ``T xi`` (``0`` for central designs, whose window is centred on the estimate).
    exactness_degree : int
        Continuous exactness degree ``d``.
    """

    T: float
    noise_l1: float
    q_l2: float
    truncation_moment: float
    delay: float
    exactness_degree: int

    def white_noise_std(self, sigma: float, fs: float) -> float:
        """Approximate error std for white noise of std ``sigma`` sampled at ``fs`` Hz."""
        fs = check.real("fs", fs, low=0.0, low_open=True)
        return check.real("sigma", sigma, low=0.0) * self.q_l2 / math.sqrt(self.T * fs)

    def truncation(self, M: float) -> float:
        """Bound of the continuous truncation error when ``|x^(d+1)| <= M``."""
        return check.real("M", M, low=0.0) * self.truncation_moment


def _kernel_roots(design: _JacobiBase) -> NDArray[np.float64]:
    """Sign changes of ``Q`` on (0, 1) (roots of its polynomial part), ascending."""
    from scipy import optimize

    grid = np.linspace(0.0, 1.0, 4097)[1:-1]
    vals = design.kernel(grid)
    s = np.sign(vals)
    idx = np.flatnonzero(s[:-1] * s[1:] < 0)
    roots = [optimize.brentq(lambda t: float(design.kernel(np.array(t))), grid[i], grid[i + 1],
                             xtol=1e-15) for i in idx]
    return np.array(roots)


def _piecewise_quad(fun: Callable[[float], float], breaks: NDArray[np.float64]) -> float:
    from scipy import integrate

    pts = np.concatenate([[0.0], breaks, [1.0]])
    total = 0.0
    for a, b in itertools.pairwise(pts):
        val, _ = integrate.quad(fun, a, b, limit=200, epsabs=0.0, epsrel=1e-11)
        total += val
    return total


def continuous_bounds(design: _JacobiBase, fs: float | None = None) -> ContinuousBounds:
    """Continuous counterparts of the bounds (integrals of ``|Q|``) for a Jacobi design.

    Parameters
    ----------
    design : CausalJacobi or CentralJacobi
    fs : float, optional
        Needed only for a design given by ``N`` (fixes ``T`` in seconds).
    """
    from .continuous import window_seconds
    from .designs import CausalJacobi

    T = window_seconds(design, fs)
    n = design.order
    xi = design.xi_value if isinstance(design, CausalJacobi) else 0.5
    d = design.exactness_degree
    roots = _kernel_roots(design)

    def absq(t: float) -> float:
        return abs(float(design.kernel(np.array(t))))

    l1 = _piecewise_quad(absq, roots)
    if min(design.kappa, design.mu) <= -0.5:
        l2 = math.inf
    else:
        l2 = math.sqrt(_piecewise_quad(lambda t: float(design.kernel(np.array(t))) ** 2, roots))
    trunc = _piecewise_quad(lambda t: absq(t) * abs(xi - t) ** (d + 1),
                            np.sort(np.concatenate([roots, [xi]])))
    delay = T * xi if isinstance(design, CausalJacobi) else 0.0
    return ContinuousBounds(T=T, noise_l1=l1 / T ** n, q_l2=l2 / T ** n,
                            truncation_moment=trunc * T ** (d + 1 - n) / math.factorial(d + 1),
                            delay=delay, exactness_degree=d)


def discretization_error(design: _JacobiBase, filt: Filter, f_max: float) -> float:
    """``max_{0 < f <= f_max} |H_discrete - H_continuous| / |w|^n``: in normalized-amplitude units.

    Both responses are aligned as applied (see :mod:`jacobidiff.continuous`), so this is
    the error the quadrature rule adds to the continuous estimator, relative to the
    ideal gain ``|w|^n``, on 2048 points of ``(0, f_max]``.
    """
    from .continuous import continuous_complex

    f_max = check.real("f_max", f_max, low=0.0, low_open=True)
    f = np.linspace(f_max / 2048, f_max, 2048)
    hc = continuous_complex(design, f, filt.fs)
    hd = filt.response(f)
    return float(np.max(np.abs(hd - hc) / (2 * np.pi * f) ** filt.order))


register_filter_extension("error_bounds", error_bounds)
