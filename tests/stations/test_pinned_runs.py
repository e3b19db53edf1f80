"""Station runs give what they gave before the station area became a component of the one engine (pinned by
tests/stations/pinned_runs.py on the code before): the summary's numbers to 1e-9 relative, stops, events,
energy and occupancy tables equal (their numbers to 1e-9 relative)."""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

import pytest

from tests.stations.pinned_runs import PINNED, _cases, outputs

REL = 1e-9


def _diff(a: Any, b: Any, path: str, out: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'pinned' if k in a else 'new'}")
            else:
                _diff(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} entries pinned, {len(b)} now")
        for i, (x, y) in enumerate(zip(a, b, strict=False)):  # a length change is reported above
            _diff(x, y, f"{path}[{i}]", out)
    elif isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        if not math.isclose(a, b, rel_tol=REL, abs_tol=1e-12):
            out.append(f"{path}: pinned {a!r}, now {b!r}")
    elif a != b:
        out.append(f"{path}: pinned {a!r}, now {b!r}")


def test_the_differ_sees_a_change():
    out: list[str] = []
    _diff({"e": [1.0, {"x": "a"}]}, {"e": [1.0 + 1e-8, {"x": "b"}]}, "", out)
    assert len(out) == 2


@pytest.mark.parametrize("name", ["firenze_station_hour", "services_ideal", "services_network", "from_the_line",
                                  "onto_the_line", pytest.param("deadlock", marks=pytest.mark.slow)])
def test_station_run_as_pinned(name):
    pinned = json.loads(PINNED.read_text())[name]
    with tempfile.TemporaryDirectory() as tmp:
        path, overrides = _cases(Path(tmp))[name]
        now = outputs(path, overrides)
    out: list[str] = []
    _diff(pinned, now, name, out)
    assert out == [], "\n".join(out[:40])
