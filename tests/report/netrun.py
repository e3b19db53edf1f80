"""A small two-train run with a battery on a four-substation line (helpers; the fixture is in conftest.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import SIMPLE_VEHICLE

NET_LINE: dict[str, Any] = {
    "name": "net4",
    "length_km": 36.0,
    "tracks": [{"id": "1"}, {"id": "2", "direction": "decreasing"}],
    "stations": [{"name": "A", "km": 1.0}, {"name": "B", "km": 17.0}, {"name": "C", "km": 34.0}],
    "electrical": {
        "contact_line_ohm_per_km": 0.05,
        "substations": [{"id": f"S{i}", "km": 12.0 * i, "voltage_v": 3700.0, "resistance_ohm": 0.09}
                        for i in range(4)],
    },
}


def net_scenario(root: Path, run_ids: tuple[str, ...] = ("T1", "T2"), storage: bool = True,
                 line: dict[str, Any] | None = None, **extra: Any) -> Path:
    """Scenario file: trains A -> C on track 1, 90 s apart, with a battery at S1 when ``storage``."""
    (root / "line.yaml").write_text(yaml.safe_dump(line or NET_LINE, sort_keys=False))
    (root / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE, sort_keys=False))
    runs = [{"id": rid, "vehicle": "v", "track": "1", "depart_s": 90.0 * k,
             "profile": {"kind": "timetable", "from": "A", "to": "C", "stops": []}}
            for k, rid in enumerate(run_ids)]
    scn: dict[str, Any] = {"name": "net-test", "topology": "line.yaml", "dt_s": 1.0,
                           "vehicles": {"v": {"file": "vehicle.yaml"}}, "runs": runs, **extra}
    if storage:
        scn["storage"] = [{"id": "B1", "substation": "S1", "battery": {"soc_initial": 0.5}}]
    p = root / "scenario.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return p


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Output directory of the two-train battery run (CSV tables)."""
    import railnet

    root = tmp_path_factory.mktemp("netrun")
    res = railnet.simulate(railnet.load_scenario(net_scenario(root)))
    out = root / "out"
    res.write(out, "csv")
    return out
