"""The measurement type every identification model consumes: uniformly sampled joint data."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Largest accepted deviation of one time step from the mean step, relative to the mean step.
#: Real acquisition clocks stored in single-precision-ish formats jitter by ~1e-5 of a step.
TIME_STEP_TOL = 1e-3


def uniform_period(t: ArrayLike, *, name: str = "t") -> float:
    """Sampling period in seconds of the time vector ``t``, checked to be uniform.

    The period is ``(t[-1] - t[0]) / (len(t) - 1)`` (robust to per-sample jitter); every
    step must be within :data:`TIME_STEP_TOL` of it, relative.

    Raises
    ------
    ValueError
        If ``t`` has fewer than 2 samples, is not strictly increasing or not uniform.
    """
    arr = np.asarray(t, dtype=float)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"{name} must be a 1-D time vector with at least 2 samples, "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"{name} must be finite; found {float(arr[bad])!r} at sample {bad}")
    period = (arr[-1] - arr[0]) / (arr.size - 1)
    if not period > 0:
        raise ValueError(f"{name} must be increasing, got t[0]={float(arr[0])!r}, "
                         f"t[-1]={float(arr[-1])!r}")
    steps = np.diff(arr)
    dev = np.abs(steps - period) / period
    worst = int(np.argmax(dev))
    if dev[worst] > TIME_STEP_TOL:
        raise ValueError(
            f"{name} is not uniformly sampled: step {worst} -> {worst + 1} is "
            f"{float(steps[worst])!r} s, mean step {float(period)!r} s (relative deviation "
            f"{dev[worst]:.3g} > "
            f"{TIME_STEP_TOL:g})")
    return float(period)


def _column_block(name: str, x: ArrayLike, length: int) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] != length:
        raise ValueError(f"{name} must have shape ({length},) or ({length}, n_joints), "
                         f"got {np.asarray(x).shape}")
    if not np.all(np.isfinite(arr)):
        row, col = (int(v[0]) for v in np.nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} must be finite; found {float(arr[row, col])!r} at sample "
                         f"{row}, joint {col}")
    return arr


class UniformlySampled:
    """Sampling period, rate and length of a record with uniform time stamps ``t``."""

    t: NDArray[np.float64]

    @property
    def Ts(self) -> float:
        """Sampling period in seconds, ``(t[-1] - t[0]) / (samples - 1)``."""
        return uniform_period(self.t)

    @property
    def fs(self) -> float:
        """Sampling rate in Hz."""
        return 1.0 / self.Ts

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.t.size)


@dataclass(frozen=True, eq=False)
class Measurement(UniformlySampled):
    """Uniformly sampled joint positions and joint forces/torques of one experiment.

    Parameters
    ----------
    t : array_like, shape (samples,)
        Time stamps in seconds, uniformly spaced (see :func:`uniform_period`).
    q : array_like, shape (samples,) or (samples, n_joints)
        Measured joint positions, in ``q_units``.
    tau : array_like, same shape as ``q``
        Measured joint forces or torques (the left-hand side of the inverse dynamic
        model), in ``tau_units``.
    q_units, tau_units : tuple of str, optional
        Units per joint. Default: revolute joints, ``"rad"`` and ``"N m"`` for every
        joint; a prismatic joint passes its own, e.g. ``("m",)`` and ``("N",)``.
    name : str, optional
        Label used in tables and plots.

    Notes
    -----
    ``q`` and ``tau`` are stored as 2-D arrays with time on axis 0.

    Examples
    --------
    >>> import numpy as np
    >>> from robid.datasets import Measurement
    >>> t = np.arange(100) / 100.0
    >>> m = Measurement(t, np.zeros((100, 2)), np.zeros((100, 2)))
    >>> m.q_units, m.tau_units
    (('rad', 'rad'), ('N m', 'N m'))
    >>> Measurement(t, np.zeros(100), np.zeros(100), q_units=("m",), tau_units=("N",)).q_units
    ('m',)
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    tau: NDArray[np.float64]
    q_units: tuple[str, ...] | None = None
    tau_units: tuple[str, ...] | None = None
    name: str = ""

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        uniform_period(t)
        q = _column_block("q", self.q, t.size)
        tau = _column_block("tau", self.tau, t.size)
        if tau.shape != q.shape:
            raise ValueError(f"tau must have the shape of q {q.shape}, got {tau.shape}")
        defaults = {"q_units": ("rad",) * q.shape[1], "tau_units": ("N m",) * q.shape[1]}
        for label in defaults:
            if getattr(self, label) is None:
                object.__setattr__(self, label, defaults[label])
        for label, units in (("q_units", self.q_units), ("tau_units", self.tau_units)):
            if not isinstance(units, tuple) or len(units) != q.shape[1] or not all(
                    isinstance(u, str) for u in units):
                raise ValueError(f"{label} must be a tuple of {q.shape[1]} unit strings, "
                                 f"got {units!r}")
        for arr in (t, q, tau):
            arr.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "tau", tau)

    @property
    def n_joints(self) -> int:
        """Number of joints (columns of :attr:`q`)."""
        return int(self.q.shape[1])
