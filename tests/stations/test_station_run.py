"""A station scenario run with the engine: a train held at a red signal by a conflicting route, released when
the route frees; occupancy tables; closed ledgers; input errors with field paths."""

from __future__ import annotations

import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest
import yaml

from railnet import load_scenario, simulate

ROOT = Path(__file__).resolve().parents[2]

SERVICES = [
    # a regional train from the Direttissima to platform 3 crosses throat track 1 (CEa, TE1) ...
    {"id": "R1", "vehicle": "e464", "enter": 30, "itinerary": {"signals": ["EE", "X3W"]}, "end_platform": "3",
     "arrival": 240},
    # ... which a through train leaving platform 1 towards the Direttissima needs: it waits at X1E
    {"id": "T1", "vehicle": "e464", "enter": 0, "itinerary": {"signals": ["EW", "X1E", "BE"]},
     "stops": [{"platform": "1", "arrival": 130, "departure": 140, "min_dwell_s": 5}]},
    {"id": "R2", "vehicle": "e464", "formed_by": "R1", "start_platform": "3", "enter": 700,
     "itinerary": {"signals": ["X3E", "BE"]}},
]


def scenario(tmp_path: Path, services=SERVICES, **extra) -> Path:
    doc = {"name": "station test", "topology": str(ROOT / "topologies" / "firenze_station.yaml"),
           "station": "Firenze", "dt_s": 0.5, "vehicles": {"e464": "e464_5vivalto.yaml"},
           "interlocking": {"terminal_hold_s": 300}, "station_services": services, **extra}
    f = tmp_path / "st.yaml"
    f.write_text(yaml.safe_dump(doc, sort_keys=False))
    return f


@pytest.fixture(scope="module")
def res(tmp_path_factory):
    return simulate(load_scenario(scenario(tmp_path_factory.mktemp("st"))))


def test_everyone_through(res):
    s = res.summary
    assert s["end_reason"] == "all trains arrived" and not s["stalled_trains"]
    assert s["station"]["deadlock"] is None
    assert abs(s["energy_kwh"]["residual"]) < 1e-6 and abs(s["mechanical_energy_kwh"]["residual"]) < 1e-6
    # the station's own network: its substation feeds the trains, the Direttissima's SSE01 helps through the
    # east throat's contact lines (joined to the line at km 0)
    assert s["supply"] == "dc network" and s["energy_kwh"]["line_losses"] > 0.0
    e_sub = res.substations.groupby("id").power_w.sum()
    assert e_sub["SSE_FI"] > e_sub["SSE01"] > 0.0
    assert 3000.0 < s["min_pantograph_voltage_v"] < 3700.0


def test_held_at_red_and_released(res):
    ev = res.events
    held = ev[(ev.train_id == "T1") & (ev.event == "held_at_signal")]
    assert len(held) >= 1 and held.detail.iloc[0] == "X1E"
    locked = ev[(ev.train_id == "T1") & (ev.event == "route_locked") & (ev.detail == "X1E-BE")].t_s.iloc[0]
    so = res.section_occupancy
    te1 = so[(so.train_id == "R1") & (so.resource == "section:TE1")].iloc[0]
    assert locked >= te1.released_s - 1e-9  # T1's exit route only once R1's tail has cleared TE1 (shared)
    # T1 stood before its red exit signal (X1E, 440 m along P1) and left after the route was locked
    tr = res.trains
    t1 = tr[tr.train_id == "T1"]
    t_held = float(held.t_s.iloc[0])
    v_at = t1[(t1.t_s > t_held + 1.0) & (t1.t_s < locked)].speed_mps.to_numpy()
    assert len(v_at) and v_at.max() < 0.1
    assert res.summary["station"]["held_at_signals"]["T1"] > 0.0
    st = res.stops
    row = st[(st.service_id == "T1") & (st.stop == "Firenze 1")].iloc[0]
    assert row.actual_departure_s < 170.0  # it left the platform after its dwell ...
    assert row.actual_departure_s < locked  # ... and was then held at the exit signal


def test_sections_never_shared(res):
    by = defaultdict(list)
    for r in res.section_occupancy.itertuples():
        by[r.resource].append((r.locked_s, r.released_s, r.train_id))
    for k, iv in by.items():
        iv.sort()
        for a, b in zip(iv[:-1], iv[1:], strict=True):
            assert b[0] >= a[1] - 1e-9, (k, a, b)


def test_turnback_takes_over_the_platform(res):
    occ = res.route_occupancy
    entry = occ[(occ.train_id == "R2") & (occ.route.str.startswith("entry"))].iloc[0]
    assert entry.sections == "P3" and entry.locked_s == pytest.approx(700.0)
    plat = res.platform_occupancy
    assert set(plat.platform) == {"1", "3"}


@pytest.mark.parametrize("edit, path, words", [
    (lambda s: s[0]["itinerary"].update(signals=["EE", "X1E"]), "station_services[0].itinerary.signals[1]",
     "cannot be reached"),
    (lambda s: s[1]["stops"][0].update(platform="5"), "station_services[1].stops[0].platform", "not on the itinerary"),
    (lambda s: s[2].update(start_platform="2"), "station_services[2].start_platform", "ends at platform '3'"),
    (lambda s: s[0].update(vehicle="tgv"), "station_services[0].vehicle", "unknown vehicle"),
    (lambda s: s[0].update(enter=float("nan")), "station_services[0].enter", ""),
    (lambda s: s[1].update(enter_from_km=3.0), "station_services[1].enter_from_km", "not a boundary joined"),
    (lambda s: s[0].update(enter_from_km=900.0), "station_services[0].enter_from_km", "beyond the end of the line"),
    (lambda s: s[2].update(enter_from_km=3.0), "station_services[2].enter_from_km", "cannot also start on a"),
])
def test_errors_exit_2(tmp_path, edit, path, words):
    refused(tmp_path, SERVICES, edit, path, words)


def refused(tmp_path: Path, services: list[dict], edit, path: str, words: str) -> None:
    """``railnet validate`` of the services after ``edit`` exits 2 naming ``path`` with ``words``, no traceback."""
    import copy

    sv = copy.deepcopy(services)
    edit(sv)
    f = scenario(tmp_path, sv)
    r = subprocess.run([sys.executable, "-m", "cli", "validate", str(f)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"{f}: {path}: " in r.stdout + r.stderr and words in r.stdout + r.stderr, r.stdout + r.stderr
    assert "Traceback" not in r.stderr


def deadlock_file(tmp_path: Path) -> Path:
    """The small station (single track B both ways): a train leaving platform 1 for B and one entering B for
    platform 1 at the same time."""
    from .helpers import line_with

    topo = tmp_path / "small.yaml"
    topo.write_text(yaml.safe_dump(line_with()))
    sv = [{"id": "IN", "vehicle": "e464", "enter": 0, "itinerary": {"sections": ["B", "P1"]}, "end_platform": "1"},
          {"id": "OUT", "vehicle": "e464", "enter": 0, "start_platform": "1", "itinerary": {"sections": ["P1", "B"]}}]
    f = scenario(tmp_path, sv, until_s=20_000)
    d = yaml.safe_load(f.read_text())
    d["topology"] = str(topo)
    f.write_text(yaml.safe_dump(d))
    return f


@pytest.mark.slow
def test_deadlock_reported_not_run_to_the_limit(tmp_path):
    """On the small station (single track B both ways), a train leaving platform 1 for B and a train entering
    B for platform 1 at the same time hold what the other needs: reported, and the run ends by the stall watch
    (600 s), not at until_s."""
    res = simulate(load_scenario(deadlock_file(tmp_path)))
    s = res.summary
    assert s["station"]["deadlock"] is not None and sorted(s["station"]["deadlock"]["trains"]) == ["IN", "OUT"]
    assert s["station"]["deadlock"]["t_s"] < 200.0
    assert s["simulated_s"] < 2_000.0
    assert (res.events.event == "deadlock").sum() == 2


def test_run_writes_occupancy_and_figures(tmp_path, res):
    from railnet.report.run_figures import draw

    written = res.write(tmp_path / "out", "csv", plot=draw)
    names = {p.name for p in written}
    assert {"route_occupancy.csv", "section_occupancy.csv", "platform_occupancy.csv", "station_layout.png",
            "platform_gantt.png", "summary.json"} <= names
    assert (tmp_path / "out" / "platform_gantt.png").stat().st_size > 10_000
    from railnet.results import read_results

    back = read_results(tmp_path / "out")
    assert len(back.route_occupancy) == len(res.route_occupancy)


def test_enter_from_the_line_at_line_speed(tmp_path):
    """A train starting 6 km out on the Direttissima runs onto the station's approach at the line's speed (not
    from rest at the boundary), draws from the line's contact line on the way, and its first route (from the
    boundary to the entry signal) is locked when it starts; the ledger closes."""
    sv = [{"id": "R1", "vehicle": "e464", "enter": 0, "enter_from_km": 6.0, "itinerary": {"signals": ["EE", "X3W"]},
           "end_platform": "3"}]
    scn = load_scenario(scenario(tmp_path, sv, until_s=1200))
    it = scn.station.itineraries[0]
    assert it.prefix_m == pytest.approx(6000.0) and it.piece_s0_m[0] == pytest.approx(6000.0)
    res = simulate(scn, supply="auto")
    tr = res.trains
    s = tr.position_m - scn.station.virtual.offsets_m[0]
    at_boundary = tr[s >= 6000.0].iloc[0]
    assert at_boundary.speed_mps * 3.6 > 40.0  # the line's 60 km/h at Firenze, not a start from rest
    on_line = tr[(s > 100.0) & (s < 5900.0)]
    assert on_line.pantograph_voltage_v.between(3000.0, 3900.01).all()  # on the line: solved, not 0 or NaN
    assert res.summary["trains"]["R1"]["arrival_s"] > 0
    occ = res.route_occupancy
    # the line's block sections on the way (track 2's signals at km 5.9, 3.2, 0.5), then from the boundary in
    assert occ.route.tolist()[:5] == ["entry-2/-/B002", "2/-/B002-2/-/B001", "2/-/B001-2/-/B000",
                                      "2/-/B000-East2", "East2-EE"]
    assert occ.locked_s.iloc[0] == pytest.approx(0.0) and occ.sections.iloc[0] == "block:2/-/B003"
    assert abs(res.summary["energy_kwh"]["residual"]) < 1e-6


def test_trains_on_the_line_kept_apart_by_its_blocks(tmp_path):
    """Three trains start on the Direttissima's track 2 towards the station: R2 1 km behind R1 in the block R1's
    tail stands in (its departure is held until R1 has left it), R3 further out. The line's block sections are
    locked as the station's sections are: never two trains in one block, each locked only once the train ahead
    has released it."""
    sv = [{"id": "R1", "vehicle": "e464", "enter": 0, "enter_from_km": 6.0, "itinerary": {"signals": ["EE", "X3W"]},
           "end_platform": "3"},
          {"id": "R2", "vehicle": "e464", "enter": 10, "enter_from_km": 7.0,
           "itinerary": {"signals": ["EE", "X6W"]}, "end_platform": "6"},
          {"id": "R3", "vehicle": "e464", "enter": 20, "enter_from_km": 12.0,
           "itinerary": {"signals": ["EE", "X3W"]}, "end_platform": "3"}]
    res = simulate(load_scenario(scenario(tmp_path, sv, until_s=2400)), supply="ideal")
    s = res.summary
    assert s["end_reason"] == "all trains arrived" and not s["stalled_trains"]
    ev = res.events
    held = ev[(ev.train_id == "R2") & (ev.event == "departure_held")]
    assert len(held) == 1
    so = res.section_occupancy
    blocks = so[so.resource.str.startswith("block:")]
    r1_b003 = blocks[(blocks.train_id == "R1") & (blocks.resource == "block:2/-/B003")].released_s.iloc[0]
    r2_dep = ev[(ev.train_id == "R2") & (ev.event == "depart")].t_s.iloc[0]
    assert r2_dep >= r1_b003 - 1e-9 and r2_dep < r1_b003 + 1.0  # left as soon as R1's tail had left the block
    for _, g in blocks.groupby("resource"):
        iv = sorted(zip(g.locked_s, g.released_s, g.train_id, strict=True))
        assert len({t for *_, t in iv}) == len(iv)
        for a, b in zip(iv[:-1], iv[1:], strict=True):
            assert b[0] >= a[1] - 1e-9, (a, b)
    # the trains keep their order on the line and at the boundary
    tr = res.trains
    at_boundary = {i: tr[(tr.train_id == i) & (tr.position_m - res.trains[tr.train_id == i].position_m.min()
                                                 >= d * 1000.0)].t_s.min() for i, d in (("R1", 6), ("R2", 7))}
    assert at_boundary["R1"] < at_boundary["R2"]


def test_sections_released_when_the_tail_leaves_the_edge(res, tmp_path):
    """T1 leaves at the east boundary: it runs on one train length beyond the graph's edge, so its last section
    is released when its tail clears the edge (when it stops, a train length out), not when its head gets there."""
    scn = load_scenario(scenario(tmp_path))
    k = [r.id for r in scn.spec.runs].index("T1")
    it = scn.station.itineraries[k]
    L = scn.vehicles["e464"].length_m
    assert it.runout_m == pytest.approx(L) and scn.station.itineraries[0].runout_m == 0.0  # R1 ends on a platform
    occ = res.section_occupancy
    rel = occ[(occ.train_id == "T1") & (occ.resource == "section:DE1")].released_s
    assert len(rel) == 1
    tr = res.trains[res.trains.train_id == "T1"]
    s = tr.position_m - scn.station.virtual.offsets_m[k]
    head_at_edge_s = tr[s >= it.route.length_m - L - 1e-6].t_s.min()
    assert rel.iloc[0] == pytest.approx(res.summary["trains"]["T1"]["arrival_s"], abs=0.5)
    assert rel.iloc[0] > head_at_edge_s + 5.0  # the tail needed L more metres


TIMETABLE_FORM = [
    {"id": "R1", "vehicle": "e464", "itinerary": {"signals": ["EE", "X3W"]},
     "stops": [{"stop": "East2", "departure": 30}, {"stop": "Firenze", "platform": "3", "arrival": 240}]},
    {"id": "T1", "vehicle": "e464", "itinerary": {"signals": ["EW", "X1E", "BE"]},
     "stops": [{"stop": "West1", "departure": 0},
               {"stop": "Firenze", "platform": "1", "arrival": 130, "departure": 140, "min_dwell_s": 5},
               {"stop": "East1"}]},
    {"id": "R2", "vehicle": "e464", "formed_by": "R1", "itinerary": {"signals": ["X3E", "BE"]},
     "stops": [{"stop": "Firenze", "platform": "3", "departure": 700}, {"stop": "East1"}]},
]


def _timetable_file(tmp_path: Path, services) -> Path:
    f = scenario(tmp_path, SERVICES)
    d = yaml.safe_load(f.read_text())
    del d["station_services"]
    d["timetable"] = {"services": services}
    g = tmp_path / "tt.yaml"
    g.write_text(yaml.safe_dump(d, sort_keys=False))
    return g


def test_timetable_form_is_the_same_scenario(tmp_path):
    """The services written in the timetable's form (stops with platforms, boundaries as first/last stops) load
    to the same runs, itineraries and interlocking as in station_services."""
    a = load_scenario(scenario(tmp_path, SERVICES))
    b = load_scenario(_timetable_file(tmp_path, TIMETABLE_FORM))
    assert [r.model_dump() for r in a.spec.runs] == [r.model_dump() for r in b.spec.runs]
    for x, y in zip(a.station.trains, b.station.trains, strict=True):
        assert [lg.route for lg in x.legs] == [lg.route for lg in y.legs]
        assert x.it.route.length_m == y.it.route.length_m
    assert a.station.formed_by == b.station.formed_by == [None, None, 0]


@pytest.mark.parametrize("edit, path, words", [
    (lambda s: s[1]["stops"][1].pop("platform"), "timetable.services[1].stops[1].platform", "needs its platform"),
    (lambda s: s[0]["stops"][0].update(stop="Nowhere"), "timetable.services[0].stops[0].stop", "a boundary"),
    # found once the services are converted: named as the timetable form writes them, not as station_services
    (lambda s: s[0].update(vehicle="nope"), "timetable.services[0].vehicle", "unknown vehicle"),
    (lambda s: s[1].update(id="R1"), "timetable.services[1].id", "duplicate service id"),
    (lambda s: s[0]["itinerary"].update(signals=["EE", "ZZZ"]), "timetable.services[0].itinerary.signals[1]",
     "unknown signal"),
    (lambda s: s[2].update(formed_by="XX"), "timetable.services[2].formed_by", "must name another service"),
    (lambda s: s[1]["stops"][1].update(platform="99"), "timetable.services[1].stops[1].platform",
     "not on the itinerary"),
])
def test_timetable_form_errors(tmp_path, edit, path, words):
    import copy

    sv = copy.deepcopy(TIMETABLE_FORM)
    edit(sv)
    f = _timetable_file(tmp_path, sv)
    r = subprocess.run([sys.executable, "-m", "cli", "validate", str(f)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and f"{f}: {path}: " in r.stdout + r.stderr and words in r.stdout + r.stderr, \
        r.stdout + r.stderr
    assert "Traceback" not in r.stderr


def test_both_forms_refused(tmp_path):
    f = _timetable_file(tmp_path, TIMETABLE_FORM)
    d = yaml.safe_load(f.read_text())
    d["station_services"] = SERVICES
    f.write_text(yaml.safe_dump(d, sort_keys=False))
    r = subprocess.run([sys.executable, "-m", "cli", "validate", str(f)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "one of them" in r.stdout + r.stderr and "Traceback" not in r.stderr


EXIT_SERVICES = [
    {"id": "T1", "vehicle": "e464", "enter": 0, "itinerary": {"signals": ["EW", "X1E", "BE"]},
     "stops": [{"platform": "1", "arrival": 130, "departure": 140, "min_dwell_s": 5}], "exit_to_km": 8.0},
    {"id": "T2", "vehicle": "e464", "enter": 60, "itinerary": {"signals": ["EW", "X1E", "BE"]},
     "stops": [{"platform": "1", "arrival": 230, "departure": 240, "min_dwell_s": 5}], "exit_to_km": 8.0}]


def test_leave_onto_the_line(tmp_path):
    """Two trains leave platform 1 at the east boundary onto the Direttissima's track 1 and run on to km 8: the
    first passes the boundary at the line's speed (no stop at the edge); both draw from the line's contact line
    and run through its blocks (never two in one, the follower's locked only once the leader has released it:
    the second brakes before the block at km 5.9 until the first has stopped at km 8, inside that block)."""
    scn = load_scenario(scenario(tmp_path, EXIT_SERVICES, until_s=2000))
    it = scn.station.itineraries[0]
    assert it.suffix is not None and it.runout_m == pytest.approx(8000.0)
    res = simulate(scn, supply="auto")
    s = res.summary
    assert s["end_reason"] == "all trains arrived" and abs(s["energy_kwh"]["residual"]) < 1e-6
    tr = res.trains
    for k, tid in enumerate(("T1", "T2")):
        t = tr[tr.train_id == tid]
        x = t.position_m - scn.station.virtual.offsets_m[k]
        edge = scn.station.itineraries[k].route.length_m - 8000.0
        beyond = t[(x > edge + 50.0) & (x < edge + 7500.0)]
        if tid == "T1":  # running on, not stopping at the edge (T2 brakes for T1's block: see below)
            assert beyond.speed_mps.min() * 3.6 > 40.0
        assert beyond.pantograph_voltage_v.between(3000.0, 3900.01).all()
        assert s["trains"][tid]["distance_m"] == pytest.approx(scn.station.itineraries[k].route.length_m)
    so = res.section_occupancy
    blocks = so[so.resource.str.startswith("block:")]
    assert set(blocks.resource) == {"block:1 after East1", "block:1/+/B000", "block:1/+/B001", "block:1/+/B002"}
    for _, g in blocks.groupby("resource"):
        a, b = sorted(zip(g.locked_s, g.released_s, g.train_id, strict=True))
        assert (a[2], b[2]) == ("T1", "T2") and b[0] >= a[1] - 1e-9
    occ = res.route_occupancy
    assert occ[occ.train_id == "T1"].route.tolist()[-4:] == ["East1-1/+/B000", "1/+/B000-1/+/B001",
                                                           "1/+/B001-1/+/B002", "1/+/B002-line stop"]


@pytest.mark.parametrize("edit, path, words", [
    (lambda s: s[0].update(end_platform="1", stops=[]), "station_services[0].exit_to_km", "ending on a platform"),
    (lambda s: s[0].update(exit_to_km=-1.0), "station_services[0].exit_to_km", ""),
    (lambda s: s[0].update(itinerary={"signals": ["EE", "X4W", "BW"]}, stops=[]), "station_services[0].exit_to_km",
     "not a boundary joined"),
    (lambda s: s[0].update(exit_to_km=900.0), "station_services[0].exit_to_km", "beyond the end of the line"),
])
def test_exit_errors_exit_2(tmp_path, edit, path, words):
    refused(tmp_path, EXIT_SERVICES, edit, path, words)
