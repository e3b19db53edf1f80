"""Each bad input reported in issue 12 (items 1 and 4) is a clear ``FILE: field: message`` error with exit 2,
from ``validate`` and from ``run`` alike, never a traceback, a hang or another file's content."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from cli import app

REPO = Path(__file__).resolve().parents[2]
runner = CliRunner()
TOPO = "topologies/direttissima.yaml"
SCN = "timetables/single/etr1000_direttissima.yaml"
HEADWAY = "timetables/signalling/direttissima_headway.yaml"
VEH = "railnet/rollingstock/etr1000.yaml"


def _load(rel: str) -> dict[str, Any]:
    return yaml.safe_load((REPO / rel).read_text(encoding="utf-8"))


def _write(tmp: Path, rel: str, data: Any) -> Path:
    p = tmp / Path(rel).name
    p.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return p


def _expect(result, file: Path, path: str, *needles: str) -> str:
    out = result.output
    assert result.exit_code == 2, out
    assert "Traceback" not in out and result.exception is None or isinstance(result.exception, SystemExit), out
    head = f"{file.name}: {path}: " if path else f"{file.name}: "
    lines = [ln for ln in out.splitlines() if head in ln]
    assert lines, out
    assert any(all(n in ln for n in needles) for ln in lines), out
    return out


def _validate(p: Path):
    return runner.invoke(app, ["validate", str(p)])


def _run(p: Path, tmp: Path, until: bool = True):
    return runner.invoke(app, ["run", str(p), "--out", str(tmp / "out"), "--no-plot",
                               *(["--until", "5"] if until else [])])


def _both(tmp: Path, p: Path, path: str, *needles: str) -> None:
    """validate and run reject the scenario with the same line; run writes nothing. (A time-bound problem is
    checked by a run without --until: --until changes the run's horizon.)"""
    _expect(_validate(p), p, path, *needles)
    _expect(_run(p, tmp, until="time bound" not in needles), p, path, *needles)
    assert not (tmp / "out").exists()


def _edit(rel: str, fn) -> dict[str, Any]:
    d = copy.deepcopy(_load(rel))
    fn(d)
    return d


# ---------------------------------------------------------------- topology ------------------------------------------

@pytest.mark.parametrize(("edit", "path", "needle"), [
    (lambda d: d["signalling"]["tracks"][0]["block_spacing"].update(length_m=1e-9),
     "signalling.tracks[0].block_spacing.length_m", "[10, 100000] m"),
    (lambda d: d["signalling"]["tracks"][0]["block_spacing"].update(to_km=1e30),
     "signalling.tracks[0].block_spacing.to_km", "[0, 10000] km"),
    (lambda d: d["signalling"]["tracks"][0]["block_spacing"].update(to_km=900.0),
     "signalling.tracks[0].block_spacing.to_km", "within 0..261.03 km"),
    (lambda d: d["signalling"]["tracks"][0]["block_spacing"].update(length_m=10.0, to_km=9000.0, from_km=0.0),
     "signalling.tracks[0].block_spacing.length_m", "at most 100,000"),
    (lambda d: d["gradients"][3].__setitem__(1, math.nan), "gradients[3][1]", "finite number"),
    (lambda d: d["gradients"].append([300.0, 1.0]), "gradients[36]", "beyond the end of the line"),
    (lambda d: d["speed_limits"].append([400.0, 80]), "speed_limits[8]", "beyond the end of the line"),
    (lambda d: d["speed_limits"][2].__setitem__(1, math.inf), "speed_limits[2][1]", "finite number"),
    (lambda d: d["curves"][0].update(radius_m=math.nan), "curves[0].radius_m", "finite number"),
    (lambda d: d.update(curves=[{"from_km": 0.3, "to_km": 0.9, "radius_m": 500},
                                {"from_km": 0.5, "to_km": 0.8, "radius_m": 500}]),
     "curves[1].from_km", "without overlap"),
    (lambda d: d["electrical"]["paralleling_posts"][1].update(id="PP01"), "electrical.paralleling_posts[1].id",
     "duplicate id 'PP01'"),
    (lambda d: d["electrical"]["substations"][0].update(id=""), "electrical.substations[0].id", "1-64 characters"),
    (lambda d: d["electrical"]["substations"][0].update(id="../../x"), "electrical.substations[0].id",
     "1-64 characters"),
    (lambda d: d["tracks"][0].update(id=""), "tracks[0].id", "1-64 characters"),
    (lambda d: d["stations"][0].update(name=""), "stations[0].name", "1-80 characters"),
    (lambda d: d["electrical"]["substations"][0].update(voltage_v=math.inf), "electrical.substations[0].voltage_v",
     "finite number"),
    (lambda d: d["electrical"]["substations"][0].update(km=1e30), "electrical.substations[0].km", "[0, 10000] km"),
])
def test_topology_cases(tmp_path, edit, path, needle):
    p = _write(tmp_path, TOPO, _edit(TOPO, edit))
    _expect(_validate(p), p, path, needle)


def test_vehicle_cases(tmp_path):
    for edit, path, needle in [
        (lambda d: d.update(supply_systems=[]), "supply_systems", "at least 1"),
        (lambda d: d["traction"].update(power_kw={"3kV_DC": math.nan}), "traction.power_kw.3kV_DC", "finite"),
        (lambda d: d.update(mass_t=1e30), "mass_t", "(0, 200000] t"),
        (lambda d: d.update(auxiliary_power_kw=1e7), "auxiliary_power_kw", "0 (none) or within [1, 1e+06] kW"),
        (lambda d: d.update(length_m=1e6), "length_m", "[2, 10000] m"),
        # found by the mutation sweep: a supply system named '' or with a path in it, listed twice, or a power
        # figure for a system the vehicle does not run on
        (lambda d: d["supply_systems"].__setitem__(0, ""), "supply_systems[0]", "1-64 characters"),
        (lambda d: d["supply_systems"].append("3kV_DC"), "supply_systems[4]", "listed twice"),
        (lambda d: d["traction"]["power_kw"].update({"3kV DC": 6900}), "traction.power_kw.3kV DC",
         "not one of the vehicle's supply_systems"),
    ]:
        p = _write(tmp_path, VEH, _edit(VEH, edit))
        _expect(_validate(p), p, path, needle)


# ---------------------------------------------------------------- scenarios -----------------------------------------

def _profile(d: dict[str, Any]) -> dict[str, Any]:
    return d["runs"][0]["profile"]


@pytest.mark.parametrize(("rel", "edit", "path", "needle"), [
    # stops that route planning rejected and validate accepted
    (SCN, lambda d: _profile(d).update(stops=[{"station": "Roma Tiburtina"}, {"station": "Settebagni"}]),
     "runs[0].profile.stops[1].station", "running order"),
    (SCN, lambda d: _profile(d).update(stops=[{"station": "Firenze SMN"}]), "runs[0].profile.stops[0].station",
     "not between"),
    (SCN, lambda d: _profile(d).update(stops=[{"station": "Settebagni"}, {"station": "Settebagni"}]),
     "runs[0].profile.stops[1].station", "each once"),
    (SCN, lambda d: d["runs"][0].update(track="2"), "runs[0].track", "towards decreasing km"),
    (SCN, lambda d: d["runs"][0].update(id="../../../../x"), "runs[0].id", "1-64 characters"),
    (SCN, lambda d: d["runs"][0].update(id="$\\foo{$"), "runs[0].id", "1-64 characters"),
    (SCN, lambda d: d["runs"][0].update(id=""), "runs[0].id", "1-64 characters"),
    (SCN, lambda d: d["runs"][0].update(depart_s=1e12), "runs[0]", "time bound"),
    (SCN, lambda d: d.update(dt_s=1e-9), "dt_s", "[0.001, 10] s"),
    (SCN, lambda d: d.update(dt_s=math.nan), "dt_s", "finite number"),
    (SCN, lambda d: _profile(d).update(stops=[{"station": "Settebagni", "dwell_s": 1e9}]),
     "runs[0]", "time bound"),
    (SCN, lambda d: d["vehicles"]["etr1000"].update(auxiliary_power_kw=1e7), "vehicles.etr1000.auxiliary_power_kw",
     "0 (none) or within [1, 1e+06] kW"),
    (SCN, lambda d: d.update(power={"max_voltage_v": 1000}), "power.max_voltage_v", "3700 V"),
    (SCN, lambda d: d.update(power={"max_voltage_v": math.nan}), "power.max_voltage_v", "finite number"),
    (SCN, lambda d: d.update(topology="../../../../../../../../etc/passwd"), "topology", "cannot read the topology"),
    (SCN, lambda d: d.update(topology=str(REPO / VEH)), "topology", "expected a topology file"),
    (SCN, lambda d: d["vehicles"]["etr1000"].update(file=str(REPO / TOPO)), "vehicles.etr1000.file",
     "this is a topology file"),
    (HEADWAY, lambda d: d["signalling"]["constraints"][0].update(from_km=500.0, to_km=900.0),
     "signalling.constraints[0].from_km", "within the line"),
    (HEADWAY, lambda d: d["signalling"]["constraints"].append({"kind": "emergency_stop", "from_s": 10, "km": 700.0}),
     "signalling.constraints[1].km", "within the line"),
    (HEADWAY, lambda d: d["signalling"]["constraints"].append({"kind": "emergency_stop", "from_s": 10,
                                                               "trains": ["FR9"]}),
     "signalling.constraints[1].trains[0]", "unknown run 'FR9'"),
    (HEADWAY, lambda d: d["signalling"]["driver"].update(late_trains=["nobody"]), "signalling.driver.late_trains[0]",
     "unknown run 'nobody'"),
    (HEADWAY, lambda d: d["signalling"].update(enabled=False), "signalling.constraints", "signalling enabled"),
    (HEADWAY, lambda d: d["signalling"]["constraints"][0].update(speed_kmh=math.nan),
     "signalling.constraints[0].speed_kmh", "finite number"),
])
def test_scenario_cases(tmp_path, rel, edit, path, needle):
    p = _write(tmp_path, rel, _edit(rel, edit))
    _both(tmp_path, p, path, needle)


def test_passwd_is_not_echoed(tmp_path):
    p = _write(tmp_path, SCN, _edit(SCN, lambda d: d.update(topology="../../../../../../../../etc/passwd")))
    out = _validate(p).output
    assert "root:" not in out and "/bin/" not in out, out


def test_train_longer_than_its_route(tmp_path):
    veh = _edit(VEH, lambda d: d.update(length_m=5000.0))
    _write(tmp_path, VEH, veh)
    scn = _edit(SCN, lambda d: (d["vehicles"]["etr1000"].update(file="etr1000.yaml"),
                                _profile(d).update(to="Firenze Campo di Marte")))
    p = _write(tmp_path, SCN, scn)
    _both(tmp_path, p, "runs[0].vehicle", "longer than its route")


# ---------------------------------------------------------------- broken files --------------------------------------

@pytest.mark.parametrize(("content", "needle"), [
    ((REPO / TOPO).read_bytes().replace(b"Firenze", b"Firenze \xe9", 1), "not a UTF-8 text file"),
    (b"x: " + b"[" * 20_000 + b"\n", "nested deeper than"),
    (b"name: a\nlength_km: 3\nname: b\ntracks: [{id: '1'}]\n", "duplicate key"),
    (b"tracks:\n  - {id: '1', id: '2'}\nname: a\nlength_km: 3\n", "duplicate key"),
    (b"a: &a [1, 2]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\nc: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\n"
     b"d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]\ne: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]\n"
     b"f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]\ng: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]\n"
     b"h: [*g, *g, *g, *g, *g, *g, *g, *g, *g, *g, *g, *g, *g]\n", "too large"),
    (b"- a\n- b\n", "expected a YAML mapping"),
    (b"name: a\nlength_km: " + b"9" * 5000 + b"\n", "invalid YAML value"),  # was a ValueError traceback
])
def test_broken_files(tmp_path, content, needle):
    p = tmp_path / "direttissima.yaml"
    p.write_bytes(content)
    res = _validate(p)
    out = res.output
    assert res.exit_code == 2 and res.exception is None or isinstance(res.exception, SystemExit), out
    assert "Traceback" not in out and needle in out and f"{p.name}: " in out, out


def test_duplicate_key_names_the_key(tmp_path):
    p = tmp_path / "t.yaml"
    p.write_text("name: a\nlength_km: 3\ntracks:\n  - {id: '1', direction: both, direction: increasing}\n")
    _expect(_validate(p), p, "tracks[0].direction", "duplicate key (also at line 4")


# ---------------------------------------------------------------- timetable ids (found by the mutation sweep) ----

def _timetabled(tmp: Path, timetable: dict[str, Any]) -> Path:
    from conftest import LEVEL_LINE, SIMPLE_VEHICLE

    (tmp / "line.yaml").write_text(yaml.safe_dump(LEVEL_LINE))
    (tmp / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE))
    p = tmp / "tt.yaml"
    p.write_text(yaml.safe_dump({"name": "tt", "topology": "line.yaml", "dt_s": 1.0, "power": {"supply": "ideal"},
                                 "vehicles": {"v": {"file": "vehicle.yaml"}}, "timetable": timetable}))
    return p


_STOPS = [{"stop": "A", "departure": "0:00"}, {"stop": "C", "arrival": "0:20"}]
_BACK = [{"stop": "C", "departure": "0:00"}, {"stop": "A", "arrival": "0:20"}]


@pytest.mark.parametrize(("timetable", "path", "needle"), [
    ({"patterns": [{"id": "../../x/$\\foo{$", "vehicle": "v", "route": "1", "every": "30 min", "from": "06:00",
                    "until": "07:00", "stops": _STOPS}]}, "timetable.patterns[0].id", "1-64 characters"),
    ({"patterns": [{"id": "P", "vehicle": "v", "route": "1", "every": "30 min", "from": "06:00", "until": "07:00",
                    "stops": _STOPS, "return": {"id": "$\\foo{$", "route": "2", "stops": _BACK}}]},
     "timetable.patterns[0].return.id", "1-64 characters"),
    ({"patterns": [{"id": "P" * 60, "vehicle": "v", "route": "1", "every": "30 min", "from": "06:00",
                    "until": "07:00", "stops": _STOPS}]}, "timetable.patterns[0].id", "at most 56 characters"),
    ({"services": [{"id": "a/b", "vehicle": "v", "route": "1", "stops": _STOPS}]}, "timetable.services[0].id",
     "a service id must be 1-64 characters"),
])
def test_timetable_ids_are_safe(tmp_path, timetable, path, needle):
    """A pattern id with a path separator or mathtext was a pydantic traceback when its services became runs."""
    p = _timetabled(tmp_path, timetable)
    _both(tmp_path, p, path, needle)


def test_csv_service_id_is_safe(tmp_path):
    (tmp_path / "services.csv").write_text("service_id,vehicle,route,stop,arrival,departure,min_dwell_s\n"
                                           "ok,v,1,A,,07:00,\nok,v,1,C,07:20,,30\n"
                                           "../x,v,1,A,,08:00,\n../x,v,1,C,08:20,,30\n")
    p = _timetabled(tmp_path, {"csv": "services.csv"})
    _expect(_validate(p), tmp_path / "services.csv", "row 4.service_id", "a service id must be")


# ---------------------------------------------------------------- runs that end ------------------------------------

def test_substations_limited_to_one_kilowatt(tmp_path):
    """Every substation limited to 1 kW: the train never departs; it is named as stalled, the curtailment is
    reported, the run ends, and the ledger is finite and consistent (what the auxiliaries and traction asked for,
    less what was curtailed, is what the pantograph drew)."""
    import json

    from conftest import LEVEL_LINE, SIMPLE_VEHICLE

    from railnet.engine.clock import STALL_TIME_S

    line = copy.deepcopy(LEVEL_LINE)
    line["electrical"] = {"contact_line_ohm_per_km": 0.05, "substations": [
        {"id": f"SS{k}", "km": km, "voltage_v": 3700.0, "resistance_ohm": 0.09, "max_power_w": 1000.0}
        for k, km in enumerate((1.0, 30.0, 59.0))]}
    (tmp_path / "line.yaml").write_text(yaml.safe_dump(line))
    (tmp_path / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE))
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump({"name": "weak", "topology": "line.yaml", "dt_s": 1.0,
                                 "vehicles": {"v": {"file": "vehicle.yaml"}},
                                 "runs": [{"id": "T1", "vehicle": "v", "track": "1", "depart_s": 0.0,
                                           "profile": {"kind": "timetable", "from": "A", "to": "C"}}]}))
    res = runner.invoke(app, ["run", str(p), "--out", str(tmp_path / "out"), "--no-plot", "--format", "csv"])
    assert res.exit_code == 0, res.output
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert [t["id"] for t in s["stalled_trains"]] == ["T1"] and "curtailed" in s["stalled_trains"][0]["reason"]
    assert s["trains"]["T1"]["arrival_s"] is None and s["trains"]["T1"]["distance_m"] < 1.0
    assert s["simulated_s"] <= STALL_TIME_S + 2.0 and s["end_reason"].startswith("every train arrived or stalled")
    e = s["energy_kwh"]
    assert all(math.isfinite(v) for v in e.values())
    assert s["solver"]["curtailed_steps"] > 0 and e["curtailed"] > 0
    assert e["substations"] == pytest.approx(3 * 1000.0 * s["simulated_s"] / 3.6e6, rel=0.02)  # 3 x 1 kW
    assert e["aux"] - e["curtailed"] <= e["traction"] + 1e-6  # the auxiliaries got no more than was drawn
    assert abs(e["residual"]) < 1e-6


# ---------------------------------------------------------------- output directories ------------------------------

def _tiny_run(tmp: Path, until: str) -> list[str]:
    from conftest import LEVEL_LINE, SIMPLE_VEHICLE

    (tmp / "line.yaml").write_text(yaml.safe_dump(LEVEL_LINE))
    (tmp / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE))
    p = tmp / "two.yaml"
    runs = [{"id": i, "vehicle": "v", "track": "1", "depart_s": d, "profile": {"kind": "timetable", "from": "A",
                                                                              "to": "C"}}
            for i, d in (("T1", 0.0), ("T2", 60.0))]
    p.write_text(yaml.safe_dump({"name": "two", "topology": "line.yaml", "dt_s": 1.0, "power": {"supply": "ideal"},
                                 "vehicles": {"v": {"file": "vehicle.yaml"}}, "runs": runs}))
    return ["run", str(p), "--out", str(tmp / "out"), "--no-plot", "--until", until]


def test_a_report_never_stays_beside_another_run(tmp_path):
    """`railnet report` then a new run into the same directory: the old report.html and figures went with the
    run they describe (they stayed, looking like the new run's report); a second report removes the figures of
    the first that it does not draw again (the panel of a train no longer in the run)."""
    from railnet.io.rundir import REPORT_MANIFEST, check_run_dir

    out = tmp_path / "out"
    assert runner.invoke(app, _tiny_run(tmp_path, "300")).exit_code == 0
    (out / "notes.txt").write_text("mine")
    assert runner.invoke(app, ["report", str(out)]).exit_code == 0
    assert {"report.html", "report_train_T1.png", "report_train_T2.png", REPORT_MANIFEST} <= {
        p.name for p in out.iterdir()}
    assert runner.invoke(app, _tiny_run(tmp_path, "30")).exit_code == 0  # T2 not departed by then
    left = {p.name for p in out.iterdir()}
    assert not {n for n in left if n.startswith("report") or n == REPORT_MANIFEST}, left
    assert left == set(check_run_dir(out).files) | {"notes.txt"}
    assert runner.invoke(app, ["report", str(out)]).exit_code == 0
    assert "report_train_T2.png" not in {p.name for p in out.iterdir()}
    assert runner.invoke(app, _tiny_run(tmp_path, "300")).exit_code == 0
    assert runner.invoke(app, ["report", str(out)]).exit_code == 0
    assert runner.invoke(app, _tiny_run(tmp_path, "30")[:-2] + ["--until", "30"]).exit_code == 0
    assert runner.invoke(app, ["report", str(out)]).exit_code == 0
    names = {p.name for p in out.iterdir()}
    assert "report_train_T2.png" not in names and "report_time_distance.png" not in names, names
    assert (out / "notes.txt").read_text() == "mine"


def test_a_pattern_every_second_for_a_week_is_refused_before_expansion(tmp_path):
    """576,000 services (every 1 s for 160 h) were expanded one by one until memory ran out (a SystemError
    traceback after 90 s); now the count is checked first, against the stated bound."""
    from railnet.io.loader import MAX_RUNS

    p = _timetabled(tmp_path, {"patterns": [{"id": "P", "vehicle": "v", "route": "1", "every": "1 s",
                                             "from": "00:00", "until": "160:00", "stops": _STOPS}]})
    _expect(_validate(p), p, "timetable.patterns[0].every", f"more than {MAX_RUNS:,} runs", "576,000")


# ---------------------------------------------------------------- CSV and GTFS timetables (mutation sweep) --------

DATA = Path(__file__).resolve().parent / "data"


def _feed_copy(tmp: Path, rel: str, edit) -> Path:
    """tests/hardening/data copied to ``tmp`` with one file edited (``edit``: text -> text)."""
    import shutil

    shutil.copytree(DATA, tmp / "data")
    p = tmp / "data" / rel
    p.write_text(edit(p.read_text(encoding="utf-8")), encoding="utf-8")
    return tmp / "data"


@pytest.mark.parametrize(("rel", "edit", "entry", "file", "path", "needle"), [
    # an arrival at 1e30 s was accepted as a time
    ("services.csv", lambda t: t.replace("08:40", "1e30"), "outages_csv.yaml", "services.csv", "row 4.arrival",
     "within 0 .. 604800 s"),
    ("services.csv", lambda t: t.replace("07:42,60", "07:42,1e30"), "outages_csv.yaml", "services.csv",
     "row 3.min_dwell_s", "604800"),
    # stop_sequence inf sorted last and was accepted
    ("feed/stop_times.txt", lambda t: t.replace("ARS,2", "ARS,inf"), "gtfs.yaml", "stop_times.txt",
     "row 3.stop_sequence", "non-negative integer"),
    ("feed/stop_times.txt", lambda t: t.replace("ARS,2", "ARS,3"), "gtfs.yaml", "stop_times.txt",
     "row 4.stop_sequence", "once per trip"),
    ("feed/trips.txt", lambda t: t.replace("WK,FR2", "WK,"), "gtfs.yaml", "trips.txt", "row 3.trip_id",
     "required field is empty"),
    ("feed/trips.txt", lambda t: t.replace("WK,FR2", "WK,FR1"), "gtfs.yaml", "trips.txt", "row 3.trip_id",
     "trip_id given twice (first in row 2)"),
    ("feed/calendar.txt", lambda t: t.replace("WK,1,1,", "WK,1,x,"), "gtfs.yaml", "calendar.txt", "row 2.tuesday",
     "must be 0 or 1"),
    # the mapping's mistakes were reported at every trip of stop_times.txt, not at the scenario's field
    ("gtfs.yaml", lambda t: t.replace("vehicle: etr1000", "vehicle: etr100"), "gtfs.yaml", "gtfs.yaml",
     "timetable.gtfs.vehicle", "unknown vehicle 'etr100'"),
    ("gtfs.yaml", lambda t: t.replace('"1": "2"', '"1": "9"'), "gtfs.yaml", "gtfs.yaml", "timetable.gtfs.tracks.1",
     "unknown track '9'"),
    ("gtfs.yaml", lambda t: t.replace("RMT: Roma Termini", "RMT: Roma"), "gtfs.yaml", "gtfs.yaml",
     "timetable.gtfs.stops.RMT", "no station 'Roma'"),
    ("gtfs.yaml", lambda t: t.replace("path: feed", "path: ''"), "gtfs.yaml", "gtfs.yaml", "timetable.gtfs.path",
     "not found"),
])
def test_csv_and_gtfs_cases(tmp_path, rel, edit, entry, file, path, needle):
    d = _feed_copy(tmp_path, rel, edit)
    res = _validate(d / entry)
    _expect(res, d / file, path, needle)


def test_the_mutation_sets_are_valid_as_they_are():
    for entry in ("outages_csv.yaml", "gtfs.yaml"):
        res = _validate(DATA / entry)
        assert res.exit_code == 0, res.output


# ---------------------------------------------------------------- interrupts ----------------------------------------

def test_a_signal_during_an_import_is_raised_after_it(tmp_path, monkeypatch):
    """Found by the slow kill sweep: SIGTERM arrived while matplotlib's ft2font extension initialised (Python code
    run by C module initialisation), which turned Interrupted into "ImportError: initialization failed" and a
    traceback. A signal inside an import is held and raised once the import has returned."""
    import importlib
    import signal
    import sys
    import time

    from railnet.io import signals as rundir

    (tmp_path / "slow_module_for_signal_test.py").write_text(
        "import sys\nfrom railnet.io import signals as rundir\nrundir._handler(15, sys._getframe())\nDONE = True\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(rundir, "_pending", [])
    old_alarm = signal.getsignal(signal.SIGALRM)
    try:
        mod = importlib.import_module("slow_module_for_signal_test")  # must not raise inside the import
        assert mod.DONE and rundir._pending == [signal.SIGTERM]
        with pytest.raises(rundir.Interrupted) as exc:
            time.sleep(2.0)
        assert exc.value.exit_code == 143
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_alarm)
        sys.modules.pop("slow_module_for_signal_test", None)
