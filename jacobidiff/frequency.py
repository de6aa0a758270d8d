"""Frequency responses of filters as plain result objects (SPEC §5).

A :class:`FrequencyResponse` holds the complex response of a filter *as applied* (the
output of ``apply`` aligned as documented in :mod:`jacobidiff.filters`) on a grid of
frequencies in Hz, and derives from it everything the analysis needs: magnitude in dB,
unwrapped phase, group delay, the normalized amplitude ``A(w) = |H| / |w|^n`` and the
deviation from the ideal delayed differentiator ``(j w)^n e^{-j w d}``.

Points where the response vanishes (``f = 0`` for a differentiator, exact stopband
zeros) have no phase; there the phase, the group delay and the normalized amplitude are
taken from the nearest grid point where they are defined, so no 0/0 warnings are ever
raised and the arrays stay finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ._extensions import extension

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Relative magnitude (to the largest ``|H|`` on the grid) below which the phase is undefined.
_ZERO_TOL = 1e-13


def _fill_undefined(values: NDArray[np.float64], defined: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Replace ``values[~defined]`` by the value at the nearest defined index."""
    if defined.all() or not defined.any():
        return values
    idx = np.flatnonzero(defined)
    pos = np.arange(values.size)
    right = np.clip(np.searchsorted(idx, pos), 0, idx.size - 1)
    left = np.clip(right - 1, 0, idx.size - 1)
    nearest = np.where(np.abs(idx[left] - pos) <= np.abs(idx[right] - pos), idx[left], idx[right])
    out = values.copy()
    out[~defined] = values[nearest[~defined]]
    return out


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex frequency response of a filter on a grid of frequencies.

    Attributes
    ----------
    f_hz : ndarray
        Frequencies in Hz (1-D; any order, but the derived quantities that use
        neighbours—phase unwrapping, group delay—assume an increasing grid).
    complex : ndarray
        Complex response ``H(e^{j 2 pi f / fs})`` of the filter as applied.
    fs : float
        Sampling rate in Hz (``math.inf`` for the response of a continuous kernel).
    order : int
        Derivative order ``n`` of the filter.
    delay : float
        The filter's delay ``d`` in seconds (output at ``t`` estimates ``t - d``).
    label : str
        Name of the filter, for legends.

    Examples
    --------
    >>> import numpy as np
    >>> from jacobidiff import CausalJacobi
    >>> f = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05).fir(1000.0, rule="exact")
    >>> r = f.frequency_response(np.linspace(0.0, 50.0, 6))
    >>> bool(abs(r.normalized_amplitude[1] - 1.0) < 0.05)
    True
    """

    f_hz: NDArray[np.float64]
    complex: NDArray[np.complex128]
    fs: float
    order: int
    delay: float
    label: str = ""

    def __post_init__(self) -> None:
        f = np.atleast_1d(np.asarray(self.f_hz, dtype=float))
        h = np.atleast_1d(np.asarray(self.complex, dtype=np.complex128))
        if f.ndim != 1 or f.shape != h.shape:
            raise ValueError(f"f_hz and complex must be 1-D arrays of the same length, got shapes "
                             f"{f.shape} and {h.shape}")
        object.__setattr__(self, "f_hz", f)
        object.__setattr__(self, "complex", h)

    # --- basic quantities ------------------------------------------------------------------
    @property
    def omega(self) -> NDArray[np.float64]:
        """Angular frequencies in rad/s."""
        return 2.0 * np.pi * self.f_hz

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """``|H|``."""
        return np.abs(self.complex)

    @property
    def magnitude_db(self) -> NDArray[np.float64]:
        """``20 log10 |H|`` in dB (``-inf`` where ``H = 0``, without a warning)."""
        with np.errstate(divide="ignore"):
            return np.asarray(20.0 * np.log10(self.magnitude))

    @property
    def _defined(self) -> NDArray[np.bool_]:
        mag = self.magnitude
        top = float(mag.max()) if mag.size else 0.0
        return np.asarray(mag > _ZERO_TOL * top) if top > 0 else np.zeros(mag.shape, dtype=bool)

    @property
    def phase(self) -> NDArray[np.float64]:
        """Unwrapped phase in radians.

        Points with ``H = 0`` take their nearest neighbour's value. The branch is fixed by
        the ideal differentiator: the phase at the first grid point is within ``pi`` of
        ``n pi / 2 - w d`` (so a differentiator starts near ``n * 90°``).
        """
        ang = np.unwrap(_fill_undefined(np.angle(self.complex), self._defined))
        if ang.size:
            w0 = float(self.omega[0])
            expected = self.order * np.pi / 2 - w0 * self.delay
            ang = ang + 2 * np.pi * np.round((expected - ang[0]) / (2 * np.pi))
        return np.asarray(ang)

    @property
    def phase_deg(self) -> NDArray[np.float64]:
        """Unwrapped phase in degrees."""
        return np.degrees(self.phase)

    @property
    def group_delay(self) -> NDArray[np.float64]:
        """Group delay ``-d(arg H)/dw`` in seconds.

        Computed from phase *differences* of neighbouring points,
        ``-arg(H_{k+1} conj(H_{k-1})) / (w_{k+1} - w_{k-1})`` (one-sided at the ends), which
        is exact for a linear phase whatever the magnitude does and never needs an
        unwrapped phase. Where ``H = 0`` (0 Hz for a differentiator) the value of the
        nearest defined point is used; across an exact sign change of ``H`` the value is a
        spike, as the group delay is undefined there. Needs at least two grid points (a
        single point gives ``nan``).
        """
        if self.f_hz.size < 2:
            return np.full(self.f_hz.shape, np.nan)
        defined = self._defined
        h = np.where(defined, self.complex, 0.0)
        w = self.omega
        idx = np.flatnonzero(defined)
        tau = np.zeros(w.shape)
        if idx.size >= 2:
            hd, wd = h[idx], w[idx]
            lo = np.concatenate([[0], np.arange(hd.size - 2), [hd.size - 2]])
            hi = np.concatenate([[1], np.arange(2, hd.size), [hd.size - 1]])
            tau[idx] = -np.angle(hd[hi] * np.conj(hd[lo])) / (wd[hi] - wd[lo])
        return _fill_undefined(tau, defined)

    @property
    def normalized_amplitude(self) -> NDArray[np.float64]:
        """``A(w) = |H| / |w|^n`` (``w`` in rad/s); the plain amplitude for ``n = 0``.

        For an exact differentiator ``A -> 1`` as ``w -> 0``. At ``w = 0`` (where the ratio
        is ``0/0`` for ``n >= 1``) the value of the nearest non-zero frequency is used.
        """
        mag = self.magnitude
        if self.order == 0:
            return mag
        w = np.abs(self.omega)
        nonzero = w > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.where(nonzero, mag / np.where(nonzero, w, 1.0) ** self.order, 0.0)
        return _fill_undefined(np.asarray(a, dtype=float), nonzero)

    @property
    def normalized_amplitude_db(self) -> NDArray[np.float64]:
        """``20 log10 A(w)`` in dB."""
        with np.errstate(divide="ignore"):
            return np.asarray(20.0 * np.log10(self.normalized_amplitude))

    # --- comparison with the ideal differentiator ----------------------------------------------
    def ideal(self, delay: float | None = None) -> NDArray[np.complex128]:
        """Ideal response ``(j w)^n e^{-j w d}``; ``d`` defaults to the filter's :attr:`delay`."""
        d = self.delay if delay is None else float(delay)
        w = self.omega
        return np.asarray((1j * w) ** self.order * np.exp(-1j * w * d))

    def deviation(self, delay: float | None = None) -> NDArray[np.complex128]:
        """``H(w) - (j w)^n e^{-j w d}``: the error response with respect to the ideal.

        For an input ``x``, ``|deviation(w)|`` is the amplitude of the error of the estimate
        of ``x^(n)(t - d)`` caused by a unit sinusoid at ``w``.
        """
        return np.asarray(self.complex - self.ideal(delay))

    def relative_deviation(self, delay: float | None = None) -> NDArray[np.float64]:
        """``|H - ideal| / |ideal|`` (at 0 Hz, the nearest non-zero frequency's value)."""
        ideal = np.abs(self.ideal(delay))
        ok = ideal > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(ok, np.abs(self.deviation(delay)) / np.where(ok, ideal, 1.0), 0.0)
        return _fill_undefined(np.asarray(rel, dtype=float), ok)

    def max_deviation(self, f_max: float, delay: float | None = None) -> float:
        """``max |H - ideal|`` over grid points with ``0 <= f <= f_max`` (Hz)."""
        band = (self.f_hz >= 0) & (self.f_hz <= f_max)
        if not band.any():
            raise ValueError(f"no grid frequency in [0, {f_max!r}] Hz")
        return float(np.max(np.abs(self.deviation(delay)[band])))

    def cutoff(self, reference: float | None = None) -> float:
        """``-3dB`` cutoff (Hz) located on this grid by linear interpolation.

        ``A(0+)`` is taken as ``A`` at the first positive grid frequency unless
        ``reference`` is given; use :meth:`jacobidiff.Filter.cutoff` for the exact value.
        """
        return extension("response_cutoff")(self, reference=reference)

    # --- plotting ------------------------------------------------------------------------------
    def plot(self, **kwargs: Any) -> tuple[Figure, Any]:
        """Bode plot of this response (keywords go to :func:`jacobidiff.plotting.bode_plot`).

        Returns
        -------
        (Figure, ndarray of Axes)
        """
        return extension("response_plot")([self], **kwargs)

    @property
    def nyquist(self) -> float:
        """``fs / 2`` in Hz (``inf`` for a continuous response)."""
        return self.fs / 2.0 if math.isfinite(self.fs) else math.inf
