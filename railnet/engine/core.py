"""The engine core: a simpy environment with an integer-tick fixed-step clock advancing N trains together.

simpy schedules what happens at a moment (departures, dwell ends); the clock process advances every
train on the network by one step of ``dt_s``. Inside a step a train may change driving mode once at the
exact moment of an event (braking point, coasting point, departure), so events are located inside the
step rather than on the tick grid. Forces are constant within each phase, so position, speed and the
work of every force are integrated exactly for that phase (the mechanical ledger closes to rounding).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import simpy

from railnet.driving.driver import C_TS, C_TV, DONE, DWELL, N_CMD, RUNNING, WAITING, RoutePack
from railnet.driving.route import Route
from railnet.engine.kernels import A_PP, N_ACC, advance, phase_durations, plan_phase, refresh_forces
from railnet.engine.ledger import Ledger
from railnet.engine.recorder import Recorder
from railnet.engine.supply import NetworkSupply, SupplyResult
from railnet.model.line import Topology
from railnet.physics.forces import F_A, F_EB, F_G, F_PB, F_R, F_T, N_FORCE
from railnet.physics.resistance import curve_resistance_per_mille
from railnet.physics.vehicle import P_MI, P_RHEO, Fleet, VehicleParams

ARRIVAL_TOLERANCE_M = 1.0
CURTAIL_TOL_W = 1.0  # a shortfall of traction power below this is solver round-off, not curtailment [W]
CLOCK_PRIORITY = 2  # after simpy's NORMAL (1): every event due at a tick is handled before the step


class ClockTick(simpy.events.Event):
    """A timeout processed after all ordinary events of the same tick (as simpy's Timeout, lower priority)."""

    def __init__(self, env: simpy.Environment, delay: int):
        super().__init__(env)
        self._ok = True
        self._value = None
        env.schedule(self, CLOCK_PRIORITY, delay)


@dataclass
class EngineConfig:
    """Clock settings: step [s], optional end time [s], curve formula, whether to record time series."""

    dt_s: float = 0.5
    until_s: float | None = None
    curve_formula: str = "thesis"
    record: bool = True
    max_time_s: float = 7 * 86400.0
    supply: str = "auto"  # auto: the topology's network when it has one; ideal: infinite receptive supply
    power_options: object | None = None  # railnet.power.PowerOptions
    limiter_tau_s: float = 0.0
    limiter_gain: float = 1.0
    storage_devices: list = field(default_factory=list)  # lineside railnet.model.storage.StorageDevice
    storage_source: str = "storage"
    signalling: object | None = None  # railnet.model.signalling.ScenarioSignalling (enabled) or None


@dataclass
class TrainEvent:
    t_s: float
    train_id: str
    event: str
    position_m: float
    speed_mps: float
    detail: str = ""


@dataclass
class EngineOutput:
    """Raw results of an engine run."""

    trains: object
    ledger: Ledger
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


class Engine:
    """N trains on one topology, each with its route, vehicle and departure time."""

    def __init__(self, topo: Topology, vehicles: list[VehicleParams], routes: list[Route], depart_s: list[float],
                 ids: list[str], config: EngineConfig | None = None):
        self.cfg = config or EngineConfig()
        self.topo = topo
        self.ids = ids
        self.fleet = Fleet(vehicles)
        self.pack = RoutePack(routes, self.fleet.service_decel)
        n = self.n = len(routes)
        self.rows = np.arange(n)
        self.s = np.zeros(n)
        self.v = np.zeros(n)
        self.status = np.full(n, WAITING)
        self.next_stop = np.zeros(n, dtype=int)
        self.latched = np.zeros(n, dtype=bool)
        self.braking = np.zeros(n, dtype=bool)  # on a braking curve (for braking-point events)
        self.held = np.zeros(n, dtype=bool)  # departure held because the start was occupied
        self.pending = np.full(n, np.inf)  # time [s] of a due status change inside the current step
        self.depart = np.array(depart_s, dtype=float)
        self.arrival = np.full(n, np.nan)
        self.vmax_seen = np.zeros(n)
        self.stop_times: list[list[tuple[str, float, float]]] = [[] for _ in range(n)]
        self.ledger = Ledger(n)
        self.route_arrays = self.pack.arrays()
        sig = self.cfg.signalling
        self.signalling = None
        if sig is not None and getattr(sig, "enabled", False):
            from railnet.engine.signalling import SignallingControl

            self.signalling = SignallingControl(topo, routes, vehicles, ids, sig, self.cfg.storage_source)
        self.work = {"cmd": np.zeros((n, N_CMD)), "force": np.zeros((n, N_FORCE)), "head": np.zeros(n),
                     "flags": np.zeros((n, 2), dtype=bool), "dur": np.zeros(n), "dur_present": np.zeros(n),
                     "stopped": np.zeros(n, dtype=bool), "t_move": np.zeros(n), "acc": np.zeros((n, N_ACC)),
                     "grade": np.zeros(n), "curve": np.zeros(n), "head0": np.zeros(n)}
        self.events: list[TrainEvent] = []
        tracks = [r.track for r in routes]
        use_net = self.cfg.supply == "auto" and topo.line.electrical is not None
        # no network: the ideal receptive supply is integrated by the advance kernel itself
        self.supply: NetworkSupply | None = (
            NetworkSupply(topo, tracks, self.cfg.power_options, self.cfg.limiter_tau_s,  # type: ignore[arg-type]
                          self.cfg.limiter_gain, self.cfg.storage_devices,
                          {ids[i]: q.onboard_storage for i, q in enumerate(vehicles) if q.onboard_storage is not None},
                          ids, self.cfg.storage_source)
            if use_net else None)
        self.network = self.supply is not None
        self.recorder = Recorder(ids, tracks, network=use_net)
        self.sub_blocks: list[tuple[float, SupplyResult]] = []
        self.totals = {"substations": 0.0, "grid_return": 0.0, "substation_losses": 0.0, "line_losses": 0.0,
                       "storage_charge": 0.0, "storage_discharge": 0.0}
        self.storage_blocks: list[dict] = []
        self.solver_counts = {"snapshots": 0, "non_converged_steps": 0, "curtailed_steps": 0}
        self.v_pant = (np.inf, -np.inf)
        self.rail_max_v: float | None = None
        self.elev_x, self.elev_z = topo.elevation_profile
        cx, cr = topo.curve_profile
        pm = curve_resistance_per_mille(cr, self.cfg.curve_formula)
        xs = np.concatenate([cx, [max(topo.length_m, cx[-1]) + 1.0]])
        self.curve_cx = xs
        self.curve_cum = np.concatenate([[0.0], np.cumsum(pm * np.diff(xs))])
        self.env = simpy.Environment()
        self.steps = 0

    # -- simpy processes ---------------------------------------------------------------------------
    def _at(self, t_s: float, i: int, status_from: int) -> simpy.events.Process:
        dt = self.cfg.dt_s

        def proc():
            tick = int(np.floor(t_s / dt + 1e-9))
            yield self.env.timeout(max(0, tick - self.env.now))
            if self.status[i] == status_from:
                self.pending[i] = t_s
        return self.env.process(proc())

    def _clock(self, progress: Callable[[float], None] | None):
        dt = self.cfg.dt_s
        horizon = self.cfg.until_s if self.cfg.until_s is not None else self.cfg.max_time_s
        yield ClockTick(self.env, 0)
        while (self.status != DONE).any() and self.env.now * dt < horizon - 1e-9:
            self.step(self.env.now * dt)
            self.steps += 1
            if progress is not None and self.steps % 200 == 0:
                progress(self.env.now * dt)
            yield ClockTick(self.env, 1)

    def run(self, progress: Callable[[float], None] | None = None) -> EngineOutput:
        t0 = time.perf_counter()
        for i in range(self.n):
            self._at(float(self.depart[i]), i, WAITING)
        self.env.process(self._clock(progress))
        self.env.run()
        return EngineOutput(
            trains=self.recorder.frame() if self.cfg.record else None, ledger=self.ledger,
            events=sorted(self.events + self.signalling_events(), key=lambda e: e.t_s),
            steps=self.steps, simulated_s=self.env.now * self.cfg.dt_s, arrival_s=self.arrival,
            depart_s=self.depart, stop_times=self.stop_times, max_speed_mps=self.vmax_seen, distance_m=self.s.copy(),
            wall_s=time.perf_counter() - t0, substations=self._substation_frame(), network=self.network,
            supply_totals=dict(self.totals), solver=dict(self.solver_counts), pantograph_v=self.v_pant,
            storage=self._storage_frame(), storage_summary=self._storage_summary(), rail_max_v=self.rail_max_v)

    def _storage_frame(self):
        import pandas as pd

        cols = ["t_s", "id", "soc", "voltage_v", "current_a", "power_w"]
        if not self.storage_blocks:
            return pd.DataFrame(columns=cols)
        keys = list(self.storage_blocks[0])
        return pd.DataFrame({k: np.concatenate([np.asarray(b[k]) for b in self.storage_blocks]) for k in keys})

    def _storage_summary(self) -> dict:
        bank = getattr(self.supply, "bank", None)
        if bank is None:
            return {}
        soc = bank.soc
        cyc = bank.cycles()
        return {"ledger_kwh": bank.ledger.kwh(), "residual_kwh": bank.ledger.residual_j() / 3.6e6,
                "devices": {d: {"soc_final": float(soc[k]), **cyc[d]} for k, d in enumerate(bank.ids)}}

    def signalling_events(self) -> list[TrainEvent]:
        if self.signalling is None:
            return []
        return [TrainEvent(*e) for e in self.signalling.events()]

    def _substation_frame(self):
        import pandas as pd

        cols = ["t_s", "id", "voltage_v", "current_a", "power_w", "conducting"]
        if not self.sub_blocks:
            return pd.DataFrame(columns=cols)
        ids = np.array(self.supply.sub_ids, dtype=object)
        k = len(ids)
        t = np.repeat([b[0] for b in self.sub_blocks], k)
        df = pd.DataFrame({
            "t_s": t, "id": np.tile(ids, len(self.sub_blocks)),
            "voltage_v": np.concatenate([b[1].sub_voltage_v for b in self.sub_blocks]),
            "current_a": np.concatenate([b[1].sub_current_a for b in self.sub_blocks]),
            "power_w": np.concatenate([b[1].sub_power_w for b in self.sub_blocks]),
            "conducting": np.concatenate([b[1].sub_conducting for b in self.sub_blocks]).astype(bool)})
        return df

    # -- one step ----------------------------------------------------------------------------------
    def _event(self, t: float, i: int, name: str, detail: str = "") -> None:
        chain = self.pack.start_chainage[i] + self.pack.direction[i] * self.s[i]
        self.events.append(TrainEvent(t, self.ids[i], name, float(chain), float(self.v[i]), detail))

    def step(self, t0: float) -> None:
        """Advance every train on the network from ``t0`` by one step (at most two phases per train)."""
        dt = self.cfg.dt_s
        f, pk, w = self.fleet, self.pack, self.work
        on_net = (self.status == RUNNING) | (self.status == DWELL) | (self.pending < t0 + dt)
        if not on_net.any():
            return
        remaining = np.where(on_net, dt, 0.0)
        elapsed = np.zeros(self.n)
        v_start = self.v.copy()
        acc = w["acc"]
        acc[:] = 0.0
        sup: SupplyResult | None = None
        head0 = w["head0"]
        two_phases = False
        for phase in (1, 2):
            active = remaining > 1e-12
            if not active.any():
                break
            two_phases = phase == 2
            now = t0 + elapsed
            due = active & (self.pending <= now + 1e-9)
            if due.any():
                for i in np.flatnonzero(due):
                    if self.status[i] == WAITING and self.signalling is not None and self._start_occupied(int(i)):
                        # a train can only enter once its start is clear of the train before it (interlocking)
                        if not self.held[i]:
                            self._event(float(self.pending[i]), int(i), "departure_held", "start occupied")
                            self.held[i] = True
                        self.pending[i] = t0 + dt
                        continue
                    self.status[i] = RUNNING
                    self._event(float(self.pending[i]), int(i), "depart")
                    self.pending[i] = np.inf
            cmd, force, head, flags = w["cmd"], w["force"], w["head"], w["flags"]
            plan_phase(f.P, f.trac_row, f.trac_tv, f.trac_tf, f.trac_tn, f.eb_row, f.eb_tv, f.eb_tf, f.eb_tn,
                       *self.route_arrays, pk.on_target, pk.vcap, pk.brake_at_t, pk.start_chainage, pk.direction,
                       self.elev_x, self.elev_z, self.curve_cx, self.curve_cum, self.s, self.v, self.status,
                       self.next_stop, self.latched, self.braking, remaining, active, now, cmd, force, head, flags,
                       w["grade"], w["curve"])
            if flags.any():
                self._flag_events(flags, cmd, now)
            if self.signalling is not None:
                self._signal(phase, t0, dt, active, cmd, force, remaining)
            if self.network:
                if phase == 1:
                    head0[:] = head
                    present = active & (self.status != WAITING) & (self.status != DONE)
                    sup = self._supply(force, present, head, dt)
                self._apply_supply(force, sup)  # type: ignore[arg-type]
            phase_durations(pk.mrsp_s, pk.mrsp_v, pk.lim_s, pk.lim_v, pk.stop_s, pk.coast_s, pk.brake_at, pk.decel,
                            self.s, self.v, self.status, self.next_stop, self.latched, self.pending, pk.brake_at_t,
                            now, remaining, active, phase == 1, cmd, force, w["dur"], w["dur_present"])
            eta = f.efficiency(np.maximum(force[:, F_T], force[:, F_EB]), self.v)
            advance(f.P, w["dur_present"], force, eta, self.s, self.v, self.ledger.J, acc, w["stopped"], w["t_move"])
            if w["stopped"].any():
                for i in np.flatnonzero(w["stopped"]):
                    self._arrive(int(i), float(now[i] + w["t_move"][i]))
            np.maximum(self.vmax_seen, self.v, out=self.vmax_seen)  # at phase ends: peaks inside a step count
            remaining = remaining - w["dur"]
            elapsed = elapsed + w["dur"]
        on_net = on_net & (self.status != WAITING)  # a departure held at an occupied start is not on the line yet
        if self.network:
            if two_phases:
                # a mode change inside the step: the network is solved again with each train's mean pantograph power
                # over the whole step (exact for constant forces per phase), so that the electrical energy booked
                # equals what the trains drew and returned; the first solve set any curtailment of the forces
                mean_w = np.where(on_net, acc[:, A_PP] / dt, 0.0)
                sup = self.supply.solve(on_net, head0, mean_w, dt, v_start, self.pack.direction)
            self.supply.commit(dt)  # type: ignore[union-attr]
            self._book_supply(sup, on_net, dt, t0)  # type: ignore[arg-type]
        if self.cfg.record:
            head = self.pack.start_chainage + self.pack.direction * self.s
            if sup is not None:
                acc[:, A_PP] = np.where(on_net, sup.accepted_w, 0.0) * dt
            self.recorder.record(on_net, t0 + dt, head, self.v, v_start, acc, dt,
                                 None if sup is None else (sup.voltage_v, sup.current_a))

    def _signal(self, phase: int, t0: float, dt: float, active: np.ndarray, cmd: np.ndarray, force: np.ndarray,
                remaining: np.ndarray) -> None:
        """Let ETCS and the driver override the mission commands (supervised once per step, kept in phase 2)."""
        from railnet.driving.driver import C_ACMD, C_COAST, C_REQ

        sc = self.signalling
        assert sc is not None
        if phase == 1:
            present = active & (self.status == RUNNING)
            on_track = (self.status == RUNNING) | (self.status == DWELL)
            head = self.pack.start_chainage + self.pack.direction * self.s
            sc.apply(t0, self.s, self.v, head, self.pack.direction, present, on_track, self.next_stop,
                     cmd[:, C_ACMD].copy(), dt)
        c = sc.last
        if c is None:
            return
        ch = c.changed & active & (self.status == RUNNING)
        if not ch.any():
            return
        cmd[:, C_ACMD] = np.where(ch, np.minimum(cmd[:, C_ACMD], c.a_cmd_mps2), cmd[:, C_ACMD])
        cmd[:, C_REQ] = np.where(ch & ~np.isnan(c.brake_request), c.brake_request, cmd[:, C_REQ])
        cmd[:, C_COAST] = np.where(ch, 0.0, cmd[:, C_COAST])
        f = self.fleet
        refresh_forces(f.P, f.trac_row, f.trac_tv, f.trac_tf, f.trac_tn, f.eb_row, f.eb_tv, f.eb_tf, f.eb_tn, self.v,
                       self.work["grade"], self.work["curve"], cmd, self.status, remaining, c.emergency & ch, ch,
                       force)

    def _start_occupied(self, i: int) -> bool:
        """Another train on the same track overlaps train ``i``'s start position (its length plus a margin)."""
        pk, L = self.pack, self.fleet.length_m
        on = (self.status == RUNNING) | (self.status == DWELL)
        on[i] = False
        same = on & (np.array([r.track for r in pk.routes]) == pk.routes[i].track)
        if not same.any():
            return False
        head_i = pk.start_chainage[i]
        a_i, b_i = sorted((head_i, head_i - pk.direction[i] * L[i]))
        heads = pk.start_chainage + pk.direction * self.s
        tails = heads - pk.direction * L
        lo, hi = np.minimum(heads, tails), np.maximum(heads, tails)
        margin = 50.0
        return bool(np.any(same & (lo < b_i + margin) & (hi > a_i - margin)))

    def _flag_events(self, flags: np.ndarray, cmd: np.ndarray, now: np.ndarray) -> None:
        for i in np.flatnonzero(flags[:, 0]):
            self._event(float(now[i]), int(i), "brake_by_request", f"request {self.pack.request[i]:.3f}")
        for i in np.flatnonzero(flags[:, 1]):
            tgt = self.pack.start_chainage[i] + self.pack.direction[i] * cmd[i, C_TS]
            self._event(float(now[i]), int(i), "braking_point", f"target {cmd[i, C_TV] * 3.6:.1f} km/h at {tgt:.1f} m")

    # -- supply coupling ---------------------------------------------------------------------------
    def _supply(self, F: np.ndarray, present: np.ndarray, head: np.ndarray, dt: float) -> SupplyResult:
        """Solve the supply for the demand of the step's first-phase forces at the step's mean speed.

        Forces are constant over a phase, so power is linear in time and its mean is the power at the mean
        speed: with no curtailment the electrical energy equals the mechanical work over the efficiency.
        """
        f = self.fleet
        v_mid = np.maximum(self.v + 0.5 * F[:, F_A] * dt, 0.5 * self.v)
        eta = f.efficiency(np.maximum(F[:, F_T], F[:, F_EB]), self.v)
        regen = np.where(f.regenerative, F[:, F_EB] * v_mid * eta, 0.0)
        self._regen_offer = regen
        self._trac_el = F[:, F_T] * v_mid / eta
        demand = np.where(present, self._trac_el + f.aux_power_w - regen, 0.0)
        self._demand = demand
        return self.supply.solve(present, head, demand, dt, self.v, self.pack.direction)

    def _apply_supply(self, F: np.ndarray, sup: SupplyResult) -> None:
        """Reduce traction to what the line supplies; without a rheostat, electric braking to what it takes back."""
        f = self.fleet
        short = sup.curtailed_w > 0.0
        changed = False
        if short.any():
            avail = np.maximum(self._trac_el - sup.curtailed_w, 0.0)
            k = np.divide(avail, self._trac_el, out=np.ones(self.n), where=self._trac_el > 0)
            F[:, F_T] = np.where(short, F[:, F_T] * np.clip(k, 0.0, 1.0), F[:, F_T])
            changed = True
        refused = (sup.rheostat_w > 0.0) & (f.P[:, P_RHEO] == 0)
        if refused.any():
            k = 1.0 - np.divide(sup.rheostat_w, self._regen_offer, out=np.zeros(self.n), where=self._regen_offer > 0)
            eb_new = np.where(refused, F[:, F_EB] * np.clip(k, 0.0, 1.0), F[:, F_EB])
            # the pneumatic brake makes up the electric brake force the line cannot absorb
            F[:, F_PB] += F[:, F_EB] - eb_new
            F[:, F_EB] = eb_new
            changed = True
        if changed:
            acc = (F[:, F_T] - F[:, F_EB] - F[:, F_PB] - F[:, F_R] - F[:, F_G]) / f.P[:, P_MI]
            F[:, F_A] = np.where((self.v <= 0.0) & (acc < 0.0), 0.0, acc)

    def _book_supply(self, sup: SupplyResult, on_net: np.ndarray, dt: float, t0: float) -> None:
        """Electrical ledger from the step's network snapshot (power held over the step)."""
        L = self.ledger
        L.add("pant_draw", np.where(on_net, np.maximum(sup.accepted_w, 0.0), 0.0) * dt)
        L.add("pant_return", np.where(on_net, np.maximum(-sup.accepted_w, 0.0), 0.0) * dt)
        L.add("rheostat_line", np.where(on_net, sup.rheostat_w, 0.0) * dt)
        # curtailed: traction power demanded but not supplied (low-voltage limitation or the network's scaling),
        # above solver round-off; the same test counts curtailed_steps (docs/outputs.md)
        cut = np.where(on_net & (sup.curtailed_w > CURTAIL_TOL_W), sup.curtailed_w, 0.0)
        L.add("curtailed", cut * dt)
        for k, val in (("substations", sup.source_w), ("grid_return", sup.grid_return_w),
                       ("substation_losses", sup.substation_losses_w), ("line_losses", sup.line_losses_w),
                       ("storage_charge", sup.storage_charge_w), ("storage_discharge", sup.storage_discharge_w)):
            self.totals[k] += val * dt
        if sup.rail_max_abs_v is not None:
            self.rail_max_v = max(self.rail_max_v or 0.0, float(sup.rail_max_abs_v))
        c = self.solver_counts
        c["snapshots"] += 1
        c["non_converged_steps"] += int(not sup.converged)
        c["curtailed_steps"] += int(cut.any())
        v = sup.voltage_v[on_net]
        v = v[np.isfinite(v) & (v > 0)]
        if len(v):
            self.v_pant = (min(self.v_pant[0], float(v.min())), max(self.v_pant[1], float(v.max())))
        bank = self.supply.bank  # type: ignore[union-attr]
        if bank is not None:
            L.add("onboard_storage", np.where(on_net, self.supply.onboard_w, 0.0) * dt)  # type: ignore[union-attr]
        if self.cfg.record:
            self.sub_blocks.append((t0 + dt, sup))
            if bank is not None:
                self.storage_blocks.append(bank.records(t0 + dt))

    def _arrive(self, i: int, t: float) -> None:
        k = self.next_stop[i]
        if self.latched[i]:
            self.status[i] = DONE
            self.arrival[i] = t
            self._event(t, i, "stop", "end of braking by request")
            for j, r in enumerate(self.pack.routes):  # missions waiting for this train to stop
                if r.brake_after_run == self.ids[i]:
                    self.pack.brake_at_t[j] = min(self.pack.brake_at_t[j], t)
            return
        if k >= self.pack.n_stops[i] or abs(self.s[i] - self.pack.stop_s[i, k]) > ARRIVAL_TOLERANCE_M:
            self._event(t, i, "standstill", "stopped away from a stopping point")
            return
        name = self.pack.routes[i].stop_names[k]
        self.next_stop[i] = k + 1
        if k + 1 >= self.pack.n_stops[i]:
            self.status[i] = DONE
            self.arrival[i] = t
            self.stop_times[i].append((name, t, np.nan))
            self._event(t, i, "arrive", name)
            return
        t_dep = t + float(self.pack.dwell[i, k])
        self.status[i] = DWELL
        self.stop_times[i].append((name, t, t_dep))
        self._event(t, i, "arrive", name)
        self._at(t_dep, i, DWELL)
