"""The safety monitor: every step of every run, whether two trains share track.

After each step (the Python step and each tick of the compiled loop call the same kernel, :func:`monitor_tick`),
the trains occupying track (running, dwelling or stalled) are sorted along each track by their rear-most point.
Two trains overlap when one's extent [rear, front] reaches into the next one's; between consecutive trains of the
same running direction the clear gap (leader's rear to follower's front, m) is measured, and a follower whose gap
is shorter than its stopping distance at its service deceleration, v^2 / (2 a), is counted as inside it.

With signalling the overlap count is zero by construction (safe starts, fixed-block occupancy, movement
authorities to the rear of the train ahead); a run where it is not says so loudly. Without signalling (the
thesis's independent trains) overlaps are possible and are reported as a warning. Interventions, SPADs and EOA
trips come from the signalling events. Positions are head chainages [m], lengths [m], speeds [m/s].
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

LOG_ROWS = 4096      # overlap episodes kept with their time and place (the count goes on beyond)
DETAILS_SHOWN = 20   # overlap episodes listed in summary.json

# f: min gap [m], its time [s], its position [m], follower steps inside their stopping distance
# i: pair of the min gap (ids), episodes logged, episodes not logged (log full)
MonitorArrays = namedtuple("MonitorArrays", "f i last log idx lo hi track direction length decel")


def monitor_arrays(track_code: np.ndarray, direction: np.ndarray, length_m: np.ndarray,
                   decel_mps2: np.ndarray) -> MonitorArrays:
    """Fresh monitor state for trains on tracks ``track_code`` (ints) running ``direction`` (+1/-1)."""
    n = len(track_code)
    f = np.array([np.inf, np.nan, np.nan, 0.0])
    return MonitorArrays(f, np.array([-1, -1, 0, 0], dtype=np.int64), np.full(n, -1, dtype=np.int64),
                         np.zeros((LOG_ROWS, 5)), np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n),
                         np.ascontiguousarray(track_code, dtype=np.int64),
                         np.ascontiguousarray(direction, dtype=np.int64),
                         np.ascontiguousarray(length_m, dtype=float), np.ascontiguousarray(decel_mps2, dtype=float))


@njit(cache=True, error_model="numpy")
def monitor_tick(m, t_s, status, start_c, s, v):  # pragma: no cover - compiled
    """Check the positions at the end of a step ending at ``t_s`` [s] (see the module text); in place on ``m``."""
    n = s.shape[0]
    q = 0
    for k in range(n):
        if status[k] == 1 or status[k] == 2 or status[k] == 4:  # RUNNING, DWELL, STALLED: occupying track
            head = start_c[k] + m.direction[k] * s[k]
            tail = head - m.direction[k] * m.length[k]
            m.lo[k] = min(head, tail)
            m.hi[k] = max(head, tail)
            m.idx[q] = k
            q += 1
        else:
            m.last[k] = -1
    if q < 2:
        return
    key = np.empty(q)
    for a in range(q):
        key[a] = m.lo[m.idx[a]]
    order = np.argsort(key, kind="mergesort")
    tr = np.empty(q, dtype=np.int64)
    for a in range(q):
        tr[a] = m.track[m.idx[order[a]]]
    order = order[np.argsort(tr, kind="mergesort")]  # by track, then by rear-most point
    f, iv, log = m.f, m.i, m.log
    start = 0
    while start < q:
        t_code = m.track[m.idx[order[start]]]
        end = start
        while end < q and m.track[m.idx[order[end]]] == t_code:
            end += 1
        top = m.idx[order[start]]  # the train reaching furthest so far along this track
        m.last[top] = -1
        for a in range(start + 1, end):
            b = m.idx[order[a]]
            prev = m.idx[order[a - 1]]
            if m.lo[b] < m.hi[top] - 1e-6:
                if m.last[b] != top and m.last[top] != b:
                    if iv[2] < log.shape[0]:
                        r = iv[2]
                        log[r, 0], log[r, 1], log[r, 2] = t_s, b, top
                        log[r, 3], log[r, 4] = m.hi[top] - m.lo[b], m.lo[b]
                        iv[2] += 1
                    else:
                        iv[3] += 1
                m.last[b] = top
            else:
                m.last[b] = -1
                if m.direction[b] == m.direction[prev]:
                    gap = m.lo[b] - m.hi[prev]
                    if gap < f[0]:
                        f[0], f[1] = gap, t_s
                        f[2] = m.hi[prev]
                        iv[0], iv[1] = prev, b
                    follower = prev if m.direction[b] > 0 else b
                    vf = v[follower]
                    if vf > 0.0 and gap < vf * vf / (2.0 * m.decel[follower]):
                        f[3] += 1.0
            if m.hi[b] > m.hi[top]:
                top = b
        start = end


class SafetyMonitor:
    """The monitor's state for one run and its summary (``safety`` in summary.json)."""

    def __init__(self, ids: list[str], tracks: list[str], direction: np.ndarray, length_m: np.ndarray,
                 decel_mps2: np.ndarray, signalled: bool):
        names = sorted(set(tracks))
        self.ids = ids
        self.signalled = signalled
        self.arrays = monitor_arrays(np.array([names.index(t) for t in tracks], dtype=np.int64), direction,
                                     length_m, decel_mps2)

    def tick(self, t_s: float, status: np.ndarray, start_c: np.ndarray, s: np.ndarray, v: np.ndarray) -> None:
        """The Python step's call (the compiled loop calls :func:`monitor_tick` itself)."""
        monitor_tick(self.arrays, float(t_s), status, start_c, s, v)

    def events(self) -> list[tuple[float, int, str, float, str]]:
        """One ``overlap`` event per logged episode: (t_s, train index, event, position_m, detail)."""
        m = self.arrays
        return [(float(r[0]), int(r[1]), "overlap", float(r[4]),
                 f"overlaps {self.ids[int(r[2])]} by {r[3]:.1f} m") for r in m.log[: int(m.i[2])]]

    def summary(self, event_names: list[str]) -> dict:
        """``safety`` keys (docs/outputs.md) from the monitor and the run's event names."""
        m = self.arrays
        n_log = int(m.i[2])
        rows = m.log[:n_log]
        pairs = {tuple(sorted((int(a), int(b)))) for a, b in rows[:, 1:3]}
        details = [{"t_s": float(r[0]), "trains": [self.ids[int(r[2])], self.ids[int(r[1])]],
                    "position_m": float(r[4]), "overlap_m": float(r[3])} for r in rows[:DETAILS_SHOWN]]
        names = np.asarray(event_names, dtype=object)
        count = lambda name: int(np.count_nonzero(names == name))  # noqa: E731
        gap = float(m.f[0])
        out = {
            "signalled": self.signalled,
            "overlaps": len(pairs) + int(m.i[3]),
            "overlap_episodes": n_log + int(m.i[3]),
            "min_gap_m": gap if np.isfinite(gap) else None,
            "min_gap_at": (None if not np.isfinite(gap) else
                           {"t_s": float(m.f[1]), "position_m": float(m.f[2]),
                            "trains": [self.ids[int(m.i[0])], self.ids[int(m.i[1])]]}),
            "inside_stopping_distance_steps": int(m.f[3]),
            "spads": count("signal_spad"),
            "eoa_trips": count("trip"),
            "eb_interventions": count("emergency_brake"),
            "sb_interventions": count("service_brake"),
            "held_departures": count("departure_held"),
            "overlap_details": details,
        }
        return out


def safety_warning(safety: dict) -> str | None:
    """The terminal line for a run whose trains shared track (``safety`` of summary.json; None: they never did)."""
    n = int(safety.get("overlaps", 0) or 0)
    if n == 0:
        return None
    d = (safety.get("overlap_details") or [{}])[0]
    first = (f"first at t = {d['t_s']:.0f} s, km {d['position_m'] / 1000.0:.3f}: {' and '.join(d['trains'])}"
             if d else "")
    if safety.get("signalled"):
        return (f"SAFETY: {n} pair(s) of trains occupied the same track under signalling ({first}): a fault of "
                f"the simulated signalling; these results are not a valid operation")
    return (f"warning: without signalling, {n} pair(s) of trains overlapped on one track ({first}): the trains "
            f"run independently (the thesis's model), not as a real operation would")
