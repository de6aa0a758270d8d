"""Identification models: each builds the linear system ``Y = W X + rho`` from data.

Filters are passed in (:class:`FilterSet`), never constructed here.
"""

from .energy import energy_system
from .idim import idim_system
from .mf_power import mf_power_system
from .power import power_system
from .processing import FilterSet, HeldInput, States, central_difference, decimate, estimate_states
from .system import LinearSystem

__all__ = ["FilterSet", "HeldInput", "LinearSystem", "States", "central_difference",
           "decimate", "energy_system", "estimate_states", "idim_system", "mf_power_system",
           "power_system"]
