"""Line / station-area topology: tracks on a shared chainage, gradients, curves, speed limits, stations.

File units (km, per mille, km/h, m) are converted to SI here; everything downstream sees metres,
m/s and dimensionless gradients. Only ``name``, ``tracks[].id`` and ``length_km`` are required.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from railnet.model.base import Strict
from railnet.model.electrical import Electrical
from railnet.model.signalling import Signalling
from railnet.model.storage import StorageDevice, storage_problems
from railnet.units import KMH

if TYPE_CHECKING:
    import networkx as nx


def _ordered(points: list[tuple[float, ...]], what: str) -> list[tuple[float, ...]]:
    for i in range(1, len(points)):
        if points[i][0] <= points[i - 1][0]:
            raise ValueError(f"{what} must be in increasing km order, entry {i} at km {points[i][0]} "
                             f"follows km {points[i - 1][0]}")
    return points


class Track(Strict):
    """One track of the line. ``direction`` is the normal running direction along the chainage."""

    id: str
    direction: Literal["increasing", "decreasing", "both"] = "both"
    speed_limits: list[tuple[float, float]] | None = Field(
        default=None, description="[from_km, km/h] pairs overriding the line's limits on this track")

    @field_validator("id", mode="before")
    @classmethod
    def _id_str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @field_validator("speed_limits")
    @classmethod
    def _limits(cls, v: list[tuple[float, float]] | None) -> list[tuple[float, float]] | None:
        if v is None:
            return v
        for _km, kmh in v:
            if kmh <= 0:
                raise ValueError(f"speed limit must be > 0 km/h, got {kmh}")
        return _ordered(v, "speed_limits")


class Curve(Strict):
    """A curve of constant radius between two chainages (km)."""

    from_km: float
    to_km: float
    radius_m: float = Field(gt=0)

    @model_validator(mode="after")
    def _span(self) -> Curve:
        if self.to_km <= self.from_km:
            raise ValueError(f"to_km must be > from_km ({self.from_km}), got {self.to_km}")
        return self


class Station(Strict):
    """A station: reference km and optional stopping point (km of the train head when stopped) per track."""

    name: str
    km: float
    stops: dict[str, float] = Field(default_factory=dict,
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
    length_km: float = Field(gt=0)
    tracks: list[Track] = Field(min_length=1)
    gradients: list[tuple[float, float]] = Field(
        default_factory=list, description="[from_km, per mille] pairs, positive uphill in increasing km")
    curves: list[Curve] = Field(default_factory=list)
    speed_limits: list[tuple[float, float]] = Field(default_factory=list, description="[from_km, km/h] pairs")
    stations: list[Station] = Field(default_factory=list)
    electrical: Electrical | None = None
    storage: list[StorageDevice] = Field(default_factory=list, description="lineside energy storage devices")
    signalling: Signalling | None = None

    @field_validator("gradients")
    @classmethod
    def _grad(cls, v: list[tuple[float, float]]) -> list[tuple[float, float]]:
        for _, pm in v:
            if abs(pm) > 100:
                raise ValueError(f"gradient must be within -100..100 per mille, got {pm}")
        return _ordered(v, "gradients")

    @field_validator("speed_limits")
    @classmethod
    def _limits(cls, v: list[tuple[float, float]]) -> list[tuple[float, float]]:
        for _, kmh in v:
            if kmh <= 0:
                raise ValueError(f"speed limit must be > 0 km/h, got {kmh}")
        return _ordered(v, "speed_limits")

    @model_validator(mode="after")
    def _consistency(self) -> Line:
        ids = [t.id for t in self.tracks]
        dup = {i for i in ids if ids.count(i) > 1}
        if dup:
            raise ValueError(f"tracks: duplicate track id {sorted(dup)[0]!r}")
        for i, st in enumerate(self.stations):
            if not 0.0 <= st.km <= self.length_km:
                raise ValueError(f"stations[{i}].km: must be within 0..{self.length_km}, got {st.km}")
            for tid, km in st.stops.items():
                if tid not in ids:
                    raise ValueError(f"stations[{i}].stops: unknown track {tid!r}, expected one of {ids}")
                if not 0.0 <= km <= self.length_km:
                    raise ValueError(f"stations[{i}].stops.{tid}: must be within 0..{self.length_km}, got {km}")
        for i, c in enumerate(self.curves):
            if c.from_km < 0 or c.to_km > self.length_km:
                raise ValueError(f"curves[{i}]: must lie within 0..{self.length_km} km")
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
        names = [s.name for s in self.stations]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"stations: duplicate station name {sorted(dup)[0]!r}")
        return self


class Topology:
    """A validated line with SI lookups for the physics and, lazily, its electrical graph."""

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

    @property
    def graph(self) -> nx.MultiGraph:
        """The electrical network as a networkx graph (see railnet.power.network)."""
        from railnet.power.network import build_graph

        return build_graph(self)
