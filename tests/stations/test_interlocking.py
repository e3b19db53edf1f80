"""Routes, conflicts and the interlocking on the small test station (timing model, simpy)."""

from __future__ import annotations

import pytest

from railnet.model.base import validate
from railnet.model.line import Line, Topology
from railnet.stations.interlocking import TIMETABLE, Interlocking, TrainRoutes, conflicts, station_routes
from railnet.stations.itinerary import ItineraryStop, compile_itinerary
from railnet.stations.timing import run_timing

from .helpers import line_with

L = 200.0


@pytest.fixture(scope="module")
def g():
    return Topology(validate(Line, line_with(), "t.yaml"), "t.yaml").station_graph


def inbound(g, platform, dwell=60.0, sched_dep=float("nan")):
    sec = {"1": "P1", "2": "P2"}[platform]
    it = compile_itinerary(g, g.path_by_sections(["B", sec, "A"]), [ItineraryStop(platform, dwell,
                                                                                  departure_s=sched_dep)],
                           L, 40.0)
    return TrainRoutes(g, it, L)


def outbound(g, platform):
    sec = {"1": "P1", "2": "P2"}[platform]
    it = compile_itinerary(g, g.path_by_sections([sec, "B"]), [], L, 40.0, start_platform=platform)
    return TrainRoutes(g, it, L)


def terminating(g, platform):
    sec = {"1": "P1", "2": "P2"}[platform]
    it = compile_itinerary(g, g.path_by_sections(["B", sec]), [], L, 40.0, end_platform=platform)
    return TrainRoutes(g, it, L)


def test_route_table(g):
    rt = station_routes(g)
    assert set(rt) >= {"SA-X1", "SA-X2", "SB-Y1", "SB-Y2", "X1-BB", "X2-BB", "Y1-A:edge", "Y2-A:edge", "BB-edge"}
    assert rt["SB-Y2"].sections == ("P2",) and rt["SB-Y2"].switches == (("E1", "diverging"),)
    assert conflicts(rt["SB-Y1"], rt["SB-Y2"])          # the same switch point
    assert conflicts(rt["X1-BB"], rt["X2-BB"])  # the same section B
    assert conflicts(rt["SA-X1"], rt["Y1-A:edge"])      # opposing on P1/A... through W1
    assert not conflicts(rt["SA-X1"], rt["X2-BB"])  # P1 up from the west, P2 out to the east


def test_train_routes_along_itinerary(g):
    tr = inbound(g, "2")
    ids = [lg.route.id for lg in tr.legs]
    assert ids == ["entry-SB", "SB-Y2", "Y2-A:exit"]
    assert tr.legs[0].route.sections == ("B",)
    assert tr.legs[1].route.sections == ("P2",) and tr.legs[1].route.switches == (("E1", "diverging"),)
    assert tr.legs[1].s_signal_m == pytest.approx(450.0)


def test_held_train_waits_and_is_released(g):
    # train 0 enters P1 and dwells until 400 s; train 1 wants P1 too and must wait for its departure west
    trains = [inbound(g, "1", dwell=30.0, sched_dep=400.0), inbound(g, "1", dwell=30.0)]
    res = run_timing(trains, [L, L], [20.0, 20.0], [0.0, 60.0])
    assert res.deadlock is None
    assert all(res.finished_s < 1e9)
    assert res.waits_s[1] > 200.0 and res.waits_s[0] == 0.0
    ev = [e for e in res.il.events if e[1] == 1 and e[2] == "route_locked" and e[3] == "SB-Y1"]
    assert ev and ev[0][0] > 400.0  # after train 0's tail left P1 (departure at 400 s)


def test_deadlock_detected(g):
    # train 0 stands on P1 and will want B; train 1 has entered B and wants P1: neither can ever move
    trains = [outbound(g, "1"), terminating(g, "1")]
    il = Interlocking(trains)
    assert il.can_enter(0, 0.0) and il.can_enter(1, 0.0)
    il.update(0.0, 1, 0.0)
    il.update(0.0, 0, 0.0)
    assert il.try_set(0.0) == []
    assert sorted(il.deadlock()) == [0, 1]
    assert il.deadlock(standing=[True, False]) is None  # a moving train may still release


def test_no_deadlock_when_served_in_time(g):
    trains = [outbound(g, "1"), terminating(g, "1")]
    res = run_timing(trains, [L, L], [20.0, 20.0], [0.0, 0.0], until_s=10_000.0)
    assert res.deadlock is None and all(res.finished_s < 10_000.0)
    occ0, occ1 = res.occupation(0, [L, L]), res.occupation(1, [L, L])
    b0 = [o for o in occ0 if o[0] == "B"][0]
    b1 = [o for o in occ1 if o[0] == "B"][0]
    assert b1[1] >= b0[2] - 1e-9  # train 1 enters B only after train 0's tail left it


def test_timetable_order_does_not_overtake(g):
    # two inbound trains for platform 1, the second requested first (faster) but scheduled later
    trains = [inbound(g, "1", dwell=30.0), inbound(g, "1", dwell=30.0)]
    il = Interlocking(trains, TIMETABLE, order_s=[0.0, 10.0])
    assert il.can_enter(0, 0.0)
    assert not il.can_enter(1, 0.0)  # B is held by train 0
    assert il.eoa_s(0) == pytest.approx(450.0)


def test_route_setting_time(g):
    """A locked route's signal clears ``setting_s`` after locking: the held train waits that much longer; a train
    whose route is set before it gets there is not delayed."""
    def run(setting_s):
        trains = [inbound(g, "1", dwell=30.0, sched_dep=400.0), inbound(g, "1", dwell=30.0)]
        return run_timing(trains, [L, L], [20.0, 20.0], [0.0, 60.0], setting_s=setting_s)

    r0, r10 = run(0.0), run(10.0)
    assert r10.waits_s[1] == pytest.approx(r0.waits_s[1] + 10.0)
    assert r10.finished_s[1] == pytest.approx(r0.finished_s[1] + 10.0)
    assert r10.finished_s[0] == pytest.approx(r0.finished_s[0])  # its routes were set long before it arrived
    lk = [rec for rec in r10.il.locks if rec.train == 1 and rec.route == "SB-Y1"][0]
    assert lk.set_s == pytest.approx(lk.locked_s + 10.0)
    il = r10.il
    assert il.eoa_s(1, lk.locked_s + 5.0) == pytest.approx(il.trains[1].legs[1].s_signal_m)  # still red
