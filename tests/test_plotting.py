"""bode_plot: overlays, units, modes, errors (Agg backend, nothing shown)."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

from jacobidiff import ButterworthDifference, CentralJacobi, bode_plot, design

matplotlib.use("Agg")
import matplotlib.pyplot as plt


@pytest.fixture(autouse=True)
def _close() -> None:
    yield
    plt.close("all")


def test_required_interface_overlay() -> None:
    dsg = design(order=1, cutoff=8.0, fs=100.0, kind="central", kappa=2.0, mu=2.0, q=2,
                 rule="exact")
    bw = ButterworthDifference(order=2, filter_order=6, cutoff=8.0, zero_phase=True).realize(100.0)
    _fig, axes = bode_plot([dsg.filter, bw])
    assert len(axes) == 2 and matplotlib.get_backend().lower() == "agg"
    labels = [ln.get_label() for ln in axes[0].lines]
    assert dsg.filter.name in labels and bw.name in labels
    assert "ideal (jω)^1" in labels and "ideal (jω)^2" in labels  # one reference per order
    # the plotted magnitude is the filter's own response in dB
    x, y = axes[0].lines[0].get_data()
    np.testing.assert_allclose(y, 20 * np.log10(np.abs(dsg.filter.response(x))), atol=1e-9)
    # phase panel: unwrapped degrees starting near 90 for a first-order differentiator
    _, ph = axes[1].lines[0].get_data()
    assert ph[0] == pytest.approx(90.0, abs=1.0)


def test_units_modes_and_given_axes() -> None:
    filt = CentralJacobi(order=2, kappa=2.0, mu=2.0, q=2, N=28).fir(100.0, rule="exact")
    f = np.linspace(0.5, 50.0, 100)
    _fig, axes = bode_plot(filt, f, units="rad/s", magnitude="normalized", log_frequency=True)
    x, y = axes[0].lines[0].get_data()
    np.testing.assert_allclose(x, 2 * math.pi * f)
    np.testing.assert_allclose(y, filt.frequency_response(f).normalized_amplitude)
    assert axes[0].get_xscale() == "log" and "rad/s" in axes[-1].get_xlabel()
    fig2, ax = plt.subplots()
    fig3, out = bode_plot([filt.frequency_response(f)], magnitude="linear", phase=False, axes=ax,
                          ideal=False, labels=["mine"])
    assert fig3 is fig2 and len(out) == 1 and out[0].lines[0].get_label() == "mine"


def test_bad_arguments() -> None:
    filt = CentralJacobi(order=1, kappa=1.0, mu=1.0, q=1, N=20).fir(100.0)
    with pytest.raises(ValueError, match="units"):
        bode_plot(filt, units="kHz")
    with pytest.raises(ValueError, match="magnitude"):
        bode_plot(filt, magnitude="power")
    with pytest.raises(ValueError, match="labels"):
        bode_plot([filt], labels=["a", "b"])
    with pytest.raises(TypeError, match="filters or FrequencyResponse"):
        bode_plot([np.ones(3)])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="at least one"):
        bode_plot([])
    _, ax = plt.subplots()
    with pytest.raises(ValueError, match="axes"):
        bode_plot(filt, axes=ax)


def test_docstring_examples_of_the_analysis_modules() -> None:
    import doctest
    import importlib

    for name in ("frequency", "cutoff", "bounds", "continuous", "tuning", "comparators",
                 "plotting"):
        mod = importlib.import_module(f"jacobidiff.{name}")
        result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert result.failed == 0, name
        assert result.attempted > 0 or name == "frequency", name
