"""Booking of the network side of each step: the trains' electrical ledger, network totals, solver counters,
pantograph voltage range, and (when recording) the substation and storage rows."""

from __future__ import annotations

import numpy as np
import pandas as pd

from railnet.engine.kernels import Bound, book_supply
from railnet.engine.supply import NetworkSupply, SupplyResult
from railnet.units import J_PER_KWH

SUBSTATION_COLUMNS = ["t_s", "id", "voltage_v", "current_a", "power_w", "conducting"]
STORAGE_COLUMNS = ["t_s", "id", "soc", "voltage_v", "current_a", "power_w"]


class SupplyBook:
    """Network totals [J] of a run, solver counters and per-step rows of a :class:`NetworkSupply`."""

    def __init__(self, supply: NetworkSupply, n_trains: int, record: bool, has_rheostat: np.ndarray):
        self.supply = supply
        self.record = record
        self.totals = {"substations": 0.0, "grid_return": 0.0, "substation_losses": 0.0, "line_losses": 0.0,
                       "storage_charge": 0.0, "storage_discharge": 0.0}
        self.counts = {"snapshots": 0, "non_converged_steps": 0, "curtailed_steps": 0}
        self.v_pant = (np.inf, -np.inf)
        self.rail_max_v: float | None = None
        self.last_curtailed_t = np.full(n_trains, -np.inf)  # last step end [s] a train's traction was curtailed
        self.sub_blocks: list[tuple[float, SupplyResult]] = []
        self.storage_blocks: list[dict] = []
        self._book = Bound(book_supply)
        self.has_rheostat = np.ascontiguousarray(has_rheostat, dtype=bool)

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
        short = on_net & (sup.trains.curtailed_w > 0.0)  # also what the low-voltage limitation curtails
        if sup.curtailed or short.any():
            c["curtailed_steps"] += 1
            self.last_curtailed_t[short] = t0 + dt
        if self.record:
            self.sub_blocks.append((t0 + dt, sup))
            if bank is not None:
                self.storage_blocks.append(bank.records(t0 + dt))

    def substation_frame(self) -> pd.DataFrame:
        """Substation rows: one per substation per step [V, A, W]."""
        if not self.sub_blocks:
            return pd.DataFrame(columns=SUBSTATION_COLUMNS)
        ids = np.array(self.supply.sub_ids, dtype=object)
        k = len(ids)
        b = self.sub_blocks
        return pd.DataFrame({
            "t_s": np.repeat([x[0] for x in b], k), "id": np.tile(ids, len(b)),
            "voltage_v": np.concatenate([x[1].sub_voltage_v for x in b]),
            "current_a": np.concatenate([x[1].sub_current_a for x in b]),
            "power_w": np.concatenate([x[1].sub_power_w for x in b]),
            "conducting": np.concatenate([x[1].sub_conducting for x in b]).astype(bool)})

    def storage_frame(self) -> pd.DataFrame:
        if not self.storage_blocks:
            return pd.DataFrame(columns=STORAGE_COLUMNS)
        keys = list(self.storage_blocks[0])
        return pd.DataFrame({k: np.concatenate([np.asarray(b[k]) for b in self.storage_blocks]) for k in keys})

    def storage_summary(self) -> dict:
        bank = self.supply.bank
        if bank is None:
            return {}
        soc = bank.soc
        cyc = bank.cycles()
        return {"ledger_kwh": bank.ledger.kwh(), "residual_kwh": bank.ledger.residual_j() / J_PER_KWH,
                "devices": {d: {"soc_final": float(soc[k]), **cyc[d]} for k, d in enumerate(bank.ids)}}
