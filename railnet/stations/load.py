"""Loading a station traffic scenario: the station area as a component the engine runs (as it runs signalling).

The services' itineraries are compiled to Routes on a virtual linear line (railnet.stations.virtual); the
component (:class:`StationParts`: graph, itineraries, virtual line, the interlocking's trains, formations) rides
on the :class:`railnet.scenario.Scenario` as ``station``. The engine (railnet.engine) runs it with ETCS
supervision enabled, its end of authority limited by the interlocking (railnet.stations.control), on the
station's network (railnet.stations.placement) when it has one. Nothing here imports the engine.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from railnet import paths
from railnet.errors import InputError, Problem
from railnet.io.loader import load_topology, load_vehicle, resolve_input
from railnet.io.yamlio import read_yaml
from railnet.model.base import validate
from railnet.model.line import Topology
from railnet.model.scenario import Run, ScenarioFile, StopSpec, TimetableProfile
from railnet.model.stationgraph import PathError, StationGraph, entry_port, exit_port
from railnet.physics.vehicle import VehicleParams
from railnet.stations.interlocking import TrainRoutes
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

    @property
    def has_network(self) -> bool:
        """Whether the area has a DC network to run on: the line's electrical part and the graph's."""
        return self.area.line.electrical is not None and self.graph.tg.electrical is not None


@dataclass
class StationLoad:
    """A station scenario read and checked: the engine's scenario file of the runs on the virtual line, that
    line's topology, the compiled vehicles and the station component (for :class:`railnet.scenario.Scenario`)."""

    spec: ScenarioFile
    topology: Topology
    vehicles: dict[str, VehicleParams]
    station: StationParts


def load_station_scenario(path: str | Path) -> StationLoad:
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
                   ) -> StationLoad:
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
    return StationLoad(eng_spec, vl.topology, vehicles, parts)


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
