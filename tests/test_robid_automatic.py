"""robid.identify without filters: the automatic FilterSet from the data's rate and band."""

from __future__ import annotations

import numpy as np
import pytest

from jacobidiff.bandwidth import estimate_band
from robid import identify, robots, simulate
from robid.datasets import Measurement
from robid.identify import automatic_filters
from robid.trajectories import QuinticViaPoints


@pytest.fixture(scope="module")
def noisy() -> tuple[robots.TwoR, object]:
    robot = robots.TwoR()
    traj = QuinticViaPoints.random(12, duration=20.0, seed=1)
    data = simulate(robot, robot.reference_parameters, traj, fs=100.0)
    return robot, data.with_noise(60.0, seed=2)


def test_one_band_for_every_order(noisy: tuple[robots.TwoR, object]) -> None:
    _, data = noisy
    fset = automatic_filters(data, "idim")
    band = estimate_band(np.asarray(data.q), 100.0, 2, axis=0).cutoff
    filters = (fset.position, fset.velocity, fset.acceleration)
    assert [f.order for f in filters] == [0, 1, 2]
    for f in filters:
        assert f.fs == 100.0 and f.delay == 0.0  # central designs
        assert f.ntaps <= data.t.size
        assert f.cutoff() == pytest.approx(band, rel=0.08)
    assert fset.torque is None  # the torque gets the position filter
    energy = automatic_filters(data, "energy")
    assert energy.acceleration is None
    given = automatic_filters(data, "energy", cutoff=5.0)
    assert given.velocity.cutoff() == pytest.approx(5.0, rel=0.08)


def test_identify_defaults_to_the_automatic_filters(noisy: tuple[robots.TwoR, object]) -> None:
    robot, data = noisy
    auto = identify(data, robot, "energy", trim=2.0)
    explicit = identify(data, robot, "energy", filters=automatic_filters(data, "energy"),
                        trim=2.0)
    np.testing.assert_array_equal(auto.estimates, explicit.estimates)
    assert np.all(np.abs(auto.errors_percent(robot.reference_parameters)) < 1.0)


def test_measurement_with_default_units(noisy: tuple[robots.TwoR, object]) -> None:
    robot, data = noisy
    m = Measurement(data.t, data.q, data.tau)
    assert m.q_units == ("rad", "rad") and m.tau_units == ("N m", "N m")
    res = identify(m, robot, "energy", trim=2.0)
    np.testing.assert_allclose(res.estimates, identify(data, robot, "energy",
                                                       trim=2.0).estimates)


def test_bad_input(noisy: tuple[robots.TwoR, object]) -> None:
    _, data = noisy
    with pytest.raises(ValueError, match="model"):
        automatic_filters(data, "magic")
    with pytest.raises(ValueError, match="cutoff"):
        automatic_filters(data, "energy", cutoff=60.0)
