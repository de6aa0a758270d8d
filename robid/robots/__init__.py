"""Closed-form robot models, all linear in their base parameters (see :class:`RobotModel`)."""

from __future__ import annotations

from .base import RobotModel, parameter_vector
from .emps import EMPSMotorOnly, EMPSRigid
from .one_joint import OneR, Pendulum
from .serial import DHRow, SerialChain
from .two_r import TwoR

__all__ = ["DHRow", "EMPSMotorOnly", "EMPSRigid", "OneR", "Pendulum", "RobotModel",
           "SerialChain", "TwoR", "parameter_vector"]
