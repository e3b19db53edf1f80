"""N-1 contingency study: every substation is listed, taking one out never raises the lowest pantograph voltage,
delays and curtailment are measured against the base run, and bad input is a clear error (exit 2)."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from tiny_line import scenario
from typer.testing import CliRunner

from cli import app
from railnet.studies.contingency import BASE, contingency_study


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> pd.DataFrame:
    tmp = tmp_path_factory.mktemp("n1")
    return contingency_study(scenario(tmp), workers=1, cache_dir=tmp / "cache", progress=False)


def test_lists_every_substation_in_line_order(study):
    assert list(study["outage"]) == [BASE, "SA", "SB", "SC"]
    assert list(study["km"].iloc[1:]) == [0.0, 12.0, 24.0]


def test_removing_a_substation_never_raises_the_minimum_voltage(study):
    base = study.iloc[0]
    out = study.iloc[1:]
    assert (out["min_pantograph_voltage_v"] <= base["min_pantograph_voltage_v"] + 1e-6).all()
    assert (out["min_voltage_change_v"] <= 1e-6).all()
    # train B starts at km 29 on the stub km 24-30 fed by SC alone: without SC it draws from SB 17 km away
    worst = out.sort_values("min_pantograph_voltage_v").iloc[0]
    assert worst["outage"] == "SC"
    assert worst["curtailed_kwh"] >= base["curtailed_kwh"] and worst["line_losses_kwh"] > base["line_losses_kwh"]
    assert base["max_delay_s"] == 0.0 and (out["max_delay_s"] >= -1.0).all()


def test_cli_writes_report_and_resumes(tmp_path):
    path = scenario(tmp_path)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["study", "contingency", path, "--out", str(out)])
    assert r.exit_code == 0, r.output
    df = pd.read_csv(out / "contingency.csv")
    assert list(df["outage"]) == [BASE, "SA", "SB", "SC"]
    data = json.loads((out / "contingency.json").read_text())
    assert len(data["cases"]) == 4 and "worst single outage: SC" in " ".join(data["findings"])
    assert (out / "contingency.png").stat().st_size > 1000 and "SB" in (out / "contingency.html").read_text()
    n_cached = len(list((out / "cache").rglob("*.pkl")))
    assert n_cached == 4
    r2 = CliRunner().invoke(app, ["study", "contingency", path, "--out", str(out)])
    assert r2.exit_code == 0 and pd.read_csv(out / "contingency.csv").equals(df)


@pytest.mark.parametrize(("args", "text"), [
    (["--dt", "nan"], "--dt: must be in (0, 10] s"),
    (["--workers", "0"], "--workers: must be at least 1"),
])
def test_bad_input_exit_2(tmp_path, args, text):
    r = CliRunner().invoke(app, ["study", "contingency", scenario(tmp_path), "--out", str(tmp_path / "o"), *args])
    assert r.exit_code == 2 and text in r.output, r.output


def test_missing_scenario_exit_2(tmp_path):
    r = CliRunner().invoke(app, ["study", "contingency", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "nope.yaml" in r.output and "Traceback" not in r.output
