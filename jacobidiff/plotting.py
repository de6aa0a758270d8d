"""Bode plots of any mix of filters and frequency responses (compute, then plot).

Matplotlib is imported inside the function; nothing is ever shown (the caller decides
whether to ``show`` or ``savefig`` the returned figure).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validation as check
from ._extensions import register_filter_extension

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .filters import Filter
    from .frequency import FrequencyResponse
    from .pareto import ParetoFront

UNITS: tuple[str, ...] = ("Hz", "rad/s")
MAGNITUDES: tuple[str, ...] = ("dB", "normalized", "linear")


def _responses(items: Sequence[Filter | FrequencyResponse],
               f_hz: ArrayLike | None) -> list[FrequencyResponse]:
    from .filters import Filter
    from .frequency import FrequencyResponse

    if isinstance(items, (Filter, FrequencyResponse)):
        items = [items]
    out: list[FrequencyResponse] = []
    grid: NDArray[np.float64] | None
    fs_values = [it.fs for it in items if isinstance(it, Filter)]
    if f_hz is None and fs_values:
        top = max(fs_values) / 2
        grid = np.linspace(0.0, top, 4001)[1:]
    else:
        grid = None if f_hz is None else np.asarray(f_hz, dtype=float)
    for it in items:
        if isinstance(it, FrequencyResponse):
            out.append(it)
        elif isinstance(it, Filter):
            assert grid is not None
            g = grid[grid <= it.fs / 2] if f_hz is None else grid
            out.append(it.frequency_response(g))
        else:
            raise TypeError(f"bode_plot takes filters or FrequencyResponse objects, got "
                            f"{type(it).__name__}")
    if not out:
        raise ValueError("bode_plot needs at least one filter or response")
    return out


def bode_plot(items: Sequence[Filter | FrequencyResponse] | Filter | FrequencyResponse,
              f_hz: ArrayLike | None = None, *, units: str = "Hz", magnitude: str = "dB",
              ideal: bool = True, log_frequency: bool = False, phase: bool = True,
              axes: Any = None, title: str | None = None,
              labels: Sequence[str] | None = None, db_range: float = 160.0
              ) -> tuple[Figure, Any]:
    """Overlay the Bode plots of filters and responses with the ideal ``(j w)^n`` reference.

    Parameters
    ----------
    items : filter, FrequencyResponse, or a sequence of them
        Filters are evaluated on ``f_hz``; responses are drawn on their own grid.
    f_hz : array_like, optional
        Frequencies in Hz for the filters (default: 4000 points up to the largest
        Nyquist frequency; each filter up to its own).
    units : {"Hz", "rad/s"}, default "Hz"
        Frequency axis units.
    magnitude : {"dB", "normalized", "linear"}, default "dB"
        ``20 log10 |H|``, the normalized amplitude ``|H| / |w|^n`` (linear scale, the ideal
        is 1), or ``|H|``.
    ideal : bool, default True
        Draw ``|(j w)^n|`` (and its phase ``n * 90°``) for every derivative order present.
    log_frequency : bool, default False
        Logarithmic frequency axis (non-positive frequencies are dropped).
    phase : bool, default True
        Add the unwrapped-phase panel (degrees).
    axes : Axes or sequence of Axes, optional
        Draw into these (one for magnitude, and one for phase if ``phase``).
    title : str, optional
        Figure title.
    labels : sequence of str, optional
        Legend entries (default: each filter's name).
    db_range : float, default 160
        Span of the dB axis below the largest magnitude drawn (``magnitude="dB"``).

    Returns
    -------
    (Figure, ndarray of Axes)
        The magnitude axes first.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from jacobidiff import CausalJacobi, bode_plot
    >>> f = CausalJacobi(order=1, kappa=2.0, mu=2.0, q=1, T=0.05).fir(1000.0, rule="exact")
    >>> fig, axes = bode_plot([f])
    >>> len(axes)
    2
    """
    import matplotlib.pyplot as plt

    check.choice("units", units, UNITS)
    check.choice("magnitude", magnitude, MAGNITUDES)
    resp = _responses(items, f_hz)  # type: ignore[arg-type]
    if labels is not None and len(labels) != len(resp):
        raise ValueError(f"labels must have one entry per item ({len(resp)}), got {len(labels)}")
    nrows = 2 if phase else 1
    if axes is None:
        fig, ax = plt.subplots(nrows, 1, sharex=True, figsize=(7.0, 2.6 * nrows + 0.6),
                               squeeze=False)
        ax = ax[:, 0]
    else:
        ax = np.atleast_1d(np.asarray(axes, dtype=object))
        if ax.size != nrows:
            raise ValueError(f"axes must hold {nrows} Axes, got {ax.size}")
        fig = ax[0].figure
    scale = 1.0 if units == "Hz" else 2 * math.pi

    def ydata(r: FrequencyResponse) -> Any:
        if magnitude == "dB":
            return r.magnitude_db
        if magnitude == "normalized":
            return r.normalized_amplitude
        return r.magnitude

    for i, r in enumerate(resp):
        keep = r.f_hz > 0 if log_frequency else np.ones(r.f_hz.shape, dtype=bool)
        x = r.f_hz[keep] * scale
        label = labels[i] if labels is not None else r.label
        y = np.asarray(ydata(r), dtype=float)[keep]
        y = np.where(np.isfinite(y), y, np.nan)
        line = ax[0].plot(x, y, label=label, lw=1.2)[0]
        if phase:
            ax[1].plot(x, r.phase_deg[keep], color=line.get_color(), lw=1.2)
    if ideal:
        lo = min(float(np.min(r.f_hz)) for r in resp)
        hi = max(float(np.max(r.f_hz)) for r in resp)
        fgrid = (np.geomspace(max(lo, hi * 1e-5), hi, 400) if log_frequency
                 else np.linspace(lo, hi, 400))
        for n in sorted({r.order for r in resp}):
            w = 2 * math.pi * np.abs(fgrid)  # |j w|^n: two-sided grids (complex taps) too
            with np.errstate(divide="ignore"):
                mag = {"dB": 20 * n * np.log10(w), "normalized": np.ones_like(w),
                       "linear": w ** n}[magnitude]
            mag = np.where(np.isfinite(mag), mag, np.nan)
            ax[0].plot(fgrid * scale, mag, "k--", lw=0.9, label=f"ideal (jω)^{n}")
            if phase:
                ax[1].plot(fgrid * scale, np.full_like(fgrid, 90.0 * n), "k--", lw=0.9)
    if magnitude == "dB":
        tops = [float(np.nanmax(np.where(np.isfinite(r.magnitude_db), r.magnitude_db, np.nan)))
                for r in resp if np.any(np.isfinite(r.magnitude_db))]
        if tops:
            top = max(tops)
            ax[0].set_ylim(top - db_range, top + 10.0)
    ax[0].set_ylabel({"dB": "magnitude (dB)", "normalized": "|H| / |ω|^n",
                      "linear": "|H|"}[magnitude])
    ax[0].grid(True, alpha=0.3)
    ax[0].legend(fontsize=7, loc="best")
    if phase:
        ax[1].set_ylabel("phase (deg, unwrapped)")
        ax[1].grid(True, alpha=0.3)
    ax[-1].set_xlabel(f"frequency ({units})")
    if log_frequency:
        for a in ax:
            a.set_xscale("log")
    if title:
        fig.suptitle(title)
    return fig, ax


register_filter_extension("response_plot", bode_plot)


def pareto_plot(front: ParetoFront, ax: Any = None) -> tuple[Figure, Any]:
    """Draw a :class:`~jacobidiff.pareto.ParetoFront`: noise gain against window or delay.

    Central fronts: noise gain against window length (taps). Causal fronts: noise gain
    against delay (ms), the marker size growing with the window. Every candidate is a grey
    dot; the non-dominated ones are coloured by their stopband attenuation (dB) and, when
    there are at most 30, labelled ``kappa, q`` (``kappa/mu, q`` when they differ). The
    noise axis spans the front; dominated candidates far above it are left out of view.

    Parameters
    ----------
    front : ParetoFront
        Result of :func:`jacobidiff.pareto`.
    ax : Axes, optional
        Draw into this axes (default: a new figure).

    Returns
    -------
    (Figure, Axes)

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from jacobidiff import pareto
    >>> from jacobidiff.plotting import pareto_plot
    >>> fig, ax = pareto_plot(pareto(1, 20.0, 1000.0, kappas=(1.0, 2.0), qs=(1, 4)))
    >>> ax.get_xlabel()
    'window (taps)'
    """
    import matplotlib.pyplot as plt

    from .pareto import ParetoFront

    if not isinstance(front, ParetoFront):
        raise TypeError(f"front must be a ParetoFront, got {type(front).__name__}")
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.2))
    else:
        fig = ax.figure
    causal = front.kind == "causal"

    def xs(points: Sequence[Any]) -> NDArray[np.float64]:
        return np.array([1e3 * p.delay if causal else p.ntaps for p in points], dtype=float)

    ax.scatter(xs(front.candidates), [p.noise_l2 for p in front.candidates], s=10,
               color="0.75", label="dominated", zorder=1)
    att = np.array([p.attenuation for p in front.table], dtype=float)
    taps = np.array([p.ntaps for p in front.table], dtype=float)
    sizes = 15.0 + 150.0 * taps / taps.max() if causal else np.full(taps.shape, 40.0)
    gains = np.array([p.noise_l2 for p in front.table], dtype=float)
    points = ax.scatter(xs(front.table), gains, c=np.nan_to_num(att, nan=0.0), s=sizes,
                        cmap="viridis", edgecolors="k", linewidths=0.5,
                        label="non-dominated", zorder=2)
    if len(front.table) <= 30:
        for p, x in zip(front.table, xs(front.table), strict=True):
            ka = f"{p.kappa:g}" if p.kappa == p.mu else f"{p.kappa:g}/{p.mu:g}"
            ax.annotate(f"{ka}, {p.q}", (x, p.noise_l2), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
    span = float(gains.max() - gains.min()) or float(gains.max())
    ax.set_ylim(float(gains.min()) - 0.1 * span, float(gains.max()) + 0.25 * span)
    fig.colorbar(points, ax=ax, label=f"attenuation beyond {front.stopband:g} Hz (dB)")
    ax.set_xlabel("delay (ms)" if causal else "window (taps)")
    ax.set_ylabel("noise gain sqrt(Σh²)")
    labels = "κ/μ, q; size: window" if causal else "κ, q"
    ax.set_title(f"{front.kind} Jacobi, order {front.order}, cutoff {front.target:g} Hz at "
                 f"{front.fs:g} Hz ({labels})", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return fig, ax
