"""Booking of the network side of each step: the trains' electrical ledger, network totals, solver counters,
pantograph voltage range, and (when recording) the substation and storage rows, handed to the Recorder."""

from __future__ import annotations

import numpy as np

from railnet.engine.kernels import CURTAIL_TOL_W, Bound, book_supply
from railnet.engine.recorder import Recorder
from railnet.engine.supply import NetworkSupply, SupplyResult, TrainLoads
from railnet.units import J_PER_KWH


class SupplyBook:
    """Network totals [J] of a run, solver counters and per-step rows of a :class:`NetworkSupply`."""

    def __init__(self, supply: NetworkSupply, n_trains: int, record: bool, has_rheostat: np.ndarray,
                 recorder: Recorder):
        self.supply = supply
        self.record = record
        self.recorder = recorder  # substation and storage rows go there (streamed in chunks)
        self.totals = {"substations": 0.0, "grid_return": 0.0, "substation_losses": 0.0, "line_losses": 0.0,
                       "storage_charge": 0.0, "storage_discharge": 0.0}
        self.counts = {"snapshots": 0, "non_converged_steps": 0, "curtailed_steps": 0}
        self.v_pant = (np.inf, -np.inf)
        self.rail_max_v: float | None = None
        self.last_curtailed_t = np.full(n_trains, -np.inf)  # last step end [s] a train's traction was curtailed
        self._book = Bound(book_supply)
        self.has_rheostat = np.ascontiguousarray(has_rheostat, dtype=bool)
        if supply.bank is not None:
            recorder.storage_buffer(supply.bank.ids)

    def book(self, sup: SupplyResult, on_net: np.ndarray, dt: float, t0: float, J: np.ndarray) -> None:
        """Book the step's snapshot (power held over the step) into the ledger ``J`` and the totals."""
        bank = self.supply.bank
        onboard = self.supply.onboard_w if bank is not None else sup.trains.accepted_w
        vmin, vmax = self._book(J, on_net, sup.trains, float(dt), onboard, bank is not None, self.has_rheostat)
        if vmin <= vmax:
            self.v_pant = (min(self.v_pant[0], vmin), max(self.v_pant[1], vmax))
        tot = self.totals
        tot["substations"] += sup.source_w * dt
        tot["grid_return"] += sup.grid_return_w * dt
        tot["substation_losses"] += sup.substation_losses_w * dt
        tot["line_losses"] += sup.line_losses_w * dt
        tot["storage_charge"] += sup.storage_charge_w * dt
        tot["storage_discharge"] += sup.storage_discharge_w * dt
        if sup.rail_max_abs_v is not None:
            self.rail_max_v = max(self.rail_max_v or 0.0, float(sup.rail_max_abs_v))
        c = self.counts
        c["snapshots"] += 1
        c["non_converged_steps"] += int(not sup.converged)
        # also what the low-voltage limitation curtails; the same test as the curtailed energy (book_supply)
        short = on_net & (sup.trains.curtailed_w > CURTAIL_TOL_W)
        if short.any():
            c["curtailed_steps"] += 1
            self.last_curtailed_t[short] = t0 + dt
        if self.record:
            self.recorder.record_substations(t0 + dt, sup.sub_voltage_v, sup.sub_current_a, sup.sub_power_w,
                                             sup.sub_conducting)
            if bank is not None:
                self.recorder.record_storage(t0 + dt, bank.k.last)

    def idle(self, t0: float, dt: float, ticks: int, J: np.ndarray) -> None:
        """``ticks`` steps from ``t0`` [s] with no train on the network, which the engine does not solve: the storage
        devices self-discharge over them (:meth:`NetworkSupply.rest`); if a converter would exchange power with
        the unloaded line, each step is solved and booked as a loaded one is (no train in it)."""
        if self.supply.rest(dt, ticks):
            return
        n = len(self.last_curtailed_t)
        off, zero = np.zeros(n, dtype=bool), np.zeros(n)
        for k in range(ticks):
            sup = self.supply.solve(TrainLoads(off, zero, zero, zero, np.ones(n)), dt)
            self.supply.commit(dt)
            self.book(sup, off, dt, t0 + k * dt, J)

    def storage_summary(self) -> dict:
        bank = self.supply.bank
        if bank is None:
            return {}
        soc = bank.soc
        cyc = bank.cycles()
        return {"ledger_kwh": bank.ledger.kwh(), "residual_kwh": bank.ledger.residual_j() / J_PER_KWH,
                "devices": {d: {"soc_final": float(soc[k]), **cyc[d]} for k, d in enumerate(bank.ids)}}
