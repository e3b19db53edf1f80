"""Timetable optimisation variables: the repaired candidate always keeps every headway and bound (property
test), decoding respects bounds and minimum dwells, bad options are clear errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from railnet.errors import InputError
from railnet.model.scenario import Run, StopSpec, TimetableProfile
from railnet.optimise.timetable_vars import (
    Change,
    base_problems,
    build_problem,
    check_feasible,
    decode,
    parse_bounds,
    parse_vars,
    repair,
    service_times,
    violations,
)

STATIONS = ["A", "B", "C", "D"]


def _run(rid: str, track: str, t0: float, legs: list[float], dwells: list[float], min_dwell: float = 30.0) -> Run:
    """A service A->D (track 1) or D->A (track 2): running times ``legs`` [s], scheduled dwells at B and C."""
    names = STATIONS if track == "1" else STATIONS[::-1]
    t = t0 + legs[0]
    stops = []
    for j, name in enumerate(names[1:-1]):
        stops.append(StopSpec(station=name, dwell_s=min_dwell, arrival_s=t, departure_s=t + dwells[j]))
        t += dwells[j] + legs[j + 1]
    prof = TimetableProfile(kind="timetable", origin=names[0], destination=names[-1], stops=stops, arrival_s=t)
    return Run(id=rid, vehicle="v", track=track, depart_s=t0, profile=prof)


def _problem(runs: list[Run], kinds: tuple[str, ...], bounds: dict, h: float, per: str = "service"):
    return build_problem(runs, kinds, bounds, per, {"1": h, "2": h}, {"1": "test", "2": "test"},
                         {r.id: 0.8 for r in runs})


@st.composite
def timetables(draw):
    n = draw(st.integers(2, 6))
    h = draw(st.floats(60.0, 240.0))
    runs = []
    for track in ("1", "2"):
        t = 3600.0
        for k in range(n // 2 + (track == "1")):
            legs = [draw(st.floats(120.0, 600.0)) for _ in range(3)]
            dwells = [draw(st.floats(30.0, 120.0)) for _ in range(2)]
            runs.append(_run(f"S{track}_{k}", track, round(t), legs, dwells))
            t += draw(st.floats(h + 400.0, h + 900.0))
    lo = draw(st.floats(-300.0, 0.0))
    hi = draw(st.floats(0.0, 300.0))
    bounds = parse_bounds([f"offsets={lo}:{hi}", "dwell=-60:60", "coasting=0:5", "braking=0.4:0.9"])
    kinds = tuple(k for k in ("offsets", "dwell", "coasting", "braking") if draw(st.booleans())) or ("offsets",)
    return runs, kinds, bounds, h


@settings(max_examples=150, deadline=None)
@given(timetables(), st.integers(0, 2**31 - 1))
def test_repaired_candidates_keep_headways_and_bounds(tt, seed):
    runs, kinds, bounds, h = tt
    prob = _problem(runs, kinds, bounds, h)
    assume(not violations(prob, {}))  # the optimiser starts from a base that keeps its headways
    rng = np.random.default_rng(seed)
    lo = np.array([v.lo for v in prob.variables])
    hi = np.array([v.hi for v in prob.variables])
    for _ in range(10):
        x = rng.uniform(lo - 50.0, hi + 50.0)  # also outside the bounds: decode clips
        c = repair(prob, decode(prob, x))
        if c is None:
            continue
        assert check_feasible(prob, c) == []
        for s in prob.services:
            a, d = service_times(s, c.get(s.id))
            assert all(d[j] - a[j] >= s.min_dwell_s[j] - 1e-9 for j in range(1, len(a) - 1))


def test_repair_pushes_a_follower_by_what_it_lacks():
    runs = [_run("F1", "1", 3600, [300, 300, 300], [60, 60]), _run("F2", "1", 3600 + 400, [300, 300, 300], [60, 60])]
    prob = _problem(runs, ("offsets",), parse_bounds(["offsets=-300:300"]), 300.0)
    c = repair(prob, decode(prob, np.array([0.0, -100.0])))  # F2 earlier: 300 s behind F1 at A, 240 s at B
    assert c is not None
    # at B, F2 arrives 400 - 100 - 60 = 240 s after F1 left: pushed by the 60 s it lacks
    assert c["F2"].offset_s == -40.0
    assert check_feasible(prob, c) == []


def test_repair_rejects_a_push_beyond_the_bounds():
    runs = [_run("F1", "1", 3600, [300, 300, 300], [60, 60]), _run("F2", "1", 3600 + 400, [300, 300, 300], [60, 60])]
    prob = _problem(runs, ("offsets", "dwell"), parse_bounds(["offsets=-200:10", "dwell=0:60"]), 300.0)
    # F1 +10 s and 60 s longer at B leaves B at 4030 s; F2 (+10 s) enters it at 4310 s: 20 s short, so F2 would
    # need +30 s, beyond the 10 s bound
    assert repair(prob, decode(prob, np.array([10.0, 60.0, 0.0, 10.0, 0.0, 0.0]))) is None
    assert repair(prob, decode(prob, np.array([10.0, 40.0, 0.0, 10.0, 0.0, 0.0]))) is not None


def test_dwell_never_below_the_minimum():
    runs = [_run("F1", "1", 3600, [300, 300, 300], [60, 60], min_dwell=45.0)]
    prob = _problem(runs, ("dwell",), parse_bounds(["dwell=-60:60"]), 120.0)
    c = decode(prob, np.array([-60.0, 20.0]))
    a, d = service_times(prob.services[0], c["F1"])
    assert d[1] - a[1] == 45.0 and d[2] - a[2] == 80.0
    assert a[-1] == 3600 + 900 + 45 + 80  # later stops move with the dwell


def test_coasting_stretches_running_times_and_braking_is_on_its_grid():
    runs = [_run("F1", "1", 3600, [300, 300, 300], [60, 60])]
    prob = _problem(runs, ("coasting", "braking"), parse_bounds(["coasting=0:5", "braking=0.4:0.9"]), 120.0)
    c = decode(prob, np.array([2.0, 0.52]))["F1"]
    assert c.coasting_pct == 2.0 and c.braking_mps2 == 0.5
    a, _ = service_times(prob.services[0], c)
    assert a[1] == 3600 + 306  # 300 s x 1.02


def test_per_pattern_groups_share_their_variables():
    runs = [_run("FR_0700", "1", 25200, [300] * 3, [60, 60]), _run("FR_0705", "1", 25500, [300] * 3, [60, 60]),
            _run("FRR_0700", "2", 25200, [300] * 3, [60, 60])]
    prob = _problem(runs, ("offsets",), parse_bounds([]), 120.0, per="pattern")
    assert [v.group for v in prob.variables] == ["FR", "FRR"]
    c = decode(prob, np.array([30.0, -20.0]))
    assert c["FR_0700"].offset_s == c["FR_0705"].offset_s == 30.0 and c["FRR_0700"].offset_s == -20.0


@pytest.mark.parametrize(("items", "field"), [(["offsets=10:-10"], "offsets"), (["offsets=nan:3"], "offsets"),
                                               (["warp=0:1"], "warp"), (["offsets=1"], ""),
                                               (["braking=0:1"], "braking")])
def test_bad_bounds_are_input_errors(items, field):
    with pytest.raises(InputError) as e:
        parse_bounds(items)
    assert e.value.problems[0].file == "--bounds" and e.value.problems[0].path == field


def test_bad_vars_and_unknown_service():
    with pytest.raises(InputError, match="unknown variable 'speed'"):
        parse_vars("offsets,speed")
    runs = [_run("F1", "1", 3600, [300] * 3, [60, 60])]
    with pytest.raises(InputError, match="unknown service 'X9'"):
        build_problem(runs, ("offsets",), parse_bounds([]), "service", {"1": 60}, {"1": "t"}, {"F1": 0.8}, ["X9"])


def test_decode_refuses_nan():
    runs = [_run("F1", "1", 3600, [300] * 3, [60, 60])]
    prob = _problem(runs, ("offsets",), parse_bounds([]), 120.0)
    with pytest.raises(InputError, match="finite"):
        decode(prob, np.array([math.nan]))
    assert decode(prob, np.array([0.4]))["F1"] == Change()


def test_a_base_timetable_below_the_headway_is_refused():
    runs = [_run("F1", "1", 3600, [300] * 3, [60, 60]), _run("F2", "1", 3600 + 200, [300] * 3, [60, 60])]
    prob = _problem(runs, ("offsets",), parse_bounds([]), 180.0)
    probs = base_problems(prob, "s.yaml")
    assert probs and probs[0].file == "s.yaml" and "F2 enters 'B' 140 s after F1 left it" in probs[0].message
