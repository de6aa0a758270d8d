"""Test signals of the automatic-design benchmark: noisy records with known derivatives.

Each :class:`Case` has the noisy samples, the exact derivatives of the clean signal (orders
0-2) and the band limit ``band`` (Hz) given to every method that takes one. ``band`` is
4/3 of the highest frequency for sums of sines (20 Hz for the source's 4/9/15 Hz signal,
the target of SPEC §11), and for the other signals 4/3 of the smallest frequency that keeps
99.9 % of the power of the clean first derivative (:func:`band_limit`).

Signals (``CASES``):

* ``s3.2.2`` / ``s3.3.3`` — the source's sin 4 + 9 + 15 Hz at 1 kHz (2 s), with the noises
  of §3.2.2 (uniform 0.3 + 200 Hz 0.2) and §3.3.3 (normal 0.2 + 200 Hz 0.2 + 0.2
  Poisson(0.1));
* ``smooth`` — a Gaussian bump plus a tanh step at 100 Hz (10 s), white noise 0.01;
* ``corners`` — a piecewise quadratic whose first derivative is a triangle wave (corners)
  and second derivative a square wave (jumps), 200 Hz (6 s), white noise 0.002;
* ``lorenz`` — the x coordinate of the Lorenz system (sigma 10, rho 28, beta 8/3) / 10,
  at 100 Hz (20 s), white noise 0.05: chaotic, broadband;
* ``short`` — 400 samples at 100 Hz of sin 1.2 Hz + 0.5 sin 3.1 Hz, white noise 0.05;
* ``quarter`` — sin 5 + 0.5 sin 12 + 0.3 sin 19 Hz at 100 Hz (10 s), white noise 0.05: a
  band near fs/4.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Case:
    """One benchmark record: noisy ``x``, exact derivatives ``truth[n]``, band limit (Hz)."""

    name: str
    fs: float
    x: np.ndarray
    truth: tuple[np.ndarray, np.ndarray, np.ndarray]
    band: float

    @property
    def t(self) -> np.ndarray:
        return np.arange(self.x.size) / self.fs


def band_limit(d1: np.ndarray, fs: float, keep: float = 0.999) -> float:
    """4/3 of the smallest frequency keeping ``keep`` of the power of ``d1`` (Hz).

    The periodogram is Hann-windowed so that the record's ends do not leak power upward.
    """
    spec = np.abs(np.fft.rfft((d1 - d1.mean()) * np.hanning(d1.size))) ** 2
    f = np.fft.rfftfreq(d1.size, 1.0 / fs)
    cum = np.cumsum(spec) / spec.sum()
    return float(4.0 / 3.0 * f[int(np.searchsorted(cum, keep))])


def _sines(t: np.ndarray, parts: tuple[tuple[float, float, float], ...]
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    out = []
    for n in range(3):
        out.append(sum(a * (2 * np.pi * f) ** n * np.sin(2 * np.pi * f * t + p + n * np.pi / 2)
                       for a, f, p in parts))
    return out[0], out[1], out[2]


def _source(noise_kind: int, seed: int) -> Case:
    fs = 1000.0
    t = np.arange(2001) / fs
    truth = _sines(t, ((1.0, 4.0, 0.0), (1.0, 9.0, 0.0), (1.0, 15.0, 0.0)))
    rng = np.random.default_rng(seed)
    tone = 0.2 * np.sin(2 * np.pi * 200 * t)
    if noise_kind == 1:
        w = rng.uniform(-0.3, 0.3, t.size) + tone
    else:
        w = 0.2 * rng.normal(size=t.size) + tone + 0.2 * rng.poisson(0.1, t.size)
    name = "s3.2.2" if noise_kind == 1 else "s3.3.3"
    return Case(name, fs, truth[0] + w, truth, 20.0)


def _white(name: str, fs: float, t: np.ndarray, truth: tuple[np.ndarray, np.ndarray, np.ndarray],
           sigma: float, seed: int, band: float | None = None) -> Case:
    rng = np.random.default_rng(seed)
    return Case(name, fs, truth[0] + sigma * rng.normal(size=t.size), truth,
                band_limit(truth[1], fs) if band is None else band)


def smooth(seed: int = 0) -> Case:
    fs = 100.0
    t = np.arange(1001) / fs
    u = (t - 4.0) / 0.8
    g = np.exp(-u ** 2)
    th = np.tanh(t - 6.0)
    sech2 = 1.0 - th ** 2
    x0 = g + 0.5 * th
    x1 = -2 * u / 0.8 * g + 0.5 * sech2
    x2 = (4 * u ** 2 - 2) / 0.64 * g - th * sech2
    return _white("smooth", fs, t, (x0, x1, x2), 0.01, seed)


def corners(seed: int = 0) -> Case:
    fs = 200.0
    t = np.arange(1201) / fs
    period = 1.0
    # x'' = square wave of amplitude 4 (period 1 s), x' = its integral (a triangle wave of
    # amplitude 1, mean 0), x = the integral of x' (piecewise quadratic)
    phase = np.mod(t, period)
    x2 = np.where(phase < period / 2, 4.0, -4.0)
    x1 = np.where(phase < period / 2, -1.0 + 4.0 * phase, 1.0 - 4.0 * (phase - period / 2))
    x0 = np.where(phase < period / 2, -phase + 2.0 * phase ** 2,
                  0.0 + (phase - period / 2) - 2.0 * (phase - period / 2) ** 2)
    return _white("corners", fs, t, (x0, x1, x2), 0.002, seed)


def lorenz(seed: int = 0) -> Case:
    from scipy.integrate import solve_ivp

    fs = 100.0
    t = np.arange(2001) / fs
    s, r, b = 10.0, 28.0, 8.0 / 3.0

    def rhs(_t: float, v: np.ndarray) -> list[float]:
        return [s * (v[1] - v[0]), v[0] * (r - v[2]) - v[1], v[0] * v[1] - b * v[2]]

    # start on the attractor: integrate 5 s first and discard them
    pre = solve_ivp(rhs, (0.0, 5.0), [1.0, 1.0, 1.0], rtol=1e-11, atol=1e-11)
    sol = solve_ivp(rhs, (0.0, t[-1]), pre.y[:, -1], t_eval=t, rtol=1e-11, atol=1e-11)
    xs, ys, zs = sol.y
    dx = s * (ys - xs)
    dy = xs * (r - zs) - ys
    d2x = s * (dy - dx)
    return _white("lorenz", fs, t, (xs / 10, dx / 10, d2x / 10), 0.05, seed)


def short(seed: int = 0) -> Case:
    fs = 100.0
    t = np.arange(400) / fs
    truth = _sines(t, ((1.0, 1.2, 0.3), (0.5, 3.1, 1.0)))
    return _white("short", fs, t, truth, 0.05, seed, band=4.0 / 3.0 * 3.1)


def quarter(seed: int = 0) -> Case:
    fs = 100.0
    t = np.arange(1001) / fs
    truth = _sines(t, ((1.0, 5.0, 0.0), (0.5, 12.0, 0.7), (0.3, 19.0, 1.9)))
    return _white("quarter", fs, t, truth, 0.05, seed, band=4.0 / 3.0 * 19.0)


CASES: dict[str, Callable[[int], Case]] = {
    "s3.2.2": lambda seed: _source(1, seed),
    "s3.3.3": lambda seed: _source(2, seed),
    "smooth": smooth,
    "corners": corners,
    "lorenz": lorenz,
    "short": short,
    "quarter": quarter,
}


def rmse(y: np.ndarray, truth: np.ndarray, interior: int = 0) -> float:
    """Root mean square error over all samples, or without ``interior`` samples at each end."""
    e = (y - truth)[interior:truth.size - interior] if interior else y - truth
    return math.sqrt(float(np.mean(e ** 2)))
