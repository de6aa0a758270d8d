"""Measured data: the measurement type and loaders with validation (EMPS benchmark)."""

from .emps import EMPSRun, emps_data_dir, find_emps_file, load_emps
from .measurement import Measurement, uniform_period

__all__ = ["EMPSRun", "Measurement", "emps_data_dir", "find_emps_file", "load_emps",
           "uniform_period"]
