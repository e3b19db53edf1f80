"""Station traffic scenarios: services through a station area's track graph, as a scenario file.

::

    name: Firenze station hour
    topology: firenze_station.yaml          # a topology with a track_graph
    station: Firenze                        # stop names in the outputs: "Firenze 3" for platform 3
    vehicles: {etr1000: etr1000.yaml}
    dt_s: 0.5
    interlocking: {policy: fcfs, approach_m: 1500, departure_lead_s: 30, terminal_hold_s: 600,
                   route_setting_s: 5}
    station_services:
      - id: FR9501
        vehicle: etr1000
        enter: "07:00"                      # starts at the outer end of its first section (or at start_platform)
        itinerary: {signals: [EE, X3W, BW]} # or {sections: [DE2, ME2, ...]}
        stops: [{platform: "3", arrival: "07:03", departure: "07:06", min_dwell_s: 60}]
      - {id: R1, vehicle: e464, enter: "07:10", itinerary: {signals: [EE, X2W]}, end_platform: "2",
         arrival: "07:14"}
      - {id: R2, vehicle: e464, formed_by: R1, start_platform: "2", enter: "07:25",
         itinerary: {signals: [X2E, BE]}}

A service ``formed_by`` another starts on the platform where that one terminated, once it has arrived
(turning back). Times are clock times or seconds. The same services can be written in the timetable's form
(``timetable: services:`` with itineraries and stops in running order) and as periodic ``timetable: patterns:``
(:class:`StationPattern`), which expand to services ``{id}_{HHMM}``.
"""

from __future__ import annotations

import re
from typing import Literal

from pydantic import Field, ValidationError, model_validator

from railnet.model.base import SafeId, SafeName, SignalId, Strict, bounded
from railnet.model.scenario import MAX_TIME_S, PowerSettings, VehicleRef
from railnet.model.timetable import (
    ClockS,
    DurationS,
    OptClockS,
    TimetableStop,
    check_window,
    pattern_count,
    pattern_departures,
    repetition_id,
    shifted_stops,
)


def is_station_scenario(data: object) -> bool:
    """A scenario file's mapping describes station traffic: station_services, or timetable services with
    itineraries."""
    if not isinstance(data, dict):
        return False
    tt = data.get("timetable")
    return "station_services" in data or (isinstance(tt, dict) and any(
        isinstance(tt.get(key), list) and any(isinstance(x, dict) and "itinerary" in x for x in tt[key])
        for key in ("services", "patterns")))


class ItinerarySpec(Strict):
    """A path through the track graph: the signals passed, or every section, in running order."""

    signals: list[SignalId] | None = Field(default=None, min_length=1)
    sections: list[SafeId] | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _one(self) -> ItinerarySpec:
        if (self.signals is None) == (self.sections is None):
            raise ValueError("signals: give signals or sections, not both or neither")
        return self


class PlatformStop(Strict):
    platform: SafeId
    arrival: OptClockS = None
    departure: OptClockS = None
    min_dwell_s: bounded(0.0, 86_400.0, "s") = 30.0  # type: ignore[valid-type]


class StationService(Strict):
    id: SafeId
    vehicle: SafeId
    enter: ClockS = Field(description="entry time at the first section (or departure from start_platform)")
    itinerary: ItinerarySpec
    stops: list[PlatformStop] = Field(default_factory=list)
    start_platform: SafeId | None = None
    end_platform: SafeId | None = None
    arrival: OptClockS = Field(default=None, description="scheduled arrival at end_platform")
    formed_by: SafeId | None = Field(default=None, description="the terminating service this one turns back")
    enter_from_km: bounded(0.0, 10_000.0, "km") | None = Field(  # type: ignore[valid-type]
        default=None, description="start at rest this far out on the line track joined at the itinerary's first "
                                  "boundary and run onto the itinerary at line speed")
    exit_to_km: bounded(0.0, 10_000.0, "km") | None = Field(  # type: ignore[valid-type]
        default=None, description="leave at the itinerary's last boundary onto the line track joined there and "
                                  "run on to this km (stopping there)")


class StationTimetableService(Strict):
    """A service in the timetable's own form: its stops in running order, the first and last at a boundary
    (``stop:`` the boundary's id) or on a platform (``platform:``), those between on platforms; converted to a
    :class:`StationService` (see :func:`timetable_services`)."""

    id: SafeId
    vehicle: SafeId
    itinerary: ItinerarySpec
    stops: list[TimetableStop] = Field(min_length=2)
    formed_by: SafeId | None = None
    enter_from_km: bounded(0.0, 10_000.0, "km") | None = None  # type: ignore[valid-type]
    exit_to_km: bounded(0.0, 10_000.0, "km") | None = None  # type: ignore[valid-type]


class StationPattern(Strict):
    """A periodic station service: departures ``from`` + ``offset`` + k ``every`` before ``until``, each a
    :class:`StationTimetableService` named ``{id}_{HHMM}`` whose stops' times are offsets from that departure
    (the first stop departs at 0). ``formed_by``: another pattern with as many repetitions, whose k-th service
    the k-th service of this one turns back."""

    id: SafeId
    vehicle: SafeId
    itinerary: ItinerarySpec
    every: DurationS = Field(gt=0)
    start: ClockS = Field(alias="from")
    until: ClockS
    offset: DurationS = 0.0
    stops: list[TimetableStop] = Field(min_length=2)
    formed_by: SafeId | None = None
    enter_from_km: bounded(0.0, 10_000.0, "km") | None = None  # type: ignore[valid-type]
    exit_to_km: bounded(0.0, 10_000.0, "km") | None = None  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _window(self) -> StationPattern:
        check_window(self.start, self.until)
        return self


MAX_STATION_SERVICES = 10_000


class StationTimetable(Strict):
    services: list[StationTimetableService] = Field(default_factory=list, max_length=MAX_STATION_SERVICES)
    patterns: list[StationPattern] = Field(default_factory=list, max_length=MAX_STATION_SERVICES)

    @model_validator(mode="after")
    def _some(self) -> StationTimetable:
        if not (self.services or self.patterns):
            raise ValueError("services: give services or patterns")
        n = len(self.services) + sum(pattern_count(p) for p in self.patterns)  # before expanding them
        if n > MAX_STATION_SERVICES:
            raise ValueError(f"patterns: {n:,} services in all, more than {MAX_STATION_SERVICES:,}; use a "
                             "longer every or a shorter from-until window")
        return self


def expand_station_patterns(tt: StationTimetable) -> tuple[list[StationTimetableService], list[str], list]:
    """The timetable's services, then every pattern's repetitions, with where each was written (field path)
    and (field, message) for a formed_by that cannot be paired."""
    out, heads, bad = list(tt.services), [f"timetable.services[{i}]" for i in range(len(tt.services))], []
    by_id = {p.id: p for p in tt.patterns}
    ids = [sv.id for sv in tt.services]
    for k, p in enumerate(tt.patterns):
        where = f"timetable.patterns[{k}]"
        src = by_id.get(p.formed_by) if p.formed_by is not None else None
        if p.formed_by is not None:
            if src is None or src is p:
                others = ", ".join(sorted(set(by_id) - {p.id})) or "none"
                bad.append((f"{where}.formed_by", f"must name another pattern ({others}), got {p.formed_by!r}"))
                continue
            if pattern_count(src) != pattern_count(p):
                bad.append((f"{where}.formed_by", f"pattern {src.id!r} has {pattern_count(src)} services, this one "
                                                  f"{pattern_count(p)}: each service turns back one of the other"))
                continue
        src_ids = _pattern_ids(src) if src is not None else []
        for j, (t, sid) in enumerate(zip(pattern_departures(p), _pattern_ids(p), strict=True)):
            out.append(StationTimetableService(id=sid, vehicle=p.vehicle, itinerary=p.itinerary,
                                               stops=shifted_stops(p.stops, t),
                                               formed_by=src_ids[j] if src is not None else None,
                                               enter_from_km=p.enter_from_km, exit_to_km=p.exit_to_km))
            heads.append(where)
            ids.append(sid)
    seen: set[str] = set()
    for sid, head in zip(ids, heads, strict=True):
        if sid in seen:
            bad.append((f"{head}.id", f"duplicate service id {sid!r}" + (
                " (a pattern's services are named {id}_{HHMM})" if ".patterns[" in head else "")))
        seen.add(sid)
    return out, heads, bad


def _pattern_ids(p: StationPattern) -> list[str]:
    first = p.stops[0].departure or 0.0
    return [repetition_id(p.id, t + first) for t in pattern_departures(p)]


def timetable_services(tt: StationTimetable, boundaries: list[str]
                       ) -> tuple[list[StationService], list, list[str], list[int]]:
    """The timetable form (services and expanded patterns) as station services, (field, message) for each stop
    that cannot be placed, and per service where it was written (field path) and its number of stops."""
    svcs, heads, bad = expand_station_patterns(tt)
    out: list[StationService] = []
    for sv, head in zip(svcs, heads, strict=True):
        where = f"{head}.stops"
        first, last, mid = sv.stops[0], sv.stops[-1], sv.stops[1:-1]
        for k, st in [(0, first), (len(sv.stops) - 1, last)]:
            if st.platform is None and st.stop not in boundaries:
                bad.append((f"{where}[{k}].stop", f"the first and last stop are a boundary of the track graph "
                                                  f"({', '.join(boundaries)}) or name a platform, got {st.stop!r}"))
        for k, st in enumerate(mid, start=1):
            if st.platform is None:
                bad.append((f"{where}[{k}].platform", "a stop inside the station area needs its platform"))
        if first.departure is None:
            bad.append((f"{where}[0].departure", "the first stop needs a departure (the entry time)"))
        if bad:
            continue
        try:
            out.append(StationService(
                id=sv.id, vehicle=sv.vehicle, enter=first.departure, itinerary=sv.itinerary,
                stops=[{"platform": st.platform, "arrival": st.arrival, "departure": st.departure,  # type: ignore[misc]
                        "min_dwell_s": st.min_dwell_s} for st in mid],
                start_platform=first.platform, end_platform=last.platform,
                arrival=last.arrival if last.platform is not None else None, formed_by=sv.formed_by,
                enter_from_km=sv.enter_from_km, exit_to_km=sv.exit_to_km))
        except ValidationError as e:  # a platform that is not an id, a repetition's time beyond the run's bound
            n_stops = [len(sv.stops)]
            for err in e.errors():
                loc = ".".join(str(x) if isinstance(x, str) else f"[{x}]" for x in err["loc"]).replace(".[", "[")
                bad.append((timetable_field(f"station_services[0].{loc}", [head], n_stops),
                            err["msg"].removeprefix("Value error, ")))
    return out, bad, heads, [len(sv.stops) for sv in svcs]


_SERVICE_FIELD = re.compile(r"station_services\[(\d+)\](?:\.(\w+)(?:\[(\d+)\])?)?(.*)")


def timetable_field(path: str, heads: list[str], n_stops: list[int]) -> str:
    """A station_services field path as the timetable form names it (``heads[i]``: where service i was written,
    ``timetable.services[j]`` or ``timetable.patterns[k]``): the first and last stops hold the start and end
    platforms, the entry time and the arrival; the stops between are those of station_services shifted by one."""
    m = _SERVICE_FIELD.fullmatch(path)
    if m is None:
        return path
    i, key, k, rest = int(m[1]), m[2], m[3], m[4]
    head = heads[i] if i < len(heads) else f"timetable.services[{i}]"
    last = n_stops[i] - 1 if i < len(n_stops) else 1
    if key == "stops" and k is not None:
        return f"{head}.stops[{int(k) + 1}]{rest}"
    mapped = {"start_platform": "stops[0].platform", "enter": "stops[0].departure",
              "end_platform": f"stops[{last}].platform", "arrival": f"stops[{last}].arrival"}
    if key in mapped:
        return f"{head}.{mapped[key]}{rest}"
    return head + ("" if key is None else f".{key}" + ("" if k is None else f"[{k}]")) + rest


class InterlockingSpec(Strict):
    policy: Literal["fcfs", "timetable"] = "fcfs"
    approach_m: bounded(0.0, 20_000.0, "m") = 1500.0  # type: ignore[valid-type]
    departure_lead_s: bounded(0.0, 3600.0, "s") = 30.0  # type: ignore[valid-type]
    terminal_hold_s: bounded(0.0, 86_400.0, "s") = 600.0  # type: ignore[valid-type]
    overlap_m: bounded(0.0, 500.0, "m") = 50.0  # type: ignore[valid-type]
    route_setting_s: bounded(0.0, 600.0, "s") = 5.0  # type: ignore[valid-type]


class StationScenarioFile(Strict):
    """A station traffic scenario file."""

    name: str
    description: str = ""
    notes: list[str] = Field(default_factory=list)
    topology: str
    station: SafeName = "Station"
    dt_s: bounded(0.001, 10.0, "s") = 0.5  # type: ignore[valid-type]
    until_s: bounded(0.0, MAX_TIME_S, "s", lo_open=True) | None = None  # type: ignore[valid-type]
    curve_formula: Literal["thesis", "roeckl"] = "thesis"
    power: PowerSettings = Field(default_factory=PowerSettings)
    vehicles: dict[SafeId, VehicleRef] = Field(min_length=1)
    interlocking: InterlockingSpec = Field(default_factory=InterlockingSpec)
    station_services: list[StationService] = Field(default_factory=list, max_length=10_000)
    timetable: StationTimetable | None = Field(default=None, description="the services in the timetable's form "
                                                                         "(instead of station_services)")

    @model_validator(mode="before")
    @classmethod
    def _short_refs(cls, v: object) -> object:
        if isinstance(v, dict) and isinstance(v.get("vehicles"), dict):
            v = dict(v)
            v["vehicles"] = {k: ({"file": x} if isinstance(x, str) else x) for k, x in v["vehicles"].items()}
        return v

    @model_validator(mode="after")
    def _refs(self) -> StationScenarioFile:
        if (self.timetable is None) == (not self.station_services):
            raise ValueError("station_services: give the services as station_services or as timetable.services, "
                             "one of them")
        ids = [s.id for s in self.station_services]
        for i, s in enumerate(self.station_services):
            if s.vehicle not in self.vehicles:
                raise ValueError(f"station_services[{i}].vehicle: unknown vehicle {s.vehicle!r}, expected one of "
                                 f"{sorted(self.vehicles)}")
            if ids.index(s.id) != i:
                raise ValueError(f"station_services[{i}].id: duplicate service id {s.id!r}")
            if s.formed_by is not None and (s.formed_by not in ids or s.formed_by == s.id):
                raise ValueError(f"station_services[{i}].formed_by: must name another service, got {s.formed_by!r}")
            if s.enter_from_km is not None and (s.start_platform is not None or s.formed_by is not None):
                raise ValueError(f"station_services[{i}].enter_from_km: a service starting on the line cannot "
                                 "also start on a platform (start_platform / formed_by)")
            if s.exit_to_km is not None and s.end_platform is not None:
                raise ValueError(f"station_services[{i}].exit_to_km: a service ending on a platform cannot also "
                                 "run out onto the line")
            if s.formed_by is not None and s.start_platform is None:
                raise ValueError(f"station_services[{i}].start_platform: a service formed_by another starts on "
                                 "the platform where that one terminated")
        return self
