"""Energy storage device models (thesis 3.2.2) and the per-step storage bank the engine drives.

Signs: device current and power > 0 charging. A step holds the line-side converter power of the network solve
constant over ``dt_s`` (zero-order hold, as the engine's fixed step does).

Battery (arrays over devices): open-circuit voltage V_oc(SOC) (table or Tremblay/Shepherd), series resistance
R_s to the terminals and a parallel (self-discharge) resistance R_p across the source (Fig 3.13):
V_t = V_oc + R_s I_t, source current I = I_t - V_oc / R_p, and (Eq 3.27 with consistent units)
SOC = SOC0 + int(eta I dt) / (3600 Q_Ah), eta on charge, 1/eta on discharge, eta = eta(|I|, SOC).
Stored (chemical) energy changes by V_oc dSOC 3600 Q_Ah per step; the rest of the terminal energy is loss.

Supercapacitor: capacitor voltage V_c = Q / C behind the ESR, V_t = V_c + ESR I, self-discharge through a
leakage resistance (exact exponential over the step); the current of a step solves P = (V_c,mid + ESR I) I with the
mid-step capacitor voltage, so terminal energy = stored-energy change + ESR loss exactly (without leakage).

Converter: line-side power P_line (+ absorbed) <-> device power eta_c P_line (charging) or P_line / eta_c
(discharging). Inside the network solve it is a controlled source (:class:`railnet.power.solver.ConverterPorts`):
idle between the thresholds, regulating the line at a threshold beyond it, up to the step's available power (the
rating, derated near the SOC limits, and what the device can take or give within its SOC window, current and
power limits over this step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railnet.errors import InputError, Problem
from railnet.model.storage import (
    Battery,
    EfficiencyTable,
    Ocv,
    OnBoardStorage,
    StorageDevice,
    Supercapacitor,
    storage_problems,
)
from railnet.power.ledger import StorageLedger, TurningPoints
from railnet.power.solver import ConverterPorts, NetworkState, PowerNetwork

_INF = np.inf
REST_STEP_S = 60.0  # longest step of a battery's self-discharge while no train is on the network [s]


def _arr(values: list, default: float = _INF) -> np.ndarray:
    return np.array([default if v is None else float(v) for v in values], dtype=float)


# ----------------------------------------------------------------------------------------------- battery
class BatteryArray:
    """State and laws of n batteries (vectorised)."""

    def __init__(self, specs: list[Battery]):
        self.specs = specs
        n = len(specs)
        self.n = n
        self.ns = np.array([b.cells_series for b in specs], dtype=float)
        self.q_ah = np.array([b.capacity_ah for b in specs], dtype=float)
        self.r_s = np.array([b.series_ohm for b in specs], dtype=float)
        self.r_p = _arr([b.parallel_ohm for b in specs])
        self.soc = np.array([b.soc_initial for b in specs], dtype=float)
        self.soc_min = np.array([b.soc_min for b in specs], dtype=float)
        self.soc_max = np.array([b.soc_max for b in specs], dtype=float)
        self.i_ch = _arr([b.max_charge_current_a for b in specs])
        self.i_dis = _arr([b.max_discharge_current_a for b in specs])
        self.p_ch = _arr([b.max_charge_power_w for b in specs])
        self.p_dis = _arr([b.max_discharge_power_w for b in specs])
        # OCV groups: devices sharing a curve are evaluated with one call
        self._ocv_groups: list[tuple[np.ndarray, object]] = []
        keys: dict[object, list[int]] = {}
        curves: dict[object, object] = {}
        for k, b in enumerate(specs):
            if b.ocv.kind == "table":
                s, v = b.ocv.cell_points(b.cells_series)
                key = ("table", tuple(s), tuple(v))
                curves[key] = (np.array(s), np.array(v))
            else:
                key = ("tremblay", b.ocv.model_dump_json(), b.cell_capacity_ah)
                curves[key] = (b.ocv, b.cell_capacity_ah)
            keys.setdefault(key, []).append(k)
        for key, idx in keys.items():
            self._ocv_groups.append((np.array(idx), curves[key]))
        # efficiency: constant per device, or a table
        self._eta_const = np.array([b.efficiency if isinstance(b.efficiency, float) else np.nan for b in specs])
        self._eta_tables = [(k, b.efficiency) for k, b in enumerate(specs) if isinstance(b.efficiency, EfficiencyTable)]

    # laws
    def cell_ocv(self, soc: np.ndarray) -> np.ndarray:
        """Open-circuit voltage per cell [V] at ``soc`` (one value per device)."""
        soc = np.asarray(soc, dtype=float)
        out = np.empty(self.n)
        for idx, curve in self._ocv_groups:
            if isinstance(curve[0], Ocv):
                m: Ocv = curve[0]
                s = np.clip(soc[idx], m.soc_floor, 1.0)
                out[idx] = m.e0_v - m.k_v * (1.0 - s) / s + m.a_v * np.exp(-m.b_per_ah * (1.0 - s) * curve[1])
            else:
                out[idx] = np.interp(soc[idx], curve[0], curve[1])
        return out

    def ocv(self, soc: np.ndarray | None = None) -> np.ndarray:
        """Battery open-circuit voltage [V] = cells_series x cell OCV (Eq 3.26)."""
        return self.ns * self.cell_ocv(self.soc if soc is None else soc)

    def eta(self, i_abs: np.ndarray, soc: np.ndarray) -> np.ndarray:
        """Coulombic efficiency eta(|I|, SOC) per device."""
        e = self._eta_const.copy()
        for k, t in self._eta_tables:
            ca, sa, tab = np.asarray(t.current_a), np.asarray(t.soc), np.asarray(t.eta)
            row = np.array([np.interp(soc[k], sa, r) for r in tab])
            e[k] = np.interp(i_abs[k], ca, row) if len(ca) > 1 else row[0]
        return e

    def limits(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Largest terminal powers [W] (charge, discharge; >= 0) this step can take within the SOC window,
        current and power limits."""
        voc = self.ocv()
        leak = np.where(np.isfinite(self.r_p), voc / self.r_p, 0.0)
        cap_c = 3600.0 * self.q_ah
        # charge: eta evaluated at the limit current (two passes)
        head = np.maximum(self.soc_max - self.soc, 0.0) * cap_c / dt_s
        i = np.minimum(head, self.i_ch)
        for _ in range(2):
            e = self.eta(np.abs(i), self.soc)
            i = np.minimum(head / e, self.i_ch - leak)
        it = np.maximum(np.minimum(i + leak, self.i_ch), 0.0)
        p_ch = np.minimum((voc + self.r_s * it) * it, self.p_ch)
        # discharge
        head = np.maximum(self.soc - self.soc_min, 0.0) * cap_c / dt_s
        i = np.minimum(head, self.i_dis + leak)
        for _ in range(2):
            e = self.eta(np.abs(i), self.soc)
            i = np.minimum(head * e, self.i_dis + leak)
        it = np.maximum(np.minimum(i - leak, self.i_dis), 0.0)
        with np.errstate(divide="ignore"):
            it = np.minimum(it, np.where(self.r_s > 0, voc / (2.0 * self.r_s), _INF))  # maximum power point
        p_dis = np.minimum((voc - self.r_s * it) * it, self.p_dis)
        return np.maximum(p_ch, 0.0), np.maximum(p_dis, 0.0)

    def current_for_power(self, p_w: np.ndarray) -> np.ndarray:
        """Terminal current [A] delivering terminal power ``p_w`` [W] (+ charging): R_s I^2 + V_oc I = P."""
        voc = self.ocv()
        disc = np.maximum(voc**2 + 4.0 * self.r_s * p_w, 0.0)
        return 2.0 * p_w / (voc + np.sqrt(disc))

    def advance_current(self, dt_s: float, i_t: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal current ``i_t`` [A] (+ charging) for ``dt_s``; returns per-device arrays ``current_a``,
        ``voltage_v`` (terminal, end of step), ``power_w`` (terminal), ``stored_j`` (stored-energy change),
        ``loss_j`` (internal losses)."""
        i_t = np.asarray(i_t, dtype=float)
        voc = self.ocv()
        p_b = (voc + self.r_s * i_t) * i_t
        leak = np.where(np.isfinite(self.r_p), voc / self.r_p, 0.0)
        i_src = i_t - leak
        e = self.eta(np.abs(i_src), self.soc)
        d_ah = np.where(i_src > 0, e * i_src, i_src / e) * dt_s / 3600.0
        dsoc = d_ah / self.q_ah
        new = np.clip(self.soc + dsoc, 0.0, 1.0)
        stored = voc * (new - self.soc) * 3600.0 * self.q_ah
        self.soc = new
        v_end = self.ocv() + self.r_s * i_t
        return {"current_a": i_t, "voltage_v": v_end, "power_w": p_b, "stored_j": stored, "loss_j": p_b * dt_s - stored}

    def advance_power(self, dt_s: float, p_w: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal power ``p_w`` [W] (+ charging) for ``dt_s``; see :meth:`advance_current`."""
        return self.advance_current(dt_s, self.current_for_power(np.asarray(p_w, dtype=float)))

    def terminal_voltage(self) -> np.ndarray:
        return self.ocv()


# ----------------------------------------------------------------------------------------------- supercap
class SupercapArray:
    """State and laws of n supercapacitor banks (vectorised)."""

    def __init__(self, specs: list[Supercapacitor]):
        self.specs = specs
        self.n = len(specs)
        self.c = np.array([s.capacitance_f for s in specs], dtype=float)
        self.esr = np.array([s.esr_ohm for s in specs], dtype=float)
        self.r_l = _arr([s.leakage_ohm for s in specs])
        self.v_min = np.array([s.v_min_v for s in specs], dtype=float)
        self.v_max = np.array([s.v_max_v for s in specs], dtype=float)
        self.i_max = _arr([s.max_current_a for s in specs])
        v0 = [s.v_initial_v if s.v_initial_v is not None
              else float(np.sqrt(s.v_min_v**2 + s.soc_initial * (s.v_max_v**2 - s.v_min_v**2))) for s in specs]
        self.v_c = np.array(v0, dtype=float)  # capacitor voltage Q / C [V]

    @property
    def soc(self) -> np.ndarray:
        """Usable-energy fraction (V^2 - Vmin^2) / (Vmax^2 - Vmin^2)."""
        return (self.v_c**2 - self.v_min**2) / (self.v_max**2 - self.v_min**2)

    @property
    def charge_c(self) -> np.ndarray:
        """Stored charge Q = C V_c [C]."""
        return self.c * self.v_c

    def _a(self, dt_s: float) -> np.ndarray:
        return self.esr + dt_s / (2.0 * self.c)

    def limits(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Largest terminal powers [W] (charge, discharge; >= 0) this step within the voltage window."""
        a = self._a(dt_s)
        i = np.minimum(np.maximum(self.v_max - self.v_c, 0.0) * self.c / dt_s, self.i_max)
        p_ch = (self.v_c + a * i) * i
        i = np.minimum(np.maximum(self.v_c - self.v_min, 0.0) * self.c / dt_s, self.i_max)
        i = np.minimum(i, self.v_c / (2.0 * a))
        p_dis = (self.v_c - a * i) * i
        return np.maximum(p_ch, 0.0), np.maximum(p_dis, 0.0)

    def advance_current(self, dt_s: float, i_t: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal current ``i_t`` [A] (+ charging) for ``dt_s`` (see :meth:`BatteryArray.advance_current`)."""
        i_t = np.asarray(i_t, dtype=float)
        v0 = self.v_c
        p_b = (v0 + self._a(dt_s) * i_t) * i_t  # mid-step capacitor voltage + ESR drop
        tau = self.r_l * self.c
        with np.errstate(invalid="ignore"):
            leaky = np.isfinite(tau)
            decay = np.where(leaky, np.exp(-dt_s / np.where(leaky, tau, 1.0)), 1.0)
            v1 = np.where(leaky, i_t * self.r_l + (v0 - i_t * np.where(leaky, self.r_l, 0.0)) * decay,
                          v0 + i_t * dt_s / self.c)
        v1 = np.maximum(v1, 0.0)
        stored = 0.5 * self.c * (v1**2 - v0**2)
        self.v_c = v1
        return {"current_a": i_t, "voltage_v": v1 + self.esr * i_t, "power_w": p_b, "stored_j": stored,
                "loss_j": p_b * dt_s - stored}

    def advance_power(self, dt_s: float, p_w: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal power ``p_w`` [W] for ``dt_s``: I from (ESR + dt/2C) I^2 + V_c I = P."""
        p_w = np.asarray(p_w, dtype=float)
        a = self._a(dt_s)
        disc = np.maximum(self.v_c**2 + 4.0 * a * p_w, 0.0)
        return self.advance_current(dt_s, 2.0 * p_w / (self.v_c + np.sqrt(disc)))

    def terminal_voltage(self) -> np.ndarray:
        return self.v_c.copy()


# ----------------------------------------------------------------------------------------------- the bank
@dataclass
class StorageStep:
    """One step of every device (bank order: lineside devices, then on-board ones). Device-side figures at the
    device terminals (+ charging); ``line_power_w`` at the converter's line terminal (+ absorbed)."""

    ids: list[str]
    soc: np.ndarray  # fraction 0..1
    voltage_v: np.ndarray  # device terminal voltage, end of step [V]
    current_a: np.ndarray  # device current [A]
    power_w: np.ndarray  # device terminal power [W]
    line_power_w: np.ndarray  # converter line-side power [W]
    line_voltage_v: np.ndarray  # line voltage at the converter [V] (0 where not connected)
    connected: np.ndarray  # bool: switch closed and on a live line (on-board: train has the device active)
    mode: np.ndarray  # +1/+2 charging (regulating / at rating), -1/-2 discharging, 0 idle


@dataclass
class StepPlan:
    """What :meth:`StorageBank.prepare` hands to the network solve: the trains' demand after on-board storage
    [W] and the converter ports."""

    power_w: np.ndarray
    ports: ConverterPorts


class StorageBank:
    """All storage devices of a run, stepped by the engine each step:

    ``plan = bank.prepare(dt_s, track_index, position_m, power_w, speed_mps, direction, train_ids)``
    ``state = net.solve(track_index, position_m, plan.power_w, vmax, converters=plan.ports)``
    ``step = bank.advance(dt_s, state)``  (or ``bank.solve_step(...)`` for both)
    ``bank.ledger`` (:class:`~railnet.power.ledger.StorageLedger`), ``bank.cycles()``, ``bank.records()``.
    """

    def __init__(self, devices: list[StorageDevice], network: PowerNetwork,
                 onboard: dict[str, OnBoardStorage] | None = None, source: str = "storage"):
        self.net = network
        topo = network.topology
        el = topo.line.electrical
        sub_ids = [s.id for s in el.substations] if el is not None else []
        extents = {t: el.extent_km(t, topo.line.length_km) for t in topo.track_ids} if el is not None else None
        probs = storage_problems(devices, topo.track_ids, topo.line.length_km, sub_ids, extents)
        if probs:
            raise InputError([Problem(source, p, m) for p, m in probs])
        self.devices = list(devices)
        self.onboard = dict(onboard or {})
        self.onboard_trains = list(self.onboard)
        self.ids = [d.id for d in self.devices] + [f"{t}:onboard" for t in self.onboard_trains]
        self.nl = len(self.devices)
        specs = self.devices + [self.onboard[t] for t in self.onboard_trains]
        self.n = len(specs)
        self.is_batt = np.array([s.battery is not None for s in specs], dtype=bool)
        self._bi = np.flatnonzero(self.is_batt)
        self._ci = np.flatnonzero(~self.is_batt)
        self.batt = BatteryArray([specs[k].battery for k in self._bi])
        self.caps = SupercapArray([specs[k].supercapacitor for k in self._ci])
        conv = [s.converter for s in specs]
        self.eta_c = np.array([c.efficiency for c in conv])
        self.rating_ch = np.array([c.charge_power_w if c.charge_power_w is not None else c.rated_power_w for c in conv])
        self.rating_dis = np.array([c.discharge_power_w if c.discharge_power_w is not None else c.rated_power_w
                                    for c in conv])
        self.band = np.array([c.derate_soc_band for c in conv])
        self.droop = np.array([c.droop_ohm for c in conv])
        # placement and thresholds
        v_ref_line = max((s.voltage_v for s in el.substations), default=3600.0) if el is not None else 3600.0
        sub_v = {s.id: s.voltage_v for s in el.substations} if el is not None else {}
        sub_km = {s.id: s.km for s in el.substations} if el is not None else {}
        node = np.full(self.n, -1, dtype=np.int64)
        tix = np.full(self.n, -1, dtype=np.int64)
        pos = np.zeros(self.n)
        km = np.zeros(self.n)
        vch = np.zeros(self.n)
        vdis = np.zeros(self.n)
        for k, d in enumerate(self.devices):
            if d.substation is not None:
                node[k] = network.sub_node_of(d.substation)
                if node[k] < 0:  # not in this (simplified) network: disconnected
                    node[k] = -2
                km[k] = sub_km[d.substation]
                ref = sub_v[d.substation]
            else:
                tix[k] = network.track_index([d.track])[0]
                pos[k] = float(d.km) * 1000.0
                km[k] = float(d.km)
                ref = v_ref_line
            vch[k], vdis[k] = d.converter.thresholds(ref)
        for j, t in enumerate(self.onboard_trains):
            k = self.nl + j
            ob = self.onboard[t]
            c = ob.converter
            vch[k] = np.inf  # on-board storage charges from the train's own regeneration only
            vdis[k] = c.discharge_threshold_v if c.discharge_threshold_v is not None else ob.weak_line_v
        self.node, self.track_ix, self.position_m, self.km = node, tix, pos, km
        self.v_charge_v, self.v_discharge_v = vch, vdis
        pol = [d.control for d in self.devices]
        self._switched = np.array([c.policy == "thesis_switch" for c in pol], dtype=bool)
        self._min_speed = np.array([c.min_speed_mps for c in pol])
        self._rear = np.array([c.rule == "rear" for c in pol], dtype=bool)
        self.span_km = np.array(sorted({s.km for s in el.substations})) if el is not None else np.zeros(0)
        # running state
        self.ledger = StorageLedger()
        self._tp = TurningPoints(self.soc)
        self.device_j = np.zeros((3, self.n))  # per device: line-side charge, line-side discharge, stored change [J]
        self._plan: dict | None = None
        self.last: StorageStep | None = None

    # ------------------------------------------------------------------ state
    @property
    def soc(self) -> np.ndarray:
        """SOC per device (bank order)."""
        out = np.empty(self.n)
        out[self._bi] = self.batt.soc
        out[self._ci] = self.caps.soc
        return out

    def _soc_window(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.zeros(self.n)
        hi = np.ones(self.n)
        lo[self._bi], hi[self._bi] = self.batt.soc_min, self.batt.soc_max
        return lo, hi

    def switch_closed(self, position_m: np.ndarray | None, speed_mps: np.ndarray | None,
                      direction: np.ndarray | None) -> np.ndarray:
        """Thesis switch state per lineside device (True = connected); voltage-policy devices are always closed.

        A train closes a device's switch when it moves at >= min_speed_mps (speed switch) and the device's km is
        within the span it is in or ahead of it (span switch A_i); ``rear`` devices listen only to the rearmost
        train of each direction. direction: +1 increasing chainage, -1 decreasing (None: +1).
        """
        closed = np.ones(self.nl, dtype=bool)
        if not self._switched.any():
            return closed
        if position_m is None or len(position_m) == 0:
            closed[self._switched] = False
            return closed
        x = np.asarray(position_m, dtype=float) / 1000.0
        v = np.zeros(len(x)) if speed_mps is None else np.abs(np.asarray(speed_mps, dtype=float))
        d = np.ones(len(x)) if direction is None else np.where(np.asarray(direction) < 0, -1.0, 1.0)
        kms = self.span_km
        if len(kms) >= 2:
            i = np.clip(np.searchsorted(kms, x, side="right") - 1, 0, len(kms) - 2)
            lo, hi = kms[i], kms[i + 1]
        else:
            lo, hi = np.full(len(x), -np.inf), np.full(len(x), np.inf)
        dev_km = self.km[: self.nl]
        ahead = np.where(d[:, None] > 0, dev_km[None, :] >= lo[:, None] - 1e-9, dev_km[None, :] <= hi[:, None] + 1e-9)
        moving = v[:, None] >= self._min_speed[None, :]
        any_rule = (ahead & moving).any(axis=0)
        rear = np.zeros(len(x), dtype=bool)
        for sgn in (1.0, -1.0):
            grp = np.flatnonzero(d == sgn)
            if len(grp):
                rear[grp[np.argmin(x[grp] * sgn)]] = True
        rear_rule = (ahead & moving & rear[:, None]).any(axis=0)
        closed[self._switched] = np.where(self._rear, rear_rule, any_rule)[self._switched]
        return closed

    # ------------------------------------------------------------------ step
    def available_w(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Line-side power available this step [W] (charge, discharge): device limits through the converter,
        the rating, and the linear derating within ``derate_soc_band`` of the SOC limits."""
        pc = np.zeros(self.n)
        pd = np.zeros(self.n)
        if len(self._bi):
            pc[self._bi], pd[self._bi] = self.batt.limits(dt_s)
        if len(self._ci):
            pc[self._ci], pd[self._ci] = self.caps.limits(dt_s)
        soc = self.soc
        lo, hi = self._soc_window()
        with np.errstate(divide="ignore", invalid="ignore"):
            der_c = np.where(self.band > 0, np.clip((hi - soc) / self.band, 0.0, 1.0), 1.0)
            der_d = np.where(self.band > 0, np.clip((soc - lo) / self.band, 0.0, 1.0), 1.0)
        p_ch = np.minimum(pc / self.eta_c, self.rating_ch * der_c)
        p_dis = np.minimum(pd * self.eta_c, self.rating_dis * der_d)
        return p_ch, p_dis

    def prepare(self, dt_s: float, track_index: np.ndarray | None = None, position_m: np.ndarray | None = None,
                power_w: np.ndarray | None = None, speed_mps: np.ndarray | None = None,
                direction: np.ndarray | None = None, train_ids: list[str] | None = None) -> StepPlan:
        """Converter ports for this step's network solve, and the trains' demand after on-board storage [W].

        Train arrays as for :meth:`PowerNetwork.solve` (+ speed [m/s], direction +-1, ids for on-board devices).
        """
        ti = np.zeros(0, np.int64) if track_index is None else np.asarray(track_index, dtype=np.int64)
        x = np.zeros(len(ti)) if position_m is None else np.asarray(position_m, dtype=float)
        p = np.zeros(len(ti)) if power_w is None else np.asarray(power_w, dtype=float).copy()
        p_ch, p_dis = self.available_w(dt_s)
        closed = self.switch_closed(x, speed_mps, direction)
        p_ch[: self.nl] *= closed
        p_dis[: self.nl] *= closed
        node = self.node.copy()
        tix = self.track_ix.copy()
        pos = self.position_m.copy()
        pre = np.zeros(self.n)  # on-board line-side power exchanged before the solve (+ absorbed regeneration)
        offline = np.zeros(self.n, dtype=bool)
        active = np.ones(self.n, dtype=bool)
        active[: self.nl] = closed
        if self.onboard_trains:
            where = {t: i for i, t in enumerate(train_ids or [])}
            _, _, ok = self.net.locate(ti, x) if len(ti) else (None, None, np.zeros(0, bool))
            for j, t in enumerate(self.onboard_trains):
                k = self.nl + j
                i = where.get(t)
                if i is None:  # train not running: device idle
                    p_ch[k] = p_dis[k] = 0.0
                    active[k] = False
                    continue
                tix[k], pos[k] = ti[i], x[i]
                ob = self.onboard[t]
                if p[i] < 0 and ob.absorb_regeneration:
                    a = min(-p[i], p_ch[k])
                    pre[k] += a
                    p[i] += a
                if p[i] > 0 and not ok[i]:
                    s = min(p[i], p_dis[k])
                    pre[k] -= s
                    p[i] -= s
                    offline[k] = True
                p_ch[k] = 0.0
                p_dis[k] = min(p_dis[k], max(p[i], 0.0)) if ok[i] else 0.0
        node = np.where(node == -2, -1, node)
        tix = np.where(self.node == -2, -1, tix)
        ports = ConverterPorts(node=node, v_charge_v=self.v_charge_v, v_discharge_v=self.v_discharge_v,
                               p_charge_w=p_ch, p_discharge_w=p_dis, track_index=tix, position_m=pos,
                               droop_ohm=self.droop)
        self._plan = {"pre": pre, "offline": offline, "active": active}
        return StepPlan(power_w=p, ports=ports)

    def advance(self, dt_s: float, state: NetworkState) -> StorageStep:
        """Apply the solved converter powers over ``dt_s`` [s]: SOC, voltages, currents, ledger, cycle record."""
        if self._plan is None:
            raise RuntimeError("StorageBank.advance called without prepare")
        plan, self._plan = self._plan, None
        port_p = state.conv_power_w if len(state.conv_power_w) == self.n else np.zeros(self.n)
        line_p = port_p + plan["pre"]
        p_dev = np.where(line_p > 0, line_p * self.eta_c, line_p / self.eta_c)
        cur = np.zeros(self.n)
        volt = np.zeros(self.n)
        pw = np.zeros(self.n)
        stored = np.zeros(self.n)
        for idx, arr in ((self._bi, self.batt), (self._ci, self.caps)):
            if len(idx):
                r = arr.advance_power(dt_s, p_dev[idx])
                cur[idx], volt[idx], pw[idx], stored[idx] = r["current_a"], r["voltage_v"], r["power_w"], r["stored_j"]
        loss = line_p * dt_s - stored
        led = self.ledger
        led.add("storage_charge", float(np.maximum(port_p, 0.0).sum()) * dt_s)
        led.add("storage_discharge", float(np.maximum(-port_p, 0.0).sum()) * dt_s)
        led.add("storage_losses", float(loss.sum()))
        led.add("storage_stored_change", float(stored.sum()))
        self.device_j += np.stack([np.maximum(port_p, 0.0), np.maximum(-port_p, 0.0), stored / dt_s]) * dt_s
        led.add("onboard_regen_absorbed", float(np.maximum(plan["pre"], 0.0).sum()) * dt_s)
        led.add("onboard_supplied_offline", float(np.maximum(-plan["pre"], 0.0).sum()) * dt_s)
        soc = self.soc
        self._tp.add(soc)
        conn = plan["active"].copy()
        lv = np.zeros(self.n)
        mode = np.zeros(self.n, np.int8)
        if len(state.conv_connected) == self.n:
            conn &= state.conv_connected | plan["offline"]
            lv = state.conv_voltage_v.copy()
            mode = state.conv_mode.copy()
        mode = np.where(plan["pre"] > 0, 1, np.where(plan["pre"] < 0, -1, mode)).astype(np.int8)
        self.last = StorageStep(ids=self.ids, soc=soc, voltage_v=volt, current_a=cur, power_w=pw, line_power_w=line_p,
                                line_voltage_v=lv, connected=conn, mode=mode)
        return self.last

    def rest(self, dt_s: float, ticks: int) -> bool:
        """``ticks`` steps of ``dt_s`` [s] with no train on the network, which the engine does not solve: returns
        False, changing nothing, when some converter would exchange power with the unloaded line (a threshold on
        the wrong side of its no-load voltage; then those steps need the network). Otherwise the converters are
        idle (their switches, thresholds and the unloaded line stay the same over the steps) and each device only
        self-discharges: batteries through R_p by the step law at zero current (as :meth:`advance`), in steps of
        up to ``REST_STEP_S`` (the OCV follows the SOC between them; the SOC drop differs from 1 s steps' by ~1e-6
        of itself), supercapacitors exactly by the exponential over the whole time; booked as storage losses."""
        if ticks <= 0 or self.n == 0:
            return True
        plan = self.prepare(dt_s)
        self._plan = None
        warm = self.net._V.copy()  # this probe must not move the warm start of the next loaded solve
        st = self.net.solve(np.zeros(0, np.int64), np.zeros(0), np.zeros(0), converters=plan.ports)
        self.net._V = warm
        if len(st.conv_power_w) and np.any(np.abs(st.conv_power_w) > 0.0):
            return False
        stored = np.zeros(self.n)
        zero_b, zero_c = np.zeros(len(self._bi)), np.zeros(len(self._ci))
        if len(self._bi) and np.isfinite(self.batt.r_p).any():
            per = max(1, int(REST_STEP_S // dt_s))  # ticks per rest step
            left = int(ticks)
            while left > 0:
                k = min(per, left)
                stored[self._bi] += self.batt.advance_current(dt_s * k, zero_b)["stored_j"]
                left -= k
        if len(self._ci) and np.isfinite(self.caps.r_l).any():
            stored[self._ci] += self.caps.advance_current(dt_s * ticks, zero_c)["stored_j"]
        led = self.ledger
        led.add("storage_losses", float(-stored.sum()))
        led.add("storage_stored_change", float(stored.sum()))
        self.device_j[2] += stored
        self._tp.add(self.soc)
        return True

    def solve_step(self, dt_s: float, track_index: np.ndarray, position_m: np.ndarray, power_w: np.ndarray,
                   max_voltage_v: np.ndarray | None = None, speed_mps: np.ndarray | None = None,
                   direction: np.ndarray | None = None, train_ids: list[str] | None = None
                   ) -> tuple[NetworkState, StorageStep]:
        """prepare + network solve + advance in one call."""
        plan = self.prepare(dt_s, track_index, position_m, power_w, speed_mps, direction, train_ids)
        st = self.net.solve(track_index, position_m, plan.power_w, max_voltage_v, converters=plan.ports)
        return st, self.advance(dt_s, st)

    # ------------------------------------------------------------------ outputs
    def cycles(self) -> dict[str, dict]:
        """Per device: equivalent full cycles and rainflow counts of its SOC history (see TurningPoints.summary),
        and its line-side ``charge_kwh`` / ``discharge_kwh`` and ``stored_change_kwh``."""
        kwh = self.device_j / 3.6e6
        return {d: {**self._tp.summary(k), "charge_kwh": float(kwh[0, k]), "discharge_kwh": float(kwh[1, k]),
                    "stored_change_kwh": float(kwh[2, k])} for k, d in enumerate(self.ids)}

    def records(self, t_s: float, step: StorageStep | None = None) -> dict[str, list]:
        """Rows of the ``storage`` table for one step: ``t_s, id, soc, voltage_v, current_a, power_w`` (device
        terminals) plus ``line_power_w, line_voltage_v, connected``."""
        s = step or self.last
        if s is None:
            return {}
        return {"t_s": [t_s] * self.n, "id": list(s.ids), "soc": s.soc.tolist(), "voltage_v": s.voltage_v.tolist(),
                "current_a": s.current_a.tolist(), "power_w": s.power_w.tolist(),
                "line_power_w": s.line_power_w.tolist(), "line_voltage_v": s.line_voltage_v.tolist(),
                "connected": s.connected.tolist()}
