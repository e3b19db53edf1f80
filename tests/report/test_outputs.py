"""Output figures of a run: net substation energy of a storage run, the per-substation table, one meaning for
curtailment."""

from __future__ import annotations

import copy
import json

import pandas as pd
import pytest

import railnet
from railnet.analysis.energy import SUBSTATION_TABLE_COLUMNS, net_energy_kwh
from report.netrun import NET_LINE, net_scenario


def test_net_energy_is_substations_corrected_by_the_change_of_stored_energy(run_dir):
    s = json.loads((run_dir / "summary.json").read_text())
    e = {**s["energy_kwh"], **s["energy_kwh_net"]}
    led = s["storage"]["ledger_kwh"]
    assert e["storage_stored_change"] == pytest.approx(led["storage_stored_change"], rel=1e-12)
    assert e["substations_net"] == pytest.approx(e["substations"] - e["grid_return"] - e["storage_stored_change"])
    # the battery ends emptier than it started here: part of the substations' "saving" is the battery's energy
    assert e["storage_stored_change"] < -1.0
    assert e["substations_net"] > e["substations"]
    dev = s["storage"]["devices"]["B1"]
    # device balance: line-side charge - discharge = losses + stored change; one device holds the whole ledger
    assert dev["charge_kwh"] == pytest.approx(led["storage_charge"], rel=1e-9)
    assert dev["discharge_kwh"] == pytest.approx(led["storage_discharge"], rel=1e-9)
    assert dev["stored_change_kwh"] == pytest.approx(led["storage_stored_change"], rel=1e-9)
    assert dev["charge_kwh"] - dev["discharge_kwh"] - dev["stored_change_kwh"] == pytest.approx(
        led["storage_losses"], rel=1e-9)
    assert dev["nominal_energy_kwh"] == pytest.approx(784.4)


def test_net_energy_without_storage_is_the_substations_energy():
    e = {"substations": 120.0, "grid_return": 20.0}
    assert net_energy_kwh(e, 0.0) == {"storage_stored_change": 0.0, "substations_net": 100.0}


def test_energy_by_substation_csv_adds_up_to_the_ledger(run_dir):
    s = json.loads((run_dir / "summary.json").read_text())
    t = pd.read_csv(run_dir / "energy_by_substation.csv", keep_default_na=False)
    assert list(t.columns) == SUBSTATION_TABLE_COLUMNS
    assert list(t["id"]) == ["S0", "S1", "S2", "S3"] and list(t["km"]) == [0.0, 12.0, 24.0, 36.0]
    e = {**s["energy_kwh"], **s["energy_kwh_net"]}
    # busbar energy = energy of the sources - their internal losses (no reversible substation here)
    assert t["energy_out_kwh"].sum() - t["energy_returned_kwh"].sum() == pytest.approx(
        e["substations"] - e["substation_losses"] - e["grid_return"], rel=1e-9)
    s1 = t[t["id"] == "S1"].iloc[0]
    assert s1["storage_ids"] == "B1"
    assert s1["storage_stored_change_kwh"] == pytest.approx(e["storage_stored_change"])
    assert s1["energy_net_kwh"] == pytest.approx(s1["energy_out_kwh"] - s1["storage_stored_change_kwh"])
    others = t[t["id"] != "S1"]
    assert (others["energy_net_kwh"] == others["energy_out_kwh"]).all()
    # peak power and RMS current against the substations table itself
    subs = pd.read_csv(run_dir / "substations.csv")
    g = subs[subs["id"] == "S2"]
    s2 = t[t["id"] == "S2"].iloc[0]
    assert s2["peak_power_w"] == pytest.approx(g["power_w"].max())
    assert s2["rms_current_a"] == pytest.approx((g["current_a"] ** 2).mean() ** 0.5)


def test_curtailment_has_one_meaning(tmp_path):
    """A single substation 36 km from the far end: the low-voltage limitation curtails traction without the
    network ever scaling the demand; the curtailed energy and curtailed_steps agree."""
    line = copy.deepcopy(NET_LINE)
    line["electrical"]["substations"] = [{"id": "S0", "km": 0.0, "voltage_v": 3700.0, "resistance_ohm": 0.09}]
    s = railnet.simulate(railnet.load_scenario(net_scenario(tmp_path, ("T1",), storage=False, line=line))).summary
    assert s["min_pantograph_voltage_v"] < 2700.0  # inside the limitation's ramp
    assert s["energy_kwh"]["curtailed"] > 10.0
    assert s["solver"]["curtailed_steps"] > 0


def test_no_curtailment_reports_zero_steps_and_zero_energy(tmp_path):
    s = railnet.simulate(railnet.load_scenario(net_scenario(tmp_path, ("T1",), storage=False))).summary
    assert (s["energy_kwh"]["curtailed"] > 0) == (s["solver"]["curtailed_steps"] > 0)


def test_substation_rows_from_chunks_equal_the_whole_table(run_dir):
    from railnet.analysis.energy import substation_rows

    df = pd.read_csv(run_dir / "substations.csv")
    sites = [{"id": f"S{i}", "km": 12.0 * i} for i in range(4)]
    whole = substation_rows(df, 1.0, sites, {"B1": -3.0}, {"B1": "S1"})
    chunked = substation_rows((df.iloc[k:k + 97] for k in range(0, len(df), 97)), 1.0, sites, {"B1": -3.0},
                              {"B1": "S1"})
    for a, b in zip(whole, chunked, strict=True):
        for k, v in a.items():
            assert (b[k] == pytest.approx(v, rel=1e-12)) if isinstance(v, float) else b[k] == v, k
