"""The automatic choice of a Jacobi differentiator (SPEC §11): candidate search and ranking.

:func:`jacobidiff.design` calls :func:`search` when any of ``kappa``, ``mu``, ``q``, ``xi``
is left free or a constraint is given. The search, for a derivative order, a kind, a target
``-3dB`` cutoff ``f_c`` and a rate ``fs``:

1. **Families.** Every free parameter takes the values of its grid: ``kappa, mu`` in
   ``kappas`` (default ``0, 0.5, 1, 2, 3, 4``; tied ``kappa = mu`` for central designs
   when both are free, independent for causal ones), ``q`` in ``qs`` (default ``0 .. 30``
   for central designs; ``0 .. 6, 8, 10, 12, 15, 20, 25, 30`` for causal ones, refined to
   the neighbours of the best), ``xi`` the optimal root (and its reduction to meet
   ``max_delay``).
2. **Screening without realizing at the user's rate.** Each family is realized once at a
   reference window of ``N_REF`` intervals (cached by kind, order, ``kappa, mu, q, xi``;
   all the families of a search are computed together: their roots in one batched
   eigensolve, the taps of one exactness degree in one batched solve, one FFT). The
   continuous kernel's cutoff scales as ``1/T``, so its normalized cutoff
   ``nu_c = f_c T`` gives the window ``N ≈ nu_c fs / f_c`` and its normalized response
   predicts the objective (MSE, noise gains, delay, attenuation) at that window before
   anything else is computed.
3. **Exact evaluation of the best few.** The ``FINALISTS`` best families (and those
   tied with them) are realized at ``fs`` with the exact rule (and the rejected
   frequencies), their window moved to the one whose realized cutoff is closest to the
   target, and every objective and constraint is measured on the realized taps
   (:func:`jacobidiff.spectra.predicted_mse` for the MSE, edges included when the record
   length is known).
4. **Ranking and relaxation.** Candidates meeting every constraint are ranked by the
   objective. When none does, the constraints are relaxed in the order
   ``min_attenuation``, ``max_delay``, ``cutoff`` (the least important first): among the
   candidates the closest to meeting a constraint are kept and the constraint is recorded
   as relaxed.

The default models when none is given: the signal is flat (one-sided density 1) up to the
target cutoff and zero above — the "band-limited signal" a cutoff stands for — and the
noise is white with the same density, i.e. the cutoff is where the signal meets the noise
floor. When only one model is given, the other is set to the same density at the cutoff.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy import special

from . import _validation as check
from .designs import CausalJacobi, CentralJacobi, optimal_xi
from .discretization import WeightedFit, fit_weights, tap_positions
from .filters import FIRFilter
from .polynomials import shifted_jacobi_roots
from .rejection import batch_taps, constrained_taps, fit_taps
from .spectra import Spectrum, band_limited, tap_mse, white_noise

if TYPE_CHECKING:
    from .designs import _JacobiBase

#: Reference window (sampling intervals) of the normalized family profiles.
N_REF = 256
#: Frequency grid of the profiles: ``PROFILE_GRID`` points per reference sampling rate.
PROFILE_GRID = 4096
#: Subsampling of the profile grid used by the screening integrals.
_SCREEN_STRIDE = 2
#: Families realized exactly at the user's rate after screening.
FINALISTS = 6
#: Largest window considered (sampling intervals) when the record length is not given.
N_LIMIT = 100_000
#: Default grids.
KAPPAS: tuple[float, ...] = (0.0, 0.5, 1.0, 2.0, 3.0, 4.0)
QS_CENTRAL: tuple[int, ...] = tuple(range(31))
QS_CAUSAL: tuple[int, ...] = (0, 1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30)
#: Inner (edge) designs of central filters: ``(kappa = mu, q)``.
EDGE_FAMILIES: tuple[tuple[float, int], ...] = tuple((k, q) for k in (0.0, 1.0, 2.0, 4.0)
                                                     for q in (0, 1, 2, 4))
#: Names of the objectives.
OBJECTIVES: tuple[str, ...] = ("mse", "noise_l2", "noise_l1", "delay", "attenuation")
#: Relaxation order (first relaxed first).
RELAX_ORDER: tuple[str, ...] = ("min_attenuation", "max_delay", "cutoff")
#: Relative distance from the target of a family's predicted cutoff beyond which the
#: screening ranks it after the families predicted to reach the target.
CUTOFF_SLACK = 0.1


class DesignRelaxedWarning(UserWarning):
    """An automatic design could not meet every constraint; the message names what was
    relaxed (also in ``Design.relaxed``)."""


@dataclass(frozen=True)
class Candidate:
    """One evaluated design: a row of the runner-up table (units: Hz, s, dB).

    ``attenuation`` is ``-20 log10`` of the largest normalized amplitude
    ``|H(f)| / (2 pi f)^n`` beyond the stopband edge (``nan`` without one);
    ``objective_value`` is the ranked quantity (for ``"attenuation"`` the attenuation
    itself, larger is better).
    """

    kind: str
    kappa: float
    mu: float
    q: int
    xi: float
    N: int
    cutoff: float
    delay: float
    noise_l1: float
    noise_l2: float
    attenuation: float
    predicted_mse: float
    objective_value: float
    feasible: bool

    #: Column names of :meth:`row`.
    COLUMNS = ("kind", "kappa", "mu", "q", "xi", "N", "cutoff_hz", "delay_s", "noise_l1",
               "noise_l2", "attenuation_db", "predicted_mse", "objective", "feasible")

    def row(self) -> tuple[str | float | int | bool, ...]:
        """The fields in :attr:`COLUMNS` order."""
        return (self.kind, self.kappa, self.mu, self.q, self.xi, self.N, self.cutoff,
                self.delay, self.noise_l1, self.noise_l2, self.attenuation,
                self.predicted_mse, self.objective_value, self.feasible)


@dataclass(frozen=True)
class Request:
    """A validated :func:`jacobidiff.design` request with every default resolved."""

    order: int
    target: float
    fs: float
    kind: str
    kappa: float | None
    mu: float | None
    q: int | None
    xi: float | str | None
    rule: str
    minimize: str
    signal: Spectrum
    noise: Spectrum
    max_delay: float | None
    min_attenuation: float | None
    stopband: float | None
    samples: int | None
    reject: tuple[float, ...]
    kappas: tuple[float, ...]
    qs: tuple[int, ...] | None
    free_window: bool = False

    @property
    def step(self) -> int:
        return 2 if self.kind == "central" else 1


@dataclass(frozen=True)
class Outcome:
    """What :func:`search` found: the filter, its record, the ranking and the notes."""

    filter: FIRFilter
    best: Candidate
    runners_up: tuple[Candidate, ...]
    active_constraints: tuple[str, ...]
    relaxed: tuple[str, ...]
    edge_filter: FIRFilter | None
    step_cutoffs: tuple[float, float]


def default_models(target: float, fs: float, signal: Spectrum | None,
                   noise: Spectrum | None) -> tuple[Spectrum, Spectrum]:
    """The signal and noise models used when one or both are not given (module docs)."""
    if signal is None and noise is None:
        return _default_pair(float(target), float(fs))
    if noise is None:
        assert signal is not None
        level = float(signal.psd(np.array([target]), fs)[0])
        if level <= 0.0:
            level = signal.variance(fs) / target
        return signal, white_noise(math.sqrt(level * fs / 2.0))
    if signal is None:
        level = float(noise.psd(np.array([target]), fs)[0])
        if level <= 0.0:
            level = max(noise.variance(fs), 1e-300) * 2.0 / fs
        return band_limited(target, level), noise
    return signal, noise


@functools.lru_cache(maxsize=64)
def _default_pair(target: float, fs: float) -> tuple[Spectrum, Spectrum]:
    # cached: the same model objects for the same request, so caches keyed by them hit
    return band_limited(target, 1.0), white_noise(math.sqrt(fs / 2.0))


# --- families and their normalized profiles ---------------------------------------------
Family = tuple[float, float, int, "float | str"]


def _design(kind: str, order: int, kappa: float, mu: float, q: int, xi: float | str,
            N: int) -> CausalJacobi | CentralJacobi:
    if kind == "central":
        return CentralJacobi(order=order, kappa=kappa, mu=mu, q=q, N=N)
    return CausalJacobi(order=order, kappa=kappa, mu=mu, q=q, N=N, xi=xi)  # type: ignore[arg-type]


def _xi_value(kind: str, order: int, kappa: float, mu: float, q: int, xi: float | str) -> float:
    if kind == "central":
        return 0.5
    return optimal_xi(order, kappa, mu, q) if xi == "optimal" else float(xi)


@functools.lru_cache(maxsize=4096)
def _degree(kind: str, order: int, kappa: float, mu: float, q: int, xi: float | str) -> int:
    d = _design(kind, order, kappa, mu, q, xi, 2 * (order + q + 2))
    if kind == "causal" and not isinstance(xi, str):
        # exactness_degree compares xi with every root of P_(q+1); below the smallest root
        # (optimal_xi, cached) that one is the nearest, so the roots need not be recomputed
        root = optimal_xi(order, kappa, mu, q)
        if float(xi) <= root:
            return order + q + 1 if abs(root - float(xi)) <= 1e-12 else order + q
    return d.exactness_degree


def shifted_roots_batch(n: int, alpha: NDArray[np.float64],
                        beta: NDArray[np.float64]) -> NDArray[np.float64]:
    """Roots on (0, 1), ascending, of ``P_n^(alpha, beta)`` for every pair (one row each).

    The eigenvalues of the Jacobi matrices (Golub–Welsch, one batched symmetric eigensolve)
    polished by one Newton step, as :func:`scipy.special.roots_jacobi` does one pair at a
    time; the same roots as :func:`jacobidiff.polynomials.shifted_jacobi_roots` to
    rounding. A row that is not finite is computed by that function.
    """
    a = np.asarray(alpha, dtype=float)[:, None]
    b = np.asarray(beta, dtype=float)[:, None]
    k = np.arange(n)
    s = 2.0 * k + a + b
    with np.errstate(divide="ignore", invalid="ignore"):
        diag = (b * b - a * a) / (s * (s + 2.0))
        diag[:, 0] = ((b - a) / (a + b + 2.0))[:, 0]
        j = k[1:]
        sj = s[:, 1:]
        off = np.sqrt(4.0 * j * (j + a) * (j + b) * (j + a + b)
                      / (sj * sj * (sj + 1.0) * (sj - 1.0)))
        jac = np.zeros((a.shape[0], n, n))
        jac[:, k, k] = diag
        jac[:, j, j - 1] = off
        jac[:, j - 1, j] = off
        ok = np.all(np.isfinite(jac), axis=(1, 2))
        jac[~ok] = np.eye(n)
        x = np.linalg.eigvalsh(jac)
        y = special.eval_jacobi(n, a, b, x)
        dy = 0.5 * (n + a + b + 1.0) * special.eval_jacobi(n - 1, a + 1.0, b + 1.0, x)
        x = np.sort((x - y / dy + 1.0) / 2.0, axis=1)
    ok &= np.all(np.isfinite(x), axis=1)
    for i in np.flatnonzero(~ok):
        x[i] = shifted_jacobi_roots(n, float(a[i, 0]), float(b[i, 0]))
    return np.asarray(x)


_META: dict[tuple[str, int, float, float, int, float | str], tuple[int, float] | None] = {}


def _family_meta(kind: str, order: int, fams: Sequence[Family]
                 ) -> list[tuple[int, float] | None]:
    """``(exactness degree, xi)`` of every family (``None`` if it is not a valid design).

    The values of :func:`_degree` and :func:`_xi_value`, with the roots of all the
    families' ``P_(q+1)^(mu+n, kappa+n)`` computed together (:func:`shifted_roots_batch`);
    cached.
    """
    todo = [fam for fam in dict.fromkeys(fams) if (kind, order, *fam) not in _META]
    valid: dict[tuple[float, float, float | str], bool] = {}
    by_n: dict[int, list[Family]] = {}
    for fam in todo:
        kappa, mu, q, xi = fam
        vkey = (kappa, mu, xi)
        if vkey not in valid:
            try:
                _design(kind, order, kappa, mu, 0, xi, 2 * (order + 2))
                valid[vkey] = True
            except ValueError:
                valid[vkey] = False
        try:
            check.integer("q", q, low=0, high=check.MAX_Q)
        except ValueError:
            _META[(kind, order, *fam)] = None
            continue
        if not valid[vkey]:
            _META[(kind, order, *fam)] = None
            continue
        by_n.setdefault(q + 1, []).append(fam)
    for n, group in by_n.items():
        roots = shifted_roots_batch(n, np.array([f[1] + order for f in group]),
                                    np.array([f[0] + order for f in group]))
        for fam, root in zip(group, roots, strict=True):
            q, xi = fam[2], fam[3]
            if kind == "central":
                xv = 0.5
            else:
                xv = float(root[0]) if xi == "optimal" else float(xi)
            if kind == "causal" and xi == "optimal":
                degree = order + q + 1
            else:
                degree = order + q + 1 if np.any(np.abs(root - xv) <= 1e-12) else order + q
            _META[(kind, order, *fam)] = (degree, xv)
    out = [_META[(kind, order, *fam)] for fam in fams]
    if len(_META) > 4 * _PROFILE_CACHE_SIZE:
        _META.clear()  # small entries; a bound, not a policy
    return out


def fast_taps(kind: str, order: int, kappa: float, mu: float, q: int, xi: float | str, N: int,
              fs: float, reject_hz: tuple[float, ...] = ()) -> tuple[NDArray[np.float64], float]:
    """Exact-rule taps of a family at window ``N`` (and exact zeros at ``reject_hz``).

    Returns ``(taps, lag)``, ``lag`` the estimated instant in samples before the newest
    sample. The taps equal ``design.fir(fs, "exact").taps`` to rounding when nothing is
    rejected.
    """
    degree = _degree(kind, order, kappa, mu, q, xi)
    lag = _xi_value(kind, order, kappa, mu, q, xi) * N
    weights = fit_weights(tap_positions(N, "exact"), 0.5 / N, mu, kappa)
    omegas = [2.0 * math.pi * f / fs for f in reject_hz]
    return constrained_taps(weights, order, degree, lag, fs, omegas), lag


@dataclass(frozen=True)
class Profile:
    """A family realized at ``N_REF`` intervals and ``fs = N_REF`` (so ``T = 1``).

    ``nu`` cycles per window (every ``_SCREEN_STRIDE``-th point of the ``PROFILE_GRID``
    grid, the points the screening integrates over); ``err2 = |G - (j 2 pi nu)^n|^2`` and
    ``gain2 = |G|^2`` there (``G`` the response relative to the estimated instant);
    ``nu_c`` the normalized ``-3dB`` cutoff (interpolated on the full grid); ``l2sq`` and
    ``l1`` the noise gains of the reference taps.
    """

    nu: NDArray[np.float64]
    err2: NDArray[np.float64]
    gain2: NDArray[np.float64]
    nu_c: float
    l2sq: float
    l1: float
    xi: float
    degree: int


#: Largest number of profiles kept in memory (oldest evicted first).
_PROFILE_CACHE_SIZE = 8192
_PROFILES: dict[tuple[str, int, float, float, int, float | str], Profile | None] = {}


def clear_profile_cache() -> None:
    """Forget every computed family profile (the next search recomputes them)."""
    _PROFILES.clear()
    _META.clear()


def profile(kind: str, order: int, kappa: float, mu: float, q: int,
            xi: float | str) -> Profile | None:
    """The normalized profile of a family (``None`` if it cannot be realized); cached."""
    key = (kind, order, kappa, mu, q, xi)
    if key not in _PROFILES:
        _compute_profiles(kind, order, [(kappa, mu, q, xi)])
    return _PROFILES[key]


def _ref_weights(kappa: float, mu: float) -> NDArray[np.float64] | None:
    try:
        return fit_weights(tap_positions(N_REF, "exact"), 0.5 / N_REF, mu, kappa)
    except ValueError:
        return None


def _compute_profiles(kind: str, order: int, fams: Sequence[Family]
                      ) -> tuple[list[Profile | None], NDArray[np.float64],
                                 NDArray[np.float64]]:
    """Profiles of ``fams`` computed together and cached (see :class:`Profile`).

    Returns the profiles (``None`` for a family that cannot be realized) and the stacked
    ``err2`` and ``gain2`` of the realized ones, in order. The taps of the families of one
    exactness degree come from one batched solve (:func:`jacobidiff.rejection.batch_taps`)
    and every response from one FFT: the same values as one family at a time, to rounding.
    """
    n_ref = N_REF
    m = PROFILE_GRID
    weights: dict[tuple[float, float], NDArray[np.float64] | None] = {}
    meta: list[tuple[int, float, float] | None] = []  # (degree, xi, lag) per family
    for (kappa, mu, _, _), fm in zip(fams, _family_meta(kind, order, fams), strict=True):
        if fm is None:
            meta.append(None)
            continue
        degree, xv = fm
        if (kappa, mu) not in weights:
            weights[kappa, mu] = _ref_weights(kappa, mu)
        meta.append(None if weights[kappa, mu] is None else (degree, xv, xv * n_ref))
    taps = np.full((len(fams), n_ref + 1), np.nan)
    by_degree: dict[int, list[int]] = {}
    for i, item in enumerate(meta):
        if item is not None:
            by_degree.setdefault(item[0], []).append(i)
    for degree, rows in by_degree.items():
        w = np.stack([weights[fams[i][0], fams[i][1]] for i in rows])  # type: ignore[misc]
        lags = np.array([meta[i][2] for i in rows])  # type: ignore[index]
        try:
            taps[rows] = batch_taps(w, order, degree, lags, float(n_ref))
        except ValueError:
            continue
    good = [i for i, item in enumerate(meta)
            if item is not None and bool(np.all(np.isfinite(taps[i])))]
    h = taps[good]
    lag = np.array([meta[i][2] for i in good])  # type: ignore[index]
    k = np.arange(m // 2 + 1)
    nu = k * n_ref / m
    spec = np.fft.rfft(h, n=m, axis=-1)
    # the -3 dB crossing on the full grid (the modulus needs no phase), looked for in the
    # first columns, then in the rest for the families that have not crossed there
    ideal_amp = (2 * np.pi * nu[1:]) ** order
    head = min(k.size - 1, 512)

    def amplitude(rows: NDArray[np.intp] | slice, cols: slice) -> NDArray[np.float64]:
        part = spec[rows, cols]
        return np.asarray(np.sqrt(part.real ** 2 + part.imag ** 2)
                          / ideal_amp[cols.start - 1:cols.stop - 1])

    amp = amplitude(slice(None), slice(1, head + 1))
    below = amp < 1.0 / math.sqrt(2.0)
    reached = np.any(below, axis=1)
    late = np.flatnonzero(~reached)
    if late.size and head < k.size - 1:
        amp = np.concatenate([amp, np.full((amp.shape[0], k.size - 1 - head), np.nan)], axis=1)
        amp[late, head:] = amplitude(late, slice(head + 1, k.size))
        below = amp < 1.0 / math.sqrt(2.0)
        reached = np.any(below, axis=1)
    # the screening grid: the response relative to the estimated instant, one phase per
    # distinct lag (central designs share one), in real arithmetic (cheaper than exp)
    stride = _SCREEN_STRIDE
    ks = k[::stride]
    sub = spec[:, ::stride]
    lags, which = np.unique(lag, return_inverse=True)
    if 2 * lags.size > lag.size:
        lags, which = lag, np.arange(lag.size)  # mostly distinct: no gather
    theta = 2.0 * np.pi * lags[:, None] * ks / m
    cos, sin = np.cos(theta), np.sin(theta)
    if lags.size != lag.size:
        cos, sin = cos[which], sin[which]
    sr, si = sub.real, sub.imag
    gain2 = sr * sr
    gain2 += si * si
    ideal = (2j * np.pi * nu[::stride]) ** order
    re = sr * cos
    re -= si * sin
    re -= ideal.real
    im = sr * sin
    im += si * cos
    im -= ideal.imag
    re *= re
    im *= im
    err2 = re
    err2 += im
    nu_s = nu[::stride]
    l2sq = np.sum(h * h, axis=1)
    l1 = np.sum(np.abs(h), axis=1)
    for arr in (nu_s, err2, gain2):
        arr.setflags(write=False)
    # linear interpolation of the crossing between the last point above and the first below
    first = np.argmax(below, axis=1)  # j - 1 for the first point j of amp below -3 dB
    idx = np.arange(first.size)
    a1 = amp[idx, first]
    a0 = np.where(first >= 1, amp[idx, np.maximum(first - 1, 0)], 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(a0 != a1, (a0 - 1.0 / math.sqrt(2.0)) / (a0 - a1), 0.0)
    nu_c = nu[first] + frac * (nu[1] - nu[0])
    out: list[Profile | None] = [None] * len(fams)
    keep = []
    for r, i in enumerate(good):
        if not reached[r]:
            continue
        keep.append(r)
        degree, xv, _ = meta[i]  # type: ignore[misc]
        out[i] = Profile(nu=nu_s, err2=err2[r], gain2=gain2[r], nu_c=float(nu_c[r]),
                         l2sq=float(l2sq[r]), l1=float(l1[r]), xi=xv, degree=degree)
    for fam, prof in zip(fams, out, strict=True):
        if len(_PROFILES) >= _PROFILE_CACHE_SIZE:
            del _PROFILES[next(iter(_PROFILES))]
        _PROFILES[(kind, order, *fam)] = prof
    return out, err2[keep], gain2[keep]


def families(req: Request) -> list[Family]:
    """The parameter combinations searched (module docs, step 1)."""
    qs = req.qs if req.qs is not None else (QS_CENTRAL if req.kind == "central" else QS_CAUSAL)
    q_values = (req.q,) if req.q is not None else qs
    if req.kappa is not None and req.mu is not None:
        pairs = [(req.kappa, req.mu)]
    elif req.kappa is not None:
        pairs = [(req.kappa, m) for m in req.kappas]
    elif req.mu is not None:
        pairs = [(k, req.mu) for k in req.kappas]
    elif req.kind == "central":
        pairs = [(k, k) for k in req.kappas]
    else:
        pairs = [(k, m) for k in req.kappas for m in req.kappas]
    xi: float | str = "optimal" if req.xi is None or req.kind == "central" else req.xi
    if req.kind == "causal" and req.xi is None and req.minimize == "delay":
        xi = 0.0  # a free xi minimizing the delay: the delay-free estimators
    xis: tuple[float | str, ...] = (xi,)
    if req.kind == "causal" and req.xi is None and req.max_delay is not None and xi != 0.0:
        xis = (xi, 0.0)  # the delay-free estimators always meet max_delay
    out: list[Family] = []
    seen: set[tuple[float, float, int, float]] = set()
    grid: list[Family] = [(float(k), float(m), int(q), x) for k, m in pairs
                          for q in sorted(q_values) for x in xis]
    for fam, fm in zip(grid, _family_meta(req.kind, req.order, grid), strict=True):
        if fm is None:
            continue
        key = (fam[0], fam[1], fm[0], fm[1])
        if req.rule == "exact" and key in seen:
            continue  # same weights, degree and instant: the same exact taps
        seen.add(key)
        out.append(fam)
    return out


# --- screening --------------------------------------------------------------------------
def _snap(N: float, req: Request, n_min: int, n_max: int) -> int:
    step = req.step
    n = math.floor(float(N) / step + 0.5) * step
    n = max(n, n_min + (-n_min) % step)
    return min(n, n_max - (n_max % step))


def _window_limits(req: Request, degree: int) -> tuple[int, int]:
    n_min = max(1, degree + 2 * len(req.reject))
    n_max = N_LIMIT if req.samples is None else req.samples - 1
    return n_min, n_max


@dataclass(frozen=True)
class _Stack:
    """Profiles of a list of families as arrays (rows: families), for vectorized screening."""

    fams: tuple[Family, ...]
    nu: NDArray[np.float64]
    err2: NDArray[np.float64]
    gain2: NDArray[np.float64]
    nu_c: NDArray[np.float64]
    l2sq: NDArray[np.float64]
    l1: NDArray[np.float64]
    xi: NDArray[np.float64]
    degree: NDArray[np.int64]


@functools.lru_cache(maxsize=64)
def _stack(kind: str, order: int, fams: tuple[Family, ...]) -> _Stack:
    todo = [fam for fam in fams if (kind, order, *fam) not in _PROFILES]
    if len(todo) == len(fams) and len(set(fams)) == len(fams):
        # nothing cached (the first search of a process): one batch, its arrays used directly
        profs, err2, gain2 = _compute_profiles(kind, order, fams)
        ok = [(fam, p) for fam, p in zip(fams, profs, strict=True) if p is not None]
    else:
        if todo:
            _compute_profiles(kind, order, list(dict.fromkeys(todo)))
        ok = [(fam, p) for fam in fams if (p := _PROFILES[(kind, order, *fam)]) is not None]
        err2 = np.stack([p.err2 for _, p in ok]) if ok else np.zeros((0, 0))
        gain2 = np.stack([p.gain2 for _, p in ok]) if ok else np.zeros((0, 0))
    if not ok:
        empty = np.zeros(0)
        return _Stack((), empty, np.zeros((0, 0)), np.zeros((0, 0)), empty, empty, empty, empty,
                      np.zeros(0, dtype=np.int64))
    nu = ok[0][1].nu
    return _Stack(fams=tuple(f for f, _ in ok), nu=nu,
                  err2=np.ascontiguousarray(err2), gain2=np.ascontiguousarray(gain2),
                  nu_c=np.array([p.nu_c for _, p in ok]),
                  l2sq=np.array([p.l2sq for _, p in ok]),
                  l1=np.array([p.l1 for _, p in ok]),
                  xi=np.array([p.xi for _, p in ok]),
                  degree=np.array([p.degree for _, p in ok], dtype=np.int64))


def _screen(req: Request, fams: Sequence[Family]) -> list[tuple[float, Family]]:
    """Predicted objective of every family from its profile (lower is better).

    Families whose predicted window misses the target cutoff by more than
    :data:`CUTOFF_SLACK` or breaks ``max_delay`` / ``min_attenuation`` are ranked after
    all the others (by how much they miss), so the finalists are feasible when possible.
    """
    st = _stack(req.kind, req.order, tuple(fams))
    if not st.fams:
        return []
    step = req.step
    n_min = np.maximum(1, st.degree + 2 * len(req.reject))
    n_min = n_min + (-n_min) % step
    n_max = N_LIMIT if req.samples is None else req.samples - 1
    n_max -= n_max % step
    N = np.floor(st.nu_c * req.fs / req.target / step + 0.5) * step
    N = np.clip(N, n_min, max(n_max, 1)).astype(float)
    valid = n_min <= n_max
    T = N / req.fs
    score = _proxy(req, st, T, N)
    fc = st.nu_c / T
    miss = np.abs(np.log(fc / req.target))
    penalty = np.where(miss > math.log1p(CUTOFF_SLACK), 4.0 + miss, 0.0)
    if req.max_delay is not None and req.kind == "causal":
        over = st.xi * T - req.max_delay
        penalty += np.where(over > 0, 1.0 + over / max(req.max_delay, 1.0 / req.fs), 0.0)
    if req.min_attenuation is not None:
        short = req.min_attenuation - _proxy_attenuation(req, st, T)
        penalty += np.where(short > 0, 1.0 + short / 100.0, 0.0)
    order = np.lexsort((score, penalty, ~valid))
    return [(float(penalty[i] * 1e30 + score[i]) if penalty[i] else float(score[i]),
             st.fams[i]) for i in order if valid[i]]


def _proxy_attenuation(req: Request, st: _Stack, T: NDArray[np.float64]) -> NDArray[np.float64]:
    edge = req.stopband if req.stopband is not None else 2.0 * req.target
    nu = st.nu[None, :]
    band = (nu >= edge * T[:, None]) & (nu <= req.fs * T[:, None] / 2.0)
    ideal2 = np.where(nu > 0, (2 * np.pi * nu) ** (2 * req.order), np.inf)
    amp2 = st.gain2 / ideal2
    peak = np.max(np.where(band, amp2, 0.0), axis=1)
    with np.errstate(divide="ignore"):
        return np.asarray(np.where(peak > 0, -10.0 * np.log10(np.maximum(peak, 1e-300)),
                                   np.inf))


def _proxy(req: Request, st: _Stack, T: NDArray[np.float64],
           N: NDArray[np.float64]) -> NDArray[np.float64]:
    n = req.order
    scale = T ** (-2 * n)
    white_gain = scale * st.l2sq * N_REF / N
    if req.minimize == "noise_l2":
        return np.asarray(white_gain)
    if req.minimize == "noise_l1":
        return np.asarray(T ** (-n) * st.l1)
    if req.minimize == "delay":
        return np.asarray(st.xi * T + 1e-9 * white_gain / np.max(white_gain))
    if req.minimize == "attenuation":
        return -_proxy_attenuation(req, st, T)
    # mse
    nu = st.nu
    dnu = float(nu[1] - nu[0])
    # cell masses of the densities around each normalized frequency (fs/2 clips them)
    edges = np.append(nu - dnu / 2, nu[-1] + dnu / 2)[None, :] / T[:, None]
    total = req.noise.white * white_gain
    sig = np.diff(req.signal.cumulative(edges, req.fs), axis=1)
    total = total + scale * np.einsum("ij,ij->i", st.err2, sig)
    if req.noise.density is not None:
        col = np.diff(req.noise.cumulative(edges, req.fs, white=False), axis=1)
        total = total + scale * np.einsum("ij,ij->i", st.gain2, col)
    for spec, curve in ((req.signal, st.err2), (req.noise, st.gain2)):
        for fl, power in spec.lines:
            if fl > req.fs / 2:
                continue
            pos = np.clip(fl * T / dnu, 0, nu.size - 1.000001)
            i = pos.astype(int)
            w = pos - i
            rows = np.arange(curve.shape[0])
            val = curve[rows, i] * (1 - w) + curve[rows, np.minimum(i + 1, nu.size - 1)] * w
            total = total + scale * power * val
    return np.asarray(total)


# --- exact evaluation -------------------------------------------------------------------
@dataclass
class _Realized:
    fam: Family
    N: int
    taps: NDArray[np.float64]
    lag: float
    cutoff: float
    reaches: bool


class _Evaluator:
    """Realizes families at the user's rate (cached per window) and measures them."""

    def __init__(self, req: Request) -> None:
        self.req = req
        self._cache: dict[tuple[Family, int], tuple[NDArray[np.float64], float, float]] = {}

    def realize(self, fam: Family, N: int) -> tuple[NDArray[np.float64], float, float]:
        """``(taps, lag, cutoff)`` of a family at window ``N`` (cached)."""
        key = (fam, N)
        if key not in self._cache:
            req = self.req
            if req.rule == "exact":
                taps, lag = fast_taps(req.kind, req.order, *fam, N, req.fs, req.reject)
            else:
                filt = _design(req.kind, req.order, *fam, N).fir(req.fs, req.rule)  # type: ignore[arg-type]
                taps, lag = np.asarray(filt.taps), filt.lag_samples
            prof = profile(req.kind, req.order, *fam)
            hint = prof.nu_c * req.fs / N if prof is not None else None
            self._cache[key] = (taps, lag, _cutoff_of(taps, lag, req, hint))
        return self._cache[key]

    def tune(self, fam: Family, prof: Profile) -> _Realized | None:
        """The window whose realized cutoff is closest to the target (within the limits)."""
        req = self.req
        n_min, n_max = _window_limits(req, prof.degree)
        if n_max < n_min:
            return None
        step = req.step
        lo = n_min + (-n_min) % step
        hi = n_max - (n_max % step)
        if hi < lo:
            return None
        N = _snap(prof.nu_c * req.fs / req.target, req, n_min, n_max)
        try:
            fc = self.realize(fam, N)[2]
            for _ in range(4):  # the cutoff scales as 1/N: one or two corrections suffice
                guess = _snap(N * fc / req.target, req, n_min, n_max)
                if guess == N:
                    break
                N, fc = guess, self.realize(fam, guess)[2]
            # the cutoff falls as N grows: only the neighbour on the target's side can be closer
            best_n, best_fc = N, fc
            side = N + step if fc > req.target else N - step
            bracketed = False
            if lo <= side <= hi and math.isfinite(fc):
                c = self.realize(fam, side)[2]
                bracketed = math.isfinite(c) and min(c, fc) <= req.target <= max(c, fc)
                if math.isfinite(c) and (abs(math.log(c / req.target))
                                         < abs(math.log(fc / req.target))):
                    best_n, best_fc = side, c
        except (ValueError, np.linalg.LinAlgError):
            return None
        if not math.isfinite(best_fc):
            return None
        taps, lag, _ = self.realize(fam, best_n)
        reaches = bracketed or _reaches(best_fc, req.target, best_n, lo, hi, step, self, fam)
        return _Realized(fam, best_n, taps, lag, best_fc, reaches)


def _reaches(fc: float, target: float, N: int, lo: int, hi: int, step: int, ev: _Evaluator,
             fam: Family) -> bool:
    """Whether the family reaches the target: it lies between the cutoffs of two realizable
    windows (so ``N`` is the closest to it up to the quantization of the window)."""
    if abs(fc - target) <= 1e-3 * target:
        return True
    shorter = ev.realize(fam, N - step)[2] if N - step >= lo else math.nan
    longer = ev.realize(fam, N + step)[2] if N + step <= hi else math.nan
    return bool((math.isfinite(shorter) and shorter >= target >= fc)
                or (math.isfinite(longer) and fc >= target >= longer))


def _cutoff_of(taps: NDArray[np.float64], lag: float, req: Request,
               hint: float | None = None) -> float:
    """``-3dB`` cutoff (Hz) of exact taps, as :func:`jacobidiff.cutoff.cutoff` defines it.

    ``A(0+) = 1`` for taps exact on degree ``>= n``. The first crossing of ``1/sqrt(2)`` is
    bracketed on an FFT grid of 16 points per ``fs / ntaps``; for windows over 8192 taps
    with a ``hint`` (the family's predicted cutoff, Hz) it is bracketed by stepping out from
    the hint on the exact response instead. Then refined by Brent's method on the exact
    response.
    """
    from scipy import optimize

    h = np.asarray(taps)
    fs, n = req.fs, req.order
    k = np.arange(h.size) - lag

    def amp(f: NDArray[np.float64]) -> NDArray[np.float64]:
        w = 2 * np.pi * np.atleast_1d(f) / fs
        phasors = np.exp(-1j * np.multiply.outer(w, k))
        return np.asarray(np.abs(np.einsum("fk,k->f", phasors, h))
                          / (2 * np.pi * np.atleast_1d(f)) ** n)

    def g(f: float) -> float:
        return float(amp(np.array([f]))[0]) - _HALF

    bracket = None
    if hint is not None and math.isfinite(hint) and 0 < hint < fs / 2 and h.size > 8192:
        lo, hi = 0.9 * hint, min(1.1 * hint, fs / 2)
        for _ in range(40):
            if g(lo) > 0:
                break
            lo *= 0.8
        for _ in range(40):
            if g(hi) < 0 or hi >= fs / 2:
                break
            hi = min(hi * 1.25, fs / 2)
        if g(lo) > 0 > g(hi):
            # long windows keep the shape of the family's profile, whose first crossing
            # is the hint: no earlier crossing to look for
            bracket = (lo, hi)
    if bracket is None:
        m = int(2 ** math.ceil(math.log2(max(1024, 16 * h.size))))
        kk = np.arange(m // 2 + 1)
        grid = np.abs(np.fft.rfft(h, n=m))[1:] / (2 * np.pi * kk[1:] * fs / m) ** n
        below = np.flatnonzero(grid < _HALF)
        if below.size == 0:
            return math.nan
        j = int(below[0]) + 1
        lo, hi = (j - 1) * fs / m, j * fs / m
        if j == 1:
            lo = hi * 1e-6
        if g(lo) < 0:
            return lo
        bracket = (lo, hi)
    return float(optimize.brentq(g, *bracket, xtol=1e-12 * fs, rtol=1e-12))


_HALF = 1.0 / math.sqrt(2.0)


def attenuation_db(taps: NDArray[np.float64], fs: float, order: int, edge: float) -> float:
    """``-20 log10 max |H(f)| / (2 pi f)^n`` over ``[edge, fs/2]``, peaks refined.

    The maximum is taken on an FFT grid of at least 16 points per ``fs / ntaps`` and the
    three largest local maxima are refined by a bounded scalar search on the exact
    response.
    """
    from scipy import optimize

    h = np.asarray(taps)
    if edge >= fs / 2:  # the stopband is the Nyquist frequency alone
        k0 = np.arange(h.size)
        top = abs(np.sum(h * np.cos(np.pi * k0))) / (np.pi * fs) ** order
        return float(-20.0 * math.log10(top)) if top > 0 else math.inf
    m = int(2 ** math.ceil(math.log2(max(4096, 16 * h.size))))
    f = np.arange(m // 2 + 1) * fs / m
    amp = np.abs(np.fft.rfft(h, n=m))
    with np.errstate(divide="ignore"):
        norm = np.where(f > 0, amp / np.maximum(2 * np.pi * f, 1e-300) ** order, np.inf)
    sel = np.flatnonzero(f >= edge)
    vals = norm[sel]
    k = np.arange(h.size)

    def neg(x: float) -> float:
        return -abs(np.sum(h * np.exp(-2j * np.pi * x / fs * k))) / (2 * np.pi * x) ** order

    best = float(np.max(vals))
    best = max(best, -neg(edge), -neg(fs / 2))
    peaks = np.argsort(vals)[-3:]
    for p in peaks:
        a = f[sel[max(p - 1, 0)]]
        b = f[sel[min(p + 1, sel.size - 1)]]
        if b > a:
            res = optimize.minimize_scalar(neg, bounds=(a, b), method="bounded",
                                           options={"xatol": 1e-9 * fs})
            best = max(best, -float(res.fun))
    return float(-20.0 * math.log10(best)) if best > 0 else math.inf


# --- the search ---------------------------------------------------------------------------
def search(req: Request, strict: bool) -> Outcome:
    """Run the search of the module documentation on a validated request."""
    fams = families(req)
    _probe(req, fams)
    scored = _screen(req, fams)
    if req.kind == "causal" and req.q is None and req.qs is None and scored:
        # refine q around the best families (the causal q grid is coarse)
        seen = set(fams)
        extra: list[Family] = []
        for _, (k, m, q, xi) in scored[:4]:
            for dq in (-2, -1, 1, 2):
                fam = (k, m, q + dq, xi)
                if 0 <= q + dq <= max(QS_CAUSAL) and fam not in seen:
                    seen.add(fam)
                    extra.append(fam)
        scored = sorted(scored + _screen(req, extra), key=lambda s: s[0])
    if len(scored) <= 3 * FINALISTS:
        finalists = [fam for _, fam in scored]
    else:
        # the next few too, so that the runner-up table and relaxation have a choice
        finalists = [fam for _, fam in scored[:FINALISTS + 2]]
    ev = _Evaluator(req)
    edges = (_edge_bank(req.order, req.target, req.fs, req.samples, req.signal, req.noise)
             if req.samples is not None and req.kind == "central" else None)
    results: list[tuple[Candidate, _Realized, FIRFilter | None, dict[str, float]]] = []
    for fam in finalists:
        prof = profile(req.kind, req.order, *fam)
        if prof is None:
            continue
        real = ev.tune(fam, prof)
        if real is None:
            continue
        real, fam = _meet_delay(req, ev, real, prof)
        results.append(_measure(req, real, edges))
    if not results:
        # last resort (tiny records, extreme targets): the shortest q = 0 design
        results = _fallback(req, ev, edges)
    if req.free_window:
        results = _free_windows(req, ev, edges, results)
    ranked, active, relaxed = _rank(req, results)
    if relaxed:
        msg = (f"design request infeasible as stated (order={req.order}, cutoff={req.target:g} "
               f"Hz, fs={req.fs:g} Hz, kind={req.kind!r}); relaxed: {', '.join(relaxed)}")
        if strict:
            raise ValueError(msg.replace("relaxed:", "constraints that cannot be met:")
                             + " (strict=True)")
        warnings.warn(msg, DesignRelaxedWarning, stacklevel=3)
    cand, real, inner, _ = ranked[0]
    filt = build_filter(req, real.fam, real.N)
    step = req.step
    n_min, n_max = _window_limits(req, _degree(req.kind, req.order, *real.fam))

    def neighbour(N: int) -> float:
        if N < n_min or N > n_max:
            return math.nan
        try:
            return ev.realize(real.fam, N)[2]
        except ValueError:
            return math.nan

    return Outcome(filter=filt, best=cand, runners_up=tuple(r[0] for r in ranked[1:]),
                   active_constraints=active, relaxed=relaxed, edge_filter=inner,
                   step_cutoffs=(neighbour(real.N + step), neighbour(real.N - step)))


#: Finalists whose window is also optimized when the window is free.
FREE_WINDOW_FINALISTS = 3


def _free_windows(req: Request, ev: _Evaluator, edges: _EdgeBank | None,
                  results: list[tuple[Candidate, _Realized, FIRFilter | None,
                                      dict[str, float]]]
                  ) -> list[tuple[Candidate, _Realized, FIRFilter | None, dict[str, float]]]:
    """With a signal model, the MSE also chooses the window of the best few families.

    The profile predicts the MSE over windows from half to twice the cutoff-matched one;
    the predicted best and its two neighbours are realized and measured exactly.
    """
    best = sorted(results, key=lambda r: (not r[0].feasible, r[0].objective_value))
    out = list(results)
    seen = {(r[1].fam, r[1].N) for r in results}
    for cand, real, _, _ in best[:FREE_WINDOW_FINALISTS]:
        fam = real.fam
        st = _stack(req.kind, req.order, (fam,))
        if not st.fams:
            continue
        n_min, n_max = _window_limits(req, int(st.degree[0]))
        step = req.step
        grid = np.unique([_snap(real.N * r, req, n_min, n_max)
                          for r in np.exp(np.linspace(math.log(0.5), math.log(2.0), 41))])
        T = grid / req.fs
        pred = _proxy(req, _Stack(fams=st.fams * grid.size, nu=st.nu,
                                  err2=np.repeat(st.err2, grid.size, axis=0),
                                  gain2=np.repeat(st.gain2, grid.size, axis=0),
                                  nu_c=np.repeat(st.nu_c, grid.size),
                                  l2sq=np.repeat(st.l2sq, grid.size),
                                  l1=np.repeat(st.l1, grid.size), xi=np.repeat(st.xi, grid.size),
                                  degree=np.repeat(st.degree, grid.size)), T, grid.astype(float))
        centre = int(grid[int(np.argmin(pred))])
        for N in (centre - step, centre, centre + step):
            if not n_min <= N <= n_max or (fam, N) in seen:
                continue
            seen.add((fam, N))
            try:
                taps, lag, fc = ev.realize(fam, N)
            except (ValueError, np.linalg.LinAlgError):
                continue
            if not math.isfinite(fc):
                continue
            out.append(_measure(req, _Realized(fam, N, taps, lag, fc, True), edges))
        del cand
    return out


def _probe(req: Request, fams: Sequence[Family]) -> None:
    """Realize one family with the library's own code so that a configuration error (a
    rule the kind does not offer, a weight singular for the rule) keeps its own message."""
    if not fams:
        raise ValueError("no parameter combination to search (empty grids)")
    fam = fams[0]
    degree = _degree(req.kind, req.order, *fam)
    N = degree + 2 + (degree % 2)
    _design(req.kind, req.order, *fam, N).fir(req.fs, req.rule)  # type: ignore[arg-type]


def _meet_delay(req: Request, ev: _Evaluator, real: _Realized,
                prof: Profile) -> tuple[_Realized, Family]:
    """Causal designs with free ``xi``: the delay held at ``max_delay`` exactly.

    With ``D = max_delay fs`` samples, the window ``N`` is found by bisection on the
    realized cutoff of the family with ``xi = min(xi_optimal, D / N)``, then the closer of
    the two windows around the target is kept.
    """
    if req.kind != "causal" or req.max_delay is None or req.xi is not None:
        return real, real.fam
    if real.lag / req.fs <= req.max_delay * (1 + 1e-12):
        return real, real.fam
    k, m, q, _ = real.fam
    opt = optimal_xi(req.order, k, m, q)
    D = req.max_delay * req.fs
    n_min, n_max = _window_limits(req, _degree(req.kind, req.order, k, m, q, "optimal"))

    def fam_at(N: int) -> Family:
        return (k, m, q, max(0.0, min(opt, D / N)))

    def fc(N: int) -> float:
        try:
            return ev.realize(fam_at(N), N)[2]
        except (ValueError, np.linalg.LinAlgError):
            return math.nan

    lo, hi = n_min, min(n_max, max(real.N * 4, n_min + 1))
    f_lo, f_hi = fc(lo), fc(hi)
    if not (math.isfinite(f_lo) and math.isfinite(f_hi)):
        return real, real.fam
    if f_lo < req.target:
        best = lo
    elif f_hi > req.target:
        best = hi
    else:
        while hi - lo > 1:  # invariant: fc(lo) >= target > fc(hi)
            mid = (lo + hi) // 2
            v = fc(mid)
            if not math.isfinite(v):
                break
            if v >= req.target:
                lo = mid
            else:
                hi = mid
        best = min((lo, hi), key=lambda N: abs(math.log(fc(N) / req.target)))
    fam = fam_at(best)
    taps, lag, c = ev.realize(fam, best)
    reaches = _reaches(c, req.target, best, n_min, n_max, 1, ev, fam) or (
        fc(best - 1) >= req.target >= c if best - 1 >= n_min else False) or (
        c >= req.target >= fc(best + 1) if best + 1 <= n_max else False)
    return _Realized(fam, best, taps, lag, c, bool(reaches)), fam


def _fallback(req: Request, ev: _Evaluator, edges: _EdgeBank | None
              ) -> list[tuple[Candidate, _Realized, FIRFilter | None, dict[str, float]]]:
    out = []
    for k in (0.0, 1.0, 2.0):
        fam: Family = (k, k, 0, "optimal")
        degree = _degree(req.kind, req.order, *fam)
        n_min, n_max = _window_limits(req, degree)
        if n_max < n_min:
            continue
        N = _snap(min(n_max, max(n_min, req.fs / req.target)), req, n_min, n_max)
        try:
            taps, lag, fc = ev.realize(fam, N)
        except ValueError:
            continue
        if not math.isfinite(fc):
            continue
        out.append(_measure(req, _Realized(fam, N, taps, lag, fc, False), edges))
    if not out:
        raise ValueError(f"no Jacobi differentiator of order {req.order} is realizable with "
                         f"these limits (samples={req.samples}, reject={req.reject})")
    return out


def _measure(req: Request, real: _Realized, edges: _EdgeBank | None
             ) -> tuple[Candidate, _Realized, FIRFilter | None, dict[str, float]]:
    taps, lag, N = real.taps, real.lag, real.N
    kind, order, fs = req.kind, req.order, req.fs
    l2 = float(np.sqrt(np.sum(taps * taps)))
    l1 = float(np.sum(np.abs(taps)))
    delay = 0.0 if kind == "central" else lag / fs
    edge = req.stopband if req.stopband is not None else 2.0 * req.target
    att = (attenuation_db(taps, fs, order, edge)
           if req.min_attenuation is not None or req.minimize == "attenuation" else math.nan)
    mse = float(tap_mse(taps, lag, fs, order, req.signal, req.noise)[0])
    inner: FIRFilter | None = None
    if req.samples is not None:
        n = req.samples
        if edges is not None:
            edge_sum, inner = edges.best(N)
            if inner is None:
                edge_sum = _own_edges(req, real)
        else:
            edge_sum = _own_edges(req, real)
        mse = (mse * (n - N) + edge_sum) / n
    violations = {
        "cutoff": 0.0 if real.reaches else abs(math.log(real.cutoff / req.target)),
        "max_delay": (max(0.0, delay - req.max_delay) / max(req.max_delay, 1.0 / fs)
                      if req.max_delay is not None else 0.0),
        "min_attenuation": (max(0.0, req.min_attenuation - att)
                            if req.min_attenuation is not None else 0.0),
    }
    value = {"mse": mse, "noise_l2": l2, "noise_l1": l1, "delay": delay,
             "attenuation": att}[req.minimize]
    k, m, q, xi = real.fam
    cand = Candidate(kind=kind, kappa=k, mu=m, q=q, xi=_xi_value(kind, order, k, m, q, xi),
                     N=N, cutoff=real.cutoff, delay=delay, noise_l1=l1, noise_l2=l2,
                     attenuation=att, predicted_mse=mse, objective_value=value,
                     feasible=not any(v > 0 for v in violations.values()))
    return cand, real, inner, violations


def _own_edges(req: Request, real: _Realized) -> float:
    """Summed MSE of the boundary kernels of the filter itself (uniform-weight fit)."""
    from .spectra import EDGE_LAG_SAMPLES

    N = real.N
    lead = N // 2 if req.kind == "central" else 0
    delay_samples = real.lag - lead
    k = N
    head = k - np.arange(k - lead) + delay_samples
    tail = np.arange(lead) + delay_samples
    degree = _degree(req.kind, req.order, *real.fam)
    total = 0.0
    for lags in (head, tail):
        if lags.size == 0:
            continue
        pick = np.unique(np.rint(np.linspace(0, lags.size - 1,
                                             min(lags.size, EDGE_LAG_SAMPLES))).astype(int))
        rows = fit_taps(np.ones(N + 1), req.order, degree, lags[pick], req.fs)
        vals = tap_mse(rows, lags[pick], req.fs, req.order, req.signal, req.noise)
        if pick.size == lags.size:
            total += float(np.sum(vals))
        else:
            logv = np.log(np.maximum(vals, 1e-300))
            total += float(np.sum(np.exp(np.interp(np.arange(lags.size), pick, logv))))
    return total


class _EdgeBank:
    """Shorter central designs for the boundary samples (``FIRFilter.with_edges``)."""

    def __init__(self, req: Request) -> None:
        self.req = req
        self.entries: list[tuple[int, float, float, float, Family]] = []
        self._built: dict[tuple[Family, int], FIRFilter] = {}
        sub = dataclasses.replace(req, reject=())
        ev = _Evaluator(sub)
        for k, q in EDGE_FAMILIES:
            fam: Family = (k, k, q, "optimal")
            prof = profile("central", req.order, *fam)
            if prof is None:
                continue
            real = ev.tune(fam, prof)
            if real is None:
                continue
            mse_in = float(tap_mse(real.taps, real.lag, req.fs, req.order, req.signal,
                                   req.noise)[0])
            own = _own_edges(sub, real)
            self.entries.append((real.N, mse_in, own, real.cutoff, fam))

    def best(self, outer_N: int) -> tuple[float, FIRFilter | None]:
        """Smallest edge-error sum over the inner designs not longer than ``outer_N``."""
        best_sum, best_entry = math.inf, None
        lead_out = outer_N // 2
        for N_in, mse_in, own, _, fam in self.entries:
            if N_in > outer_N:
                continue
            total = own + 2 * (lead_out - N_in // 2) * mse_in
            if total < best_sum:
                best_sum, best_entry = total, (fam, N_in)
        if best_entry is None:
            return math.inf, None
        if best_entry not in self._built:
            sub = dataclasses.replace(self.req, reject=())
            self._built[best_entry] = build_filter(sub, *best_entry)
        return best_sum, self._built[best_entry]


def _rank(req: Request, results: list[tuple[Candidate, _Realized, FIRFilter | None,
                                            dict[str, float]]]
          ) -> tuple[list[tuple[Candidate, _Realized, FIRFilter | None, dict[str, float]]],
                     tuple[str, ...], tuple[str, ...]]:
    sign = -1.0 if req.minimize == "attenuation" else 1.0

    def key(r: tuple[Candidate, _Realized, FIRFilter | None, dict[str, float]]
            ) -> tuple[float, float]:
        c = r[0]
        v = c.objective_value
        if not math.isfinite(v):
            v = -math.inf if (req.minimize == "attenuation" and v > 0) else math.inf
        return (sign * v, c.predicted_mse)

    pool = results
    relaxed: list[str] = []
    for name in reversed(RELAX_ORDER):  # most important first
        ok = [r for r in pool if r[3][name] <= 0]
        if ok:
            pool = ok
            continue
        least = min(r[3][name] for r in pool)
        pool = [r for r in pool if r[3][name] <= least * (1 + 1e-9) + 1e-12]
        relaxed.append(name)
    relaxed_order = tuple(n for n in RELAX_ORDER if n in relaxed)
    if req.minimize in ("noise_l2", "noise_l1", "delay"):
        # these objectives reward a lower cutoff: prefer windows at or above the target
        pool = [r for r in pool if r[0].cutoff >= req.target] or pool
    best = min(pool, key=key)
    rest = sorted((r for r in results if r is not best),
                  key=lambda r: (not r[0].feasible, *key(r)))
    active = _active(req, best)
    return [best, *rest], active, relaxed_order


def _active(req: Request, best: tuple[Candidate, _Realized, FIRFilter | None,
                                      dict[str, float]]) -> tuple[str, ...]:
    c = best[0]
    out = []
    if req.max_delay is not None and c.delay >= 0.98 * req.max_delay:
        out.append("max_delay")
    if (req.min_attenuation is not None and math.isfinite(c.attenuation)
            and c.attenuation <= req.min_attenuation + 1.0):
        out.append("min_attenuation")
    if req.samples is not None and c.N + 1 >= 0.9 * req.samples:
        out.append("samples")
    if req.reject:
        out.append("reject")
    return tuple(out)


def build_filter(req: Request, fam: Family, N: int) -> FIRFilter:
    """The :class:`~jacobidiff.FIRFilter` of a family at window ``N`` as ``design`` returns it.

    With the exact rule: the taps of :func:`fast_taps` (equal to ``design_object.fir(fs,
    "exact")`` to rounding when nothing is rejected; with the rejection conditions
    otherwise), the same alignment, exactness degree and boundary kernels as the design
    object's own realization. Other rules: ``design_object.fir(fs, rule)``.
    """
    obj = _design(req.kind, req.order, *fam, N)
    if req.rule != "exact":
        return obj.fir(req.fs, req.rule)  # type: ignore[arg-type]
    taps, lag = fast_taps(req.kind, req.order, *fam, N, req.fs, req.reject)
    lead = N // 2 if req.kind == "central" else 0
    degree = _degree(req.kind, req.order, *fam)
    edge = WeightedFit(np.ones(taps.size), req.order, degree, req.fs)
    label = _label(obj, req)
    if req.reject:
        label += ", zeros at " + ", ".join(f"{f:g}" for f in req.reject) + " Hz"
    return FIRFilter(taps, req.fs, req.order, (lag - lead) / req.fs, lead=lead,
                     exactness_degree=degree, edge_fit=edge, label=label, design=obj)


def _label(obj: _JacobiBase, req: Request) -> str:
    xi = "" if req.kind == "central" else f" xi={obj._xi_value:.4g}"
    return (f"{req.kind} Jacobi n={obj.order} κ={obj.kappa:g} μ={obj.mu:g} q={obj.q} "
            f"T={obj.window(req.fs):g}s{xi} (exact)")


def nested_edge_filter(outer: FIRFilter, cutoff: float, *, samples: int,
                       signal: Spectrum | None = None,
                       noise: Spectrum | None = None) -> FIRFilter | None:
    """The shorter central design that estimates the boundary samples of ``outer``.

    Among the central designs ``EDGE_FAMILIES`` tuned to ``cutoff`` (Hz) and not longer than
    ``outer``, the one whose boundary estimates (its complete windows, then its own
    boundary kernels) have the smallest summed MSE on a record of ``samples`` under the
    models (defaults of :func:`default_models`); use it as ``outer.with_edges(inner)``.
    ``None`` when ``outer`` is not centred (zero delay) or no design is short enough.

    Examples
    --------
    >>> from jacobidiff import design
    >>> from jacobidiff.autodesign import nested_edge_filter
    >>> outer = design(1, 20.0, 1000.0, kind="central", kappa=2, mu=2, q=20).filter
    >>> inner = nested_edge_filter(outer, 20.0, samples=2000)
    >>> inner is not None and inner.ntaps < outer.ntaps
    True
    """
    if outer.lead == 0 or abs(outer.delay) > 1e-12:
        return None
    sig, noi = default_models(cutoff, outer.fs, signal, noise)
    return _edge_bank(outer.order, cutoff, outer.fs, samples, sig, noi).best(outer.ntaps - 1)[1]


@functools.lru_cache(maxsize=32)
def _edge_bank(order: int, target: float, fs: float, samples: int, signal: Spectrum,
               noise: Spectrum) -> _EdgeBank:
    """The inner designs of a request (cached; spectra are keyed by identity)."""
    req = Request(order=order, target=target, fs=fs, kind="central", kappa=None, mu=None,
                  q=None, xi=None, rule="exact", minimize="mse", signal=signal, noise=noise,
                  max_delay=None, min_attenuation=None, stopband=None, samples=samples,
                  reject=(), kappas=KAPPAS, qs=None)
    return _EdgeBank(req)
