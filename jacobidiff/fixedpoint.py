"""Quantized taps (float32, Q15, Q31) for deployment, and what quantization costs (SPEC §12).

Representation (the same in the generated C code, :mod:`jacobidiff.export`):

* the **normalized taps** ``g[k] = h[k] Ts^n`` are dimensionless; the derivative scale
  ``fs^n`` is a separate floating factor applied to the output;
* Q15 / Q31 taps are integers ``c[k] = round(g[k] * scale)`` with ``scale = m 2^s``
  (``m = scale_multiplier``, 1 by default, so ``scale`` is a power of two ``2^f / G`` of
  SPEC §12); ``s`` is the largest shift for which every tap fits (``|c| <= 2^f - 1``), the
  int64 accumulator cannot overflow and, when ``output_shift`` is imposed, the output cannot
  saturate, for inputs ``|x| <= input_range`` of full scale;
* an input sample is an integer ``x_int`` (``x = x_int 2^-f X`` for a full scale ``X``);
  the filter forms ``acc = sum_k c[k] x_int[i-k]`` exactly in int64, then
  ``y_int = saturate(round(acc / 2^r))`` with ``r = output_shift``, **round half away from
  zero** (``"floor"``, an arithmetic shift, is what CMSIS-DSP does), saturated to the
  ``2^f`` range. The derivative is ``y_int * output_lsb * X``.

Quantized taps break the moment conditions ``sum_k g[k] (lag - k)^m = n! [m == n]``.
``method="moment"`` chooses integer taps that keep the low-order ones **exactly**: with the
binomial moments ``sum_k c[k] C(k, j)`` (integers for integer taps) the conditions are
``sum_k c[k] C(k, j) = U_j``; they are reachable exactly iff every ``U_j`` is an integer,
which is what "where the scale allows" means (for a first derivative and a power-of-two
scale, degree 3 never is: ``U_3`` has a factor ``1/3``; ``scale_multiplier=3`` makes it
reachable). The integer correction lies in the null space of those moments, spanned by the
shifts of the coefficients of ``(1 - z)^(J+1)``: a noise-shaped rounding gives an exact
solution, a nearest-plane (Babai) step on that lattice and a greedy pass bring it back
close to the real taps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._extensions import register_filter_extension
from .cutoff import cutoff
from .filters import FIRFilter

DType = Literal["float32", "q15", "q31"]
Method = Literal["round", "moment"]
Rounding = Literal["half-away", "floor"]
DTYPES: tuple[str, ...] = ("float32", "q15", "q31")
METHODS: tuple[str, ...] = ("round", "moment")
ROUNDINGS: tuple[str, ...] = ("half-away", "floor")
#: Fractional bits ``f`` of each fixed-point format.
FRACTION_BITS = {"q15": 15, "q31": 31}
_ACC_LIMIT = 2**63 - 1
#: Shifts per block of the nearest-plane step.
_BLOCK = 96

__all__ = ["DTYPES", "METHODS", "QuantizedFilter", "quantize"]


@dataclass(frozen=True, eq=False)
class QuantizedFilter:
    """Quantized taps of an FIR filter and their analysis (returned by :func:`quantize`).

    Attributes
    ----------
    source : FIRFilter
        The filter that was quantized.
    dtype : {"float32", "q15", "q31"}
    method : {"round", "moment"}
    coefficients : ndarray
        The stored taps in ``lfilter`` order: ``int64`` integers ``c[k]`` for Q15/Q31 (they
        fit int16/int32), ``float32`` normalized taps ``g[k]`` for float32.
    fraction_bits : int
        ``f`` (15 or 31; 0 for float32).
    shift : int
        ``s`` of the tap scale ``scale = scale_multiplier * 2^s`` (0 for float32).
    scale_multiplier : int
        ``m`` of the tap scale (1: a power of two).
    output_shift : int
        ``r``: ``y_int = round(acc / 2^r)`` (0 for float32).
    input_range : float
        Largest input magnitude, as a fraction of full scale, the guarantees hold for.
    derivative_scale : float
        ``fs^n``, the separate output factor.
    filter : FIRFilter
        The filter with the dequantized taps ``c / scale * fs^n`` (its exactness degree is
        :attr:`exactness_degree`).
    moment_defects : ndarray
        Relative defect of each moment condition ``m = 0 .. len - 1``, computed in exact
        rational arithmetic: ``|sum_k c_k (lag-k)^m - scale n! [m==n]| /
        (sum_k |c_k| |lag-k|^m + scale n! [m==n])``; exactly ``0`` for a surviving degree.
    exactness_degree : int
        Largest ``d`` with ``moment_defects[0..d] == 0`` exactly (``-1``: none).
    source_degree : int
        Exactness degree of :attr:`source`.
    """

    source: FIRFilter
    dtype: str
    method: str
    coefficients: NDArray[Any]
    fraction_bits: int
    shift: int
    scale_multiplier: int
    output_shift: int
    input_range: float
    derivative_scale: float
    filter: FIRFilter
    moment_defects: NDArray[np.float64]
    exactness_degree: int
    source_degree: int

    # --- scaling ----------------------------------------------------------------------
    @property
    def scale(self) -> float:
        """Tap scale: ``c[k] = round(g[k] * scale)`` (1 for float32)."""
        if self.dtype == "float32":
            return 1.0
        return float(self.scale_multiplier) * 2.0**self.shift

    @property
    def output_lsb(self) -> float:
        """Derivative (units of ``x / s^n`` per unit of full scale) of one output LSB."""
        if self.dtype == "float32":
            return self.derivative_scale
        return self.derivative_scale * 2.0 ** (self.output_shift - self.fraction_bits) / self.scale

    @property
    def input_max(self) -> int:
        """Largest input integer magnitude the guarantees hold for (``input_range 2^f``)."""
        return math.ceil(self.input_range * 2**self.fraction_bits)

    # --- analysis ---------------------------------------------------------------------
    @property
    def tap_error(self) -> NDArray[np.float64]:
        """Dequantized minus original taps (physical units, ``h`` of ``lfilter``)."""
        return np.asarray(self.filter.taps - self.source.taps, dtype=float)

    @property
    def tap_error_lsb(self) -> float:
        """RMS tap error in units of the last stored bit (``nan``-free; 0 for float32 ulps)."""
        if self.dtype == "float32":
            g = self.source.taps / self.derivative_scale
            ulp = np.spacing(np.abs(g).astype(np.float32)).astype(float)
            return float(np.sqrt(np.mean(((self.coefficients - g) / ulp) ** 2)))
        v = self.source.taps / self.derivative_scale * self.scale
        return float(np.sqrt(np.mean((self.coefficients - v) ** 2)))

    def _exact_moment(self, m: int) -> Fraction:
        """``sum_k c_k (lag - k)^m / scale`` in rational arithmetic (float32: taps exactly)."""
        lag = _rational_lag(self.source.lag_samples) or Fraction(self.source.lag_samples)
        coeffs = [Fraction(v) for v in self.coefficients.tolist()]
        total = sum((c * (lag - k) ** m for k, c in enumerate(coeffs)), Fraction(0))
        if self.dtype == "float32":
            return total
        return total / (Fraction(self.scale_multiplier) * Fraction(2) ** self.shift)

    @property
    def dc_gain_error(self) -> float:
        """Response to ``x = 1`` minus the ideal (``1`` for ``n = 0``, else 0), in ``s^-n``.

        Computed in exact arithmetic from the stored taps, so an exact moment gives 0.
        """
        ideal = 1 if self.filter.order == 0 else 0
        return float((self._exact_moment(0) - ideal) * Fraction(self.derivative_scale))

    @property
    def ramp_gain_error(self) -> float:
        """Response to the ramp ``x = t - t_est`` minus the ideal (``1`` for ``n = 1``), in
        ``s^(1-n)``; exact arithmetic as :attr:`dc_gain_error`."""
        f = self.filter
        ideal = 1 if f.order == 1 else 0
        value = self._exact_moment(1) * Fraction(self.derivative_scale) / Fraction(f.fs)
        return float(value - ideal)

    @property
    def noise_l1(self) -> float:
        """``sum |hq|`` (bounded-noise gain of the quantized filter)."""
        return float(np.sum(np.abs(self.filter.taps)))

    @property
    def noise_l2(self) -> float:
        """``sqrt(sum hq^2)`` (white-noise gain of the quantized filter)."""
        return float(np.sqrt(np.sum(self.filter.taps**2)))

    @property
    def cutoff_shift(self) -> float:
        """``-3dB`` cutoff of the quantized minus that of the source filter, in Hz."""
        return cutoff(self.filter) - cutoff(self.source)

    @property
    def accumulator_bound(self) -> int:
        """Largest ``|acc|`` for inputs within :attr:`input_range` (``sum|c| * input_max``)."""
        if self.dtype == "float32":
            return 0
        return int(np.sum(np.abs(self.coefficients))) * self.input_max

    @property
    def accumulator_headroom_bits(self) -> float:
        """``log2`` of the int64 limit over :attr:`accumulator_bound` (``>= 0`` by design)."""
        if self.dtype == "float32":
            return math.inf
        return math.log2(_ACC_LIMIT) - math.log2(max(self.accumulator_bound, 1))

    @property
    def output_headroom_bits(self) -> float:
        """``log2`` of the output full scale over the largest possible ``|y_int|``.

        Never negative: :func:`quantize` picks ``output_shift`` (or, when it is imposed,
        lowers the tap scale) so that no input within :attr:`input_range` saturates.
        """
        if self.dtype == "float32":
            return math.inf
        worst = self.accumulator_bound / 2.0**self.output_shift
        return math.log2(2**self.fraction_bits - 1) - math.log2(max(worst, 2.0**-60))

    @property
    def output_noise_rms(self) -> float:
        """RMS of the output rounding error, ``output_lsb / sqrt(12)`` per unit full scale."""
        if self.dtype == "float32":
            return 0.0
        return self.output_lsb / math.sqrt(12.0)

    # --- arithmetic model -------------------------------------------------------------
    def quantize_input(self, x: ArrayLike, full_scale: float = 1.0) -> NDArray[np.int64]:
        """Integers ``round(x / full_scale * 2^f)`` (half away from zero), saturated."""
        if self.dtype == "float32":
            raise ValueError("quantize_input applies to q15/q31, this filter is float32")
        fs_v = check.real("full_scale", full_scale, low=0.0, low_open=True)
        arr = np.asarray(x, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise ValueError("x must be finite")
        top = 2**self.fraction_bits
        v = arr / fs_v * top
        r = np.sign(v) * np.floor(np.abs(v) + 0.5)
        return np.clip(r, -top, top - 1).astype(np.int64)

    def simulate(self, x_int: ArrayLike, *, rounding: Rounding = "half-away",
                 output_shift: int | None = None) -> NDArray[np.int64]:
        """Bit-exact output of the generated fixed-point filter for integer inputs.

        The state starts at zero (as after ``init``); ``y[i] = saturate(round(sum_k c[k]
        x[i-k] / 2^r))`` with ``r = output_shift`` (default :attr:`output_shift`).

        Parameters
        ----------
        x_int : array_like of int
            Input integers, ``|x| <= input_max`` (1-D).
        rounding : {"half-away", "floor"}
            ``"half-away"``: the ``c`` export; ``"floor"``: arithmetic shift (CMSIS-DSP).
        output_shift : int, optional
            Override ``r`` (CMSIS-DSP uses ``r = f``).
        """
        if self.dtype == "float32":
            raise ValueError("simulate models q15/q31 arithmetic; this filter is float32")
        check.choice("rounding", rounding, ROUNDINGS)
        r = self.output_shift if output_shift is None else check.integer(
            "output_shift", output_shift, low=0, high=62)
        x = np.asarray(x_int)
        if x.ndim != 1 or not np.issubdtype(x.dtype, np.integer):
            raise TypeError(f"x_int must be a 1-D integer array, got {x.dtype} with shape "
                            f"{x.shape}")
        if x.size and int(np.max(np.abs(x.astype(np.int64)))) > self.input_max:
            raise ValueError(f"|x_int| must be <= {self.input_max} (input_range="
                             f"{self.input_range:g} of full scale), got {np.max(np.abs(x))}")
        acc = np.convolve(x.astype(np.int64), self.coefficients.astype(np.int64))[:x.size]
        return _saturate(_shift_round(acc, r, rounding), self.fraction_bits)

    def float32_error_bound(self, x: ArrayLike) -> NDArray[np.float64]:
        """Bound on ``|y32 - y|`` per sample of the float32 C filter (causal, zero state).

        ``y`` is the source filter's exact causal output on ``x``; ``y32`` the output of a
        float32 implementation that rounds ``x`` and the taps to float32, accumulates
        ``sum_k g32[k] x32[i-k]`` in float32 in any order and multiplies by
        ``float32(fs^n)``. Bound: tap and input rounding exactly, ``gamma_(ntaps+2) =
        (ntaps+2) u / (1 - (ntaps+2) u)``, ``u = 2^-24``, times ``sum |g32||x32|`` for the
        arithmetic, plus the float64 reference's own ``gamma`` term.
        """
        if self.dtype != "float32":
            raise ValueError("float32_error_bound applies to float32 quantization")
        xs = np.asarray(x, dtype=float)
        if xs.ndim != 1:
            raise ValueError(f"x must be 1-D, got shape {xs.shape}")
        g = self.source.taps / self.derivative_scale
        g32 = self.coefficients.astype(float)
        x32 = xs.astype(np.float32).astype(float)
        n = xs.size
        s = self.derivative_scale
        s32 = float(np.float32(s))

        def conv(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.asarray(np.convolve(a, b)[:n])

        u = 2.0**-24
        m = self.coefficients.size + 2
        gamma = m * u / (1 - m * u)
        gamma64 = m * 2.0**-53 / (1 - m * 2.0**-53)
        mag = conv(np.abs(g32), np.abs(x32))
        terms = (conv(np.abs(g - g32), np.abs(xs)) + conv(np.abs(g32), np.abs(xs - x32))) * s
        arith = (gamma * s32 + abs(s32 - s)) * mag
        ref = gamma64 * s * conv(np.abs(g), np.abs(xs))
        return np.asarray(terms + arith + ref)


def _shift_round(acc: NDArray[np.int64], r: int, rounding: str) -> NDArray[np.int64]:
    if r == 0:
        return acc
    if rounding == "floor":
        return acc >> r
    half = np.int64(1) << np.int64(r - 1)
    return np.where(acc >= 0, (acc + half) >> r, -((-acc + half) >> r))


def _saturate(y: NDArray[np.int64], f: int) -> NDArray[np.int64]:
    return np.clip(y, -(2**f), 2**f - 1).astype(np.int64)


def _round_half_away(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.sign(v) * np.floor(np.abs(v) + 0.5))


# --- exact moments ----------------------------------------------------------------------
def _rational_lag(lag: float) -> Fraction | None:
    """``lag`` as a small rational (central, ``xi = 0``, midpoint rules), else ``None``."""
    r = Fraction(lag).limit_denominator(1000)
    return r if abs(float(r) - lag) <= 1e-9 * max(1.0, abs(lag)) else None


def _binomial_poly(j: int) -> list[Fraction]:
    """Coefficients (ascending) of ``C(k, j) = k (k-1) ... (k-j+1) / j!``."""
    poly = [Fraction(1)]
    for i in range(j):
        nxt = [Fraction(0)] * (len(poly) + 1)
        for p, c in enumerate(poly):
            nxt[p + 1] += c
            nxt[p] -= i * c
        poly = nxt
    return [c / math.factorial(j) for c in poly]


def _binomial_targets(order: int, lag: Fraction | None, top: int, scale: Fraction
                      ) -> list[int]:
    """Integer targets ``U_j = scale (-1)^n [d^n/dk^n C(k, j)](lag)``, ``j = 0, 1, ...``,
    stopping at the first that is not an integer (or needs ``lag`` when it is irrational)."""
    out: list[int] = []
    for j in range(top + 1):
        if j < order:
            value = Fraction(0)
        elif j == order:
            value = Fraction(1)
        elif lag is None:
            break
        else:
            poly = _binomial_poly(j)
            for _ in range(order):
                poly = [p * c for p, c in enumerate(poly)][1:]
            value = Fraction(0)
            for c in reversed(poly):
                value = value * lag + c
        u = scale * value * (-1) ** order
        if u.denominator != 1:
            break
        out.append(int(u))
    return out


def _binomial_moments(c: list[int], degree: int) -> list[int]:
    """``sum_k c[k] C(k, j)`` for ``j = 0 .. degree`` in exact integers."""
    out = []
    for j in range(degree + 1):
        out.append(sum(ck * math.comb(k, j) for k, ck in enumerate(c) if ck and k >= j))
    return out


def exact_moment_defects(coefficients: ArrayLike, scale: Fraction, order: int, lag: float,
                         degree: int) -> NDArray[np.float64]:
    """Relative defects of ``sum_k c_k (lag-k)^m = scale n! [m == n]``, exact arithmetic.

    ``coefficients`` are integers or floats (each taken exactly as the binary number it
    is); ``lag`` is taken as the small rational it is within 1e-9, else exactly as the float.
    Everything is scaled to integers, so the sums are exact.
    """
    lag_q = _rational_lag(lag) or Fraction(lag)
    fracs = [Fraction(int(v)) if isinstance(v, int) else Fraction(v)
             for v in np.asarray(coefficients).tolist()]
    den = math.lcm(scale.denominator, *(c.denominator for c in fracs))
    ints = [c.numerator * (den // c.denominator) for c in fracs]
    target0 = scale.numerator * (den // scale.denominator) * math.factorial(order)
    p, q = lag_q.numerator, lag_q.denominator
    base = [p - k * q for k in range(len(ints))]  # q (lag - k)
    out = np.empty(degree + 1)
    powers = [1] * len(ints)
    for m in range(degree + 1):
        got = sum(c * w for c, w in zip(ints, powers, strict=True))
        target = target0 * q**m if m == order else 0
        size = sum(abs(c * w) for c, w in zip(ints, powers, strict=True)) + abs(target)
        out[m] = float(Fraction(abs(got - target), size)) if size else 0.0
        powers = [w * b for w, b in zip(powers, base, strict=True)]
    return out


def _surviving(defects: NDArray[np.float64]) -> int:
    bad = np.flatnonzero(defects != 0.0)
    return int(bad[0] - 1) if bad.size else int(defects.size - 1)


# --- moment-preserving integer taps ----------------------------------------------------------
def _tail_solve(head: list[int], ntaps: int, targets: list[int]) -> list[int]:
    """The last ``J+1`` integer taps that make the binomial moments ``0..J`` equal ``targets``.

    With ``F`` free taps, ``sum_i t_i C(F+i, j) = R_j`` splits (Vandermonde's identity) into
    two unit-triangular integer systems, so the solution is an integer vector.
    """
    J = len(targets) - 1
    F = ntaps - J - 1
    have = _binomial_moments(head, J)
    R = [u - h for u, h in zip(targets, have, strict=True)]
    S: list[int] = []
    for j in range(J + 1):  # R_j = sum_p C(F, j-p) S_p, unit lower triangular
        S.append(R[j] - sum(math.comb(F, j - p) * S[p] for p in range(j)))
    t = [0] * (J + 1)
    for p in range(J, -1, -1):  # S_p = sum_i C(i, p) t_i, unit upper triangular
        t[p] = S[p] - sum(math.comb(i, p) * t[i] for i in range(p + 1, J + 1))
    return t


def _moment_taps(v: NDArray[np.float64], targets: list[int]) -> NDArray[np.int64]:
    """Integer taps near ``v`` whose binomial moments ``0..J`` equal ``targets`` exactly."""
    n = v.size
    J = len(targets) - 1
    if J < 0:
        return _round_half_away(v).astype(np.int64)
    d = np.array([(-1) ** m * math.comb(J + 1, m) for m in range(J + 2)], dtype=float)
    F = n - J - 1
    # noise-shaped rounding: c = v + (d * w), |w| <= 1/2, exact moments by construction
    w = np.zeros(max(F, 0))
    head = np.zeros(max(F, 0))
    for k in range(F):
        lo = max(0, k - J - 1)
        past = float(np.dot(d[k - lo:0:-1], w[lo:k])) if k > lo else 0.0
        pred = v[k] + past
        head[k] = math.floor(abs(pred) + 0.5) * (1.0 if pred >= 0 else -1.0)
        w[k] = head[k] - pred
    head_int = [int(x) for x in head]
    c = np.array(head_int + _tail_solve(head_int, n, targets), dtype=np.int64)
    if F > 0:
        c = _closest(c, v, d, F)
    return c


def _closest(c: NDArray[np.int64], v: NDArray[np.float64], d: NDArray[np.float64],
             F: int) -> NDArray[np.int64]:
    """Move ``c`` toward ``v`` on the lattice ``c + sum_i a_i shift_i(d)`` (moments kept).

    Babai's nearest plane on blocks of :data:`_BLOCK` consecutive shifts (a small dense QR
    each: the Gram matrix of all shifts is too ill-conditioned to factor for long windows),
    in two sweeps with staggered block edges, then a greedy pass over single shifts. Every
    step adds integer multiples of the shifts, so the kept moments never change.
    """
    width = d.size
    best = c.copy()
    err = (best - v).astype(float)
    for offset in (0, _BLOCK // 2):
        starts = [0, *range(offset or _BLOCK, F, _BLOCK)] if F > 0 else []
        for b0, b1 in zip(starts, [*starts[1:], F], strict=True):
            count = b1 - b0
            if count <= 0:
                continue
            seg = slice(b0, b1 + width - 1)
            basis = np.zeros((count + width - 1, count))
            for j in range(count):
                basis[j:j + width, j] = d
            q, r = np.linalg.qr(basis)
            z = q.T @ (-err[seg])
            a = np.zeros(count)
            for i in range(count - 1, -1, -1):  # nearest plane
                a[i] = math.floor((z[i] - r[i, i + 1:] @ a[i + 1:]) / r[i, i] + 0.5)
            delta = np.convolve(a, d)
            trial = err[seg] + delta
            if trial @ trial < err[seg] @ err[seg]:
                best[seg] += delta.astype(np.int64)
                err[seg] = trial
    norm2 = float(d @ d)
    for _ in range(4):  # greedy: add +-shift_i(d) while it brings the taps closer to v
        moved = False
        for i in range(F):
            g = float(err[i:i + width] @ d)
            if 2.0 * abs(g) > norm2:
                step = -1 if g > 0 else 1
                best[i:i + width] += (step * d).astype(np.int64)
                err[i:i + width] += step * d
                moved = True
        if not moved:
            break
    return best


# --- the public function -----------------------------------------------------------------
def quantize(filt: FIRFilter, dtype: DType, *, method: Method = "round",
             input_range: float = 1.0, output_shift: int | None = None,
             scale_multiplier: int = 1) -> QuantizedFilter:
    """Quantize the taps of ``filt`` for deployment and analyse the result.

    Parameters
    ----------
    filt : FIRFilter
        A real FIR filter (any derivative order, causal or with future samples).
    dtype : {"float32", "q15", "q31"}
        Storage format of the taps (see the module docstring for the arithmetic).
    method : {"round", "moment"}, default "round"
        ``"round"``: each tap rounded to nearest (half away from zero). ``"moment"``
        (Q15/Q31): integer taps that keep the moment conditions of degree ``0 .. J`` exact,
        ``J`` the largest degree the scale allows (at most the source's degree).
    input_range : float in (0, 1], default 1
        Largest input magnitude as a fraction of full scale; the tap scale is lowered if
        needed so that the int64 accumulator cannot overflow for such inputs.
    output_shift : int, optional
        ``r`` of ``y_int = round(acc / 2^r)``. Default: the smallest ``r`` for which the
        output cannot saturate. When given (CMSIS-DSP needs ``r = f``), the tap scale is
        lowered until the output cannot saturate for inputs within ``input_range``.
    scale_multiplier : int, default 1
        Odd factor ``m`` of the tap scale ``m 2^s``; 1 keeps it a power of two.

    Returns
    -------
    QuantizedFilter

    Raises
    ------
    ValueError
        For an unknown dtype or method, ``method="moment"`` with float32, an out-of-range
        ``input_range``/``output_shift``/``scale_multiplier``, complex taps, or an
        ``output_shift`` too small for any tap scale.

    Examples
    --------
    >>> from jacobidiff import CentralJacobi
    >>> f = CentralJacobi(order=1, kappa=2, mu=2, q=2, T=0.2).fir(fs=100.0, rule="exact")
    >>> plain = quantize(f, "q15")
    >>> kept = quantize(f, "q15", method="moment")
    >>> f.exactness_degree, plain.exactness_degree, kept.exactness_degree
    (4, 0, 2)
    >>> kept3 = quantize(f, "q15", method="moment", scale_multiplier=3)
    >>> kept3.exactness_degree
    4
    """
    if not isinstance(filt, FIRFilter):
        raise TypeError(f"filt must be an FIRFilter, got {type(filt).__name__}")
    if np.iscomplexobj(filt.taps):
        raise ValueError("quantize needs real taps; this filter's taps are complex")
    dtype = check.choice("dtype", dtype, DTYPES)  # type: ignore[assignment]
    method = check.choice("method", method, METHODS)  # type: ignore[assignment]
    rng = check.real("input_range", input_range, low=0.0, high=1.0, low_open=True)
    mult = check.integer("scale_multiplier", scale_multiplier, low=1, high=2**20)
    if mult % 2 == 0:
        raise ValueError(f"scale_multiplier must be odd (powers of two belong to the shift), "
                         f"got {mult}")
    fscale = float(filt.fs) ** filt.order
    g = filt.taps / fscale
    source_degree = filt.exactness_degree if filt.exactness_degree is not None else -1
    top = max(source_degree, filt.order) + 1
    if dtype == "float32":
        if method == "moment":
            raise ValueError("method='moment' applies to q15/q31 (integer taps); float32 "
                             "taps are rounded")
        if output_shift is not None or mult != 1:
            raise ValueError("output_shift and scale_multiplier apply to q15/q31 only")
        g32 = g.astype(np.float32)
        defects = exact_moment_defects(g32, Fraction(1), filt.order, filt.lag_samples, top)
        return _result(filt, dtype, method, g32, 0, 0, 1, 0, rng, fscale, defects,
                       source_degree)

    f_bits = FRACTION_BITS[dtype]
    r_fixed = None if output_shift is None else check.integer("output_shift", output_shift,
                                                              low=0, high=62)
    peak = float(np.max(np.abs(g)))
    if peak == 0.0:
        raise ValueError("all taps are zero: nothing to quantize")
    x_max = math.ceil(rng * 2**f_bits)
    top_code = 2**f_bits - 1
    shift = math.floor(math.log2(top_code / (mult * peak)))
    lag = filt.lag_samples
    lag_q = _rational_lag(lag)
    # the largest shift whose rounded taps meet every constraint: a cheap first guess for
    # the moment method, whose correction rarely needs one more halving
    rounded_only = True
    for _ in range(400):
        scale = Fraction(mult) * Fraction(2) ** shift
        v = g * float(scale)
        if method == "moment" and not rounded_only:
            targets = _binomial_targets(filt.order, lag_q, min(source_degree, filt.ntaps - 1),
                                        scale)
            c = _moment_taps(v, targets)
        else:
            c = _round_half_away(v).astype(np.int64)
        acc = int(np.sum(np.abs(c))) * x_max
        if r_fixed is None:
            r = max(0, math.ceil(math.log2(max(acc, 1) / top_code)))
            while (acc + ((1 << r) >> 1)) >> r > top_code:
                r += 1
            fits_out = True
        else:
            r = r_fixed
            fits_out = (acc + ((1 << r) >> 1)) >> r <= top_code
        # the C code adds half an output LSB to |acc| before shifting: that must fit too
        fits_acc = acc + ((1 << r) >> 1) <= _ACC_LIMIT
        if int(np.max(np.abs(c))) <= top_code and fits_acc and fits_out:
            if method == "round" or not rounded_only:
                break
            rounded_only = False  # same shift, now with the moment correction
            continue
        shift -= 1
    else:  # pragma: no cover - 400 halvings always reach a representable scale
        raise ValueError("no tap scale satisfies the range constraints")
    if int(np.max(np.abs(c))) == 0:
        raise ValueError(f"output_shift={r_fixed} leaves no tap scale with a non-zero tap for "
                         f"input_range={rng:g}: use a larger output_shift or input_range")
    defects = exact_moment_defects(c, scale, filt.order, lag, top)
    return _result(filt, dtype, method, c, f_bits, shift, mult, r, rng, fscale, defects,
                   source_degree)


def _result(filt: FIRFilter, dtype: str, method: str, coeffs: NDArray[Any], f_bits: int,
            shift: int, mult: int, r: int, rng: float, fscale: float,
            defects: NDArray[np.float64], source_degree: int) -> QuantizedFilter:
    scale = 1.0 if dtype == "float32" else float(mult) * 2.0**shift
    taps = coeffs.astype(float) / scale * fscale
    degree = _surviving(defects)
    label = f"{filt.name} [{dtype}, {method}]"
    qf = FIRFilter(taps, filt.fs, filt.order, filt.delay, lead=filt.lead,
                   exactness_degree=degree, edge_fit=filt.edge_fit, label=label,
                   design=filt.design)
    coeffs = np.array(coeffs)
    coeffs.setflags(write=False)
    return QuantizedFilter(source=filt, dtype=dtype, method=method, coefficients=coeffs,
                           fraction_bits=f_bits, shift=shift, scale_multiplier=mult,
                           output_shift=r, input_range=rng, derivative_scale=fscale,
                           filter=qf, moment_defects=defects, exactness_degree=degree,
                           source_degree=source_degree)


register_filter_extension("quantize", quantize)
