"""The supply seen by the trains each step: an ideal source, or the DC network solved as a snapshot.

Without a network (no ``electrical:`` part, or ``supply: ideal``) the engine integrates the pantograph power
itself against an ideal receptive source. ``NetworkSupply`` inserts the trains on their track's contact line
and solves the network (railnet.power); what it cannot supply is curtailed, what it refuses to take back
goes to the rheostat. The voltage limiter's first-order filter (Eq 3.12) shapes the returned power.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from railnet.engine.kernels import TrainSupply
from railnet.model.line import Topology
from railnet.power.limiter import first_order_step
from railnet.power.solver import PowerNetwork, PowerOptions
from railnet.power.storage import StorageBank


class TrainLoads(NamedTuple):
    """What the trains ask of the network in a solve: on the network (bool), head chainage [m], pantograph
    power [W] (negative: offered back), speed [m/s] and running direction (+1 / -1), all per train."""

    on_net: np.ndarray
    chainage_m: np.ndarray
    power_w: np.ndarray
    speed_mps: np.ndarray
    direction: np.ndarray


@dataclass
class SupplyResult:
    """A solved snapshot: per train (:class:`TrainSupply`, all N) and per substation [V, A, W]; network totals [W]."""

    trains: TrainSupply
    sub_voltage_v: np.ndarray
    sub_current_a: np.ndarray
    sub_power_w: np.ndarray
    sub_conducting: np.ndarray
    source_w: float
    grid_return_w: float
    substation_losses_w: float
    line_losses_w: float
    converged: bool
    curtailed: bool
    storage_charge_w: float = 0.0
    storage_discharge_w: float = 0.0
    rail_max_abs_v: float | None = None  # largest |rail potential| vs remote earth [V] (None: no rail model)


class NetworkSupply:
    """The line's DC network with its storage devices; trains on ``tracks``.

    ``devices``: lineside storage; ``onboard``: on-board storage by train id (``train_ids`` in engine order).
    """

    def __init__(self, topology: Topology, tracks: list[str], options: PowerOptions | None = None,
                 limiter_tau_s: float = 0.0, limiter_gain: float = 1.0, devices: list | None = None,
                 onboard: dict | None = None, train_ids: list[str] | None = None, source: str = "storage"):
        self.net = PowerNetwork(topology, options)
        self.train_ids = np.array(train_ids or [str(i) for i in range(len(tracks))], dtype=object)
        self.bank = StorageBank(list(devices or []), self.net, onboard, source) if (devices or onboard) else None
        self.storage_rows: list[tuple[float, object]] = []
        self.sub_ids = list(self.net.sub_ids)
        self.track_index = self.net.track_index(tracks)
        self.placement = None  # trains changing contact line along an itinerary (railnet.engine.placement)
        self.n = len(tracks)
        self.tau_s = limiter_tau_s
        self.gain = limiter_gain
        self.filtered_w = np.zeros(self.n)  # limiter filter state: returned power [W] >= 0
        # each train's port parameter in the last solve (NaN: not on the network then), Newton's start for it in the
        # next; written in place (the compiled loop shares this array and its rollback restores it)
        self.port_s = np.full(self.n, np.nan)

    def commit(self, dt_s: float) -> None:
        """Close the step with its last solve: the storage devices take that solve's converter powers for dt_s."""
        if self.bank is not None:
            self.last_storage = self.bank.advance(dt_s, self._state)

    def rest(self, dt_s: float, ticks: int) -> bool:
        """``ticks`` steps with no train on the network (not solved): the storage devices self-discharge over them
        (:meth:`railnet.power.storage.StorageBank.rest`). False when a storage converter would exchange power with
        the unloaded line: those steps then need the network solved."""
        return self.bank is None or self.bank.rest(dt_s, ticks)

    def solve(self, loads: TrainLoads, dt_s: float) -> SupplyResult:
        """Solve the step's snapshot; trains off the network get zeros (NaN voltage). The storage devices
        advance only on :meth:`commit` (a step may be solved again)."""
        on_net, chainage_m, demand_w = loads.on_net, loads.chainage_m, loads.power_w
        speed_mps, direction = loads.speed_mps, loads.direction
        idx = np.flatnonzero(on_net)
        ti, x = self.track_index[idx], chainage_m[idx]
        n = self.n
        self.onboard_w = np.zeros(n)  # exchanged with on-board storage, not with the line [W]
        ports = None
        p_line = demand_w[idx]
        if self.bank is not None:
            plan = self.bank.prepare(dt_s, ti, x, p_line, speed_mps[idx], direction[idx], list(self.train_ids[idx]))
            self.onboard_w[idx] = p_line - plan.power_w
            p_line, ports = plan.power_w, plan.ports
        st = self.net.solve(ti, x, p_line, converters=ports, port_s=self.port_s[idx])
        acc, rh, cu = np.zeros(n), np.zeros(n), np.zeros(n)
        acc[idx], rh[idx], cu[idx] = st.accepted_power_w, st.rheostat_w, st.curtailed_w
        if self.tau_s > 0.0:
            # Eq 3.12: the returned power follows the clamp's target through K / (1 + tau s); a filter that lags
            # behind the accepted power sends the difference to the rheostat (it never returns more than accepted)
            target = np.maximum(-acc, 0.0)
            y = first_order_step(self.filtered_w, target, dt_s, self.tau_s, self.gain)
            self.filtered_w = np.where(on_net, y, 0.0)
            clamped = np.zeros(n, dtype=bool)
            clamped[idx] = st.clamped
            lag = clamped & (self.filtered_w < target)
            if lag.any():
                rh = np.where(lag, rh + target - self.filtered_w, rh)
                acc = np.where(lag, -self.filtered_w, acc)
                st = self.net.solve(ti, x, acc[idx], converters=ports, port_s=st.port_s)
                acc[idx] = st.accepted_power_w
        self._state = st
        self.port_s[:] = np.nan
        self.port_s[idx] = st.port_s
        volt, cur = np.full(n, np.nan), np.zeros(n)
        volt[idx], cur[idx] = st.voltage_v, st.current_a
        return SupplyResult(TrainSupply(acc, rh, cu, volt, cur), st.sub_voltage_v, st.sub_current_a,
                            st.sub_power_w, st.sub_conducting, float(st.source_power_w), float(st.grid_return_w),
                            float(st.substation_losses_w), float(st.line_losses_w), bool(st.converged),
                            bool(st.curtailed), float(st.storage_charge_w), float(st.storage_discharge_w),
                            st.rail_max_abs_v)
