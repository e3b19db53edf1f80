"""Input model of signalling: a topology file's ``signalling:`` part and a scenario's signalling options.

Validation only, in the file's units (km, km/h); :mod:`railnet.signalling.inputs` converts these to the SI objects
of the signalling package (track layouts, constraints, supervision and driver settings). Unknown keys are errors
with their path (``Strict``).

Topology::

    signalling:
      national_model: subset026        # | rfi_a1 | rfi_a2
      national_values: {...}           # as in a braking-curve frame (SUBSET-026 defaults)
      tracks:
        - track: "1"
          direction: increasing        # running direction protected by these signals
          sections: [{from_km: 0, to_km: 6.95, system: conventional},
                     {from_km: 6.95, to_km: 156.61, system: etcs_l2}]
          signals: [{id: "1/S001", km: 1.35}, ...]
          block_spacing: {from_km: 6.95, to_km: 156.61, length_m: 1350}   # optional generated signals
          track_circuits_km: [...]     # optional extra joints
          overlap_m: 50
          sighting_m: 300
      moving_block: {wall: hard, margin_m: 50}

Scenario::

    signalling:
      enabled: true
      supervision: {eb_release: standstill, supervise_stops: false, release_speed_kmh: null}
      driver: {reaction_s: 1.0, late: false, stop_deceleration_mps2: null, late_trains: [...]}  # null: the
                                                                        # vehicle's service deceleration
      constraints:
        - {kind: red_signal, signal: "1/S005", from_s: 600, until_s: 900}
        - {kind: speed_restriction, track: "1", from_km: 40, to_km: 42, speed_kmh: 60, from_s: 0}
        - {kind: emergency_stop, from_s: 1200, until_s: 1260, track: "1", km: 80.0}
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from railnet.errors import InputError, Problem
from railnet.model.base import SafeId, SignalId, Strict, bounded
from railnet.model.etcs_frame import CeilingSpec, NationalValuesSpec, RfiSpec

Pos = Annotated[float, Field(gt=0)]
NonNeg = Annotated[float, Field(ge=0)]
Km = bounded(0.0, 10_000.0, "km")
MAX_SIGNALS = 100_000  # per track entry, explicit and generated (block_spacing)


class SectionSpec(Strict):
    """A stretch of track under one signalling system."""

    from_km: Km
    to_km: Km
    system: Literal["conventional", "etcs_l2", "etcs_l3"]

    @model_validator(mode="after")
    def _span(self) -> SectionSpec:
        if self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km}), got {self.to_km}")
        return self


class SignalSpec(Strict):
    """A block signal (or ETCS block marker) protecting the block ahead of it."""

    id: SignalId
    km: Km


class BlockSpacing(Strict):
    """Evenly spaced block signals from ``from_km`` (first signal there) up to ``to_km``."""

    from_km: Km
    to_km: Km
    length_m: bounded(10.0, 100_000.0, "m")  # type: ignore[valid-type]
    id_prefix: SignalId | None = None

    @model_validator(mode="after")
    def _span(self) -> BlockSpacing:
        if self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km}), got {self.to_km}")
        count = (self.to_km - self.from_km) * 1000.0 / self.length_m
        if count > MAX_SIGNALS:
            raise ValueError(f"length_m: {self.length_m} m blocks over km {self.from_km}..{self.to_km} would make "
                             f"{count:.3g} signals, at most {MAX_SIGNALS:,} per track")
        return self


class TrackSignalling(Strict):
    """Signals, track circuits and system sections of one track and running direction."""

    track: SafeId
    direction: Literal["increasing", "decreasing"] = "increasing"
    sections: list[SectionSpec] = Field(default_factory=list)
    signals: list[SignalSpec] = Field(default_factory=list, max_length=MAX_SIGNALS)
    block_spacing: BlockSpacing | None = None
    track_circuits_km: list[Km] = Field(default_factory=list, max_length=MAX_SIGNALS)
    overlap_m: bounded(0.0, 10_000.0, "m") = 50.0  # type: ignore[valid-type]
    sighting_m: bounded(0.0, 10_000.0, "m") = 300.0  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _order(self) -> TrackSignalling:
        for k in range(1, len(self.sections)):
            if self.sections[k].from_km < self.sections[k - 1].to_km:
                raise ValueError(f"sections[{k}].from_km: sections out of order or overlapping: km "
                                 f"{self.sections[k].from_km} starts before the previous section ends at km "
                                 f"{self.sections[k - 1].to_km}")
        for k in range(1, len(self.signals)):
            if self.signals[k].km <= self.signals[k - 1].km:
                raise ValueError(f"signals[{k}].km: signals must be in increasing km order, km "
                                 f"{self.signals[k].km} follows km {self.signals[k - 1].km}")
        ids = [s.id for s in self.signals]
        for k, i in enumerate(ids):
            if ids.index(i) != k:
                raise ValueError(f"signals[{k}].id: duplicate signal id {i!r}")
        for k in range(1, len(self.track_circuits_km)):
            if self.track_circuits_km[k] <= self.track_circuits_km[k - 1]:
                raise ValueError(f"track_circuits_km[{k}]: joints must be in increasing km order")
        return self

    def signal_list(self) -> list[tuple[str, float]]:
        """(id, km) of every signal, explicit and generated, in km order."""
        out = [(s.id, s.km) for s in self.signals]
        b = self.block_spacing
        if b is not None:
            step_km = b.length_m / 1000.0
            count = int(math.floor((b.to_km - b.from_km) / step_km + 1e-9)) + 1
            prefix = b.id_prefix or f"{self.track}/{'+' if self.direction == 'increasing' else '-'}/B"
            have = {round(km, 6) for _, km in out}
            for j in range(count):
                km = round(b.from_km + j * step_km, 6)
                if km not in have:
                    out.append((f"{prefix}{j:03d}", km))
        return sorted(out, key=lambda p: p[1])


class MovingBlockSpec(Strict):
    wall: Literal["hard", "soft"] = "hard"
    margin_m: NonNeg = 50.0


class Signalling(Strict):
    """The ``signalling:`` part of a topology file."""

    national_model: Literal["subset026", "rfi_a1", "rfi_a2"] = "subset026"
    national_values: NationalValuesSpec = NationalValuesSpec()
    ceiling: CeilingSpec = CeilingSpec()
    rfi: RfiSpec = RfiSpec()
    tracks: list[TrackSignalling] = Field(default_factory=list)
    moving_block: MovingBlockSpec = MovingBlockSpec()

    @model_validator(mode="after")
    def _unique(self) -> Signalling:
        keys = [(t.track, t.direction) for t in self.tracks]
        for k, key in enumerate(keys):
            if key in keys[:k]:
                raise ValueError(f"tracks[{k}]: a second entry for track {key[0]!r} {key[1]}")
        seen: dict[str, int] = {}
        for k, t in enumerate(self.tracks):
            for sid, _ in t.signal_list():
                if sid in seen:
                    raise ValueError(f"tracks[{k}].signals: signal id {sid!r} also used in tracks[{seen[sid]}]")
                seen[sid] = k
        return self

    def problems(self, track_ids: list[str], length_km: float) -> list[tuple[str, str]]:
        """Consistency with the line: (field path, message) for unknown tracks and km outside the line."""
        out = []
        for k, t in enumerate(self.tracks):
            if t.track not in track_ids:
                out.append((f"tracks[{k}].track", f"unknown track {t.track!r}"))
            for j, s in enumerate(t.sections):
                if s.to_km > length_km + 1e-9:
                    out.append((f"tracks[{k}].sections[{j}].to_km", f"must lie within 0..{length_km} km, got "
                                                                     f"{s.to_km}"))
            for j, s in enumerate(t.signals):
                if not 0 <= s.km <= length_km:
                    out.append((f"tracks[{k}].signals[{j}].km", f"must lie within 0..{length_km} km"))
            b = t.block_spacing
            if b is not None:
                for key in ("from_km", "to_km"):
                    if getattr(b, key) > length_km + 1e-9:
                        out.append((f"tracks[{k}].block_spacing.{key}", f"must lie within 0..{length_km} km, got "
                                                                         f"{getattr(b, key)}"))
            for j, km in enumerate(t.track_circuits_km):
                if km > length_km + 1e-9:
                    out.append((f"tracks[{k}].track_circuits_km[{j}]", f"must lie within 0..{length_km} km, got {km}"))
        return out


# ----------------------------------------------------------------------------------------------------------------
# Scenario options
# ----------------------------------------------------------------------------------------------------------------


class SupervisionSpec(Strict):
    eb_release: Literal["standstill", "permitted"] = "standstill"
    release_speed_kmh: NonNeg | None = None
    max_release_speed_kmh: NonNeg = 40.0
    supervise_stops: bool = False
    stop_overrun_m: NonNeg = 50.0
    ebd_foot: Literal["zero", "dv_ebi"] = "zero"


class DriverOptions(Strict):
    reaction_s: bounded(0.0, 60.0, "s") = 1.0  # type: ignore[valid-type]
    late: bool = False
    late_trains: list[SafeId] = Field(default_factory=list, description="run ids whose driver reacts late")
    stop_deceleration_mps2: Pos | None = Field(
        default=None, description="the driver's braking deceleration to targets [m/s2]; default: the vehicle's "
                                  "service deceleration (what the block layout and the mission driver assume)")
    margin_kmh: NonNeg = 0.0
    stop_margin_m: NonNeg = 2.0
    release_margin_kmh: NonNeg = Field(
        default=5.0, description="after a service brake intervention is released the driver re-applies traction only "
                                 "this far below the permitted speed [km/h]")
    traction_ramp_mps3: Pos = Field(
        default=0.05, description="after a service brake intervention the driver's acceleration command rises from "
                                  "0 at this rate [m/s3]")


class _Timed(Strict):
    from_s: bounded(0.0, 7 * 86400.0, "s")  # type: ignore[valid-type]
    until_s: float | None = None

    @model_validator(mode="after")
    def _until(self):
        if self.until_s is not None and self.until_s <= self.from_s:
            raise ValueError(f"until_s: must be > from_s ({self.from_s}), got {self.until_s}")
        return self

    @property
    def until(self) -> float:
        return math.inf if self.until_s is None else self.until_s


class RedSignalSpec(_Timed):
    kind: Literal["red_signal"]
    signal: str


class SpeedRestrictionSpec(_Timed):
    kind: Literal["speed_restriction"]
    track: SafeId
    from_km: Km
    to_km: Km
    speed_kmh: bounded(0.0, 600.0, "km/h", lo_open=True)  # type: ignore[valid-type]
    direction: Literal["increasing", "decreasing", "both"] = "both"

    @model_validator(mode="after")
    def _span(self) -> SpeedRestrictionSpec:
        if self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km}), got {self.to_km}")
        return self


class EmergencyStopSpec(_Timed):
    kind: Literal["emergency_stop"]
    track: SafeId | None = None
    km: Km | None = None
    trains: list[SafeId] | None = None


ConstraintSpec = Annotated[RedSignalSpec | SpeedRestrictionSpec | EmergencyStopSpec, Field(discriminator="kind")]


class ScenarioSignalling(Strict):
    """A scenario's ``signalling:`` options and injected constraints."""

    enabled: bool = True
    service_brake_command: bool = Field(default=True, description="the ETCS on-board can command the service brake "
                                                                  "(SB interventions); false: only EB interventions")
    national_model: Literal["subset026", "rfi_a1", "rfi_a2"] | None = Field(
        default=None, description="braking-curve model; default: the topology's signalling.national_model")
    supervision: SupervisionSpec = SupervisionSpec()
    driver: DriverOptions = DriverOptions()
    constraints: list[ConstraintSpec] = Field(default_factory=list)


def check_targets(sc: ScenarioSignalling, starts: dict[str, tuple[str, float, int]], file: str,
                  prefix: str = "signalling", run_ids: list[str] | None = None) -> None:
    """Raise :class:`InputError` for an emergency stop aimed at an unknown run, or at a train but lying behind its
    start.

    ``starts`` maps run ids to (track, start km, direction +1/-1); ``run_ids``: every run (default: those of
    ``starts``).
    """
    known = list(starts) if run_ids is None else list(run_ids)
    problems = []
    for k, c in enumerate(sc.constraints):
        if not isinstance(c, EmergencyStopSpec) or c.trains is None:
            continue
        for j, tid in enumerate(c.trains):
            if tid not in known:
                problems.append(Problem(file, f"{prefix}.constraints[{k}].trains[{j}]",
                                        f"unknown run {tid!r}, expected one of {known}"))
                continue
            if c.km is None or tid not in starts:
                continue
            track, km0, d = starts[tid]
            if (c.track is None or c.track == track) and d * (c.km - km0) <= 0:
                problems.append(Problem(file, f"{prefix}.constraints[{k}].km",
                                        f"the target is behind train {tid!r} (it starts at km {km0})"))
    if problems:
        raise InputError(problems)


def supervision_error(exc: ValueError, file: str, path: str) -> InputError:
    """Turn a supervision/driver/block data error into an :class:`InputError` at ``path``."""
    msg = str(exc)
    head, sep, rest = msg.partition(": ")
    if sep and " " not in head:
        return InputError(Problem(file, f"{path}.{head}" if path else head, rest))
    return InputError(Problem(file, path, msg))
