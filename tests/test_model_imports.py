"""railnet.model is a leaf: the input model imports no runtime package (physics, power, signalling, engine,
driving) and no file reader, so reading and checking input files (railnet.io.loader) never loads numba, simpy or
the engine. The import rules as a graph: tests/test_import_graph.py."""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import railnet.model

RUNTIME = ("railnet.physics", "railnet.power", "railnet.signalling", "railnet.engine", "railnet.driving",
           "railnet.scenario", "numba", "simpy")
ALLOWED = ("railnet", "railnet._numba_cache", "railnet.errors", "railnet.units", "railnet.paths")


def _imported_by(code: str) -> list[str]:
    """railnet and runtime modules in sys.modules after running ``code`` in a fresh interpreter."""
    probe = code + "\nimport json, sys\nprint(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in " \
                   "('railnet', 'numba', 'simpy'))))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).parents[1])
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_importing_every_model_module_loads_no_runtime_package():
    names = [f"railnet.model.{m.name}" for m in pkgutil.iter_modules(railnet.model.__path__)]
    assert "railnet.model.trackgraph_checks" in names and "railnet.model.signalling" in names
    mods = _imported_by("\n".join(f"import {n}" for n in names))
    assert set(names) <= set(mods)  # the probe saw them
    runtime = [m for m in mods if m.startswith(RUNTIME)]
    assert runtime == [], f"railnet.model imported runtime modules: {runtime}"
    others = [m for m in mods if not m.startswith("railnet.model") and m not in ALLOWED]
    assert others == [], f"railnet.model imported {others}"


def test_reading_a_scenario_loads_no_runtime_package():
    # the whole input check of a bundled timetable (topology, vehicles, services, signalling options)
    mods = _imported_by("from railnet.io.loader import read_scenario\n"
                        "s = read_scenario('timetables/direttissima_peak.yaml')\n"
                        "assert len(s.spec.runs) == 72 and s.spec.signalling.enabled")
    assert [m for m in mods if m.startswith(RUNTIME)] == []


def test_the_runtime_is_imported_when_asked_for():
    mods = _imported_by("import railnet\nrailnet.load_scenario")
    assert "railnet.scenario" in mods and "railnet.physics.vehicle" in mods
