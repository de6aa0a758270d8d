"""Least-squares solvers for linear identification models ``Y = W X + rho``.

Three methods share one result type, :class:`LSQResult`, that carries every
statistic of the project's reference (SPEC §10), unrounded:

* ``"ols"`` — ordinary least squares by column-pivoted QR (SVD for the condition
  number);
* ``"wls"`` — weighted least squares (4.1)-(4.3): a first OLS pass gives the
  residual standard deviation ``sigma_j`` of each row group (e.g. each joint's
  equations); the rows of group ``j`` are divided by ``sigma_j`` and the system is
  solved again by OLS;
* ``"lsmr"`` — the iterative solver :func:`scipy.sparse.linalg.lsmr` (useful for very
  tall systems); the statistics are computed in the same way as for OLS.

Before solving, a rank-revealing (column-pivoted) QR decomposition checks that every
parameter is identifiable; otherwise :class:`IdentifiabilityError` names the
parameters that are not.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from jacobidiff import _validation as check

METHODS: tuple[str, ...] = ("ols", "wls", "lsmr")

#: Relative tolerance on the diagonal of R (against its largest entry) for the rank test.
RANK_RTOL: float = 1e-10


class IdentifiabilityError(ValueError):
    """The observation matrix is rank deficient: some parameters cannot be identified.

    Attributes
    ----------
    unidentifiable : list of str
        Names of the parameters found (by column-pivoted QR) to be linear combinations
        of the others, or whose column is zero.
    rank : int
        Numerical rank of ``W``.
    """

    def __init__(self, message: str, unidentifiable: Sequence[str], rank: int) -> None:
        super().__init__(message)
        self.unidentifiable = list(unidentifiable)
        self.rank = rank


@dataclass(frozen=True)
class LSQResult:
    """Estimates of a linear least-squares identification and their statistics.

    Every statistic refers to the system actually solved (for ``"wls"``: the weighted
    system, as in (4.3) of the source). Nothing is rounded.

    Attributes
    ----------
    names : list of str
        Parameter names, in the column order of ``W``.
    estimates : ndarray, shape (c,)
        Least-squares estimates ``X_hat``.
    std : ndarray, shape (c,)
        ``sigma_X = sqrt(diag(sigma_rho^2 (W^T W)^-1))``.
    sigma_rho : float
        ``||Y - W X_hat|| / sqrt(r - c)`` (residual standard deviation).
    residual_norm : float
        ``||Y - W X_hat||``.
    y_norm : float
        ``||Y||``.
    max_relative_residual : float
        ``max |Y - W X_hat| / max |Y|`` (a fraction).
    n_equations : int
        Number of rows ``r``.
    cond : float
        Condition number (2-norm) of the solved ``W``.
    method : str
        ``"ols"``, ``"wls"`` or ``"lsmr"``.
    units : list of str or None
        Units of the parameters, for the tables.
    group_sigma : ndarray or None
        For ``"wls"``: the per-group residual standard deviations of the first OLS pass.
    """

    names: list[str]
    estimates: NDArray[np.float64]
    std: NDArray[np.float64]
    sigma_rho: float
    residual_norm: float
    y_norm: float
    max_relative_residual: float
    n_equations: int
    cond: float
    method: str
    units: list[str] | None = None
    group_sigma: NDArray[np.float64] | None = field(default=None)

    @property
    def n_parameters(self) -> int:
        """Number of unknowns ``c``."""
        return len(self.names)

    @property
    def relative_std(self) -> NDArray[np.float64]:
        """Relative standard deviation ``100 sigma_X / |X_hat|`` in percent."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(100.0 * self.std / np.abs(self.estimates), dtype=float)

    @property
    def relative_residual(self) -> float:
        """``||Y - W X_hat|| / ||Y||`` as a fraction."""
        return self.residual_norm / self.y_norm if self.y_norm > 0 else math.inf

    @property
    def relative_residual_percent(self) -> float:
        """``100 ||Y - W X_hat|| / ||Y||``."""
        return 100.0 * self.relative_residual

    def __getitem__(self, name: str) -> float:
        """Estimate of the parameter called ``name``."""
        try:
            return float(self.estimates[self.names.index(name)])
        except ValueError:
            raise KeyError(f"no parameter named {name!r}; parameters are {self.names}") from None

    def as_dict(self) -> dict[str, float]:
        """Mapping parameter name -> estimate."""
        return {n: float(v) for n, v in zip(self.names, self.estimates, strict=False)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (plain floats and lists, unrounded)."""
        return {
            "method": self.method,
            "names": list(self.names),
            "units": None if self.units is None else list(self.units),
            "estimates": [float(v) for v in self.estimates],
            "std": [float(v) for v in self.std],
            "relative_std_percent": [float(v) for v in self.relative_std],
            "sigma_rho": float(self.sigma_rho),
            "residual_norm": float(self.residual_norm),
            "relative_residual": float(self.relative_residual),
            "max_relative_residual": float(self.max_relative_residual),
            "n_equations": int(self.n_equations),
            "cond": float(self.cond),
            "group_sigma": (None if self.group_sigma is None
                            else [float(v) for v in self.group_sigma]),
        }

    def table(self, fmt: str = "text", *, true_values: ArrayLike | None = None) -> str:
        """Render the estimates and statistics as a table.

        Parameters
        ----------
        fmt : {"text", "markdown"}
            Plain fixed-width text or a GitHub-flavoured markdown table.
        true_values : array_like, optional
            If given, a column with the true values and the error in percent
            ``100 (X_hat - X) / X`` is added.
        """
        check.choice("fmt", fmt, ("text", "markdown"))
        header = ["parameter", "unit", "estimate", "std", "rel. std %"]
        truth = None
        if true_values is not None:
            truth = np.asarray(true_values, dtype=float)
            if truth.shape != self.estimates.shape:
                raise ValueError(f"true_values must have shape {self.estimates.shape}, "
                                 f"got {truth.shape}")
            header += ["true", "error %"]
        rows = []
        for i, name in enumerate(self.names):
            row = [name, "" if self.units is None else self.units[i],
                   f"{self.estimates[i]:.6g}", f"{self.std[i]:.3g}",
                   f"{self.relative_std[i]:.3g}"]
            if truth is not None:
                err = 100.0 * (self.estimates[i] - truth[i]) / truth[i] if truth[i] else math.nan
                row += [f"{truth[i]:.6g}", f"{err:.4g}"]
            rows.append(row)
        footer = (f"method={self.method}  equations={self.n_equations}  "
                  f"cond(W)={self.cond:.4g}  ||Y-WX||={self.residual_norm:.4g}  "
                  f"||Y-WX||/||Y||={self.relative_residual_percent:.4g} %  "
                  f"sigma_rho={self.sigma_rho:.4g}")
        if fmt == "markdown":
            lines = ["| " + " | ".join(header) + " |",
                     "|" + "|".join("---" for _ in header) + "|"]
            lines += ["| " + " | ".join(r) + " |" for r in rows]
            return "\n".join(lines) + "\n\n" + footer + "\n"
        widths = [max(len(header[k]), *(len(r[k]) for r in rows)) for k in range(len(header))]
        fmt_row = "  ".join(f"{{:<{w}}}" if k < 2 else f"{{:>{w}}}"
                            for k, w in enumerate(widths))
        lines = [fmt_row.format(*header), fmt_row.format(*("-" * w for w in widths))]
        lines += [fmt_row.format(*r) for r in rows]
        return "\n".join(lines) + "\n" + footer


def check_identifiable(W: NDArray[np.float64], names: Sequence[str],
                       rtol: float = RANK_RTOL) -> None:
    """Raise :class:`IdentifiabilityError` if ``W`` is numerically rank deficient.

    Column-pivoted QR orders the columns so that ``|R[k, k]|`` decreases; the columns
    pivoted past the numerical rank (``|R[k, k]| <= rtol |R[0, 0]|``) are the
    parameters that are linear combinations of the others. Columns are scaled to unit
    norm first, so the test does not depend on parameter units.
    """
    norms = np.linalg.norm(W, axis=0)
    zero = norms == 0
    scaled = W / np.where(zero, 1.0, norms)
    _, R, piv = scipy.linalg.qr(scaled, mode="economic", pivoting=True)
    d = np.abs(np.diag(R))
    rank = int(np.sum(d > rtol * (d[0] if d.size and d[0] > 0 else 1.0)))
    if rank < W.shape[1]:
        bad = [names[int(k)] for k in piv[rank:]]
        zero_names = [names[int(k)] for k in np.flatnonzero(zero)]
        extra = f" (zero columns: {', '.join(zero_names)})" if zero_names else ""
        raise IdentifiabilityError(
            f"W ({W.shape[0]} x {W.shape[1]}) has numerical rank {rank} < {W.shape[1]}: "
            f"parameters {', '.join(bad)} cannot be identified independently of the "
            f"others{extra}; regroup them or excite the system more",
            bad, rank)


def _ols(W: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.float64]:
    Q, R = scipy.linalg.qr(W, mode="economic")
    return np.asarray(scipy.linalg.solve_triangular(R, Q.T @ Y), dtype=float)


def _stats(W: NDArray[np.float64], Y: NDArray[np.float64], X: NDArray[np.float64]
           ) -> tuple[NDArray[np.float64], float, float, float, float, float]:
    r, c = W.shape
    res = Y - W @ X
    rn = float(np.linalg.norm(res))
    sigma_rho = rn / math.sqrt(r - c) if r > c else math.nan
    s = np.linalg.svd(W, compute_uv=False)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else math.inf
    # (W^T W)^-1 from the R factor: diag(R^-1 R^-T)
    _, R = scipy.linalg.qr(W, mode="economic")
    Rinv = scipy.linalg.solve_triangular(R, np.eye(c))
    cov_diag = np.sum(Rinv**2, axis=1)
    std = sigma_rho * np.sqrt(cov_diag)
    ymax = float(np.max(np.abs(Y))) if Y.size else 0.0
    maxrel = float(np.max(np.abs(res))) / ymax if ymax > 0 else math.inf
    return std, sigma_rho, rn, float(np.linalg.norm(Y)), maxrel, cond


def solve(W: ArrayLike, Y: ArrayLike, parameter_names: Sequence[str], method: str = "ols", *,
          row_groups: ArrayLike | None = None, units: Sequence[str] | None = None,
          rtol: float = RANK_RTOL, damp: float = 0.0) -> LSQResult:
    """Solve ``Y = W X + rho`` in the least-squares sense.

    Parameters
    ----------
    W : array_like, shape (r, c)
        Observation matrix, one column per parameter.
    Y : array_like, shape (r,)
        Measurement vector.
    parameter_names : sequence of str, length c
        Name of each column of ``W``.
    method : {"ols", "wls", "lsmr"}
        Ordinary (QR), weighted (4.1)-(4.3) or iterative (LSMR) least squares.
    row_groups : array_like of int, shape (r,), optional
        For ``"wls"``: the group (typically the joint) of each row; each group gets the
        weight ``1/sigma_j`` where ``sigma_j = ||rho_j|| / sqrt(r_j - c)`` is computed
        from the residuals of a first OLS pass on that group's ``r_j`` rows. Without
        ``row_groups`` all rows form one group (WLS then equals OLS).
    units : sequence of str, optional
        Parameter units, used in :meth:`LSQResult.table`.
    rtol : float
        Relative tolerance of the rank test (see :func:`check_identifiable`).
    damp : float
        ``"lsmr"`` only: Tikhonov damping of the column-scaled problem (the source's ILS
        regularization, ``lambda = 0.001``); ``0`` solves the plain least-squares problem.

    Returns
    -------
    LSQResult

    Raises
    ------
    IdentifiabilityError
        If ``W`` is rank deficient; the message names the unidentifiable parameters.
    ValueError
        On inconsistent shapes, non-finite data, fewer equations than unknowns or an
        unknown method.

    Examples
    --------
    >>> import numpy as np
    >>> W = np.column_stack([np.ones(5), np.arange(5.0)])
    >>> res = solve(W, 2.0 + 3.0 * np.arange(5.0), ["a", "b"])
    >>> np.round(res.estimates, 12).tolist()
    [2.0, 3.0]
    """
    method = check.choice("method", method, METHODS)
    Wa = np.asarray(W, dtype=float)
    Ya = np.asarray(Y, dtype=float)
    if Wa.ndim != 2:
        raise ValueError(f"W must be a 2-D array (rows x parameters), got shape {Wa.shape}")
    if Ya.ndim != 1 or Ya.shape[0] != Wa.shape[0]:
        raise ValueError(f"Y must be 1-D with {Wa.shape[0]} rows to match W, got shape "
                         f"{Ya.shape}")
    names = [str(n) for n in parameter_names]
    if len(names) != Wa.shape[1]:
        raise ValueError(f"parameter_names has {len(names)} names but W has {Wa.shape[1]} "
                         "columns")
    if units is not None and len(units) != len(names):
        raise ValueError(f"units has {len(units)} entries, expected {len(names)}")
    if not (np.all(np.isfinite(Wa)) and np.all(np.isfinite(Ya))):
        raise ValueError("W and Y must be finite (trim NaN edge samples before solving)")
    check.bounded("W", Wa, 1e150)  # squares and products of W stay finite
    check.bounded("Y", Ya, 1e150)
    r, c = Wa.shape
    if c == 0:
        raise ValueError("W has no columns: there is no parameter to identify")
    if r <= c:
        raise ValueError(f"need more equations than parameters: W has {r} rows and {c} "
                         "columns")
    check_identifiable(Wa, names, rtol)
    group_sigma = None
    if method == "wls":
        groups = (np.zeros(r, dtype=int) if row_groups is None
                  else np.asarray(row_groups))
        if groups.shape != (r,):
            raise ValueError(f"row_groups must have shape ({r},), got {groups.shape}")
        X0 = _ols(Wa, Ya)
        rho = Ya - Wa @ X0
        labels = np.unique(groups)
        weights = np.empty(r)
        sig = []
        for g in labels:
            sel = groups == g
            rj = int(sel.sum())
            if rj <= c:
                raise ValueError(f"row group {g!r} has {rj} rows; WLS needs more than the "
                                 f"{c} parameters in each group")
            s = float(np.linalg.norm(rho[sel])) / math.sqrt(rj - c)
            if s == 0:
                s = 1.0  # exact fit: nothing to weight
            sig.append(s)
            weights[sel] = 1.0 / s
        group_sigma = np.asarray(sig)
        Wa = Wa * weights[:, None]
        Ya = Ya * weights
        X = _ols(Wa, Ya)
    elif method == "lsmr":
        from scipy.sparse.linalg import lsmr

        # column scaling makes LSMR converge independently of parameter units
        norms = np.linalg.norm(Wa, axis=0)
        dmp = check.real("damp", damp, low=0.0)
        out = lsmr(Wa / norms, Ya, damp=dmp, atol=1e-14, btol=1e-14, maxiter=20 * c + 100)
        X = np.asarray(out[0], dtype=float) / norms
    else:
        X = _ols(Wa, Ya)
    std, sigma_rho, rn, yn, maxrel, cond = _stats(Wa, Ya, X)
    return LSQResult(names=names, estimates=X, std=std, sigma_rho=sigma_rho, residual_norm=rn,
                     y_norm=yn, max_relative_residual=maxrel, n_equations=r, cond=cond,
                     method=method, units=None if units is None else [str(u) for u in units],
                     group_sigma=group_sigma)
