"""A train's route in its own running coordinate ``s`` [m] (0 at the start, increasing ahead).

Holds the most restrictive static speed profile (MRSP) with the train-length rule, the braking
targets (speed decreases and stops) and the stops with their dwell times.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from railnet.model.line import Topology


@dataclass
class Route:
    """Route data of one run, all in SI units, positions in the running coordinate."""

    track: str
    direction: int               # +1 running towards increasing chainage, -1 decreasing
    start_chainage_m: float
    length_m: float              # route end (final stop or end of line) in s
    mrsp_s_m: np.ndarray         # breakpoints, first is -inf
    mrsp_v_mps: np.ndarray       # limit from each breakpoint on
    target_s_m: np.ndarray       # braking targets: where the lower speed must be reached
    target_v_mps: np.ndarray
    stop_s_m: np.ndarray         # stops (intermediate and final), increasing
    stop_dwell_s: np.ndarray     # dwell at each stop (final: 0)
    stop_names: list[str] = field(default_factory=list)
    brake_at_s_m: float = np.inf  # mission: start braking by request here
    brake_on_target: bool = False  # mission: brake by request once the target speed is reached
    brake_at_t_s: float = np.inf  # mission: start braking by request at this time
    brake_after_run: str | None = None  # mission: start braking by request when this run has stopped
    braking_request: float = np.nan
    coast_s_m: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per stop: coast from here (inf: never)
    # timetable: scheduled arrival / departure [s] per stop (NaN: none), and per stop the running time [s]
    # that coasting from a point [m] gives on the section ending there (for retiming after each departure)
    sched_arrival_s: np.ndarray | None = None
    sched_departure_s: np.ndarray | None = None
    coast_tables: list | None = None  # railnet.driving.coasting.SectionPlan per stop
    line_mrsp_v_mps: np.ndarray | None = None  # the speed profile before cruise caps (timetabled runs)
    # the driver's braking deceleration to targets [m/s2] (a driving style's eco braking); None: the vehicle's
    # service deceleration. ETCS train data and the signalling driver keep the vehicle's.
    braking_deceleration_mps2: float | None = None

    def chainage(self, s_m: np.ndarray | float) -> np.ndarray | float:
        return self.start_chainage_m + self.direction * np.asarray(s_m)

    def mrsp_at(self, s_m: float) -> float:
        return float(self.mrsp_v_mps[np.searchsorted(self.mrsp_s_m, s_m, side="right") - 1])


def dwell_end(route: Route, k: int, t_arrive_s: float) -> float:
    """End of the dwell at stop k [s]: the minimum dwell after arrival, held until the scheduled departure."""
    t = t_arrive_s + float(route.stop_dwell_s[k])
    if route.sched_departure_s is not None and np.isfinite(route.sched_departure_s[k]):
        t = max(t, float(route.sched_departure_s[k]))
    return t


def limits_in_running_direction(topo: Topology, track: str, direction: int, start_chainage_m: float
                                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Static limit segments as (start_s, end_s, v) arrays in the running coordinate."""
    x, v = topo.speed_limit_profile(track)
    ends = np.concatenate([x[1:], [topo.length_m]])
    starts_s = direction * (x - start_chainage_m)
    ends_s = direction * (ends - start_chainage_m)
    lo, hi = np.minimum(starts_s, ends_s), np.maximum(starts_s, ends_s)
    order = np.argsort(lo)
    lo, hi, v = lo[order], hi[order], v[order]
    lo[0], hi[-1] = -np.inf, np.inf  # limits extend beyond the line ends
    return lo, hi, v


def mrsp_with_train_length(lo: np.ndarray, hi: np.ndarray, v: np.ndarray, length_m: float, vmax_mps: float
                           ) -> tuple[np.ndarray, np.ndarray]:
    """Lower envelope of limits where a restriction holds until the tail has left it.

    A limit on [lo, hi) restricts the head on [lo, hi + L). Returns breakpoints (first -inf) and values.
    """
    bps = np.unique(np.concatenate([lo, hi + length_m]))
    bps = bps[np.isfinite(bps)]
    edges = np.concatenate([[-np.inf], bps])
    vals = []
    for k in range(len(edges)):
        a = edges[k]
        b = edges[k + 1] if k + 1 < len(edges) else np.inf
        probe = (a + b) / 2 if np.isfinite(a) and np.isfinite(b) else (b - 1.0 if np.isfinite(b) else a + 1.0)
        covering = (lo <= probe) & (probe < hi + length_m)
        vals.append(min(vmax_mps, float(v[covering].min()) if covering.any() else np.inf))
    vals_a = np.array(vals)
    keep = np.concatenate([[True], vals_a[1:] != vals_a[:-1]])
    return edges[keep], vals_a[keep]


def braking_targets(mrsp_s: np.ndarray, mrsp_v: np.ndarray, stop_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Targets (position, speed) at every MRSP decrease and every stop, sorted by position."""
    dec = np.nonzero(mrsp_v[1:] < mrsp_v[:-1])[0] + 1
    s = np.concatenate([mrsp_s[dec], stop_s])
    v = np.concatenate([mrsp_v[dec], np.zeros(len(stop_s))])
    order = np.argsort(s, kind="stable")
    return s[order], v[order]
