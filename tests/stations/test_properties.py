"""Properties of the interlocking over random traffic through the bundled station (timing model):
never two trains in one section, no resource held twice, no switch claimed in two positions, and every train
through (no deadlock with directional approaches); with and without a route-setting time, trains leaving at a
boundary running out one train length."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

from railnet.stations.interlocking import FCFS, TIMETABLE, TrainRoutes
from railnet.stations.timing import run_timing

from .station import KINDS, itinerary, station


def overlaps(intervals: list[tuple[float, float, int]]) -> list:
    iv = sorted(intervals)
    return [(a, b) for a, b in zip(iv[:-1], iv[1:], strict=True) if b[0] < a[1] - 1e-6 and a[2] != b[2]]


@pytest.mark.parametrize("seed", range(int(__import__("os").environ.get("RAILNET_STATION_SEEDS", "12"))))
def test_random_arrival_orders(seed):
    rng = np.random.default_rng(seed)
    g = station()
    n = 14
    kinds = rng.choice(KINDS, n)
    plats = rng.integers(1, 7, n)
    lengths = rng.uniform(150.0, 400.0, n).round(1)
    speeds = rng.uniform(8.0, 25.0, n).round(2)
    dep = np.sort(rng.uniform(0.0, 1500.0, n)).round(1)
    rng.shuffle(dep)  # arrival order independent of the list order
    trains = [TrainRoutes(g, itinerary(k, int(p), float(L), 30.0, float(rng.uniform(20, 120))), float(L))
              for k, p, L in zip(kinds, plats, lengths, strict=True)]
    policy = FCFS if seed % 2 == 0 else TIMETABLE
    res = run_timing(trains, list(lengths), list(speeds), list(dep), policy=policy, order_s=list(dep),
                     terminal_hold_s=240.0, setting_s=(0.0, 5.0, 12.0)[seed % 3])
    assert res.deadlock is None
    assert np.all(np.isfinite(res.finished_s))
    by_sec = defaultdict(list)
    for i in range(n):
        for sec, a, b in res.occupation(i, list(lengths)):
            assert b >= a
            by_sec[sec].append((a, b, i))
    for sec, iv in by_sec.items():
        assert not overlaps(iv), (sec, overlaps(iv))
    by_res = defaultdict(list)
    for res_id, i, a, b in res.il.resource_log:
        assert np.isfinite(b)
        by_res[res_id].append((a, b, i))
    for r, iv in by_res.items():
        assert not overlaps(iv), (r, overlaps(iv))
    by_sw = defaultdict(list)
    for w, p, _i, a, b in res.il.position_log:
        by_sw[w].append((a, b, p))
    for w, iv in by_sw.items():
        iv = sorted(iv)
        for x in range(len(iv)):
            for y in range(x + 1, len(iv)):
                if iv[y][0] < iv[x][1] - 1e-6:
                    assert iv[x][2] == iv[y][2], (w, iv[x], iv[y])
    assert res.il.holder == {} and res.il.positions == {}
