"""Compiled kernels of the engine step and the named records they take.

A step is one or two phases per train (a phase ends at a mode change). Per phase: :func:`plan` (mission
triggers, driver commands, forces), then, on a network, :func:`loads` (pantograph demand) and the network solve
(Python, railnet.power), then :func:`move` (supply limits, phase durations, exact advance, ledger, brake
applications, stall watch). Each kernel loops over trains with scalar code, so a step costs a few calls whatever
the number of trains. The physics is in railnet.physics, the driver in railnet.driving.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba import njit

from railnet.driving.driver import (
    C_CURVE,
    DONE,
    N_CMD,
    RUNNING,
    WAITING,
    command_one,
    event_time_one,
)
from railnet.physics.forces import (
    F_A,
    F_EB,
    F_G,
    F_PB,
    F_R,
    F_T,
    N_FORCE,
    acceleration_mps2,
    forces_one,
    phase_mean_speed_mps,
)
from railnet.physics.power_chain import chain_efficiency, pantograph_power_w, positive_part
from railnet.physics.vehicle import P_AUX, P_ETA, P_LEN, P_MI, P_REGEN, P_RHEO

# ledger columns [J]
(J_TW, J_BE, J_BP, J_RES, J_POT, J_TRAC, J_REGEN, J_AUX, J_CHAIN, J_REC, J_RHEO, J_MECH, J_PDRAW, J_PRET,
 J_RHEO_LINE, J_CURT, J_ONBOARD) = range(17)
LEDGER_KEYS = ("traction_work", "brake_electric", "brake_pneumatic", "resistance", "potential_change", "traction",
               "regen_to_line", "aux", "chain_in", "recovered", "rheostat", "mech_brake", "pant_draw", "pant_return",
               "rheostat_line", "curtailed", "onboard_storage")
# step accumulators: force x time [N s] and energies [J] of the step (wheel, pantograph, rheostat, pneumatic brake)
A_FT, A_EB, A_PB, A_R, A_G, A_PW, A_PP, A_RH, A_PN = range(9)
N_ACC = 9
STALL_DISTANCE_M = 1.0  # a RUNNING train advancing less than this within the stall time is stalled
CURTAIL_TOL_W = 1.0  # a traction shortfall below this [W] is solver round-off, not curtailment
# move() result bits
MOVED_STOPPED, MOVED_STALLED = 1, 2

__all__ = ["Bound", "N_CMD", "N_FORCE", "LEDGER_KEYS", "TrainState", "StepWork", "LineArrays", "TrainSupply", "plan",
           "loads", "move", "refresh_forces", "begin_step", "next_phase", "book_supply", "record_rows"]


class LineArrays(NamedTuple):
    """Line profiles by chainage [m]: elevation [m] and cumulative curve resistance [per mille x m]."""

    elev_x: np.ndarray
    elev_z: np.ndarray
    curve_x: np.ndarray
    curve_cum: np.ndarray


class TrainState(NamedTuple):
    """State of every train: running position [m] and speed [m/s], status, next stop index, mission latch,
    on a braking curve, time of a due status change [s] (inf: none), peak speed [m/s], brake applied in the
    last phase and applications counted, stall watch (position and time of the last progress, stall flag)."""

    s: np.ndarray
    v: np.ndarray
    status: np.ndarray
    next_stop: np.ndarray
    latched: np.ndarray
    braking: np.ndarray
    pending: np.ndarray
    vmax_seen: np.ndarray
    brake_on: np.ndarray
    brake_count: np.ndarray
    anchor_s: np.ndarray
    anchor_t: np.ndarray
    stalled: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> TrainState:
        return cls(np.zeros(n), np.zeros(n), np.full(n, WAITING, dtype=np.int64), np.zeros(n, dtype=np.int64),
                   np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), np.full(n, np.inf), np.zeros(n),
                   np.zeros(n, dtype=bool), np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n),
                   np.zeros(n, dtype=bool))


class StepWork(NamedTuple):
    """Scratch arrays of a step: commands (``C_*``), forces (``F_*``), head chainage [m], event flags, gradient
    and curve resistance under the train, step time left [s], time taken [s], active in this phase, phase start
    time [s], phase duration (and its part on the line) [s], chain efficiency, stopped in the phase and after how
    long [s], step accumulators (``A_*``), on the network this step, speed at the step start [m/s], pantograph
    demand [W] with its traction part [W] and the electric brake's offer to the line [W]."""

    cmd: np.ndarray
    force: np.ndarray
    head: np.ndarray
    flags: np.ndarray
    grade: np.ndarray
    curve: np.ndarray
    remaining: np.ndarray
    elapsed: np.ndarray
    active: np.ndarray
    now: np.ndarray
    dur: np.ndarray
    dur_present: np.ndarray
    eta: np.ndarray
    stopped: np.ndarray
    t_move: np.ndarray
    acc: np.ndarray
    on_net: np.ndarray
    v_start: np.ndarray
    demand: np.ndarray
    trac_el: np.ndarray
    regen_offer: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> StepWork:
        z, b = (lambda: np.zeros(n)), (lambda: np.zeros(n, dtype=bool))
        return cls(np.zeros((n, N_CMD)), np.zeros((n, N_FORCE)), z(), np.zeros((n, 2), dtype=bool), z(), z(), z(),
                   z(), b(), z(), z(), z(), z(), b(), z(), np.zeros((n, N_ACC)), b(), z(), z(), z(), z())


class TrainSupply(NamedTuple):
    """What the network gave each train (zeros / NaN voltage off the network): accepted power [W] (negative:
    returned), power refused and sent to the rheostat [W], traction power curtailed [W], pantograph voltage [V]
    and current [A]."""

    accepted_w: np.ndarray
    rheostat_w: np.ndarray
    curtailed_w: np.ndarray
    voltage_v: np.ndarray
    current_a: np.ndarray


class Bound:
    """A compiled kernel bound to the argument types of its first call; later calls go straight to that
    compiled version, skipping numba's type dispatch (with the records' ~60 arrays that dispatch costs more than
    the work of a small fleet). The caller keeps every argument's type (dtype, dimensions, layout) the same: one
    Bound per kernel and engine, fixed-type records, scalars passed as float / bool."""

    def __init__(self, kernel):
        self.kernel = kernel
        self.fn = None

    def __call__(self, *args):
        if self.fn is None:
            out = self.kernel(*args)
            self.fn = self.kernel.overloads[tuple(numba.typeof(a) for a in args)].entry_point
            return out
        return self.fn(*args)


# -- step bookkeeping ------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def begin_step(st, w, t0, dt):  # pragma: no cover - compiled
    """Start a step at ``t0``: trains on the network (running, dwelling, stalled, or with a status change due in
    the step) get ``dt`` to go. Returns how many are on the network and how many are not yet done (waiting,
    running or dwelling)."""
    n_on = 0
    n_live = 0
    for i in range(st.s.shape[0]):
        k = st.status[i]
        on = k == RUNNING or k == 2 or k == 4 or st.pending[i] < t0 + dt
        w.on_net[i] = on
        w.remaining[i] = dt if on else 0.0
        w.elapsed[i] = 0.0
        w.v_start[i] = st.v[i]
        for c in range(w.acc.shape[1]):
            w.acc[i, c] = 0.0
        n_on += on
        n_live += k <= 2
    return n_on, n_live


@njit(cache=True, error_model="numpy")
def next_phase(st, w, t0):  # pragma: no cover - compiled
    """Activate the trains with step time left; phase start times. Returns (active count, status changes due)."""
    n_act, n_due = 0, 0
    for i in range(st.s.shape[0]):
        a = w.remaining[i] > 1e-12
        w.active[i] = a
        w.now[i] = t0 + w.elapsed[i]
        n_act += a
        n_due += a and st.pending[i] <= w.now[i] + 1e-9
    return n_act, n_due


@njit(cache=True, error_model="numpy", inline="always")
def interp(x, xp, fp):  # pragma: no cover - compiled
    """np.interp for one point (same bracket and formula), without the allocation numba's np.interp makes per call
    (measured 0.4 us against 0.04 us: four look-ups per train per phase)."""
    n = xp.shape[0]
    if x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:  # last lo with xp[lo] <= x
        m = (lo + hi) >> 1
        if xp[m] <= x:
            lo = m
        else:
            hi = m
    return (fp[hi] - fp[lo]) / (xp[hi] - xp[lo]) * (x - xp[lo]) + fp[lo]


# -- phase kernels ----------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def plan(fl, rt, ln, st, w, with_loads, dt):  # pragma: no cover - compiled
    """Latch mission triggers, compute commands and forces of every train active in the phase; with ``with_loads``,
    also the pantograph demand of the trains present (:func:`loads`, fused to save a call).

    ``w.flags[i, 0]``: braking by request latched now; ``w.flags[i, 1]``: a braking curve starts now.
    Returns how many flags were raised.
    """
    n_flags = 0
    for i in range(st.s.shape[0]):
        w.flags[i, 0] = False
        w.flags[i, 1] = False
        if not w.active[i]:
            # waiting for a later departure, or arrived: nothing acts; in a second phase, a train whose step
            # ended in the first (its state is the step's end, planned again by the next step)
            continue
        s, v = st.s[i], st.v[i]
        if st.status[i] == RUNNING and not st.latched[i] and (
                s >= rt.brake_at[i] - 1e-9 or (rt.on_target[i] and v >= rt.vcap[i] - 1e-6)
                or w.now[i] >= rt.brake_at_t[i] - 1e-9):
            st.latched[i] = True
            w.flags[i, 0] = True
        hold = st.status[i] != RUNNING
        h = rt.start_c[i] + rt.direction[i] * s
        length = fl.P[i, P_LEN]
        tail = h - rt.direction[i] * length
        grad = (interp(h, ln.elev_x, ln.elev_z) - interp(tail, ln.elev_x, ln.elev_z)) / length
        curv = abs(interp(h, ln.curve_x, ln.curve_cum) - interp(tail, ln.curve_x, ln.curve_cum)) / length
        w.head[i] = h
        command_one(rt.mrsp_s[i], rt.mrsp_v[i], rt.lim_s[i], rt.lim_v[i], rt.stop_s[i], rt.coast_s[i],
                    rt.request[i], rt.decel[i], s, v, st.next_stop[i], st.latched[i], hold, w.remaining[i], w.cmd[i])
        on_curve = w.cmd[i, C_CURVE] > 0
        if w.active[i]:
            if on_curve and not st.braking[i]:
                w.flags[i, 1] = True
            st.braking[i] = on_curve
        w.grade[i] = grad
        w.curve[i] = curv
        _phase_force(fl.P, fl.trac_row, fl.trac_tv, fl.trac_tf, fl.trac_tn, fl.eb_row, fl.eb_tv, fl.eb_tf, fl.eb_tn,
                     i, v, grad, curv, w.cmd[i], hold, w.remaining[i], False, w.force[i])
        n_flags += w.flags[i, 0] + w.flags[i, 1]
    if with_loads:
        present = np.empty(st.s.shape[0], np.bool_)  # a loop: the array expression costs ~2 us of temporaries
        for i in range(st.s.shape[0]):
            present[i] = w.active[i] and st.status[i] != WAITING and st.status[i] != DONE
        loads(fl, st, w, present, dt)
    return n_flags


@njit(cache=True, error_model="numpy", inline="always")
def _efficiency(P, eta_f, eta_v, eta_tab, eta_nf, eta_nv, i, force_n, v_mps):  # pragma: no cover - compiled
    return chain_efficiency(P[i, P_ETA], eta_f[i], eta_v[i], eta_tab[i], eta_nf[i], eta_nv[i], force_n, v_mps)


@njit(cache=True, error_model="numpy", inline="always")
def _phase_force(P_all, trac_row, trac_tv, trac_tf, trac_tn, eb_row, eb_tv, eb_tf, eb_tn, i, v, grad, curv, cmd, hold,
                 remaining, emergency, out):  # pragma: no cover - compiled
    # the fleet's arrays one by one, not the record: a record passed to a function costs a reference count
    # per array per call, many times the arithmetic here
    P = P_all[i]
    forces_one(P, trac_row[i], trac_tv[i], trac_tf[i], trac_tn[i], eb_row[i], eb_tv[i], eb_tf[i], eb_tn[i], v, grad,
               curv, cmd[0], cmd[1], cmd[2] > 0, hold, np.inf, out, emergency)
    if not hold and remaining > 0.0 and out[F_A] != 0.0:
        # midpoint rule: forces at the phase's mean speed while moving, so that speed-dependent forces (power
        # hyperbola, resistance) act with their mean value and the wheel power never exceeds the curve's power
        vm = phase_mean_speed_mps(v, out[F_A], remaining)
        if vm == v:  # a train holding its speed: the same inputs, so the forces just computed
            return
        forces_one(P, trac_row[i], trac_tv[i], trac_tf[i], trac_tn[i], eb_row[i], eb_tv[i], eb_tf[i], eb_tn[i], vm,
                   grad, curv, cmd[0], cmd[1], cmd[2] > 0, hold, np.inf, out, emergency)


@njit(cache=True, error_model="numpy")
def refresh_forces(fl, st, w, emergency, mask):  # pragma: no cover - compiled
    """Recompute the forces of the trains in ``mask`` after their commands changed (signalling)."""
    for i in range(st.v.shape[0]):
        if mask[i]:
            _phase_force(fl.P, fl.trac_row, fl.trac_tv, fl.trac_tf, fl.trac_tn, fl.eb_row, fl.eb_tv, fl.eb_tf,
                         fl.eb_tn, i, st.v[i], w.grade[i], w.curve[i], w.cmd[i], st.status[i] != RUNNING,
                         w.remaining[i], emergency[i], w.force[i])


@njit(cache=True, error_model="numpy")
def loads(fl, st, w, present, dt):  # pragma: no cover - compiled
    """Pantograph demand [W] of the phase's forces at the step's mean speed, into ``w.demand`` (0 off the line).

    Forces are constant over a phase, so power is linear in time and its mean is the power at the mean speed:
    with no curtailment the electrical energy equals the mechanical work over the efficiency.
    """
    for i in range(st.v.shape[0]):
        if not present[i]:
            w.demand[i] = 0.0
            continue
        F = w.force[i]
        v = st.v[i]
        v_mid = phase_mean_speed_mps(v, F[F_A], dt)
        eta = _efficiency(fl.P, fl.eta_f, fl.eta_v, fl.eta_tab, fl.eta_nf, fl.eta_nv, i, max(F[F_T], F[F_EB]), v)
        rg = fl.P[i, P_REGEN] > 0
        w.regen_offer[i] = F[F_EB] * v_mid * eta if rg else 0.0
        w.trac_el[i] = F[F_T] * v_mid / eta
        w.demand[i] = pantograph_power_w(F[F_T], F[F_EB], v_mid, eta, fl.P[i, P_AUX], rg)


@njit(cache=True, error_model="numpy", inline="always")
def _limit_to_supply(P, force, trac_el, regen_offer, v, curtailed_w, rheostat_w, i):  # pragma: no cover - compiled
    """Reduce traction to what the line supplies; without a rheostat, electric braking to what it takes back
    (the pneumatic brake makes up the difference)."""
    F = force[i]
    changed = False
    if curtailed_w[i] > 0.0:
        te = trac_el[i]
        k = max(te - curtailed_w[i], 0.0) / te if te > 0 else 1.0
        F[F_T] = F[F_T] * min(max(k, 0.0), 1.0)
        changed = True
    if rheostat_w[i] > 0.0 and P[i, P_RHEO] == 0:
        ro = regen_offer[i]
        k = 1.0 - (rheostat_w[i] / ro if ro > 0 else 0.0)
        eb_new = F[F_EB] * min(max(k, 0.0), 1.0)
        F[F_PB] += F[F_EB] - eb_new
        F[F_EB] = eb_new
        changed = True
    if changed:
        acc = acceleration_mps2(F[F_T], F[F_EB], F[F_PB], F[F_R], F[F_G], P[i, P_MI])
        F[F_A] = 0.0 if (v[i] <= 0.0 and acc < 0.0) else acc


@njit(cache=True, error_model="numpy")
def move(fl, rt, st, w, J, sup, use_supply, first, stall_s):  # pragma: no cover - compiled
    """One phase for every active train: supply limits (``use_supply``), the phase's duration (up to the next
    mode change in the ``first`` phase, else the step's rest), the exact advance and its ledger ``J``, brake
    applications and the stall watch. Returns ``MOVED_*`` bits (a train stopped; a train newly stalled)."""
    out = 0
    for i in range(st.s.shape[0]):
        if not w.active[i]:  # off the network, or (second phase) its step ended in the first
            w.dur[i] = 0.0
            w.dur_present[i] = 0.0
            w.stopped[i] = False
            continue
        if use_supply:
            _limit_to_supply(fl.P, w.force, w.trac_el, w.regen_offer, st.v, sup.curtailed_w, sup.rheostat_w, i)
        w.dur[i], w.dur_present[i] = _duration(
            rt.mrsp_s, rt.mrsp_v, rt.lim_s, rt.lim_v, rt.stop_s, rt.coast_s, rt.brake_at, rt.decel, rt.brake_at_t,
            st.s, st.v, st.status, st.pending, st.next_stop, st.latched, w.force, w.cmd, w.remaining, w.now,
            w.active, i, first)
        F = w.force[i]
        w.eta[i] = _efficiency(fl.P, fl.eta_f, fl.eta_v, fl.eta_tab, fl.eta_nf, fl.eta_nv, i, max(F[F_T], F[F_EB]),
                               st.v[i])
        _advance(fl.P, st.s, st.v, w.acc, w.force, w.eta, w.dur_present, w.stopped, w.t_move, J[i], i)
        if st.v[i] > st.vmax_seen[i]:
            st.vmax_seen[i] = st.v[i]  # at phase ends: peaks inside a step count
        T = w.dur_present[i]
        if st.status[i] == RUNNING:
            if T > 0.0:
                on = F[F_EB] + F[F_PB] > 0.0
                if on and not st.brake_on[i]:
                    st.brake_count[i] += 1
                st.brake_on[i] = on
                if st.latched[i] and st.v[i] <= 0.0 and not w.stopped[i]:
                    w.stopped[i] = True  # a mission braking by request at standstill has ended
                    w.t_move[i] = 0.0
            t_end = w.now[i] + w.dur[i]
            if st.s[i] - st.anchor_s[i] >= STALL_DISTANCE_M:
                st.anchor_s[i] = st.s[i]
                st.anchor_t[i] = t_end
            elif t_end - st.anchor_t[i] >= stall_s - 1e-9 and not st.stalled[i]:
                st.stalled[i] = True
                out |= MOVED_STALLED
        else:
            st.brake_on[i] = False
            st.anchor_s[i] = st.s[i]
            st.anchor_t[i] = w.now[i] + w.dur[i]
        if w.stopped[i]:
            out |= MOVED_STOPPED
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _duration(mrsp_s, mrsp_v, lim_s, lim_v, stop_s, coast_s, brake_at, decel, brake_at_t, s, v, status, pending,
              next_stop, latched, force, cmd, remaining, now, active, i, first):  # pragma: no cover - compiled
    """Duration of this phase for train ``i`` [s]: up to its next mode change (first phase) or the step's rest;
    and its part present on the line. Returns (duration, present duration)."""
    d = 0.0
    if active[i]:
        if first:
            tau = event_time_one(mrsp_s[i], mrsp_v[i], lim_s[i], lim_v[i], stop_s[i], coast_s[i], brake_at[i],
                                 decel[i], s[i], v[i], force[i, F_A], cmd[i], next_stop[i], latched[i], remaining[i])
            if status[i] != RUNNING and np.isfinite(pending[i]):
                tau = min(tau, pending[i] - now[i])
            if status[i] == RUNNING and not latched[i] and brake_at_t[i] > now[i]:
                tau = min(tau, brake_at_t[i] - now[i])
            d = min(max(tau, 0.0), remaining[i])
        else:
            d = remaining[i]
    return d, (d if (status[i] != WAITING and status[i] != DONE) else 0.0)


@njit(cache=True, error_model="numpy", inline="always")
def _advance(P, s, v, acc_all, force, eta, dur_present, stopped, t_move, J, i):  # pragma: no cover - compiled
    """Move train ``i`` for its phase under constant forces; book the work of each force exactly.

    Constant acceleration over the phase: speed linear in time, position quadratic; a train reaching
    standstill stops there (``stopped``, after ``t_move`` seconds). Pantograph power (ideal supply) is linear
    in time within the phase, so its drawn and returned parts are integrated exactly.
    """
    stopped[i] = False
    t_move[i] = 0.0
    T = dur_present[i]
    if T <= 0.0:
        return
    acc, F = acc_all[i], force[i]
    v0 = v[i]
    a = F[F_A]
    stop = a < 0.0 and v0 > 0.0 and v0 + a * T <= 0.0
    tm = -v0 / a if stop else T
    v1 = 0.0 if stop else max(v0 + a * tm, 0.0)
    ds = max(v0 * tm + 0.5 * a * tm * tm, 0.0)
    ft, eb, pb = F[F_T], F[F_EB], F[F_PB]
    e = eta[i]
    aux = P[i, P_AUX]
    rg = P[i, P_REGEN] > 0
    p0 = pantograph_power_w(ft, eb, v0, e, aux, rg)
    p1 = pantograph_power_w(ft, eb, v1, e, aux, rg)
    draw = positive_part(p0, p1, tm) + aux * (T - tm)
    back = positive_part(-p0, -p1, tm)
    J[J_TW] += ft * ds
    J[J_BE] += eb * ds
    J[J_BP] += pb * ds
    J[J_RES] += F[F_R] * ds
    J[J_POT] += F[F_G] * ds
    J[J_TRAC] += draw
    J[J_REGEN] += back
    J[J_AUX] += aux * T
    J[J_CHAIN] += ft * ds / e
    J[J_REC] += eb * ds * e
    if not rg:
        J[J_RHEO] += eb * ds * e
        acc[A_RH] += eb * ds * e
    J[J_MECH] += pb * ds
    acc[A_FT] += ft * tm
    acc[A_EB] += eb * tm
    acc[A_PB] += pb * tm
    acc[A_R] += F[F_R] * tm
    acc[A_G] += F[F_G] * tm
    acc[A_PW] += (ft - eb - pb) * ds
    acc[A_PP] += draw - back
    acc[A_PN] += pb * ds
    s[i] += ds
    v[i] = v1
    stopped[i] = stop
    t_move[i] = tm


@njit(cache=True, error_model="numpy")
def book_supply(J, on_net, sup, dt, onboard_w, with_onboard, has_rheostat):  # pragma: no cover - compiled
    """Electrical ledger of the trains on the network from the step's snapshot (power held over the step);
    returns the lowest and highest positive pantograph voltage [V] of the step (inf, -inf if none).

    Regeneration the line refuses goes to the rheostat of a train that has one; a train without one braked less
    electrically instead (the pneumatic brake took the difference in :func:`move`), so nothing is burnt on board.
    """
    vmin, vmax = np.inf, -np.inf
    for i in range(on_net.shape[0]):
        if not on_net[i]:
            continue
        p = sup.accepted_w[i]
        J[i, J_PDRAW] += max(p, 0.0) * dt
        J[i, J_PRET] += max(-p, 0.0) * dt
        if has_rheostat[i]:
            J[i, J_RHEO_LINE] += sup.rheostat_w[i] * dt
        if sup.curtailed_w[i] > CURTAIL_TOL_W:  # below: solver round-off (the test of curtailed_steps)
            J[i, J_CURT] += sup.curtailed_w[i] * dt
        if with_onboard:
            J[i, J_ONBOARD] += onboard_w[i] * dt
        u = sup.voltage_v[i]
        if np.isfinite(u) and u > 0:
            vmin = min(vmin, u)
            vmax = max(vmax, u)
    return vmin, vmax


@njit(cache=True, error_model="numpy")
def record_rows(buf, pos, mask, t, head, v, v_start, acc, dt):  # pragma: no cover - compiled
    """Append one row per train in ``mask`` to ``buf`` (column-major, see railnet.engine.recorder) from ``pos``;
    returns the new fill position.

    Columns: train index, t_s, position_m, speed_mps, accel_mps2, then step means of tractive, electric and
    pneumatic brake, resistance, gradient forces [N], wheel, pantograph, rheostat and pneumatic brake power [W].
    """
    for i in range(mask.shape[0]):
        if not mask[i]:
            continue
        buf[pos, 0] = i
        buf[pos, 1] = t
        buf[pos, 2] = head[i]
        buf[pos, 3] = v[i]
        buf[pos, 4] = (v[i] - v_start[i]) / dt
        for k in range(N_ACC):
            buf[pos, 5 + k] = acc[i, k] / dt
        pos += 1
    return pos
