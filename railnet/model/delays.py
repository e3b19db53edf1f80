"""Input model of a scenario's ``delays:`` block: the random perturbations of a Monte-Carlo delays study.

Validation only, in the file's units (s, m/s2, %, km, km/h). The draws and their application to a scenario are
:mod:`railnet.studies.delays.draw`; ``railnet run`` ignores the block (a run is deterministic and on time).

::

    delays:
      entry: {probability: 0.3, distribution: exponential, mean_s: 120}       # per service, at its origin
      dwell: {probability: 0.3, distribution: lognormal, mean_s: 60, sigma: 0.8, max_s: 600}  # per stop
      # or {distribution: empirical, csv: observed_delays.csv, column: delay_s}: resampled observations [s]
      driver:                                   # per service, uniform within [low, high]
        braking_deceleration_mps2: [0.5, 0.7]
        coasting_supplement_percent: [0, 4]
      disturbances:                             # each happens in a run with its probability
        - {kind: speed_restriction, track: "1", from_km: 40, to_km: 42, speed_kmh: 60,
           from_s: "07:30", until_s: "08:30", probability: 0.5}
        - {kind: substation_out, substation: SSE05, from_s: "08:00", to_s: "09:00", probability: 0.2}

Inside a given block a missing ``entry`` or ``dwell`` means no such delay; a scenario without a block gets
:data:`DEFAULT_DELAYS` in the delays study (30 % of services delayed at entry and 30 % of stops extended,
each exponential with a 2 min mean).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, field_validator, model_validator

from railnet.model.base import SafeId, Strict, bounded
from railnet.model.timetable import MAX_CLOCK_S, ClockS, OptClockS

Km = bounded(0.0, 10_000.0, "km")
DelayS = bounded(0.0, MAX_CLOCK_S, "s")
Probability = bounded(0.0, 1.0, "")
MAX_EMPIRICAL_ROWS = 1_000_000


class DelayDistribution(Strict):
    """A delay drawn per service (entry) or per stop (dwell): with ``probability`` it is delayed at all, and then
    by a value [s] of ``distribution``, at most ``max_s``.

    - ``none``: never delayed;
    - ``exponential``: mean ``mean_s``;
    - ``lognormal``: mean ``mean_s`` [s] and ``sigma`` the standard deviation of the delay's logarithm [-] (so
      the median is ``mean_s * exp(-sigma**2 / 2)``);
    - ``empirical``: an observation drawn with replacement from column ``column`` of the CSV file ``csv``
      (delays in seconds, >= 0; path relative to the scenario file).
    """

    distribution: Literal["none", "exponential", "lognormal", "empirical"] = "exponential"
    probability: Probability = Field(  # type: ignore[valid-type]
        default=0.3, description="share of services (entry) or stops (dwell) delayed at all, 0-1 [-]")
    mean_s: bounded(0.0, MAX_CLOCK_S, "s", lo_open=True) = Field(  # type: ignore[valid-type]
        default=120.0, description="mean of a delay, when delayed (exponential, lognormal) [s]")
    sigma: bounded(0.0, 5.0, "", lo_open=True) = Field(  # type: ignore[valid-type]
        default=1.0, description="lognormal: standard deviation of the delay's logarithm [-]")
    max_s: bounded(0.0, MAX_CLOCK_S, "s", lo_open=True) | None = Field(  # type: ignore[valid-type]
        default=None, description="a drawn delay is at most this [s]; absent: no cap")
    csv: str | None = Field(default=None, description="empirical: CSV file of observed delays [s], relative to "
                                                      "the scenario")
    column: str = Field(default="delay_s", description="empirical: the CSV column of the delays [s]")

    @model_validator(mode="after")
    def _csv(self) -> DelayDistribution:
        if self.distribution == "empirical" and not self.csv:
            raise ValueError("csv: an empirical distribution needs the CSV file of observed delays")
        if self.distribution != "empirical" and self.csv is not None:
            raise ValueError(f"csv: only an empirical distribution reads a CSV, this one is {self.distribution}")
        return self

    @property
    def active(self) -> bool:
        """Whether any delay can be drawn."""
        return self.distribution != "none" and self.probability > 0.0


NO_DELAY = DelayDistribution(distribution="none", probability=0.0)


def _range(lo: float, hi: float, unit: str, lo_open: bool = False):
    check = bounded(lo, hi, unit, lo_open=lo_open)

    def order(v: tuple[float, float]) -> tuple[float, float]:
        if v[1] < v[0]:
            raise ValueError(f"must be [low, high] with low <= high, got [{v[0]:g}, {v[1]:g}]")
        return v
    return Annotated[tuple[check, check], AfterValidator(order)]  # type: ignore[valid-type]


class DriverVariation(Strict):
    """Per service, values drawn uniformly within [low, high]: the braking deceleration the driver brakes with
    [m/s2] (replacing the service's braking style) and the running-time supplement spent coasting [%]."""

    braking_deceleration_mps2: _range(0.0, 3.0, "m/s2", lo_open=True) | None = Field(  # type: ignore[valid-type]
        default=None, description="[low, high] of the braking deceleration, within (0, 3] [m/s2]")
    coasting_supplement_percent: _range(0.0, 100.0, "%") | None = Field(  # type: ignore[valid-type]
        default=None, description="[low, high] of the running-time supplement spent coasting, within 0-100 [%]")

    @property
    def active(self) -> bool:
        return self.braking_deceleration_mps2 is not None or self.coasting_supplement_percent is not None


class SpeedRestrictionDisturbance(Strict):
    """A temporary speed restriction (an ETCS/lineside TSR of the scenario's signalling) that happens with
    ``probability`` in a run."""

    kind: Literal["speed_restriction"]
    track: SafeId
    from_km: Km  # type: ignore[valid-type]
    to_km: Km  # type: ignore[valid-type]
    speed_kmh: bounded(0.0, 600.0, "km/h", lo_open=True)  # type: ignore[valid-type]
    direction: Literal["increasing", "decreasing", "both"] = "both"
    from_s: ClockS = Field(default=0.0, description="start (clock or s)")
    until_s: OptClockS = Field(default=None, description="end (clock or s); absent: to the end of the run")
    probability: Probability = Field(default=1.0, description="chance it happens in a run, 0-1 [-]")  # type: ignore[valid-type]

    @field_validator("track", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @model_validator(mode="after")
    def _span(self) -> SpeedRestrictionDisturbance:
        if self.to_km <= self.from_km:
            raise ValueError(f"to_km: must be > from_km ({self.from_km:g}), got {self.to_km:g}")
        if self.until_s is not None and self.until_s <= self.from_s:
            raise ValueError(f"until_s: must be after from_s ({self.from_s:g} s), got {self.until_s:g}")
        return self


class SubstationOutDisturbance(Strict):
    """A substation out of service over [from_s, to_s) (the scenario's outage mechanism) with ``probability``."""

    kind: Literal["substation_out"]
    substation: SafeId
    from_s: ClockS = Field(default=0.0, description="start of the outage (clock or s)")
    to_s: OptClockS = Field(default=None, description="end of the outage (clock or s); absent: to the end")
    probability: Probability = Field(default=1.0, description="chance it happens in a run, 0-1 [-]")  # type: ignore[valid-type]

    @field_validator("substation", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @model_validator(mode="after")
    def _order(self) -> SubstationOutDisturbance:
        if self.to_s is not None and self.to_s <= self.from_s:
            raise ValueError(f"to_s: must be after from_s ({self.from_s:g} s), got {self.to_s:g}")
        return self


Disturbance = Annotated[SpeedRestrictionDisturbance | SubstationOutDisturbance, Field(discriminator="kind")]


class DelayModel(Strict):
    """A scenario's ``delays:`` block: the random perturbations of ``railnet study delays`` and of the optimisers'
    ``--delays-runs`` (``railnet run`` ignores it). Inside a given block a missing ``entry`` or ``dwell`` means no
    such delay; a scenario without a block gets the default: 30 % of services delayed at entry and 30 % of
    intermediate stops extended, each exponential with a 2 min mean. Entry delay: the service leaves its origin
    that much late (its scheduled times stay). Dwell extension: the stop's minimum dwell becomes its scheduled
    dwell plus the extension. docs/studies.md, Delays."""

    entry: DelayDistribution = Field(default=NO_DELAY, description="per service: delay at its origin")
    dwell: DelayDistribution = Field(default=NO_DELAY, description="per intermediate stop: dwell extension")
    driver: DriverVariation | None = Field(default=None, description="per service: braking and coasting drawn")
    disturbances: list[Disturbance] = Field(default_factory=list, max_length=1000,
                                            description="speed restrictions and substation outages, each with a "
                                                        "probability per run")

    @property
    def is_zero(self) -> bool:
        """Nothing is ever perturbed: every run equals the deterministic one."""
        return (not self.entry.active and not self.dwell.active and (self.driver is None or not self.driver.active)
                and not any(d.probability > 0 for d in self.disturbances))

    def empirical(self) -> list[tuple[str, DelayDistribution]]:
        """(field, distribution) of the empirical distributions (their CSV files are inputs of the study)."""
        return [(k, d) for k, d in (("entry", self.entry), ("dwell", self.dwell)) if d.distribution == "empirical"]


#: the delay model of a scenario without a ``delays:`` block: 30 % of services delayed at entry and 30 % of
#: intermediate stops extended, each by an exponential delay with a 2 min mean
DEFAULT_DELAYS = DelayModel(entry=DelayDistribution(distribution="exponential", probability=0.3, mean_s=120.0),
                            dwell=DelayDistribution(distribution="exponential", probability=0.3, mean_s=120.0))


def lognormal_mu(mean_s: float, sigma: float) -> float:
    """The log-space location of a lognormal delay of mean ``mean_s`` [s] and log-space deviation ``sigma``."""
    return math.log(mean_s) - 0.5 * sigma * sigma
