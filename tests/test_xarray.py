"""The ``jd`` accessor on xarray objects: rate from the coordinate, labels, attrs, dask/zarr."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest

from jacobidiff import CausalJacobi, CentralJacobi, FIRFilter, cutoff

xr = pytest.importorskip("xarray", reason="xarray is an optional extra ([xarray])")
jx = pytest.importorskip("jacobidiff.xarray")

FS = 100.0
T0 = 5.0  # the record does not start at 0


@cache
def _causal() -> FIRFilter:
    return CausalJacobi(1, 2.0, 2.0, 1, T=0.2, xi="optimal").fir(FS, "exact")


@cache
def _central() -> FIRFilter:
    return CentralJacobi(1, 2.0, 2.0, 2, T=0.2).fir(FS, "exact")


@cache
def _whole_delay() -> FIRFilter:
    return CausalJacobi(1, 2.0, 2.0, 0, N=20, xi=0.5).fir(FS, "exact")  # delay 10 samples


def _record(n: int = 400, channels: int = 3) -> xr.DataArray:
    t = T0 + np.arange(n) / FS
    rng = np.random.default_rng(0)
    x = np.stack([np.sin(2 * np.pi * (1 + c) * t) for c in range(channels)], axis=1)
    x = x + 1e-3 * rng.standard_normal(x.shape)
    return xr.DataArray(x, dims=("time", "channel"),
                        coords={"time": t, "channel": ["a", "b", "c"][:channels]},
                        attrs={"units": "m", "source": "test"}, name="position")


def _poly(t: np.ndarray) -> np.ndarray:
    return 0.5 * (t - T0) ** 3 - (t - T0)


def _dpoly(t: np.ndarray) -> np.ndarray:
    return 1.5 * (t - T0) ** 2 - 1.0


def test_causal_output_is_labeled_with_the_instants_it_estimates() -> None:
    f = _causal()
    assert f.delay * FS % 1 > 1e-3  # a fractional delay: labels, not an integer shift
    x = _record()
    y = x.jd.apply(f, dim="time")
    np.testing.assert_allclose(y.time, x.time - f.delay, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(y.values, f.apply(x.values, axis=0))
    assert y.dims == x.dims and list(y.channel.values) == ["a", "b", "c"]
    # on a polynomial of the exactness degree the labeled instants are exact
    t = x.time.values
    p = xr.DataArray(_poly(t), coords={"time": t}, dims="time")
    dp = p.jd.apply(f, dim="time")
    ok = ~np.isnan(dp.values)
    np.testing.assert_allclose(dp.values[ok], _dpoly(dp.time.values[ok]), atol=1e-9)


def test_central_output_keeps_the_coordinate_and_estimates_every_sample() -> None:
    f = _central()
    x = _record().transpose("channel", "time")
    y = x.jd.apply(f, dim="time", edges="shrink")
    assert f.delay == 0.0
    np.testing.assert_array_equal(y.time, x.time)
    np.testing.assert_array_equal(y.values, f.apply(x.values, axis=1, edges="shrink"))
    t = x.time.values
    p = xr.DataArray(_poly(t), coords={"time": t}, dims="time")
    np.testing.assert_allclose(p.jd.apply(f, edges="shrink").values, _dpoly(t), atol=1e-8)


def test_datetime64_coordinate_gives_the_rate_and_shifted_labels() -> None:
    f = _causal()
    start = np.datetime64("2024-03-01T12:00:00.000000000")
    t = start + (np.arange(500) * 10_000_000).astype("timedelta64[ns]")  # 100 Hz
    seconds = np.arange(500) / FS
    x = xr.DataArray(_poly(T0 + seconds), coords={"time": t}, dims="time")
    assert x.jd.sampling_rate("time") == pytest.approx(FS, rel=1e-12)
    y = x.jd.apply(f, dim="time")
    assert y.time.dtype == t.dtype
    shift = (t - y.time.values) / np.timedelta64(1, "ns")
    np.testing.assert_array_equal(shift, round(f.delay * 1e9))
    ok = ~np.isnan(y.values)
    tau = (y.time.values[ok] - start) / np.timedelta64(1, "ns") * 1e-9
    np.testing.assert_allclose(y.values[ok], _dpoly(T0 + tau), atol=1e-7)


def test_timedelta_and_integer_seconds_coordinates() -> None:
    t = (np.arange(50) * 10).astype("timedelta64[ms]")
    assert jx.sampling_rate(xr.DataArray(np.zeros(50), coords={"t": t}, dims="t"), "t") == (
        pytest.approx(100.0))
    s = xr.DataArray(np.zeros(30), coords={"t": np.arange(30) * 2}, dims="t")
    assert jx.sampling_rate(s, "t") == pytest.approx(0.5)


def test_align_keeps_the_coordinate_and_pads_with_nan() -> None:
    f = _whole_delay()
    m = round(f.delay * FS)
    assert m == 10
    x = _record()
    labeled = x.jd.apply(f, dim="time")
    aligned = x.jd.apply(f, dim="time", align=True)
    np.testing.assert_array_equal(aligned.time, x.time)
    np.testing.assert_array_equal(aligned.values[:-m], labeled.values[m:])
    assert np.isnan(aligned.values[-m:]).all()
    # the aligned estimate refers to the input instant itself
    assert f.exactness_degree == 2
    t = x.time.values
    p = xr.DataArray((t - T0) ** 2, coords={"time": t}, dims="time")
    got = p.jd.apply(f, align=True).values
    ok = ~np.isnan(got)
    np.testing.assert_allclose(got[ok], 2 * (t - T0)[ok], atol=1e-9)
    trimmed = p.jd.apply(f, edges="trim", align=True)
    np.testing.assert_allclose(trimmed.values, 2 * (trimmed.time.values - T0), atol=1e-9)
    assert set(trimmed.time.values) <= set(t)
    with pytest.raises(ValueError, match="whole number of samples"):
        x.jd.apply(_causal(), align=True)


def test_trim_cuts_the_coordinate_to_complete_windows() -> None:
    f = _causal()
    x = _record()
    y = x.jd.apply(f, dim="time", edges="trim")
    want = f.apply(x.values, axis=0, edges="trim")
    np.testing.assert_array_equal(y.values, want.y)
    np.testing.assert_allclose(y.time.values, T0 + want.t, atol=1e-12)


def test_attrs_record_the_design() -> None:
    f = _causal()
    y = _record().jd.apply(f, dim="time")
    a = y.attrs
    assert a["source"] == "test" and a["units"] == "m s-1"
    assert (a["jd_order"], a["jd_kind"], a["jd_kappa"], a["jd_mu"], a["jd_q"]) == (
        1, "causal", 2.0, 2.0, 1)
    assert a["jd_N"] == f.ntaps - 1 == 20
    assert a["jd_fs_hz"] == FS and a["jd_delay_s"] == f.delay
    assert a["jd_exactness_degree"] == f.exactness_degree
    assert a["jd_xi"] == pytest.approx(f.design.xi_value)
    assert a["jd_cutoff_hz"] == pytest.approx(cutoff(f))
    assert _record().attrs["units"] == "m"  # the input is untouched


def test_dataset_filters_every_time_variable_and_keeps_the_others() -> None:
    f = _causal()
    x = _record()
    ds = xr.Dataset({"q": x, "tau": 2 * x.isel(channel=0, drop=True),
                     "gain": ("channel", [1.0, 2.0, 3.0])}, attrs={"robot": "emps"})
    out = ds.jd.apply(f, dim="time")
    np.testing.assert_array_equal(out["q"].values, f.apply(x.values, axis=0))
    np.testing.assert_array_equal(out["tau"].values, f.apply(2 * x.values[:, 0]))
    np.testing.assert_array_equal(out["gain"].values, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(out.time, x.time - f.delay, atol=1e-12)
    assert out.attrs == {"robot": "emps"} and out["q"].attrs["jd_kind"] == "causal"


def test_dask_backed_arrays_stay_lazy_and_equal_numpy() -> None:
    pytest.importorskip("dask", reason="dask is an optional extra ([dask])")
    from jacobidiff.chunked import is_dask_array

    for f, edges in ((_causal(), "nan"), (_central(), "shrink"), (_central(), "trim")):
        x = _record(1000)
        lazy = x.chunk({"time": 150, "channel": 1})
        y = lazy.jd.apply(f, dim="time", edges=edges)
        assert is_dask_array(y.data)
        want = x.jd.apply(f, dim="time", edges=edges)
        xr.testing.assert_allclose(y.compute(), want, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(y.time, want.time)


def test_zarr_backed_dataset(tmp_path: Path) -> None:
    pytest.importorskip("zarr", reason="zarr is an optional extra ([xarray])")
    pytest.importorskip("dask", reason="dask is an optional extra ([dask])")
    f = _central()
    record = _record(800).drop_vars("channel")  # strings have no stable zarr v3 type yet
    ds = xr.Dataset({"q": record}).chunk({"time": 200})
    store = tmp_path / "record.zarr"
    ds.to_zarr(store, mode="w", consolidated=False)
    opened = xr.open_zarr(store, consolidated=False)
    out = opened.jd.apply(f, dim="time", edges="shrink")
    want = record.jd.apply(f, dim="time", edges="shrink")
    xr.testing.assert_allclose(out["q"].compute(), want, rtol=1e-12, atol=1e-12)
    # the design attrs are plain numbers and strings: the result can be stored too
    out.to_zarr(tmp_path / "derivative.zarr", mode="w", consolidated=False)
    back = xr.open_zarr(tmp_path / "derivative.zarr", consolidated=False)
    assert back["q"].attrs["jd_q"] == 2 and back["q"].attrs["jd_kind"] == "central"


def test_differentiate_labels_and_records_the_automatic_design() -> None:
    x = _record(600)
    d = x.jd.differentiate(dim="time", order=1, cutoff=8.0)
    from jacobidiff import differentiate

    want = differentiate(x.values, FS, 1, cutoff=8.0, axis=0)
    np.testing.assert_array_equal(d.values, want.y)
    np.testing.assert_allclose(d.time, T0 + want.t, atol=1e-12)
    assert d.attrs["jd_band_hz"] == 8.0 and d.attrs["jd_kind"] == "central"
    assert d.attrs["jd_ntaps"] == want.filter.ntaps and not np.isnan(d.values).any()
    causal = x.isel(channel=0).jd.differentiate(order=1, cutoff=8.0, kind="causal")
    np.testing.assert_allclose(causal.time, x.time - causal.attrs["jd_delay_s"], atol=1e-12)
    ds = xr.Dataset({"q": x}).jd.differentiate(order=2, cutoff=8.0)
    assert ds["q"].attrs["jd_order"] == 2 and ds["q"].attrs["units"] == "m s-2"


def test_differentiate_on_a_dask_backed_array_gives_the_in_memory_values() -> None:
    pytest.importorskip("dask", reason="dask is an optional extra ([dask])")
    x = _record(600)
    got = x.chunk({"time": 200}).jd.differentiate(dim="time", order=1, cutoff=8.0)
    want = x.jd.differentiate(dim="time", order=1, cutoff=8.0)
    xr.testing.assert_allclose(got.compute(), want, rtol=1e-12, atol=1e-12)
    assert got.attrs == want.attrs


def test_differentiate_of_a_dask_backed_array_stays_lazy_with_the_band_estimated() -> None:
    pytest.importorskip("dask", reason="dask is an optional extra ([dask])")
    from jacobidiff.chunked import is_dask_array

    x = _record(600)
    lazy = x.chunk({"time": 130, "channel": 1})
    got = lazy.jd.differentiate(dim="time", order=1, kind="causal")
    assert is_dask_array(got.data)
    want = x.jd.differentiate(dim="time", order=1, kind="causal")
    assert got.attrs == want.attrs and got.attrs["jd_delay_s"] > 0
    np.testing.assert_array_equal(got.time, want.time)
    xr.testing.assert_allclose(got.compute(), want, rtol=1e-12, atol=1e-12)


def test_errors_name_the_problem() -> None:
    x = _record(100)
    with pytest.raises(ValueError, match="dim 'tme' is not a dimension"):
        x.jd.apply(_causal(), dim="tme")
    with pytest.raises(ValueError, match="has no coordinate"):
        x.drop_vars("time").jd.apply(_causal(), dim="time")
    t = x.time.values.copy()
    t[37] += 0.004
    worst = r"not uniform: step 3[67] \(from 5\.3\d+ to 5\.3\d+\) is 0\.0[01][46] s"
    with pytest.raises(ValueError, match=worst):
        x.assign_coords(time=t).jd.apply(_causal())
    with pytest.raises(ValueError, match="not uniform"):
        x.assign_coords(time=t[::-1]).jd.differentiate(cutoff=8.0)
    with pytest.raises(ValueError, match="realized at 100 Hz"):
        x.assign_coords(time=x.time * 2).jd.apply(_causal())
    with pytest.raises(TypeError, match="must hold seconds"):
        x.assign_coords(time=[str(v) for v in x.time.values]).jd.apply(_causal())
    with pytest.raises(ValueError, match="at least 2 values"):
        x.isel(time=[0]).jd.apply(_causal())
    with pytest.raises(ValueError, match="edges must be one of"):
        x.jd.apply(_causal(), edges="zero")
    with pytest.raises(TypeError, match="Filter"):
        x.jd.apply(np.ones(3))
    with pytest.raises(ValueError, match="no data variable"):
        xr.Dataset({"g": ("channel", [1.0])}, coords={"time": [0.0, 0.01]}).jd.apply(
            _causal(), dim="time")
