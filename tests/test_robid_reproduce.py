"""The reproduction registry: reduced studies in the default run, full ones marked slow."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robid.reproduce import SOURCE_4_2, SOURCE_4_3, STUDIES

NAMES = ("table-2.2", "table-4.2", "table-4.3", "table-2.1", "pendulum", "noisy-4.2-4.3")


def test_registry_names():
    assert set(NAMES) <= set(STUDIES)
    for name in NAMES:
        assert STUDIES[name].name == name and STUDIES[name].description


def test_source_aggregate_row_is_the_norm_of_relative_errors():
    """Our reading of the source's summary row: ||(X - X_hat)/X||_2, checked on its tables."""
    for table in (SOURCE_4_2, SOURCE_4_3):
        for row in table.values():
            agg = np.linalg.norm(np.asarray(row["error_percent"]) / 100)
            assert agg == pytest.approx(row["aggregate"], abs=6e-4)


def _check_tables_4x(result, *, strict: bool):
    assert set(result["models"]) == {"IDIM-OLS", "IDIM-WLS", "power", "energy",
                                     "MF+power(1)", "MF+power(2)"}
    for name, m in result["models"].items():
        assert len(m["rows"]) == 8
        for r in m["rows"]:
            assert {"parameter", "true", "estimate", "error_percent", "source_estimate",
                    "source_error_percent"} <= set(r)
            assert r["error_percent"] == pytest.approx(
                100 * (r["estimate"] - r["true"]) / r["true"])
        # systematic errors no larger than the source's (summary row and worst parameter)
        assert m["aggregate"] <= m["source_aggregate"], name
        if strict or name in ("energy", "MF+power(1)", "MF+power(2)"):
            assert m["max_abs_error_percent"] <= m["source_max_abs_error_percent"], name


@pytest.mark.parametrize("name", ["table-4.2", "table-4.3"])
def test_tables_4_2_4_3_quick(name):
    res = STUDIES[name].run(quick=True)
    json.dumps(res)
    _check_tables_4x(res, strict=False)
    text = STUDIES[name].render(res)
    assert "MF+power(2)" in text and "source" in text


def test_table_2_2_quick():
    res = STUDIES["table-2.2"].run(quick=True)
    json.dumps(res)
    assert res["max_abs_error_percent"] < 0.3
    assert all(abs(r["error_percent"]) < 0.1 for r in res["rows"]
               if r["parameter"] in ("ZZ1R", "ZZ2", "LMX2", "LMY2"))
    assert "rel std" in STUDIES["table-2.2"].render(res)


def test_table_2_1_quick():
    res = STUDIES["table-2.1"].run(quick=True)
    json.dumps(res)
    rows = {r["parameter"]: r for r in res["rows"]}
    assert res["n_seeds"] >= 4
    # MF (2.10) identifies the friction better than IDIM, as in the source
    assert abs(rows["Fc"]["mf_error_percent"]) < abs(rows["Fc"]["idim_error_percent"])
    assert abs(rows["ZZ"]["mf_error_percent"]) < 1.0


def test_pendulum_quick():
    res = STUDIES["pendulum"].run(quick=True)
    json.dumps(res)
    for r in res["rows"]:
        assert abs(r["error_percent"]) < 5.0, r


def test_noisy_quick_structure():
    res = STUDIES["noisy-4.2-4.3"].run(quick=True)
    json.dumps(res)
    for label in ("butterworth", "jacobi"):
        table = res["differentiators"][label]
        for m in table.values():
            assert len(m["bias_percent"]) == 8 and all(s >= 0 for s in m["spread_percent"])
        rank = res["ranking"][label]
        assert sorted(rank["order"]) == sorted(res["source_ranking"])
    assert "ranking" in STUDIES["noisy-4.2-4.3"].render(res)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["table-4.2", "table-4.3"])
def test_tables_4_2_4_3_full(name):
    res = STUDIES[name].run()
    _check_tables_4x(res, strict=True)
    models = res["models"]
    assert models["MF+power(2)"]["n_equations"] > 29000


@pytest.mark.slow
def test_table_2_2_full():
    res = STUDIES["table-2.2"].run()
    # the source's claim: every parameter within 0.25 % (met with the exact quadrature;
    # trapezoidal sums on 11-sample windows give 0.27 % on Fv1, docs/robid.md)
    assert res["max_abs_error_percent"] < 0.25


@pytest.mark.slow
def test_table_2_1_full():
    res = STUDIES["table-2.1"].run()
    assert res["n_seeds"] >= 20
    for r in res["rows"]:
        assert abs(r["mf_error_percent"]) < 1.0
        assert abs(r["mf_error_percent"]) <= abs(r["idim_error_percent"]) + 0.5


@pytest.mark.slow
def test_pendulum_full():
    res = STUDIES["pendulum"].run()
    for r in res["rows"]:
        assert abs(r["error_percent"]) < 1.0
    assert res["velocity_rms_error"] < 0.01 * res["velocity_rms"]


@pytest.mark.slow
def test_noisy_full():
    res = STUDIES["noisy-4.2-4.3"].run()
    assert res["n_seeds"] >= 20
    for label in ("butterworth", "jacobi"):
        scores = res["ranking"][label]["scores"]
        # what the simulation shows (docs/robid.md): IDIM-WLS is the most accurate model,
        # while the reported relative standard deviations put MF + power first
        assert min(scores, key=scores.__getitem__) == "IDIM-WLS"
        assert res["ranking"][label]["order_by_relative_std"][:2] == ["MF+power", "IDIM-WLS"]


def test_one_registry_for_offline_and_online_studies():
    """Both study modules register in robid.study; reproduce only collects them."""
    from robid.online.studies import ONLINE_STUDIES
    from robid.studies.offline import OFFLINE_STUDIES
    from robid.study import Study, register, registered

    reg = registered()
    assert set(reg) == set(STUDIES) == {s.name for s in OFFLINE_STUDIES} | set(ONLINE_STUDIES)
    assert all(reg[s.name] is s for s in OFFLINE_STUDIES)
    assert register(reg["pendulum"]) is reg["pendulum"]  # registering again is a no-op
    clash = Study("pendulum", "another", lambda quick: {}, str)
    with pytest.raises(ValueError, match="a study named 'pendulum' is already registered"):
        register(clash)
    with pytest.raises(ValueError, match="needs a runner or seeded runs that summarize"):
        Study("empty", "no runner", None, str)
    with pytest.raises(ValueError, match="runs one fixed experiment; seeds apply to its"):
        STUDIES["pendulum"].run(quick=True, seeds=[np.random.SeedSequence(0)])
