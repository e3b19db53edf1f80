"""Closed forms of the supply-adequacy checks (issue 23): peaks and overload time of one substation at constant
power against the duty class, grid energy = busbar energy + the stated losses, the metering table, conductor RMS
over a window, the fault current along a section against the hand formula, EN 50163 durations."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from railnet.model.line import Line, Topology
from railnet.model.supply_ratings import SubstationRating
from railnet.supply.conductors import allowed_rms_a, conductor_loading, segment_currents
from railnet.supply.nodal import build_net
from railnet.supply.protection import discrimination
from railnet.supply.substations import metering_rows, substation_figures
from railnet.supply.voltage import voltage_durations

DT = 1.0
RATED_W = 4.0e6


def rating(duty: str, **losses: float) -> SubstationRating:
    return SubstationRating.model_validate({"groups": [{"count": 2, "rated_power_kw": RATED_W / 2e3,
                                                        "duty_class": duty, **losses}]})


def pulse(p_w: float, start_s: int, length_s: int, total_s: int) -> tuple[np.ndarray, np.ndarray]:
    """Times (ends of 1 s steps) and a busbar power of ``p_w`` from ``start_s`` for ``length_s``, else 0."""
    t = DT * np.arange(1, total_s + 1)
    p = np.zeros(total_s)
    p[start_s:start_s + length_s] = p_w
    return t, p


def test_peaks_of_a_constant_power_pulse():
    """One train at constant power P for T = 600 s: 1-min peak P, 15-min peak P T/900, 60-min peak P T/3600."""
    P, T = 3.0e6, 600
    t, p = pulse(P, 1000, T, 7200)
    f = substation_figures(t, p, np.ones(len(t), bool), DT, rating("VI"))
    assert f["peak_power_w_1min"] == pytest.approx(P)
    assert f["peak_power_w_15min"] == pytest.approx(P * T / 900)
    assert f["peak_power_w_60min"] == pytest.approx(P * T / 3600)
    assert f["rated_power_w"] == RATED_W and f["overload_s"] == 0.0 and f["tripped"] is False


def test_overload_time_against_the_duty_class():
    """2 x rated for 90 s: 90 s above the rating in every class; class VI (300 % for 1 min) allows it, class II
    (150 % for 1 min) does not: its trailing 1-min RMS 2 sqrt(k/60) passes 1.5 after k > 60 (0.75)^2 = 33.75 s."""
    t, p = pulse(2 * RATED_W, 1000, 90, 7200)
    on = np.ones(len(t), bool)
    vi = substation_figures(t, p, on, DT, rating("VI"))
    ii = substation_figures(t, p, on, DT, rating("II"))
    assert vi["overload_s"] == ii["overload_s"] == 90.0
    assert vi["adequate"] and vi["thermal_limit_s"] == 0.0
    assert not ii["adequate"]
    assert ii["thermal_limit_first_t_s"] == t[1000 + 33]  # the 34th second of the overload
    point = next(x for x in ii["duty_points"] if x["overload_pu"] == 1.5)
    assert point["max_rms_pu"] == pytest.approx(2.0) and not point["ok"]
    # 1.2 pu for 30 s in class I (no overload): RMS over 1 min 1.2 sqrt(1/2) < 1: within the class, 30 s above
    t, p = pulse(1.2 * RATED_W, 1000, 30, 7200)
    one = substation_figures(t, p, on, DT, rating("I"))
    assert one["overload_s"] == 30.0 and one["adequate"]
    assert one["thermal_utilisation_max"] == pytest.approx(1.2 * math.sqrt(0.5))


def test_continuous_rating_over_the_run():
    """1.1 pu all the time: within every overload point of class VI, but above the continuous rating."""
    t = DT * np.arange(1, 3601)
    f = substation_figures(t, np.full(3600, 1.1 * RATED_W), np.ones(3600, bool), DT, rating("VI"))
    cont = next(x for x in f["duty_points"] if x["overload_pu"] == 1.0)
    assert cont["used_s"] == 3600.0 and cont["max_rms_pu"] == pytest.approx(1.1)
    assert not f["adequate"] and f["overload_s"] == 3600.0


def test_grid_energy_is_busbar_energy_plus_the_stated_losses():
    """Half load (x = 0.5) for T = 1800 s of a 3600 s run: grid = busbar + (P0 + Pk x^2 + Pr x) T + P0 (3600 - T)
    with P0, Pk, Pr the losses of both groups; a substation out has none."""
    P0, Pk, Pr = 10.0, 40.0, 8.0  # kW per group
    t, p = pulse(0.5 * RATED_W, 900, 1800, 3600)
    on = np.ones(len(t), bool)
    f = substation_figures(t, p, on, DT, rating("VI", no_load_loss_kw=P0, load_loss_kw=Pk, rectifier_loss_kw=Pr))
    busbar_kwh = 0.5 * RATED_W * 1800 / 3.6e6
    losses_kwh = (2 * P0 * 3600 + 2 * Pk * 0.25 * 1800 + 2 * Pr * 0.5 * 1800) / 3600.0
    assert f["dc_energy_kwh"] == pytest.approx(busbar_kwh)
    assert f["grid_energy_kwh"] == pytest.approx(busbar_kwh + losses_kwh)
    assert sum(f["grid_losses_kwh"].values()) == pytest.approx(losses_kwh)
    on[:] = False
    out = substation_figures(t, p * 0, on, DT, rating("VI", no_load_loss_kw=P0))
    assert out["grid_energy_kwh"] == 0.0


def test_metering_intervals():
    """A step ending at t belongs to the 15-min interval holding t - dt/2: 1 MW from 25200 s for 1200 s gives
    250 kWh in [25200, 26100) and 83.3 kWh in [26100, 27000)."""
    t = 25200.0 + DT * np.arange(1, 1801)
    p = np.where(t <= 26400.0, 1.0e6, 0.0)
    rows = metering_rows("S", t, p, p * 1.01, DT)
    assert [r["interval_start_s"] for r in rows] == [25200.0, 26100.0]
    assert rows[0]["dc_energy_kwh"] == pytest.approx(250.0)
    assert rows[1]["dc_energy_kwh"] == pytest.approx(1e6 * 300 / 3.6e6)
    assert rows[0]["ac_mean_power_kw"] == pytest.approx(1010.0)


def _line(subs: list[tuple[str, float]], length_km: float = 10.0, ratings: dict | None = None) -> Topology:
    el = {"contact_line_ohm_per_km": 0.05,
          "substations": [{"id": s, "km": km, "voltage_v": 3600, "resistance_ohm": 0.1} for s, km in subs]}
    if ratings is not None:
        el["ratings"] = ratings
    return Topology(Line.model_validate({"name": "one", "length_km": length_km, "tracks": [{"id": "1"}],
                                         "electrical": el}))


RATINGS = {"substations": {"default": {"groups": [{"rated_power_kw": 5000, "duty_class": "VI"}]}},
           "breakers": [{"setting_a": 3000}], "conductor_types": {"C": {"continuous_a": 1000, "short_time_a": 2000}},
           "conductors": [{"type": "C"}]}


@pytest.mark.parametrize("block", [4096, 333])  # one block, and blocks splitting the pulse
def test_conductor_rms_over_a_window(monkeypatch, block):
    """One substation at km 0 feeding a 10 km track, one train at km 5 drawing i_a = 1500 A for d = 120 s: the
    segment carries i_a at its substation end; its 5-min RMS is i_a sqrt(d / 300), its 60-min RMS
    i_a sqrt(d / 3600), against the short-time and continuous ratings."""
    import railnet.supply.conductors as conductors

    monkeypatch.setattr(conductors, "BLOCK_STEPS", block)
    topo = _line([("S", 0.0)], ratings=RATINGS)
    net = build_net(topo)
    i_a, d, n = 1500.0, 120, 4000
    t = DT * np.arange(1, n + 1)
    on = (t > 1000) & (t <= 1000 + d)
    subs = pd.DataFrame({"t_s": t, "id": "S", "current_a": np.where(on, i_a, 0.0), "voltage_v": 3500.0,
                         "power_w": 0.0})
    trains = pd.DataFrame({"t_s": t[on], "train_id": "A", "track": "1", "position_m": 5000.0,
                           "pantograph_current_a": i_a})
    seg_i, imbalance = segment_currents(net, float(t[0]), n, DT, subs, trains)
    assert imbalance == pytest.approx(0.0, abs=1e-6)
    load = conductor_loading(net, seg_i, DT, topo.line.electrical.ratings)
    near = next(s for s in load["segments"] if s["from_km"] == 0.0)
    assert near["rms_a"]["5min"] == pytest.approx(i_a * math.sqrt(d / 300))
    assert near["rms_a"]["60min"] == pytest.approx(i_a * math.sqrt(d / 3600))
    assert near["loading"]["5min"] == pytest.approx(i_a * math.sqrt(d / 300) / 2000.0)
    assert near["loading"]["60min"] == pytest.approx(i_a * math.sqrt(d / 3600) / 1000.0)
    assert near["peak_a"] == pytest.approx(i_a)
    assert allowed_rms_a(900.0, 1000.0, 2000.0, 300.0) == pytest.approx(math.sqrt(1000**2 + (2000**2 - 1000**2) / 3))


def test_fault_current_along_a_section_against_the_hand_formula():
    """Single track, substations A at km 0 and B at km 10, bolted fault at x: each end feeds V0 / (R + r d)
    over its own distance d (the fault holds the point at 0 V, so the ends do not interact), and with B out A
    feeds the whole section alone: the smallest current A's breaker sees is V0 / (R + r L) at B's end."""
    topo = _line([("A", 0.0), ("B", 10.0)], ratings=RATINGS)
    net = build_net(topo)
    V0, R, r = 3600.0, 0.1, 0.05e-3
    out = discrimination(net, topo.line.electrical.ratings, {}, {"1": 2500.0}, n_pts=10)
    sec = next(s for s in out["sections"] if s["from_km"] == 0.0 and s["to_km"] == 10.0)
    a = next(b for b in sec["breakers"] if b["substation"] == "A")
    assert a["min_fault_a_both_ends"] == pytest.approx(V0 / (R + r * 10_000.0), rel=1e-6)
    assert a["at_km_both_ends"] == pytest.approx(10.0)
    assert a["min_fault_a_neighbour_out"] == pytest.approx(V0 / (R + r * 10_000.0), rel=1e-6)
    assert sec["min_fault_a"] == pytest.approx(2 * V0 / (R + r * 5_000.0), rel=1e-6)  # the middle
    assert sec["ok"]  # 6000 A > 3000 A setting > 2500 A train
    # a fault resistance in series: one-sided, I = V0 / (R + r x + Rf)
    topo = _line([("A", 0.0)], ratings={**RATINGS, "fault_resistance_ohm": 0.8})
    out = discrimination(build_net(topo), topo.line.electrical.ratings, {}, {"1": 2500.0}, n_pts=10)
    a = out["sections"][0]["breakers"][0]
    assert a["min_fault_a_both_ends"] == pytest.approx(V0 / (R + r * 10_000.0 + 0.8), rel=1e-6)
    assert out["failing"] == [out["sections"][0]["section"]]  # 2571 A < 3000 A: does not trip
    assert "does not trip" in out["sections"][0]["reasons"][0]


def test_en50163_durations():
    """3650 V (above Umax1 3600 V) for 400 s: 100 s beyond the 5 min allowed; 1900 V for 150 s: 150 s below
    Umin1 and Umin2 (both 2000 V on 3 kV), 30 s beyond the 2 min; the zone of km 0-5 holds all of it."""
    t = DT * np.arange(1, 1001)
    v = np.full(1000, 3000.0)
    v[100:500] = 3650.0
    v[600:750] = 1900.0
    trains = pd.DataFrame({"train_id": "A", "t_s": t, "position_m": 2000.0, "pantograph_voltage_v": v,
                           "power_pantograph_w": 1e6})
    out = voltage_durations(trains, DT, "3kV_DC", [0.0, 5000.0, 10000.0], ["z1", "z2"])
    f = out["trains"]["A"]
    assert f["above_umax1_s"] == 400 and f["above_umax1_beyond_5min_s"] == 100
    assert f["below_umin1_s"] == 150 and f["below_umin1_beyond_2min_s"] == 30 and f["below_umin2_s"] == 150
    assert out["zones"]["z1"]["above_umax1_beyond_5min_s"] == 100 and out["zones"]["z2"]["above_umax1_s"] == 0
    assert out["trains_outside_limits"] == ["A"]
