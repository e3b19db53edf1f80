"""Energy-saving driving: coasting points that spend a running-time supplement (per cent) per segment."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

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


SegmentRun = Callable[[Route, float | None], tuple[float, float]]


def horizon_s(t_min_s: float) -> float | None:
    """Time bound [s] of a section's variant runs from its minimum running time: 10 x it + 600 s (no coasting or
    cruising variant needs longer; a stalled one stops there). None (the engine's own bound) if it never arrives."""
    return 10.0 * t_min_s + 600.0 if np.isfinite(t_min_s) else None


def coasting_points(route: Route, supplement_percent: float, run_segment: SegmentRun,
                    tol_s: float = 0.05, max_iter: int = 40) -> np.ndarray:
    """Coasting point per stop such that each segment takes (1 + supplement/100) x its minimum time.

    ``run_segment(route, until_s)`` simulates one segment alone and returns (running time [s], position [m]
    where the train first reaches its top speed). Bisection on the coasting point between that position (the
    earliest useful one: coasting before it only shortens the acceleration) and the stop; a segment
    that cannot absorb its supplement by coasting coasts from the end of its acceleration.
    """
    out = np.full(len(route.stop_s_m), np.inf)
    if supplement_percent <= 0:
        return out
    for k in range(len(route.stop_s_m)):
        seg = segment_route(route, k)
        t_min, s_top = run_segment(seg, None)
        target = t_min * (1.0 + supplement_percent / 100.0)
        until = horizon_s(t_min)
        run_time = lambda r, until=until: run_segment(r, until)[0]  # noqa: E731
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
    """Memoised section runs of one vehicle and driving style: identical runs (same track, ends, limits,
    coasting point, time bound) happen once. A section's variants run within :func:`horizon_s` of its own
    minimum time, so a section's plan never depends on which other sections were planned before it."""

    def __init__(self, run_segment: SegmentRun, top_speed_mps: float = np.inf):
        self.run_segment = run_segment
        self.memo: dict[tuple, tuple[float, float]] = {}
        self.vmax_mps = top_speed_mps
        self.runs = 0  # section runs simulated (memo misses)

    def top_speed(self, seg: Route) -> float:
        """Upper bound of the speed on a section [m/s] (the vehicle's top speed)."""
        return self.vmax_mps

    def __call__(self, seg: Route, until_s: float | None = None) -> tuple[float, float]:
        key = (seg.track, seg.direction, seg.start_chainage_m, seg.length_m, seg.coast_s_m.tobytes(),
               seg.mrsp_s_m.tobytes(), seg.mrsp_v_mps.tobytes(), until_s)
        if key not in self.memo:
            self.runs += 1
            self.memo[key] = self.run_segment(seg, until_s)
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


@dataclass(frozen=True)
class SectionPlan:
    """The variants of one section run before the run, ascending in running time [s]: coasting point [m]
    (route coordinate; inf: none) and cruise cap [m/s] (inf: none) of each, and its family (0: minimum time
    and coasting, 1: cruise cap with coasting from where the cap is reached, 2: cruise cap alone)."""

    time_s: np.ndarray
    coast_s_m: np.ndarray
    cap_mps: np.ndarray
    family: np.ndarray

    def for_time(self, available_s: float) -> tuple[float, float]:
        """(coasting point, cruise cap) whose running time matches ``available_s``.

        Linear between two variants of one family; between families, the slower variant. No more than the
        minimum time left (late): minimum-time running; more than the slowest variant: the slowest.
        """
        ts = self.time_s
        if not np.isfinite(available_s) or available_s <= ts[0]:
            return np.inf, np.inf
        if available_s >= ts[-1]:
            return float(self.coast_s_m[-1]), float(self.cap_mps[-1])
        j = int(np.searchsorted(ts, available_s))
        if self.family[j] != self.family[j - 1]:
            return float(self.coast_s_m[j]), float(self.cap_mps[j])
        w = (available_s - ts[j - 1]) / (ts[j] - ts[j - 1]) if ts[j] > ts[j - 1] else 1.0

        def lerp(a: np.ndarray) -> float:
            a0, a1 = float(a[j - 1]), float(a[j])
            if not np.isfinite(a1):
                return a1
            if not np.isfinite(a0):  # next to minimum time: the latest coasting point tabulated
                a0 = a1
            return a0 + w * (a1 - a0)
        return lerp(self.coast_s_m), lerp(self.cap_mps)


def _capped(seg: Route, cap_mps: float) -> Route:
    return replace(seg, mrsp_v_mps=np.minimum(seg.mrsp_v_mps, cap_mps))


def _illinois(f: Callable[[float], float], a: float, fa: float, b: float, fb: float, target: float, tol: float,
              max_iter: int) -> float:
    """x in [a, b] with f(x) within ``tol`` of ``target`` (f monotone, target between fa and fb): Illinois
    regula falsi, a few evaluations on the smooth running-time curves; bisection next to a variant that
    stalls short of the stop (running time inf, slower than any target)."""
    ga, gb = fa - target, fb - target
    side = 0
    x = b
    for _ in range(max_iter):
        secant = np.isfinite(ga) and np.isfinite(gb) and gb != ga  # a stalled variant (inf): bisect
        x = b - gb * (b - a) / (gb - ga) if secant else 0.5 * (a + b)
        gx = f(x) - target
        if abs(gx) <= tol:
            return x
        if (gx > 0) == (gb > 0):
            b, gb = x, gx
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a, ga = x, gx
            if side == 1:
                gb *= 0.5
            side = 1
    return x


#: the lowest cruise cap is ``min_cap_fraction`` of a section's top speed, or this [m/s] (30 km/h) where lower: a
#: short section in a station approach given a generous time (4 km in 7 min) is driven at a yard speed rather
#: than reaching its stop minutes early
LOWEST_CAP_MPS = 30.0 / 3.6


def section_top_speed(seg: Route) -> float:
    """The highest speed limit [m/s] within a section (segment coordinate, 0 to its length): a segment's speed
    profile covers the whole line, so the limits beyond its ends (250 km/h on the line for a 4 km section in a
    100 km/h station approach) must not set its cruise caps."""
    ms, mv = seg.mrsp_s_m, seg.mrsp_v_mps
    ends = np.append(ms[1:], np.inf)
    inside = (ms < seg.length_m) & (ends > 0.0) & np.isfinite(mv)
    return float(np.max(mv[inside], initial=0.0))


def section_plan(seg: Route, target_s: float, timer: SegmentTimer, grid: int = 3, tol_s: float = 1.0,
                 max_iter: int = 20, coast_cap_fraction: float = 0.6, min_cap_fraction: float = 0.3
                 ) -> tuple[float, float, SectionPlan]:
    """Coasting point and cruise cap (segment coordinate) that meet ``target_s`` on one section, and its plan.

    A target at or below the minimum running time: minimum-time running. Otherwise the supplement is spent,
    in this order: coasting (root finding on the coasting point between the end of
    acceleration and the stop); then a lower cruise speed with coasting from where it is reached (caps down
    to ``coast_cap_fraction`` of the section's top speed, :func:`section_top_speed`); then a lower cruise speed
    alone, down to ``min_cap_fraction`` or :data:`LOWEST_CAP_MPS` where lower (coasting from a low speed could
    stall short of the stop). The plan tabulates every
    variant run, plus ``grid`` coasting points.
    """
    t_min, s_top = timer(seg)
    until = horizon_s(t_min)
    lo, hi = s_top, seg.length_m
    rows: dict[tuple[int, float], tuple[float, float, float]] = {(0, -np.inf): (t_min, np.inf, np.inf)}

    def coast(x: float) -> float:
        t = timer(replace(seg, coast_s_m=np.array([x])), until)[0]
        rows[(0, -x)] = (t, x, np.inf)
        return t

    def cruise_coast(cap: float) -> float:
        capped = _capped(seg, cap)
        x = timer(capped, until)[1]
        t = timer(replace(capped, coast_s_m=np.array([x])), until)[0]
        rows[(1, -cap)] = (t, x, cap)
        return t

    def cruise(cap: float) -> float:
        t = timer(_capped(seg, cap), until)[0]
        rows[(2, -cap)] = (t, np.inf, cap)
        return t

    for f in np.linspace(0.0, 1.0, grid, endpoint=False):
        coast(lo + f * (hi - lo))
    x_best, cap_best = np.inf, np.inf
    t_lo = rows[(0, -lo)][0]
    if np.isfinite(target_s) and target_s > t_min + tol_s:
        v_top = min(section_top_speed(seg), float(timer.top_speed(seg)))
        c_mid, c_lo = coast_cap_fraction * v_top, min(min_cap_fraction * v_top, LOWEST_CAP_MPS)
        if t_lo >= target_s:
            x_best = lo if t_lo - target_s <= tol_s else _illinois(coast, lo, t_lo, hi, t_min, target_s, tol_s,
                                                                    max_iter)
        elif (t_mid := cruise_coast(c_mid)) >= target_s and np.isfinite(t_mid):
            cap_best = _illinois(cruise_coast, c_mid, t_mid, v_top, t_lo, target_s, tol_s, max_iter)
            x_best = rows[(1, -cap_best)][1]
        else:
            if not np.isfinite(t_mid):
                rows.pop((1, -c_mid))
                t_mid = t_lo
            t_cap_lo = cruise(c_lo)
            c_hi = v_top
            cap_best = c_lo if t_cap_lo <= target_s else _illinois(cruise, c_lo, t_cap_lo, c_hi, t_min, target_s,
                                                                   tol_s, max_iter)
    # keep each family where it is slower than the faster ones: the variants ascend in time family by family
    out, t_floor = [], -np.inf
    for fam in (0, 1, 2):
        vs = sorted((v for k, v in rows.items() if k[0] == fam and np.isfinite(v[0])), key=lambda v: v[0])
        vs = [v for v in vs if v[0] >= t_floor] if fam else vs
        out += [(fam, *v) for v in vs]
        if vs:
            t_floor = max(t_floor, vs[-1][0])
    if not out:  # no variant reaches the stop (a train too weak for the section): minimum-time running, t inf
        out = [(0, t_min, np.inf, np.inf)]
    a = np.array([v[1:] for v in out])
    plan = SectionPlan(a[:, 0], a[:, 1], a[:, 2], np.array([v[0] for v in out]))
    return x_best, cap_best, plan


SectionPlanner = Callable[[Route, float], tuple[float, float, SectionPlan]]


def timetable_coasting(route: Route, targets_s: np.ndarray, plan_section: SectionPlanner
                       ) -> tuple[Route, list[SectionPlan]]:
    """The route driven to its section targets (coasting points, cruise caps) and each section's plan.

    ``plan_section(seg, target_s)``: :func:`section_plan` of one section (segment coordinate), or a memoised
    equivalent (railnet.engine.planning plans each distinct section once).

    Breakpoints are added to the speed profile at every stop, so that a section's cruise cap applies to
    that section only; the uncapped profile is kept as ``line_mrsp_v_mps`` for retiming.
    """
    ms, mv = route.mrsp_s_m, route.mrsp_v_mps
    cuts = [s for s in route.stop_s_m[:-1] if s not in ms]
    if cuts:
        ms_new = np.sort(np.concatenate([ms, cuts]))
        mv = mv[np.searchsorted(ms, ms_new, side="right") - 1]
        ms = ms_new
    route = replace(route, mrsp_s_m=ms, mrsp_v_mps=mv, line_mrsp_v_mps=mv.copy())
    points = np.full(len(route.stop_s_m), np.inf)
    plans = []
    caps = mv.copy()
    for k in range(len(route.stop_s_m)):
        offset = 0.0 if k == 0 else float(route.stop_s_m[k - 1])
        x, cap, plan = plan_section(segment_route(route, k), float(targets_s[k]))
        points[k] = x + offset
        plans.append(replace(plan, coast_s_m=plan.coast_s_m + offset))
        idx = section_entries(route.mrsp_s_m, route.stop_s_m, k)
        caps[idx] = np.minimum(mv[idx], cap)
    return replace(route, coast_s_m=points, mrsp_v_mps=caps), plans


def section_entries(mrsp_s_m: np.ndarray, stop_s_m: np.ndarray, k: int) -> np.ndarray:
    """Indices of the speed-profile entries that start within section k (previous stop to stop k)."""
    s0 = -np.inf if k == 0 else stop_s_m[k - 1]
    return np.flatnonzero((mrsp_s_m >= s0) & (mrsp_s_m < stop_s_m[k]))


def retime_section(pack, i: int, k: int, t_dep_s: float) -> None:
    """After train i's departure at ``t_dep_s`` towards stop k: the coasting point and cruise cap for the time
    left to the scheduled arrival (late: minimum running time; early: the supplement spent), in the pack."""
    route = pack.routes[i]
    if route.coast_tables is None or route.sched_arrival_s is None or k >= len(route.coast_tables):
        return
    x, cap = route.coast_tables[k].for_time(float(route.sched_arrival_s[k]) - t_dep_s)
    pack.coast_s[i, k] = x
    line = route.line_mrsp_v_mps
    if line is not None:
        idx = section_entries(route.mrsp_s_m, route.stop_s_m, k)
        pack.mrsp_v[i, idx] = np.minimum(line[idx], cap)
