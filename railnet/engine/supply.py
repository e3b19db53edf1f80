"""The supply seen by the trains each step: an ideal source, or the DC network solved as a snapshot.

Without a network (no ``electrical:`` part, or ``supply: ideal``) the engine integrates the pantograph power
itself against an ideal receptive source. ``NetworkSupply`` inserts the trains on their track's contact line
and solves the network (railnet.power); what it cannot supply is curtailed, what it refuses to take back
goes to the rheostat. The voltage limiter's first-order filter (Eq 3.12) shapes the returned power. The
solve itself is compiled (railnet.engine.netsolve), the same for the Python step and the compiled loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from railnet.engine.kernels import Bound, TrainSupply
from railnet.engine.netsolve import Limiter, NetArrays, SubOut, storage_plan, supply_solve
from railnet.engine.placement import Placement, place
from railnet.model.line import Topology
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
    A solve is :func:`railnet.engine.netsolve.supply_solve` (the compiled loop's too); the rail-potential model,
    where the topology has one, follows it in Python.
    """

    def __init__(self, topology: Topology, tracks: list[str], options: PowerOptions | None = None,
                 limiter_tau_s: float = 0.0, limiter_gain: float = 1.0, devices: list | None = None,
                 onboard: dict | None = None, train_ids: list[str] | None = None, source: str = "storage"):
        self.net = net = PowerNetwork(topology, options)
        self.train_ids = np.array(train_ids or [str(i) for i in range(len(tracks))], dtype=object)
        self.bank = StorageBank(list(devices or []), self.net, onboard, source) if (devices or onboard) else None
        self.sub_ids = list(self.net.sub_ids)
        self.track_index = self.net.track_index(tracks)
        self.n = n = len(tracks)
        self.tau_s = float(limiter_tau_s)
        self.gain = float(limiter_gain)
        self.filtered_w = np.zeros(n)  # limiter filter state: returned power [W] >= 0 (written in place)
        # each train's port parameter in the last solve (NaN: not on the network then), Newton's start for it in the
        # next; written in place (the compiled loop shares this array and its rollback restores it)
        self.port_s = np.full(n, np.nan)
        self.limiter = Limiter(self.tau_s, self.gain, self.filtered_w)
        ob_dev = np.full(n, -1, np.int64)
        if self.bank is not None:
            where = {str(t): i for i, t in enumerate(self.train_ids)}
            for k, t in enumerate(self.bank.onboard_trains):
                if str(t) in where:
                    ob_dev[where[str(t)]] = self.bank.nl + k
        # the compiled bank (None without devices: the solve's specialisation then has no storage code)
        self.bank_arrays = self.bank.k if self.bank is not None else None
        self.plan = storage_plan(n, self.bank.n if self.bank is not None else 0, ob_dev)
        self.onboard_w = self.plan.onboard_w  # exchanged with on-board storage, not with the line [W]
        self._placement: Placement | None = None
        self._na = self._net_arrays(Placement.linear(n))
        ns = len(net.sub_ids)
        self._out = TrainSupply(np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, np.nan), np.zeros(n))
        self._sub = SubOut(np.zeros(ns), np.zeros(ns), np.zeros(ns), np.zeros(ns, dtype=bool))
        self._solve = Bound(supply_solve)

    def _net_arrays(self, pl: Placement) -> NetArrays:
        net = self.net
        return NetArrays(net._seg_f, net._seg_i, net._sub_f, net._sub_node, net._fe_a, net._fe_b, net._fe_g,
                         net._fix_order, net._fix_pos, net._b, net._opt_f, self.track_index, np.zeros(0), np.zeros(0),
                         np.zeros((2, 0), np.int64), np.zeros((6, 0)), pl, self.port_s)

    @property
    def placement(self) -> Placement | None:
        """Trains changing contact line along an itinerary (railnet.engine.placement); None: each on its track."""
        return self._placement

    @placement.setter
    def placement(self, pl: Placement | None) -> None:
        self._placement = pl
        self._na = self._net_arrays(pl if pl is not None else Placement.linear(self.n))

    @property
    def arrays(self) -> NetArrays:
        """The packed network the compiled solve takes (:class:`railnet.engine.netsolve.NetArrays`)."""
        return self._na

    def commit(self, dt_s: float) -> None:
        """Close the step with its last solve: the storage devices take that solve's converter powers for dt_s."""
        if self.bank is not None:
            sp = self.plan
            self.last_storage = self.bank.advanced(dt_s, sp.conv_p, sp.conv_v, sp.conv_conn, sp.conv_mode, True,
                                                   sp.pre, sp.offline, sp.active)

    def rest(self, dt_s: float, ticks: int) -> bool:
        """``ticks`` steps with no train on the network (not solved): the storage devices self-discharge over them
        (:meth:`railnet.power.storage.StorageBank.rest`). False when a storage converter would exchange power with
        the unloaded line: those steps then need the network solved."""
        return self.bank is None or self.bank.rest(dt_s, ticks)

    def solve(self, loads: TrainLoads, dt_s: float) -> SupplyResult:
        """Solve the step's snapshot; trains off the network get zeros (NaN voltage). The storage devices
        advance only on :meth:`commit` (a step may be solved again)."""
        on_net = np.ascontiguousarray(loads.on_net, dtype=bool)
        o, sb = self._out, self._sub
        V, src, grid, s_loss, l_loss, conv, curt, s_ch, s_dis = self._solve(
            self._na, self.net._V, on_net, _f64(loads.chainage_m), _f64(loads.power_w), _f64(loads.speed_mps),
            _f64(loads.direction), float(dt_s), o, sb, self.bank_arrays, self.plan,
            self.limiter)
        self.net._V = V
        rail = None
        if self.net.rail is not None:
            rail = self._rail_max(on_net, loads.chainage_m, o.current_a)
        return SupplyResult(TrainSupply(o.accepted_w.copy(), o.rheostat_w.copy(), o.curtailed_w.copy(),
                                        o.voltage_v.copy(), o.current_a.copy()),
                            sb.voltage_v.copy(), sb.current_a.copy(), sb.power_w.copy(), sb.conducting.copy(),
                            float(src), float(grid), float(s_loss), float(l_loss), bool(conv), bool(curt),
                            float(s_ch), float(s_dis), rail)

    def _rail_max(self, on_net: np.ndarray, chainage_m: np.ndarray, current_a: np.ndarray) -> float:
        """Largest |rail potential| of the last solve [V] (railnet.power.rail, in Python: scipy's sparse LU)."""
        idx = np.flatnonzero(on_net)
        pl = self._na.pl
        ti = np.empty(len(idx), np.int64)
        x = np.empty(len(idx))
        for k, i in enumerate(idx.tolist()):
            ti[k], x[k] = place(pl, self.track_index, i, float(chainage_m[i]))
        sp = self.plan
        conv = (sp.ci[0], sp.ci[1], sp.cf[0], sp.conv_i) if self.bank is not None else (None, None, None, None)
        r = self.net.rail.potentials(ti, x, current_a[idx], self._sub.current_a, *conv)
        return float(r["max_abs_v"])


def _f64(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float)
