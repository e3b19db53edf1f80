"""Ratings and protection of a DC supply (the ``electrical.ratings:`` block of a topology file).

What a supply-adequacy study checks a run against (railnet.supply): per substation its transformer + rectifier
groups (rated power, duty class, no-load and load losses), feeder circuit breakers with their current setting, and
contact-line conductor types with continuous and short-time current ratings per track section. File units: kW,
A, s, ohm, km. Absent block = no ratings: the run is not assessed.
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from railnet.model.base import SafeId, Strict, bounded

# the duty classes railnet.supply.duty defines (kept here as names so the model does not import the evaluation)
DUTY_CLASS_NAMES = ("I", "II", "III", "IV", "V", "VI")
DEFAULT_SUBSTATION = "default"  # key of substations: the rating of every substation not listed by id

Kw = bounded(0.0, 1e6, "kW", lo_open=True)
LossKw = bounded(0.0, 1e4, "kW")
Amp = bounded(0.0, 1e6, "A", lo_open=True)
Seconds = bounded(0.0, 1e6, "s", lo_open=True)
Km = bounded(0.0, 10_000.0, "km")


class RectifierGroup(Strict):
    """``count`` identical transformer + 12-pulse rectifier groups feeding one busbar in parallel.

    Losses at the rated load of one group [kW]: ``no_load_loss_kw`` (transformer core, auxiliaries: while the
    group is energised), ``load_loss_kw`` (transformer windings: with the square of the load) and
    ``rectifier_loss_kw`` (diode conduction: in proportion to the load)."""

    count: int = Field(1, ge=1, le=20, description="identical groups of this kind")
    rated_power_kw: Kw = Field(description="rated DC power of one group [kW] (the continuous rating, 1.0 pu)")
    duty_class: str = Field(description="overload capability: I, II, III, IV, V or VI (docs/supply.md)")
    no_load_loss_kw: LossKw = Field(0.0, description="no-load loss of one group while energised [kW]")
    load_loss_kw: LossKw = Field(0.0, description="transformer load loss of one group at rated load [kW] "
                                                  "(with the square of the load)")
    rectifier_loss_kw: LossKw = Field(0.0, description="rectifier conduction loss of one group at rated load "
                                                       "[kW] (in proportion to the load)")

    @field_validator("duty_class", mode="before")
    @classmethod
    def _class(cls, v: object) -> object:
        if not isinstance(v, str) or v not in DUTY_CLASS_NAMES:
            raise ValueError(f"unknown duty class {v!r}, expected one of {list(DUTY_CLASS_NAMES)}")
        return v


class SubstationRating(Strict):
    """The groups of one substation; ``groups_out`` of them (the last listed first) are out of service."""

    groups: list[RectifierGroup] = Field(min_length=1, description="the transformer + rectifier groups")
    groups_out: int = Field(0, ge=0, description="groups out of service for the whole run (the last listed)")

    @model_validator(mode="after")
    def _out(self) -> SubstationRating:
        n = sum(g.count for g in self.groups)
        if self.groups_out >= n:
            raise ValueError(f"groups_out: must be below the number of groups ({n}), got {self.groups_out}")
        return self

    def in_service(self) -> list[RectifierGroup]:
        """The groups in service, one entry per group (``count`` expanded), ``groups_out`` removed from the end."""
        every = [g.model_copy(update={"count": 1}) for g in self.groups for _ in range(g.count)]
        return every[:len(every) - self.groups_out]


class Breaker(Strict):
    """Feeder circuit breakers of ``substation`` (absent: every substation) on ``track`` (absent: every track it
    feeds), one per direction, tripping above ``setting_a`` [A]."""

    substation: SafeId | None = Field(None, description="substation id; absent: every substation")
    track: SafeId | None = Field(None, description="track id; absent: every track the substation feeds")
    setting_a: Amp = Field(description="current setting of the feeder breaker [A]")


class ConductorType(Strict):
    """A contact-line conductor (loop) rating: ``continuous_a`` [A] and ``short_time_a`` [A] for
    ``short_time_s`` [s]."""

    continuous_a: Amp = Field(description="continuous current rating [A] (checked against the 60-min RMS)")
    short_time_a: Amp = Field(description="short-time current rating [A] for short_time_s")
    short_time_s: Seconds = Field(300.0, description="duration of the short-time rating [s]")

    @model_validator(mode="after")
    def _order(self) -> ConductorType:
        if self.short_time_a < self.continuous_a:
            raise ValueError(f"short_time_a: must be >= continuous_a ({self.continuous_a:g}), "
                             f"got {self.short_time_a:g}")
        return self


class ConductorSection(Strict):
    """Conductor ``type`` on ``track`` (absent: every track) from ``from_km`` to ``to_km`` (absent: line ends)."""

    type: SafeId = Field(description="a key of conductor_types")
    track: SafeId | None = Field(None, description="track id; absent: every track")
    from_km: Km | None = Field(None, description="start [km]; absent: the line's start")
    to_km: Km | None = Field(None, description="end [km]; absent: the line's end")

    @model_validator(mode="after")
    def _extent(self) -> ConductorSection:
        if self.from_km is not None and self.to_km is not None and self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km}), got {self.to_km}")
        return self


class SupplyRatings(Strict):
    """Ratings and protection of the line's supply (railnet.supply evaluates a run against them)."""

    substations: dict[SafeId, SubstationRating] = Field(
        default_factory=dict, description="substation id (or 'default': every substation not listed) -> groups")
    breakers: list[Breaker] = Field(default_factory=list, description="feeder breaker settings (later entries "
                                                                     "override earlier ones)")
    conductor_types: dict[SafeId, ConductorType] = Field(default_factory=dict,
                                                         description="conductor type name -> its ratings")
    conductors: list[ConductorSection] = Field(default_factory=list, description="later entries override "
                                                                                 "earlier ones where they overlap")
    fault_resistance_ohm: bounded(0.0, 10.0, "ohm") = Field(  # type: ignore[valid-type]
        0.0, description="resistance of the short circuit in the discrimination check (0: bolted fault)")

    @field_validator("substations", "conductor_types", mode="before")
    @classmethod
    def _keys(cls, v: object) -> object:
        return {str(k): x for k, x in v.items()} if isinstance(v, dict) else v

    def rating_of(self, substation: str) -> SubstationRating | None:
        """The rating of a substation (its own entry, else ``default``), None when unrated."""
        return self.substations.get(substation, self.substations.get(DEFAULT_SUBSTATION))

    def breaker_setting_a(self, substation: str, track: str) -> float | None:
        """The breaker setting of a substation's feeder to a track [A] (the last matching entry), None: none."""
        out = None
        for b in self.breakers:
            if (b.substation is None or b.substation == substation) and (b.track is None or b.track == track):
                out = b.setting_a
        return out

    def conductor_at(self, track: str, km: float) -> str | None:
        """The conductor type of a track at a chainage (the last matching section), None when unrated."""
        out = None
        for c in self.conductors:
            if (c.track is None or c.track == track) and (c.from_km is None or c.from_km <= km + 1e-9) and \
                    (c.to_km is None or km <= c.to_km + 1e-9):
                out = c.type
        return out

    def problems(self, track_ids: list[str], substation_ids: list[str],
                 length_km: float) -> list[tuple[str, str]]:
        """Checks against the line and its substations: ``[(path below electrical.ratings, message)]``."""
        out: list[tuple[str, str]] = []
        for sid in self.substations:
            if sid != DEFAULT_SUBSTATION and sid not in substation_ids:
                out.append((f"substations.{sid}", f"unknown substation {sid!r}, expected one of "
                                                  f"{[*substation_ids, DEFAULT_SUBSTATION]}"))
        for i, b in enumerate(self.breakers):
            if b.substation is not None and b.substation not in substation_ids:
                out.append((f"breakers[{i}].substation", f"unknown substation {b.substation!r}, expected one of "
                                                         f"{substation_ids}"))
            if b.track is not None and b.track not in track_ids:
                out.append((f"breakers[{i}].track", f"unknown track {b.track!r}, expected one of {track_ids}"))
        for i, c in enumerate(self.conductors):
            if c.type not in self.conductor_types:
                out.append((f"conductors[{i}].type", f"unknown conductor type {c.type!r}, expected one of "
                                                     f"{sorted(self.conductor_types)}"))
            if c.track is not None and c.track not in track_ids:
                out.append((f"conductors[{i}].track", f"unknown track {c.track!r}, expected one of {track_ids}"))
            for k in ("from_km", "to_km"):
                v = getattr(c, k)
                if v is not None and v > length_km + 1e-9:
                    out.append((f"conductors[{i}].{k}", f"must be <= length_km ({length_km}), got {v}"))
        return out
