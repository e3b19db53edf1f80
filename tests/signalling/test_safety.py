"""Signalling safety: trains never share track under signalling, whatever the timetable (issue 18).

The engine's safety monitor (railnet.engine.safety) is the assertion, and an independent check from the trains
table (consecutive trains on one track at each recorded time, positions minus train length) confirms it.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import LEVEL_LINE, timetable_run

import railnet
from railnet.engine.safety import monitor_arrays, monitor_tick, safety_warning

sys.path.insert(0, str(Path(__file__).parents[1] / "engine"))
from test_signalling_engine import signalled_line  # noqa: E402

LENGTH_M = 200.0  # the test vehicle's length


def table_overlaps(trains: pd.DataFrame, length_m: float = LENGTH_M, arrived: bool = True) -> tuple[int, float]:
    """(rows where two trains of one track overlap, smallest clear gap [m]) from the trains table alone.
    ``arrived`` False leaves out each train's last row (the step it arrived in, after which it leaves the line)."""
    tr = trains[["t_s", "track", "train_id", "position_m"]].copy()
    first = tr.groupby("train_id")["position_m"].transform("first")
    last = tr.groupby("train_id")["position_m"].transform("last")
    if not arrived:
        keep = tr["t_s"] < tr.groupby("train_id")["t_s"].transform("max")
        tr, first, last = tr[keep], first[keep], last[keep]
    d = np.sign(last - first).replace(0.0, 1.0)
    tr["lo"] = np.minimum(tr["position_m"], tr["position_m"] - d * length_m)
    tr["hi"] = np.maximum(tr["position_m"], tr["position_m"] - d * length_m)
    tr = tr.sort_values(["t_s", "track", "lo"])
    same = (tr["t_s"].shift() == tr["t_s"]) & (tr["track"].shift() == tr["track"])
    gap = (tr["lo"] - tr["hi"].shift())[same]
    return int((gap < -1e-6).sum()), float(gap.min()) if len(gap) else np.inf


def _timetable(tt_root: Path, line: dict, services: list[dict], signalling: bool = True) -> str:
    import yaml
    from conftest import SIMPLE_VEHICLE

    (tt_root / "line.yaml").write_text(yaml.safe_dump(line))
    (tt_root / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE))
    scn = {"name": "dense", "topology": "line.yaml", "dt_s": 1.0, "power": {"supply": "ideal"},
           "vehicles": {"v": {"file": "vehicle.yaml"}}, "timetable": {"services": services},
           "signalling": {"enabled": signalling}}
    p = tt_root / "scenario.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return str(p)


def _clock(t_s: float) -> str:
    t = int(round(t_s))
    return f"{t // 3600:02d}:{t % 3600 // 60:02d}:{t % 60:02d}"


def _dense_services(n: int, every_s: float, run_s: float = 1500.0) -> list[dict]:
    t0 = 7 * 3600.0
    return [{"id": f"S{k:02d}", "vehicle": "v", "route": "1",
             "stops": [{"stop": "A", "departure": _clock(t0 + k * every_s)},
                       {"stop": "C", "arrival": _clock(t0 + k * every_s + run_s)}]} for k in range(n)]


# -- the monitor alone ------------------------------------------------------------------------------------------------
def test_monitor_counts_an_overlap_and_measures_gaps():
    direction = np.array([1, 1, 1, -1])
    m = monitor_arrays(np.array([0, 0, 0, 1]), direction, np.full(4, 200.0), np.full(4, 0.5))
    status = np.array([1, 1, 2, 1])  # running, running, dwelling, running
    start = np.zeros(4)
    v = np.array([10.0, 30.0, 0.0, 0.0])
    # trains 0 and 1 on track 0 overlap by 50 m; train 2 is 300 m clear ahead of train 1; train 3 is alone
    for _ in range(3):  # one overlap episode, however many steps it lasts
        monitor_tick(m, 1.0, status, start, np.array([1150.0, 1300.0, 1800.0, 1200.0]), v)
    assert int(m.i[2]) == 1 and m.log[0, 3] == pytest.approx(50.0)
    assert m.f[0] == pytest.approx(300.0)  # the clear gap between trains 1 and 2
    # train 1 (30 m/s, 0.5 m/s2: stops in 900 m) is inside its stopping distance of train 2, in each step
    assert m.f[3] == 3


def test_monitor_ignores_trains_not_on_track_and_other_tracks():
    m = monitor_arrays(np.array([0, 1]), np.array([1, 1]), np.full(2, 200.0), np.full(2, 0.5))
    monitor_tick(m, 1.0, np.array([1, 1]), np.zeros(2), np.array([1000.0, 1000.0]), np.zeros(2))
    monitor_tick(m, 2.0, np.array([1, 0]), np.zeros(2), np.array([1000.0, 1000.0]), np.zeros(2))
    assert int(m.i[2]) == 0 and not np.isfinite(m.f[0])


def test_warning_text():
    assert safety_warning({"overlaps": 0}) is None
    d = [{"t_s": 10.0, "position_m": 1500.0, "trains": ["A", "B"], "overlap_m": 3.0}]
    assert safety_warning({"overlaps": 1, "signalled": True, "overlap_details": d}).startswith("SAFETY")
    assert "without signalling" in safety_warning({"overlaps": 1, "signalled": False, "overlap_details": d})


# -- whole runs -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("system", "every_s"), [("conventional", 60.0), ("etcs_l2", 60.0), ("etcs_l3", 15.0)])
def test_dense_timetable_gives_delays_not_collisions(tmp_path, system, every_s):
    # 8 trains from A, denser than 1.5 km blocks at 160 km/h allow (moving block: 15 s, less than a train needs
    # to clear its own length and the margin)
    path = _timetable(tmp_path, signalled_line(system), _dense_services(8, every_s))
    res = railnet.simulate(railnet.load_scenario(path))
    sf = res.summary["safety"]
    assert sf["overlaps"] == 0 and sf["spads"] == 0 and sf["eoa_trips"] == 0
    n_rows, gap = table_overlaps(res.trains)
    assert n_rows == 0 and gap > 0.0
    # the monitor sees the trains occupying track after each step (an arrived train has left it)
    assert sf["min_gap_m"] == pytest.approx(table_overlaps(res.trains, arrived=False)[1], abs=1e-6)
    assert not res.summary["stalled_trains"]
    assert all(t["arrival_s"] is not None for t in res.summary["trains"].values())  # late, not stuck
    assert sf["held_departures"] >= 5  # held at their origin until the start zone is clear
    stops = res.stops
    delays = stops.loc[stops["stop"] == "A", "departure_delay_s"].to_numpy(dtype=float)
    assert np.nanmax(delays) > 4 * every_s  # the hold shows as departure delay


def test_without_signalling_overlaps_are_reported(tmp_path):
    path = _timetable(tmp_path, signalled_line("etcs_l2"), _dense_services(2, 10.0), signalling=False)
    res = railnet.simulate(railnet.load_scenario(path))
    sf = res.summary["safety"]
    assert sf["overlaps"] == 1 and not sf["signalled"]
    assert sorted(sf["overlap_details"][0]["trains"]) == ["S00", "S01"]
    assert table_overlaps(res.trains)[0] > 0
    assert "without signalling" in safety_warning(sf)
    ov = res.events[res.events["event"] == "overlap"]
    assert len(ov) == sf["overlap_episodes"] >= 1 and ov["detail"].iloc[0].startswith("overlaps S0")


def test_a_terminus_start_behind_a_standing_train(tmp_path):
    # S00 stands at the red first block signal (held 10 min); S01 is due 2 min later from the same platform: it is
    # held at its start, not sent into the occupied track before the first signal
    line = signalled_line("conventional")
    line["signalling"]["tracks"][0]["block_spacing"] = {"from_km": 2.5, "to_km": 59.5, "length_m": 1500.0}
    services = _dense_services(2, 120.0)
    path = _timetable(tmp_path, line, services)
    import yaml

    scn = yaml.safe_load(Path(path).read_text())
    scn["signalling"]["constraints"] = [{"kind": "red_signal", "signal": "1/+/B000", "from_s": 7 * 3600.0,
                                         "until_s": 7 * 3600.0 + 600.0}]
    Path(path).write_text(yaml.safe_dump(scn, sort_keys=False))
    res = railnet.simulate(railnet.load_scenario(path))
    ev = res.events
    held = ev[(ev["train_id"] == "S01") & (ev["event"] == "departure_held")]
    dep = ev[(ev["train_id"] == "S01") & (ev["event"] == "depart")]["t_s"].to_numpy()
    assert len(held) == 1 and dep[0] >= 7 * 3600 + 600.0  # not before the leader has left the throat
    assert res.summary["safety"]["overlaps"] == 0 and table_overlaps(res.trains)[0] == 0
    assert not res.summary["stalled_trains"]


def test_single_track_face_to_face_is_a_deadlock(tmp_path):
    line = copy.deepcopy(LEVEL_LINE)
    line["tracks"] = [{"id": "1"}]
    line["speed_limits"] = [[0.0, 160.0]]
    spacing = {"from_km": 0.5, "to_km": 59.5, "length_m": 1500.0}
    line["signalling"] = {"tracks": [
        {"track": "1", "direction": d, "sections": [{"from_km": 0.0, "to_km": 60.0, "system": "conventional"}],
         "block_spacing": spacing} for d in ("increasing", "decreasing")]}
    runs = [timetable_run("AC", origin="A", destination="C"),
            timetable_run("CA", origin="C", destination="A", depart_s=10.0)]
    from conftest import Files

    path = Files(tmp_path).scenario(runs, line=line, signalling={"enabled": True})
    res = railnet.simulate(railnet.load_scenario(path))
    stalled = res.summary["stalled_trains"]
    assert {s["id"] for s in stalled} == {"AC", "CA"}
    assert all(s["cause"] == "deadlock" and s["reason"].startswith("deadlock") for s in stalled)
    assert res.summary["safety"]["overlaps"] == 0
