"""The CSV form and a GTFS feed give the same runs as the hand-written YAML timetable."""

from __future__ import annotations

from tt_helpers import tt  # noqa: F401

from railnet.scenario import load_scenario

# the hand-written timetable: what the CSV and the GTFS feed below describe
YAML_SERVICES = [
    {"id": "T1", "vehicle": "v", "route": "1", "stops": [
        {"stop": "A", "departure": "07:00"},
        {"stop": "B", "arrival": "07:10", "departure": "07:12", "min_dwell_s": 30},
        {"stop": "C", "arrival": "07:25", "min_dwell_s": 30}]},
    {"id": "T2", "vehicle": "v", "route": "2", "stops": [
        {"stop": "C", "departure": "07:05", "min_dwell_s": 30},
        {"stop": "A", "arrival": "07:30", "min_dwell_s": 30}]},
    {"id": "T4", "vehicle": "v", "route": "1", "stops": [
        {"stop": "A", "departure": "25:00:00", "min_dwell_s": 30},
        {"stop": "B", "arrival": "25:09:30", "departure": "25:11:00", "min_dwell_s": 30},
        {"stop": "C", "arrival": "25:26:00", "min_dwell_s": 30}]},
]

CSV = """service_id,vehicle,route,stop,arrival,departure,min_dwell_s
T1,v,1,A,,07:00,
T1,v,1,B,07:10,07:12,30
T1,v,1,C,07:25,,30
T2,v,2,C,,25500,30
T2,v,2,A,07:30:00,,30
T4,v,1,A,,25:00:00,30
T4,v,1,B,25:09:30,25:11:00,30
T4,v,1,C,25:26,,30
"""

GTFS = {
    "stops.txt": "stop_id,stop_name,stop_lat,stop_lon\nSA,A,0,0\nSB,Bee Station,0,0\nSC,C,0,0\n",
    "routes.txt": "route_id,route_short_name,route_type\nR,Reg,2\n",
    # WK runs on weekdays, WE at weekends; X is added on the date, T5's service is removed on it
    "trips.txt": "route_id,service_id,trip_id,direction_id\nR,WK,T2,1\nR,WK,T1,0\nR,WE,T3,0\nR,X,T4,0\nR,GONE,T5,0\n",
    "stop_times.txt": (
        "trip_id,arrival_time,departure_time,stop_id,stop_sequence\n"
        "T1,07:00:00,07:00:00,SA,1\nT1,07:25:00,07:25:00,SC,3\nT1,07:10:00,07:12:00,SB,2\n"
        "T2,07:05:00,07:05:00,SC,1\nT2,07:30:00,07:30:00,SA,2\n"
        "T3,09:00:00,09:00:00,SA,1\nT3,09:30:00,09:30:00,SC,2\n"
        "T4,25:00:00,25:00:00,SA,1\nT4,25:09:30,25:11:00,SB,2\nT4,25:26:00,25:26:00,SC,3\n"
        "T5,10:00:00,10:00:00,SA,1\nT5,10:30:00,10:30:00,SC,2\n"),
    "calendar.txt": ("service_id,monday,tuesday,wednesday,thursday,friday,saturday,sunday,start_date,end_date\n"
                     "WK,1,1,1,1,1,0,0,20260101,20261231\nWE,0,0,0,0,0,1,1,20260101,20261231\n"
                     "GONE,1,1,1,1,1,1,1,20260101,20261231\n"),
    "calendar_dates.txt": "service_id,date,exception_type\nX,20261215,1\nGONE,20261215,2\n",
}


def write_feed(tt, files=GTFS, folder="feed"):  # noqa: F811
    for name, text in files.items():
        tt.write(f"{folder}/{name}", text)


def _runs(path):
    return [r.model_dump() for r in load_scenario(path).spec.runs]


def test_csv_gives_the_yaml_runs(tt):  # noqa: F811
    want = _runs(tt.scenario({"services": YAML_SERVICES}, name="yaml.yaml"))
    tt.write("services.csv", CSV)
    got = _runs(tt.scenario({"csv": "services.csv"}, name="csv.yaml"))
    assert got == want
    assert [r["id"] for r in got] == ["T1", "T2", "T4"]
    assert got[0]["profile"]["stops"][0]["departure_s"] == 7 * 3600 + 12 * 60


def test_gtfs_gives_the_yaml_runs(tt):  # noqa: F811
    """Tuesday 2026-12-15: weekday trips, plus one added and minus one removed by calendar_dates."""
    want = _runs(tt.scenario({"services": YAML_SERVICES}, name="yaml.yaml"))
    write_feed(tt)
    gtfs = {"path": "feed", "date": "2026-12-15", "vehicle": "v", "tracks": {"0": "1", "1": "2"},
            "stops": {"Bee Station": "B"}}
    got = _runs(tt.scenario({"gtfs": gtfs}, name="gtfs.yaml"))
    assert got == want


def test_gtfs_weekend_date(tt):  # noqa: F811
    write_feed(tt)
    gtfs = {"path": "feed", "date": "20261219", "vehicle": "v", "tracks": {"0": "1", "1": "2"},
            "stops": {"SB": "B"}}
    runs = _runs(tt.scenario({"gtfs": gtfs}))
    assert [r["id"] for r in runs] == ["T3", "T5"]


def test_runs_and_timetable_together(tt):  # noqa: F811
    run = {"id": "old", "vehicle": "v", "track": "1", "depart_s": "06:30",
           "profile": {"kind": "timetable", "from": "A", "to": "C"}}
    runs = _runs(tt.scenario({"services": YAML_SERVICES[:1]}, runs=[run]))
    assert [r["id"] for r in runs] == ["old", "T1"]
    assert runs[0]["depart_s"] == 6.5 * 3600 and runs[0]["profile"]["arrival_s"] is None
