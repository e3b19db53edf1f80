"""Timetable test helpers: a scenario on the level test line with a ``timetable:`` block instead of runs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import LEVEL_LINE, SIMPLE_VEHICLE


class TimetableFiles:
    """Writes the level line, the simple vehicle and a timetabled scenario into a directory."""

    def __init__(self, root: Path):
        self.root = root

    def write(self, name: str, data: Any) -> Path:
        p = self.root / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
        return p

    def scenario(self, timetable: dict[str, Any], name: str = "scenario.yaml", **extra: Any) -> Path:
        self.write("line.yaml", LEVEL_LINE)
        self.write("vehicle.yaml", SIMPLE_VEHICLE)
        scn = {"name": "tt", "topology": "line.yaml", "dt_s": 1.0, "power": {"supply": "ideal"},
               "vehicles": {"v": {"file": "vehicle.yaml"}}, "timetable": timetable, **extra}
        return self.write(name, scn)


@pytest.fixture
def tt(tmp_path: Path) -> TimetableFiles:
    return TimetableFiles(tmp_path)


def service(sid: str = "S1", stops: list[dict[str, Any]] | None = None, route: str = "1", **kw: Any) -> dict[str, Any]:
    """A service A 07:00 -> B 07:07/07:08 -> C 07:16:30 on track 1 unless told otherwise.

    About 6 % over the simple vehicle's minimum running times (395 s A -> B, 482 s B -> C).
    """
    return {"id": sid, "vehicle": "v", "route": route, "stops": stops or [
        {"stop": "A", "departure": "07:00"},
        {"stop": "B", "arrival": "07:07", "departure": "07:08", "min_dwell_s": 30},
        {"stop": "C", "arrival": "07:16:30"}], **kw}
