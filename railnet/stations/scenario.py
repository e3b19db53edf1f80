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
(turning back). Times are clock times or seconds.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from railnet.model.base import SafeId, SafeName, SignalId, Strict, bounded
from railnet.model.scenario import MAX_TIME_S, PowerSettings, VehicleRef
from railnet.model.timetable import ClockS, OptClockS, TimetableStop


def is_station_scenario(data: object) -> bool:
    """A scenario file's mapping describes station traffic: station_services, or timetable services with
    itineraries."""
    if not isinstance(data, dict):
        return False
    tt = data.get("timetable")
    return "station_services" in data or (isinstance(tt, dict) and isinstance(tt.get("services"), list) and any(
        isinstance(x, dict) and "itinerary" in x for x in tt["services"]))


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


class StationTimetable(Strict):
    services: list[StationTimetableService] = Field(min_length=1, max_length=10_000)


def timetable_services(tt: StationTimetable, boundaries: list[str]) -> tuple[list[StationService], list]:
    """The timetable form as station services, and (field, message) for each stop that cannot be placed."""
    out, bad = [], []
    for i, sv in enumerate(tt.services):
        where = f"timetable.services[{i}].stops"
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
        out.append(StationService(
            id=sv.id, vehicle=sv.vehicle, enter=first.departure, itinerary=sv.itinerary,
            stops=[PlatformStop(platform=st.platform, arrival=st.arrival, departure=st.departure,
                                min_dwell_s=st.min_dwell_s) for st in mid],
            start_platform=first.platform, end_platform=last.platform,
            arrival=last.arrival if last.platform is not None else None, formed_by=sv.formed_by,
            enter_from_km=sv.enter_from_km))
    return out, bad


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
            if s.formed_by is not None and s.start_platform is None:
                raise ValueError(f"station_services[{i}].start_platform: a service formed_by another starts on "
                                 "the platform where that one terminated")
        return self
