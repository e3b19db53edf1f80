"""The bundled Direttissima peak made denser, as a timetable study would (issue 18): with signalling on, every
headway gives delays, never two trains on one stretch of track, SPADs or stalled trains."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from test_safety import table_overlaps

import railnet

ROOT = Path(__file__).parents[2]
PEAK = ROOT / "timetables" / "direttissima_peak.yaml"
DENSE = ROOT / "timetables" / "signalling" / "direttissima_dense.yaml"


def _denser(tmp_path: Path, every_s: int) -> Path:
    scn = yaml.safe_load(PEAK.read_text())
    scn["topology"] = str(ROOT / "topologies" / "direttissima.yaml")
    pat = scn["timetable"]["patterns"][0]
    pat["every"], pat["until"] = f"{every_s} s", "08:00"
    p = tmp_path / f"peak_{every_s}.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return p


def _check(res: railnet.Results) -> dict:
    s = res.summary
    sf = s["safety"]
    assert sf["signalled"] and sf["overlaps"] == 0 and sf["spads"] == 0 and sf["eoa_trips"] == 0
    assert not s["stalled_trains"] and s["end_reason"] == "all trains arrived"
    n_rows, gap = table_overlaps(res.trains, length_m=202.0)  # the ETR 1000's length
    assert n_rows == 0 and gap > 0.0
    assert s["punctuality"]["arrivals"] == s["punctuality"]["scheduled_arrivals"]  # late, not stuck
    e = s["energy_kwh"]
    assert abs(e["residual"]) <= 1e-6 * e["substations"]
    return sf


@pytest.mark.parametrize("every_s", [180, 150, 120, 90])
def test_denser_peak_gives_delays_not_collisions(tmp_path, every_s):
    res = railnet.simulate(railnet.load_scenario(_denser(tmp_path, every_s)))
    sf = _check(res)
    stops = res.stops
    origin = stops[stops["scheduled_arrival_s"].isna()]
    held = int((origin["departure_delay_s"] > 0).sum())
    assert sf["held_departures"] == held > 0  # the line cannot take them: held at their origin
    if every_s <= 150:  # far beyond capacity: the queue at the origins grows train by train
        assert res.summary["punctuality"]["mean_delay_s"] > 300.0


def test_bundled_dense_peak_is_at_capacity():
    res = railnet.simulate(railnet.load_scenario(DENSE))
    sf = _check(res)
    ev = res.events
    held = ev[ev["event"] == "departure_held"]
    assert sf["held_departures"] == len(held) > 0
    assert set(held["train_id"].str[:3]) == {"FRR"}  # only the Roma Termini departures wait
    dep = res.stops
    delays = dep.loc[dep["scheduled_arrival_s"].isna() & dep["service_id"].str.startswith("FRR"), "departure_delay_s"]
    assert 0.0 < float(np.max(delays)) < 120.0
