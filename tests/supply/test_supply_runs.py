"""The adequacy layer on a run (tiny line with ratings): the summary keys of issue 23 in summary.json, the
metering table, the report section, ``railnet study supply`` with a group out and N-1, and its bad input."""

from __future__ import annotations

import copy
import json

import pandas as pd
import pytest
import yaml
from tiny_line import LINE, scenario
from typer.testing import CliRunner

from cli import app
from railnet import load_scenario, simulate
from railnet.supply.adequacy import SUBSTATION_KEYS

RATINGS = {"substations": {"default": {"groups": [{"count": 2, "rated_power_kw": 2500, "duty_class": "VI",
                                                    "no_load_loss_kw": 5, "load_loss_kw": 25,
                                                    "rectifier_loss_kw": 5}]}},
           "breakers": [{"setting_a": 4500}],
           "conductor_types": {"CL540": {"continuous_a": 2400, "short_time_a": 3600}},
           "conductors": [{"type": "CL540"}]}


def rated_scenario(tmp, ratings=RATINGS) -> str:
    path = scenario(tmp)
    line = copy.deepcopy(LINE)
    if ratings is not None:
        line["electrical"]["ratings"] = ratings
    (tmp / "line.yaml").write_text(yaml.safe_dump(line))
    return path


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return simulate(load_scenario(rated_scenario(tmp_path_factory.mktemp("rated"))))


def test_summary_keys(run):
    s = run.summary
    for sid in ("SA", "SB", "SC"):
        f = s["substations"][sid]
        assert set(SUBSTATION_KEYS) <= set(f)
        assert f["rated_power_w"] == 5.0e6 and f["tripped"] is False
        assert f["peak_power_w_1min"] >= f["peak_power_w_15min"] >= f["peak_power_w_60min"] > 0
        assert f["grid_energy_kwh"] > f["dc_energy_kwh"] == pytest.approx(f["energy_out_kwh"])
    assert {"sections", "failing", "warnings"} <= set(s["protection"])
    assert {"segments", "overloaded", "max_loading"} <= set(s["conductors"])
    assert s["conductors"]["kcl_imbalance_a"] < 1.0  # the recorded currents balance: the reconstruction holds
    assert s["supply_adequacy"]["findings"]
    json.dumps(s, allow_nan=False)


def test_adequacy_off_skips_only_the_assessment(run, tmp_path):
    """``simulate(..., adequacy=False)`` (the optimisers' candidate runs) leaves out the assessment's keys and
    table and changes nothing else."""
    off = simulate(load_scenario(rated_scenario(tmp_path)), adequacy=False).summary
    assert not {"protection", "conductors", "supply_adequacy", "voltage_limits"} & set(off)
    assert "rated_power_w" not in off["substations"]["SA"]
    assert off["energy_kwh"] == run.summary["energy_kwh"]


def test_metering_table_sums_to_the_energies(run):
    m = run.table("metering")
    for sid, g in m.groupby("id"):
        f = run.summary["substations"][sid]
        assert g["dc_energy_kwh"].sum() == pytest.approx(f["dc_energy_kwh"])
        assert g["ac_energy_kwh"].sum() == pytest.approx(f["grid_energy_kwh"])


def test_written_and_reported(run, tmp_path):
    from railnet.report.html import build_report

    run.write(tmp_path / "out", plot=False)
    assert (tmp_path / "out" / "metering.parquet").is_file()
    build_report(tmp_path / "out")
    html = (tmp_path / "out" / "report.html").read_text()
    assert "Supply adequacy" in html and "Protection check" in html and "Contact-line loading" in html


def test_without_ratings_nothing_is_added(tmp_path):
    s = simulate(load_scenario(rated_scenario(tmp_path, None))).summary
    assert "protection" not in s and "rated_power_w" not in s["substations"]["SA"]


def test_study_group_out_and_n_1(tmp_path):
    out = tmp_path / "study"
    r = CliRunner().invoke(app, ["study", "supply", rated_scenario(tmp_path), "--out", str(out),
                                 "--groups-out", "SB", "--n-1"])
    assert r.exit_code == 0, r.output
    subs = pd.read_csv(out / "substations.csv")
    assert list(subs["case"].unique()) == ["base", "SB one group out", "SA out", "SB out", "SC out"]
    base = subs[(subs["case"] == "base") & (subs["substation"] == "SB")].iloc[0]
    one = subs[(subs["case"] == "SB one group out") & (subs["substation"] == "SB")].iloc[0]
    assert one["rated_power_w"] == base["rated_power_w"] / 2 and one["groups_in_service"] == 1
    assert one["thermal_utilisation_max"] > base["thermal_utilisation_max"]
    out_sb = subs[(subs["case"] == "SB out") & (subs["substation"] == "SB")].iloc[0]
    assert out_sb["grid_energy_kwh"] == pytest.approx(0.0, abs=1e-9)  # out of service: no power, no losses
    doc = json.loads((out / "adequacy.json").read_text())
    assert [c["case"] for c in doc["cases"]][:2] == ["base", "SB one group out"]
    for name in ("protection.csv", "conductors.csv", "metering.csv", "adequacy.html"):
        assert (out / name).is_file()


@pytest.mark.parametrize(("args", "text"), [
    (["--groups-out", "SX"], "--groups-out: unknown substation 'SX'"),
    (["--dt", "0"], "--dt: must be in (0, 10] s"),
    (["--workers", "0"], "--workers: must be >= 1"),
])
def test_study_bad_input_exit_2(tmp_path, args, text):
    r = CliRunner().invoke(app, ["study", "supply", rated_scenario(tmp_path), "--out", str(tmp_path / "o"), *args])
    assert r.exit_code == 2 and text in r.output and "Traceback" not in r.output, r.output


def test_study_needs_ratings(tmp_path):
    r = CliRunner().invoke(app, ["study", "supply", rated_scenario(tmp_path, None), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "electrical.ratings: required for a supply study" in r.output, r.output
