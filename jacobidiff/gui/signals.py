"""Signals of the designer's time-domain tab: the source's test signals, or a loaded CSV.

The test signal of the thesis (§3.2.2, §3.3.3) is ``sin(2 pi 4 t) + sin(2 pi 9 t) +
sin(2 pi 15 t)``, with its exact derivatives as the truth. Two noises of the source are
offered: §3.2.2's uniform noise in ``[-0.3, 0.3]`` plus ``0.2 sin(2 pi 200 t)`` (causal
experiments) and §3.3.3's normal noise of standard deviation 0.2 plus the same tone plus
``0.2 Poisson(0.1)`` (central experiments). They are sampled at the designer's rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..filters import Filter, TrimmedEstimate

FREQUENCIES: tuple[float, ...] = (4.0, 9.0, 15.0)
#: Built-in signals: name -> description.
BUILTIN: dict[str, str] = {
    "3.2.2": "4/9/15 Hz sines + uniform 0.3 + 200 Hz 0.2 (thesis §3.2.2)",
    "3.3.3": "4/9/15 Hz sines + normal 0.2 + 200 Hz 0.2 + 0.2 Poisson(0.1) (thesis §3.3.3)",
    "clean": "4/9/15 Hz sines, no noise",
}


@dataclass(frozen=True)
class Signal:
    """A sampled signal, with its exact derivative when known.

    Attributes
    ----------
    t : ndarray
        Sample times in seconds.
    x : ndarray
        Samples.
    truth : ndarray or None
        Exact ``order``-th derivative at ``t`` (built-in signals only).
    name : str
        Description.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    truth: NDArray[np.float64] | None
    name: str

    @property
    def fs(self) -> float:
        """Sampling rate in Hz (from the first two samples)."""
        return 1.0 / float(self.t[1] - self.t[0])


def derivative(t: NDArray[np.float64], order: int) -> NDArray[np.float64]:
    """``order``-th derivative of the noise-free test signal at the instants ``t`` (s)."""
    w = [2 * np.pi * f for f in FREQUENCIES]
    return np.asarray(sum(wi ** order * np.sin(wi * t + order * np.pi / 2) for wi in w))


def builtin_signal(name: str, fs: float, order: int, *, duration: float = 2.0,
                   seed: int = 0) -> Signal:
    """The source's test signal ``name`` (a key of :data:`BUILTIN`) sampled at ``fs`` Hz.

    Examples
    --------
    >>> s = builtin_signal("clean", 1000.0, 1)
    >>> s.t.size, round(float(s.truth[0]), 6) == round(2 * 3.141592653589793 * 28, 6)
    (2000, True)
    """
    if name not in BUILTIN:
        raise ValueError(f"signal must be one of {', '.join(BUILTIN)}, got {name!r}")
    n = round(duration * fs)
    if n < 2 or n > 10_000_000:
        raise ValueError(f"duration * fs must give 2 .. 1e7 samples, got {n}")
    t = np.arange(n) / fs
    x = derivative(t, 0)
    truth = derivative(t, order)
    rng = np.random.default_rng(seed)
    tone = 0.2 * np.sin(2 * np.pi * 200.0 * t)
    if name == "3.2.2":
        x = x + rng.uniform(-0.3, 0.3, n) + tone
    elif name == "3.3.3":
        x = x + 0.2 * rng.normal(size=n) + tone + 0.2 * rng.poisson(0.1, n)
    return Signal(t=t, x=x, truth=truth, name=BUILTIN[name])


def csv_signal(content: bytes, fs: float, name: str = "upload.csv") -> Signal:
    """A signal from CSV content: one column (samples at ``fs``) or two (time in s, samples).

    Read with :func:`jacobidiff.io.read_table` (optional header row, ``#`` comments). With
    two columns the time column must be uniform (:func:`jacobidiff.io.uniform_rate`) at the
    designer's rate ``fs`` (within 1e-6 relative).

    Raises
    ------
    ValueError
        The reader's message for unreadable content; also for fewer than 2 rows, more than
        2 columns, non-finite values or a time column whose rate is not ``fs``.
    """
    import tempfile
    from pathlib import Path

    from ..io import read_table, uniform_rate

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / Path(name).name
        path.write_bytes(content)
        try:
            _, data = read_table(path)
        except ValueError as exc:  # name the upload, not the temporary copy
            raise ValueError(str(exc).replace(str(path), name)) from None
    if data.shape[0] < 2:
        raise ValueError(f"{name}: at least 2 rows of numbers are needed, got {data.shape[0]}")
    if data.shape[1] > 2:
        raise ValueError(f"{name}: 1 column (x) or 2 (t, x) are expected, got {data.shape[1]}")
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{name} holds non-finite values")
    if data.shape[1] == 1:
        return Signal(t=np.arange(data.shape[0]) / fs, x=data[:, 0], truth=None, name=name)
    rate = uniform_rate(data[:, 0], name)
    if not math.isclose(rate, fs, rel_tol=1e-6):
        raise ValueError(f"{name}: the time column is sampled at {rate:g} Hz, not at fs = "
                         f"{fs:g} Hz; set fs to the file's rate")
    return Signal(t=data[:, 0], x=data[:, 1], truth=None, name=name)


@dataclass(frozen=True)
class Estimate:
    """The filter's estimate of a signal, on the instants it refers to.

    Attributes
    ----------
    t : ndarray
        Instants (s) the estimates refer to (sample time minus the filter's delay).
    y : ndarray
        Estimates (``nan`` where the window is not full with ``edges="nan"``).
    delay : float
        The filter's delay in seconds.
    rmse : float or None
        Root-mean-square error against the truth at those instants (finite estimates only;
        built-in signals only).
    """

    t: NDArray[np.float64]
    y: NDArray[np.float64]
    delay: float
    rmse: float | None


def estimate(filt: Filter, sig: Signal, edges: str) -> Estimate:
    """Apply ``filt`` to ``sig`` with ``edges`` and align the output (§0 convention)."""
    out = filt.apply(sig.x, edges=edges)  # type: ignore[arg-type]
    if isinstance(out, TrimmedEstimate):
        t = sig.t[0] + np.asarray(out.t)
        y = np.asarray(out.y, dtype=float)
    else:
        t = sig.t - filt.delay
        y = np.asarray(out, dtype=float)
    rmse = None
    if sig.truth is not None:
        truth = derivative(t, filt.order)
        ok = np.isfinite(y)
        if ok.any():
            rmse = float(np.sqrt(np.mean((y[ok] - truth[ok]) ** 2)))
    return Estimate(t=t, y=y, delay=filt.delay, rmse=rmse)
