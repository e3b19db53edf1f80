"""Scenario input model: which topology, which vehicles, which runs, and the time step."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from railnet.model.base import SafeId, SafeName, Strict, bounded
from railnet.model.delays import DelayModel
from railnet.model.outage import Outage
from railnet.model.rollingstock import AuxKw, PowerKw
from railnet.model.signalling import ScenarioSignalling
from railnet.model.storage import StorageDevice
from railnet.model.timetable import DrivingStyle, OptClockS, Service, Timetable, _times, parse_clock

MAX_TIME_S = 7 * 86400.0  # the engine's horizon (railnet.engine.core.EngineConfig.max_time_s)
Seconds = bounded(0.0, MAX_TIME_S, "s")
Km = bounded(0.0, 10_000.0, "km")


class VehicleRef(Strict):
    """A vehicle used by the scenario: a bundled name or a path, and the supply-dependent choices."""

    file: str
    supply_system: str = "3kV_DC"
    traction_power_kw: PowerKw | None = Field(  # type: ignore[valid-type]
        default=None, description="overrides the vehicle's power figure")
    auxiliary_power_kw: AuxKw | None = None  # type: ignore[valid-type]
    blending: Literal["electric_first", "pneumatic_only", "proportional", "electric_request"] | None = Field(
        default=None, description="overrides the vehicle's blending strategy")
    note: str = ""


class StopSpec(Strict):
    """An intermediate stop of a timetable run."""

    station: SafeName
    dwell_s: bounded(0.0, None, "s") = 60.0  # type: ignore[valid-type]  # minimum dwell
    arrival_s: OptClockS = Field(default=None, description="scheduled arrival (clock or s)")
    departure_s: OptClockS = Field(default=None, description="scheduled departure: held until then (clock or s)")
    platform: str | None = None


class MissionProfile(Strict):
    """Thesis mission profile: accelerate to a target speed, cruise, brake at a position with a request.

    Without ``brake_at_km`` the train brakes as soon as it reaches the target speed (the validation
    manoeuvre of thesis 4.2: standstill to 60 m/s, then full braking).
    """

    kind: Literal["mission"]
    start_km: Km
    direction: Literal["increasing", "decreasing"] = "increasing"
    target_speed_kmh: bounded(0.0, 600.0, "km/h", lo_open=True)  # type: ignore[valid-type]
    brake_at_km: Km | None = None
    brake_at_s: Seconds | None = Field(default=None, description="start braking at this time (simultaneous "
                                                                 "braking of several trains)")
    brake_after_stop_of: SafeId | None = Field(default=None, description="start braking when this run has stopped")
    braking_request: float = Field(default=1.0, gt=0, le=1, description="Eq 4.1: applied / available effort")
    respect_speed_limits: bool = True

    @model_validator(mode="after")
    def _one_trigger(self) -> MissionProfile:
        given = [k for k in ("brake_at_km", "brake_at_s", "brake_after_stop_of") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"{given[1]}: give at most one braking trigger, got {', '.join(given)}")
        return self


class TimetableProfile(Strict):
    """Station-to-station run at minimum running time, or with a running-time supplement by coasting."""

    kind: Literal["timetable"]
    origin: SafeName = Field(alias="from")
    destination: SafeName = Field(alias="to")
    stops: list[StopSpec] = Field(default_factory=list)
    supplement_percent: float = Field(default=0.0, ge=0, le=100)
    arrival_s: OptClockS = Field(default=None, description="scheduled arrival at the destination (clock or s); "
                                                           "with it the run drives to its timetable")
    origin_platform: str | None = None
    destination_platform: str | None = None

    @property
    def scheduled(self) -> bool:
        """The run has scheduled times to drive to (a timetable service)."""
        return self.arrival_s is not None or any(s.arrival_s is not None or s.departure_s is not None
                                                 for s in self.stops)


Profile = Annotated[MissionProfile | TimetableProfile, Field(discriminator="kind")]


class Run(Strict):
    """One train run: vehicle, track, departure time and driving profile."""

    id: SafeId
    vehicle: str
    track: SafeId
    depart_s: bounded(0.0, None, "s") = 0.0  # type: ignore[valid-type]  (the run's time bound: engine.clock)
    profile: Profile
    style: DrivingStyle | None = Field(default=None, description="braking, coasting and eco-cruise choices")

    @field_validator("track", "id", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @field_validator("depart_s", mode="before")
    @classmethod
    def _clock(cls, v: object) -> object:
        return parse_clock(v) if isinstance(v, str) else v


class PowerSettings(Strict):
    """How the trains are supplied: the topology's DC network (``auto``) or an ideal receptive source."""

    supply: Literal["auto", "ideal"] = "auto"
    max_voltage_v: bounded(100.0, 50_000.0, "V") = Field(  # type: ignore[valid-type]
        default=3900.0, description="on-board voltage limiter Vmax")
    limiter_tau_s: bounded(0.0, 3600.0, "s") = Field(  # type: ignore[valid-type]
        default=0.0, description="Eq 3.12 time constant; 0: instantaneous clamp")
    limiter_gain: bounded(0.0, 1e6, "", lo_open=True) = Field(default=1.0, description="Eq 3.12 gain K")  # type: ignore[valid-type]
    lv_limitation: bool = True
    lv_full_v: bounded(0.0, 50_000.0, "V", lo_open=True) = Field(  # type: ignore[valid-type]
        default=2700.0, description="full traction current at or above (assumed)")
    lv_zero_v: bounded(0.0, 50_000.0, "V", lo_open=True) = Field(  # type: ignore[valid-type]
        default=2000.0, description="no traction current at (Umin2, EN 50163)")
    substation_limit: Literal["droop", "thesis"] = "droop"
    simplified: bool = Field(default=False, description="thesis's simplified topology: one span crossed periodically")

    @model_validator(mode="after")
    def _order(self) -> PowerSettings:
        if self.lv_zero_v >= self.lv_full_v:
            raise ValueError(f"lv_zero_v: must be below lv_full_v ({self.lv_full_v}), got {self.lv_zero_v}")
        return self


class ScenarioFile(Strict):
    """A scenario file."""

    name: str
    description: str = ""
    notes: list[str] = Field(default_factory=list)
    topology: str
    dt_s: bounded(0.001, 10.0, "s") = 0.5  # type: ignore[valid-type]
    until_s: bounded(0.0, MAX_TIME_S, "s", lo_open=True) | None = None  # type: ignore[valid-type]
    curve_formula: Literal["thesis", "roeckl"] = "thesis"
    power: PowerSettings = Field(default_factory=PowerSettings)
    storage: list[StorageDevice] = Field(default_factory=list,
                                         description="storage devices added to the topology's for this scenario")
    replace_storage: bool = Field(default=False, description="use only the scenario's devices, not the topology's")
    outages: list[Outage] = Field(default_factory=list, description="substations out of service over a time "
                                                                 "window (docs/optimise.md, Contingency)")
    signalling: ScenarioSignalling | None = Field(default=None, description="ETCS supervision, driver, constraints; "
                                                                              "absent: trains follow their missions")
    delays: DelayModel | None = Field(default=None, description="random delays of the delays study (railnet study "
                                                                 "delays, --delays-runs); ignored by railnet run")
    vehicles: dict[SafeId, VehicleRef] = Field(min_length=1)
    runs: list[Run] = Field(default_factory=list, max_length=10_000)
    timetable: Timetable | None = Field(default=None, description="services, patterns, CSV or GTFS; expanded "
                                                                  "into runs by the loader")

    @field_validator("vehicles", mode="before")
    @classmethod
    def _short_refs(cls, v: object) -> object:
        if isinstance(v, dict):
            return {k: ({"file": x} if isinstance(x, str) else x) for k, x in v.items()}
        return v

    @model_validator(mode="after")
    def _refs(self) -> ScenarioFile:
        ids = [r.id for r in self.runs]
        for i, r in enumerate(self.runs):
            if r.vehicle not in self.vehicles:
                raise ValueError(f"runs[{i}].vehicle: unknown vehicle {r.vehicle!r}, expected one of "
                                 f"{sorted(self.vehicles)}")
            if ids.count(r.id) > 1:
                raise ValueError(f"runs[{i}].id: duplicate run id {r.id!r}")
            after = getattr(r.profile, "brake_after_stop_of", None)
            if after is not None and (after not in ids or after == r.id):
                raise ValueError(f"runs[{i}].profile.brake_after_stop_of: must name another run, got {after!r}")
        return self

    @model_validator(mode="after")
    def _some_trains(self) -> ScenarioFile:
        if not self.runs and self.timetable is None:
            raise ValueError("runs: give at least one run, or a timetable")
        return self


# -- expansion into the engine's runs -------------------------------------------------------------------------
def expand_services(services: list[Service]) -> list[Run]:
    """Runs (timetable profiles with scheduled times) of checked services; pure.

    The run departs at the first stop's scheduled departure; intermediate stops keep their scheduled
    arrival, departure and minimum dwell; the destination's scheduled arrival closes the profile.
    """
    runs = []
    for s in services:
        first, last = s.stops[0], s.stops[-1]
        arr_last, _ = _times(last)
        mids = []
        for st in s.stops[1:-1]:
            a, d = _times(st)
            mids.append(StopSpec(station=st.stop, dwell_s=st.min_dwell_s, arrival_s=a, departure_s=d,
                                 platform=st.platform))
        prof = TimetableProfile(kind="timetable", origin=first.stop, destination=last.stop, stops=mids,
                                supplement_percent=0.0, arrival_s=arr_last, origin_platform=first.platform,
                                destination_platform=last.platform)
        runs.append(Run(id=s.id, vehicle=s.vehicle, track=s.route, depart_s=float(first.departure or 0.0),
                        profile=prof, style=s.style))
    return runs
