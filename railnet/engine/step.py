"""One engine step: every train on the network advances by ``dt_s`` in at most two phases.

Inside a step a train may change driving mode once at the exact moment of an event (braking point, coasting
point, departure), so events are located inside the step rather than on the tick grid. Forces are constant
within each phase, so position, speed and the work of every force are integrated exactly for that phase (the
mechanical ledger closes to rounding). The per-train work is in the compiled kernels (railnet.engine.kernels);
this module sequences them with the network solve, signalling and the simpy-side status changes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from railnet.driving.coasting import retime_section
from railnet.driving.driver import C_TS, C_TV, DONE, RUNNING, STALLED, WAITING
from railnet.engine.kernels import (
    A_PP,
    A_RH,
    MOVED_STALLED,
    MOVED_STOPPED,
    Bound,
    TrainSupply,
    begin_step,
    loads,
    move,
    next_phase,
    plan,
)
from railnet.engine.stretch import apply_signal
from railnet.engine.supply import SupplyResult, TrainLoads
from railnet.signalling.clearance import start_blocker
from railnet.signalling.compiled import SigOut
from railnet.units import MPS_TO_KMH

if TYPE_CHECKING:
    from railnet.engine.host import StepHost as Engine  # a view: the Engine builds its Stepper


class Stepper:
    """Runs the steps of an :class:`Engine` (holds the compiled records and the step's scratch arrays)."""

    def __init__(self, eng: Engine):
        self.eng = eng
        n = eng.n
        self.no_supply = TrainSupply(np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, np.nan), np.zeros(n))
        self.head0 = np.zeros(n)
        # kernels bound to this engine's record types (railnet.engine.kernels.Bound)
        self.begin_step, self.next_phase, self.plan, self.loads, self.move, self.apply_signal = (
            Bound(k) for k in (begin_step, next_phase, plan, loads, move, apply_signal))

    def step(self, t0: float) -> None:
        """Advance every train on the network from ``t0`` by one step (at most two phases per train)."""
        e = self.eng
        dt, t0 = float(e.cfg.dt_s), float(t0)
        st, w, fl, rt, ln = e.state, e.work, e.fleet_arrays, e.route_arrays, e.line_arrays
        n_on, _ = self.begin_step(st, w, t0, dt)
        if n_on == 0:
            if e.book is not None:  # nothing on the network: storage devices only self-discharge
                e.book.idle(t0, dt, 1, e.ledger.J)
            return
        sup: SupplyResult | None = None
        two_phases = False
        for phase in (1, 2):
            n_act, n_due = self.next_phase(st, w, t0)
            if n_act == 0:
                break
            two_phases = phase == 2
            if n_due:
                self._departures(t0, dt)
            solve = e.supply is not None and phase == 1
            if self.plan(fl, rt, ln, st, w, bool(solve and e.signalling is None), dt):
                self._flag_events()
            if e.signalling is not None:
                self._signal(phase, t0, dt)
            if solve:
                self.head0[:] = w.head
                present = w.active & (st.status != WAITING) & (st.status != DONE)
                if e.signalling is not None:
                    self.loads(fl, st, w, present, dt)  # after the signalling's force changes
                sup = e.supply.solve(TrainLoads(present, w.head, w.demand, st.v, rt.direction), dt)
            bits = self.move(fl, rt, st, w, e.ledger.J, self.no_supply if sup is None else sup.trains,
                             sup is not None, phase == 1, float(e.cfg.stall_time_s))
            if bits & MOVED_STOPPED:
                for i in np.flatnonzero(w.stopped):
                    e.arrive(int(i), float(w.now[i] + w.t_move[i]))
            if bits & MOVED_STALLED:
                e.stalls(t0 + dt)
            np.subtract(w.remaining, w.dur, out=w.remaining)
            np.add(w.elapsed, w.dur, out=w.elapsed)
        on_net = w.on_net & (st.status != WAITING)  # a departure held at an occupied start is not on the line yet
        if e.supply is not None:
            assert sup is not None
            if two_phases:
                # a mode change inside the step: the network is solved again with each train's mean pantograph power
                # over the whole step (exact for constant forces per phase), so that the electrical energy booked
                # equals what the trains drew and returned; the first solve set any curtailment of the forces
                mean_w = np.where(on_net, w.acc[:, A_PP] / dt, 0.0)
                sup = e.supply.solve(TrainLoads(on_net, self.head0, mean_w, w.v_start, rt.direction), dt)
            e.supply.commit(dt)
            e.book.book(sup, on_net, dt, t0, e.ledger.J)
        if e.cfg.record:
            head = rt.start_c + rt.direction * st.s
            if sup is not None:
                w.acc[:, A_PP] = np.where(on_net, sup.trains.accepted_w, 0.0) * dt
                w.acc[:, A_RH] += np.where(on_net & e.fleet.rheostat, sup.trains.rheostat_w, 0.0) * dt
            e.recorder.record(on_net, t0 + dt, head, st.v, w.v_start, w.acc, dt,
                              None if sup is None else (sup.trains.voltage_v, sup.trains.current_a))
        e.safety.tick(t0 + dt, st.status, rt.start_c, st.s, st.v)

    def _departures(self, t0: float, dt: float) -> None:
        """Status changes due now: departures (held while the start zone is not clear, with signalling) and dwell
        ends. At a shared start the train scheduled first goes first."""
        e, st, w = self.eng, self.eng.state, self.eng.work
        due = np.flatnonzero(w.active & (st.pending <= w.now + 1e-9))
        for i in due[np.argsort(e.depart[due], kind="stable")]:
            i = int(i)
            if st.status[i] == WAITING and e.signalling is not None:
                blocked = self._start_blocked(i, t0)
                if blocked is not None:
                    # a train can only enter once its start zone is clear and protected (interlocking)
                    j, why = blocked
                    if not e.held[i]:
                        e.event(float(st.pending[i]), i, "departure_held", why)
                        e.held[i] = True
                    if self._gives_up(i, j, t0 + dt):
                        e.never_departed(i, t0 + dt, j)
                        continue
                    st.pending[i] = t0 + dt
                    continue
            if e.held[i] and st.status[i] == WAITING:  # left its start late: plan the first section's time left
                retime_section(e.pack, i, 0, float(st.pending[i]))
            st.status[i] = RUNNING
            st.anchor_s[i], st.anchor_t[i] = st.s[i], st.pending[i]  # the stall watch starts at the departure
            e.event(float(st.pending[i]), i, "depart")
            st.pending[i] = np.inf

    def _gives_up(self, i: int, j: int, t_s: float) -> bool:
        """A held departure is given up only when what holds it will never move: a stalled train, or a station
        gate closed for the stall time (a capacity queue at a start is a delay, never a stall)."""
        e = self.eng
        if j >= 0:
            return bool(e.state.status[j] == STALLED)
        return t_s - e.depart[i] >= e.cfg.stall_time_s - 1e-9

    def _start_blocked(self, i: int, t0: float) -> tuple[int, str] | None:
        """What keeps train ``i`` from entering at its start: (blocking train or -1, reason), None when clear."""
        e = self.eng
        gate = e.signalling.entry_gate
        if gate is not None and not gate(i, t0):  # a station interlocking keeps it out (railnet.stations)
            return -1, "station interlocking: its first sections are not free"
        found = start_blocker(e.signalling.blocks, e.fleet_view(), i)
        if found is None:
            return None
        j, why = found
        return j, f"{why} ({e.ids[j]})"

    def _signal(self, phase: int, t0: float, dt: float) -> None:
        """Let ETCS and the driver override the mission commands (supervised once per step, kept in phase 2)."""
        from railnet.driving.driver import C_ACMD

        e = self.eng
        sc, st, w, rt = e.signalling, e.state, e.work, e.route_arrays
        assert sc is not None
        if phase == 1:
            fast = e.stretch.signal_tick(t0, dt) if e.stretch is not None else None  # the loop's compiled form
            if fast is not None:
                sc.last = fast
            else:
                present = w.active & (st.status == RUNNING)
                on_track = (st.status == RUNNING) | (st.status == 2) | (st.status == 4)
                head = rt.start_c + rt.direction * st.s
                sc.apply(t0, st.s, st.v, head, rt.direction, present, on_track, st.next_stop,
                         w.cmd[:, C_ACMD].copy(), dt)
        c = sc.last
        if c is None:
            return
        # over the mission commands of the trains it changes; coasting (timetable supplement) goes on while the
        # driver only holds or limits traction (a >= 0); their forces again
        self.apply_signal(e.fleet_arrays, st, w, SigOut(
            np.ascontiguousarray(c.a_cmd_mps2, dtype=float), np.ascontiguousarray(c.brake_request, dtype=float),
            np.ascontiguousarray(c.emergency, dtype=bool), np.ascontiguousarray(c.changed, dtype=bool)))

    def _flag_events(self) -> None:
        e, w = self.eng, self.eng.work
        for i in np.flatnonzero(w.flags[:, 0]):
            e.event(float(w.now[i]), int(i), "brake_by_request", f"request {e.pack.request[i]:.3f}")
        for i in np.flatnonzero(w.flags[:, 1]):
            tgt = e.route_arrays.start_c[i] + e.route_arrays.direction[i] * w.cmd[i, C_TS]
            e.event(float(w.now[i]), int(i), "braking_point",
                    f"target {w.cmd[i, C_TV] * MPS_TO_KMH:.1f} km/h at {tgt:.1f} m")
