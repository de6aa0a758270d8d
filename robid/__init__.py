"""Robot dynamic identification with pluggable differentiators.

Typical use (see :func:`robid.identify.identify` for a runnable example)::

    from robid import robots, simulate, identify
    robot = robots.TwoR()
    data = simulate(robot, robot.reference_parameters, trajectory, fs=100.0)
    res = identify(data, robot, model="mf-power", filters=filters, bank=bank, lsq="ols")
"""

from . import datasets, robots
from .identify import MODELS, Identification, build_system, identify
from .lsq import IdentifiabilityError, LSQResult, solve
from .models import FilterSet, LinearSystem
from .simulate import SimulationData, add_noise, simulate

__all__ = ["MODELS", "FilterSet", "IdentifiabilityError", "Identification", "LSQResult",
           "LinearSystem", "SimulationData", "add_noise", "build_system", "datasets",
           "identify", "robots", "simulate", "solve"]
