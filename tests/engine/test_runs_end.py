"""Runs that end (issue 12): stalled and never-departing trains, the time and step budget, and the horizon.

Each case is a regression of a run that used to go on silently to the 7-day cap (or allocate without bound).
The stall rule: a RUNNING train that advances less than 1 m in STALL_TIME_S (600 s) is stalled; it stays where
it is, is named in summary.json ``stalled_trains`` with an event, and the run ends once nothing else can happen.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
from conftest import LEVEL_LINE, SIMPLE_VEHICLE, mission_run, timetable_run

import railnet
from railnet.engine.clock import MAX_SIMULATED_S, MAX_STEPS, STALL_TIME_S
from railnet.engine.core import Engine, EngineConfig
from railnet.engine.planning import plan_routes
from railnet.errors import InputError


def _engine(scn, vehicles=None, depart=None, **cfg) -> Engine:
    routes = plan_routes(scn, scn.spec.dt_s)
    veh = vehicles or [scn.vehicles[r.vehicle] for r in scn.spec.runs]
    dep = depart if depart is not None else [r.depart_s for r in scn.spec.runs]
    return Engine(scn.topology, veh, routes, dep, [r.id for r in scn.spec.runs],
                  EngineConfig(dt_s=scn.spec.dt_s, source=scn.source, **cfg))


def _fed_line(length_km: float = 60.0, substations_km: tuple[float, ...] = (1.0, 30.0, 59.0),
              gradients: list | None = None) -> dict:
    line = copy.deepcopy(LEVEL_LINE)
    line["length_km"] = length_km
    line["stations"] = [{"name": "A", "km": 1.0}, {"name": "B", "km": length_km / 2},
                        {"name": "C", "km": length_km - 1.0}]
    if gradients is not None:
        line["gradients"] = gradients
    line["electrical"] = {"contact_line_ohm_per_km": 0.05, "substations": [
        {"id": f"SS{k}", "km": km, "voltage_v": 3700.0, "resistance_ohm": 0.09, "tracks": ["1", "2"]}
        for k, km in enumerate(substations_km)]}
    return line


def test_mission_braking_from_t0_ends_at_once(files):
    scn = railnet.load_scenario(files.scenario([mission_run(brake_at_s=0.0)], dt_s=0.5))
    res = railnet.simulate(scn)
    s = res.summary
    assert s["trains"]["M1"]["arrival_s"] == 0.0
    assert s["steps"] == 1 and s["simulated_s"] == 0.5
    assert s["end_reason"] == "all trains arrived" and s["stalled_trains"] == []


def test_a_train_too_heavy_to_move_is_stalled_and_the_run_ends(files):
    scn = railnet.load_scenario(files.scenario([timetable_run(), timetable_run("T2", depart_s=30.0)], dt_s=1.0))
    q = scn.vehicles["v"]
    heavy = dataclasses.replace(q, mass_kg=1e30, inertial_mass_kg=1.05e30)
    eng = _engine(scn, vehicles=[heavy, q])
    out = eng.run()
    assert [st.train_id for st in out.stalled] == ["T1"]
    st = out.stalled[0]
    assert st.t_s == pytest.approx(STALL_TIME_S, abs=1.0)
    assert st.position_m == pytest.approx(1000.0, abs=1.0)  # still at its origin, km 1
    assert "standstill" in st.reason or "less than 1 m" in st.reason
    assert np.isfinite(out.arrival_s[1])  # the other train is unaffected and arrives
    assert out.end_reason.startswith("every train arrived or stalled")
    assert out.simulated_s == pytest.approx(max(STALL_TIME_S, out.arrival_s[1]), abs=1.0)
    assert any(e.event == "stalled" and e.train_id == "T1" for e in out.events)


def test_one_gigawatt_of_auxiliaries_stalls_the_train_with_curtailment_reported(files):
    veh = dict(SIMPLE_VEHICLE, auxiliary_power_kw=1e6)
    scn = railnet.load_scenario(files.scenario([timetable_run()], line=_fed_line(), vehicle=veh, dt_s=1.0))
    res = railnet.simulate(scn, record=False)
    s = res.summary
    assert [t["id"] for t in s["stalled_trains"]] == ["T1"]
    assert "curtailed" in s["stalled_trains"][0]["reason"]
    assert s["solver"]["curtailed_steps"] > 0 and s["energy_kwh"]["curtailed"] > 0
    assert s["simulated_s"] <= STALL_TIME_S + 2.0
    assert all(np.isfinite(v) for v in s["energy_kwh"].values())


def test_a_train_far_from_the_only_substation_stalls_and_is_named(files):
    # 1.5 MW of auxiliaries alone pull the pantograph to 2000 V (no traction current below it) once the loop
    # resistance exceeds 2000 V x 1700 V / 1.5 MW = 2.3 ohm, some 44 km from the substation; the train coasts on
    # from there and comes to a standstill short of C
    line = _fed_line(length_km=100.0, substations_km=(1.0,))
    veh = dict(SIMPLE_VEHICLE, auxiliary_power_kw=1500.0)
    scn = railnet.load_scenario(files.scenario([timetable_run()], line=line, vehicle=veh, dt_s=1.0))
    res = railnet.simulate(scn, record=False)
    s = res.summary
    assert s["trains"]["T1"]["arrival_s"] is None
    stalled = s["stalled_trains"]
    assert [t["id"] for t in stalled] == ["T1"] and "curtailed" in stalled[0]["reason"]
    assert 44_000.0 < stalled[0]["position_m"] < 99_000.0
    assert s["solver"]["curtailed_steps"] > 0
    assert s["simulated_s"] == pytest.approx(stalled[0]["t_s"], abs=1.0)  # ends as soon as nothing can happen
    assert s["end_reason"].startswith("every train arrived or stalled")


def test_departure_beyond_the_time_bound_is_an_input_error_stating_it(files):
    scn = railnet.load_scenario(files.scenario([timetable_run(depart_s=1e12)]))
    with pytest.raises(InputError) as exc:
        railnet.simulate(scn)
    msg = str(exc.value)
    assert "runs[0]" in msg and f"{MAX_SIMULATED_S:.0f} s" in msg and "until_s" in msg


def test_every_departure_beyond_until_is_reported_and_steps_agree(files):
    scn = railnet.load_scenario(files.scenario([timetable_run(depart_s=1e12)], dt_s=0.5))
    res = railnet.simulate(scn, until_s=100.0)
    s = res.summary
    assert s["steps"] == 200 and s["simulated_s"] == 100.0
    assert s["not_departed"] == ["T1"] and s["end_reason"] == "until_s reached"
    assert s["trains"]["T1"]["arrival_s"] is None and len(res.trains) == 0


def test_dwell_of_a_billion_seconds_breaks_the_time_bound(files):
    run = timetable_run(stops=[{"station": "B", "dwell_s": 1e9}])
    scn = railnet.load_scenario(files.scenario([run]))
    with pytest.raises(InputError) as exc:
        railnet.simulate(scn)
    assert "time bound" in str(exc.value) or "dwell" in str(exc.value)


def test_a_tiny_step_is_rejected_by_the_step_bound_before_any_work(files):
    scn = railnet.load_scenario(files.scenario([timetable_run()]))
    routes = plan_routes(scn, 0.5)  # routes only; the engine must refuse before it allocates anything
    with pytest.raises(InputError) as exc:
        Engine(scn.topology, [scn.vehicles["v"]], routes, [0.0], ["T1"], EngineConfig(dt_s=1e-9, source="s.yaml"))
    msg = str(exc.value)
    assert msg.startswith("s.yaml: dt_s: ") and f"{MAX_STEPS:,}" in msg


def test_until_beyond_the_time_bound_is_rejected(files):
    scn = railnet.load_scenario(files.scenario([timetable_run()]))
    with pytest.raises(InputError, match="until_s"):
        railnet.simulate(scn, until_s=30 * 86400.0)


def test_a_departure_held_behind_a_stalled_train_is_given_up_and_named(files):
    from test_signalling_engine import signalled_line

    path = files.scenario([timetable_run(), timetable_run("T2", depart_s=60.0)], line=signalled_line(),
                          signalling={"enabled": True}, dt_s=1.0)
    scn = railnet.load_scenario(path)
    q = scn.vehicles["v"]
    routes = plan_routes(scn, 1.0)
    heavy = dataclasses.replace(q, mass_kg=1e30, inertial_mass_kg=1.05e30)  # cannot leave its start
    eng = Engine(scn.topology, [heavy, q], routes, [0.0, 60.0], ["T1", "T2"],
                 EngineConfig(dt_s=1.0, signalling=scn.spec.signalling, source=scn.source))
    out = eng.run()
    named = {s.train_id: s for s in out.stalled}
    assert set(named) == {"T1", "T2"}
    # T2 waits (a queue at a start is a delay) until the train holding it is declared stalled, then is given up
    assert named["T2"].reason.startswith("never departed") and "stalled train T1" in named["T2"].reason
    assert named["T2"].cause == "never_departed" and named["T2"].t_s == pytest.approx(named["T1"].t_s + 1.0, abs=1.0)
    assert out.simulated_s <= 60.0 + STALL_TIME_S + 1.0 and not np.isfinite(out.arrival_s).any()
