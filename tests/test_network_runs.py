"""Single-train runs on the DC network: coupling, ledger, pantograph figures (issue 3, item 5 and validation)."""

from __future__ import annotations

import numpy as np
import pytest
from rail_line import RAIL_LINE

import railnet
from railnet import paths

KMH = 1 / 3.6


@pytest.fixture(scope="module")
def validation():
    scn = railnet.load_scenario(paths.timetables_dir() / "single" / "etr1000_validation.yaml")
    return scn, railnet.simulate(scn)


def test_validation_manoeuvre_on_the_network(validation):
    scn, res = validation
    s = res.summary
    assert s["supply"] == "dc network"
    e = s["energy_kwh"]
    assert abs(e["residual"]) <= 1e-6 * e["substations"]
    assert e["line_losses"] > 0 and e["substation_losses"] > 0
    assert s["solver"]["snapshots"] == s["steps"] and s["solver"]["non_converged_steps"] == 0
    tr = res.trains
    assert tr["pantograph_voltage_v"].between(2000.0, 3900.0 + 1e-3).all()
    assert s["trains"]["etr1000_validation"]["max_speed_kmh"] == pytest.approx(216.0, abs=1e-6)
    assert tr["speed_mps"].max() == pytest.approx(60.0, abs=0.5 * 1.2)  # recorded at step ends
    assert "supply_quality" in s and s["supply_quality"]["trains"]


def test_pantograph_current_is_power_over_eta_v_at_constant_power(validation):
    scn, res = validation
    tr = res.trains
    veh = scn.vehicles["etr1000"]
    # isopower region: tractive force below its isotorque value, traction only
    iso = (tr["tractive_force_n"] > 0) & (tr["tractive_force_n"] < 0.9 * veh.traction.max_force_n) & (
        tr["brake_electric_n"] == 0) & (tr["speed_mps"] > 20)
    sel = tr[iso]
    assert len(sel) > 50
    p_el = sel["power_wheel_w"] / veh.eta_const + veh.aux_power_w
    np.testing.assert_allclose(sel["pantograph_current_a"], p_el / sel["pantograph_voltage_v"], rtol=1e-2)
    assert sel["power_wheel_w"].max() == pytest.approx(9.8e6, rel=1e-3)


def test_regeneration_on_a_non_receptive_line_goes_to_the_rheostat(validation):
    _, res = validation
    e = res.summary["energy_kwh"]
    braking = res.trains[res.trains["brake_electric_n"] > 0]
    assert braking["pantograph_voltage_v"].max() == pytest.approx(3900.0, abs=0.01)  # limiter clamps
    assert e["rheostat"] > 0
    assert e["grid_return"] == 0.0


def test_ideal_and_network_agree_on_dynamics_when_nothing_is_curtailed(validation):
    scn, res = validation
    ideal = railnet.simulate(scn, supply="ideal")
    assert res.summary["energy_kwh"]["curtailed"] < 1e-6
    np.testing.assert_allclose(res.trains["speed_mps"], ideal.trains["speed_mps"], atol=1e-9)
    # a step with a mode change inside it is solved again with each train's mean power over the step, so the
    # energy drawn at the pantograph matches the ideal-supply integral whatever the step
    gap = abs(res.summary["energy_kwh"]["traction"] / ideal.summary["energy_kwh"]["traction"] - 1.0)
    assert gap < 1e-3
    fine = railnet.simulate(scn, dt_s=0.25)
    fine_ideal = railnet.simulate(scn, dt_s=0.25, supply="ideal")
    gap_fine = abs(fine.summary["energy_kwh"]["traction"] / fine_ideal.summary["energy_kwh"]["traction"] - 1.0)
    assert gap_fine < 1e-3


def test_rail_potential_reported_when_a_rail_resistance_is_given(tmp_path):
    import yaml

    (tmp_path / "line.yaml").write_text(yaml.safe_dump(RAIL_LINE))
    scn = {"name": "r", "topology": "line.yaml", "vehicles": {"e": "e464_5vivalto"},
           "runs": [{"id": "T", "vehicle": "e", "track": "1",
                     "profile": {"kind": "timetable", "from": "A", "to": "B"}}]}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(scn))
    res = railnet.simulate(railnet.load_scenario(tmp_path / "s.yaml"))
    assert res.summary["max_rail_potential_v"] is not None and 1.0 < res.summary["max_rail_potential_v"] < 200.0
    plain = railnet.simulate(railnet.load_scenario(paths.timetables_dir() / "single" / "etr1000_validation.yaml"))
    assert plain.summary["max_rail_potential_v"] is None
