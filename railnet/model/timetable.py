"""Timetables as planners write them: services with scheduled stops, periodic patterns, driving styles.

Times are clock times ``HH:MM[:SS]`` (hours may pass 24, as in GTFS) or seconds; inside a pattern they
are offsets from the departure of each repetition. Everything is converted to seconds here; the
expansion into the engine's runs is :func:`railnet.model.scenario.expand_services` (pure). CSV and GTFS forms
are read by :mod:`railnet.io.timetable_csv` and :mod:`railnet.io.gtfs` into the same :class:`Service` objects.
"""

from __future__ import annotations

import datetime
import difflib
import math
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BeforeValidator, Field, field_validator, model_validator

from railnet.errors import Problem
from railnet.model.base import Strict

if TYPE_CHECKING:
    from railnet.model.line import Topology

_CLOCK = re.compile(r"^\s*(\d{1,3}):([0-5]\d)(?::([0-5]\d(?:\.\d+)?))?\s*$")
_DURATION = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*(s|sec|min|h)\s*$")
DEFAULT_MIN_DWELL_S = 30.0
MAX_CLOCK_S = 7 * 86400.0  # clock times and durations: the time bound of a run (railnet.engine.clock)


def parse_clock(value: Any) -> float:
    """Seconds [s] from ``HH:MM``, ``HH:MM:SS`` (hours may exceed 23) or a number of seconds."""
    if isinstance(value, bool):
        raise ValueError(f"expected a clock time HH:MM[:SS] or seconds, got {value!r}")
    if isinstance(value, (int, float)):
        x = float(value)
    elif isinstance(value, str):
        m = _CLOCK.match(value)
        if m is None:
            try:
                x = float(value)
            except ValueError:
                raise ValueError(f"expected a clock time HH:MM[:SS] or seconds, got {value!r}") from None
        else:
            x = int(m.group(1)) * 3600.0 + int(m.group(2)) * 60.0 + float(m.group(3) or 0.0)
    else:
        raise ValueError(f"expected a clock time HH:MM[:SS] or seconds, got {value!r}")
    if not math.isfinite(x) or x < 0:
        raise ValueError(f"a time must be finite and >= 0 s, got {value!r}")
    if x > MAX_CLOCK_S:
        raise ValueError(f"a time must be within 0 .. {MAX_CLOCK_S:.0f} s (168:00, the 7-day bound of a run), "
                         f"got {value!r}")
    return x


def parse_duration(value: Any) -> float:
    """Seconds [s] from ``5 min``, ``300 s``, ``1 h``, ``HH:MM[:SS]`` or a number of seconds."""
    if isinstance(value, str):
        m = _DURATION.match(value)
        if m is not None:
            return float(m.group(1)) * {"s": 1.0, "sec": 1.0, "min": 60.0, "h": 3600.0}[m.group(2)]
    try:
        return parse_clock(value)
    except ValueError:
        raise ValueError(f"expected a duration such as '5 min', '300 s', 'HH:MM[:SS]' or seconds, "
                         f"got {value!r}") from None


def check_window(start_s: float, until_s: float) -> None:
    """A pattern's ``from`` .. ``until`` window [s] must not be empty (ValueError naming ``until``)."""
    if until_s <= start_s:
        raise ValueError(f"until: must be after from ({format_clock(start_s)}), got {format_clock(until_s)}")


def format_clock(t_s: float) -> str:
    """``HH:MM`` or ``HH:MM:SS`` of a time in seconds (for service names and messages)."""
    t = int(round(t_s))
    h, m, s = t // 3600, (t // 60) % 60, t % 60
    return f"{h:02d}:{m:02d}" if s == 0 else f"{h:02d}:{m:02d}:{s:02d}"


def _opt_clock(v: Any) -> Any:
    return None if v is None or (isinstance(v, str) and not v.strip()) else parse_clock(v)


ClockS = Annotated[float, BeforeValidator(parse_clock)]
OptClockS = Annotated[float | None, BeforeValidator(_opt_clock)]
DurationS = Annotated[float, BeforeValidator(parse_duration)]


class DrivingStyle(Strict):
    """How a service is driven, without copying its vehicle file.

    Braking: ``braking_deceleration_mps2`` replaces the vehicle's service deceleration; or
    ``braking_request`` (0-1] asks for that share of the vehicle's pneumatic-brake deceleration (its
    maximum friction force over the inertial mass); or ``braking: eco``: brake no harder than the electric brake
    alone sustains from the vehicle's top speed down to 30 km/h (so that the braking energy goes through the
    motors; railnet.physics.braking), at most the service deceleration, for the route's stops and speed limits.
    Coasting: ``supplement_percent`` of extra running time spent by coasting (added to what the scheduled times
    leave). Eco cruise: cruise at ``cruise_fraction`` of each line speed limit and at most ``max_cruise_kmh``.
    """

    braking_deceleration_mps2: float | None = Field(default=None, gt=0, le=3)
    braking_request: float | None = Field(default=None, gt=0, le=1)
    braking: Literal["service", "eco"] | None = Field(
        default=None, description="service: the vehicle's service deceleration; eco: the electric brake's capability")
    supplement_percent: float | None = Field(default=None, ge=0, le=100)
    cruise_fraction: float | None = Field(default=None, gt=0, le=1)
    max_cruise_kmh: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _one_brake(self) -> DrivingStyle:
        if self.braking_deceleration_mps2 is not None and self.braking_request is not None:
            raise ValueError("braking_request: give braking_deceleration_mps2 or braking_request, not both")
        if self.braking is not None and (self.braking_deceleration_mps2 is not None
                                         or self.braking_request is not None):
            raise ValueError("braking: give braking, braking_deceleration_mps2 or braking_request, only one")
        return self


class TimetableStop(Strict):
    """A scheduled stop: arrival and departure (clock or seconds), minimum dwell [s], optional platform."""

    stop: str
    arrival: OptClockS = None
    departure: OptClockS = None
    min_dwell_s: float = Field(default=DEFAULT_MIN_DWELL_S, ge=0, le=MAX_CLOCK_S)
    platform: str | None = None

    @field_validator("platform", "stop", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


class Service(Strict):
    """One train service: vehicle, route (a track id today) and its stops in running order."""

    id: str
    vehicle: str
    route: str = Field(description="track id the service runs on")
    stops: list[TimetableStop] = Field(min_length=2)
    style: DrivingStyle | None = None

    @field_validator("route", "id", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


class ReturnPattern(Strict):
    """The opposite direction of a pattern: its own route, a shift of its departures and optionally its stops.

    Without ``stops`` the outbound stops are mirrored (a symmetric timetable): reversed, each stop's
    offset becoming the outbound journey time minus the outbound offset, arrival and departure swapped.
    """

    id: str | None = None
    route: str
    offset: DurationS = 0.0
    stops: list[TimetableStop] | None = Field(default=None, min_length=2)
    vehicle: str | None = None

    @field_validator("route", "id", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


class Pattern(Strict):
    """A periodic service pattern: departures ``from`` + ``offset`` + k ``every`` before ``until``.

    ``stops`` give times as offsets from each repetition's departure (the first stop departs at 0).
    """

    id: str
    vehicle: str
    route: str
    every: DurationS = Field(gt=0)
    start: ClockS = Field(alias="from")
    until: ClockS
    offset: DurationS = 0.0
    stops: list[TimetableStop] = Field(min_length=2)
    style: DrivingStyle | None = None
    return_: ReturnPattern | None = Field(default=None, alias="return")

    @field_validator("route", "id", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @model_validator(mode="after")
    def _window(self) -> Pattern:
        check_window(self.start, self.until)
        return self


class GtfsImport(Strict):
    """A GTFS feed (a directory with stops.txt, trips.txt, stop_times.txt, calendar[_dates].txt) for one date.

    ``tracks`` maps a trip's ``direction_id`` (or its ``route_id``) to a track; ``vehicle`` names the scenario
    vehicle for every trip, ``vehicles`` by ``route_id``; ``stops`` maps a GTFS stop_id or stop_name to a
    topology station (default: the stop_name itself).
    """

    path: str
    date: str = Field(description="service date YYYY-MM-DD or YYYYMMDD")
    tracks: dict[str, str]
    vehicle: str | None = None
    vehicles: dict[str, str] = Field(default_factory=dict)
    stops: dict[str, str] = Field(default_factory=dict)
    min_dwell_s: float = Field(default=DEFAULT_MIN_DWELL_S, ge=0, le=MAX_CLOCK_S)
    style: DrivingStyle | None = None

    @field_validator("date", mode="before")
    @classmethod
    def _date(cls, v: object) -> object:
        s = str(v).replace("-", "")
        if not re.fullmatch(r"\d{8}", s):
            raise ValueError(f"expected a date YYYY-MM-DD, got {v!r}")
        try:
            datetime.date(int(s[:4]), int(s[4:6]), int(s[6:]))
        except ValueError:
            raise ValueError("not a day of the calendar (month 01-12, day within the month)") from None
        return s

    @field_validator("tracks", mode="before")
    @classmethod
    def _keys(cls, v: object) -> object:
        return {str(k): str(x) for k, x in v.items()} if isinstance(v, dict) else v

    @model_validator(mode="after")
    def _veh(self) -> GtfsImport:
        if self.vehicle is None and not self.vehicles:
            raise ValueError("vehicle: give vehicle (for every trip) or vehicles (by route_id)")
        return self


class Timetable(Strict):
    """The ``timetable:`` block of a scenario: any mix of services, patterns, a CSV file and a GTFS feed."""

    services: list[Service] = Field(default_factory=list)
    patterns: list[Pattern] = Field(default_factory=list)
    csv: str | None = Field(default=None, description="CSV file: service_id, vehicle, route, stop, arrival, "
                                                      "departure, min_dwell_s[, platform]")
    gtfs: GtfsImport | None = None

    @model_validator(mode="after")
    def _some(self) -> Timetable:
        if not (self.services or self.patterns or self.csv or self.gtfs):
            raise ValueError("give services, patterns, csv or gtfs")
        return self


# -- where each service came from (for error messages) ---------------------------------------------------------
@dataclass(frozen=True)
class Origin:
    """Where a service was written: file and field path of the service and of each of its stops.

    ``id_key`` names the column of a table (CSV, GTFS) that gave the service's id; a table's services are named
    in messages by row, never by their cells' text (a file's content is not echoed, docs/input_rules.md)."""

    file: str
    path: str
    stop_paths: tuple[str, ...]
    id_key: str | None = None  # a table's id column (service_id, trip_id); None: a YAML service

    @property
    def table(self) -> bool:
        return self.id_key is not None

    def stop(self, j: int, key: str) -> tuple[str, str]:
        if self.id_key == "trip_id":  # a GTFS stop_times.txt row: its own column names
            key = {"arrival": "arrival_time", "departure": "departure_time", "stop": "stop_id"}.get(key, key)
        base = self.stop_paths[j] if j < len(self.stop_paths) else self.path
        return self.file, f"{base}.{key}" if base else key

    def field(self, key: str) -> tuple[str, str]:
        """(file, path) of a field of the whole service: a YAML service's ``key``, a table's first row."""
        if self.path:
            return self.file, f"{self.path}.{key}"
        return self.file, f"{self.stop_paths[0]}.{key}" if self.stop_paths else key

    def service(self, s: Service) -> str:
        """The service in a message: ``service 'IC1'`` from YAML, ``the service of row N`` from a table."""
        if not self.table:
            return f"service {s.id!r}"
        return f"the service of {self.stop_paths[0]}" if self.stop_paths else "the service"

    def value(self, text: str) -> str:
        """A value in a message: ``'text'`` from YAML, nothing from a table (its cells are not echoed)."""
        return "" if self.table else f" {text!r}"


# -- pattern expansion ----------------------------------------------------------------------------------------
def _mirror(stops: list[TimetableStop]) -> list[TimetableStop]:
    """Reverse a pattern's stops with mirrored offsets (symmetric timetable)."""
    last = stops[-1]
    total = last.arrival if last.arrival is not None else (last.departure or 0.0)
    out = []
    for st in reversed(stops):
        arr, dep = st.arrival, st.departure
        out.append(st.model_copy(update={"arrival": None if dep is None else total - dep,
                                         "departure": None if arr is None else total - arr}))
    return out


def _times(st: TimetableStop) -> tuple[float | None, float | None]:
    """(arrival, departure) with a missing one filled from the other and the minimum dwell."""
    a, d = st.arrival, st.departure
    if a is None and d is not None:
        a = d - st.min_dwell_s
    if d is None and a is not None:
        d = a + st.min_dwell_s
    return a, d


def pattern_count(p: Pattern) -> int:
    """Number of a pattern's repetitions (one direction)."""
    return int(math.floor((p.until - p.start) / p.every - 1e-9)) + 1


def pattern_departures(p: Pattern) -> list[float]:
    """Departure times [s] of a pattern's repetitions: from + offset + k every, before until + offset."""
    return [p.start + p.offset + k * p.every for k in range(pattern_count(p))]


def shifted_stops(stops: list[TimetableStop], t_s: float) -> list[TimetableStop]:
    """A pattern's stops (times as offsets) for the repetition departing at ``t_s`` [s]."""
    return [st.model_copy(update={"arrival": None if st.arrival is None else st.arrival + t_s,
                                  "departure": None if st.departure is None else st.departure + t_s})
            for st in stops]


def repetition_id(pattern_id: str, t_dep_s: float) -> str:
    """The service id of a pattern's repetition whose first stop departs at ``t_dep_s`` [s]: ``{id}_{HHMM}``."""
    return f"{pattern_id}_{format_clock(t_dep_s).replace(':', '')}"


def expand_pattern(p: Pattern, file: str, where: str) -> tuple[list[Service], list[Origin]]:
    """Services of one pattern (both directions when it has a return), named ``{id}_{HHMM}``."""
    out: list[Service] = []
    origins: list[Origin] = []
    n = len(p.stops)
    legs = [(p.id, p.route, p.vehicle, p.stops, 0.0, where, tuple(f"{where}.stops[{j}]" for j in range(n)))]
    if p.return_ is not None:
        r = p.return_
        if r.stops is not None:
            legs.append((r.id or f"{p.id}R", r.route, r.vehicle or p.vehicle, r.stops, r.offset, f"{where}.return",
                         tuple(f"{where}.return.stops[{j}]" for j in range(len(r.stops)))))
        else:  # the mirrored stops point at the outbound stop each one comes from (a typo is reported there once)
            legs.append((r.id or f"{p.id}R", r.route, r.vehicle or p.vehicle, _mirror(p.stops), r.offset, where,
                         tuple(f"{where}.stops[{n - 1 - j}]" for j in range(n))))
    for leg_id, route, vehicle, stops, shift, loc, paths in legs:
        for t in pattern_departures(p):
            t = t + shift
            moved = shifted_stops(stops, t)
            t_dep = moved[0].departure if moved[0].departure is not None else t
            out.append(Service(id=repetition_id(leg_id, t_dep), vehicle=vehicle, route=route, stops=moved,
                               style=p.style))
            origins.append(Origin(file, loc, paths))
    return out, origins


def timetable_services(tt: Timetable, file: str) -> tuple[list[Service], list[Origin]]:
    """The YAML-written services and the expansion of every pattern, with their origins."""
    services = list(tt.services)
    origins = [Origin(file, f"timetable.services[{i}]", tuple(f"timetable.services[{i}].stops[{j}]"
                                                             for j in range(len(s.stops))))
               for i, s in enumerate(tt.services)]
    for k, p in enumerate(tt.patterns):
        s, o = expand_pattern(p, file, f"timetable.patterns[{k}]")
        services += s
        origins += o
    return services, origins


# -- checks against the topology ------------------------------------------------------------------------------
def nearest_names(name: str, names: list[str], n: int = 3) -> str:
    """``; nearest: 'A', 'B'`` for an unknown name (difflib), or the first few names."""
    close = difflib.get_close_matches(name, names, n=n, cutoff=0.4)
    if not close:
        close = difflib.get_close_matches(name.lower(), [x.lower() for x in names], n=n, cutoff=0.3)
        close = [x for x in names if x.lower() in close]
    return f"; nearest: {', '.join(repr(c) for c in close)}" if close else f"; stations: {names[:8]}"


def check_services(services: list[Service], origins: list[Origin], topo: Topology, vehicles: list[str],
                   taken_ids: set[str]) -> list[Problem]:
    """Unknown vehicle/route/stop, stops out of running order and times going backwards, one Problem each."""
    probs: list[Problem] = []
    names = [s.name for s in topo.line.stations]
    seen = set(taken_ids)
    for s, o in zip(services, origins, strict=True):
        if s.id in seen:
            probs.append(Problem(*o.field(o.id_key or "id"), f"duplicate service id{o.value(s.id)}"))
        seen.add(s.id)
        if s.vehicle not in vehicles:
            probs.append(Problem(*o.field("vehicle"),
                                 f"unknown vehicle{o.value(s.vehicle)}, expected one of {sorted(vehicles)}"))
        if s.route not in topo.track_ids:
            probs.append(Problem(*o.field("route"), f"unknown route{o.value(s.route)}: expected a track of "
                                                    f"{topo.name}, one of {topo.track_ids}"))
            continue
        kms = []
        for j, st in enumerate(s.stops):
            if st.stop not in names:
                probs.append(Problem(*o.stop(j, "stop"), f"unknown stop{o.value(st.stop)} on {topo.name}"
                                     + nearest_names(st.stop, names)))  # the topology's names, not the cell's
            else:
                kms.append((j, topo.station(st.stop).stop_km(s.route)))
        if len(kms) == len(s.stops):
            sign = 1.0 if kms[-1][1] >= kms[0][1] else -1.0
            for (_, a), (j, b) in zip(kms, kms[1:], strict=False):
                if sign * (b - a) <= 0:
                    what = (f"this stop is not beyond the previous row's stop in running order of {o.service(s)}"
                            if o.table else f"{s.stops[j].stop!r} is not beyond {s.stops[j - 1].stop!r} in running "
                                            f"order of service {s.id!r}")
                    probs.append(Problem(*o.stop(j, "stop"), what))
                    break
        probs += _check_times(s, o)
    return probs


def _check_times(s: Service, o: Origin) -> list[Problem]:
    probs: list[Problem] = []
    first, last = s.stops[0], s.stops[-1]
    if first.departure is None:
        probs.append(Problem(*o.stop(0, "departure"), f"the first stop of {o.service(s)} needs a departure time"))
    if last.arrival is None and last.departure is None:
        probs.append(Problem(*o.stop(len(s.stops) - 1, "arrival"),
                             f"the last stop of {o.service(s)} needs an arrival time"))
    prev, prev_key = first.departure, "departure"
    for j, st in enumerate(s.stops[1:], start=1):
        if st.arrival is None and st.departure is None:
            probs.append(Problem(*o.stop(j, "arrival"), f"stop{o.value(st.stop)} of {o.service(s)} needs an "
                                                        "arrival or a departure time"))
            continue
        if st.arrival is not None and st.departure is not None and st.departure < st.arrival:
            probs.append(Problem(*o.stop(j, "departure"), "the departure is before the arrival" if o.table else
                                 f"departure {format_clock(st.departure)} is before arrival "
                                 f"{format_clock(st.arrival)}"))
        key = "arrival" if st.arrival is not None else "departure"
        t = st.arrival if st.arrival is not None else st.departure
        if prev is not None and t is not None and t <= prev:
            probs.append(Problem(*o.stop(j, key), f"time goes backwards: the {key} is not after the {prev_key} "
                                                  "of the previous row" if o.table else
                                 f"time goes backwards: {format_clock(t)} is not after the {prev_key} "
                                 f"{format_clock(prev)} at {s.stops[j - 1].stop!r}"))
        prev, prev_key = (st.departure, "departure") if st.departure is not None else (t, key)
    return probs
