"""Runs with storage devices and the limiter filter (tau > 0) in the compiled loop give bit for bit what the
Python step gives (both call the same compiled storage, solve and filter functions; the loop rolls back to the
Python step wherever a tick needs it)."""

from __future__ import annotations

import json

import loop_runs
import pytest
import storage_pinning as P

import railnet
import railnet.engine.core as core

TIMING_KEYS = {"wall_s", "real_time_factor"}


def _run(monkeypatch, path, compiled: bool, **kw):
    return loop_runs.run(monkeypatch, railnet.load_scenario(path), compiled, **kw)


def _summary(res) -> str:
    return json.dumps({k: v for k, v in res.summary.items() if k not in TIMING_KEYS}, sort_keys=True, default=str)


@pytest.mark.parametrize("name, until_s", [
    ("mixed_storage", None),  # batteries (Tremblay OCV, efficiency table, self-discharge) and supercapacitors
    ("onboard", None),  # on-board storage absorbing the train's regeneration
    ("limiter_tau_storage", None),  # the limiter filter with batteries
    ("limiter_tau", None),
    ("peak_batteries_signalling", 7.25 * 3600.0),  # the bundled peak's first quarter hour, signalling
])
def test_storage_runs_in_the_compiled_loop_same_as_python_step(monkeypatch, tmp_path, name, until_s):
    path, kw = P.cases(tmp_path)[name]
    if until_s is not None:
        kw = {**kw, "until_s": until_s}
    py, _ = _run(monkeypatch, path, False, **kw)
    cl, ticks = _run(monkeypatch, path, True, **kw)
    assert ticks > 0.9 * cl.summary["solver"]["snapshots"]  # the loop ran nearly every solved tick
    assert cl.trains.equals(py.trains)
    assert cl.substations.equals(py.substations)
    assert cl.storage.equals(py.storage) if py.storage is not None else cl.storage is None
    assert _summary(cl) == _summary(py)
    assert cl.events.equals(py.events)


def test_full_turning_point_buffers_spill_between_stretches_as_in_the_python_step(monkeypatch, tmp_path):
    from railnet.power.ledger import TurningPoints

    path, kw = P.cases(tmp_path)["mixed_storage"]
    monkeypatch.setattr(TurningPoints, "CAP", 5)
    py, _ = _run(monkeypatch, path, False, **kw)
    monkeypatch.setattr(TurningPoints, "CAP", 5)
    cl, ticks = _run(monkeypatch, path, True, **kw)
    assert ticks > 0.9 * cl.summary["solver"]["snapshots"]
    assert _summary(cl) == _summary(py)
    assert cl.storage.equals(py.storage)
    ref, _ = _run(monkeypatch, path, True, **kw)  # the default buffer: the same cycle counts
    assert _summary(ref) == _summary(cl)


def test_rail_potential_model_stays_on_the_python_step(tmp_path):
    path, _ = P.cases(tmp_path)["rail_battery"]
    eng_applies = []
    orig = core.compiled_loop_applies

    def spy(eng):
        eng_applies.append(orig(eng))
        return eng_applies[-1]

    core.compiled_loop_applies = spy
    try:
        railnet.simulate(railnet.load_scenario(path), signalling=False, until_s=60.0)
    finally:
        core.compiled_loop_applies = orig
    assert eng_applies == [False]
