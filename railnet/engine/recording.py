"""What an engine run reports besides the trains table: its event log and its raw output record."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TrainEvent:
    """A moment in a train's run: time [s], head chainage [m], speed [m/s]."""

    t_s: float
    train_id: str
    event: str
    position_m: float
    speed_mps: float
    detail: str = ""


@dataclass
class StalledTrain:
    """A train that made no progress for the stall time while it should have moved."""

    train_id: str
    t_s: float
    position_m: float
    reason: str
    cause: str = "traction"  # supply | traction | deadlock | blocked | held_at_signal | never_departed

    def as_dict(self) -> dict:
        return {"id": self.train_id, "t_s": self.t_s, "position_m": self.position_m, "reason": self.reason,
                "cause": self.cause}


class EventLog:
    """Events of the trains, located at their head chainage."""

    def __init__(self, ids: list[str], start_chainage_m: np.ndarray, direction: np.ndarray):
        self.ids = ids
        self.c0 = start_chainage_m
        self.dir = direction
        self.events: list[TrainEvent] = []

    def add(self, t_s: float, i: int, name: str, s_m: float, v_mps: float, detail: str = "") -> None:
        chain = self.c0[i] + self.dir[i] * s_m
        self.events.append(TrainEvent(float(t_s), self.ids[i], name, float(chain), float(v_mps), detail))


@dataclass
class EngineOutput:
    """Raw results of an engine run."""

    trains: object
    ledger: object
    events: list[TrainEvent]
    steps: int
    simulated_s: float
    arrival_s: np.ndarray
    depart_s: np.ndarray
    stop_times: list[list[tuple[str, float, float]]] = field(default_factory=list)
    max_speed_mps: np.ndarray | None = None
    distance_m: np.ndarray | None = None
    wall_s: float = 0.0
    substations: object = None
    network: bool = False
    supply_totals: dict[str, float] = field(default_factory=dict)
    solver: dict[str, int] = field(default_factory=dict)
    pantograph_v: tuple[float, float] = (np.nan, np.nan)
    storage: object = None
    storage_summary: dict = field(default_factory=dict)
    rail_max_v: float | None = None
    brake_applications: np.ndarray | None = None
    stalled: list[StalledTrain] = field(default_factory=list)
    not_departed: list[str] = field(default_factory=list)
    end_reason: str = ""
    safety: dict = field(default_factory=dict)
    idle_s: float = 0.0
