"""Sinusoid-based modulating functions (SMF), ``g(t) = sin(pi t / T)^l`` (source §2.2.1)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import special

from .base import ModulatingFunction, power_sum, shape_exponent, window_length


def _sine_power_coefficients(power: float, k: int) -> list[float]:
    """Coefficients ``A_j`` of ``d^k/dθ^k sin^l θ = sum_j A_j s^(l-k+2j) [c if k odd]``.

    ``s = sin θ``, ``c = cos θ``. Recurrence (``m_j = l - k + 2j``): from an even order,
    ``s^m -> m s^(m-1) c``; from an odd order, ``s^m c -> m s^(m-1) - (m+1) s^(m+1)``
    (using ``c^2 = 1 - s^2``). Exact for integer ``l`` (integer arithmetic in floats).
    """
    coef = [1.0]
    for order in range(k):
        m = [power - order + 2 * j for j in range(len(coef))]
        if order % 2 == 0:
            coef = [a * mj for a, mj in zip(coef, m, strict=True)]
        else:
            new = [0.0] * (len(coef) + 1)
            for j, (a, mj) in enumerate(zip(coef, m, strict=True)):
                new[j] += a * mj
                new[j + 1] -= a * (mj + 1)
            coef = new
    return coef


def sine_power_derivative(power: float, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``d^k/du^k sin(pi u)^power`` for ``u`` in ``[0, 1]`` (``v = 1 - u`` given accurately).

    Closed form: ``pi^k sum_j A_j s^(l-k+2j)`` times ``cos(pi u)`` for odd ``k``, with
    ``s = sin(pi min(u, v))`` (accurate near both ends) and ``cos(pi u) = sin(pi (1/2 - u))``.
    Terms with a zero coefficient are dropped, so integer ``l`` gives finite values for every
    ``k``; for non-integer ``l < k`` the value at an end is ``inf`` (``g^(k)`` unbounded).
    """
    s = np.sin(np.pi * np.minimum(u, v))
    cos = np.sin(np.pi * (0.5 - u)) if k % 2 else np.ones(np.shape(u))
    coef = _sine_power_coefficients(power, k)
    terms = [(a, power - k + 2 * j, cos) for j, a in enumerate(coef)]
    return np.asarray(np.pi ** k * power_sum(terms, s))


def modulating_order_of_power(power: float) -> int:
    """``K = floor(l)`` for a function behaving like ``t^l`` times a smooth non-zero factor.

    ``t^l`` has ``d^i/dt^i -> 0`` at ``0`` exactly for ``i < l``; ``C^K`` needs ``l >= K``
    (``l = K`` integer is smooth, ``l`` non-integer in ``(K, K+1)`` leaves ``t^(l-K)``
    continuous but ``t^(l-K-1)`` unbounded). Both together give ``K = floor(l)``.
    """
    return math.floor(power)


@dataclass(frozen=True)
class SMF(ModulatingFunction):
    """Sinusoid-based modulating function ``g(t) = sin(pi t / T)^l`` on ``[0, T]``.

    Parameters
    ----------
    l : float
        Exponent, real, ``0 <= l <= 1000``.
    T : float
        Window length in seconds, finite and ``> 0``.

    Notes
    -----
    Near each end ``g`` behaves like ``(pi t / T)^l`` times a smooth factor that does not
    vanish, so the modulating order is **K = floor(l)**: ``g^(i)`` vanishes at both ends
    for every ``i < l``, and ``g`` is ``C^K`` exactly when ``K <= l``. For integer ``l``,
    ``g^(l)`` at the ends is ``±l! (pi / T)^l != 0``; for non-integer ``l``,
    ``g^(floor(l) + 1)`` is unbounded there. (The source's "``l > K - 1``" is this rule for
    integer ``l``; for non-integer ``l`` it would allow ``K = ceil(l)``, where ``g^(K)``
    is unbounded, though still integrable.) ``g`` is symmetric about ``T/2``.

    Examples
    --------
    >>> import numpy as np
    >>> from modfunc import SMF
    >>> g = SMF(l=10, T=0.1)
    >>> g.order
    10
    >>> float(g.derivative(0, 0.05))
    1.0
    """

    l: float  # noqa: E741 (the source\'s name)
    T: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "l", shape_exponent("l", self.l))
        object.__setattr__(self, "T", window_length(self.T))

    @property
    def order(self) -> int:
        """Modulating order ``K = floor(l)``."""
        return modulating_order_of_power(self.l)

    @property
    def _homogeneity(self) -> float:
        return 0.0

    def _shape_derivative(self, k: int, u: NDArray[np.float64],
                          v: NDArray[np.float64]) -> NDArray[Any]:
        return sine_power_derivative(self.l, k, u, v)

    def _shape_moments(self) -> tuple[complex, complex]:
        # integral_0^1 sin(pi u)^l du = B(1/2, (l+1)/2) / pi; symmetric about 1/2
        mass = float(np.exp(special.betaln(0.5, 0.5 * (self.l + 1.0)))) / np.pi
        return mass, 0.5 * mass

    @property
    def label(self) -> str:
        return f"SMF l={self.l:g} T={self.T:g}s"


def exp_sine_power_derivative(p: int, beta: float, k: int, u: NDArray[np.float64],
                              v: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``d^k/du^k [exp(j beta u) sin(pi u)^p]`` by Leibniz' rule.

    ``sum_i C(k, i) (j beta)^(k - i) exp(j beta u) d^i/du^i sin(pi u)^p``; accurate near the
    window ends, where the sine power carries the zeros (FMF and HMF are of this form).
    """
    phase = np.exp(1j * beta * u)
    total = np.zeros(np.shape(u), dtype=complex)
    for i in range(k + 1):
        total = total + (math.comb(k, i) * (1j * beta) ** (k - i)) * sine_power_derivative(
            float(p), i, u, v)
    return np.asarray(phase * total)
