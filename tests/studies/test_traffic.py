"""Thesis 4.4 traffic study: one bundled scenario through the CLI (table, battery rows, SOC figures), the E464
battery gains read from the thesis's braking (docs/studies.md), and bad input."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import railnet
from cli import app
from railnet.studies.common import Runner
from railnet.studies.traffic import bundled_scenarios, traffic_study

THESIS = railnet.paths.timetables_dir() / "thesis"


def test_cli_one_scenario(tmp_path):
    res = CliRunner().invoke(app, ["study", "traffic", str(THESIS / "e464_twoway_sim3.yaml"), "--out",
                                   str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    table = pd.read_csv(tmp_path / "out" / "traffic.csv")
    bats = pd.read_csv(tmp_path / "out" / "traffic_batteries.csv").set_index("battery")
    assert list(table["scenario"]) == ["e464_twoway_sim3"] and "7 %" in table["thesis_reports"].iloc[0]
    # both trains brake in the SSE06-SSE07 span: those two batteries take the energy (thesis Fig 4.38: about 7 %)
    assert bats.loc["B_SSE06", "soc_gain_pct"] > 4.5 and bats.loc["B_SSE07", "soc_gain_pct"] > 4.5
    assert bats.loc["B_Forli_Villanova", "soc_gain_pct"] < 1.0 and bats.loc["B_SSE08", "soc_gain_pct"] < 1.0
    row = table.iloc[0]
    assert row["rheostat_kwh"] < 0.01  # the voltage limiter is not reached (thesis)
    # the SOC rises and the energy into the batteries agree (what the thesis's 4.4 sim 1 figures do not:
    # docs/validation.md): the rises of the 784.4 kWh packs are 0.9-1.0 of the charge (converter, cell losses)
    assert 0.9 < bats["soc_gain_pct"].sum() / 100 * 784.4 / row["storage_charge_kwh"] < 1.0
    assert row["storage_charge_kwh"] <= row["recovered_kwh"] + row["substations_in_window_kwh"]
    for f in ("traffic_energy.png", "soc_e464_twoway_sim3.png"):
        assert (tmp_path / "out" / f).stat().st_size > 10_000


def test_soc_rise_is_read_over_the_braking_window():
    """A battery that discharges before the braking window and charges inside it: the rise is what the braking put
    back (from the lowest SOC before it charges), not the highest SOC minus the initial one; the range is the
    run's."""
    from railnet.studies.traffic import battery_row

    t = np.arange(10.0)
    soc = np.array([0.50, 0.47, 0.44, 0.43, 0.42, 0.44, 0.46, 0.45, 0.455, 0.45])
    g = pd.DataFrame({"t_s": t, "soc": soc, "line_power_w": np.r_[np.zeros(5), np.full(5, 1e5)]})
    row = battery_row("s", "b", g, 2.0, 8.0, 1.0)
    assert row["soc_window_open"] == 0.44 and row["soc_max"] == 0.50
    assert row["soc_gain_pct"] == pytest.approx(4.0)  # 0.42 -> 0.46 inside the window
    assert row["soc_range_pct"] == pytest.approx(8.0)
    assert row["charged_in_window_kwh"] == pytest.approx(4 * 1e5 / 3.6e6)  # t = 5..8
    assert battery_row("s", "b", g, 5.0, 6.0, 1.0)["soc_gain_pct"] == pytest.approx(2.0)


def test_missing_scenario_exit_2(tmp_path):
    res = CliRunner().invoke(app, ["study", "traffic", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "no such scenario file" in res.output
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_all_ten_scenarios_thesis_directions():
    res = {r.row["scenario"]: r for r in traffic_study(bundled_scenarios(), Runner(workers=2))}
    assert len(res) == 10
    gain = {k: {b["battery"]: b["soc_gain_pct"] for b in r.batteries} for k, r in res.items()}
    # ETR 1000 one way sim 1: the central battery gains most (thesis: about 5 %, the span ends 2-3 %); SSE05
    # discharged to 42.7 % feeding the departures, then rose 2.7 % while the trains braked (7.3 % range)
    g = gain["etr1000_oneway_sim1"]
    assert g["B_SSE06"] == max(g.values()) and 4.0 < g["B_SSE06"] < 6.5
    assert all(2.0 < g[b] < 3.5 for b in ("B_SSE05", "B_SSE07"))
    # ETR 1000 two way sim 3: the two span batteries 4-5 % in the thesis, 3.7 % here (docs/validation.md)
    g = gain["etr1000_twoway_sim3"]
    assert all(3.2 < g[b] < 5.0 for b in ("B_SSE06", "B_SSE07"))
    # E464 two way sim 3: each span battery about 7 % (5.4-5.7 % at the line's 140 km/h)
    g = gain["e464_twoway_sim3"]
    assert all(5.0 < g[b] < 7.5 for b in ("B_SSE06", "B_SSE07"))
    # ETR 1000 two way sim 1: about 2 % at each of the four batteries
    assert all(1.5 < v < 3.5 for v in gain["etr1000_twoway_sim1"].values())
    # every scenario's SOC rises account for what its batteries took in the window (0.9-1.0: conversion losses);
    # ETR 1000 two way sim 1: 87 kWh into four batteries, 2.1-3.0 % each (the thesis's 222 kWh is a slip)
    for name, r in res.items():
        if r.row["storage_charge_kwh"] > 10.0:
            rise_kwh = sum(b["soc_gain_pct"] for b in r.batteries) / 100 * 784.4
            assert 0.85 < rise_kwh / r.row["storage_charge_kwh"] < 1.0, name
    assert 80.0 < res["etr1000_twoway_sim1"].row["recovered_kwh"] < 100.0
    # E464 one way sim 1: the end battery gains least
    g = gain["e464_oneway_sim1"]
    assert g["B_SSE08"] == min(g.values())
    # the second simulations: the running train takes part of the energy, so less reaches the batteries
    for v in ("etr1000", "e464"):
        one, two = res[f"{v}_oneway_sim1"].row, res[f"{v}_oneway_sim2"].row
        assert two["storage_charge_kwh"] < one["storage_charge_kwh"]
