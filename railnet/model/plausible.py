"""Warnings for physical values that pass the fields' error bounds but are unusual: a railway engineer may mean
them (a 2 km freight train, a very light contact line) or may have slipped (kW for MW). Each warning is a
:class:`Problem` whose message starts with ``warning:``; ``validate`` and ``run`` print them and go on.

The bounds here and the fields' error bounds are the table of docs/input_rules.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from railnet.errors import Problem
from railnet.model.line import Line
from railnet.model.rollingstock import EffortCurve, Vehicle


@dataclass(frozen=True)
class Usual:
    """The usual range of one quantity [unit] and where it comes from."""

    what: str
    unit: str
    lo: float
    hi: float
    why: str

    def check(self, file: str, path: str, v: float | None) -> list[Problem]:
        if v is None or not math.isfinite(v) or self.lo <= v <= self.hi or v == 0.0:
            return []
        return [Problem(file, path, f"warning: {self.what} {v:g} {self.unit} is outside the usual "
                                    f"{self.lo:g}-{self.hi:g} {self.unit} ({self.why}); check the unit")]


POWER = Usual("power", "kW", 100.0, 25_000.0, "a tram about 300 kW, an ETR 1000 9.8 MW, three heavy locomotives "
              "about 20 MW")
AUXILIARY = Usual("auxiliary power", "kW", 1.0, 2_000.0, "a long loco-hauled train's hotel load is 0.5-1 MW")
TRAIN_LENGTH = Usual("train length", "m", 10.0, 1_500.0, "a single railcar is over 10 m, European freight trains "
                     "are at most 740-750 m")
BRAKE_PERCENT = Usual("brake percentage", "%", 30.0, 250.0, "the range of the ETCS conversion model, SUBSET-026 "
                      "3.13.3")
CONDUCTOR = Usual("conductor resistance", "ohm/km", 0.005, 0.5, "a DC contact line loop is about 0.02-0.1 ohm/km, "
                  "running rails about 0.01")


def _curve(file: str, path: str, curve: EffortCurve) -> list[Problem]:
    p = curve.power_kw
    if isinstance(p, dict):
        return [w for k, v in p.items() for w in POWER.check(file, f"{path}.power_kw.{k}", v)]
    return POWER.check(file, f"{path}.power_kw", p)


def vehicle_warnings(veh: Vehicle, file: str) -> list[Problem]:
    """Unusual figures of a rolling-stock file."""
    out = _curve(file, "traction", veh.traction)
    if veh.electric_brake is not None:
        out += _curve(file, "electric_brake.effort", veh.electric_brake.effort)
    out += AUXILIARY.check(file, "auxiliary_power_kw", veh.auxiliary_power_kw)
    out += TRAIN_LENGTH.check(file, "length_m", veh.length_m)
    out += BRAKE_PERCENT.check(file, "braked_mass_percent", veh.braked_mass_percent)
    return out


def line_warnings(line: Line, file: str) -> list[Problem]:
    """Unusual figures of a topology file."""
    el = line.electrical
    if el is None:
        return []
    out = CONDUCTOR.check(file, "electrical.contact_line_ohm_per_km", el.contact_line_ohm_per_km)
    out += CONDUCTOR.check(file, "electrical.rail_ohm_per_km", el.rail_ohm_per_km)
    for tid, t in el.tracks.items():
        out += CONDUCTOR.check(file, f"electrical.tracks.{tid}.contact_line_ohm_per_km", t.contact_line_ohm_per_km)
        out += CONDUCTOR.check(file, f"electrical.tracks.{tid}.rail_ohm_per_km", t.rail_ohm_per_km)
    return out


MIN_USUAL_INTERVAL_S = 60.0  # no railway runs trains on one track closer (a metro's tightest headway is about 90 s)


def pattern_warnings(patterns: list, file: str, where: str = "timetable.patterns") -> list[Problem]:
    """A periodic pattern repeating more often than every minute on one track: a warning (the signalling holds
    the trains, delaying them; without signalling they overlap), since ``every: 1`` may mean a minute, not 1 s."""
    out = []
    for k, p in enumerate(patterns):
        if p.every < MIN_USUAL_INTERVAL_S:
            out.append(Problem(file, f"{where}[{k}].every", f"warning: a service every {p.every:g} s on one track is "
                                                             "closer than any railway's headway (a metro's tightest "
                                                             "is about 90 s, a high-speed line's 2-3 min); check "
                                                             "the unit ('5 min', not 5)"))
    return out
