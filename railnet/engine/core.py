"""The engine: N trains on one topology, each with its route, vehicle and departure time.

:class:`Engine` owns the train state and wires the parts together: the clock (railnet.engine.clock: simpy
ticks and the run's budget), the step (railnet.engine.step with the compiled kernels; railnet.engine.stretch runs
the ticks between simpy events in one compiled call where it applies), the supply and its
booking (railnet.engine.supply, railnet.engine.booking) and the recording (railnet.engine.recorder for the
trains table, railnet.engine.recording for events and the raw output). simpy schedules what happens at a
moment (departures, dwell ends); status changes (arrival, dwell, stall) are handled here.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import simpy

from railnet.driving.coasting import retime_section
from railnet.driving.driver import DONE, DWELL, RUNNING, STALLED, WAITING, RoutePack
from railnet.driving.route import Route, dwell_end
from railnet.engine.booking import SupplyBook
from railnet.engine.clock import MAX_SIMULATED_S, MAX_STEPS, STALL_TIME_S, check_budget, clock_process, tick_of
from railnet.engine.kernels import LineArrays, StepWork, TrainState
from railnet.engine.ledger import Ledger
from railnet.engine.recorder import Recorder
from railnet.engine.recording import EngineOutput, EventLog, StalledTrain, TrainEvent
from railnet.engine.safety import SafetyMonitor
from railnet.engine.step import Stepper
from railnet.engine.stretch import StretchRunner, compiled_loop_applies
from railnet.engine.supply import NetworkSupply
from railnet.model.line import Topology
from railnet.physics.resistance import curve_resistance_per_mille
from railnet.physics.vehicle import Fleet, VehicleParams
from railnet.signalling.clearance import Fleet as ClearanceFleet
from railnet.signalling.clearance import train_ahead

if TYPE_CHECKING:
    from railnet.stations.control import StationControl
    from railnet.stations.load import StationParts

ARRIVAL_TOLERANCE_M = 1.0


@contextmanager
def paused_gc() -> Iterator[None]:
    """No cyclic garbage collection while many acyclic objects are made at once (each collection would walk
    every object of the process; none of these can form a cycle)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()

__all__ = ["Engine", "EngineConfig", "EngineOutput", "TrainEvent"]


@dataclass
class EngineConfig:
    """Clock settings: step [s], optional end time [s], curve formula, whether to record time series; the
    supply; the run's bounds (time [s], steps) and stall time [s]; ``source`` names the input in errors."""

    dt_s: float = 0.5
    until_s: float | None = None
    curve_formula: str = "thesis"
    record: bool = True
    max_time_s: float = MAX_SIMULATED_S
    max_steps: int = MAX_STEPS
    stall_time_s: float = STALL_TIME_S
    source: str = "<scenario>"
    supply: str = "auto"  # auto: the topology's network when it has one; ideal: infinite receptive supply
    power_options: object | None = None  # railnet.power.PowerOptions
    limiter_tau_s: float = 0.0
    limiter_gain: float = 1.0
    storage_devices: list = field(default_factory=list)  # lineside railnet.model.storage.StorageDevice
    storage_source: str = "storage"
    signalling: object | None = None  # railnet.model.signalling.ScenarioSignalling (enabled) or None
    tables: object | None = None  # railnet.io.tables.TableStore the time series stream to; None: in memory
    compiled_loop: bool = True  # ticks between simpy events in one compiled call where the step allows it
    outages: list = field(default_factory=list)  # (substation id, from [s], to [s] or inf): railnet.engine.outages


def earliest_end_s(routes: list[Route], vehicles: list[VehicleParams], depart_s: list[float]) -> list[float]:
    """Per run, a lower bound [s] of its end: departure, its dwells, and its length at top speed."""
    return [float(d) + float(np.sum(r.stop_dwell_s)) + r.length_m / max(q.max_speed_mps, 1e-9)
            for r, q, d in zip(routes, vehicles, depart_s, strict=True)]


class Engine:
    """N trains on one topology, each with its route, vehicle and departure time."""

    def __init__(self, topo: Topology, vehicles: list[VehicleParams], routes: list[Route], depart_s: list[float],
                 ids: list[str], config: EngineConfig | None = None, station: StationParts | None = None):
        """``station``: a station area's component (railnet.stations.load.StationParts) when the routes run on
        its virtual line: its network is the supply, its interlocking the signalling's authority."""
        self.cfg = cfg = config or EngineConfig()
        self.horizon_s = check_budget(cfg.source, cfg.dt_s, cfg.until_s, earliest_end_s(routes, vehicles, depart_s),
                                      cfg.max_time_s, cfg.max_steps)
        self.topo = topo
        self.ids = ids
        self.fleet = Fleet(vehicles)
        self.pack = RoutePack(routes, self.fleet.service_decel)
        n = self.n = len(routes)
        self.state = TrainState.zeros(n)
        self.work = StepWork.zeros(n)
        self.held = np.zeros(n, dtype=bool)  # departure held because the start was occupied
        self.depart = np.array(depart_s, dtype=float)
        self.arrival = np.full(n, np.nan)
        self.stop_times: list[list[tuple[str, float, float]]] = [[] for _ in range(n)]
        self.stalled: list[StalledTrain] = []
        self.ledger = Ledger(n)
        self.fleet_arrays = self.fleet.arrays()
        self.route_arrays = self.pack.arrays()
        ex, ez = topo.elevation_profile
        cx, cr = topo.curve_profile
        pm = curve_resistance_per_mille(cr, cfg.curve_formula)
        xs = np.concatenate([cx, [max(topo.length_m, cx[-1]) + 1.0]])
        self.line_arrays = LineArrays(ex, ez, xs, np.concatenate([[0.0], np.cumsum(pm * np.diff(xs))]))
        sig = cfg.signalling
        self.signalling = None
        if sig is not None and getattr(sig, "enabled", False):
            from railnet.engine.signalling import SignallingControl

            self.signalling = SignallingControl(topo, routes, vehicles, ids, sig, cfg.storage_source)
        self.log = EventLog(ids, self.route_arrays.start_c, self.route_arrays.direction)
        tracks = [r.track for r in routes]
        self._tracks = np.array([str(t) for t in tracks], dtype=object)
        use_net = cfg.supply == "auto" and (topo.line.electrical is not None if station is None
                                            else station.has_network)
        # no network: the ideal receptive supply is integrated by the compiled advance itself
        self.supply: NetworkSupply | None = None
        if use_net and station is not None:
            from railnet.engine.station import StationSupply

            self.supply = StationSupply(station, cfg, ids)
        elif use_net:
            self.supply = NetworkSupply(
                topo, tracks, cfg.power_options, cfg.limiter_tau_s, cfg.limiter_gain,  # type: ignore[arg-type]
                cfg.storage_devices,
                {ids[i]: q.onboard_storage for i, q in enumerate(vehicles) if q.onboard_storage is not None},
                ids, cfg.storage_source)
        self.network = self.supply is not None
        self.recorder = Recorder(ids, tracks, network=use_net, store=cfg.tables,  # type: ignore[arg-type]
                                 substation_ids=self.supply.sub_ids if self.supply is not None else ())
        self.book = (SupplyBook(self.supply, n, cfg.record, self.fleet.rheostat, self.recorder)
                     if self.supply is not None else None)
        self.safety = SafetyMonitor(ids, tracks, self.route_arrays.direction, self.fleet.length_m,
                                    self.fleet.service_decel, self.signalling is not None)
        self.stepper = Stepper(self)
        self.station: StationControl | None = None
        if station is not None:  # the interlocking in the step (signalling is always on in a station run)
            from railnet.stations.control import StationControl

            assert self.signalling is not None
            self.station = ctl = StationControl(self, station)
            self.signalling.authority, self.signalling.entry_gate, self.signalling.hold = (
                ctl.authority, ctl.entry_gate, ctl.hold)
        self.stretch = StretchRunner(self) if cfg.compiled_loop and compiled_loop_applies(self) else None
        self.env = simpy.Environment()
        self.steps = 0
        self.idle_ticks = 0  # ticks the clock jumped over with no train on the network

    @property
    def v(self) -> np.ndarray:
        """Speeds [m/s] of the trains."""
        return self.state.v

    @property
    def s(self) -> np.ndarray:
        """Running positions [m] of the trains from their origins."""
        return self.state.s

    # -- simpy processes -------------------------------------------------------------------------------------
    def _at(self, t_s: float, i: int, status_from: int) -> simpy.events.Process:
        """At ``t_s`` [s], mark train ``i``'s status change as due inside its step (if still ``status_from``)."""
        st = self.state

        def proc():
            yield self.env.timeout(max(0, tick_of(t_s, self.cfg.dt_s) - self.env.now))
            if st.status[i] == status_from:
                st.pending[i] = t_s
        return self.env.process(proc())

    def _idle(self) -> bool:
        """No train is on the network and no status change is due: a step would change nothing (the network is
        not solved while no train is on it, as in :meth:`Stepper.step`)."""
        st = self.state
        k = st.status
        return bool(np.all(((k == WAITING) | (k == DONE)) & np.isinf(st.pending)))

    def _rest(self, tick: int, ticks: int) -> None:
        """Ticks the clock jumps over (no train on the network): storage devices still self-discharge."""
        self.idle_ticks += ticks
        if self.book is not None:
            self.book.idle(tick * self.cfg.dt_s, self.cfg.dt_s, ticks, self.ledger.J)

    def _busy(self) -> bool:
        """Something can still happen: a train waits, runs or dwells (statuses below DONE)."""
        return bool((self.state.status < DONE).any())

    def run(self, progress: Callable[[float], None] | None = None) -> EngineOutput:
        t0 = time.perf_counter()
        for i in range(self.n):
            self._at(float(self.depart[i]), i, WAITING)
        if self.supply is not None and self.cfg.outages:
            from railnet.engine.outages import start_outages

            start_outages(self.env, self.supply.net, self.cfg.outages, self.cfg.dt_s)
        counter = [0]
        clock = self.env.process(clock_process(self.env, self.cfg.dt_s, self.horizon_s, self._busy,
                                               self.stepper.step, progress, counter, self.stretch, self._idle,
                                               self._rest))
        self.env.run(until=clock)  # later departures or dwell ends never reached do not move the clock
        self.steps = counter[0]
        st, book = self.state, self.book
        not_departed = [self.ids[i] for i in np.flatnonzero(st.status == WAITING)]
        tables = self.recorder.close()
        for t, i, name, pos, detail in self.safety.events():  # trains that shared track: loud, in the event log too
            self.log.events.append(TrainEvent(t, self.ids[i], name, pos, np.nan, detail))
        events = sorted(self.log.events + self.signalling_events(), key=lambda e: e.t_s)
        return EngineOutput(
            trains=tables["trains"], ledger=self.ledger,
            events=events, safety=self.safety.summary([e.event for e in events]),
            idle_s=self.idle_ticks * self.cfg.dt_s,
            steps=self.steps, simulated_s=self.env.now * self.cfg.dt_s, arrival_s=self.arrival,
            depart_s=self.depart, stop_times=self.stop_times, max_speed_mps=st.vmax_seen, distance_m=st.s.copy(),
            wall_s=time.perf_counter() - t0, substations=tables["substations"],
            network=self.network, supply_totals={} if book is None else dict(book.totals),
            solver={} if book is None else dict(book.counts),
            pantograph_v=(np.inf, -np.inf) if book is None else book.v_pant,
            storage=tables["storage"],
            storage_summary={} if book is None else book.storage_summary(),
            rail_max_v=None if book is None else book.rail_max_v, brake_applications=st.brake_count.copy(),
            stalled=list(self.stalled), not_departed=not_departed, end_reason=self._end_reason())

    def _end_reason(self) -> str:
        k = self.state.status
        if (k == DONE).all():
            return "all trains arrived"
        if not np.any((k == WAITING) | (k == RUNNING) | (k == DWELL)):
            return "every train arrived or stalled: nothing else can happen"
        if self.cfg.until_s is not None:
            return "until_s reached"
        return f"time bound of a run reached ({self.horizon_s:.0f} s)"

    def signalling_events(self) -> list[TrainEvent]:
        if self.signalling is None:
            return []
        with paused_gc():  # tens of thousands of small records at once (aspect changes of a timetable)
            return [TrainEvent(*e) for e in self.signalling.events()]

    # -- status changes ---------------------------------------------------------------------------------------
    def event(self, t: float, i: int, name: str, detail: str = "") -> None:
        self.log.add(t, i, name, self.state.s[i], self.state.v[i], detail)

    def fleet_view(self) -> ClearanceFleet:
        """Where every train is now, for the interlocking's start and wait questions (railnet.signalling.clearance)."""
        st, rt = self.state, self.route_arrays
        k = st.status
        return ClearanceFleet(self._tracks, rt.direction, rt.start_c + rt.direction * st.s, self.fleet.length_m,
                              st.v, self.fleet.service_decel, (k == RUNNING) | (k == DWELL) | (k == STALLED))

    def stalls(self, t: float) -> None:
        """Trains newly flagged by the stall watch: a train held by the train ahead, itself moving or waiting,
        is waiting, not stalled (its watch starts again); any other stops taking part: status STALLED, an event,
        a summary entry with its cause (a deadlock when the trains holding each other close a circle)."""
        st = self.state
        new = [int(i) for i in np.flatnonzero(st.stalled & (st.status == RUNNING))]
        if not new:
            return
        fleet = self.fleet_view() if self.signalling is not None else None
        for i in new:
            if st.status[i] != RUNNING:  # already stopped as a member of a deadlock found before it
                continue
            since = float(st.anchor_t[i])
            cause, reason, members = self._stall_cause(i, t, since, fleet)
            if cause == "waiting":
                st.stalled[i] = False
                st.anchor_s[i], st.anchor_t[i] = st.s[i], t
                continue
            for k in members:
                st.status[k] = STALLED
                st.stalled[k] = True
                self.event(t, k, "stalled", reason)
                chain = float(self.route_arrays.start_c[k] + self.route_arrays.direction[k] * st.s[k])
                self.stalled.append(StalledTrain(self.ids[k], t, chain, reason, cause))

    def _stall_cause(self, i: int, t: float, since: float, fleet: ClearanceFleet | None
                     ) -> tuple[str, str, list[int]]:
        """(cause, reason, trains to stop) for train ``i``'s lack of progress since ``since`` [s]: cause
        ``waiting`` when it only waits behind a train that can still move; a deadlock stops its whole circle."""
        st = self.state
        if fleet is not None and st.v[i] <= 0.0:
            path = [i]
            j = train_ahead(self.signalling.blocks, fleet, i)
            while j >= 0 and j not in path:
                if st.status[j] == STALLED:
                    return "blocked", (f"held for {t - since:.0f} s behind stalled train {self.ids[j]}, which "
                                       f"cannot move"), [i]
                if not (st.v[j] <= 0.0 and st.status[j] == RUNNING):
                    return "waiting", "", []  # the train ahead moves or dwells: this one only waits its turn
                path.append(j)
                j = train_ahead(self.signalling.blocks, fleet, j)
            if j >= 0:  # the links close a circle: nobody in it can ever move
                circle = path[path.index(j):]
                who = " -> ".join(self.ids[k] for k in circle + [j])
                face = any(fleet.direction[a] != fleet.direction[b] for a, b in zip(circle, circle[1:] + [j],
                                                                                    strict=True))
                kind = "trains facing each other on one track" if face else "trains holding each other"
                return ("deadlock", f"deadlock: {kind}, each held by the next ({who}) for {t - since:.0f} s",
                        [k for k in circle if st.status[k] == RUNNING] + ([] if i in circle else [i]))
            if len(path) > 1:
                return "waiting", "", []  # queued behind a train standing at a signal, whose own watch decides
        if self.book is not None and self.book.last_curtailed_t[i] >= since:
            return "supply", (f"traction curtailed by the supply (lowest pantograph voltage of the run "
                              f"{self.book.v_pant[0]:.0f} V): no progress for {t - since:.0f} s"), [i]
        if st.v[i] <= 0.0:
            if fleet is not None and self.signalling.last is not None and self.signalling.last.a_cmd_mps2[i] <= 0.0:
                return ("held_at_signal", f"held at standstill by its signal or authority for {t - since:.0f} s",
                        [i])
            return "traction", (f"at standstill outside a stop for {t - since:.0f} s: traction does not overcome "
                                f"resistance and gradient"), [i]
        return "traction", f"advanced less than 1 m in {t - since:.0f} s", [i]

    def never_departed(self, i: int, t: float, j: int = -1) -> None:
        """Train ``i``'s departure has been held and what holds it will not move (train ``j``, stalled, or a station
        gate shut for the stall time): it is given up (status DONE without an arrival), reported as stalled at its
        start."""
        st = self.state
        st.status[i] = DONE
        st.pending[i] = np.inf
        reason = (f"never departed: start held for {t - self.depart[i]:.0f} s by stalled train {self.ids[j]}"
                  if j >= 0 else f"never departed: start held for {t - self.depart[i]:.0f} s")
        self.event(t, i, "stalled", reason)
        self.stalled.append(StalledTrain(self.ids[i], t, float(self.route_arrays.start_c[i]), reason,
                                         "never_departed"))

    def arrive(self, i: int, t: float) -> None:
        """Train ``i`` came to a stop at ``t`` [s]: end of a braking mission, a stop (dwell or arrival), or a
        standstill away from any stopping point."""
        st, pk = self.state, self.pack
        k = st.next_stop[i]
        if st.latched[i]:
            st.status[i] = DONE
            self.arrival[i] = t
            self.event(t, i, "stop", "end of braking by request")
            for j, r in enumerate(pk.routes):  # missions waiting for this train to stop
                if r.brake_after_run == self.ids[i]:
                    pk.brake_at_t[j] = min(pk.brake_at_t[j], t)
            return
        if k >= pk.n_stops[i] or abs(st.s[i] - pk.stop_s[i, k]) > ARRIVAL_TOLERANCE_M:
            # stopped at a signal: the section's time is lost, the driver drives on without coasting (coasting from a
            # restart would crawl, or roll away standing on a falling gradient)
            pk.coast_s[i, min(k, pk.n_stops[i] - 1)] = np.inf
            self.event(t, i, "standstill", "stopped away from a stopping point")
            return
        name = pk.routes[i].stop_names[k]
        st.next_stop[i] = k + 1
        if k + 1 >= pk.n_stops[i]:
            st.status[i] = DONE
            self.arrival[i] = t
            self.stop_times[i].append((name, t, np.nan))
            self.event(t, i, "arrive", name)
            return
        t_dep = dwell_end(pk.routes[i], k, t)  # minimum dwell, held until the scheduled departure
        retime_section(pk, i, k + 1, t_dep)  # late: minimum time; early: spend it coasting/cruising
        st.status[i] = DWELL
        self.stop_times[i].append((name, t, t_dep))
        self.event(t, i, "arrive", name)
        self._at(t_dep, i, DWELL)
