"""Design objects of the Jacobi differentiators (SPEC §2–§3).

Window orientation: ``tau = 0`` is the newest sample of the window and ``tau = 1`` the
oldest; **``kappa`` weights the newest end, ``mu`` the oldest end**. For the central
differentiator, ``kappa`` weights the future end and ``mu`` the past end.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from .discretization import (
    RULES,
    KernelSpec,
    WeightedFit,
    fit_weights,
    newton_cotes_weights,
    product_integration_taps,
    tap_positions,
)
from .filters import FIRFilter
from .moments import exactness_degree
from .polynomials import jacobi_table, log_kernel_constant, shifted_jacobi, shifted_jacobi_roots

Rule = Literal["trapezoidal", "midpoint", "simpson", "product", "exact"]

#: Relative tolerance for ``T * fs`` to count as a whole number of sampling intervals.
GRID_TOL = 1e-9


@functools.lru_cache(maxsize=1024)
def optimal_xi(order: int, kappa: float, mu: float, q: int) -> float:
    """Smallest root on (0, 1) of ``P_(q+1)^(mu+n, kappa+n)``: the delay ratio of highest exactness.

    At this ``xi`` the causal differentiator is exact up to degree ``n + q + 1``.

    Notes
    -----
    The delays printed in the source (e.g. 0.0189 s for ``n = 2, kappa = mu = 2,
    T = 0.054 s``, called "q = 2" there) are ``T`` times the smallest root of
    ``P_q`` rather than ``P_(q+1)``: they are this function's value for ``q - 1``.
    """
    return float(shifted_jacobi_roots(q + 1, mu + order, kappa + order)[0])


def _window_intervals(T: float | None, N: int | None, fs: float,
                      max_taps: int = check.MAX_TAPS) -> int:
    if N is not None:
        return N
    assert T is not None
    try:
        return check.whole_intervals("T", T, fs, tol=GRID_TOL, max_taps=max_taps)
    except ValueError as exc:
        raise ValueError(f"{exc}, or pass N") from None


@dataclass(frozen=True)
class _JacobiBase:
    order: int
    kappa: float
    mu: float
    q: int
    T: float | None = None
    N: int | None = None
    max_taps: int = field(default=check.MAX_TAPS, kw_only=True, compare=False, repr=False)

    def _validate_common(self) -> None:
        object.__setattr__(self, "order",
                           check.integer("order", self.order, low=0, high=check.MAX_ORDER))
        object.__setattr__(self, "kappa", check.exponent("kappa", self.kappa))
        object.__setattr__(self, "mu", check.exponent("mu", self.mu))
        object.__setattr__(self, "q", check.integer("q", self.q, low=0, high=check.MAX_Q))
        object.__setattr__(self, "max_taps", check.tap_limit(self.max_taps))
        if (self.T is None) == (self.N is None):
            raise ValueError(f"give exactly one of T (seconds) and N (sampling intervals); "
                             f"got T={self.T!r}, N={self.N!r}")
        if self.T is not None:
            object.__setattr__(self, "T", check.real("T", self.T, low=0.0, low_open=True))
        else:
            object.__setattr__(self, "N",
                               check.interval_count("N", self.N, max_taps=self.max_taps))

    # --- continuous kernel -----------------------------------------------------------
    @property
    def _xi_value(self) -> float:  # pragma: no cover - overridden
        raise NotImplementedError

    @cached_property
    def kernel_spec(self) -> KernelSpec:
        """The continuous kernel ``Q(tau)`` of SPEC (3.6)–(3.8) in window coordinates."""
        n, q, mu, kappa = self.order, self.q, self.mu, self.kappa
        xi = self._xi_value
        log_c = np.array([log_kernel_constant(n, i, mu, kappa) for i in range(q + 1)])
        coeff = np.array([shifted_jacobi(i, mu + n, kappa + n, xi) for i in range(q + 1)])

        def terms(tau: NDArray[np.float64]) -> NDArray[np.float64]:
            table = jacobi_table(n + q, mu, kappa, 2.0 * tau - 1.0)
            return np.asarray(coeff.reshape((-1,) + (1,) * tau.ndim) * table[n:])

        return KernelSpec(kappa=kappa, mu=mu, log_scale=log_c, poly_terms=terms)

    def kernel(self, tau: ArrayLike) -> NDArray[np.float64]:
        """Continuous kernel ``Q(tau)``, ``tau in [0, 1]`` (0 = newest end of the window).

        The estimate is ``(-T)^(-n) integral_0^1 Q(tau) x(t_0 - T tau) dtau``.
        """
        return self.kernel_spec(np.asarray(tau, dtype=float))

    @property
    def exactness_degree(self) -> int:
        """Largest polynomial degree the continuous estimator reproduces exactly."""
        n, q = self.order, self.q
        xi = self._xi_value
        if isinstance(self, CausalJacobi) and self.xi == "optimal":
            return n + q + 1
        root = shifted_jacobi_roots(q + 1, self.mu + n, self.kappa + n)
        return n + q + 1 if np.any(np.abs(root - xi) <= 1e-12) else n + q

    def n_intervals(self, fs: float) -> int:
        """Window length in sampling intervals at ``fs`` (``T * fs``, checked to be whole)."""
        fs = check.sampling_rate(fs)
        return _window_intervals(self.T, self.N, fs, self.max_taps)

    def window(self, fs: float) -> float:
        """Window length ``T`` in seconds at ``fs``."""
        return self.n_intervals(fs) / fs

    # --- realization -------------------------------------------------------------------
    def _realize(self, fs: float, rule: str, lead: int, label: str) -> FIRFilter:
        fs = check.sampling_rate(fs)
        rule = check.choice("rule", rule, RULES)
        check.sampling_rate(fs, order=self.order)
        n_int = self.n_intervals(fs)
        degree = self.exactness_degree
        ntaps = n_int if rule == "midpoint" else n_int + 1
        if ntaps < degree + 1:
            need = degree + (1 if rule == "midpoint" else 0)
            raise ValueError(
                f"window too short for exactness degree {degree}: N={n_int} sampling intervals "
                f"at fs={fs:g} Hz gives {ntaps} taps with rule {rule!r}; need N >= {need} "
                f"(T >= {need / fs:g} s)")
        if rule in ("trapezoidal", "simpson") and (self.kappa < 0 or self.mu < 0):
            raise ValueError(
                f"rule {rule!r} samples the kernel at the window ends, where the weight is "
                f"singular for kappa={self.kappa:g}, mu={self.mu:g} (< 0); use rule='product' "
                "or rule='exact'")
        if rule == "simpson" and n_int % 2:
            raise ValueError(f"rule 'simpson' needs an even N, got N={n_int}")
        T = n_int / fs
        xi = self._xi_value
        scale = (-T) ** (-self.order)
        positions = tap_positions(n_int, rule)
        mu, kappa, order = self.mu, self.kappa, self.order
        lag = xi * n_int - (0.5 if rule == "midpoint" else 0.0)

        realized: int | None
        if rule == "exact":
            fit = WeightedFit(fit_weights(positions, 0.5 / n_int, mu, kappa), order, degree, fs)
            taps = fit.taps(np.array([lag]))[0]
            realized = degree
        else:
            if rule == "product":
                taps = scale * product_integration_taps(self.kernel_spec, n_int)
            else:
                taps = scale * newton_cotes_weights(n_int, rule) * self.kernel(positions)
            realized = exactness_degree(taps, fs, order, lag, max_degree=degree + 1)
        # Boundary estimates use uniform weights (the Legendre member of the family, as
        # savgol_filter's "interp" edges): the kernel's own weight nearly vanishes at the
        # window ends, where a shifted evaluation point then amplifies noise enormously.
        edge = WeightedFit(np.ones(taps.size), order, degree, fs)
        return FIRFilter(taps, fs, order, (lag - lead) / fs, lead=lead, exactness_degree=realized,
                         edge_fit=edge, label=label, design=self)


@dataclass(frozen=True)
class CausalJacobi(_JacobiBase):
    """Causal Jacobi differentiator (SPEC §2): estimates ``x^(n)(t - T xi)`` from ``[t - T, t]``.

    Parameters
    ----------
    order : int
        Derivative order ``n``, ``0 <= n <= 20``.
    kappa, mu : float
        Weight exponents in ``(-1, 1000]``, at least ``1e-6`` above ``-1`` (``kappa``
        weights the newest end of the window, ``mu`` the oldest end).
    q : int
        Truncation order ``0 <= q <= 50`` of the Jacobi expansion; the estimator is exact
        on polynomials of degree ``n + q`` (``n + q + 1`` at the optimal ``xi``).
    T : float, optional
        Window length in seconds, finite and ``> 0`` (a whole number of sampling periods
        at realization).
    N : int, optional
        Window length in sampling intervals (instead of ``T``), ``1 <= N < max_taps``.
    xi : "optimal" or float in [0, 1], default "optimal"
        Delay ratio: the estimate refers to ``t - T xi``. ``"optimal"`` is the smallest
        root of ``P_(q+1)^(mu+n, kappa+n)`` (see :func:`optimal_xi`); ``0`` is delay-free
        and noisier.
    max_taps : int, keyword-only, default 10**7
        Largest number of taps ``N + 1`` the design may realize (checked for ``N`` here
        and for ``T * fs`` at realization, before anything is allocated).

    Raises
    ------
    ValueError
        Outside the domain above, naming the parameter, its value and the limit; at
        realization also when ``T * fs`` is not whole or too large, or when the taps'
        scale ``fs**order`` leaves ``1e±150`` (rescale the time unit).

    Examples
    --------
    >>> from jacobidiff import CausalJacobi
    >>> d = CausalJacobi(order=2, kappa=2.0, mu=2.0, q=1, T=0.054, xi="optimal")
    >>> f = d.fir(fs=1000.0, rule="trapezoidal")
    >>> f.taps.size, round(f.delay, 4)
    (55, 0.0189)
    """

    xi: float | Literal["optimal"] = "optimal"

    def __post_init__(self) -> None:
        self._validate_common()
        if isinstance(self.xi, str):
            check.choice("xi", self.xi, ("optimal",))
        else:
            object.__setattr__(self, "xi", check.real("xi", self.xi, low=0.0, high=1.0))

    @property
    def _xi_value(self) -> float:
        if self.xi == "optimal":
            return optimal_xi(self.order, self.kappa, self.mu, self.q)
        return float(self.xi)

    @property
    def xi_value(self) -> float:
        """The delay ratio ``xi`` as a number."""
        return self._xi_value

    def delay(self, fs: float | None = None) -> float:
        """Delay ``T xi`` in seconds of the continuous estimator (``fs`` needed if built with N)."""
        if self.T is not None:
            return self.T * self._xi_value
        if fs is None:
            raise ValueError("this design was given N (samples): pass fs to get the delay")
        return self.window(fs) * self._xi_value

    def fir(self, fs: float, rule: Rule = "trapezoidal") -> FIRFilter:
        """Realize the differentiator as FIR taps at ``fs`` Hz.

        Parameters
        ----------
        fs : float
            Sampling rate in Hz, finite and ``> 0``, with ``|order * log10(fs)| <= 150``;
            ``T * fs`` must be a whole number below ``max_taps``.
        rule : {"trapezoidal", "midpoint", "simpson", "product", "exact"}
            ``"trapezoidal"`` (source's choice), ``"simpson"`` (even N), ``"midpoint"``
            (N taps, delay reduced by half a sample), ``"product"`` (exact integration of
            the weight against the piecewise-linear interpolant: finite for singular
            weights), ``"exact"`` (taps satisfying the discrete moment conditions up to the
            exactness degree: the weighted polynomial fit with the kernel's weight).

        Returns
        -------
        FIRFilter
            Causal filter; ``delay = T xi`` (minus ``Ts/2`` for ``"midpoint"``).
        """
        fs = check.sampling_rate(fs)
        xi_txt = f"xi={self._xi_value:.4g}"
        label = (f"causal Jacobi n={self.order} κ={self.kappa:g} μ={self.mu:g} q={self.q} "
                 f"T={self.window(fs):g}s {xi_txt} ({rule})")
        return self._realize(fs, rule, lead=0, label=label)


@dataclass(frozen=True)
class CentralJacobi(_JacobiBase):
    """Central (off-line) Jacobi differentiator (SPEC §3): ``x^(n)(t)`` from ``[t - T/2, t + T/2]``.

    The causal kernel with ``xi = 1/2`` applied to the window shifted by ``T/2`` (the
    ``q``-th order projection of ``x^(n)`` with weight ``(1-s)^(kappa+n) (1+s)^(mu+n)``
    on ``s in [-1, 1]``, evaluated at ``s = 0``). ``kappa`` weights the future end,
    ``mu`` the past end. Exact on degree ``n + q``, and ``n + q + 1`` when ``1/2`` is a
    root of ``P_(q+1)^(mu+n, kappa+n)`` (e.g. ``kappa = mu`` with even ``q``).

    Parameters
    ----------
    order, kappa, mu, q, T, N, max_taps
        As for :class:`CausalJacobi` (same domain); the window (``T`` or ``N``
        intervals) must hold an even number of sampling intervals so that ``t`` is a
        sample.

    Examples
    --------
    >>> from jacobidiff import CentralJacobi
    >>> c = CentralJacobi(order=1, kappa=2.0, mu=2.0, q=2, T=0.2).fir(fs=1000.0, rule="exact")
    >>> c.delay, c.lead, c.exactness_degree
    (0.0, 100, 4)
    """

    def __post_init__(self) -> None:
        self._validate_common()

    @property
    def _xi_value(self) -> float:
        return 0.5

    def fir(self, fs: float, rule: Rule = "trapezoidal") -> FIRFilter:
        """Realize at ``fs`` Hz; the filter has ``lead = N/2`` future samples and zero delay.

        See :meth:`CausalJacobi.fir` for the rules (``"midpoint"`` is not offered: its
        taps sit between samples, so the centre would not be a sample).
        """
        fs = check.sampling_rate(fs)
        n_int = self.n_intervals(fs)
        if n_int % 2:
            raise ValueError(f"a central differentiator needs an even number of sampling "
                             f"intervals in its window, got N={n_int} (T={n_int / fs:g} s)")
        if rule == "midpoint":
            raise ValueError("rule 'midpoint' is not available for central differentiators; "
                             "use 'trapezoidal', 'simpson', 'product' or 'exact'")
        label = (f"central Jacobi n={self.order} κ={self.kappa:g} μ={self.mu:g} q={self.q} "
                 f"T={n_int / fs:g}s ({rule})")
        return self._realize(fs, rule, lead=n_int // 2, label=label)

    @property
    def delay(self) -> float:
        """Always ``0.0`` s: the estimate refers to the centre of the window."""
        return 0.0
