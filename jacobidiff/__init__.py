"""Algebraic (Jacobi) numerical differentiators as exact FIR filters.

Conventions used throughout (see the documentation's *Concepts* page):

* taps follow scipy's ``lfilter`` order, ``h[0]`` multiplies the newest sample;
* ``y[i]`` of ``apply`` estimates ``x^(n)`` at ``t_i - delay`` (``delay`` in seconds);
* ``kappa`` weights the newest (future, for central filters) end of the window,
  ``mu`` the oldest (past) end.
"""

from . import chunked as chunked  # registers dask arrays for Filter.apply
from . import export as export  # registers FIRFilter.export
from . import fixedpoint as fixedpoint  # registers FIRFilter.quantize
from .bounds import ContinuousBounds, ErrorBounds, continuous_bounds, error_bounds
from .comparators import ButterworthDifference, FIRDifference, SavitzkyGolay
from .continuous import continuous_response
from .cutoff import cutoff, shape_metrics
from .designs import CausalJacobi, CentralJacobi, optimal_xi
from .differentiate import Derivative, differentiate
from .filters import Filter, FIRFilter, TrimmedEstimate
from .frequency import FrequencyResponse
from .pareto import ParetoFront, pareto
from .plotting import bode_plot
from .streambank import AlignedEstimates, StreamBank
from .streaming import FIRStream
from .tuning import Design, design, match_cutoff

__all__ = [
    "AlignedEstimates",
    "ButterworthDifference",
    "CausalJacobi",
    "CentralJacobi",
    "ContinuousBounds",
    "Derivative",
    "Design",
    "ErrorBounds",
    "FIRDifference",
    "FIRFilter",
    "FIRStream",
    "Filter",
    "FrequencyResponse",
    "ParetoFront",
    "SavitzkyGolay",
    "StreamBank",
    "TrimmedEstimate",
    "bode_plot",
    "continuous_bounds",
    "continuous_response",
    "cutoff",
    "design",
    "differentiate",
    "error_bounds",
    "match_cutoff",
    "optimal_xi",
    "pareto",
    "shape_metrics",
]

__version__ = "0.1.0"
