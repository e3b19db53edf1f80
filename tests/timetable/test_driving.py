"""Driving to the timetable: holding for the scheduled departure, supplements spent by coasting, delays
reported (not errors), driving styles; the stops table and punctuality agree with the events."""

from __future__ import annotations

import numpy as np
import pytest
from tt_helpers import service, tt  # noqa: F401

from railnet import load_scenario, simulate
from railnet.engine.stops import STOP_COLUMNS, punctuality
from railnet.model.timetable import parse_clock

T7 = parse_clock("07:00")


def _run(tt, services, **extra):  # noqa: F811
    return simulate(load_scenario(tt.scenario({"services": services}, **extra)))


def _ev(res, sid, name):
    e = res.events
    return e[(e.train_id == sid) & (e.event == name)]


def test_minimum_running_times(tt):  # noqa: F811
    """A service scheduled faster than possible runs at minimum time and reports its delay."""
    res = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "B", "arrival": "07:02"},
                                   {"stop": "C", "arrival": "07:04"}])])
    st = res.stops.set_index("stop")
    assert st.loc["B", "delay_s"] > 120 and st.loc["C", "delay_s"] > st.loc["B", "delay_s"]
    assert res.summary["punctuality"]["within_5_min"] < 1.0
    # at B it arrives late: it leaves after the minimum dwell (30 s), not at the (passed) scheduled departure
    dep_b = st.loc["B", "actual_departure_s"]
    assert dep_b == pytest.approx(st.loc["B", "actual_arrival_s"] + 30.0, abs=1e-9)
    assert np.isfinite(st.loc["B", "scheduled_departure_s"]) and dep_b > st.loc["B", "scheduled_departure_s"]


def test_holding_for_the_scheduled_departure(tt):  # noqa: F811
    """Arriving at B on time, the train departs exactly at the scheduled 07:08, not after its minimum dwell."""
    res = _run(tt, [service()])
    st = res.stops.set_index("stop")
    arr_b = st.loc["B", "actual_arrival_s"]
    assert arr_b < parse_clock("07:07:30") - 1.0  # early enough that the minimum dwell ends before 07:08
    assert st.loc["B", "actual_departure_s"] == parse_clock("07:08")
    departs = _ev(res, "S1", "depart")["t_s"].tolist()
    assert departs == [T7, parse_clock("07:08")]
    assert abs(st.loc["C", "delay_s"]) < 2.5
    assert st.loc["A", "actual_departure_s"] == T7 and st.loc["A", "delay_s"] == 0.0


def test_supplement_spent_by_coasting(tt):  # noqa: F811
    """A section given 5 % over its minimum time arrives on time (within the dt grid) by coasting."""
    fast = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "C", "arrival": "07:01"}])])
    t_min = fast.stops.set_index("stop").loc["C", "actual_arrival_s"] - T7
    target = float(T7 + np.ceil(1.05 * t_min))
    res = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "C", "arrival": target}])])
    st = res.stops.set_index("stop")
    assert st.loc["C", "actual_arrival_s"] == pytest.approx(target, abs=2.5)
    e_fast = fast.energy["traction_kwh"].sum()
    e_coast = res.energy["traction_kwh"].sum()
    assert e_coast < 0.97 * e_fast  # the supplement saves traction energy


def test_late_departure_drops_coasting(tt):  # noqa: F811
    """A train held late at B (minimum dwell far beyond the schedule) runs B -> C at minimum time."""
    stops = [{"stop": "A", "departure": "07:00"}, {"stop": "B", "arrival": "07:08", "departure": "07:09"},
             {"stop": "C", "arrival": "07:10"}]
    tight = _run(tt, [service(stops=stops)]).stops.set_index("stop")
    t_min = tight.loc["C", "actual_arrival_s"] - tight.loc["B", "actual_departure_s"]  # B -> C at minimum time
    stops[2]["arrival"] = float(parse_clock("07:09") + np.ceil(1.06 * t_min))
    stops[1]["min_dwell_s"] = 600
    late = _run(tt, [service(stops=stops)]).stops.set_index("stop")
    stops[1]["min_dwell_s"] = 30
    ontime = _run(tt, [service(stops=stops)]).stops.set_index("stop")
    run_late = late.loc["C", "actual_arrival_s"] - late.loc["B", "actual_departure_s"]
    run_ontime = ontime.loc["C", "actual_arrival_s"] - ontime.loc["B", "actual_departure_s"]
    assert ontime.loc["C", "delay_s"] == pytest.approx(0.0, abs=2.5)  # on time: the supplement is spent
    assert run_ontime > 1.05 * t_min
    assert run_late == pytest.approx(t_min, abs=1.0)  # late: at minimum running time
    assert late.loc["C", "delay_s"] > 0


def test_stops_table_matches_events_and_punctuality(tt):  # noqa: F811
    pat = {"id": "P", "vehicle": "v", "route": "1", "every": "10 min", "from": "07:00", "until": "07:30",
           "stops": [{"stop": "A", "departure": 0}, {"stop": "B", "arrival": "0:07", "departure": "0:08"},
                     {"stop": "C", "arrival": "0:18"}], "return": {"route": "2", "offset": "3 min"}}
    res = simulate(load_scenario(tt.scenario({"patterns": [pat], "services": [service("LATE", stops=[
        {"stop": "A", "departure": "07:40"}, {"stop": "C", "arrival": "07:45"}])]})))
    st = res.stops
    assert list(st.columns) == STOP_COLUMNS
    assert len(st) == 6 * 3 + 2
    ev = res.events
    for row in st.itertuples():
        if np.isfinite(row.actual_arrival_s):
            hit = ev[(ev.train_id == row.service_id) & (ev.event == "arrive") & (ev.detail == row.stop)]
            assert hit["t_s"].tolist() == [row.actual_arrival_s]
            assert row.delay_s == row.actual_arrival_s - row.scheduled_arrival_s
    p = res.summary["punctuality"]
    arr = st[st.scheduled_arrival_s.notna()]
    d = (arr.actual_arrival_s - arr.scheduled_arrival_s).to_numpy()
    assert p["arrivals"] == p["scheduled_arrivals"] == 3 * 2 * 2 + 1  # 07:00, 07:10, 07:20 each way, + LATE
    for m in (1, 3, 5):
        assert p[f"within_{m}_min"] == pytest.approx(np.mean(d <= 60 * m))
    assert p["max_delay_s"] == pytest.approx(d.max()) and p["mean_delay_s"] == pytest.approx(d.mean())
    late = st[(st.service_id == "LATE") & (st.stop == "C")]
    assert p["terminus_delay_s"]["LATE"] == pytest.approx(float(late.delay_s.iloc[0]))
    assert p["terminus_delay_s"]["LATE"] > 60
    assert p["terminus"]["services"] == 7 and p["terminus"]["reached"] == 7
    assert punctuality(st) == p
    # every pattern service reaches its terminus within a minute of its schedule
    assert all(abs(v) < 60 for k, v in p["terminus_delay_s"].items() if k != "LATE")


def test_cut_short_run_reports_unreached_stops(tt):  # noqa: F811
    res = simulate(load_scenario(tt.scenario({"services": [service()]})), until_s=parse_clock("07:07:45"))
    st = res.stops.set_index("stop")
    assert np.isfinite(st.loc["B", "actual_arrival_s"]) and np.isnan(st.loc["B", "actual_departure_s"])
    assert np.isnan(st.loc["C", "actual_arrival_s"])
    p = res.summary["punctuality"]
    assert p["not_reached"] == 1 and p["terminus_delay_s"] == {"S1": None}


def test_stops_written_beside_the_other_tables(tt, tmp_path):  # noqa: F811
    res = _run(tt, [service()])
    files = {p.name for p in res.write(tmp_path / "out", "csv", plot=False)}
    assert "stops.csv" in files
    import pandas as pd

    back = pd.read_csv(tmp_path / "out" / "stops.csv")
    assert back["actual_departure_s"].tolist()[:2] == res.stops["actual_departure_s"].tolist()[:2]


def test_runs_without_schedule_write_no_stops(tt, tmp_path):  # noqa: F811
    run = {"id": "old", "vehicle": "v", "track": "1", "profile": {"kind": "timetable", "from": "A", "to": "C"}}
    p = tt.scenario({"services": [service()]})
    p.write_text(p.read_text().split("timetable:")[0] + "runs:\n" + "\n".join(
        "  " + line for line in __import__("yaml").safe_dump([run]).splitlines()) + "\n")
    res = simulate(load_scenario(p))
    assert len(res.stops) == 0 and "punctuality" not in res.summary


@pytest.mark.parametrize(("style", "check"), [
    ({"max_cruise_kmh": 120}, lambda r: r.summary["trains"]["S1"]["max_speed_kmh"] <= 120 + 1e-6),
    ({"cruise_fraction": 0.6}, lambda r: r.summary["trains"]["S1"]["max_speed_kmh"] <= 0.6 * 250 + 1e-6),
])
def test_eco_cruise_style(tt, style, check):  # noqa: F811
    res = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "C", "arrival": "07:01"}],
                            style=style)])
    assert check(res)


def test_braking_style_sets_the_service_deceleration(tt):  # noqa: F811
    """Braking into C at 0.4 instead of the vehicle's 0.8 m/s2: the last braking phase lasts twice as long."""
    def braking_time(style):
        res = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "C", "arrival": "07:01"}],
                                style=style)])
        bp = _ev(res, "S1", "braking_point")["t_s"].max()
        return _ev(res, "S1", "arrive")["t_s"].max() - bp, res

    t_veh, _ = braking_time(None)
    t_soft, _ = braking_time({"braking_deceleration_mps2": 0.4})
    assert t_soft == pytest.approx(2.0 * t_veh, rel=0.02)
    # a request of 1/3 of the pneumatic brake (1.2 m/s2 over the rotating-mass factor 1.05) asks for 0.381 m/s2
    t_req, _ = braking_time({"braking_request": 1 / 3})
    assert t_req == pytest.approx(t_veh * 0.8 / (0.4 / 1.05), rel=0.02)


def test_large_supplement_spent_cruising_lower(tt):  # noqa: F811
    """40 % over the minimum time is more than coasting absorbs: the train cruises lower and is on time."""
    res = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "B", "arrival": "07:09:15"}])])
    st = res.stops.set_index("stop")
    assert st.loc["B", "delay_s"] == pytest.approx(0.0, abs=2.5)
    assert res.summary["trains"]["S1"]["max_speed_kmh"] < 200


def test_eco_deceleration_is_the_electric_brake_alone(tt):  # noqa: F811
    """Eco braking: the lowest (electric brake + resistance) / inertial mass between 30 km/h and top speed, closed
    form for the simple vehicle (200 kN, 5 MW, no adhesion limit at these forces)."""
    from railnet.physics.braking import eco_deceleration_mps2

    veh = load_scenario(tt.scenario({"services": [service()]})).vehicles["v"]
    v = np.linspace(30 / 3.6, 250 / 3.6, 200_001)
    closed = (np.minimum(200e3, 5e6 / v) + 4000.0 + 100.0 * v + 7.0 * v**2) / (400e3 * 1.05)
    assert eco_deceleration_mps2(veh) == pytest.approx(closed.min(), rel=1e-4)
    assert 0.27 < closed.min() < 0.28  # at 242 km/h, below the 0.8 m/s2 service deceleration


def _brake_share_and_time(res, sid):
    e = res.energy.set_index("train_id").loc[sid]
    share = e["mech_brake_electric_kwh"] / (e["mech_brake_electric_kwh"] + e["mech_brake_pneumatic_kwh"])
    return share, _ev(res, sid, "arrive")["t_s"].max() - _ev(res, sid, "braking_point")["t_s"].max()


def test_eco_braking_style_brakes_electrically(files):
    """A run A -> C without scheduled times: with ``braking: eco`` the electric brake does nearly all the braking
    work, against under half at the 0.8 m/s2 service deceleration; the braking into C takes 0.8 / 0.278 as long
    and the ledger closes."""
    from conftest import timetable_run

    share, brake_s = {}, {}
    for name, style in (("service", None), ("eco", {"braking": "eco"})):
        run = timetable_run("S1") | ({"style": style} if style else {})
        res = simulate(load_scenario(files.scenario([run], power={"supply": "ideal"})))
        share[name], brake_s[name] = _brake_share_and_time(res, "S1")
        assert abs(res.summary["energy_kwh"]["residual"]) < 1e-6 * res.summary["energy_kwh"]["substations"] + 1e-9
    assert share["eco"] > 0.98 and share["service"] < 0.5
    assert brake_s["eco"] / brake_s["service"] == pytest.approx(0.8 / 0.2776, rel=0.03)


def test_eco_braking_only_where_the_timetable_leaves_time(tt):  # noqa: F811
    """Scheduled A -> C: with time to spare the train brakes on its electric brake and arrives on time; scheduled
    faster than eco braking can run, it brakes at the service deceleration (as without the style)."""
    out = {}
    for name, arrival, style in (("eco_spare", "07:17", {"braking": "eco"}), ("service_spare", "07:17", None),
                                 ("eco_tight", "07:01", {"braking": "eco"}), ("service_tight", "07:01", None)):
        res = _run(tt, [service(stops=[{"stop": "A", "departure": "07:00"}, {"stop": "C", "arrival": arrival}],
                                style=style)])
        out[name] = (*_brake_share_and_time(res, "S1"), res.stops.set_index("stop").loc["C", "delay_s"])
    # the service-braking train spends its spare time coasting (down to 30 km/h at most), so it brakes from a lower
    # speed than at minimum time, where the electric brake covers more: still well short of eco braking
    assert out["eco_spare"][0] > 0.98 and out["service_spare"][0] < 0.7
    assert abs(out["eco_spare"][2]) < 2.5 and abs(out["service_spare"][2]) < 2.5
    assert out["eco_tight"] == pytest.approx(out["service_tight"], rel=1e-9)


def test_eco_braking_excludes_a_deceleration(tt):  # noqa: F811
    from railnet.errors import InputError

    with pytest.raises(InputError, match="braking"):
        load_scenario(tt.scenario({"services": [service(style={"braking": "eco", "braking_request": 0.5})]}))


def test_eco_braking_without_an_electric_brake_is_service_braking():
    """A vehicle whose blending is pneumatic only has no electric capability to use: eco braking is its service
    deceleration."""
    from dataclasses import replace

    from conftest import SIMPLE_VEHICLE

    from railnet.model.rollingstock import Vehicle
    from railnet.physics.braking import eco_deceleration_mps2
    from railnet.physics.vehicle import VehicleParams

    veh = VehicleParams.from_model(Vehicle.model_validate(SIMPLE_VEHICLE))
    assert eco_deceleration_mps2(replace(veh, blending="pneumatic_only")) == 0.8
    assert eco_deceleration_mps2(replace(veh, electric_brake=None)) == 0.8
    assert eco_deceleration_mps2(veh) < 0.8


def test_short_sections_given_generous_times_keep_their_schedule(tmp_path):
    """Firenze SMN - Campo di Marte (3.7 km, 189 s at minimum time) given 5 min, Roma Tiburtina - Termini (4.3 km,
    215 s) given 7 min: each arrives within a few seconds of its schedule (they used to run at minimum time: the
    cruise caps were fractions of the line's 250 km/h, not of the section's own limits). Given 8 min, Campo di
    Marte is reached at the slowest cruise (30 km/h) a little early, and the train waits there."""
    import yaml

    from railnet.model.timetable import format_clock

    def svc(sid, a, b, minutes):
        return {"id": sid, "vehicle": "etr1000", "route": "1",
                "stops": [{"stop": a, "departure": "07:00:00"},
                          {"stop": b, "arrival": format_clock(T7 + 60.0 * minutes)}]}

    doc = {"name": "short_sections", "topology": "direttissima", "dt_s": 1.0, "power": {"supply": "ideal"},
           "vehicles": {"etr1000": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800}},
           "timetable": {"services": [svc("SMN5", "Firenze SMN", "Firenze Campo di Marte", 5),
                                      svc("TIB7", "Roma Tiburtina", "Roma Termini", 7),
                                      svc("SMN8", "Firenze SMN", "Firenze Campo di Marte", 8)]}}
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    res = simulate(load_scenario(path))
    d = res.stops.dropna(subset=["scheduled_arrival_s"]).set_index("service_id")["delay_s"]
    assert abs(d["SMN5"]) <= 3.0 and abs(d["TIB7"]) <= 3.0
    assert -60.0 < d["SMN8"] < -5.0
    p = res.summary["punctuality"]
    assert p["early_arrivals"] == 0
    assert p["mean_earliness_s"] == pytest.approx(np.maximum(-d.to_numpy(), 0.0).mean())


def test_punctuality_reports_early_arrivals_apart():
    import pandas as pd

    st = pd.DataFrame({"service_id": ["a", "b", "c", "d"], "scheduled_arrival_s": [100.0, 100.0, 100.0, 100.0],
                       "actual_arrival_s": [30.0, 70.0, 130.0, np.nan]})
    st["delay_s"] = st["actual_arrival_s"] - st["scheduled_arrival_s"]
    p = punctuality(st)
    assert p["early_arrivals"] == 1  # 70 s early; 30 s early is not
    assert p["mean_earliness_s"] == pytest.approx((70.0 + 30.0 + 0.0) / 3)
    assert p["mean_lateness_s"] == pytest.approx(30.0 / 3)
    assert p["within_1_min"] == 1.0  # early still counts as on time in the shares
