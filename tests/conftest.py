"""Shared test configuration: hypothesis profiles and the non-interactive plot backend."""

from __future__ import annotations

import os

import matplotlib
import pytest
from emps_data import emps_file
from hypothesis import HealthCheck, settings

from robid.datasets import EMPSRun, load_emps

matplotlib.use("Agg")

settings.register_profile("dev", max_examples=50, deadline=None, derandomize=False)
settings.register_profile("ci", max_examples=200, deadline=None, derandomize=True,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("nightly", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE",
                                     "ci" if os.environ.get("CI") == "true" else "dev"))


@pytest.fixture(scope="session")
def run1() -> EMPSRun:
    """The EMPS estimation run (``DATA_EMPS.mat``), loaded once; skips when absent."""
    return load_emps(emps_file("DATA_EMPS.mat"))


@pytest.fixture(scope="session")
def run2() -> EMPSRun:
    """The EMPS validation run with force pulses (``DATA_EMPS_PULSES.mat``)."""
    return load_emps(emps_file("DATA_EMPS_PULSES.mat"))
