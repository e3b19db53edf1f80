"""A quick timing model of the interlocking: trains at constant speed through their itineraries, as simpy processes.

Each train runs at its own speed [m/s], stops dead at the end of its authority (the red start signal of its
next route) and at its platform stops (minimum dwell, held to the scheduled departure); the interlocking
releases each resource as the tail clears it and locks what has been requested. A train that ends in the area
(a terminating service at a platform) keeps its last sections for ``terminal_hold_s`` (stabled, then shunted
away); one leaving at a boundary clears the area one train length beyond the itinerary's end.

This is the interlocking's own test bench and a planner's quick capacity check (seconds for a day); the engine
runs the same :class:`~railnet.stations.interlocking.Interlocking` with full vehicle dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import simpy

from railnet.stations.interlocking import FCFS, Interlocking, TrainRoutes


@dataclass
class TimingResult:
    """Trajectories (per train: arrays of t [s] and head s [m]), route locks, events, and any deadlock."""

    t_s: list[np.ndarray]
    s_m: list[np.ndarray]
    il: Interlocking
    finished_s: np.ndarray
    deadlock: list[int] | None = None
    deadlock_t_s: float = np.nan
    waits_s: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per train: time held at red signals

    def occupation(self, i: int, lengths_m: list[float]) -> list[tuple[str, float, float]]:
        """(section, head enters [s], tail leaves [s]) of train i."""
        tr = self.il.trains[i]
        t, s = self.t_s[i], self.s_m[i]
        L = lengths_m[i]
        out = []
        for k, st in enumerate(tr.it.steps):
            a, b = tr.it.section_span(k)
            t_in = _first_time(t, s, a) if a > 0 else float(t[0])
            t_out = _first_time(t, s, b + L) if k < len(tr.it.steps) - 1 or s[-1] >= b + L - 1e-9 else \
                float(self.finished_s[i])
            out.append((st.section, t_in, min(t_out, float(self.finished_s[i]))))
        return out


def _first_time(t: np.ndarray, s: np.ndarray, x: float) -> float:
    k = int(np.searchsorted(s, x - 1e-9, side="left"))
    if k >= len(s):
        return np.inf
    if k == 0:
        return float(t[0])
    s0, s1, t0, t1 = s[k - 1], s[k], t[k - 1], t[k]
    return float(t1 if s1 == s0 else t0 + (x - s0) * (t1 - t0) / (s1 - s0))


def run_timing(trains: list[TrainRoutes], lengths_m: list[float], speeds_mps: list[float], depart_s: list[float],
               policy: str = FCFS, order_s: list[float] | None = None, terminal_hold_s: float = 300.0,
               until_s: float = 86_400.0, setting_s: float = 0.0) -> TimingResult:
    """Run the trains through the interlocking until all have finished, a deadlock, or ``until_s``
    (``setting_s``: route-setting time [s])."""
    env = simpy.Environment()
    il = Interlocking(trains, policy, order_s, setting_s)
    n = len(trains)
    ts: list[list[float]] = [[] for _ in range(n)]
    ss: list[list[float]] = [[] for _ in range(n)]
    finished = np.full(n, np.inf)
    waits = np.zeros(n)
    standing = np.zeros(n, dtype=bool)
    state = {"changed": env.event(), "deadlock": None, "dl_t": np.nan}
    done_all = env.event()
    remaining = [n]

    def changed() -> None:
        il.try_set(env.now)
        ev, state["changed"] = state["changed"], env.event()
        ev.succeed()

    def check_deadlock() -> None:
        cyc = il.deadlock(standing)
        if cyc is not None and state["deadlock"] is None:
            state["deadlock"], state["dl_t"] = cyc, env.now
            if not done_all.triggered:
                done_all.succeed()

    def train(i: int):
        yield env.timeout(depart_s[i])
        tr = trains[i]
        r = tr.it.route
        v = speeds_mps[i]
        t_wait0 = env.now
        while not il.can_enter(i, env.now):
            standing[i] = True
            check_deadlock()
            yield state["changed"]
        standing[i] = False
        waits[i] += env.now - t_wait0
        s = 0.0
        ts[i].append(env.now)
        ss[i].append(s)
        il.update(env.now, i, s)
        changed()
        stops = list(r.stop_s_m[:-1])
        k_stop = 0
        end = float(r.length_m)
        while s < end - 1e-9:
            eoa = il.eoa_s(i, env.now)
            marks = [end, eoa] + [x for _, x in il.held[i]] + ([stops[k_stop]] if k_stop < len(stops) else [])
            g = int(il.requested[i])
            if g < len(tr.legs):
                marks.append(tr.legs[g].request_s_m)
            nxt = min(x for x in marks if x > s + 1e-9) if any(x > s + 1e-9 for x in marks) else s
            if eoa <= s + 1e-9:  # at a red signal
                t0 = env.now
                t_clear = il.clears_at_s(i, env.now)
                if np.isfinite(t_clear):  # locked, being set
                    yield env.timeout(t_clear - env.now)
                else:
                    standing[i] = True
                    check_deadlock()
                    yield state["changed"]
                    standing[i] = False
                waits[i] += env.now - t0
                ts[i].append(env.now)
                ss[i].append(s)
                il.update(env.now, i, s)
                continue
            nxt = min(nxt, eoa)
            yield env.timeout((nxt - s) / v)
            s = nxt
            ts[i].append(env.now)
            ss[i].append(s)
            il.update(env.now, i, s)
            changed()
            if k_stop < len(stops) and abs(s - stops[k_stop]) < 1e-9:
                t_dep = env.now + float(r.stop_dwell_s[k_stop])
                sd = r.sched_departure_s
                if sd is not None and np.isfinite(sd[k_stop]):
                    t_dep = max(t_dep, float(sd[k_stop]))
                while env.now < t_dep - 1e-9:  # requests due during the dwell are made on time
                    g = int(il.requested[i])
                    t_req = tr.legs[g].request_t_s if g < len(tr.legs) else np.inf
                    yield env.timeout((t_dep if t_req <= env.now else min(t_dep, t_req)) - env.now)
                    il.update(env.now, i, s)
                    changed()
                ts[i].append(env.now)
                ss[i].append(s)
                k_stop += 1
        ends_at_edge = tr.legs[-1].route.end is None and r.stop_names[-1].endswith(":exit")
        if ends_at_edge and tr.it.runout_m == 0.0:  # (with a run-out the route already takes the tail out)
            L = lengths_m[i]
            yield env.timeout(L / v)
            ts[i].append(env.now)
            ss[i].append(end + L)
        else:
            yield env.timeout(terminal_hold_s)
        il.update(env.now, i, np.inf)
        il.finish(env.now, i)
        finished[i] = env.now
        changed()
        remaining[0] -= 1
        if remaining[0] == 0 and not done_all.triggered:
            done_all.succeed()

    for i in range(n):
        env.process(train(i))
    env.run(until=simpy.AnyOf(env, [done_all, env.timeout(until_s)]))
    return TimingResult([np.array(x) for x in ts], [np.array(x) for x in ss], il, finished, state["deadlock"],
                        state["dl_t"], waits)
