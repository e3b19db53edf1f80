"""The compiled multi-step loop (railnet.engine.stretch) gives bit-for-bit the results of the Python step.

Each case runs a scenario twice: with the compiled loop (the default where it applies) and with every tick in
the Python step (``compiled_loop_applies`` patched to refuse). Trains and substation tables, events, ledgers and
the summary must be identical, not close: the loop calls the same kernels in the same order and rolls a tick
back to the Python step wherever a status change needs Python.
"""

from __future__ import annotations

import json

import pytest

import railnet
import railnet.engine.core as core
from railnet import paths
from railnet.engine import stretch

TIMING_KEYS = {"wall_s", "real_time_factor"}


def _run(monkeypatch, name: str, compiled: bool, **kw):
    ticks = [0]
    if compiled:
        call = stretch.StretchRunner.__call__

        def counting(self, tick, limit):
            done, python_next = call(self, tick, limit)
            ticks[0] += done
            return done, python_next

        monkeypatch.setattr(stretch.StretchRunner, "__call__", counting)
    else:
        monkeypatch.setattr(core, "compiled_loop_applies", lambda eng: False)
    res = railnet.simulate(railnet.load_scenario(paths.timetables_dir() / name), signalling=False, **kw)
    monkeypatch.undo()
    return res, ticks[0]


def _summary(res) -> str:
    s = {k: v for k, v in res.summary.items() if k not in TIMING_KEYS}
    return json.dumps(s, sort_keys=True, default=str)


@pytest.mark.parametrize("name, kw", [
    ("single/e464_rimini_bologna.yaml", {}),  # stops, dwells, departures, braking points, network
    ("single/e464_rimini_bologna.yaml", {"supply": "ideal"}),
    ("single/etr1000_direttissima.yaml", {"until_s": 600.0}),
])
def test_compiled_loop_same_as_python_step(monkeypatch, name, kw):
    py, _ = _run(monkeypatch, name, False, **kw)
    cl, ticks = _run(monkeypatch, name, True, **kw)
    assert ticks > 0.9 * cl.summary["steps"]  # the loop ran nearly every tick
    assert cl.trains.equals(py.trains)
    assert (cl.substations is None) == (py.substations is None)
    if py.substations is not None:
        assert cl.substations.equals(py.substations)
    assert len(py.events) >= 1
    assert cl.events.equals(py.events)
    assert _summary(cl) == _summary(py)


def test_compiled_loop_flushes_full_blocks_like_the_python_step(monkeypatch):
    """Small chunks: the trains and substation blocks fill many times inside stretches."""
    from railnet.io.tables import TableStore

    name = "single/e464_rimini_bologna.yaml"
    py, _ = _run(monkeypatch, name, False, tables=TableStore(chunk_rows=37), until_s=900.0)
    cl, ticks = _run(monkeypatch, name, True, tables=TableStore(chunk_rows=37), until_s=900.0)
    assert ticks > 0.9 * cl.summary["steps"]
    assert cl.trains.equals(py.trains)
    assert cl.substations.equals(py.substations)
    assert _summary(cl) == _summary(py)


def test_compiled_loop_not_used_where_the_step_needs_python(monkeypatch):
    """Storage devices (a Python bank) keep the Python step for every tick."""
    _, ticks = _run(monkeypatch, "thesis/e464_oneway_sim1.yaml", True, until_s=60.0)
    assert ticks == 0


def test_compiled_loop_with_a_substation_outage_same_as_python_step(monkeypatch, tmp_path):
    """An outage starts and ends as simpy events: a stretch ends before each, and the loop sees the new mask."""
    from tiny_line import scenario

    path = scenario(tmp_path, [{"substation": "SB", "from_s": 60, "to_s": 180}])
    results = []
    for compiled in (False, True):
        if not compiled:
            monkeypatch.setattr(core, "compiled_loop_applies", lambda eng: False)
        results.append(railnet.simulate(railnet.load_scenario(path), until_s=300.0))
        monkeypatch.undo()
    py, cl = results
    assert cl.trains.equals(py.trains)
    assert cl.substations.equals(py.substations)
    assert _summary(cl) == _summary(py)
