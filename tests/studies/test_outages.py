"""Scheduled substation outages (scenario ``outages:``): validated against the line, a substation out supplies
nothing inside its window and is back after it, and the network ledger still closes."""

from __future__ import annotations

import numpy as np
import pytest
from tiny_line import scenario

import railnet
from railnet.errors import InputError
from railnet.power import PowerNetwork


def test_outage_window(tmp_path):
    res = railnet.simulate(railnet.load_scenario(scenario(tmp_path, [{"substation": "SB", "from_s": 60,
                                                                      "to_s": "00:03:00"}])))
    sub = res.table("substations")
    sb = sub[sub["id"] == "SB"]
    inside = sb[(sb["t_s"] >= 61) & (sb["t_s"] < 179)]
    after = sb[(sb["t_s"] >= 181) & (sb["t_s"] < 300)]
    assert len(inside) and (inside["power_w"] == 0).all() and not inside["conducting"].any()
    assert after["power_w"].max() > 1e5 and sb[sb["t_s"] < 59]["power_w"].max() > 1e5
    assert res.summary["outages"] == [{"substation": "SB", "from_s": 60.0, "to_s": 180.0}]
    assert abs(res.summary["energy_kwh"]["residual"]) < 1e-6


def test_outage_all_run_lowers_voltage_and_loads_neighbours(tmp_path):
    base = railnet.simulate(railnet.load_scenario(scenario(tmp_path)))
    out = railnet.simulate(railnet.load_scenario(scenario(tmp_path, [{"substation": "SB"}], "out.yaml")))
    sub = out.table("substations")
    assert (sub[sub["id"] == "SB"]["power_w"] == 0).all()
    assert out.summary["min_pantograph_voltage_v"] < base.summary["min_pantograph_voltage_v"]
    assert out.summary["energy_kwh"]["line_losses"] > base.summary["energy_kwh"]["line_losses"]


def test_set_available_is_a_closed_form_for_one_substation_out():
    """Two substations 12 km apart feeding one 4 MW train at km 3: with A out the train is fed by B alone over
    9 km of 0.05 ohm/km, so I solves (E - (R + r) I) I = P (the closed form of a source behind a resistance)."""
    from railnet.model.line import Line, Topology

    el = {"contact_line_ohm_per_km": 0.05, "substations": [
        {"id": "A", "km": 0.0, "voltage_v": 3700, "resistance_ohm": 0.09},
        {"id": "B", "km": 12.0, "voltage_v": 3700, "resistance_ohm": 0.09}]}
    topo = Topology(Line.model_validate({"name": "t", "length_km": 12.0, "tracks": [{"id": "1"}],
                                         "electrical": el}), "test")
    net = PowerNetwork(topo)
    net.set_available(np.array([False, True]))
    p, rr = 4e6, 0.09 + 9 * 0.05
    st = net.solve(np.array([0]), np.array([3000.0]), np.array([p]))
    i = (3700 - np.sqrt(3700**2 - 4 * rr * p)) / (2 * rr)
    assert st.current_a[0] == pytest.approx(i, rel=1e-7)
    assert st.sub_current_a[0] == 0.0 and not st.sub_conducting[0] and st.sub_power_w[0] == 0.0
    net.set_available(np.array([True, True]))
    both = net.solve(np.array([0]), np.array([3000.0]), np.array([p]))
    assert both.sub_current_a[0] > 0 and both.voltage_v[0] > st.voltage_v[0]


@pytest.mark.parametrize(("outage", "field", "text"), [
    ({"substation": "SX"}, "outages[0].substation", "unknown substation 'SX'"),
    ({"substation": "SA", "from_s": 100, "to_s": 50}, "outages[0].to_s", "must be after from_s (100 s)"),
    ({"substation": "SA", "from_s": "xx"}, "outages[0].from_s", ""),
    ({"substation": "SA", "from_s": float("nan")}, "outages[0].from_s", ""),
    ({"substation": "SA", "until": 5}, "outages[0].until", "unknown field"),
])
def test_bad_outages(tmp_path, outage, field, text):
    with pytest.raises(InputError) as e:
        railnet.load_scenario(scenario(tmp_path, [outage]))
    assert any(p.path.startswith(field) and text in p.message for p in e.value.problems), e.value
