"""Common base of the modulating functions: evaluation, window, and FIR realization.

Conventions (the same for every family)
---------------------------------------
* A modulating function ``g`` lives on its window ``[0, T]`` (seconds). Its time origin
  ``t = 0`` is the **oldest** sample of a data window ``[t_a, t_a + T]``:
  ``g`` is applied as ``g(t - t_a)``.
* ``g`` has modulating order ``K`` when it is ``C^K`` on ``[0, T]`` and
  ``g^(i)(0) = g^(i)(T) = 0`` for ``i = 0 .. K - 1``. Then, for ``k <= K``,
  ``integral_0^T g x^(k) dt = (-1)^k integral_0^T g^(k) x dt``.
* Every family is homogeneous in the window: ``g_T(t) = T^p phi(t / T)`` for a fixed
  shape ``phi`` on ``[0, 1]`` (``p = l1 + l2`` for :class:`~modfunc.JMF`, ``p = 0`` for the
  others), so ``g_T^(k)(t) = T^(p - k) phi^(k)(t / T)``. :meth:`with_window` keeps the
  shape parameters and changes ``T``.

FIR alignment of :meth:`ModulatingFunction.fir`
-----------------------------------------------
The filter of ``g^(k)`` at rate ``fs`` (``T = N / fs``, ``N`` whole) has ``N + 1`` taps

    h[m] = c_m * T * g^(k)(T - m / fs),   m = 0 .. N     (c_m: quadrature weights on [0, 1])

so ``h[0]`` (newest sample, scipy ``lfilter`` order) multiplies ``g^(k)(T)`` and ``h[N]``
(oldest sample) multiplies ``g^(k)(0)``. Its output at sample ``i`` is the quadrature of

    y_i = integral_{t_i - T}^{t_i} g^(k)(t - (t_i - T)) x(t) dt
        = (-1)^k integral_{t_i - T}^{t_i} g(t - (t_i - T)) x^(k)(t) dt       (k <= K),

with **no** sign change and no normalization (``normalized=False``). With
``normalized=True`` the taps are multiplied by ``(-1)^k / integral_0^T g``, so the output is
the ``g``-weighted mean of ``x^(k)`` over the window: an estimator of ``x^(k)`` exact for
polynomials of degree ``k`` and, at the reported delay, ``k + 1`` (continuous integral).

``order`` of the filter is ``k``. ``delay`` is ``T - t_c`` where ``t_c`` is the centroid of
``g``, ``Re(integral t g / integral g)`` (``T/2`` for the symmetric SMF and FMF, and when
``integral g = 0``, as for HMF with ``l > 0``): the instant the weighted mean refers to.
"""

from __future__ import annotations

import abc
import math
from dataclasses import replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check
from jacobidiff.filters import FIRFilter

Rule = Literal["trapezoidal", "simpson", "exact"]
RULES: tuple[str, ...] = ("trapezoidal", "simpson", "exact")

#: Polynomial degree up to which ``rule="exact"`` weights integrate ``g^(k) x`` exactly
#: (capped at ``N - 1`` for a window of ``N`` intervals).
EXACT_DEGREE = 6
_MOMENT_NODES = 96

#: Relative tolerance for ``T * fs`` (or an interval end times ``fs``) to count as whole.
GRID_TOL = 1e-9

#: Largest shape exponent (``l`` of SMF, ``l1``, ``l2`` of JMF, ...): as ``kappa``, ``mu``.
MAX_EXPONENT = check.MAX_EXPONENT
#: Largest integer modulating order of HMF and FMF (``n``, ``K``).
MAX_MODULATING_ORDER = 100
#: Largest derivative ``k`` of ``g`` that is evaluated (the differentiation order).
MAX_DERIVATIVE = check.MAX_ORDER
#: Largest natural log of a value (float64 overflows above ``e^709.78``).
_LOG_FLOAT_MAX = 709.0


def window_intervals(T: float, fs: float, name: str = "T", *,
                     max_taps: int = check.MAX_TAPS) -> int:
    """Number ``N = T * fs`` of sampling intervals in a window, whole, ``>= 1`` and
    ``N + 1 <= max_taps`` (checked before anything is allocated)."""
    return check.whole_intervals(name, T, fs, tol=GRID_TOL, max_taps=max_taps)


def window_length(T: Any) -> float:
    """The window ``T`` in seconds: finite and ``> 0``."""
    return check.real("T", T, low=0.0, low_open=True)


def shape_exponent(name: str, value: Any) -> float:
    """A real shape exponent in ``[0, MAX_EXPONENT]``."""
    return check.real(name, value, low=0.0, high=MAX_EXPONENT)


def _times_power_of_t(values: NDArray[Any], T: float, power: float, what: str) -> NDArray[Any]:
    """``values * T**power`` without intermediate overflow; ``ValueError`` if the
    product itself leaves the float64 range (``inf`` entries of ``values`` stay ``inf``)."""
    log_scale = power * math.log(T)
    mag = np.abs(values)
    finite = np.isfinite(mag)
    peak = float(np.max(mag, where=finite, initial=0.0))
    if peak == 0.0:  # zeros (and infinities) keep their value
        return np.array(values, copy=True)
    top = log_scale + math.log(peak)
    if top >= _LOG_FLOAT_MAX:
        raise ValueError(f"{what} reaches 1e{top / math.log(10):.0f}, beyond the float64 "
                         "range: use a shorter window T (or smaller exponents)")
    if abs(log_scale) < _LOG_FLOAT_MAX:
        return np.asarray(values * T ** power)
    # huge values times a tiny scale or the reverse: combine in log space
    positive = finite & (mag > 0)
    if np.iscomplexobj(values):
        unit = np.exp(1j * np.angle(values))  # values / |values| could overflow
    else:
        unit = np.sign(values)
    log_mag = np.log(np.where(positive, mag, 1.0)) + log_scale
    return np.asarray(np.where(positive, unit * np.exp(np.where(positive, log_mag, 0.0)),
                               values))


def quadrature_weights(n_intervals: int, rule: str) -> NDArray[np.float64]:
    """Weights ``c_m`` (sum 1) of ``integral_0^1 f ≈ sum_m c_m f(m / N)``, ``m = 0 .. N``.

    ``"trapezoidal"``: ``1/N`` inside, ``1/(2N)`` at both ends. ``"simpson"``: composite
    Simpson 1/3 (``N`` even), ``(1, 4, 2, 4, ..., 4, 1) / (3N)``. ``"exact"`` starts from
    the trapezoidal weights (its moment correction needs ``g``: see
    :meth:`ModulatingFunction.samples`).
    """
    check.choice("rule", rule, RULES)
    c = np.ones(n_intervals + 1)
    if rule in ("trapezoidal", "exact"):
        c[[0, -1]] = 0.5
    else:
        if n_intervals % 2:
            raise ValueError(f"rule 'simpson' needs an even number of sampling intervals, "
                             f"got N={n_intervals}")
        c[1:-1:2], c[2:-1:2] = 4.0, 2.0
        c /= 3.0
    return c / n_intervals


class ModulatingFunction(abc.ABC):
    """A function ``g`` on ``[0, T]`` with analytic derivatives of every order.

    Subclasses are frozen dataclasses with a field ``T`` (window length, seconds) and
    implement the dimensionless shape ``phi`` on ``[0, 1]`` (see the module docstring).
    """

    T: float
    #: ``True`` for complex-valued families (FMF).
    is_complex: bool = False

    # --- to implement -------------------------------------------------------------
    @property
    @abc.abstractmethod
    def order(self) -> int:
        """Modulating order ``K`` (see the class docstring for the rule)."""

    @property
    @abc.abstractmethod
    def _homogeneity(self) -> float:
        """``p`` in ``g_T(t) = T^p phi(t / T)``."""

    @abc.abstractmethod
    def _shape_derivative(self, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[Any]:
        """``phi^(k)(u)`` with ``u = t / T`` and ``v = 1 - u = (T - t) / T`` (both given)."""

    @abc.abstractmethod
    def _shape_moments(self) -> tuple[complex, complex]:
        """``(integral_0^1 phi du, integral_0^1 u phi du)`` in closed form."""

    @property
    @abc.abstractmethod
    def label(self) -> str:
        """Short name with the parameters, for plots and tables."""

    # --- evaluation -----------------------------------------------------------------
    def derivative(self, k: int, t: ArrayLike) -> NDArray[Any]:
        """``g^(k)(t)`` for ``t`` in ``[0, T]`` (seconds), in closed form.

        Parameters
        ----------
        k : int
            Derivative order ``k >= 0`` (``0``: ``g`` itself). Orders above :attr:`order`
            are allowed; where ``g^(k)`` is unbounded (a non-integer exponent ``l < k`` at
            a window end) the value is ``inf``.
        t : array_like
            Times in seconds, ``0 <= t <= T`` (``t = 0`` is the oldest end of the window).

        Returns
        -------
        ndarray
            Same shape as ``t``; real (complex for :class:`~modfunc.FMF`). Units:
            ``[g] / s^k``.
        """
        k = check.integer("k", k, low=0, high=MAX_DERIVATIVE)
        tt = np.asarray(t, dtype=float)
        if tt.size and not np.all(np.isfinite(tt)):
            raise ValueError("t must be finite")
        slack = 1e-12 * self.T
        if tt.size and (tt.min() < -slack or tt.max() > self.T + slack):
            raise ValueError(f"t must lie in the window [0, T] = [0, {self.T!r}] s; got values "
                             f"in [{tt.min()!r}, {tt.max()!r}]")
        flat = np.clip(tt, 0.0, self.T).ravel()
        u = flat / self.T
        v = (self.T - flat) / self.T
        shape = self._shape_derivative(k, u, v)
        return _times_power_of_t(shape, self.T, self._homogeneity - k,
                                 f"g^({k}) of {self.label}").reshape(tt.shape)

    def __call__(self, t: ArrayLike) -> NDArray[Any]:
        """``g(t)``; same as ``derivative(0, t)``."""
        return self.derivative(0, t)

    def with_window(self, T: float) -> ModulatingFunction:
        """The same family and shape parameters on a window of ``T`` seconds."""
        return replace(self, T=T)  # type: ignore[type-var]

    # --- integrals ------------------------------------------------------------------
    def integral(self) -> complex | float:
        """``integral_0^T g(t) dt`` in closed form (complex for FMF)."""
        mass, _ = self._shape_moments()
        value = complex(_times_power_of_t(np.array([complex(mass)]), self.T,
                                          self._homogeneity + 1, f"integral of {self.label}")[0])
        return value if self.is_complex else float(np.real(value))

    @property
    def centroid(self) -> float:
        """Centroid ``Re(integral t g / integral g)`` in s from t = 0.

        ``T/2`` when ``integral g = 0``, and when the ratio falls outside the window: then
        ``integral g`` is a tiny remainder of a cancelling sum (HMF with large ``n``: the
        values reach ``2^n``) and names no instant of the window.
        """
        mass, first = self._shape_moments()
        if mass == 0:
            return 0.5 * self.T
        ratio = float(np.real(first / mass))
        return self.T * ratio if 0.0 <= ratio <= 1.0 else 0.5 * self.T

    # --- realization ------------------------------------------------------------------
    def n_intervals(self, fs: float, *, max_taps: int = check.MAX_TAPS) -> int:
        """Window length in sampling intervals at ``fs`` Hz (``T * fs``, checked whole and
        below ``max_taps``)."""
        fs = check.sampling_rate(fs)
        return window_intervals(self.T, fs, max_taps=check.tap_limit(max_taps))

    def _check_reduction_order(self, k: int) -> int:
        k = check.integer("k", k, low=0, high=MAX_DERIVATIVE)
        if k > self.order:
            raise ValueError(
                f"k={k} exceeds the modulating order K={self.order} of {self.label}: order "
                f"reduction integral g x^(k) = (-1)^k integral g^(k) x needs "
                f"0 <= k <= {self.order}")
        return k

    def samples(self, k: int, fs: float, rule: Rule = "trapezoidal", *,
                max_taps: int = check.MAX_TAPS) -> NDArray[Any]:
        """Quadrature weights times ``g^(k)`` on the window grid, **oldest sample first**.

        ``w[m] = c_m T g^(k)(m / fs)``, ``m = 0 .. N``, so that
        ``sum_m w[m] x(t_a + m / fs) ≈ integral_{t_a}^{t_a + T} g^(k)(t - t_a) x(t) dt``.
        ``N + 1 <= max_taps`` (default ``10**7``).
        """
        k = self._check_reduction_order(k)
        n_int = self.n_intervals(fs, max_taps=max_taps)
        c = quadrature_weights(n_int, rule)
        t = np.arange(n_int + 1) * (self.T / n_int)
        w = np.asarray(self.T * c * self.derivative(k, t))
        return self._moment_corrected(w, k) if rule == "exact" else w

    def _moment_corrected(self, w: NDArray[Any], k: int) -> NDArray[Any]:
        """Smallest change of the weights ``w`` (oldest first) after which
        ``sum_m w_m p(t_m) = integral_0^T g^(k) p`` for every polynomial ``p`` of degree
        ``<= min(EXACT_DEGREE, N - 1)``.

        The moments of ``g^(k)`` come from Gauss–Legendre quadrature of its closed form;
        the constraints are written in a Legendre basis of the window and solved by QR.
        """
        n_taps = w.size
        degree = min(EXACT_DEGREE, n_taps - 2)
        if degree < 0:
            return w
        from numpy.polynomial import legendre

        z = np.linspace(-1.0, 1.0, n_taps)
        basis = legendre.legvander(z, degree)  # (N+1, degree+1)
        x, wq = legendre.leggauss(_MOMENT_NODES)
        vals = self.derivative(k, self.T * (x + 1.0) / 2.0)
        moments = (self.T / 2.0) * (legendre.legvander(x, degree).T @ (wq * vals))
        q, r = np.linalg.qr(basis)
        coef = np.linalg.solve(r.T, moments) - q.T @ w
        return np.asarray(w + q @ coef)

    def fir(self, k: int, fs: float, *, rule: Rule = "trapezoidal",
            normalized: bool = False, max_taps: int = check.MAX_TAPS) -> FIRFilter:
        """FIR filter of ``g^(k)`` on the sampling grid (see the module docstring).

        Parameters
        ----------
        k : int
            Derivative of ``g`` sampled, ``0 <= k <= min(order, 20)``.
        fs : float
            Sampling rate in Hz, finite and ``> 0``, ``|k log10(fs)| <= 150``; ``T * fs``
            must be a whole number ``N`` with ``N + 1 <= max_taps``.
        rule : {"trapezoidal", "simpson", "exact"}, default "trapezoidal"
            Quadrature of the window integral (``"simpson"`` needs ``N`` even). Since
            ``g^(k)`` vanishes at both ends for ``k < K``, the trapezoidal rule there equals
            the plain sum ``Ts sum_m g^(k)(m Ts) x_m`` used in the source. ``"exact"``:
            the trapezoidal weights corrected (least change) so that the window integral
            of ``g^(k) x`` is exact for polynomial ``x`` of degree ``<= EXACT_DEGREE``
            (6, or ``N - 1`` on shorter windows): far more accurate on short windows.
        normalized : bool, default False
            ``False``: output ``integral g^(k)(t - t_a) x(t) dt`` over ``[t_i - T, t_i]``.
            ``True``: taps times ``(-1)^k / integral g``, output the ``g``-weighted mean of
            ``x^(k)`` (a differentiator of order ``k``; not available when
            ``integral g = 0``).
        max_taps : int, default 10**7
            Largest tap count ``N + 1`` (checked before anything is allocated).

        Returns
        -------
        jacobidiff.FIRFilter
            ``N + 1`` taps (complex for FMF), ``order = k``, ``delay = T - centroid``
            seconds. Its ``exactness_degree`` is computed by ``FIRFilter`` from the taps
            (discrete moment conditions); it is meaningful for ``normalized=True``.

        Examples
        --------
        >>> from modfunc import SMF
        >>> h = SMF(l=10, T=0.1).fir(2, fs=1000.0)
        >>> h.ntaps, h.order, round(h.delay, 6)
        (101, 2, 0.05)
        """
        k = self._check_reduction_order(k)
        fs = check.sampling_rate(fs)
        check.sampling_rate(fs, order=k)
        if not isinstance(normalized, bool):
            raise TypeError(f"normalized must be a bool, got {normalized!r}")
        taps = self.samples(k, fs, rule, max_taps=max_taps)[::-1]
        if normalized:
            mass = self.integral()
            if mass == 0:
                raise ValueError(f"normalized=True needs integral g != 0; {self.label} has "
                                 "integral 0 over its window (or one below the float64 "
                                 "range)")
            log_gain = float(np.log(np.max(np.abs(taps), initial=0.0) or 1.0) - np.log(abs(mass)))
            if log_gain >= _LOG_FLOAT_MAX:
                raise ValueError(f"normalized taps of {self.label} reach "
                                 f"1e{log_gain / math.log(10):.0f}, beyond the float64 range "
                                 "(integral g is tiny): use a longer window T or smaller "
                                 "exponents")
            taps = taps * ((-1) ** k / mass)
        return FIRFilter(np.ascontiguousarray(taps), fs, k, self.T - self.centroid,
                         label=f"{self.label} g^({k}){' normalized' if normalized else ''}")


def falling(a: float, i: int) -> float:
    """Falling factorial ``a (a - 1) ... (a - i + 1)`` (``1`` for ``i = 0``)."""
    out = 1.0
    for j in range(i):
        out *= a - j
    return out


def positive_power(base: NDArray[np.float64], exponent: float) -> NDArray[np.float64]:
    """``base ** exponent`` for ``base >= 0``, with ``0 ** 0 = 1`` and ``0 ** (< 0) = inf``."""
    with np.errstate(divide="ignore"):
        return np.asarray(np.power(base, exponent))


def power_sum(terms: list[tuple[float, float, NDArray[np.float64]]],
              base: NDArray[np.float64]) -> NDArray[np.float64]:
    """``sum_i c_i base^e_i r_i`` for ``base >= 0`` (``terms = [(c_i, e_i, r_i)]``).

    ``r_i`` are finite factors. Where ``base == 0`` the limit is returned: the term with the
    most negative exponent decides the sign of an infinite value (no ``inf - inf``), and
    otherwise only the ``e_i = 0`` terms remain.
    """
    total = np.zeros(np.shape(base))
    live = [(c, e, r) for c, e, r in terms if c != 0.0]
    zero = base == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        for c, e, r in live:
            total = total + c * np.power(base, e) * r
    if np.any(zero) and live:
        lead = min(e for _, e, _ in live)
        limit = np.zeros(np.shape(base))
        if lead < 0:
            c, _, r = next(item for item in live if item[1] == lead)
            limit = limit + np.sign(c * r) * np.inf
        else:
            for c, e, r in live:
                if e == 0:
                    limit = limit + c * r
        total = np.where(zero, limit, total)
    return np.asarray(total)


def binomial(n: float, k: int) -> float:
    """Generalized binomial coefficient ``C(n, k)`` for integer ``k >= 0``."""
    return falling(n, k) / math.factorial(k)
