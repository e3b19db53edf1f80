"""The station interlocking in the engine's step: each step releases behind the trains, requests due, routes
locked, red start signals as end of authority, entries held while the first sections are not free; in the ticks
where it has no work the engine's compiled loop runs with the authorities of its last call
(:meth:`StationControl.hold`, railnet.signalling.authority). The engine calls it through its signalling's
``authority`` / ``entry_gate`` / ``hold`` hooks; it reads the engine through :class:`Host` (no engine import).
After the run, :func:`occupancy_tables` and :meth:`StationControl.summary` give the station's outputs.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import pandas as pd

from railnet.driving.driver import RUNNING
from railnet.signalling.authority import RED_GAP_M, RED_SPEED_MPS, AuthorityHold
from railnet.stations.interlocking import Interlocking
from railnet.stations.load import StationParts


class Host(Protocol):
    """What the interlocking reads of the engine running it and calls on it."""

    ids: list[str]
    arrival: np.ndarray  # arrival times [s] (NaN: not arrived)
    state: Any  # railnet.engine.kernels.TrainState (status per train)
    env: Any  # the simpy Environment, counting ticks of cfg.dt_s
    cfg: Any  # railnet.engine.core.EngineConfig (dt_s)

    def event(self, t: float, i: int, name: str, detail: str = "") -> None: ...


class StationControl:
    """The interlocking in the engine's step: authority per train and the entry gate (see the module doc)."""

    def __init__(self, eng: Host, parts: StationParts):
        f = parts.file.interlocking
        self.eng = eng
        self.parts = parts
        n = len(parts.trains)
        order = [float(s.enter) for s in parts.file.station_services]
        self.il = Interlocking(parts.trains, f.policy, order, f.route_setting_s)
        self.hold_s = float(f.terminal_hold_s)
        self.overlap_m = float(f.overlap_m)
        self.seen = np.zeros(n, dtype=bool)
        self.done = np.zeros(n, dtype=bool)
        self.finished = np.zeros(n, dtype=bool)
        self.succ = {p: i for i, p in enumerate(parts.formed_by) if p is not None}
        self.at_red = np.zeros(n, dtype=bool)
        self.red_since = np.full(n, np.nan)
        self.wait_s = np.zeros(n)
        self.deadlock: dict | None = None
        self._next_dl = 0.0
        self._eoa = np.full(n, np.inf)
        self._hold: AuthorityHold | None = None
        self._hold_changes = -1

    def _log(self, t: float, i: int, name: str, detail: str) -> None:
        self.eng.event(t, i, name, detail)

    def authority(self, t_s: float, s_m: np.ndarray, v_mps: np.ndarray, on_track: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
        il = self.il
        n0 = len(il.events)
        on = np.flatnonzero(on_track).tolist()
        for i in on:
            il.update(t_s, i, float(s_m[i]))
        self.seen |= on_track
        gone = self.seen & ~on_track & ~self.done
        if gone.any():
            for i in np.flatnonzero(gone).tolist():
                t_arr = float(self.eng.arrival[i])
                self._arrived(t_arr if np.isfinite(t_arr) else t_s, i)
        il.try_set(t_s)
        for t, i, name, detail in il.events[n0:]:
            self._log(t, i, name, detail)
        eoa = self._eoa
        for i in on:
            eoa[i] = il.eoa_s(i, t_s)
        red = on_track & (self.eng.state.status == RUNNING) & (v_mps < RED_SPEED_MPS) & (eoa - s_m < RED_GAP_M)
        if (red != self.at_red).any():
            for i in np.flatnonzero(red & ~self.at_red).tolist():
                self.red_since[i] = t_s
                self._log(t_s, i, "held_at_signal", self.parts.trains[i].legs[il.eoa_leg(i, t_s)].route.start or "")
            for i in np.flatnonzero(~red & self.at_red).tolist():
                self.wait_s[i] += t_s - self.red_since[i]
                self._log(t_s, i, "signal_cleared", f"waited {t_s - self.red_since[i]:.1f} s")
            self.at_red = red
        if self.deadlock is None and t_s >= self._next_dl and red.any():
            self._next_dl = t_s + 10.0
            cyc = il.deadlock(standing=red)
            if cyc is not None:
                ids = self.eng.ids
                self.deadlock = {"t_s": float(t_s), "trains": [ids[i] for i in cyc]}
                for i in cyc:
                    self._log(t_s, i, "deadlock", "waiting in a cycle: " + " -> ".join(ids[j] for j in cyc))
        out = eoa.copy(), eoa + self.overlap_m
        self._hold = self._held(t_s, out, on_track, on)
        self._hold_changes = il.changes
        return out

    def _held(self, t_s: float, out: tuple[np.ndarray, np.ndarray], on_track: np.ndarray, on: list[int]
              ) -> AuthorityHold:
        """What this call returned, with the interlocking's next points (railnet.signalling.authority)."""
        il = self.il
        clears = np.full(len(on_track), np.inf)
        for i in on:
            clears[i] = il.clears_at_s(i, t_s)
        return AuthorityHold(out[0].copy(), out[1].copy(), on_track.copy(), np.array(il._rel_s, dtype=float),
                             np.array(il._req_s, dtype=float), np.array(il._req_t, dtype=float), clears,
                             self.at_red.copy(),
                             np.array([self._next_dl if self.deadlock is None else np.inf], dtype=float))

    def hold(self) -> AuthorityHold | None:
        """The authorities of the last call and when they expire, for the compiled loop; None where Python must
        run the interlocking first (it changed since that call: an entry, a train leaving, a terminal hold's end)."""
        return self._hold if self._hold is not None and self._hold_changes == self.il.changes else None

    def _arrived(self, t_s: float, i: int) -> None:
        """Train i has left the engine: out at the graph's edge (its tail one length behind: released now), or
        terminated on a platform (held for its successor, or stabled for terminal_hold_s)."""
        self.done[i] = True
        at_edge = self.parts.file.station_services[i].end_platform is None
        if at_edge:
            self._finish(t_s, i)
        elif i not in self.succ:
            self.eng.env.process(self._stable(i, t_s))

    def _stable(self, i: int, t_arr_s: float):
        yield self.eng.env.timeout(max(t_arr_s + self.hold_s - self.eng.env.now * self.eng.cfg.dt_s, 0.0)
                                   / self.eng.cfg.dt_s)  # the engine's simpy clock counts ticks
        self._finish(t_arr_s + self.hold_s, i)

    def _finish(self, t_s: float, i: int) -> None:
        if not self.finished[i]:  # changes the interlocking: withdraws the held authorities (hold())
            self.il.update(t_s, i, np.inf)
            self.il.finish(t_s, i)
            self.finished[i] = True

    def entry_gate(self, i: int, t_s: float) -> bool:
        self._hold = None
        p = self.parts.formed_by[i]
        if p is not None:
            if not self.done[p]:
                return False
            self._finish(t_s, p)  # the terminated train becomes this one: its sections pass over
        ok = self.il.can_enter(i, t_s)
        if ok:
            self.seen[i] = True
        return ok

    def finish_run(self, arrival_s: np.ndarray) -> None:
        """After the engine's run: trains that arrived in its last step leave the interlocking too."""
        for i in np.flatnonzero(np.isfinite(arrival_s) & ~self.done):
            self._arrived(float(arrival_s[i]), int(i))

    def summary(self) -> dict[str, Any]:
        """summary.json ``station``: area, policy, routes locked, time held at signals per train, deadlock."""
        ids = self.eng.ids
        return {
            "topology": self.parts.area.name, "policy": self.parts.file.interlocking.policy,
            "routes_locked": int(sum(1 for r in self.il.locks if not r.route.startswith("entry"))),
            "held_at_signals": {ids[i]: float(self.wait_s[i]) for i in np.flatnonzero(self.wait_s > 0)},
            "deadlock": self.deadlock,
        }


def occupancy_tables(ctl: StationControl, stops: pd.DataFrame | None, end_s: float) -> dict[str, pd.DataFrame]:
    """The station's tables of a run: route, section and platform occupancy (``stops``: the run's stops table)."""
    ids = ctl.eng.ids
    return {"route_occupancy": route_occupancy(ctl, ids), "section_occupancy": section_occupancy(ctl, ids),
            "platform_occupancy": platform_occupancy(ctl.parts, stops, end_s)}


def route_occupancy(ctl: StationControl, ids: list[str]) -> pd.DataFrame:
    """One row per route locked: train, route, start and end signal, locked and fully released times [s]."""
    rows = []
    for rec in ctl.il.locks:
        leg = next(lg for lg in ctl.il.trains[rec.train].legs if lg.route.id == rec.route)
        rows.append({"train_id": ids[rec.train], "route": rec.route, "start_signal": leg.route.start or "",
                     "end_signal": leg.route.end or "",
                     "sections": " ".join(list(leg.route.sections) + [f"block:{b}" for b in leg.route.blocks]),
                     "locked_s": rec.locked_s, "set_s": rec.set_s, "released_s": rec.released_s})
    return pd.DataFrame(rows, columns=["train_id", "route", "start_signal", "end_signal", "sections", "locked_s",
                                       "set_s", "released_s"])


def section_occupancy(ctl: StationControl, ids: list[str]) -> pd.DataFrame:
    """One row per section or switch point held: resource, train, locked and released times [s]."""
    rows = [{"resource": r, "train_id": ids[i], "locked_s": a, "released_s": b} for r, i, a, b in
            ctl.il.resource_log]
    return pd.DataFrame(rows, columns=["resource", "train_id", "locked_s", "released_s"])


def platform_occupancy(parts: StationParts, stops: pd.DataFrame, end_s: float) -> pd.DataFrame:
    """One row per platform stop: platform, service, actual arrival and departure [s] (NaN: not reached/left)."""
    rows = []
    if stops is not None and len(stops):
        for r in stops.itertuples(index=False):
            if r.platform is None or (isinstance(r.platform, float) and np.isnan(r.platform)):
                continue
            rows.append({"platform": str(r.platform), "service_id": r.service_id,
                         "arrival_s": r.actual_arrival_s, "departure_s": r.actual_departure_s,
                         "scheduled_arrival_s": r.scheduled_arrival_s,
                         "scheduled_departure_s": r.scheduled_departure_s})
    return pd.DataFrame(rows, columns=["platform", "service_id", "arrival_s", "departure_s", "scheduled_arrival_s",
                                       "scheduled_departure_s"])
