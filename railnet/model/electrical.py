"""Electrical installations of a DC-electrified line (the ``electrical:`` block of a topology file).

Units in the file: km for chainage, ohm, ohm/km, V, W, A. The model is a set of conductors (one contact line
per track on the line's shared chainage, optionally over a part of it) joined by substations' busbars,
paralleling posts, switches and feeder cables, and interrupted by section insulators / neutral sections.
Station areas are described with the same parts: sidings are tracks with an electrified extent
(``tracks.<id>.from_km/to_km``) joined to other tracks by ``switches``.

Checks that need the line (track ids, length) are in :meth:`Electrical.problems`; the power network calls it
and raises :class:`railnet.errors.InputError` with ``electrical.``-prefixed field paths.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, BeforeValidator, Field, field_validator, model_validator

from railnet.model.base import SafeId, Strict, bounded
from railnet.model.supply_ratings import SupplyRatings


def _ge0(v: float) -> float:
    if not v >= 0:
        raise ValueError("must be >= 0")
    return v


def _gt0(v: float) -> float:
    if not v > 0:
        raise ValueError("must be > 0")
    return v


def _eff(v: float) -> float:
    if not 0 < v <= 1:
        raise ValueError("must be within (0, 1]")
    return v


def _as_str(v: object) -> object:
    return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


def _str_list(v: object) -> object:
    return [_as_str(x) for x in v] if isinstance(v, list) else v


def _distinct(v: list[str]) -> list[str]:
    for i, t in enumerate(v):
        if v.index(t) != i:
            raise ValueError(f"[{i}]: track {t!r} is listed twice")
    return v


NonNeg = Annotated[float, AfterValidator(_ge0)]
Pos = Annotated[float, AfterValidator(_gt0)]
TrackId = SafeId
TrackList = Annotated[list[SafeId], BeforeValidator(_str_list), AfterValidator(_distinct)]
Km = bounded(0.0, 10_000.0, "km")
# physical ranges (generous: they reject nonsense such as 1e30, not unusual installations)
Ohm = bounded(0.0, 1000.0, "ohm")
PosOhm = bounded(0.0, 1000.0, "ohm", lo_open=True)
OhmPerKm = bounded(0.001, 100.0, "ohm/km")  # below 1 mohm/km: no conductor (a contact line loop is ~0.02-0.1)
SiemensPerKm = bounded(0.0, 1000.0, "S/km")
Volt = bounded(100.0, 50_000.0, "V")
Watt = bounded(0.0, 1e9, "W", lo_open=True)
Amp = bounded(0.0, 1e6, "A", lo_open=True)


class TrackElectrical(Strict):
    """Per-track override: conductor resistance and electrified extent (km; default the whole line)."""

    contact_line_ohm_per_km: OhmPerKm | None = None
    rail_ohm_per_km: OhmPerKm | None = None
    rail_earth_siemens_per_km: SiemensPerKm | None = None
    from_km: Km | None = None
    to_km: Km | None = None

    @model_validator(mode="after")
    def _extent(self) -> TrackElectrical:
        if self.from_km is not None and self.to_km is not None and self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km}), got {self.to_km}")
        return self


class Substation(Strict):
    """A traction substation: no-load voltage behind an equivalent resistance, one busbar feeding ``tracks``.

    Non-reversible (default) substations have a rectifier diode: they block while the busbar is above the
    no-load voltage. ``reversible: true`` returns power to the grid with ``return_efficiency``.
    Limits absent = unlimited. ``tracks`` absent = all tracks of the line.
    """

    id: TrackId
    km: Km
    voltage_v: Volt
    resistance_ohm: PosOhm
    reversible: bool = False
    return_efficiency: Annotated[float, AfterValidator(_eff)] = 1.0
    max_power_w: Watt | None = None
    max_current_a: Amp | None = None
    tracks: TrackList | None = None
    feeder_resistance_ohm: Ohm = Field(0.0, description="busbar to each fed track's contact line at km")

    @field_validator("tracks")
    @classmethod
    def _nonempty(cls, v: list[str] | None) -> list[str] | None:
        if v is not None and not v:
            raise ValueError("must list at least one track")
        return v


class ParallelingPost(Strict):
    """Paralleling post at ``km`` bonding the contact lines of ``tracks`` (absent = all).

    ``resistance_ohm`` is the bond resistance between any two bonded tracks.
    """

    id: TrackId | None = None
    km: Km
    resistance_ohm: Ohm = 0.0
    tracks: TrackList | None = None

    @field_validator("tracks")
    @classmethod
    def _two(cls, v: list[str] | None) -> list[str] | None:
        if v is not None and len(v) < 2:
            raise ValueError("must list at least two tracks")
        return v


class Switch(Strict):
    """A point where two tracks' contact lines join (turnout, crossover) at ``km``; station-area graphs."""

    km: Km
    tracks: TrackList = Field(min_length=2, max_length=2)
    resistance_ohm: Ohm = 0.0


class SectionInsulator(Strict):
    """An open point of one track's contact line at ``km``.

    ``length_m`` > 0 makes it a neutral section: a dead stretch centred at km where a train draws nothing.
    """

    track: TrackId
    km: Km
    length_m: bounded(0.0, 100_000.0, "m") = 0.0  # type: ignore[valid-type]


class Feeder(Strict):
    """A feeder cable from a substation's busbar (``substation``) or from a point of the line
    (``from_track`` + ``from_km``) to the contact line of ``track`` at ``km``."""

    id: TrackId | None = None
    substation: TrackId | None = None
    from_track: TrackId | None = None
    from_km: Km | None = None
    track: TrackId
    km: Km
    resistance_ohm: Ohm

    @model_validator(mode="after")
    def _origin(self) -> Feeder:
        line_end = self.from_track is not None or self.from_km is not None
        if self.substation is None and not (self.from_track is not None and self.from_km is not None):
            raise ValueError("needs 'substation', or both 'from_track' and 'from_km'")
        if self.substation is not None and line_end:
            raise ValueError("give either 'substation' or 'from_track'/'from_km', not both")
        return self


class Electrical(Strict):
    """DC traction power supply installations of a line.

    ``contact_line_ohm_per_km`` is the loop resistance (contact line + return) unless ``rail_ohm_per_km`` is
    given, in which case the loop is their sum.
    """

    contact_line_ohm_per_km: OhmPerKm
    rail_ohm_per_km: OhmPerKm | None = None
    rail_earth_siemens_per_km: SiemensPerKm | None = Field(
        None, description="running rails' leakage conductance to earth per km of track [S/km] (rail potential; "
        "none = 0, insulated)")
    negative_earth_ohm: Ohm | None = Field(
        None, description="substations' negative busbars to earth [ohm] (rail potential; none = floating, 0 = solid)")
    tracks: dict[TrackId, TrackElectrical] = Field(default_factory=dict)
    substations: list[Substation] = Field(min_length=1)
    paralleling_posts: list[ParallelingPost] = Field(default_factory=list)
    switches: list[Switch] = Field(default_factory=list)
    section_insulators: list[SectionInsulator] = Field(default_factory=list)
    feeders: list[Feeder] = Field(default_factory=list)
    ratings: SupplyRatings | None = Field(None, description="ratings and protection (railnet.supply checks a run)")

    @field_validator("tracks", mode="before")
    @classmethod
    def _keys(cls, v: object) -> object:
        return {str(k): x for k, x in v.items()} if isinstance(v, dict) else v

    @model_validator(mode="after")
    def _ids(self) -> Electrical:
        ids = [s.id for s in self.substations]
        for i, sid in enumerate(ids):
            if ids.index(sid) != i:
                raise ValueError(f"substations[{i}].id: duplicate substation id {sid!r}")
        for what, items in (("paralleling_posts", self.paralleling_posts), ("feeders", self.feeders)):
            named = [x.id for x in items]
            for i, x in enumerate(named):
                if x is not None and named.index(x) != i:
                    raise ValueError(f"{what}[{i}].id: duplicate id {x!r}")
        for i, f in enumerate(self.feeders):
            if f.substation is not None and f.substation not in ids:
                raise ValueError(f"feeders[{i}].substation: unknown substation {f.substation!r}, expected one of {ids}")
        return self

    def loop_ohm_per_m(self, track: str) -> float:
        """Loop resistance of a track's contact line + return [ohm/m]."""
        o = self.tracks.get(track)
        c = o.contact_line_ohm_per_km if o and o.contact_line_ohm_per_km is not None else self.contact_line_ohm_per_km
        r = o.rail_ohm_per_km if o and o.rail_ohm_per_km is not None else self.rail_ohm_per_km
        return (c + (r or 0.0)) / 1000.0

    def extent_km(self, track: str, length_km: float) -> tuple[float, float]:
        """Electrified extent of a track [km]."""
        o = self.tracks.get(track)
        a = o.from_km if o and o.from_km is not None else 0.0
        b = o.to_km if o and o.to_km is not None else length_km
        return a, b

    def tracks_at(self, given: list[str] | None, km: float, track_ids: list[str], length_km: float) -> list[str]:
        """``given`` tracks, or (None) every track whose electrified extent contains km."""
        if given is not None:
            return given
        out = []
        for t in track_ids:
            a, b = self.extent_km(t, length_km)
            if a - 1e-9 <= km <= b + 1e-9:
                out.append(t)
        return out

    def problems(self, track_ids: list[str], length_km: float) -> list[tuple[str, str]]:
        """Checks against the line: ``[(field path, message)]``, empty when consistent."""
        out: list[tuple[str, str]] = []

        def track_ok(path: str, t: str) -> bool:
            if t not in track_ids:
                out.append((path, f"unknown track {t!r}, expected one of {track_ids}"))
                return False
            return True

        def on_track(path: str, t: str, km: float) -> None:
            a, b = self.extent_km(t, length_km)
            if not a - 1e-9 <= km <= b + 1e-9:
                out.append((path, f"must be within track {t!r}'s electrified extent {a}..{b} km, got {km}"))

        def in_line(path: str, km: float) -> bool:
            if km > length_km + 1e-9:
                out.append((path, f"must be <= length_km ({length_km}), got {km}"))
                return False
            return True

        for t in self.tracks:
            if track_ok(f"tracks.{t}", t):
                a, b = self.extent_km(t, length_km)
                if b > length_km + 1e-9:
                    out.append((f"tracks.{t}.to_km", f"must be <= length_km ({length_km}), got {b}"))
                if b <= a:
                    out.append((f"tracks.{t}", f"electrified extent must have to_km > from_km, got {a}..{b}"))
        for i, s in enumerate(self.substations):
            if in_line(f"substations[{i}].km", s.km):
                for j, t in enumerate(self.tracks_at(s.tracks, s.km, track_ids, length_km)):
                    if track_ok(f"substations[{i}].tracks[{j}]", t):
                        on_track(f"substations[{i}].km", t, s.km)
        for i, p in enumerate(self.paralleling_posts):
            if in_line(f"paralleling_posts[{i}].km", p.km):
                for j, t in enumerate(self.tracks_at(p.tracks, p.km, track_ids, length_km)):
                    if track_ok(f"paralleling_posts[{i}].tracks[{j}]", t):
                        on_track(f"paralleling_posts[{i}].km", t, p.km)
        for i, w in enumerate(self.switches):
            if in_line(f"switches[{i}].km", w.km):
                for j, t in enumerate(w.tracks):
                    if track_ok(f"switches[{i}].tracks[{j}]", t):
                        on_track(f"switches[{i}].km", t, w.km)
        for i, si in enumerate(self.section_insulators):
            if in_line(f"section_insulators[{i}].km", si.km) and track_ok(f"section_insulators[{i}].track", si.track):
                on_track(f"section_insulators[{i}].km", si.track, si.km)
        for i, f in enumerate(self.feeders):
            if in_line(f"feeders[{i}].km", f.km) and track_ok(f"feeders[{i}].track", f.track):
                on_track(f"feeders[{i}].km", f.track, f.km)
            if f.from_track is not None and f.from_km is not None:
                if in_line(f"feeders[{i}].from_km", f.from_km) and track_ok(f"feeders[{i}].from_track", f.from_track):
                    on_track(f"feeders[{i}].from_km", f.from_track, f.from_km)
        if self.ratings is not None:
            out += [(f"ratings.{p}", m) for p, m in self.ratings.problems(track_ids, [s.id for s in self.substations],
                                                                          length_km)]
        # feeding points must not lie inside a neutral section
        dead = [(si.track, si.km - si.length_m / 2000.0, si.km + si.length_m / 2000.0, i)
                for i, si in enumerate(self.section_insulators) if si.length_m > 0]
        points = [(f"substations[{i}].km", t, s.km) for i, s in enumerate(self.substations)
                  for t in self.tracks_at(s.tracks, s.km, track_ids, length_km)]
        points += [(f"paralleling_posts[{i}].km", t, p.km) for i, p in enumerate(self.paralleling_posts)
                   for t in self.tracks_at(p.tracks, p.km, track_ids, length_km)]
        points += [(f"feeders[{i}].km", f.track, f.km) for i, f in enumerate(self.feeders)]
        for path, t, km in points:
            for dt, a, b, i in dead:
                if t == dt and a < km < b:
                    out.append((path, f"lies inside the neutral section section_insulators[{i}] ({a:g}..{b:g} km)"))
        return out
