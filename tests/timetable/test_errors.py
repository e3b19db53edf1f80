"""Bad timetables: a clear error naming file and field (exit 2), the same from `validate` as from `run`."""

from __future__ import annotations

import pytest
from test_forms import CSV, GTFS, write_feed
from tt_helpers import service, tt  # noqa: F401
from typer.testing import CliRunner

from cli import app

runner = CliRunner()


def _both(path, tmp_path, *needles):
    """`run` and `validate` fail alike: exit 2, the needles in the message, no traceback, nothing written."""
    outs = []
    for args in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "out")]):
        r = runner.invoke(app, args)
        assert r.exit_code == 2, r.output
        assert "Traceback" not in r.output
        for n in needles:
            assert n in r.output, r.output
        outs.append(r.output)
    assert outs[0] == outs[1]
    assert not (tmp_path / "out").exists()


def _stops(**edits):
    s = [{"stop": "A", "departure": "07:00"}, {"stop": "B", "arrival": "07:10", "departure": "07:12"},
         {"stop": "C", "arrival": "07:25"}]
    for k, v in edits.items():
        j, key = k.split("_", 1)
        s[int(j[1:])][key] = v
    return s


@pytest.mark.parametrize(("stops", "needles"), [
    (_stops(s1_arrival="06:59"), ["timetable.services[0].stops[1].arrival: time goes backwards: 06:59",
                                  "departure 07:00 at 'A'"]),
    (_stops(s2_arrival="07:11"), ["timetable.services[0].stops[2].arrival: time goes backwards"]),
    (_stops(s1_departure="07:09"), ["timetable.services[0].stops[1].departure: departure 07:09 is before arrival"]),
    (_stops(s1_stop="Bee"), ["timetable.services[0].stops[1].stop: unknown stop 'Bee'", "nearest: 'B'"]),
    (_stops(s0_departure=None), ["timetable.services[0].stops[0].departure: the first stop", "needs a departure"]),
    (_stops(s1_arrival="7 o'clock"), ["timetable.services[0].stops[1].arrival", "expected a clock time"]),
    ([{"stop": "C", "departure": "07:00"}, {"stop": "A", "arrival": "07:20"}, {"stop": "B", "arrival": "07:30"}],
     ["timetable.services[0].stops[2].stop: 'B' is not beyond 'A' in running order"]),
])
def test_bad_service_times_and_stops(tt, tmp_path, stops, needles):  # noqa: F811
    stops = [{k: v for k, v in s.items() if v is not None} for s in stops]
    _both(tt.scenario({"services": [service(stops=stops, route="1" if stops[0]["stop"] != "C" else "2")]}),
          tmp_path, "scenario.yaml: ", *needles)


def test_unknown_vehicle_route_and_duplicate(tt, tmp_path):  # noqa: F811
    p = tt.scenario({"services": [service(vehicle="tram"), service("S2", route="9"), service("S2")]})
    _both(p, tmp_path, "timetable.services[0].vehicle: unknown vehicle 'tram', expected one of ['v']",
          "timetable.services[1].route: unknown route '9'", "timetable.services[2].id: duplicate service id 'S2'")


def test_bad_pattern(tt, tmp_path):  # noqa: F811
    pat = {"id": "P", "vehicle": "v", "route": "1", "every": "5 min", "from": "08:00", "until": "07:00",
           "stops": [{"stop": "A", "departure": 0}, {"stop": "C", "arrival": "0:20"}]}
    _both(tt.scenario({"patterns": [pat]}), tmp_path, "timetable.patterns[0].until: must be after from (08:00)")
    pat.update(until="09:00", every="often")
    _both(tt.scenario({"patterns": [pat]}), tmp_path, "timetable.patterns[0].every: expected a duration")
    pat.update(every="30 min", stops=[{"stop": "A", "departure": 0}, {"stop": "Cc", "arrival": "0:20"}])
    _both(tt.scenario({"patterns": [pat]}), tmp_path, "timetable.patterns[0].stops[1].stop: unknown stop 'Cc'")


def test_bad_csv_rows_name_the_csv(tt, tmp_path):  # noqa: F811
    tt.write("bad.csv", CSV.replace("T1,v,1,C,07:25,,30", "T1,v,1,C,07:05,,30").replace("T2,v,2,A", "T2,v,2,Zed"))
    _both(tt.scenario({"csv": "bad.csv"}), tmp_path, "bad.csv: row 4.arrival: time goes backwards",
          "bad.csv: row 6.stop: unknown stop on")  # the cell's text is not shown
    tt.write("bad.csv", CSV.replace("T2,v,2,A", "T2,w,2,A"))
    _both(tt.scenario({"csv": "bad.csv"}), tmp_path, "bad.csv: row 6.vehicle: differs from row ")
    tt.write("bad.csv", "service_id,vehicle,stop\nT1,v,A\n")
    _both(tt.scenario({"csv": "bad.csv"}), tmp_path, "bad.csv: header: missing column(s) ['route', 'arrival'")
    tt.write("bad.csv", CSV.replace("T1,v,1,B,07:10,07:12,30", "T1,v,1,B,7:1O,07:12,30"))
    _both(tt.scenario({"csv": "bad.csv"}), tmp_path, "bad.csv: row 3.arrival: expected a clock time")
    _both(tt.scenario({"csv": "missing.csv"}), tmp_path, "timetable.csv: timetable CSV 'missing.csv' not found")


def test_gtfs_unmatched_stop_lists_nearest(tt, tmp_path):  # noqa: F811
    write_feed(tt)
    gtfs = {"path": "feed", "date": "2026-12-15", "vehicle": "v", "tracks": {"0": "1", "1": "2"}}
    _both(tt.scenario({"gtfs": gtfs}), tmp_path, "stops.txt: row 3.stop_name: no station of this name",
          "stations: ['A', 'B', 'C']", "map the stop under timetable.gtfs.stops")
    write_feed(tt, dict(GTFS, **{"stops.txt": GTFS["stops.txt"].replace("SC,C,", "SC,c,")}), "feed3")
    _both(tt.scenario({"gtfs": dict(gtfs, path="feed3", stops={"SB": "B"})}), tmp_path,
          "stops.txt: row 4.stop_name: no station of this name on the topology; nearest: 'C'")
    gtfs.update(stops={"SB": "B"}, tracks={"0": "1"})
    _both(tt.scenario({"gtfs": gtfs}), tmp_path, "trips.txt: row 2.direction_id: no track for this trip's direction_id")
    gtfs.update(tracks={"0": "1", "1": "2"}, date="2030-01-01")
    _both(tt.scenario({"gtfs": gtfs}), tmp_path, "timetable.gtfs.date: no trip of the feed runs on 20300101")
    files = dict(GTFS)
    files["stop_times.txt"] = files["stop_times.txt"].replace("T1,07:25:00,07:25:00", "T1,06:25:00,06:25:00")
    write_feed(tt, files, "feed2")
    gtfs.update(path="feed2", date="2026-12-15")
    _both(tt.scenario({"gtfs": gtfs}), tmp_path, "stop_times.txt: row 3.arrival_time: time goes "
                                                 "backwards")
    _both(tt.scenario({"gtfs": dict(gtfs, path="nowhere")}), tmp_path, "timetable.gtfs.path: GTFS feed directory")


def test_no_runs_nor_timetable(tt, tmp_path):  # noqa: F811
    p = tt.scenario({"services": [service()]})
    text = p.read_text().split("timetable:")[0]
    p.write_text(text + "runs: []\n")
    _both(p, tmp_path, "runs: give at least one run, or a timetable")
