"""Line / station-area topology: tracks on a shared chainage, gradients, curves, speed limits, stations.

File units (km, per mille, km/h, m) are converted to SI here; everything downstream sees metres,
m/s and dimensionless gradients. Only ``name``, ``tracks[].id`` and ``length_km`` are required.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from railnet.model.base import SafeId, SafeName, Strict, bounded
from railnet.model.electrical import Electrical
from railnet.model.signalling import Signalling
from railnet.model.storage import StorageDevice, storage_problems
from railnet.model.trackgraph import TrackGraph
from railnet.model.trackgraph_checks import track_graph_problems
from railnet.units import KMH

if TYPE_CHECKING:
    from railnet.model.stationgraph import StationGraph

MAX_LENGTH_KM = 10_000.0
MAX_SPEED_KMH = 600.0
Km = bounded(0.0, MAX_LENGTH_KM, "km")
SpeedKmh = bounded(0.0, MAX_SPEED_KMH, "km/h", lo_open=True)
PerMille = bounded(-100.0, 100.0, "per mille")


def _ordered(points: list[tuple[float, ...]], what: str) -> list[tuple[float, ...]]:
    """Entries in strictly increasing km order; the error names the entry ("[3]: ...")."""
    for i in range(1, len(points)):
        if points[i][0] <= points[i - 1][0]:
            raise ValueError(f"[{i}]: {what} must be in increasing km order, entry {i} at km {points[i][0]} "
                             f"follows km {points[i - 1][0]}")
    return points


def within_line(points: list[tuple[float, ...]], length_km: float, what: str) -> list[tuple[str, str]]:
    """(path, message) of [from_km, value] entries starting beyond the line's end."""
    return [(f"{what}[{i}]", f"km {p[0]} is beyond the end of the line (length_km {length_km})")
            for i, p in enumerate(points) if p[0] > length_km + 1e-9]


class Track(Strict):
    """One track of the line. ``direction`` is the normal running direction along the chainage."""

    id: SafeId
    direction: Literal["increasing", "decreasing", "both"] = "both"
    speed_limits: list[tuple[Km, SpeedKmh]] | None = Field(
        default=None, description="[from_km, km/h] pairs overriding the line's limits on this track")

    @field_validator("speed_limits")
    @classmethod
    def _limits(cls, v: list[tuple[float, float]] | None) -> list[tuple[float, float]] | None:
        return v if v is None else _ordered(v, "speed_limits")


class Curve(Strict):
    """A curve of constant radius between two chainages (km)."""

    from_km: Km
    to_km: Km
    radius_m: bounded(50.0, 100_000.0, "m")  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _span(self) -> Curve:
        if self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km}), got {self.to_km}")
        return self


class Station(Strict):
    """A station: reference km and optional stopping point (km of the train head when stopped) per track."""

    name: SafeName
    km: Km
    stops: dict[str, Km] = Field(default_factory=dict,
                                    description="track id -> km of the stopping point; default: the station km")

    @field_validator("stops", mode="before")
    @classmethod
    def _keys_str(cls, v: object) -> object:
        return {str(k): x for k, x in v.items()} if isinstance(v, dict) else v

    def stop_km(self, track: str) -> float:
        return self.stops.get(track, self.km)


class Line(Strict):
    """A chainage-based multi-track line, as read from a topology YAML file."""

    name: str
    description: str = ""
    notes: list[str] = Field(default_factory=list, description="provenance: sources, estimates, synthetic parts")
    length_km: bounded(0.0, MAX_LENGTH_KM, "km", lo_open=True)  # type: ignore[valid-type]
    tracks: list[Track] = Field(min_length=1)
    gradients: list[tuple[Km, PerMille]] = Field(
        default_factory=list, description="[from_km, per mille] pairs, positive uphill in increasing km")
    curves: list[Curve] = Field(default_factory=list)
    speed_limits: list[tuple[Km, SpeedKmh]] = Field(default_factory=list, description="[from_km, km/h] pairs")
    stations: list[Station] = Field(default_factory=list)
    electrical: Electrical | None = None
    storage: list[StorageDevice] = Field(default_factory=list, description="lineside energy storage devices")
    signalling: Signalling | None = None
    track_graph: TrackGraph | None = Field(default=None, description="station area as a track graph "
                                           "(railnet.model.trackgraph), joined to the tracks at boundaries")

    @field_validator("gradients")
    @classmethod
    def _grad(cls, v: list[tuple[float, float]]) -> list[tuple[float, float]]:
        return _ordered(v, "gradients")

    @field_validator("speed_limits")
    @classmethod
    def _limits(cls, v: list[tuple[float, float]]) -> list[tuple[float, float]]:
        return _ordered(v, "speed_limits")

    @field_validator("curves")
    @classmethod
    def _curves(cls, v: list[Curve]) -> list[Curve]:
        for i in range(1, len(v)):
            if v[i].from_km < v[i - 1].to_km:
                raise ValueError(f"[{i}].from_km: curves must be in km order without overlap, km {v[i].from_km} "
                                 f"starts before the previous curve ends at km {v[i - 1].to_km}")
        return v

    @model_validator(mode="after")
    def _consistency(self) -> Line:
        ids = [t.id for t in self.tracks]
        for i, t in enumerate(ids):
            if ids.index(t) != i:
                raise ValueError(f"tracks[{i}].id: duplicate track id {t!r}")
        for path, msg in (within_line(self.gradients, self.length_km, "gradients")
                          + within_line(self.speed_limits, self.length_km, "speed_limits")
                          + [p for i, t in enumerate(self.tracks)
                             for p in within_line(t.speed_limits or [], self.length_km, f"tracks[{i}].speed_limits")]):
            raise ValueError(f"{path}: {msg}")
        for i, st in enumerate(self.stations):
            if not 0.0 <= st.km <= self.length_km:
                raise ValueError(f"stations[{i}].km: must be within 0..{self.length_km}, got {st.km}")
            for tid, km in st.stops.items():
                if tid not in ids:
                    raise ValueError(f"stations[{i}].stops.{tid}: unknown track {tid!r}, expected one of {ids}")
                if not 0.0 <= km <= self.length_km:
                    raise ValueError(f"stations[{i}].stops.{tid}: must be within 0..{self.length_km}, got {km}")
        for i, c in enumerate(self.curves):
            if c.to_km > self.length_km + 1e-9:
                raise ValueError(f"curves[{i}].to_km: must lie within the line (0..{self.length_km} km), got "
                                 f"{c.to_km}")
        if self.electrical is not None:
            for path, msg in self.electrical.problems(ids, self.length_km):
                raise ValueError(f"electrical.{path}: {msg}")
        if self.storage:
            el = self.electrical
            if el is None:
                raise ValueError("storage: storage devices need an electrical part (electrical:) on the line")
            extents = {t: el.extent_km(t, self.length_km) for t in ids}
            for path, msg in storage_problems(self.storage, ids, self.length_km, [x.id for x in el.substations],
                                              extents):
                raise ValueError(f"{path}: {msg}")
        if self.signalling is not None:
            for path, msg in self.signalling.problems(ids, self.length_km):
                raise ValueError(f"signalling.{path}: {msg}")
        if self.track_graph is not None:
            el = self.electrical
            for path, msg in track_graph_problems(self.track_graph, ids, self.length_km,
                                                  [x.id for x in el.substations] if el else [], el is not None):
                raise ValueError(f"track_graph.{path}: {msg}")
        names = [s.name for s in self.stations]
        for i, n in enumerate(names):
            if names.index(n) != i:
                raise ValueError(f"stations[{i}].name: duplicate station name {n!r}")
        return self


class Topology:
    """A validated line with SI lookups for the physics (its electrical graph: railnet.power.network)."""

    def __init__(self, line: Line, source: str = "<memory>"):
        self.line = line
        self.source = source

    @property
    def name(self) -> str:
        return self.line.name

    @property
    def length_m(self) -> float:
        return self.line.length_km * 1000.0

    @property
    def track_ids(self) -> list[str]:
        return [t.id for t in self.line.tracks]

    def track(self, track_id: str) -> Track:
        for t in self.line.tracks:
            if t.id == track_id:
                return t
        raise KeyError(track_id)

    def station(self, name: str) -> Station:
        for s in self.line.stations:
            if s.name == name:
                return s
        raise KeyError(name)

    @cached_property
    def gradient_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints [m] and gradient [-] (rise/run, + uphill in increasing chainage), piecewise constant."""
        if not self.line.gradients:
            return np.array([0.0]), np.array([0.0])
        x = np.array([g[0] for g in self.line.gradients]) * 1000.0
        i = np.array([g[1] for g in self.line.gradients]) / 1000.0
        if x[0] > 0.0:
            x, i = np.concatenate([[0.0], x]), np.concatenate([[0.0], i])
        return x, i

    @cached_property
    def elevation_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """Chainage [m] and elevation [m] relative to km 0 (piecewise linear, from the gradients)."""
        x, i = self.gradient_profile
        xs = np.concatenate([x, [max(self.length_m, x[-1])]])
        z = np.concatenate([[0.0], np.cumsum(i * np.diff(xs))])
        return xs, z

    @cached_property
    def curve_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints [m] and curve radius [m] (inf on straight track), piecewise constant."""
        xs: list[float] = [0.0]
        rs: list[float] = [np.inf]
        for c in sorted(self.line.curves, key=lambda c: c.from_km):
            a, b = c.from_km * 1000.0, c.to_km * 1000.0
            if a == xs[-1]:
                rs[-1] = c.radius_m
            else:
                xs.append(a)
                rs.append(c.radius_m)
            xs.append(b)
            rs.append(np.inf)
        return np.array(xs), np.array(rs)

    def speed_limit_profile(self, track_id: str) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints [m] and static speed limit [m/s] (inf where none) on a track, piecewise constant."""
        t = self.track(track_id)
        limits = t.speed_limits if t.speed_limits is not None else self.line.speed_limits
        if not limits:
            return np.array([0.0]), np.array([np.inf])
        x = np.array([p[0] for p in limits]) * 1000.0
        v = np.array([p[1] for p in limits]) * KMH
        if x[0] > 0.0:
            x, v = np.concatenate([[0.0], x]), np.concatenate([[np.inf], v])
        return x, v

    @cached_property
    def station_graph(self) -> StationGraph | None:
        """The track graph of the station area (None for a purely linear line); networkx, no runtime package."""
        from railnet.model.stationgraph import StationGraph  # networkx only for station areas

        return None if self.line.track_graph is None else StationGraph(self.line.track_graph)
