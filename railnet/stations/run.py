"""Loading and running a station traffic scenario with the engine's full dynamics.

The services' itineraries are compiled to Routes on a virtual linear line (railnet.stations.virtual); the
engine runs them with ETCS supervision enabled, its end of authority limited by the interlocking
(:class:`StationControl`: each step, releases behind the trains, requests due, routes locked, red start signals
as end of authority; entries held while the first sections are not free). In the ticks where the interlocking
has no work the engine's compiled loop runs with the authorities of its last call (:meth:`StationControl.hold`).
Results are the engine's usual ones plus the ``route_occupancy``, ``section_occupancy`` and
``platform_occupancy`` tables.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet import paths
from railnet.driving.driver import RUNNING
from railnet.errors import InputError, Problem
from railnet.io.loader import load_topology, load_vehicle, resolve_input
from railnet.io.yamlio import read_yaml
from railnet.model.base import validate
from railnet.model.line import Topology
from railnet.model.scenario import Run, ScenarioFile, StopSpec, TimetableProfile
from railnet.model.stationgraph import PathError, StationGraph, entry_port, exit_port
from railnet.physics.vehicle import VehicleParams
from railnet.scenario import Scenario
from railnet.signalling.authority import RED_GAP_M, RED_SPEED_MPS, AuthorityHold
from railnet.stations.interlocking import Interlocking, TrainRoutes
from railnet.stations.itinerary import CompiledItinerary, ItineraryStop, LinePrefix, compile_itinerary, line_prefix
from railnet.stations.scenario import (  # noqa: F401
    StationScenarioFile,
    is_station_scenario,
    timetable_field,
    timetable_services,
)
from railnet.stations.virtual import VIRTUAL_TRACK, VirtualLine, virtual_line


@dataclass
class StationParts:
    """What a station run needs beside the engine's scenario."""

    file: StationScenarioFile
    area: Topology
    graph: StationGraph
    itineraries: list[CompiledItinerary]
    virtual: VirtualLine
    trains: list[TrainRoutes]
    formed_by: list[int | None]
    lengths_m: list[float]


@dataclass
class StationScenario(Scenario):
    station: StationParts | None = field(default=None)


def load_station_scenario(path: str | Path) -> StationScenario:
    """Read and validate a station scenario; errors name the file and the field (exit 2 from the CLI)."""
    file = str(path)
    spec = validate(StationScenarioFile, read_yaml(path), file)
    base = Path(path).resolve().parent
    area = load_topology(resolve_input(spec.topology, base, paths.topologies_dir(), file, "topology", "topology"),
                         (file, "topology"))
    g = area.station_graph
    if g is None:
        raise InputError.single(file, "topology", f"{area.name} has no track_graph (a station area is needed)")
    if spec.timetable is None:
        return _load_services(spec, file, base, area, g)
    svcs, bad, heads, n_stops = timetable_services(spec.timetable, [b.id for b in g.tg.boundaries])
    if bad:
        raise InputError([Problem(file, f, m) for f, m in bad])
    try:
        spec = validate(StationScenarioFile, {**spec.model_dump(exclude={"timetable"}),
                                              "station_services": [x.model_dump() for x in svcs]}, file)
        return _load_services(spec, file, base, area, g)
    except InputError as e:  # name the fields as the user wrote them
        raise InputError([replace(q, path=timetable_field(q.path, heads, n_stops)) for q in e.problems]) from None


def _load_services(spec: StationScenarioFile, file: str, base: Path, area: Topology, g: StationGraph
                   ) -> StationScenario:
    """The station scenario of validated station services: vehicles, compiled itineraries, the virtual line."""
    vehicles: dict[str, VehicleParams] = {}
    probs: list[Problem] = []
    for key, ref in spec.vehicles.items():
        veh = load_vehicle(resolve_input(ref.file, base, paths.rollingstock_dir(), file, f"vehicles.{key}.file",
                                    "vehicle"), (file, f"vehicles.{key}.file"))
        try:
            vehicles[key] = VehicleParams.from_model(
                veh, ref.supply_system, None if ref.traction_power_kw is None else ref.traction_power_kw * 1e3,
                None if ref.auxiliary_power_kw is None else ref.auxiliary_power_kw * 1e3)
        except (KeyError, ValueError) as exc:
            probs.append(Problem(file, f"vehicles.{key}", str(exc).strip("'\"")))
    if probs:
        raise InputError(probs)
    its: list[CompiledItinerary] = []
    for i, s in enumerate(spec.station_services):
        where = f"station_services[{i}]"
        q = vehicles[s.vehicle]
        try:
            if s.itinerary.signals is not None:
                steps = g.path_by_signals(s.itinerary.signals)
            else:
                steps = g.path_by_sections(s.itinerary.sections or [])
        except PathError as e:
            key = "signals" if s.itinerary.signals is not None else "sections"
            probs.append(Problem(file, f"{where}.itinerary.{key}[{e.index}]", str(e)))
            continue
        stops = [ItineraryStop(st.platform, st.min_dwell_s, np.nan if st.arrival is None else st.arrival,
                               np.nan if st.departure is None else st.departure) for st in s.stops]
        prefix = None
        if s.enter_from_km is not None:
            prefix, msg = _line_prefix(area, g, steps[0], float(s.enter_from_km))
            if msg:
                probs.append(Problem(file, f"{where}.enter_from_km", msg))
                continue
        # a train leaving at a boundary runs on one train length, so its tail clears the graph before it stops
        out_port = exit_port(steps[-1].section, steps[-1].direction)
        runout = q.length_m if s.end_platform is None and g.boundary_at(out_port) is not None else 0.0
        suffix = None
        if s.exit_to_km is not None:
            suffix, msg = _line_suffix(area, g, out_port, float(s.exit_to_km))
            if msg:
                probs.append(Problem(file, f"{where}.exit_to_km", msg))
                continue
        try:
            its.append(compile_itinerary(g, steps, stops, q.length_m, q.max_speed_mps, s.start_platform,
                                         s.end_platform, prefix=prefix, runout_m=runout, suffix=suffix))
        except PathError as e:
            fld = f"stops[{e.index}].platform" if e.index >= 0 else (
                "start_platform" if s.start_platform and "start" not in str(e) and s.end_platform is None
                else ("end_platform" if s.end_platform else "start_platform"))
            probs.append(Problem(file, f"{where}.{fld}", str(e)))
    ids = [s.id for s in spec.station_services]
    formed_by = [None if s.formed_by is None else ids.index(s.formed_by) for s in spec.station_services]
    for i, (s, p) in enumerate(zip(spec.station_services, formed_by, strict=True)):
        if p is None:
            continue
        prev = spec.station_services[p]
        if prev.end_platform != s.start_platform:
            probs.append(Problem(file, f"station_services[{i}].start_platform",
                                 f"service {prev.id!r} ends at platform {prev.end_platform!r}, not at "
                                 f"{s.start_platform!r}"))
        if s.enter <= prev.enter:
            probs.append(Problem(file, f"station_services[{i}].enter", f"must be after the entry of {prev.id!r}"))
    if probs:
        raise InputError(probs)
    vl = virtual_line(its, name=f"{area.name} (station runs)")
    runs, routes = [], []
    for s, it, r in zip(spec.station_services, its, vl.routes, strict=True):
        origin = (f"{spec.station} {s.start_platform}" if s.start_platform
                  else _edge_name(g, entry_port(it.steps[0].section, it.steps[0].direction)))
        dest = (f"{spec.station} {s.end_platform}" if s.end_platform else
                _edge_name(g, _exit_port(it)))
        stops = [StopSpec(station=f"{spec.station} {st.platform}", dwell_s=st.min_dwell_s, arrival_s=st.arrival,
                          departure_s=st.departure, platform=st.platform) for st in s.stops]
        prof = TimetableProfile(kind="timetable", origin=origin, destination=dest, stops=stops,
                                arrival_s=s.arrival, origin_platform=s.start_platform,
                                destination_platform=s.end_platform)
        runs.append(Run(id=s.id, vehicle=s.vehicle, track=VIRTUAL_TRACK, depart_s=s.enter, profile=prof))
        names = [x.station for x in stops] + [dest]
        sa = r.sched_arrival_s.copy()
        sa[-1] = np.nan if s.arrival is None else s.arrival
        routes.append(_rename(r, names, sa))
    vl.routes = routes
    lengths = [vehicles[s.vehicle].length_m for s in spec.station_services]
    il = spec.interlocking
    trains = [TrainRoutes(g, it, L, il.approach_m, il.departure_lead_s, *_line_side(area, g, it))
              for it, L in zip(its, lengths, strict=True)]
    eng_spec = ScenarioFile(name=spec.name, description=spec.description, topology=spec.topology, dt_s=spec.dt_s,
                            until_s=spec.until_s, curve_formula=spec.curve_formula, power=spec.power,
                            vehicles=spec.vehicles, runs=runs, signalling={"enabled": True})
    parts = StationParts(spec, area, g, its, vl, trains, formed_by, lengths)
    return StationScenario(eng_spec, vl.topology, vehicles, file, {}, station=parts)


def _line_prefix(area: Topology, g: StationGraph, first, km: float) -> tuple[LinePrefix | None, str]:
    """The run from ``km`` on the line track joined at the boundary where the itinerary enters, or a message."""
    return _line_run(area, g, entry_port(first.section, first.direction), km, "enters")


def _line_suffix(area: Topology, g: StationGraph, port: str, km: float) -> tuple[LinePrefix | None, str]:
    """The run from the boundary at ``port`` to ``km`` on the line track joined there, or a message."""
    return _line_run(area, g, port, km, "leaves")


def _line_run(area: Topology, g: StationGraph, port: str, km: float, how: str) -> tuple[LinePrefix | None, str]:
    """The run between ``km`` and the boundary at ``port`` on the line track joined there (towards the boundary
    when the itinerary ``how`` = "enters" there, away from it when it "leaves"), or a message."""
    b = g.boundary_at(port)
    if b is None or b.track is None or b.km is None:
        return None, (f"the itinerary {how} at {port.replace(':', ' ')}, which is not a boundary joined to a "
                      "track of the line")
    up = b.line_towards == "increasing"
    if (km <= b.km) if up else (km >= b.km):
        return None, (f"must be {'beyond' if up else 'before'} the boundary {b.id} at km {b.km:g} on the line "
                      f"side ({'greater' if up else 'smaller'} km), got {km:g}")
    if km > area.line.length_km:
        return None, f"beyond the end of the line (km {area.line.length_km:g}), got {km:g}"
    return (line_prefix(area, b.track, km, b.km) if how == "enters" else line_prefix(area, b.track, b.km, km)), ""


def _line_side(area: Topology, g: StationGraph, it: CompiledItinerary) -> tuple:
    """The line's signals (id, chainage [m]) on the track in the running direction of a train's run on the line
    before the graph and after it, with the boundaries where it enters and leaves (``[]``, "line" without)."""
    def marks(run) -> list[tuple[str, float]]:
        sig = area.line.signalling
        want = "increasing" if run.sign > 0 else "decreasing"
        return [] if sig is None else [(sid, km * 1000.0) for t in sig.tracks if t.track == run.track
                                       and t.direction == want for sid, km in t.signal_list()]

    pre, post = it.prefix, it.suffix
    return ([] if pre is None else marks(pre), "line" if pre is None else
            g.boundary_at(entry_port(it.steps[0].section, it.steps[0].direction)).id,
            [] if post is None else marks(post), "line" if post is None else g.boundary_at(_exit_port(it)).id)


def _rename(r, names: list[str], sched_arr: np.ndarray):
    return replace(r, stop_names=names, sched_arrival_s=sched_arr)


def _exit_port(it: CompiledItinerary) -> str:
    return exit_port(it.steps[-1].section, it.steps[-1].direction)


def _edge_name(g: StationGraph, port: str) -> str:
    if (b := g.boundary_at(port)) is not None:
        return b.id
    for b in g.tg.buffer_stops:
        if b.port == port:
            return b.id
    return port.replace(":", " ")


class StationControl:
    """The interlocking in the engine's step: authority per train and the entry gate (see the module doc)."""

    def __init__(self, eng, parts: StationParts):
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


def simulate_station(scn: StationScenario, progress: Callable[[float], None] | None = None, **overrides: Any):
    """Run a station scenario: the engine with the interlocking; Results with the occupancy tables."""
    from railnet.engine.core import Engine, EngineConfig
    from railnet.engine.simulate import assemble
    from railnet.power.solver import PowerOptions

    t_start = time.perf_counter()
    parts = scn.station
    assert parts is not None
    spec = scn.spec
    dt_s = float(overrides.get("dt_s") or spec.dt_s)
    ps = spec.power
    opts = PowerOptions(max_voltage_v=ps.max_voltage_v, lv_limitation=ps.lv_limitation, lv_full_v=ps.lv_full_v,
                        lv_zero_v=ps.lv_zero_v, substation_limit=ps.substation_limit, simplified=ps.simplified)
    cfg = EngineConfig(dt_s=dt_s, until_s=overrides.get("until_s", spec.until_s), curve_formula=spec.curve_formula,
                       record=bool(overrides.get("record", True)), supply=overrides.get("supply", "ideal"),
                       power_options=opts, limiter_tau_s=ps.limiter_tau_s, limiter_gain=ps.limiter_gain,
                       signalling=spec.signalling, source=scn.source, tables=overrides.get("tables"))
    vehicles = [scn.vehicles[r.vehicle] for r in spec.runs]
    has_net = parts.area.line.electrical is not None and parts.graph.tg.electrical is not None
    use_net = overrides.get("supply", ps.supply) == "auto" and has_net
    # with the network, the engine's own (ideal-supply) recorder is replaced: it must not open the run's tables
    eng = Engine(scn.topology, vehicles, scheduled_routes(scn, dt_s), [r.depart_s for r in spec.runs],
                 [r.id for r in spec.runs], replace(cfg, tables=None) if use_net else cfg)
    if use_net:
        _station_network(eng, parts, cfg)
    ctl = StationControl(eng, parts)
    eng.signalling.authority = ctl.authority
    eng.signalling.entry_gate = ctl.entry_gate
    eng.signalling.hold = ctl.hold
    if cfg.compiled_loop:  # again, for the station's supply and hooks (ticks between interlocking work)
        from railnet.engine import core
        from railnet.engine.stretch import StretchRunner

        eng.stretch = StretchRunner(eng) if core.compiled_loop_applies(eng) else None
    out = eng.run(progress)
    for i in np.flatnonzero(np.isfinite(out.arrival_s) & ~ctl.done):  # arrived in the last step
        ctl._arrived(float(out.arrival_s[i]), int(i))
    res = assemble(scn, eng, out, t_start)
    if use_net:  # the substations are the station area's line and graph (the virtual line of assemble has none)
        from railnet.report.energy import add_energy_figures, substation_sites

        sites = substation_sites(parts.area) + [{"id": s.id, "km": None, "reversible": s.reversible}
                                                for s in parts.graph.tg.electrical.substations]
        add_energy_figures(res.summary, res.iter_chunks("substations"), parts.area, eng.cfg.storage_devices, sites)
    res.set_table("route_occupancy", route_occupancy(ctl, eng.ids))
    res.set_table("section_occupancy", section_occupancy(ctl, eng.ids))
    res.set_table("platform_occupancy", platform_occupancy(parts, _stops(res), out.simulated_s))
    from railnet.stations.figures import figure_writers

    res.figures = figure_writers(parts.graph, res, parts.virtual)
    res.summary["station"] = {
        "topology": parts.area.name, "policy": parts.file.interlocking.policy,
        "routes_locked": int(sum(1 for r in ctl.il.locks if not r.route.startswith("entry"))),
        "held_at_signals": {eng.ids[i]: float(ctl.wait_s[i]) for i in np.flatnonzero(ctl.wait_s > 0)},
        "deadlock": ctl.deadlock,
    }
    return res


def scheduled_routes(scn: StationScenario, dt_s: float) -> list:
    """The services' routes on the virtual line driven to their scheduled running times (coasting points and
    cruise caps of each section, and the plans for retiming at each departure), as a line timetable's are
    (railnet.engine.planning): without them every service ran at minimum time and stood early at its platform."""
    from railnet.engine.planning import Planner

    parts = scn.station
    assert parts is not None
    planner = Planner(scn, dt_s)
    out = []
    for run, r in zip(scn.spec.runs, parts.virtual.routes, strict=True):
        timed = r.sched_arrival_s is not None and np.isfinite(r.sched_arrival_s).any()
        out.append(planner.scheduled(r, scn.vehicles[run.vehicle], run.depart_s) if timed else r)
    return out


def _station_network(eng, parts: StationParts, cfg) -> None:
    """Swap the engine's ideal supply for the station area's network (the engine built for the virtual line
    knows no network): supply, recorder and booking as the engine makes them for a line with one."""
    from railnet.engine.booking import SupplyBook
    from railnet.engine.recorder import Recorder
    from railnet.stations.supply import StationSupply

    eng.supply = StationSupply(parts, cfg, eng.ids)
    eng.network = True
    eng.recorder = Recorder(eng.ids, [r.track for r in parts.virtual.routes], network=True, store=cfg.tables,
                            substation_ids=eng.supply.sub_ids)
    eng.book = SupplyBook(eng.supply, eng.n, cfg.record, eng.fleet.rheostat, eng.recorder)


def _stops(res) -> pd.DataFrame | None:
    try:
        return res.stops
    except (AttributeError, KeyError):
        return None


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
