"""The driver: commands for every train from its route (compiled per train with numba).

Minimum-time driving follows the lower of the static profile and the braking curves to every target
(service deceleration); braking on a curve uses the deceleration that lands exactly on the target,
v^2 / (2 s). Energy-saving driving coasts from a per-stop coasting point. Mission profiles brake by
request (Eq 4.1) from a position or on reaching the target speed.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railnet.driving.route import Route

# train status; STALLED: made no progress for the stall time while it should move (stays where it is)
WAITING, RUNNING, DWELL, DONE, STALLED = 0, 1, 2, 3, 4
_EPS = 1e-9
COAST_MIN_MPS = 30.0 / 3.6  # below 30 km/h a driver drives on rather than coasting [m/s]
# columns of a command row: a_cmd [m/s2], request [-] (NaN: none), coast, hold, on_curve (0/1),
# active target position [m] and speed [m/s]
C_ACMD, C_REQ, C_COAST, C_HOLD, C_CURVE, C_TS, C_TV = range(7)
N_CMD = 7


def _pack(rows: list[np.ndarray], pad: float) -> np.ndarray:
    k = max(1, max(len(r) for r in rows))
    out = np.full((len(rows), k), pad, dtype=float)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


class RoutePack:
    """Routes of N trains packed into padded 2-D arrays for the compiled driver."""

    def __init__(self, routes: list[Route], decel_mps2: np.ndarray):
        self.routes = routes
        self.n = len(routes)
        self.mrsp_s = _pack([r.mrsp_s_m for r in routes], np.inf)
        self.mrsp_v = _pack([r.mrsp_v_mps for r in routes], np.inf)
        # limit targets only; stops are handled through the next-stop index
        self.lim_s = _pack([r.target_s_m[r.target_v_mps > 0] for r in routes], np.inf)
        self.lim_v = _pack([r.target_v_mps[r.target_v_mps > 0] for r in routes], 0.0)
        self.stop_s = _pack([r.stop_s_m for r in routes], np.inf)
        self.dwell = _pack([r.stop_dwell_s for r in routes], 0.0)
        self.coast_s = _pack([r.coast_s_m for r in routes], np.inf)
        self.n_stops = np.array([len(r.stop_s_m) for r in routes])
        self.brake_at = np.array([r.brake_at_s_m for r in routes], dtype=float)
        self.brake_at_t = np.array([r.brake_at_t_s for r in routes], dtype=float)
        self.on_target = np.array([r.brake_on_target for r in routes])
        self.request = np.array([r.braking_request for r in routes], dtype=float)
        self.vcap = self.mrsp_v.max(axis=1, where=np.isfinite(self.mrsp_v), initial=0.0)
        # a route's own braking deceleration (eco braking) before the vehicle's service deceleration
        own = np.array([np.nan if r.braking_deceleration_mps2 is None else r.braking_deceleration_mps2
                        for r in routes], dtype=float)
        self.decel = np.ascontiguousarray(np.where(np.isnan(own), decel_mps2, own), dtype=float)
        self.direction = np.array([r.direction for r in routes], dtype=float)
        self.start_chainage = np.array([r.start_chainage_m for r in routes], dtype=float)

    def arrays(self) -> RouteArrays:
        """The routes as the compiled kernels take them (a named record of arrays, shared, not copied)."""
        return RouteArrays(self.mrsp_s, self.mrsp_v, self.lim_s, self.lim_v, self.stop_s, self.coast_s,
                           self.brake_at, self.request, self.decel, self.on_target, self.vcap, self.brake_at_t,
                           self.start_chainage, self.direction)


class RouteArrays(NamedTuple):
    """Per-train route data in running position s [m] from the origin: static limit steps (``mrsp_*``), limit
    targets (``lim_*``), stops, coasting points per stop, mission triggers (position ``brake_at``, request,
    braking on reaching ``vcap`` when ``on_target``, time ``brake_at_t``), service deceleration [m/s2] and the
    origin's chainage [m] with the running direction (+1 / -1)."""

    mrsp_s: np.ndarray
    mrsp_v: np.ndarray
    lim_s: np.ndarray
    lim_v: np.ndarray
    stop_s: np.ndarray
    coast_s: np.ndarray
    brake_at: np.ndarray
    request: np.ndarray
    decel: np.ndarray
    on_target: np.ndarray
    vcap: np.ndarray
    brake_at_t: np.ndarray
    start_c: np.ndarray
    direction: np.ndarray


@njit(cache=True, error_model="numpy", inline="always")
def mrsp_one(mrsp_s: np.ndarray, mrsp_v: np.ndarray, s: float) -> float:
    """Static speed limit [m/s] at running position ``s`` (breakpoints sorted, first -inf)."""
    k = 0
    for j in range(mrsp_s.shape[0]):
        if mrsp_s[j] <= s:
            k = j
        else:
            break
    return mrsp_v[k]


@njit(cache=True, error_model="numpy", inline="always")
def envelope_one(lim_s: np.ndarray, lim_v: np.ndarray, stop_s: float, d: float, s: float
                 ) -> tuple[float, float, float]:
    """Braking envelope at ``s``: (allowed v^2 [m2/s2], binding target position [m], its speed [m/s])."""
    e_lim, ts, tv = np.inf, np.inf, 0.0
    for j in range(lim_s.shape[0]):
        if lim_s[j] > s + 1e-6:
            e = lim_v[j] * lim_v[j] + 2.0 * d * (lim_s[j] - s)
            if e < e_lim:
                e_lim, ts, tv = e, lim_s[j], lim_v[j]
    e_stop = 2.0 * d * max(stop_s - s, 0.0)
    if e_stop <= e_lim:
        return e_stop, stop_s, 0.0
    return e_lim, ts, tv


@njit(cache=True, error_model="numpy", inline="always")
def command_one(mrsp_s, mrsp_v, lim_s, lim_v, stop_s, coast_s, request, d, s, v, next_stop, latched, hold, dur,
                out) -> None:  # pragma: no cover - compiled
    """Driver command for one train at (s [m], v [m/s]) for a phase of ``dur`` seconds, into ``out``."""
    k = min(next_stop, stop_s.shape[0] - 1)
    v_lim = mrsp_one(mrsp_s, mrsp_v, s)
    e, ts, tv = envelope_one(lim_s, lim_v, stop_s[k], d, s)
    on_curve = (v * v >= e - 1e-9 * (v * v + 1.0)) and (not hold) and v > 0.0
    dist = ts - s
    # below the limit: full acceleration (the event time ends the phase exactly when the limit is reached);
    # at the limit (within rounding): the acceleration that holds it
    a_track = np.inf if v_lim - v > 1e-6 else (v_lim - v) / max(dur, _EPS)
    a_cmd = a_track
    if on_curve:
        a_curve = -(v * v - tv * tv) / (2.0 * dist) if dist > _EPS else -np.inf
        a_cmd = min(a_curve, a_track)
    # coasting spends a timetable's supplement at speed: nobody coasts standing or at walking pace
    coast = (s >= coast_s[k]) and (not on_curve) and v <= v_lim and not hold and v > COAST_MIN_MPS
    # braking by request gives way to the braking curve of the next stop (the end of the line for a mission)
    # once the request is too weak to stop there
    by_request = latched and not on_curve
    out[C_ACMD] = a_cmd
    out[C_REQ] = request if by_request else np.nan
    out[C_COAST] = 1.0 if (coast and not latched) else 0.0
    out[C_HOLD] = 1.0 if hold else 0.0
    out[C_CURVE] = 1.0 if on_curve else 0.0
    out[C_TS] = ts
    out[C_TV] = tv


@njit(cache=True, error_model="numpy")
def first_root(a: float, b: float, c: float) -> float:
    """Smallest positive root of a t^2 + b t + c = 0 (inf if none)."""
    if abs(a) <= 1e-14:
        if b != 0.0:
            t = -c / b
            return t if t > 0 else np.inf
        return np.inf
    disc = b * b - 4.0 * a * c
    if disc < 0:
        return np.inf
    sq = np.sqrt(disc)
    q = -0.5 * (b + (sq if b >= 0 else -sq))
    r1 = q / a
    r2 = c / q if q != 0 else np.inf
    best = np.inf
    if r1 > 0:
        best = r1
    if 0 < r2 < best:
        best = r2
    return best


@njit(cache=True, error_model="numpy")
def time_to_position(s: float, v: float, a: float, s_p: float) -> float:
    """Time [s] until s + v t + a t^2 / 2 reaches s_p (inf if never, 0 if already there)."""
    delta = s_p - s
    if delta <= 0:
        return 0.0
    disc = v * v + 2.0 * a * delta
    if disc < 0 or not np.isfinite(delta):
        return np.inf
    den = v + np.sqrt(disc)
    return 2.0 * delta / den if den > 0 else np.inf


@njit(cache=True, error_model="numpy", inline="always")
def event_time_one(mrsp_s, mrsp_v, lim_s, lim_v, stop_s, coast_s, brake_at, d, s, v, a, cmd, next_stop, latched,
                   dur) -> float:  # pragma: no cover - compiled
    """Time within the phase at which one train's driving mode changes (inf if it does not)."""
    tau = np.inf
    hold = cmd[C_HOLD] > 0
    on_curve = cmd[C_CURVE] > 0
    if hold or latched:
        return tau
    tv = cmd[C_TV]
    if on_curve:
        # braking on a curve towards a lower limit: the limit speed is reached
        if tv > 0 and a < 0 and v + a * dur < tv:
            tau = (tv - v) / a
        return tau
    k = min(next_stop, stop_s.shape[0] - 1)
    v_lim = mrsp_one(mrsp_s, mrsp_v, s)
    if a > 0 and v < v_lim - 1e-9 and v + a * dur > v_lim:
        tau = (v_lim - v) / a  # the static limit is reached: cruise from there
    v_end = v + a * dur
    s_end = s + v * dur + 0.5 * a * dur * dur
    e_end, ts, tv_end = envelope_one(lim_s, lim_v, stop_s[k], d, s_end)
    if v_end > 0 and v_end * v_end > e_end:
        # accelerating, cruising or coasting into a braking curve
        c = v * v - tv_end * tv_end - 2.0 * d * (ts - s)
        t = first_root(a * (a + d), 2.0 * v * (a + d), c)
        tau = min(tau, min(t, dur) if np.isfinite(t) else 0.0)
    trig = np.inf
    if s < coast_s[k]:
        trig = coast_s[k]
    if s < brake_at and brake_at < trig:
        trig = brake_at
    tp = time_to_position(s, v, a, trig)
    if tp < dur and tp < tau:
        tau = tp
    return tau
