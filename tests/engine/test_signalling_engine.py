"""ETCS in the co-simulation: separation, supervision and interventions of simulated trains."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from conftest import LEVEL_LINE, SIMPLE_VEHICLE, timetable_run

import railnet


def signalled_line(system: str = "etcs_l2", **track_extra) -> dict:
    line = copy.deepcopy(LEVEL_LINE)
    line["speed_limits"] = [[0.0, 160.0]]
    line["signalling"] = {"tracks": [{
        "track": "1", "direction": "increasing", "sections": [{"from_km": 0.0, "to_km": 60.0, "system": system}],
        "block_spacing": {"from_km": 0.5, "to_km": 59.5, "length_m": 1500.0}, **track_extra}]}
    return line


def _overlaps(res, length_m: float = 200.0) -> bool:
    tr = res.trains
    piv = tr.pivot_table(index="t_s", columns="train_id", values="position_m")
    a, b = piv.columns[:2]
    both = piv[[a, b]].dropna()
    return bool((np.abs(both[a] - both[b]) < length_m).any())


def test_follower_is_held_behind_a_dwelling_leader(files):
    runs = [timetable_run("lead", stops=[{"station": "B", "dwell_s": 240.0}], depart_s=0.0),
            timetable_run("follow", depart_s=60.0)]
    path = files.scenario(runs, line=signalled_line(), signalling={"enabled": True})
    res = railnet.simulate(railnet.load_scenario(path))
    assert not _overlaps(res)
    free = railnet.simulate(railnet.load_scenario(path), signalling=False)
    assert _overlaps(free)  # without signalling the follower runs into the dwelling leader
    t_sig = res.summary["trains"]["follow"]["running_time_s"]
    t_free = free.summary["trains"]["follow"]["running_time_s"]
    assert t_sig > t_free + 30.0
    ev = res.events
    assert (ev["event"] == "status").any()
    e = res.summary["energy_kwh"]
    assert abs(e["residual"]) <= 1e-6 * e["substations"]


def test_signalling_off_follows_the_mission_exactly(files):
    path = files.scenario([timetable_run()], line=signalled_line(), signalling={"enabled": False})
    a = railnet.simulate(railnet.load_scenario(path))
    b = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run()], line=signalled_line())))
    np.testing.assert_array_equal(a.trains["speed_mps"].to_numpy(), b.trains["speed_mps"].to_numpy())


def test_late_driver_at_a_red_signal_gets_one_emergency_brake_without_regeneration(files):
    sig = {"enabled": True, "driver": {"late": True, "reaction_s": 6.0}, "service_brake_command": False,
           "constraints": [{"kind": "red_signal", "signal": "1/+/B008", "from_s": 0.0, "until_s": 900.0}]}
    veh = {**SIMPLE_VEHICLE, "max_speed_kmh": 160.0}
    path = files.scenario([timetable_run()], line=signalled_line(), vehicle=veh, signalling=sig)
    res = railnet.simulate(railnet.load_scenario(path))
    ev = res.events
    eb = ev[ev["event"] == "emergency_brake"]
    assert len(eb) == 1
    t_eb = eb["t_s"].iloc[0]
    stop = ev[(ev["t_s"] > t_eb) & (ev["event"].isin(["standstill", "release"]))]["t_s"].min()
    tr = res.trains
    during = tr[(tr["t_s"] > t_eb + 0.5) & (tr["t_s"] <= stop)]
    assert len(during) > 5
    assert (during["brake_electric_n"] == 0).all() and (during["brake_pneumatic_n"] > 0).all()
    signal_m = 500.0 + 8 * 1500.0
    assert tr["position_m"].max() > signal_m  # the run completes once the signal clears
    assert (tr[tr["t_s"] < 900.0]["position_m"] < signal_m).all()  # never passes it while red


def test_service_intervention_recovers_less_than_the_drivers_own_braking(files):
    veh = {**SIMPLE_VEHICLE, "max_speed_kmh": 160.0}
    red = [{"kind": "red_signal", "signal": "1/+/B008", "from_s": 0.0, "until_s": 5000.0}]
    runs = [{**timetable_run(), "profile": {"kind": "timetable", "from": "A", "to": "C", "stops": []}}]
    normal = railnet.simulate(railnet.load_scenario(files.scenario(
        runs, line=signalled_line(), vehicle=veh, signalling={"enabled": True, "constraints": red})), until_s=900.0)
    late = railnet.simulate(railnet.load_scenario(files.scenario(
        runs, line=signalled_line(), vehicle=veh,
        signalling={"enabled": True, "driver": {"late": True, "reaction_s": 6.0}, "constraints": red})), until_s=900.0)
    ev = late.events
    assert (ev["event"].isin(["service_brake", "emergency_brake"])).any()
    assert late.summary["energy_kwh"]["regen_to_line"] < normal.summary["energy_kwh"]["regen_to_line"]
    assert normal.summary["trains"]["T1"]["brake_pneumatic_mj"] < late.summary["trains"]["T1"]["brake_pneumatic_mj"]


def restriction_ahead(files, late: bool, dt_s: float = 1.0):
    """A 100 km/h restriction over km 30-32 appearing 4 km ahead of a 160 km/h train (ETCS L2); ``late``: a driver
    who reacts 30 s after the Warning, so that the on-board intervenes with its service brake."""
    veh = {**SIMPLE_VEHICLE, "max_speed_kmh": 160.0}
    runs = [timetable_run()]
    free = railnet.simulate(railnet.load_scenario(files.scenario(runs, line=signalled_line(), vehicle=veh,
                                                                 signalling={"enabled": True}, dt_s=dt_s)))
    tr = free.trains
    t_see = float(tr[tr["position_m"] >= 26000.0]["t_s"].min())
    sig = {"enabled": True, "constraints": [{"kind": "speed_restriction", "track": "1", "from_km": 30.0,
                                             "to_km": 32.0, "speed_kmh": 100.0, "from_s": t_see}]}
    if late:
        sig["driver"] = {"late": True, "reaction_s": 30.0}
    return files.scenario(runs, line=signalled_line(), vehicle=veh, signalling=sig, dt_s=dt_s)


def test_a_service_intervention_is_followed_by_the_drivers_own_driving_not_by_another(files):
    """Once the service brake is released the driver (late or not: he felt it) re-applies traction only below the
    permitted speed less his release margin, ramping it up; one intervention, no emergency brake, and the train
    runs through the restriction below 100 - 5 km/h."""
    from railnet.signalling.driver_model import DriverSpec

    res = railnet.simulate(railnet.load_scenario(restriction_ahead(files, late=True)))
    ev = res.events
    kinds = ev["event"].value_counts()
    assert kinds.get("service_brake", 0) == 1 and kinds.get("release", 0) == 1
    assert kinds.get("emergency_brake", 0) == 0 and kinds.get("trip", 0) == 0
    t_rel = float(ev[ev["event"] == "release"]["t_s"].iloc[0])
    tr = res.trains
    inside = tr[(tr["position_m"] >= 30000.0) & (tr["position_m"] <= 32000.0 - 200.0)]
    assert len(inside) > 30 and inside["speed_mps"].max() * 3.6 <= 95.0 + 1e-6
    ramp = DriverSpec().traction_ramp_mps3
    after = tr[(tr["t_s"] > t_rel) & (tr["t_s"] < t_rel + 30.0)]
    assert (after["accel_mps2"] <= ramp * (after["t_s"] - t_rel + 1.0) + 1e-9).all()


def test_bad_signalling_data_is_an_input_error(files, tmp_path):
    line = signalled_line()
    line["signalling"]["tracks"][0]["sections"] = [{"from_km": 10.0, "to_km": 5.0, "system": "etcs_l2"}]
    files.scenario([timetable_run()], line=line)
    from typer.testing import CliRunner

    from cli import app

    res = CliRunner().invoke(app, ["validate", str(tmp_path / "line.yaml")])
    assert res.exit_code == 2 and "signalling.tracks[0].sections[0].to_km" in res.output


@pytest.mark.parametrize("system", ["etcs_l3", "conventional"])
def test_other_systems_keep_trains_apart(files, system):
    runs = [timetable_run("lead", stops=[{"station": "B", "dwell_s": 240.0}]), timetable_run("follow", depart_s=60.0)]
    res = railnet.simulate(railnet.load_scenario(files.scenario(runs, line=signalled_line(system),
                                                                signalling={"enabled": True})))
    assert not _overlaps(res)


def test_bundled_direttissima_signalling_sections():
    from railnet.signalling.inputs import build_layouts

    topo = railnet.load_topology(railnet.paths.topologies_dir() / "direttissima.yaml")
    lays = build_layouts(topo.line.signalling, topo.line.length_km)
    assert {(lay.track, lay.direction) for lay in lays} == {("1", 1), ("2", -1)}
    for lay in lays:
        systems = [(s.from_m, s.to_m, s.system) for s in lay.sections]
        assert (6950.0, 156610.0, "etcs_l2") in systems
    scn = railnet.load_scenario(railnet.paths.timetables_dir() / "signalling" / "direttissima_headway.yaml")
    assert scn.spec.signalling.enabled and len(scn.spec.runs) == 2


@pytest.mark.slow
def test_bundled_headway_scenario_keeps_trains_apart():
    scn = railnet.load_scenario(railnet.paths.timetables_dir() / "signalling" / "direttissima_headway.yaml")
    res = railnet.simulate(scn)
    assert not _overlaps(res)


@pytest.mark.parametrize("model", ["rfi_a1", "rfi_a2"])
def test_rfi_national_models_supervise_a_braked_mass_train(files, model):
    veh = {**SIMPLE_VEHICLE, "max_speed_kmh": 160.0, "braked_mass_percent": 125.0}
    red = [{"kind": "red_signal", "signal": "1/+/B008", "from_s": 0.0, "until_s": 5000.0}]
    res = railnet.simulate(railnet.load_scenario(files.scenario(
        [timetable_run()], line=signalled_line(), vehicle=veh,
        signalling={"enabled": True, "national_model": model, "constraints": red})), until_s=800.0)
    tr = res.trains
    assert tr["position_m"].max() < 500.0 + 8 * 1500.0  # stops before the red signal
    assert tr["speed_mps"].iloc[-1] == 0.0


def test_rfi_model_without_braked_mass_is_an_input_error(files):
    with pytest.raises(railnet.InputError, match="braked_mass_percent"):
        railnet.simulate(railnet.load_scenario(files.scenario(
            [timetable_run()], line=signalled_line(), signalling={"enabled": True, "national_model": "rfi_a1"})))


from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                 HealthCheck.too_slow])
@given(system=st.sampled_from(["etcs_l2", "etcs_l3", "conventional"]),
       headway_s=st.floats(20.0, 150.0), dwell_s=st.floats(30.0, 300.0), vmax_kmh=st.floats(100.0, 160.0),
       late=st.booleans())
def test_property_simulated_trains_never_overlap(files, system, headway_s, dwell_s, vmax_kmh, late):
    veh = {**SIMPLE_VEHICLE, "max_speed_kmh": vmax_kmh}
    runs = [timetable_run("a", stops=[{"station": "B", "dwell_s": dwell_s}]),
            timetable_run("b", depart_s=headway_s, stops=[{"station": "B", "dwell_s": 30.0}])]
    sig = {"enabled": True, "driver": {"late": late, "late_trains": [], "reaction_s": 2.0}}
    res = railnet.simulate(railnet.load_scenario(files.scenario(runs, line=signalled_line(system), vehicle=veh,
                                                                signalling=sig)), until_s=4000.0)
    tr = res.trains
    piv = tr.pivot_table(index="t_s", columns="train_id", values="position_m").dropna()
    assert (piv["a"] - piv["b"] > 200.0 - 1e-6).all()  # the follower's head stays behind the leader's tail
    for _, g in tr.groupby("train_id"):
        assert (np.diff(g["position_m"].to_numpy()) >= -1e-9).all()
    assert all(t["arrival_s"] is not None for t in res.summary["trains"].values())


def test_bad_signalling_constraints_name_the_field(files, tmp_path):
    from typer.testing import CliRunner

    from cli import app

    sig = {"enabled": True, "constraints": [
        {"kind": "red_signal", "signal": "nope", "from_s": 0.0},
        {"kind": "speed_restriction", "track": "9", "from_km": 2.0, "to_km": 3.0, "speed_kmh": 60, "from_s": 0.0},
        {"kind": "emergency_stop", "track": "1", "km": 0.5, "trains": ["T1"], "from_s": 10.0}]}
    files.scenario([timetable_run()], line=signalled_line(), signalling=sig)
    res = CliRunner().invoke(app, ["run", str(tmp_path / "scenario.yaml"), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    assert "signalling.constraints[0].signal: unknown signal 'nope'" in res.output
    assert "signalling.constraints[1].track: unknown track '9'" in res.output
    assert "signalling.constraints[2].km" in res.output and "behind" in res.output
    assert not (tmp_path / "o").exists()


def _direttissima(tmp_path, origin: str, signalling: dict | None, dt_s: float = 1.0):
    """The bundled single ETR 1000 run, from ``origin`` to Roma Termini, with the given signalling options."""
    import yaml

    src = railnet.paths.timetables_dir() / "single" / "etr1000_direttissima.yaml"
    data = yaml.safe_load(src.read_text())
    data["dt_s"] = dt_s
    data["runs"][0]["profile"]["from"] = origin
    if signalling is not None:
        data["signalling"] = signalling
    path = tmp_path / f"dd_{len(list(tmp_path.iterdir()))}.yaml"
    path.write_text(yaml.safe_dump(data))
    return railnet.simulate(railnet.load_scenario(path))


def brake_applications(res) -> int:
    """Brake applications of a run: transitions of the total brake force from zero to positive."""
    tr = res.trains
    b = (tr["brake_electric_n"] + tr["brake_pneumatic_n"]).to_numpy() > 0.0
    return int(b[0]) + int(np.sum(b[1:] & ~b[:-1]))


def _check_clear_line(tmp_path, origin: str) -> None:
    off = _direttissima(tmp_path, origin, None)
    on = _direttissima(tmp_path, origin, {"enabled": True})
    e_off, e_on = off.summary["energy_kwh"]["traction"], on.summary["energy_kwh"]["traction"]
    assert abs(e_on - e_off) <= 0.01 * e_off, (e_on, e_off)
    # the speed limits ahead require one braking each (and the stop): signalling adds none
    assert brake_applications(on) <= brake_applications(off), (brake_applications(on), brake_applications(off))
    assert not on.events["event"].isin(["service_brake", "emergency_brake", "trip"]).any()
    t_on = on.summary["trains"]["FR_firenze_roma"]["running_time_s"]
    t_off = off.summary["trains"]["FR_firenze_roma"]["running_time_s"]
    assert abs(t_on - t_off) <= 0.005 * t_off


def test_clear_line_under_etcs_drives_as_without_signalling(tmp_path):
    """Orvieto -> Roma: the end of the ETCS L2 section and the 3-aspect blocks of km 156.6-261, a clear line."""
    _check_clear_line(tmp_path, "Orvieto Nord")


@pytest.mark.slow
def test_clear_line_firenze_roma_under_etcs_drives_as_without_signalling(tmp_path):
    _check_clear_line(tmp_path, "Firenze SMN")


def test_soft_braking_driver_holds_a_steady_speed_in_short_blocks(tmp_path):
    """A driver braking at 0.5 m/s2 cannot stop within a 2700 m block plus sighting from 250 km/h: he holds the
    speed from which he can (about 197 km/h) instead of accelerating and braking in every block."""
    off = _direttissima(tmp_path, "Orvieto Nord", None)
    on = _direttissima(tmp_path, "Orvieto Nord", {"enabled": True, "driver": {"stop_deceleration_mps2": 0.5}})
    tr = on.trains
    conv = tr[(tr["position_m"] > 160000.0) & (tr["position_m"] < 240000.0)]
    v_kmh = conv["speed_mps"].to_numpy() * 3.6
    v_hold = np.sqrt(2 * 0.5 * (2700.0 + 300.0 - 2.0)) * 3.6
    assert v_kmh.max() <= v_hold + 1.0 and v_kmh.min() >= v_hold - 3.0
    # one braking from 250 km/h to that speed where the conventional blocks start, none in cruise
    assert brake_applications(on) <= brake_applications(off) + 1
    assert (conv["brake_pneumatic_n"] == 0).all()
