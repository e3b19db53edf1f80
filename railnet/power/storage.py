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
    OnBoardStorage,
    StorageDevice,
    Supercapacitor,
    storage_problems,
)
from railnet.power import storage_laws as SL
from railnet.power.ledger import StorageLedger, TurningPoints
from railnet.power.solver import ConverterPorts, NetworkState, PowerNetwork

_INF = np.inf
REST_STEP_S = 60.0  # longest step of a battery's self-discharge while no train is on the network [s]


def _arr(values: list, default: float = _INF) -> np.ndarray:
    return np.array([default if v is None else float(v) for v in values], dtype=float)


def _f(x: object) -> np.ndarray:
    """A contiguous 1-D float64 copy-or-view (what the compiled laws are specialised for)."""
    return np.ascontiguousarray(x, dtype=float).reshape(-1)


def _padded(rows: list[list[float]]) -> tuple[np.ndarray, np.ndarray]:
    """Rows of unequal length as a NaN-padded 2-D array and their lengths."""
    m = max((len(r) for r in rows), default=0)
    out = np.full((len(rows), max(m, 1)), np.nan)
    for k, r in enumerate(rows):
        out[k, :len(r)] = r
    return out, np.array([len(r) for r in rows], dtype=np.int64)


# ----------------------------------------------------------------------------------------------- battery
class BatteryArray:
    """n batteries: their parameters and SOC packed once (:class:`railnet.power.storage_laws.BatteryLaw`); the
    laws are the compiled ones of railnet.power.storage_laws, evaluated here device by device."""

    def __init__(self, specs: list[Battery]):
        self.specs = specs
        n = len(specs)
        self.n = n
        ocv_f = np.zeros((n, 6))
        tab = np.zeros(n, dtype=bool)
        ocv_rows_s: list[list[float]] = []
        ocv_rows_v: list[list[float]] = []
        for k, b in enumerate(specs):
            if b.ocv.kind == "table":
                s_, v_ = b.ocv.cell_points(b.cells_series)
                tab[k] = True
            else:
                m = b.ocv
                ocv_f[k] = (m.e0_v, m.k_v, m.a_v, m.b_per_ah, m.soc_floor, b.cell_capacity_ah)
                s_, v_ = [], []
            ocv_rows_s.append([float(x) for x in s_])
            ocv_rows_v.append([float(x) for x in v_])
        ocv_s, ocv_m = _padded(ocv_rows_s)
        ocv_v, _ = _padded(ocv_rows_v)
        tables = [b.efficiency if isinstance(b.efficiency, EfficiencyTable) else None for b in specs]
        eta_ca, eta_nc = _padded([list(t.current_a) if t is not None else [] for t in tables])
        eta_sa, eta_ns = _padded([list(t.soc) if t is not None else [] for t in tables])
        eta_tab = np.full((n, eta_ca.shape[1], eta_sa.shape[1]), np.nan)
        for k, t in enumerate(tables):
            if t is not None:
                eta_tab[k, :len(t.current_a), :len(t.soc)] = np.asarray(t.eta, dtype=float)
        self.law = SL.BatteryLaw(
            ns=np.array([b.cells_series for b in specs], dtype=float),
            q_ah=np.array([b.capacity_ah for b in specs], dtype=float),
            r_s=np.array([b.series_ohm for b in specs], dtype=float),
            r_p=_arr([b.parallel_ohm for b in specs]),
            soc=np.array([b.soc_initial for b in specs], dtype=float),
            soc_min=np.array([b.soc_min for b in specs], dtype=float),
            soc_max=np.array([b.soc_max for b in specs], dtype=float),
            i_ch=_arr([b.max_charge_current_a for b in specs]), i_dis=_arr([b.max_discharge_current_a for b in specs]),
            p_ch=_arr([b.max_charge_power_w for b in specs]), p_dis=_arr([b.max_discharge_power_w for b in specs]),
            ocv_tab=tab, ocv_f=ocv_f, ocv_s=ocv_s, ocv_v=ocv_v, ocv_m=ocv_m,
            eta_const=np.array([b.efficiency if t is None else np.nan for b, t in zip(specs, tables, strict=True)],
                               dtype=float),
            eta_ca=eta_ca, eta_sa=eta_sa, eta_tab=eta_tab, eta_nc=eta_nc, eta_ns=eta_ns)
        L = self.law
        self.ns, self.q_ah, self.r_s, self.r_p, self.soc = L.ns, L.q_ah, L.r_s, L.r_p, L.soc  # SOC: written in place
        self.soc_min, self.soc_max, self.i_ch, self.i_dis = L.soc_min, L.soc_max, L.i_ch, L.i_dis
        self.p_ch, self.p_dis = L.p_ch, L.p_dis

    # laws
    def cell_ocv(self, soc: np.ndarray) -> np.ndarray:
        """Open-circuit voltage per cell [V] at ``soc`` (one value per device)."""
        soc = np.asarray(soc, dtype=float)
        return np.array([SL.batt_cell_ocv(self.law, j, float(soc[j])) for j in range(self.n)])

    def ocv(self, soc: np.ndarray | None = None) -> np.ndarray:
        """Battery open-circuit voltage [V] = cells_series x cell OCV (Eq 3.26)."""
        s = self.soc if soc is None else np.asarray(soc, dtype=float)
        return np.array([SL.batt_ocv(self.law, j, float(s[j])) for j in range(self.n)])

    def eta(self, i_abs: np.ndarray, soc: np.ndarray) -> np.ndarray:
        """Coulombic efficiency eta(|I|, SOC) per device."""
        return np.array([SL.batt_eta(self.law, j, float(i_abs[j]), float(soc[j])) for j in range(self.n)])

    def limits(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Largest terminal powers [W] (charge, discharge; >= 0) this step can take within the SOC window,
        current and power limits."""
        out = np.array([SL.batt_limits(self.law, j, float(dt_s)) for j in range(self.n)]).reshape(self.n, 2)
        return out[:, 0].copy(), out[:, 1].copy()

    def current_for_power(self, p_w: np.ndarray) -> np.ndarray:
        """Terminal current [A] delivering terminal power ``p_w`` [W] (+ charging): R_s I^2 + V_oc I = P."""
        return np.array([SL.batt_current_for_power(self.law, j, float(p_w[j])) for j in range(self.n)])

    def advance_current(self, dt_s: float, i_t: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal current ``i_t`` [A] (+ charging) for ``dt_s``; returns per-device arrays ``current_a``,
        ``voltage_v`` (terminal, end of step), ``power_w`` (terminal), ``stored_j`` (stored-energy change),
        ``loss_j`` (internal losses)."""
        i_t = np.asarray(i_t, dtype=float)
        r = np.array([SL.batt_advance(self.law, j, float(dt_s), float(i_t[j])) for j in range(self.n)])
        return _step_dict(dt_s, i_t, r.reshape(self.n, 3))

    def advance_power(self, dt_s: float, p_w: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal power ``p_w`` [W] (+ charging) for ``dt_s``; see :meth:`advance_current`."""
        return self.advance_current(dt_s, self.current_for_power(np.asarray(p_w, dtype=float)))

    def terminal_voltage(self) -> np.ndarray:
        return self.ocv()


def _step_dict(dt_s: float, i_t: np.ndarray, r: np.ndarray) -> dict[str, np.ndarray]:
    """A device step's figures from the compiled laws' (voltage, power, stored) rows."""
    return {"current_a": i_t, "voltage_v": r[:, 0].copy(), "power_w": r[:, 1].copy(), "stored_j": r[:, 2].copy(),
            "loss_j": r[:, 1] * dt_s - r[:, 2]}


# ----------------------------------------------------------------------------------------------- supercap
class SupercapArray:
    """n supercapacitor banks: parameters and capacitor voltage packed once
    (:class:`railnet.power.storage_laws.CapLaw`); the compiled laws of railnet.power.storage_laws."""

    def __init__(self, specs: list[Supercapacitor]):
        self.specs = specs
        self.n = len(specs)
        v0 = [s.v_initial_v if s.v_initial_v is not None
              else float(np.sqrt(s.v_min_v**2 + s.soc_initial * (s.v_max_v**2 - s.v_min_v**2))) for s in specs]
        self.law = SL.CapLaw(c=np.array([s.capacitance_f for s in specs], dtype=float),
                             esr=np.array([s.esr_ohm for s in specs], dtype=float),
                             r_l=_arr([s.leakage_ohm for s in specs]),
                             v_min=np.array([s.v_min_v for s in specs], dtype=float),
                             v_max=np.array([s.v_max_v for s in specs], dtype=float),
                             i_max=_arr([s.max_current_a for s in specs]),
                             v_c=np.array(v0, dtype=float))
        L = self.law
        self.c, self.esr, self.r_l, self.v_min, self.v_max, self.i_max = L.c, L.esr, L.r_l, L.v_min, L.v_max, L.i_max
        self.v_c = L.v_c  # capacitor voltage Q / C [V], written in place

    @property
    def soc(self) -> np.ndarray:
        """Usable-energy fraction (V^2 - Vmin^2) / (Vmax^2 - Vmin^2)."""
        return np.array([SL.cap_soc(self.law, j) for j in range(self.n)])

    @property
    def charge_c(self) -> np.ndarray:
        """Stored charge Q = C V_c [C]."""
        return self.c * self.v_c

    def limits(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Largest terminal powers [W] (charge, discharge; >= 0) this step within the voltage window."""
        out = np.array([SL.cap_limits(self.law, j, float(dt_s)) for j in range(self.n)]).reshape(self.n, 2)
        return out[:, 0].copy(), out[:, 1].copy()

    def advance_current(self, dt_s: float, i_t: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal current ``i_t`` [A] (+ charging) for ``dt_s`` (see :meth:`BatteryArray.advance_current`)."""
        i_t = np.asarray(i_t, dtype=float)
        r = np.array([SL.cap_advance(self.law, j, float(dt_s), float(i_t[j])) for j in range(self.n)])
        return _step_dict(dt_s, i_t, r.reshape(self.n, 3))

    def advance_power(self, dt_s: float, p_w: np.ndarray) -> dict[str, np.ndarray]:
        """Hold terminal power ``p_w`` [W] for ``dt_s``: I from (ESR + dt/2C) I^2 + V_c I = P."""
        p_w = np.asarray(p_w, dtype=float)
        i = np.array([SL.cap_current_for_power(self.law, j, float(dt_s), float(p_w[j])) for j in range(self.n)])
        return self.advance_current(dt_s, i)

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
        self._min_speed = np.array([c.min_speed_mps for c in pol], dtype=float)
        self._rear = np.array([c.rule == "rear" for c in pol], dtype=bool)
        self.span_km = np.array(sorted({s.km for s in el.substations}), dtype=float) if el is not None \
            else np.zeros(0)
        sub = np.zeros(self.n, np.int64)
        sub[self._bi], sub[self._ci] = np.arange(len(self._bi)), np.arange(len(self._ci))
        absorb = np.array([False] * self.nl + [self.onboard[t].absorb_regeneration for t in self.onboard_trains],
                          dtype=bool)
        # running state (in the packed arrays, written in place by the compiled step)
        self.ledger = StorageLedger()
        self.device_j = np.zeros((3, self.n))  # per device: line-side charge, line-side discharge, stored change [J]
        soc0 = np.zeros(self.n)
        soc0[self._bi] = self.batt.soc
        soc0[self._ci] = self.caps.soc
        self._tp = TurningPoints(soc0)
        tp = self._tp
        self.k = SL.BankArrays(
            is_batt=self.is_batt, sub=sub, B=self.batt.law, C=self.caps.law, eta_c=_f(self.eta_c),
            rating_ch=_f(self.rating_ch), rating_dis=_f(self.rating_dis), band=_f(self.band), droop=_f(self.droop),
            node=node, track_ix=tix, position_m=pos, km=km, v_charge=vch, v_discharge=vdis,
            switched=self._switched, rear=self._rear, min_speed=self._min_speed, span_km=self.span_km,
            absorb=absorb, led=self.ledger.sums, dev_j=self.device_j, tp_buf=tp.buf, tp_cnt=tp.cnt,
            tp_thr=tp.throughput, tp_last=tp.last, last=np.zeros((SL.N_SROW, self.n)))
        self._ob_where = {t: k for k, t in enumerate(self.onboard_trains)}
        self._plan: dict | None = None
        self.last: StorageStep | None = None

    # ------------------------------------------------------------------ state
    @property
    def soc(self) -> np.ndarray:
        """SOC per device (bank order)."""
        out = np.empty(self.n)
        SL.bank_soc_all(self.k, out)
        return out

    def switch_closed(self, position_m: np.ndarray | None, speed_mps: np.ndarray | None,
                      direction: np.ndarray | None) -> np.ndarray:
        """Thesis switch state per lineside device (True = connected); voltage-policy devices are always closed.

        A train closes a device's switch when it moves at >= min_speed_mps (speed switch) and the device's km is
        within the span it is in or ahead of it (span switch A_i); ``rear`` devices listen only to the rearmost
        train of each direction. direction: +1 increasing chainage, -1 decreasing (None: +1).
        """
        x, v, d = self._trains(position_m, speed_mps, direction)
        closed = np.ones(self.nl, dtype=bool)
        SL.bank_switch(self.k, x, v, d, closed)
        return closed

    @staticmethod
    def _trains(position_m, speed_mps, direction) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = np.zeros(0) if position_m is None else _f(position_m)
        v = np.zeros(len(x)) if speed_mps is None else _f(speed_mps)
        d = np.ones(len(x)) if direction is None else _f(direction)
        return x, v, d

    # ------------------------------------------------------------------ step
    def available_w(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Line-side power available this step [W] (charge, discharge): device limits through the converter,
        the rating, and the linear derating within ``derate_soc_band`` of the SOC limits."""
        p_ch, p_dis = np.zeros(self.n), np.zeros(self.n)
        SL.bank_available(self.k, float(dt_s), p_ch, p_dis)
        return p_ch, p_dis

    def onboard_loads(self, train_ids: list[str] | None) -> np.ndarray:
        """The load index carrying each device (-1: lineside, or its train not among ``train_ids``)."""
        dev = np.full(self.n, -1, np.int64)
        for i, t in enumerate(train_ids or []):
            k = self._ob_where.get(t)
            if k is not None:
                dev[self.nl + k] = i
        return dev

    def prepare(self, dt_s: float, track_index: np.ndarray | None = None, position_m: np.ndarray | None = None,
                power_w: np.ndarray | None = None, speed_mps: np.ndarray | None = None,
                direction: np.ndarray | None = None, train_ids: list[str] | None = None) -> StepPlan:
        """Converter ports for this step's network solve, and the trains' demand after on-board storage [W].

        Train arrays as for :meth:`PowerNetwork.solve` (+ speed [m/s], direction +-1, ids for on-board devices).
        """
        ti = np.zeros(0, np.int64) if track_index is None else np.ascontiguousarray(track_index, dtype=np.int64)
        x, v, d = self._trains(np.zeros(len(ti)) if position_m is None else position_m, speed_mps, direction)
        p = np.zeros(len(ti)) if power_w is None else np.array(power_w, dtype=float)
        ok = self.net.locate(ti, x)[2] if len(ti) else np.zeros(0, bool)
        ci, cf = np.zeros((2, self.n), np.int64), np.zeros((6, self.n))
        pre, offline, active = np.zeros(self.n), np.zeros(self.n, bool), np.zeros(self.n, bool)
        SL.bank_prepare(self.k, float(dt_s), ti, x, p, v, d, self.onboard_loads(train_ids), ok, ci, cf, pre,
                        offline, active)
        ports = ConverterPorts(node=ci[0], v_charge_v=cf[1], v_discharge_v=cf[2], p_charge_w=cf[3],
                               p_discharge_w=cf[4], track_index=ci[1], position_m=cf[0], droop_ohm=cf[5])
        self._plan = {"pre": pre, "offline": offline, "active": active}
        return StepPlan(power_w=p, ports=ports)

    def advance(self, dt_s: float, state: NetworkState) -> StorageStep:
        """Apply the solved converter powers over ``dt_s`` [s]: SOC, voltages, currents, ledger, cycle record."""
        if self._plan is None:
            raise RuntimeError("StorageBank.advance called without prepare")
        plan, self._plan = self._plan, None
        has = len(state.conv_power_w) == self.n
        port_p = _f(state.conv_power_w) if has else np.zeros(self.n)
        lv = _f(state.conv_voltage_v) if has else np.zeros(self.n)
        conn = np.ascontiguousarray(state.conv_connected, dtype=bool) if has else np.zeros(self.n, bool)
        mode = np.ascontiguousarray(state.conv_mode, dtype=np.int64) if has else np.zeros(self.n, np.int64)
        return self.advanced(dt_s, port_p, lv, conn, mode, has, plan["pre"], plan["offline"], plan["active"])

    def advanced(self, dt_s: float, port_p: np.ndarray, conv_v: np.ndarray, conv_conn: np.ndarray,
                 conv_mode: np.ndarray, has_conv: bool, pre: np.ndarray, offline: np.ndarray,
                 active: np.ndarray) -> StorageStep:
        """:meth:`advance` from the solve's converter arrays (line-side power [W], voltage [V], connected, mode)
        and the plan's on-board exchange [W], offline and active flags."""
        SL.bank_advance(self.k, float(dt_s), port_p, conv_v, conv_conn, conv_mode, bool(has_conv), pre, offline,
                        active)
        self.spill()
        self.last = self.step_of(self.k.last)
        return self.last

    def step_of(self, rows: np.ndarray) -> StorageStep:
        """A :class:`StorageStep` from a step's figures (rows ``storage_laws.S_*``)."""
        r = rows
        return StorageStep(ids=self.ids, soc=r[SL.S_SOC].copy(), voltage_v=r[SL.S_VOLT].copy(),
                           current_a=r[SL.S_CUR].copy(), power_w=r[SL.S_POW].copy(),
                           line_power_w=r[SL.S_LINE_P].copy(), line_voltage_v=r[SL.S_LINE_V].copy(),
                           connected=r[SL.S_CONN] != 0.0, mode=r[SL.S_MODE].astype(np.int8))

    def spill(self) -> None:
        """Make room in the turning-point buffer (the compiled loop needs one point a step per device)."""
        if not self._tp.room() or self._tp.cnt.max(initial=0) + 2 > self._tp.buf.shape[1]:
            self._tp.spill()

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
        SL.bank_rest(self.k, float(dt_s), int(ticks), REST_STEP_S)
        self.spill()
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
