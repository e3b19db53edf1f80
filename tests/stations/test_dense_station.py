"""The bundled station hour made twice as dense (issue 18): the interlocking holds trains at its entry and its
signals, the trains never share track, none passes a signal at danger."""

from __future__ import annotations

from pathlib import Path

import yaml

import railnet
from railnet.model.timetable import parse_clock

ROOT = Path(__file__).parents[2]
HOUR = ROOT / "timetables" / "firenze_station_hour.yaml"
T7 = parse_clock("07:00")


def _denser(t: str, factor: float) -> str:
    s = T7 + (parse_clock(t) - T7) * factor
    return f"{int(s) // 3600:02d}:{int(s) % 3600 // 60:02d}:{int(s) % 60:02d}"


def test_station_hour_twice_as_dense(tmp_path):
    scn = yaml.safe_load(HOUR.read_text())
    scn["topology"] = str(ROOT / "topologies" / scn["topology"])
    for sv in scn["station_services"]:
        sv["enter"] = _denser(str(sv["enter"]), 0.5)
        for st in sv.get("stops", []):
            for k in ("arrival", "departure"):
                if k in st:
                    st[k] = _denser(str(st[k]), 0.5)
    scn["until_s"] = T7 + 2700.0
    p = tmp_path / "dense_station.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    res = railnet.simulate(railnet.load_scenario(p))
    sf = res.summary["safety"]
    assert sf["signalled"] and sf["overlaps"] == 0 and sf["spads"] == 0 and sf["eoa_trips"] == 0
    assert not res.summary["stalled_trains"]
    held = res.events[res.events["event"].isin(["departure_held", "held_at_signal"])]
    assert len(held) > 0  # the denser hour does wait for the interlocking
