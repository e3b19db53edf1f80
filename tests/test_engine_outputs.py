"""Engine core, ledgers, driving rules and the output contract."""

from __future__ import annotations

import copy
import json

import numpy as np
import pandas as pd
import pytest
from conftest import SIMPLE_VEHICLE, mission_run, timetable_run
from typer.testing import CliRunner

import railnet
from cli import app

KMH = 1 / 3.6


def test_n_trains_together_equal_each_alone(files):
    runs = [timetable_run("A1", stops=[{"station": "B", "dwell_s": 40}], depart_s=0.0),
            timetable_run("A2", depart_s=95.3),
            timetable_run("R1", track="2", origin="C", destination="A", depart_s=17.0),
            mission_run("M1", start_km=2.0, target_kmh=180.0, brake_at_km=30.0, request=0.6)]
    res_all = railnet.simulate(railnet.load_scenario(files.scenario(runs)))
    for run in runs:
        alone = railnet.simulate(railnet.load_scenario(files.scenario([run])))
        a = res_all.trains[res_all.trains["train_id"] == run["id"]].reset_index(drop=True)
        b = alone.trains.reset_index(drop=True)
        pd.testing.assert_frame_equal(a, b, check_exact=False, rtol=1e-12, atol=1e-9)
        sa, sb = res_all.summary["trains"][run["id"]], alone.summary["trains"][run["id"]]
        assert sa["running_time_s"] == pytest.approx(sb["running_time_s"], rel=1e-12)
        assert sa["energy_drawn_kwh"] == pytest.approx(sb["energy_drawn_kwh"], rel=1e-12)


@pytest.mark.parametrize("supplement", [0.0, 6.0])
def test_ledgers_close(files, supplement):
    line = {"name": "hilly", "length_km": 60.0, "tracks": [{"id": "1"}, {"id": "2"}],
            "gradients": [[0, 4.0], [10, -6.0], [25, 2.0], [40, -3.0]],
            "curves": [{"from_km": 5, "to_km": 7, "radius_m": 600}, {"from_km": 30, "to_km": 31, "radius_m": 250}],
            "speed_limits": [[0, 160], [12, 220], [33, 100], [36, 200]],
            "stations": [{"name": "A", "km": 1.0}, {"name": "B", "km": 20.0}, {"name": "C", "km": 45.0}]}
    res = railnet.simulate(railnet.load_scenario(files.scenario(
        [timetable_run(stops=[{"station": "B", "dwell_s": 30}], supplement_percent=supplement)], line=line)))
    m = res.summary["mechanical_energy_kwh"]
    through = m["traction_work"] + m["brake_electric"] + m["brake_pneumatic"] + m["resistance"] + abs(
        m["potential_change"])
    assert abs(m["residual"]) <= 1e-6 * through
    e = res.summary["energy_kwh"]
    assert abs(e["residual"]) <= 1e-6 * (e["substations"] + e["regen_to_line"])
    # on board: what the pantograph drew and returned equals chain input + auxiliaries - regenerated
    j = res.energy.iloc[0]
    assert j["traction_kwh"] - j["regen_to_line_kwh"] == pytest.approx(
        m["traction_work"] / 0.98 / 0.95 / 0.97 + j["aux_kwh"] - m["brake_electric"] * 0.98 * 0.95 * 0.97, rel=1e-9)


def test_supplement_by_coasting_meets_the_running_time_and_saves_energy(files):
    base = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run()])))
    eco = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run(supplement_percent=7.0)])))
    t0 = base.summary["trains"]["T1"]["running_time_s"]
    t1 = eco.summary["trains"]["T1"]["running_time_s"]
    assert t1 == pytest.approx(1.07 * t0, abs=0.5)
    assert eco.summary["energy_kwh"]["traction"] < 0.97 * base.summary["energy_kwh"]["traction"]


def test_train_length_rule_accelerates_only_after_the_tail_clears(files):
    line = {"name": "restricted", "length_km": 30.0, "tracks": [{"id": "1"}],
            "speed_limits": [[0, 200], [10, 80], [11, 200]],
            "stations": [{"name": "A", "km": 0.5}, {"name": "C", "km": 29.0}]}
    res = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run(origin="A", destination="C")],
                                                                line=line)))
    tr = res.trains
    inside = tr[(tr["position_m"] >= 10_000.0) & (tr["position_m"] <= 11_000.0 + 200.0)]
    assert inside["speed_mps"].max() <= 80 * KMH + 1e-9
    after = tr[tr["position_m"] > 11_200.0 + 50.0]
    assert after["speed_mps"].iloc[0] > 80 * KMH  # accelerating again once the 200 m train has left the limit
    first_accel = tr[(tr["position_m"] > 10_000.0) & (tr["tractive_force_n"] > 31_000)]
    assert first_accel["position_m"].min() >= 11_200.0 - 80 * KMH * 0.5 - 1e-6


def test_brake_pad_wear_from_pneumatic_energy(files):
    veh = copy.deepcopy(SIMPLE_VEHICLE)
    veh["pneumatic_brake"]["pad_wear_cm3_per_mj"] = 0.2
    res = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run()], vehicle=veh)))
    t = res.summary["trains"]["T1"]
    assert t["brake_pneumatic_mj"] > 0
    assert t["brake_pad_wear_cm3"] == pytest.approx(0.2 * t["brake_pneumatic_mj"])
    assert t["brake_pneumatic_mj"] == pytest.approx(res.summary["mechanical_energy_kwh"]["brake_pneumatic"] * 3.6)


def test_output_contract_and_atomic_directory(files, tmp_path):
    scn = files.scenario([timetable_run(stops=[{"station": "B", "dwell_s": 20}])])
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "trains.csv.bak").write_text("mine too")

    def run(fmt):
        res = CliRunner().invoke(app, ["run", str(scn), "--out", str(out), "--format", fmt])
        assert res.exit_code == 0, res.output
        return {p.name for p in out.iterdir()}

    names = run("parquet")
    for stem in ("trains", "substations", "storage", "events"):
        assert f"{stem}.parquet" in names
    assert {"summary.json", "energy.csv", "speed_forces.png"} <= names
    summary = json.loads((out / "summary.json").read_text())
    for key in ("simulated_s", "wall_s", "steps", "energy_kwh", "mechanical_energy_kwh", "trains",
                "min_pantograph_voltage_v", "max_pantograph_voltage_v", "solver", "run_id", "files"):
        assert key in summary
    for key in ("substations", "grid_return", "substation_losses", "line_losses", "traction", "regen_to_line",
                "storage_charge", "storage_discharge", "storage_losses", "rheostat", "aux", "mech_brake", "residual"):
        assert isinstance(summary["energy_kwh"][key], float)
    for key in ("traction_work", "kinetic_change", "potential_change", "resistance", "brake_electric",
                "brake_pneumatic", "residual"):
        assert key in summary["mechanical_energy_kwh"]
    trains = pd.read_parquet(out / "trains.parquet")
    assert list(trains.columns[:13]) == ["train_id", "track", "t_s", "position_m", "speed_mps", "accel_mps2",
                                         "tractive_force_n", "brake_electric_n", "brake_pneumatic_n", "resistance_n",
                                         "gradient_force_n", "power_wheel_w", "power_pantograph_w"]
    assert trains["t_s"].min() > 0 and np.all(np.diff(trains["t_s"].to_numpy()) > 0)
    parquet_run = summary["run_id"]
    # a CSV run over it: the Parquet tables of railnet's previous run go, the user's files stay
    names = run("csv")
    assert (out / "notes.txt").read_text() == "mine" and (out / "trains.csv.bak").read_text() == "mine too"
    for stem in ("trains", "substations", "storage", "events"):
        assert f"{stem}.csv" in names and f"{stem}.parquet" not in names
    assert not [n for n in names if n.endswith(".tmp") or n.startswith(".railnet")]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["run_id"] != parquet_run and set(summary["files"]) == names - {"notes.txt", "trains.csv.bak",
                                                                                    "summary.json"}
    assert list(pd.read_csv(out / "storage.csv").columns) == ["t_s", "id", "soc", "voltage_v", "current_a", "power_w"]
    assert list(pd.read_csv(out / "substations.csv").columns) == ["t_s", "id", "voltage_v", "current_a", "power_w",
                                                                  "conducting"]


def test_rows_only_while_on_the_network(files):
    res = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run(depart_s=100.0)])),
                           until_s=2000.0)
    tr = res.trains
    arrival = res.summary["trains"]["T1"]["arrival_s"]
    assert tr["t_s"].min() == pytest.approx(100.5)
    assert tr["t_s"].max() <= arrival + 0.5
    assert res.summary["simulated_s"] <= arrival + 0.5


def test_reverse_direction_sees_gradients_reversed(files):
    line = {"name": "ramp", "length_km": 20.0, "tracks": [{"id": "1"}, {"id": "2"}], "gradients": [[0, 10.0]],
            "stations": [{"name": "A", "km": 1.0}, {"name": "C", "km": 19.0}]}
    up = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run(origin="A", destination="C")],
                                                               line=line)))
    down = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run(track="2", origin="C",
                                                                                destination="A")], line=line)))
    assert (up.trains["gradient_force_n"] >= 0).all()
    assert (down.trains["gradient_force_n"] <= 0).all()
    assert up.summary["mechanical_energy_kwh"]["potential_change"] == pytest.approx(
        400e3 * 9.80665 * 18_000 * 0.010 / 3.6e6, rel=1e-9)
    assert down.summary["mechanical_energy_kwh"]["potential_change"] == pytest.approx(
        -400e3 * 9.80665 * 18_000 * 0.010 / 3.6e6, rel=1e-9)


def test_results_are_deterministic(files):
    p = files.scenario([timetable_run(supplement_percent=5.0)])
    a = railnet.simulate(railnet.load_scenario(p))
    b = railnet.simulate(railnet.load_scenario(p))
    pd.testing.assert_frame_equal(a.trains, b.trains)
    assert a.summary["energy_kwh"] == b.summary["energy_kwh"]


def test_chunks_held_in_memory_keep_their_rows(files):
    """The recorder hands each full trains buffer to the table store as it is and takes a new one: chunks held in
    memory keep their own rows (a reused buffer would overwrite them with later steps)."""
    from railnet.io.tables import TableStore

    scn = railnet.load_scenario(files.scenario([
        timetable_run("A1", depart_s=0.0), timetable_run("R1", track="2", origin="C", destination="A", depart_s=30.0)]))
    ref = railnet.simulate(scn)
    store = TableStore(chunk_rows=64, memory_limit_bytes=2**40)
    res = railnet.simulate(scn, tables=store)
    chunks = [c["t_s"].to_numpy() for c in res.iter_chunks("trains", ["t_s"])]
    assert store.directory is None and len(chunks) > 10  # held in memory, many flushes
    assert all(a[-1] <= b[0] for a, b in zip(chunks, chunks[1:], strict=False))  # time order across chunks
    pd.testing.assert_frame_equal(ref.trains, res.trains)
