"""The compiled multi-step loop (railnet.engine.stretch) gives bit-for-bit the results of the Python step.

Each case runs a scenario twice: with the compiled loop (the default where it applies) and with every tick in
the Python step (``compiled_loop_applies`` patched to refuse). Trains and substation tables, events, ledgers and
the summary must be identical, not close: the loop calls the same kernels in the same order and rolls a tick
back to the Python step wherever a status change needs Python.
"""

from __future__ import annotations

import json

import loop_runs
import pytest

import railnet
import railnet.engine.core as core
from railnet import paths
from railnet.engine import stretch
from railnet.signalling import compiled as sigc

TIMING_KEYS = {"wall_s", "real_time_factor"}


def _run(monkeypatch, name: str, compiled: bool, **kw):
    return loop_runs.run(monkeypatch, railnet.load_scenario(paths.timetables_dir() / name), compiled,
                         signalling=False, **kw)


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


def test_compiled_loop_used_with_storage_devices(monkeypatch):
    """Storage devices have a compiled form (railnet.power.storage_laws): their runs use the loop
    (test_compiled_storage.py compares them with the Python step)."""
    res, ticks = _run(monkeypatch, "thesis/e464_oneway_sim1.yaml", True, until_s=60.0)
    assert ticks > 0.9 * res.summary["steps"]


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


# -- signalling in the compiled loop (railnet.signalling.compiled) ------------------------------------------------


def _both(monkeypatch, path, **kw):
    """The same signalling scenario with every tick in the Python step and with the compiled loop; returns
    (python, compiled, the loop's runner)."""
    runners = []
    init = stretch.StretchRunner.__init__

    def keep(self, eng):
        init(self, eng)
        runners.append(self)

    monkeypatch.setattr(core, "compiled_loop_applies", lambda eng: False)
    py = railnet.simulate(railnet.load_scenario(path), **kw)
    monkeypatch.undo()
    monkeypatch.setattr(stretch.StretchRunner, "__init__", keep)
    cl = railnet.simulate(railnet.load_scenario(path), **kw)
    monkeypatch.undo()
    assert len(runners) == 1
    return py, cl, runners[0]


def _assert_same(py, cl, runner, *events: str) -> None:
    assert cl.trains.equals(py.trains)
    assert (cl.substations is None) == (py.substations is None)
    if py.substations is not None:
        assert cl.substations.equals(py.substations)
    assert cl.events.equals(py.events)
    assert _summary(cl) == _summary(py)
    for name in events:  # the case does exercise what it is about
        assert (py.events["event"] == name).any(), name
    # most ticks ran in the loop: the Python step took only status changes, stops and the signalling's exits
    python_ticks = int(runner.exits.sum()) - runner.rebuilt
    assert python_ticks < 0.2 * cl.summary["steps"]


def _signalled_line(system: str, **track_extra) -> dict:
    from conftest import LEVEL_LINE

    line = {**LEVEL_LINE, "speed_limits": [[0.0, 160.0]]}
    line["signalling"] = {"tracks": [{
        "track": "1", "direction": "increasing", "sections": [{"from_km": 0.0, "to_km": 60.0, "system": system}],
        "block_spacing": {"from_km": 0.5, "to_km": 59.5, "length_m": 1500.0}, **track_extra}]}
    return line


def test_compiled_signalling_same_as_python_step_on_the_direttissima(monkeypatch):
    """Two ETR 1000 under the Direttissima's 3-aspect blocks and ETCS L2 on the DC network; a temporary speed
    restriction starts at 1420 s (a stretch ends there: the MRSPs are rebuilt in Python)."""
    path = paths.timetables_dir() / "signalling" / "direttissima_headway.yaml"
    py, cl, r = _both(monkeypatch, path, until_s=1800.0)
    _assert_same(py, cl, r, "signal_aspect", "zone", "status")
    assert r.exits[stretch.X_BASE + sigc.X_TSR] >= 1
    assert r.rebuilt >= 1  # EOA tables built in Python, the tick then run in the loop


@pytest.mark.parametrize("system", ["etcs_l2", "etcs_l3", "conventional"])
def test_compiled_signalling_same_as_python_step_behind_a_dwelling_leader(monkeypatch, files, system):
    """The follower departs held, then follows the leader block by block (L2, conventional) or behind its tail
    (moving block); the leader dwells at B."""
    from conftest import timetable_run

    runs = [timetable_run("lead", stops=[{"station": "B", "dwell_s": 240.0}], depart_s=0.0),
            timetable_run("follow", depart_s=5.0)]
    path = files.scenario(runs, line=_signalled_line(system), signalling={"enabled": True}, dt_s=1.0)
    py, cl, r = _both(monkeypatch, path)
    _assert_same(py, cl, r, "signal_aspect" if system != "etcs_l3" else "status", "departure_held")


def test_compiled_signalling_same_as_python_step_at_a_red_signal(monkeypatch, files):
    """A signal held at red for 900 s: a late driver gets an emergency brake intervention, stands, restarts."""
    from conftest import SIMPLE_VEHICLE, timetable_run

    sig = {"enabled": True, "driver": {"late": True, "reaction_s": 6.0}, "service_brake_command": False,
           "constraints": [{"kind": "red_signal", "signal": "1/+/B008", "from_s": 0.0, "until_s": 900.0}]}
    path = files.scenario([timetable_run()], line=_signalled_line("etcs_l2"),
                          vehicle={**SIMPLE_VEHICLE, "max_speed_kmh": 160.0}, signalling=sig, dt_s=1.0)
    py, cl, r = _both(monkeypatch, path)
    _assert_same(py, cl, r, "emergency_brake", "release", "signal_aspect")


def test_compiled_signalling_same_as_python_step_after_a_service_intervention(monkeypatch, files):
    """A late driver meets a speed restriction: a service brake intervention, its release, then the driver's own
    braking and ramped traction below the permitted speed less his release margin."""
    from test_signalling_engine import restriction_ahead

    py, cl, r = _both(monkeypatch, restriction_ahead(files, late=True))
    _assert_same(py, cl, r, "service_brake", "release")


def test_compiled_signalling_same_as_python_step_with_emergency_stops(monkeypatch, files):
    """An unconditional emergency stop for one train and a conditional one (at a location) for the other, then
    supervised station stops."""
    from conftest import timetable_run

    runs = [timetable_run("T1", stops=[{"station": "B", "dwell_s": 60.0}]), timetable_run("T2", depart_s=200.0)]
    sig = {"enabled": True, "supervision": {"supervise_stops": True},
           "constraints": [{"kind": "emergency_stop", "trains": ["T1"], "from_s": 150.0, "until_s": 300.0},
                           {"kind": "emergency_stop", "track": "1", "km": 12.0, "trains": ["T2"], "from_s": 250.0,
                            "until_s": 700.0}]}
    path = files.scenario(runs, line=_signalled_line("etcs_l2"), signalling=sig, dt_s=1.0)
    py, cl, r = _both(monkeypatch, path)
    _assert_same(py, cl, r, "emergency_brake", "release")
    assert r.exits[stretch.X_BASE + sigc.X_STOP] >= 1


def test_compiled_signalling_same_as_python_step_without_a_block_system(monkeypatch, files):
    """Signalling on a line without blocks: ETCS supervises the speed profile only (no EOA)."""
    from conftest import LEVEL_LINE, timetable_run

    line = {**LEVEL_LINE, "speed_limits": [[0.0, 160.0], [30.0, 100.0], [35.0, 160.0]]}
    path = files.scenario([timetable_run(stops=[{"station": "B", "dwell_s": 60.0}])], line=line,
                          signalling={"enabled": True}, dt_s=1.0)
    py, cl, r = _both(monkeypatch, path)
    assert not r.has_blocks
    _assert_same(py, cl, r, "zone", "status")


def test_compiled_signalling_same_as_python_step_after_a_spad(monkeypatch, files):
    """Conventional blocks: a signal turns red just before the train reaches it; the train passes it at red (a
    SPAD, emergency brake) and restarts once it clears."""
    from conftest import timetable_run

    runs = [timetable_run()]
    line = _signalled_line("conventional")
    free = railnet.simulate(railnet.load_scenario(files.scenario(runs, line=line, signalling={"enabled": True},
                                                                 dt_s=1.0)), until_s=900.0)
    tr = free.trains
    signal_m = 500.0 + 8 * 1500.0
    t_near = float(tr[tr["position_m"] >= signal_m - 80.0]["t_s"].min())
    sig = {"enabled": True, "constraints": [{"kind": "red_signal", "signal": "1/+/B008", "from_s": t_near,
                                             "until_s": t_near + 300.0}]}
    path = files.scenario(runs, line=line, signalling=sig, dt_s=1.0)
    py, cl, r = _both(monkeypatch, path)
    _assert_same(py, cl, r, "signal_spad", "emergency_brake")
