"""Station runs in the compiled multi-step loop give bit-for-bit the results of the Python step.

Between two pieces of interlocking work (a route request or release point reached, a route's signal clearing, a
train starting or stopping at a red signal, a train entering or leaving, the deadlock check) the loop runs the
ticks with the interlocking's last authorities held (railnet.signalling.authority); the trains' placement on the
station's contact lines is the same compiled map in both. Each case runs twice: the compiled loop (the default)
and every tick in the Python step (``compiled_loop_applies`` patched to refuse); every table, the events and the
summary must be identical, not close.
"""

from __future__ import annotations

import json

import pytest
import yaml

import railnet.engine.core as core
from railnet import load_scenario, paths, simulate
from railnet.engine import stretch
from railnet.engine.step import Stepper

from .test_station_run import SERVICES, scenario

TIMING_KEYS = {"wall_s", "real_time_factor"}
TABLES = ("trains", "substations", "events", "stops", "route_occupancy", "section_occupancy", "platform_occupancy")


def _run(monkeypatch, path, compiled: bool, **kw):
    """The run, with how many ticks the compiled loop and the Python step ran."""
    ticks = [0, 0]
    call, step = stretch.StretchRunner.__call__, Stepper.step

    def counting(self, tick, limit):
        done, python_next = call(self, tick, limit)
        ticks[0] += done
        return done, python_next

    def counting_step(self, t0):
        ticks[1] += 1
        return step(self, t0)

    monkeypatch.setattr(stretch.StretchRunner, "__call__", counting)
    monkeypatch.setattr(Stepper, "step", counting_step)
    if not compiled:
        monkeypatch.setattr(core, "compiled_loop_applies", lambda eng: False)
    res = simulate(load_scenario(path), **kw)
    monkeypatch.undo()
    return res, ticks


def _summary(res) -> str:
    return json.dumps({k: v for k, v in res.summary.items() if k not in TIMING_KEYS}, sort_keys=True, default=str)


def _same(monkeypatch, path, min_share: float, **kw):
    py, (none, _) = _run(monkeypatch, path, False, **kw)
    cl, (loop, python) = _run(monkeypatch, path, True, **kw)
    assert none == 0
    assert loop >= min_share * (loop + python), (loop, python)  # the loop ran most ticks with trains
    for name in TABLES:
        a, b = getattr(py, name), getattr(cl, name)
        assert (a is None) == (b is None), name
        if a is not None:
            assert b.equals(a), name
    assert _summary(cl) == _summary(py)
    return cl


def test_held_at_red_turnback_network(monkeypatch, tmp_path):
    """A train held at a red exit signal by a conflicting route, a turn-back taking over a platform, the
    station's DC network with the Direttissima's contact line joined at the east throat."""
    res = _same(monkeypatch, scenario(tmp_path), 0.8)
    assert res.summary["station"]["held_at_signals"]["T1"] > 0.0


def test_route_setting_time_and_timetable_order(monkeypatch, tmp_path):
    """Signals that clear a route-setting time after locking (the held authority expires then), timetable
    order, ideal supply."""
    f = scenario(tmp_path, SERVICES)
    d = yaml.safe_load(f.read_text())
    d["interlocking"].update(route_setting_s=12.0, policy="timetable")
    f.write_text(yaml.safe_dump(d, sort_keys=False))
    _same(monkeypatch, f, 0.8, supply="ideal")


def test_entry_from_the_line(monkeypatch, tmp_path):
    """A train starting 6 km out on the Direttissima: placed on the line's contact line, then the station's."""
    sv = [{"id": "R1", "vehicle": "e464", "enter": 0, "enter_from_km": 6.0, "itinerary": {"signals": ["EE", "X3W"]},
           "end_platform": "3"}]
    _same(monkeypatch, scenario(tmp_path, sv, until_s=1200), 0.9, supply="auto")


def test_exit_onto_the_line(monkeypatch, tmp_path):
    """Two trains leaving onto the line's blocks, the second held behind the first."""
    from .test_station_run import EXIT_SERVICES

    _same(monkeypatch, scenario(tmp_path, EXIT_SERVICES, until_s=2000), 0.9, supply="auto")


def test_station_hour_first_twenty_minutes(monkeypatch):
    """The bundled station hour from 07:00 to 07:20: through, terminating and turning-back services."""
    _same(monkeypatch, paths.timetables_dir() / "firenze_station_hour.yaml", 0.8, until_s=26400.0)


@pytest.mark.slow
def test_deadlock(monkeypatch, tmp_path):
    """Two trains each holding what the other needs: the deadlock check runs every 10 s while they stand."""
    from .test_station_run import deadlock_file

    res = _same(monkeypatch, deadlock_file(tmp_path), 0.0)
    assert res.summary["station"]["deadlock"] is not None
