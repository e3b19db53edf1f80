"""An itinerary through the track graph compiled to the engine's 1-D :class:`railnet.driving.route.Route`.

The running coordinate ``s`` [m] starts at the train head's first position (a platform's stopping point or the
entry end of the first section) and grows along the path. Per piece of the path the compiled itinerary keeps
the section, its direction and the offset on it, so ``locate(s)`` gives (section, offset_m) and
``electrical_section(s)`` the contact-line section under the head. Speed limits are the sections' limits and the
switches' diverging speeds over their length behind the switch point, with the train-length rule of
:func:`railnet.driving.route.mrsp_with_train_length`; gradients and curves become profiles in ``s`` (elevation
[m] and radius [m]) shaped like the line profiles the engine reads by chainage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railnet.driving.route import Route, braking_targets, mrsp_with_train_length
from railnet.model.stationgraph import UP, PathError, StationGraph, Step
from railnet.units import KMH


@dataclass(frozen=True)
class ItineraryStop:
    """A stop on a platform: minimum dwell [s] and scheduled times [s] (NaN: none)."""

    platform: str
    dwell_s: float = 0.0
    arrival_s: float = np.nan
    departure_s: float = np.nan


@dataclass(frozen=True)
class LinePrefix:
    """A run on a linear track of the topology before the train enters the graph at a boundary: ``length_m``
    from chainage ``start_m`` (s = 0) to the boundary (s = length_m), chainage = start_m + sign * s; the line's
    static limits (lo, hi, v) [m, m/s], elevation (breakpoints [m], elevation [m]) and curves (from, to, radius
    [m]) in s."""

    track: str
    start_m: float
    sign: float
    length_m: float
    lim_lo_m: np.ndarray
    lim_hi_m: np.ndarray
    lim_v_mps: np.ndarray
    elev_s_m: np.ndarray
    elev_z_m: np.ndarray
    curves: tuple[tuple[float, float, float], ...]


def line_prefix(topo, track: str, start_km: float, boundary_km: float) -> LinePrefix:
    """The run on ``track`` of topology ``topo`` from ``start_km`` to the boundary at ``boundary_km``."""
    from railnet.driving.route import limits_in_running_direction

    c0, cb = start_km * 1000.0, boundary_km * 1000.0
    sign = 1.0 if cb >= c0 else -1.0
    length = abs(cb - c0)
    lo, hi, v = limits_in_running_direction(topo, track, int(sign), c0)
    keep = (hi > 0.0) & (lo < length)
    xs, zs = topo.elevation_profile
    inner = np.sort(xs[(xs > min(c0, cb)) & (xs < max(c0, cb))])
    pts = np.concatenate([[c0], inner if sign > 0 else inner[::-1], [cb]])
    es = np.abs(pts - c0)
    ez = np.interp(pts, xs, zs) - float(np.interp(c0, xs, zs))
    curves = []
    for c in topo.line.curves:
        a, b = sorted((sign * (c.from_km * 1000.0 - c0), sign * (c.to_km * 1000.0 - c0)))
        a, b = max(a, 0.0), min(b, length)
        if b > a:
            curves.append((a, b, float(c.radius_m)))
    return LinePrefix(track, c0, sign, length, lo[keep], hi[keep], v[keep], es, ez, tuple(sorted(curves)))


@dataclass
class CompiledItinerary:
    """A path through the graph in the running coordinate ``s`` [m] with its Route."""

    steps: list[Step]
    piece_s0_m: np.ndarray      # s where each step's section is entered (first: where the train starts)
    piece_off0_m: np.ndarray    # offset on the section at piece_s0 [m]
    piece_sign: np.ndarray      # +1 running up the section, -1 down
    route: Route
    elev_s_m: np.ndarray        # elevation profile in s: breakpoints [m] and elevation [m] (piecewise linear)
    elev_z_m: np.ndarray
    curve_s_m: np.ndarray       # radius profile in s: breakpoints [m] and radius [m] (inf: straight)
    curve_r_m: np.ndarray
    electrical_sections: list[str]  # per step
    prefix: LinePrefix | None = None  # the run on the line before the graph (s < prefix.length_m)
    runout_m: float = 0.0  # the run beyond the graph's edge at the end (s > route.length_m - runout_m)
    suffix: LinePrefix | None = None  # the run-out on the line's track joined at the edge (its s from the edge)

    @property
    def prefix_m(self) -> float:
        return 0.0 if self.prefix is None else self.prefix.length_m

    @property
    def length_m(self) -> float:
        return self.route.length_m

    def piece(self, s_m: np.ndarray | float) -> np.ndarray:
        """Index of the step under running position ``s``."""
        k = np.searchsorted(self.piece_s0_m, np.asarray(s_m, dtype=float), side="right") - 1
        return np.clip(k, 0, len(self.steps) - 1)

    def locate(self, s_m: float) -> tuple[str, float]:
        """(section, offset_m from its start) of running position ``s`` [m]."""
        k = int(self.piece(s_m))
        return self.steps[k].section, float(self.piece_off0_m[k] + self.piece_sign[k] * (s_m - self.piece_s0_m[k]))

    def electrical_section(self, s_m: float) -> str:
        return self.electrical_sections[int(self.piece(s_m))]

    def section_span(self, k: int) -> tuple[float, float]:
        """[s_enter, s_leave) of step k's section [m] in the running coordinate (the head's positions)."""
        g_end = self.piece_s0_m[k + 1] if k + 1 < len(self.steps) else self.route.length_m - self.runout_m
        return float(self.piece_s0_m[k]), float(g_end)

    def s_of(self, section_index: int, offset_m: float) -> float:
        """Running position of ``offset_m`` on step ``section_index``'s section."""
        k = section_index
        return float(self.piece_s0_m[k] + self.piece_sign[k] * (offset_m - self.piece_off0_m[k]))


def compile_itinerary(g: StationGraph, steps: list[Step], stops: list[ItineraryStop], train_length_m: float,
                      vmax_mps: float, start_platform: str | None = None, end_platform: str | None = None,
                      track_label: str | None = None, prefix: LinePrefix | None = None, runout_m: float = 0.0,
                      suffix: LinePrefix | None = None) -> CompiledItinerary:
    """Compile ``steps`` into a Route.

    The train starts at ``start_platform``'s stopping point (on the first step's section) or else at the entry
    end of the first section; it ends at ``end_platform``'s stopping point (on the last step's section; a stop
    with zero dwell is added there) or else at the exit end of the last section. ``stops``: intermediate
    platform stops in running order. PathError (index of the offending stop, or -1 for the end platforms)
    when a platform is not on the path in its running direction. With a ``prefix`` the train starts that far out
    on the line (s = 0 there) and enters the graph at s = prefix.length_m. ``runout_m``: a train leaving at the
    graph's edge runs on this far (level, at its last section's limit) and stops there, its tail clear of the edge.
    With a ``suffix`` (the run on the line's track joined at the edge, from the boundary on) it runs on the line
    instead, with the line's limits, gradients and curves, and stops at its end (``runout_m`` is its length).
    """
    if suffix is not None:
        runout_m = suffix.length_m
    n = len(steps)
    sign = np.array([1.0 if st.direction == UP else -1.0 for st in steps])
    lengths = np.array([g.sections[st.section].length_m for st in steps])
    off_entry = np.where(sign > 0, 0.0, lengths)
    off0 = off_entry.copy()
    if start_platform is not None:
        p = _platform_on(g, start_platform, steps[0], -1)
        off0[0] = p.stop_m(steps[0].direction)
    first_len = lengths[0] - off0[0] if sign[0] > 0 else off0[0]
    s0 = np.concatenate([[0.0], first_len + np.concatenate([[0.0], np.cumsum(lengths[1:])])[:-1]]) \
        if n > 1 else np.array([0.0])
    P = 0.0 if prefix is None else prefix.length_m
    s0 = s0 + P
    total = float(s0[-1] + (lengths[-1] - off0[-1] if sign[-1] > 0 else off0[-1]))

    def s_at(k: int, off: float) -> float:
        return float(s0[k] + sign[k] * (off - off0[k]))

    stop_s, dwell, names, arr, dep = [], [], [], [], []
    k_prev = 0
    for j, stp in enumerate(stops):
        ks = [k for k in range(k_prev, n) if g.platforms.get(stp.platform) is not None
              and g.platforms[stp.platform].section == steps[k].section]
        if not ks:
            raise PathError(j, f"platform {stp.platform!r} is not on the itinerary after the previous stop")
        k = ks[0]
        s = s_at(k, g.platforms[stp.platform].stop_m(steps[k].direction))
        if not (0.0 < s < total) or (stop_s and s <= stop_s[-1]):
            raise PathError(j, f"platform {stp.platform!r}: its stopping point is not ahead of the previous stop")
        stop_s.append(s)
        dwell.append(stp.dwell_s)
        names.append(stp.platform)
        arr.append(stp.arrival_s)
        dep.append(stp.departure_s)
        k_prev = k
    if end_platform is not None:
        p = _platform_on(g, end_platform, steps[-1], -1)
        total = s_at(n - 1, p.stop_m(steps[-1].direction))
        if stop_s and total <= stop_s[-1]:
            raise PathError(-1, f"end platform {end_platform!r} is not beyond the last stop")
    end_s = total + runout_m  # beyond the graph's edge: the tail clears it before the train stops
    stop_s.append(end_s)
    dwell.append(0.0)
    names.append(end_platform or f"{steps[-1].section}:exit")
    arr.append(np.nan)
    dep.append(np.nan)

    # static limits: one segment per section, then the diverging switch zones
    lo_l, hi_l, v_l = [], [], []
    if prefix is not None:
        lo_l += list(prefix.lim_lo_m)
        hi_l += list(np.minimum(prefix.lim_hi_m, P))
        v_l += list(prefix.lim_v_mps)
    for k, st in enumerate(steps):
        a = s0[k] if (k or prefix is not None) else -np.inf
        b = s0[k + 1] if k + 1 < n else (total if suffix is not None else np.inf)
        lim = g.sections[st.section].speed_limit_kmh
        lo_l.append(a)
        hi_l.append(b)
        v_l.append(np.inf if lim is None else lim * KMH)
        if st.switch is not None and st.switch[1] == "diverging":
            w = g.switches[st.switch[0]]
            # the switch point is at the section boundary; a facing move has the curved part ahead, a trailing
            # move behind (the train has come over it from the leg): hold the diverging speed on both sides
            lo_l.append(s0[k] - w.length_m)
            hi_l.append(s0[k] + w.length_m)
            v_l.append(w.diverging_speed_kmh * KMH)
    if suffix is not None:
        lo_l += list(total + np.maximum(suffix.lim_lo_m, 0.0))
        hi_l += list(total + suffix.lim_hi_m)
        v_l += list(suffix.lim_v_mps)
    ms, mv = mrsp_with_train_length(np.array(lo_l), np.array(hi_l), np.array(v_l), train_length_m, vmax_mps)
    ts, tv = braking_targets(ms, mv, np.array(stop_s))

    # gradient and curves as profiles in s (elevation continuous across sections)
    xs, zs, cs, rs = [0.0], [0.0], [0.0], [np.inf]
    if prefix is not None:
        xs, zs = [float(x) for x in prefix.elev_s_m], [float(z) for z in prefix.elev_z_m]
        for a, b, r in prefix.curves:
            cs += [a, b]
            rs += [r, np.inf]
    for k, st in enumerate(steps):
        sec = g.sections[st.section]
        a, b = (s0[k], s0[k + 1] if k + 1 < n else total)
        grade = sign[k] * sec.gradient_permille / 1000.0
        if b > a:
            xs.append(b)
            zs.append(zs[-1] + grade * (b - a))
        for c in sec.curves:
            ca, cb = sorted((s_at(k, c.from_m), s_at(k, c.to_m)))
            ca, cb = max(ca, a, 0.0), min(cb, b)
            if cb > ca:
                cs += [ca, cb]
                rs += [c.radius_m, np.inf]
    if suffix is not None:
        z_edge = zs[-1]
        xs += [float(total + x) for x in suffix.elev_s_m[1:]]
        zs += [float(z_edge + z) for z in suffix.elev_z_m[1:]]
        for a, b, r in suffix.curves:
            cs += [total + a, total + b]
            rs += [r, np.inf]
    elif runout_m > 0.0:
        xs.append(end_s)
        zs.append(zs[-1])
    order = np.argsort(np.array(cs), kind="stable")
    route = Route(track=track_label or steps[0].section, direction=1, start_chainage_m=0.0, length_m=end_s,
                  mrsp_s_m=ms, mrsp_v_mps=mv, target_s_m=ts, target_v_mps=tv, stop_s_m=np.array(stop_s),
                  stop_dwell_s=np.array(dwell), stop_names=names, coast_s_m=np.full(len(stop_s), np.inf),
                  sched_arrival_s=np.array(arr), sched_departure_s=np.array(dep))
    return CompiledItinerary(steps=steps, piece_s0_m=s0, piece_off0_m=off0, piece_sign=sign, route=route,
                             elev_s_m=np.array(xs), elev_z_m=np.array(zs), curve_s_m=np.array(cs)[order],
                             curve_r_m=np.array(rs)[order],
                             electrical_sections=[g.sections[st.section].electrical_section for st in steps],
                             prefix=prefix, runout_m=float(runout_m), suffix=suffix)


def _platform_on(g: StationGraph, pid: str, step: Step, index: int):
    p = g.platforms.get(pid)
    if p is None:
        raise PathError(index, f"unknown platform {pid!r}")
    if p.section != step.section:
        raise PathError(index, f"platform {pid!r} is on section {p.section!r}, not on {step.section!r}")
    return p
