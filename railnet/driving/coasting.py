"""Energy-saving driving: coasting points that spend a running-time supplement (per cent) per segment."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from railnet.driving.route import Route, braking_targets


def segment_route(route: Route, k: int) -> Route:
    """The part of ``route`` from stop k-1 (or the start) to stop k, as a route of its own."""
    s0 = 0.0 if k == 0 else float(route.stop_s_m[k - 1])
    s1 = float(route.stop_s_m[k])
    ms = route.mrsp_s_m - s0
    ms[0] = -np.inf
    ts, tv = braking_targets(ms, route.mrsp_v_mps, np.array([s1 - s0]))
    keep = (ts > 0) & (ts <= s1 - s0)
    return replace(route, start_chainage_m=float(route.chainage(s0)), length_m=s1 - s0, mrsp_s_m=ms,
                   target_s_m=ts[keep], target_v_mps=tv[keep], stop_s_m=np.array([s1 - s0]),
                   stop_dwell_s=np.array([0.0]), stop_names=[route.stop_names[k]], coast_s_m=np.array([np.inf]),
                   sched_arrival_s=None, sched_departure_s=None, coast_tables=None)


SegmentRun = Callable[[Route], tuple[float, float]]


def coasting_points(route: Route, supplement_percent: float, run_segment: SegmentRun,
                    tol_s: float = 0.05, max_iter: int = 40) -> np.ndarray:
    """Coasting point per stop such that each segment takes (1 + supplement/100) x its minimum time.

    ``run_segment(route)`` simulates one segment alone and returns (running time [s], position [m] where
    the train first reaches its top speed). Bisection on the coasting point between that position (the
    earliest useful one: coasting before it only shortens the acceleration) and the stop; a segment
    that cannot absorb its supplement by coasting coasts from the end of its acceleration.
    """
    out = np.full(len(route.stop_s_m), np.inf)
    if supplement_percent <= 0:
        return out
    for k in range(len(route.stop_s_m)):
        seg = segment_route(route, k)
        t_min, s_top = run_segment(seg)
        target = t_min * (1.0 + supplement_percent / 100.0)
        run_time = lambda r: run_segment(r)[0]  # noqa: E731
        offset = 0.0 if k == 0 else float(route.stop_s_m[k - 1])
        lo, hi = s_top, seg.length_m  # coasting from lo is slowest, from hi (never) fastest
        if run_time(replace(seg, coast_s_m=np.array([lo]))) <= target:
            out[k] = lo + offset
            continue
        for _ in range(max_iter):
            mid = 0.5 * (lo + hi)
            t = run_time(replace(seg, coast_s_m=np.array([mid])))
            if abs(t - target) <= tol_s:
                lo = hi = mid
                break
            if t > target:
                lo = mid
            else:
                hi = mid
        out[k] = 0.5 * (lo + hi) + offset
    return out


class SegmentTimer:
    """Memoised ``run_segment``: identical sections (same track, ends, limits, coasting point) run once."""

    def __init__(self, run_segment: SegmentRun):
        self.run_segment = run_segment
        self.memo: dict[tuple, tuple[float, float]] = {}

    def __call__(self, seg: Route) -> tuple[float, float]:
        key = (seg.track, seg.direction, seg.start_chainage_m, seg.length_m, seg.coast_s_m.tobytes(),
               seg.mrsp_s_m.tobytes(), seg.mrsp_v_mps.tobytes())
        if key not in self.memo:
            self.memo[key] = self.run_segment(seg)
        return self.memo[key]


def section_targets(route: Route, depart_s: float) -> np.ndarray:
    """Scheduled running time [s] of each section (previous scheduled departure to scheduled arrival; NaN: none)."""
    assert route.sched_arrival_s is not None and route.sched_departure_s is not None
    out = np.full(len(route.stop_s_m), np.nan)
    t_dep = depart_s
    for k in range(len(route.stop_s_m)):
        arr = route.sched_arrival_s[k]
        out[k] = arr - t_dep
        dep = route.sched_departure_s[k]
        t_dep = dep if np.isfinite(dep) else arr + route.stop_dwell_s[k]
    return out


def timetable_coasting(route: Route, targets_s: np.ndarray, timer: SegmentTimer, grid: int = 6,
                       tol_s: float = 0.25, max_iter: int = 30) -> tuple[np.ndarray, list]:
    """Coasting point per section that meets its target running time, and each section's retiming table.

    A section with no target, or a target at or below its minimum running time, is run at minimum time
    (no coasting point). Otherwise the running-time supplement (target over minimum time) is spent by
    coasting: bisection on the coasting point between the end of acceleration and the stop. The table
    (running times ascending, coasting points) holds every point evaluated plus ``grid`` evenly spaced
    ones, so that a train leaving late can be given the coasting point for the time it has left.
    """
    points = np.full(len(route.stop_s_m), np.inf)
    tables: list[tuple[np.ndarray, np.ndarray] | None] = []
    for k in range(len(route.stop_s_m)):
        seg = segment_route(route, k)
        offset = 0.0 if k == 0 else float(route.stop_s_m[k - 1])
        t_min, s_top = timer(seg)
        lo, hi = s_top, seg.length_m
        samples = {hi: t_min}  # coasting from the stop itself is minimum-time running

        def run_time(x: float, seg: Route = seg) -> float:
            return timer(replace(seg, coast_s_m=np.array([x])))[0]
        for f in np.linspace(0.0, 1.0, grid, endpoint=False):
            x = lo + f * (hi - lo)
            samples[x] = run_time(x)
        target = targets_s[k]
        if np.isfinite(target) and target > t_min + tol_s:
            if samples[lo] <= target:
                points[k] = lo + offset
            else:
                a, b = lo, hi
                for _ in range(max_iter):
                    mid = 0.5 * (a + b)
                    t = samples[mid] = run_time(mid)
                    if abs(t - target) <= tol_s:
                        a = b = mid
                        break
                    a, b = (mid, b) if t > target else (a, mid)
                points[k] = 0.5 * (a + b) + offset
        xs = np.array(sorted(samples))
        ts = np.array([samples[x] for x in xs])
        order = np.argsort(ts, kind="stable")
        tables.append((ts[order], xs[order] + offset))
    return points, tables


def coast_for_time(table: tuple[np.ndarray, np.ndarray] | None, available_s: float) -> float:
    """Coasting point [m] whose section running time matches ``available_s`` (inf: minimum running time).

    Linear between the table's points; a late train (no more than the minimum time left) does not coast.
    """
    if table is None or not np.isfinite(available_s):
        return np.inf
    ts, xs = table
    if available_s <= ts[0]:
        return np.inf
    if available_s >= ts[-1]:
        return float(xs[-1])
    j = int(np.searchsorted(ts, available_s))
    t0, t1, x0, x1 = ts[j - 1], ts[j], xs[j - 1], xs[j]
    w = (available_s - t0) / (t1 - t0) if t1 > t0 else 0.0
    return float(x0 + w * (x1 - x0))


def retime_after_departure(route: Route, k: int, t_dep_s: float) -> float | None:
    """Coasting point [m] for section k given the actual departure [s] from the stop before it (None: keep)."""
    if route.coast_tables is None or route.sched_arrival_s is None or k >= len(route.coast_tables):
        return None
    return coast_for_time(route.coast_tables[k], float(route.sched_arrival_s[k]) - t_dep_s)
