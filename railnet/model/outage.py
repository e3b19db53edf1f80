"""Scheduled substation outages (the scenario's ``outages:`` list): a substation out of service from ``from_s``
to ``to_s`` (clock ``HH:MM[:SS]`` or seconds; ``to_s`` absent = to the end of the run).

While out, the substation's rectifier is open in both directions: its busbar, feeders and any storage device at
it stay connected to the line, but its source supplies nothing and takes nothing back (an N-1 contingency).
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from railnet.model.base import SafeId, Strict
from railnet.model.timetable import OptClockS


class Outage(Strict):
    """One substation out of service over [from_s, to_s) [s]."""

    substation: SafeId
    from_s: OptClockS = Field(default=0.0, description="start of the outage (clock or s); default the start")
    to_s: OptClockS = Field(default=None, description="end of the outage (clock or s); absent: to the end")

    @field_validator("substation", mode="before")
    @classmethod
    def _str(cls, v: object) -> object:
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @model_validator(mode="after")
    def _order(self) -> Outage:
        if self.from_s is None:
            self.from_s = 0.0
        if not 0.0 <= self.from_s:
            raise ValueError(f"from_s: must be >= 0 s, got {self.from_s:g}")
        if self.to_s is not None and not self.to_s > self.from_s:
            raise ValueError(f"to_s: must be after from_s ({self.from_s:g} s), got {self.to_s:g}")
        return self


def outage_problems(outages: list[Outage], substation_ids: list[str] | None,
                    prefix: str = "outages") -> list[tuple[str, str]]:
    """Checks against the line: ``[(field path, message)]``; ``substation_ids`` None = the line has no network."""
    if not outages:
        return []
    if substation_ids is None:
        return [(prefix, "substation outages need a line with an electrical part (a DC network)")]
    return [(f"{prefix}[{i}].substation", f"unknown substation {o.substation!r}, expected one of {substation_ids}")
            for i, o in enumerate(outages) if o.substation not in substation_ids]
