"""Input model of a station area as a track graph: a topology file's optional ``track_graph:`` part.

Units in the file: m for lengths and offsets, km/h, per mille, km for the line boundaries' chainage. A track
section runs from its ``start`` end to its ``end`` end; a position on it is (section, offset_m from the start) and
a train runs along it ``up`` (start -> end) or ``down``. Section ends ("ports") are named ``SECTION:start`` and
``SECTION:end``; each port is attached to exactly one thing: a joint to another port, one leg of a switch, a buffer
stop, or a boundary with one of the topology's linear tracks.

::

    track_graph:
      sections:
        - {id: A, length_m: 600, speed_limit_kmh: 100, electrical_section: W}
        - {id: P1, length_m: 450, speed_limit_kmh: 60, gradient_permille: 1.5, electrical_section: S1,
           curves: [{from_m: 0, to_m: 120, radius_m: 400}]}
      joints: [[A:end, B:start]]
      switches: [{id: W1, stem: B:end, straight: P1:start, diverging: C:start, diverging_speed_kmh: 60}]
      buffer_stops: [{id: BS1, port: P1:end}]
      boundaries: [{id: N, port: A:start, track: "1", km: 0.0, line_towards: decreasing}]
      signals: [{id: S1, section: A, offset_m: 550, direction: up, kind: main}]
      platforms: [{id: "1", section: P1, from_m: 20, to_m: 420}]

Checks that need the line or the whole graph (boundary tracks, reachability of platforms on the networkx graph of
:mod:`railnet.model.stationgraph`, feeds of the contact lines) are in :mod:`railnet.model.trackgraph_checks`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, field_validator, model_validator

from railnet.model.base import SafeId, SignalId, Strict, bounded

Length = bounded(0.0, 100_000.0, "m", lo_open=True)
Offset = bounded(0.0, 100_000.0, "m")
Speed = bounded(0.0, 600.0, "km/h", lo_open=True)
PORT_ENDS = ("start", "end")


def _port(v: object) -> object:
    if isinstance(v, str):
        sec, sep, end = v.rpartition(":")
        if not sep or not sec or end not in PORT_ENDS:
            raise ValueError(f"must be SECTION:start or SECTION:end, got {v!r}")
    return v


Port = Annotated[str, BeforeValidator(_port)]


def port_section(port: str) -> str:
    return port.rpartition(":")[0]


def port_end(port: str) -> str:
    return port.rpartition(":")[2]


class CurveSpec(Strict):
    """A curve of constant radius on a section, offsets from the section's start [m]."""

    from_m: Offset
    to_m: Offset
    radius_m: bounded(50.0, 100_000.0, "m")  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _span(self) -> CurveSpec:
        if self.to_m <= self.from_m:
            raise ValueError(f"to_m: must be > from_m ({self.from_m}), got {self.to_m}")
        return self


class TrackSection(Strict):
    """A track section (a train detection section): length, gradient, curves, speed limit, electrical section."""

    id: SafeId
    length_m: Length  # type: ignore[valid-type]
    gradient_permille: bounded(-100.0, 100.0, "per mille") = 0.0  # type: ignore[valid-type]
    curves: list[CurveSpec] = Field(default_factory=list)
    speed_limit_kmh: Speed | None = Field(  # type: ignore[valid-type]
        default=None, description="static limit on the section; none: the train's top speed")
    electrical_section: SafeId = Field(description="contact-line section this track section belongs to")

    @model_validator(mode="after")
    def _curves_inside(self) -> TrackSection:
        for i, c in enumerate(self.curves):
            if c.to_m > self.length_m + 1e-9:
                raise ValueError(f"curves[{i}].to_m: must lie within the section (0..{self.length_m} m), got "
                                 f"{c.to_m}")
            if i and c.from_m < self.curves[i - 1].to_m:
                raise ValueError(f"curves[{i}].from_m: curves must be in order without overlap")
        return self


class Switch(Strict):
    """A point: the stem port connects to the straight or the diverging leg's port.

    The diverging speed holds over ``length_m`` of the diverging leg from the switch (the train-length rule of the
    route extends it until the tail has passed)."""

    id: SafeId
    stem: Port
    straight: Port
    diverging: Port
    diverging_speed_kmh: Speed  # type: ignore[valid-type]
    length_m: Length = 40.0  # type: ignore[valid-type]


class BufferStop(Strict):
    id: SafeId
    port: Port


class Boundary(Strict):
    """Where the graph ends towards a line: the port and, where that line is the topology's own, its track,
    chainage [km] and the chainage direction of running from the station out onto it (without them: the edge of
    the model towards a line not modelled here)."""

    id: SafeId
    port: Port
    track: SafeId | None = None
    km: bounded(0.0, 10_000.0, "km") | None = None  # type: ignore[valid-type]
    line_towards: Literal["increasing", "decreasing"] | None = None

    @model_validator(mode="after")
    def _all_or_none(self) -> Boundary:
        given = [x is not None for x in (self.track, self.km, self.line_towards)]
        if any(given) and not all(given):
            missing = [n for n, g in zip(("track", "km", "line_towards"), given, strict=True) if not g]
            raise ValueError(f"{missing[0]}: a boundary joined to a track needs track, km and line_towards")
        return self


class SignalSpec(Strict):
    """A signal on a section at ``offset_m``, facing trains running ``direction`` (``up``: start -> end)."""

    id: SignalId
    section: SafeId
    offset_m: Offset
    direction: Literal["up", "down"]
    kind: Literal["main", "exit", "block", "marker"] = "main"


class Platform(Strict):
    """A platform edge along a section [m]; stopping points (train head) per running direction, default 10 m
    short of the platform's far end."""

    id: SafeId
    section: SafeId
    from_m: Offset
    to_m: Offset
    stop_up_m: Offset | None = None
    stop_down_m: Offset | None = None

    @model_validator(mode="after")
    def _span(self) -> Platform:
        if self.to_m <= self.from_m:
            raise ValueError(f"to_m: must be > from_m ({self.from_m}), got {self.to_m}")
        for name in ("stop_up_m", "stop_down_m"):
            x = getattr(self, name)
            if x is not None and not self.from_m <= x <= self.to_m:
                raise ValueError(f"{name}: must lie on the platform ({self.from_m}..{self.to_m} m), got {x}")
        return self

    def stop_m(self, direction: str) -> float:
        """Stopping point of the train head [m from the section start] running ``direction``."""
        if direction == "up":
            return self.stop_up_m if self.stop_up_m is not None else max(self.from_m, self.to_m - 10.0)
        return self.stop_down_m if self.stop_down_m is not None else min(self.to_m, self.from_m + 10.0)


class StationSubstation(Strict):
    """A substation of the station area: no-load voltage behind a resistance; rectifier unless reversible."""

    id: SafeId
    voltage_v: bounded(100.0, 50_000.0, "V")  # type: ignore[valid-type]
    resistance_ohm: bounded(0.0, 100.0, "ohm", lo_open=True)  # type: ignore[valid-type]
    reversible: bool = False
    return_efficiency: bounded(0.0, 1.0, "", lo_open=True) = 1.0  # type: ignore[valid-type]
    max_power_w: bounded(0.0, 1e9, "W", lo_open=True) | None = None  # type: ignore[valid-type]
    max_current_a: bounded(0.0, 1e6, "A", lo_open=True) | None = None  # type: ignore[valid-type]


class StationFeeder(Strict):
    """A feeder cable from a substation's busbar (the station's or the line's) to a point of a track section."""

    id: SafeId
    substation: SafeId
    section: SafeId
    offset_m: Offset
    resistance_ohm: bounded(0.0, 100.0, "ohm") = 0.0  # type: ignore[valid-type]


class StationElectrical(Strict):
    """The contact lines of the station area. Where two track sections meet (joint or switch), their contact
    lines are one conductor when they belong to the same electrical section or the pair is listed in
    ``joined`` (a closed sectioning switch); otherwise a section insulator separates them (``neutral``: a neutral
    section, separating as well; its dead length is not modelled). At a boundary joined to a line with an
    electrical part, the approach section's contact line continues into the line's, unless the boundary is
    listed in ``insulated_boundaries``."""

    contact_line_ohm_per_km: bounded(0.0, 10.0, "ohm/km", lo_open=True)  # type: ignore[valid-type]
    joined: list[tuple[SafeId, SafeId]] = Field(default_factory=list)
    neutral: list[tuple[SafeId, SafeId]] = Field(default_factory=list)
    insulated_boundaries: list[SafeId] = Field(default_factory=list)
    substations: list[StationSubstation] = Field(default_factory=list)
    feeders: list[StationFeeder] = Field(default_factory=list)


class TrackGraph(Strict):
    """A station area's tracks as a graph of sections, joints, switches, buffer stops and boundaries."""

    sections: list[TrackSection] = Field(min_length=1)
    joints: list[tuple[Port, Port]] = Field(default_factory=list, description="[port, port] pairs joined plainly")
    switches: list[Switch] = Field(default_factory=list)
    buffer_stops: list[BufferStop] = Field(default_factory=list)
    boundaries: list[Boundary] = Field(default_factory=list)
    signals: list[SignalSpec] = Field(default_factory=list)
    platforms: list[Platform] = Field(default_factory=list)
    electrical: StationElectrical | None = None

    @field_validator("sections")
    @classmethod
    def _unique_sections(cls, v: list[TrackSection]) -> list[TrackSection]:
        _unique([s.id for s in v], "")
        return v

    @model_validator(mode="after")
    def _refs(self) -> TrackGraph:
        for what in ("switches", "buffer_stops", "boundaries", "signals", "platforms"):
            _unique([x.id for x in getattr(self, what)], what)
        lengths = {s.id: s.length_m for s in self.sections}
        attached: dict[str, str] = {}

        def attach(port: str, where: str) -> None:
            sec = port_section(port)
            if sec not in lengths:
                raise ValueError(f"{where}: unknown section {sec!r} in port {port!r}")
            if port in attached:
                raise ValueError(f"{where}: port {port!r} is already attached at {attached[port]}")
            attached[port] = where

        for i, (a, b) in enumerate(self.joints):
            attach(a, f"joints[{i}][0]")
            attach(b, f"joints[{i}][1]")
        for i, w in enumerate(self.switches):
            for leg in ("stem", "straight", "diverging"):
                attach(getattr(w, leg), f"switches[{i}].{leg}")
        for i, b in enumerate(self.buffer_stops):
            attach(b.port, f"buffer_stops[{i}].port")
        for i, b in enumerate(self.boundaries):
            attach(b.port, f"boundaries[{i}].port")
        for k, s in enumerate(self.sections):
            for end in PORT_ENDS:
                if f"{s.id}:{end}" not in attached:
                    raise ValueError(f"sections[{k}]: dangling end {s.id}:{end}: attach it to a joint, a switch "
                                     "leg, a buffer stop or a boundary")
        for i, sg in enumerate(self.signals):
            if sg.section not in lengths:
                raise ValueError(f"signals[{i}].section: unknown section {sg.section!r}")
            if sg.offset_m > lengths[sg.section] + 1e-9:
                raise ValueError(f"signals[{i}].offset_m: signal off its section (length {lengths[sg.section]} m), "
                                 f"got {sg.offset_m}")
        for i, p in enumerate(self.platforms):
            if p.section not in lengths:
                raise ValueError(f"platforms[{i}].section: unknown section {p.section!r}")
            if p.to_m > lengths[p.section] + 1e-9:
                raise ValueError(f"platforms[{i}].to_m: platform beyond its section's end "
                                 f"({lengths[p.section]} m), got {p.to_m}")
        if self.electrical is not None:
            el = self.electrical
            esecs = {s.electrical_section for s in self.sections}
            for what in ("joined", "neutral"):
                for i, pair in enumerate(getattr(el, what)):
                    for k, e in enumerate(pair):
                        if e not in esecs:
                            raise ValueError(f"electrical.{what}[{i}][{k}]: unknown electrical section {e!r}, "
                                             f"expected one of {sorted(esecs)}")
            bids = {b.id for b in self.boundaries}
            for i, b in enumerate(el.insulated_boundaries):
                if b not in bids:
                    raise ValueError(f"electrical.insulated_boundaries[{i}]: unknown boundary {b!r}")
            _unique([x.id for x in el.substations], "electrical.substations")
            _unique([x.id for x in el.feeders], "electrical.feeders")
            for i, f in enumerate(el.feeders):
                if f.section not in lengths:
                    raise ValueError(f"electrical.feeders[{i}].section: unknown section {f.section!r}")
                if f.offset_m > lengths[f.section] + 1e-9:
                    raise ValueError(f"electrical.feeders[{i}].offset_m: beyond the section's end "
                                     f"({lengths[f.section]} m), got {f.offset_m}")
        return self


def connections(tg: TrackGraph) -> list[tuple[str, str]]:
    """Port pairs that touch: joints and each switch leg with its stem."""
    out = [(a, b) for a, b in tg.joints]
    for w in tg.switches:
        out += [(w.stem, w.straight), (w.stem, w.diverging)]
    return out


def contact_lines_joined(el: StationElectrical, a: str, b: str) -> bool:
    """Whether the contact lines of electrical sections ``a`` and ``b`` are one conductor (the same section or
    a pair listed in ``joined``)."""
    return a == b or any({a, b} == {x, y} for x, y in el.joined)


def _unique(ids: list[str], what: str) -> None:
    seen: set[str] = set()
    for i, x in enumerate(ids):
        if x in seen:
            raise ValueError(f"{what}[{i}].id: duplicate id {x!r}" if what else f"[{i}].id: duplicate id {x!r}")
        seen.add(x)
