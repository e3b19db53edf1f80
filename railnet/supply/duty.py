"""Overload capability of transformer + rectifier groups by duty class (IEC 60146-1-1 / EN 50328 style).

Each class is a list of points (load [per unit of the rated power], duration [s]): the group carries the load for
the duration after running at its rated load. The figures are the usual ones of the IEC 60146-1-1 duty classes
(I: continuous only; II: 150 % 1 min; III: 150 % 2 min; IV: 125 % 2 h, 200 % 10 s; V: 150 % 2 h, 200 % 1 min;
VI, heavy traction: 150 % 2 h, 300 % 1 min); railnet does not quote the standard's tables and treats them as
assumptions (docs/supply.md). Class VI is the one EN 50328 names for heavy-traction substations.
"""

from __future__ import annotations

from dataclasses import dataclass

from railnet.model.supply_ratings import DUTY_CLASS_NAMES


@dataclass(frozen=True)
class DutyClass:
    """A duty class: ``points`` of (overload [pu], duration [s]) above the continuous rating 1.0 pu."""

    name: str
    points: tuple[tuple[float, float], ...]

    @property
    def longest_s(self) -> float:
        """The longest overload duration [s] (0 for a class without overload)."""
        return max((d for _, d in self.points), default=0.0)


DUTY_CLASSES: dict[str, DutyClass] = {
    "I": DutyClass("I", ()),
    "II": DutyClass("II", ((1.5, 60.0),)),
    "III": DutyClass("III", ((1.5, 120.0),)),
    "IV": DutyClass("IV", ((1.25, 7200.0), (2.0, 10.0))),
    "V": DutyClass("V", ((1.5, 7200.0), (2.0, 60.0))),
    "VI": DutyClass("VI", ((1.5, 7200.0), (3.0, 60.0))),
}
assert tuple(DUTY_CLASSES) == DUTY_CLASS_NAMES
# The continuous rating (1.0 pu) holds for the RMS load over a day (the load cycle the overloads belong to; a run
# shorter than a day is taken as repeating through it, so the check covers the run). Class I has no overload:
# its 1-min RMS must stay within the rating too.
CONTINUOUS_WINDOW_S = 86400.0
NO_OVERLOAD_WINDOW_S = 60.0
