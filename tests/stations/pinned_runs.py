"""Station runs pinned before the station area became a component of the one engine (issue 19 item 2): the
bundled station hour and the station tests' scenarios (ideal supply, the network, onto and off the line, a
deadlock). ``python -m tests.stations.pinned_runs`` rewrites tests/stations/data/pinned_runs.json; the test
(test_pinned_runs.py) runs them again and compares: energies to 1e-9 relative, stops, events and occupancy
tables equal."""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
PINNED = Path(__file__).parent / "data" / "pinned_runs.json"


def _cases(tmp: Path) -> dict[str, tuple[Path, dict[str, Any]]]:
    from tests.stations.test_station_run import EXIT_SERVICES, deadlock_file, scenario

    def at(name: str) -> Path:
        d = tmp / name
        d.mkdir(parents=True, exist_ok=True)
        return d

    line = [{"id": "R1", "vehicle": "e464", "enter": 0, "enter_from_km": 6.0,
             "itinerary": {"signals": ["EE", "X3W"]}, "end_platform": "3"},
            {"id": "R2", "vehicle": "e464", "enter": 10, "enter_from_km": 7.0,
             "itinerary": {"signals": ["EE", "X6W"]}, "end_platform": "6"}]
    return {
        "firenze_station_hour": (ROOT / "timetables" / "firenze_station_hour.yaml", {}),
        "services_ideal": (scenario(at("a")), {"supply": "ideal"}),
        "services_network": (scenario(at("b")), {}),
        "from_the_line": (scenario(at("c"), line, until_s=1500), {"supply": "auto"}),
        "onto_the_line": (scenario(at("d"), EXIT_SERVICES, until_s=2000), {"supply": "auto"}),
        "deadlock": (deadlock_file(at("e")), {}),
    }


def _frame(df: pd.DataFrame) -> list[list[Any]]:
    out = []
    for row in df.itertuples(index=False):
        out.append([None if isinstance(x, float) and not np.isfinite(x) else
                    (float(x) if isinstance(x, (float, np.floating)) else
                     int(x) if isinstance(x, (int, np.integer)) and not isinstance(x, bool) else
                     None if x is None or (not isinstance(x, str) and pd.isna(x)) else str(x)) for x in row])
    return out


def outputs(path: Path, overrides: dict[str, Any]) -> dict[str, Any]:
    """What is compared of one run: the summary (but its wall time), energy, stops, events, occupancy tables."""
    from railnet import load_scenario, simulate

    res = simulate(load_scenario(path), **overrides)
    summary = {k: v for k, v in res.summary.items() if k not in ("wall_s", "real_time_factor")}
    out = {"summary": summary, "events": _frame(res.events), "stops": _frame(res.stops),
           "energy": _frame(res.energy)}
    for name in ("route_occupancy", "section_occupancy", "platform_occupancy"):
        out[name] = _frame(res.table(name))
    return json.loads(json.dumps(out, default=float))


def run_all() -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        return {name: outputs(p, o) for name, (p, o) in _cases(Path(tmp)).items()}


if __name__ == "__main__":
    PINNED.write_text(json.dumps(run_all(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {PINNED}", file=sys.stderr)
