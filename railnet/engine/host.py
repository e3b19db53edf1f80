"""The engine as its step sees it: what :class:`railnet.engine.step.Stepper` reads and calls of the
:class:`railnet.engine.core.Engine` that owns it, as a structural type (the Engine builds its Stepper, so step.py
names the Engine through this view instead of importing railnet.engine.core: no import circle)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from railnet.driving.driver import RouteArrays, RoutePack
    from railnet.engine.booking import SupplyBook
    from railnet.engine.kernels import LineArrays, StepWork, TrainState
    from railnet.engine.ledger import Ledger
    from railnet.engine.recorder import Recorder
    from railnet.engine.safety import SafetyMonitor
    from railnet.engine.signalling import SignallingControl
    from railnet.engine.stretch import StretchRunner
    from railnet.engine.supply import NetworkSupply
    from railnet.physics.vehicle import Fleet, FleetArrays
    from railnet.signalling.clearance import Fleet as ClearanceFleet


class StepHost(Protocol):
    """The Engine's state and status changes used by a step (see :class:`railnet.engine.core.Engine`)."""

    n: int
    ids: list[str]
    cfg: Any  # railnet.engine.core.EngineConfig
    state: TrainState
    work: StepWork
    fleet: Fleet
    fleet_arrays: FleetArrays
    route_arrays: RouteArrays
    line_arrays: LineArrays
    pack: RoutePack
    ledger: Ledger
    depart: np.ndarray  # departure times [s]
    held: np.ndarray  # bool: departure held while the start is occupied
    signalling: SignallingControl | None
    supply: NetworkSupply | None
    book: SupplyBook | None
    recorder: Recorder
    safety: SafetyMonitor
    stretch: StretchRunner | None

    def event(self, t: float, i: int, name: str, detail: str = "") -> None: ...

    def fleet_view(self) -> ClearanceFleet: ...

    def stalls(self, t: float) -> None: ...

    def never_departed(self, i: int, t: float, j: int = -1) -> None: ...

    def arrive(self, i: int, t: float) -> None: ...
