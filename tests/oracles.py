"""Independent slow reference computations (mpmath, high precision) for the tests.

Nothing here shares code with the package: the shifted Jacobi polynomials come from
the binomial sum of SPEC (3.4) at 40 digits, the constants from mpmath's gamma.
"""

from __future__ import annotations

import mpmath as mp

mp.mp.dps = 40


def shifted_jacobi_sum(i: int, mu: float, kappa: float, tau: mp.mpf) -> mp.mpf:
    """SPEC (3.4): sum_j C(i+mu, j) C(i+kappa, i-j) (tau-1)^(i-j) tau^j."""
    tau = mp.mpf(tau)
    return mp.fsum(mp.binomial(i + mu, j) * mp.binomial(i + kappa, i - j)
                   * (tau - 1) ** (i - j) * tau ** j for j in range(i + 1))


def kernel_constant(n: int, i: int, mu: float, kappa: float) -> mp.mpf:
    return ((mu + kappa + 2 * n + 2 * i + 1) * mp.gamma(kappa + mu + 2 * n + i + 1)
            * mp.gamma(n + i + 1) / (mp.gamma(kappa + n + i + 1) * mp.gamma(mu + n + i + 1)))


def causal_kernel(n: int, kappa: float, mu: float, q: int, xi: float, tau: mp.mpf) -> mp.mpf:
    """Q(tau) of SPEC §2 at high precision."""
    tau = mp.mpf(tau)
    s = mp.fsum(kernel_constant(n, i, mu, kappa) * shifted_jacobi_sum(i, mu + n, kappa + n, xi)
                * shifted_jacobi_sum(n + i, mu, kappa, tau) for i in range(q + 1))
    return (1 - tau) ** mu * tau ** kappa * s


def std_jacobi(i: int, a: float, b: float, s: mp.mpf) -> mp.mpf:
    """Standard Jacobi polynomial on [-1, 1]: the shifted one at (1 + s) / 2."""
    return shifted_jacobi_sum(i, a, b, (1 + mp.mpf(s)) / 2)


def central_closed_form(n: int, kappa: float, mu: float, q: int, s: mp.mpf) -> mp.mpf:
    """The corrected closed form O(s) of SPEC §3 (kernel over s in [-1, 1])."""
    s = mp.mpf(s)

    def rho(a: float, b: float) -> mp.mpf:
        c = (mp.mpf(2) ** (-(n + a + b + 1)) * mp.factorial(n) * mp.gamma(2 * n + a + b + 2)
             / (mp.gamma(n + a + 1) * mp.gamma(n + b + 1)))
        return c * std_jacobi(n, a, b, s) * (1 - s) ** a * (1 + s) ** b

    total = mp.mpf(0)
    for i in range(q + 1):
        inner = mp.fsum((-1) ** (i + j) * mp.binomial(i, j)
                        * (2 * i + kappa + mu + 2 * n + 1) / (i + kappa + mu + 2 * n + 1)
                        * rho(kappa + i - j, mu + j) for j in range(i + 1))
        total += std_jacobi(i, kappa + n, mu + n, 0) * inner
    return total
