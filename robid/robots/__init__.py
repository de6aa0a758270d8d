"""Closed-form robot models, all linear in their base parameters (see :class:`RobotModel`)."""

from __future__ import annotations

from typing import Any

from .base import RobotModel, parameter_vector
from .one_joint import OneR, Pendulum
from .two_r import TwoR

__all__ = ["OneR", "Pendulum", "RobotModel", "TwoR", "parameter_vector"]


def __getattr__(name: str) -> Any:
    # EMPS models live in robid/robots/emps.py (maintained separately); expose its
    # public names here without importing it eagerly.
    from . import emps

    try:
        return getattr(emps, name)
    except AttributeError:
        raise AttributeError(f"module 'robid.robots' has no attribute {name!r}") from None
