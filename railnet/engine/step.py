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
from railnet.driving.driver import C_TS, C_TV, DONE, RUNNING, WAITING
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
from railnet.signalling.compiled import SigOut
from railnet.units import MPS_TO_KMH

if TYPE_CHECKING:
    from railnet.engine.core import Engine


class Stepper:
    """Runs the steps of an :class:`Engine` (holds the compiled records and the step's scratch arrays)."""

    def __init__(self, eng: Engine):
        self.eng = eng
        n = eng.n
        self.no_supply = TrainSupply(np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, np.nan), np.zeros(n))
        self.head0 = np.zeros(n)
        self.track_of = np.array([r.track for r in eng.pack.routes])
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

    def _departures(self, t0: float, dt: float) -> None:
        """Status changes due now: departures (held while the start is occupied, with signalling) and dwell ends."""
        e, st, w = self.eng, self.eng.state, self.eng.work
        due = w.active & (st.pending <= w.now + 1e-9)
        for i in np.flatnonzero(due):
            if st.status[i] == WAITING and e.signalling is not None and (self._start_occupied(int(i))
                                                                         or self._gate_closed(int(i), t0)):
                # a train can only enter once its start is clear of the train before it (interlocking)
                if not e.held[i]:
                    e.event(float(st.pending[i]), int(i), "departure_held", "start occupied")
                    e.held[i] = True
                if t0 + dt - e.depart[i] >= e.cfg.stall_time_s - 1e-9:
                    e.never_departed(int(i), t0 + dt)  # held for the stall time: it will not leave
                    continue
                st.pending[i] = t0 + dt
                continue
            if e.held[i] and st.status[i] == WAITING:  # left its start late: plan the first section's time left
                retime_section(e.pack, int(i), 0, float(st.pending[i]))
            st.status[i] = RUNNING
            st.anchor_s[i], st.anchor_t[i] = st.s[i], st.pending[i]  # the stall watch starts at the departure
            e.event(float(st.pending[i]), int(i), "depart")
            st.pending[i] = np.inf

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

    def _gate_closed(self, i: int, t_s: float) -> bool:
        """A station interlocking keeps train ``i`` out (its first sections are not free; railnet.stations)."""
        gate = self.eng.signalling.entry_gate
        return gate is not None and not gate(i, t_s)

    def _start_occupied(self, i: int) -> bool:
        """Another train on the same track overlaps train ``i``'s start position (its length plus a margin)."""
        e = self.eng
        rt, st, L = e.route_arrays, e.state, e.fleet.length_m
        on = (st.status == RUNNING) | (st.status == 2) | (st.status == 4)
        on[i] = False
        same = on & (self.track_of == self.track_of[i])
        if not same.any():
            return False
        head_i = rt.start_c[i]
        a_i, b_i = sorted((head_i, head_i - rt.direction[i] * L[i]))
        heads = rt.start_c + rt.direction * st.s
        tails = heads - rt.direction * L
        lo, hi = np.minimum(heads, tails), np.maximum(heads, tails)
        margin = 50.0
        return bool(np.any(same & (lo < b_i + margin) & (hi > a_i - margin)))

    def _flag_events(self) -> None:
        e, w = self.eng, self.eng.work
        for i in np.flatnonzero(w.flags[:, 0]):
            e.event(float(w.now[i]), int(i), "brake_by_request", f"request {e.pack.request[i]:.3f}")
        for i in np.flatnonzero(w.flags[:, 1]):
            tgt = e.route_arrays.start_c[i] + e.route_arrays.direction[i] * w.cmd[i, C_TS]
            e.event(float(w.now[i]), int(i), "braking_point",
                    f"target {w.cmd[i, C_TV] * MPS_TO_KMH:.1f} km/h at {tgt:.1f} m")
