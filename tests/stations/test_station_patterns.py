"""Periodic station services (``timetable.patterns`` with itineraries): a pattern form gives the same scenario as
its services written out, turn-backs pair repetition by repetition, and bad patterns are clear errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from railnet import load_scenario, simulate

from .test_station_run import ROOT

PATTERNS = [
    {"id": "FR", "vehicle": "e464", "itinerary": {"signals": ["EE", "X4W", "BW"]}, "every": "10 min",
     "from": "07:00", "until": "07:30",
     "stops": [{"stop": "East2", "departure": 0},
               {"stop": "Firenze", "platform": "4", "arrival": "0:03", "departure": "0:05", "min_dwell_s": 60},
               {"stop": "West2"}]},
    {"id": "R", "vehicle": "e464", "itinerary": {"signals": ["EE", "X3W"]}, "every": "20 min", "from": "07:00",
     "until": "07:40", "stops": [{"stop": "East2", "departure": 30}, {"stop": "Firenze", "platform": "3",
                                                                       "arrival": "0:04"}]},
    {"id": "RR", "vehicle": "e464", "itinerary": {"signals": ["X3E", "BE"]}, "every": "20 min", "from": "07:00",
     "until": "07:40", "formed_by": "R",
     "stops": [{"stop": "Firenze", "platform": "3", "departure": "0:12"}, {"stop": "East1"}]},
]
H = 7 * 3600
WRITTEN_OUT = (
    [{"id": f"FR_07{m:02d}", "vehicle": "e464", "enter": H + 60 * m, "itinerary": {"signals": ["EE", "X4W", "BW"]},
      "stops": [{"platform": "4", "arrival": H + 60 * m + 180, "departure": H + 60 * m + 300, "min_dwell_s": 60}]}
     for m in (0, 10, 20)]
    + [{"id": f"R_07{m:02d}30", "vehicle": "e464", "enter": H + 60 * m + 30, "itinerary": {"signals": ["EE", "X3W"]},
        "end_platform": "3", "arrival": H + 60 * m + 240} for m in (0, 20)]
    + [{"id": f"RR_07{m + 12:02d}", "vehicle": "e464", "formed_by": f"R_07{m:02d}30", "start_platform": "3",
        "enter": H + 60 * (m + 12), "itinerary": {"signals": ["X3E", "BE"]}} for m in (0, 20)])


def _file(tmp_path: Path, name: str, **body) -> Path:
    doc = {"name": "patterns", "topology": str(ROOT / "topologies" / "firenze_station.yaml"), "station": "Firenze",
           "dt_s": 0.5, "vehicles": {"e464": "e464_5vivalto.yaml"}, "interlocking": {"terminal_hold_s": 300}, **body}
    f = tmp_path / name
    f.write_text(yaml.safe_dump(doc, sort_keys=False))
    return f


def test_patterns_are_their_services_written_out(tmp_path):
    pat = load_scenario(_file(tmp_path, "pat.yaml", timetable={"patterns": PATTERNS}))
    out = load_scenario(_file(tmp_path, "out.yaml", station_services=WRITTEN_OUT))
    assert [s.model_dump() for s in pat.station.file.station_services] == \
        [s.model_dump() for s in out.station.file.station_services]
    a, b = simulate(pat, supply="ideal"), simulate(out, supply="ideal")
    assert a.trains.equals(b.trains) and a.route_occupancy.equals(b.route_occupancy)
    assert a.summary["end_reason"] == "all trains arrived" and not a.summary["stalled_trains"]
    occ = a.route_occupancy
    entry = occ[(occ.train_id == "RR_0732") & occ.route.str.startswith("entry")].iloc[0]
    assert entry.sections == "P3"  # the second turn-back takes over the second terminating train's platform


def test_patterns_and_services_together(tmp_path):
    extra = {"id": "X1", "vehicle": "e464", "itinerary": {"signals": ["EE", "X4W", "BW"]},
             "stops": [{"stop": "East2", "departure": "07:45"}, {"stop": "West2"}]}
    scn = load_scenario(_file(tmp_path, "mix.yaml", timetable={"services": [extra], "patterns": PATTERNS[:1]}))
    assert [s.id for s in scn.station.file.station_services] == ["X1", "FR_0700", "FR_0710", "FR_0720"]


@pytest.mark.parametrize("edit, path, words", [
    (lambda p: p[2].update(formed_by="Q"), "timetable.patterns[2].formed_by", "must name another pattern"),
    (lambda p: p[2].update(until="08:00"), "timetable.patterns[2].formed_by", "has 2 services, this one 3"),
    (lambda p: p[0].update(id="R", itinerary={"signals": ["EE", "X3W"]}, every="20 min", until="07:40",
                           stops=[{"stop": "East2", "departure": 30},
                                  {"stop": "Firenze", "platform": "3", "arrival": "0:04"}]),
     "timetable.patterns[1].id", "duplicate service id 'R_070030'"),
    (lambda p: p[0].update(every="1 s", until="168:00"), "timetable.patterns", "more than 10,000"),
    (lambda p: (p[0].update(**{"from": "167:30", "until": "168:00"}),
                p[0]["stops"][1].update(arrival="0:40", departure="0:45")),
     "timetable.patterns[0].stops[1].arrival", "within 0"),
    (lambda p: p[0]["stops"][1].update(platform="4 west"), "timetable.patterns[0].stops[1].platform", ""),
    (lambda p: p[1]["stops"][0].update(stop="Nowhere"), "timetable.patterns[1].stops[0].stop", "boundary"),
    (lambda p: p[0].update(until="06:00"), "timetable.patterns[0]", "until: must be after from"),
])
def test_pattern_errors_exit_2(tmp_path, edit, path, words):
    import copy

    p = copy.deepcopy(PATTERNS)
    edit(p)
    f = _file(tmp_path, "bad.yaml", timetable={"patterns": p})
    r = subprocess.run([sys.executable, "-m", "cli", "validate", str(f)], capture_output=True, text=True, cwd=ROOT)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out
    assert f"{f}: {path}" in out and words in out, out
    assert "Traceback" not in out
