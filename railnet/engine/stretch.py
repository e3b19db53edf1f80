"""The compiled multi-step loop: many clock ticks in one compiled call between two simpy events.

:func:`run_stretch` runs the same sequence as :meth:`railnet.engine.step.Stepper.step` (the same kernels, the
network's compiled solve, the booking and the recording into preallocated buffers) for consecutive ticks, until
the tick limit Python gives it (the next simpy event or the horizon) or until a tick needs Python:

- a status change is due in it (departure, dwell end), a train stops (arrival, end of a braking mission) or is
  newly stalled: the tick's state is restored to its start (what outlives a step: see :func:`_mutable`) and
  Python runs that tick with the ordinary step, so the result is the same as if every tick had been run in Python;
- the signalling needs Python (railnet.signalling.compiled: the active speed restrictions change, a station stop's
  curve table); a new EOA without a curve table yet rolls the tick back too, but Python only builds the tables it
  asks for and the loop runs the tick again;
- a station interlocking has work (railnet.signalling.authority: its held authorities expire at the tick's start;
  nothing of the tick has run, so nothing is rolled back);
- a buffer is full (trains rows, substation rows, storage rows, events, the storage devices' turning points): Python
  flushes it and calls again.

Events the step only logs (braking by request, a braking point; with signalling aspect changes, SPADs and
supervision events) go to event buffers that Python turns into the event logs after the call, in the order the
ordinary step would have logged them.

The network solve is :func:`railnet.engine.netsolve.supply_solve` (storage plan, converter ports, the limiter
filter of Eq 3.12 and its re-solve), the storage devices advance by
:func:`railnet.power.storage_laws.bank_advance`: the functions the Python step calls, so storage and the filter
exist once. A tick with no train on the network self-discharges the devices (``netsolve.idle_rest``), or goes to
Python when a converter would work the unloaded line; a full storage-rows block or turning-point buffer is
flushed by Python like the other buffers.

The loop is used where every part of a step has a compiled form: every run but those with a rail-potential model
(railnet.power.rail, scipy's sparse LU after each solve); with a station interlocking only if it holds its
authorities (``SignallingControl.hold``). Other runs use the ordinary step for every tick.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railnet.driving.driver import C_ACMD, C_COAST, C_REQ, C_TS, C_TV, DONE, DWELL, RUNNING, STALLED, WAITING
from railnet.engine.kernels import (
    A_PP,
    A_RH,
    begin_step,
    book_supply,
    loads,
    move,
    next_phase,
    plan,
    record_rows,
    refresh_forces,
)
from railnet.engine.netsolve import Limiter, NetArrays, SubOut, idle_rest, storage_plan, supply_solve
from railnet.engine.placement import Placement
from railnet.engine.safety import monitor_tick
from railnet.power.storage import REST_STEP_S
from railnet.power.storage_laws import bank_advance, tp_room
from railnet.signalling import compiled as sigc
from railnet.signalling.authority import AuthorityHold, hold_expired
from railnet.signalling.supervision import TABLE_CACHE_MAX

# why run_stretch returned
END_LIMIT, END_PYTHON, END_FLUSH = 0, 1, 2
# event buffer columns: t_s, train index, kind, s_m, v_mps, cmd target position [m], cmd target speed [m/s]
EV_BRAKE_REQUEST, EV_BRAKING_POINT = 0, 1
N_EV = 7
# booking totals, in SupplyBook.totals order; counters in SupplyBook.counts order
N_TOT, N_CNT = 6, 3
# why a tick went back to Python (StretchRunner.exits): a status change due, a train stopped or newly stalled,
# then the signalling's reasons (railnet.signalling.compiled.X_*) at X_BASE + reason
EXIT_DUE, EXIT_MOVED, X_BASE = 0, 1, 2
EXIT_AUTHORITY = X_BASE + 5  # a station interlocking has work (its held authorities expired)
EXIT_IDLE = EXIT_AUTHORITY + 1  # no train on the network and a storage converter works the unloaded line
TABLE_ROOM_MARGIN = 96  # tables a tick may build are kept this far below the supervisor's cache bound
N_EXIT = EXIT_IDLE + 1


class Book(NamedTuple):
    """Booking state: totals [J] (``N_TOT``), counters (``N_CNT``), pantograph voltage range [V] (min, max),
    last step end each train was curtailed [s], trains with a rheostat, trains' rheostat mask for recording."""

    tot: np.ndarray
    cnt: np.ndarray
    v_pant: np.ndarray
    last_curtailed_t: np.ndarray
    has_rheostat: np.ndarray


class SigRec(NamedTuple):
    """The signalling of a run for the compiled loop (railnet.signalling.compiled): blocks, supervision and
    driver arrays, the per-train command of the step's signalling, event buffers (blocks, supervision) with
    their fill positions, the state a rollback restores (``smut``) and its backup, exit counters, the EOA tables
    a tick found missing (``want``, see :func:`railnet.signalling.compiled.signal_step`), the last exit's
    reason (``why[0]``, an index into the counters) and a station interlocking's held authorities (``A``,
    railnet.signalling.authority; all inf without one)."""

    B: sigc.BlockArrays
    S: sigc.SupArrays
    D: sigc.DrvArrays
    out: sigc.SigOut
    bev: np.ndarray
    sev: np.ndarray
    spos: np.ndarray
    smut: tuple
    sbak: tuple
    exits: np.ndarray
    want: np.ndarray
    why: np.ndarray
    A: AuthorityHold


class Bufs(NamedTuple):
    """Preallocated output blocks: trains rows, substation times and rows, events, storage times and rows
    (railnet.power.storage_laws.S_* per device); ``pos`` = fill positions (trains rows, substation steps, events,
    storage steps)."""

    rows: np.ndarray
    sub_t: np.ndarray
    sub_rows: np.ndarray
    events: np.ndarray
    st_t: np.ndarray
    st_rows: np.ndarray
    pos: np.ndarray


class Storage(NamedTuple):
    """The run's storage bank (railnet.power.storage_laws.BankArrays; None without devices), its solve's plan
    (railnet.engine.netsolve.StoragePlan) and the voltage limiter's filter (netsolve.Limiter)."""

    K: object
    sp: object
    lim: object


@njit(cache=True, error_model="numpy")
def _save(mut, bak):  # pragma: no cover - compiled
    f1, i1, b1, f2 = mut
    g1, j1, c1, g2 = bak
    for k in range(len(f1)):
        g1[k][:] = f1[k]
    for k in range(len(i1)):
        j1[k][:] = i1[k]
    for k in range(len(b1)):
        c1[k][:] = b1[k]
    for k in range(len(f2)):
        g2[k][:, :] = f2[k]


@njit(cache=True, error_model="numpy")
def _restore(mut, bak):  # pragma: no cover - compiled
    _save(bak, mut)


@njit(cache=True, error_model="numpy")
def _log_flags(st, w, ev, pos):  # pragma: no cover - compiled
    """The flags :func:`plan` raised, as the ordinary step logs them (all requests, then all braking points)."""
    n = st.s.shape[0]
    for c in range(2):
        for i in range(n):
            if w.flags[i, c]:
                r = ev[pos]
                r[0] = w.now[i]
                r[1] = i
                r[2] = c
                r[3] = st.s[i]
                r[4] = st.v[i]
                r[5] = w.cmd[i, C_TS]
                r[6] = w.cmd[i, C_TV]
                pos += 1
    return pos


@njit(cache=True, error_model="numpy")
def _signal(rt, st, w, sg, has_blocks, t0, dt):  # pragma: no cover - compiled
    """:meth:`Stepper._signal` of the first phase: the signalling of every train into ``sg.out``; returns
    ``X_NONE`` or why Python is needed."""
    n = st.s.shape[0]
    present = np.empty(n, np.bool_)
    on_track = np.empty(n, np.bool_)
    head = np.empty(n)
    for i in range(n):
        k = st.status[i]
        present[i] = w.active[i] and k == RUNNING
        on_track[i] = k == RUNNING or k == DWELL or k == STALLED
        head[i] = rt.start_c[i] + rt.direction[i] * st.s[i]
    a_mis = w.cmd[:, C_ACMD].copy()
    return sigc.signal_step(t0, st.s, st.v, head, present, on_track, st.next_stop, a_mis, dt, has_blocks, sg.B,
                            sg.S, sg.D, sg.out, sg.bev, sg.sev, sg.spos, sg.want, sg.A.eoa_m, sg.A.svl_m)


@njit(cache=True, error_model="numpy")
def apply_signal(fl, st, w, c):  # pragma: no cover - compiled
    """The signalling's command ``c`` over the mission commands of the trains it changes, their forces again
    (the Python step's :meth:`Stepper._signal` calls it too, in both phases)."""
    n = st.s.shape[0]
    ch = np.empty(n, np.bool_)
    emg = np.empty(n, np.bool_)
    anyc = False
    for i in range(n):
        ch[i] = c.changed[i] and w.active[i] and st.status[i] == RUNNING
        anyc = anyc or ch[i]
    if not anyc:
        return
    cmd = w.cmd
    for i in range(n):
        emg[i] = c.emergency[i] and ch[i]
        if not ch[i]:
            continue
        a, req = c.a_cmd[i], c.request[i]
        x = cmd[i, C_ACMD]
        cmd[i, C_ACMD] = x if (x < a or x != x) else a  # np.minimum
        if req == req:
            cmd[i, C_REQ] = req
        if a < 0.0 or req == req or c.emergency[i]:
            cmd[i, C_COAST] = 0.0
    refresh_forces(fl, st, w, emg, ch)


@njit(cache=True, error_model="numpy")
def run_stretch(fl, rt, ln, st, w, J, mut, bak, no_supply, sup1, sup2, subo, head0, na, V, bk, bufs, sg, mon,
                K, sp, lim, exits, why, k0, k1, dt, horizon_s, stall_s, network, record, rheostat, has_blocks, held
                ):  # pragma: no cover - compiled
    """Run ticks ``k0`` .. ``k1 - 1`` (while before ``horizon_s``) as :meth:`Stepper.step` does.

    ``mut``/``bak``: the arrays the step writes (tuples by type) and their backups; ``na``/``V``: the network and
    its warm start (``network`` False: the ideal supply); ``bk``: booking; ``bufs``: output blocks; ``mon``: the
    safety monitor (railnet.engine.safety); ``K``/``sp``/``lim``: storage bank, its solve's plan and the limiter
    filter (:class:`Storage`); ``sg``: the signalling (``has_blocks``: the line has a block system; ``held``: a
    station interlocking's authorities ``sg.A`` hold until :func:`railnet.signalling.authority.hold_expired`);
    ``exits``/``why``: counters of the reasons a tick went back to Python, and the last one. A run without
    signalling passes ``sg`` None and one without storage devices ``K`` None: numba prunes the ``is not None``
    branches of those specialisations before typing them, so such a run never compiles the signalling or the
    storage kernels (a quarter and more of a first run's compile time).
    Returns (ticks run, why it ended: ``END_*``, the network's warm start).
    """
    n = st.s.shape[0]
    rows, sub_t, sub_rows, ev, pos = bufs.rows, bufs.sub_t, bufs.sub_rows, bufs.events, bufs.pos
    present = np.zeros(n, np.bool_)
    on_net = np.zeros(n, np.bool_)
    mean_w = np.zeros(n)
    head = np.zeros(n)
    src, grid, sloss, lloss, conv = 0.0, 0.0, 0.0, 0.0, True
    sig_on = False
    if sg is not None:
        sig_on = True
    s_ch, s_dis = 0.0, 0.0
    k = k0
    while k < k1:
        t0 = k * dt
        if not t0 < horizon_s - 1e-9:
            return k - k0, END_LIMIT, V
        if (record and pos[0] + n > rows.shape[0]) or (network and record and pos[1] == sub_t.shape[0]) \
                or pos[2] + 4 * n > ev.shape[0]:
            return k - k0, END_FLUSH, V
        if sg is not None:
            if sg.spos[0] + sg.B.boards.shape[0] + n > sg.bev.shape[0] or sg.spos[1] + 5 * n > sg.sev.shape[0]:
                return k - k0, END_FLUSH, V
        if K is not None:
            if (record and pos[3] == bufs.st_t.shape[0]) or not tp_room(K):
                return k - k0, END_FLUSH, V
        if sg is not None:
            if held and hold_expired(sg.A, t0, st.s, st.v, st.status):  # the interlocking has work: Python, as is
                exits[EXIT_AUTHORITY] += 1
                return k - k0, END_PYTHON, V
        _save(mut, bak)
        sp0, sp1 = 0, 0
        if sg is not None:
            _save(sg.smut, sg.sbak)
            sp0, sp1 = sg.spos[0], sg.spos[1]
        n_on, _ = begin_step(st, w, t0, dt)
        if n_on == 0:
            if K is not None:
                if not idle_rest(na, V, K, sp, dt, 1, REST_STEP_S):  # a converter works the unloaded line
                    _restore(mut, bak)
                    if sg is not None:
                        _restore(sg.smut, sg.sbak)
                    exits[EXIT_IDLE] += 1
                    return k - k0, END_PYTHON, V
            k += 1
            continue
        ev0 = pos[2]
        V0 = V
        sup = no_supply
        has_sup = False
        two_phases = False
        back = False
        for phase in range(1, 3):
            n_act, n_due = next_phase(st, w, t0)
            if n_act == 0:
                break
            two_phases = phase == 2
            if n_due:
                back = True
                why[0] = EXIT_DUE
                break
            solve = network and phase == 1
            if plan(fl, rt, ln, st, w, solve and not sig_on, dt):
                pos[2] = _log_flags(st, w, ev, pos[2])
            if sg is not None:
                if phase == 1:
                    x = _signal(rt, st, w, sg, has_blocks, t0, dt)
                    if x:
                        back = True
                        why[0] = X_BASE + x
                        break
                apply_signal(fl, st, w, sg.out)
            if solve:
                head0[:] = w.head
                for i in range(n):
                    present[i] = w.active[i] and st.status[i] != WAITING and st.status[i] != DONE
                if sg is not None:
                    loads(fl, st, w, present, dt)  # after the signalling's force changes
                V, src, grid, sloss, lloss, conv, _, s_ch, s_dis = supply_solve(
                    na, V, present, w.head, w.demand, st.v, rt.direction, dt, sup1, subo, K, sp, lim)
                sup = sup1
                has_sup = True
            bits = move(fl, rt, st, w, J, sup, has_sup, phase == 1, stall_s)
            if bits:
                back = True
                why[0] = EXIT_MOVED
                break
            for i in range(n):
                w.remaining[i] = w.remaining[i] - w.dur[i]
                w.elapsed[i] = w.elapsed[i] + w.dur[i]
        if back:
            _restore(mut, bak)
            if sg is not None:
                _restore(sg.smut, sg.sbak)
                sg.spos[0], sg.spos[1] = sp0, sp1
            pos[2] = ev0
            exits[why[0]] += 1
            return k - k0, END_PYTHON, V0
        for i in range(n):
            on_net[i] = w.on_net[i] and st.status[i] != WAITING
        if network:
            if two_phases:
                for i in range(n):
                    mean_w[i] = w.acc[i, A_PP] / dt if on_net[i] else 0.0
                V, src, grid, sloss, lloss, conv, _, s_ch, s_dis = supply_solve(
                    na, V, on_net, head0, mean_w, w.v_start, rt.direction, dt, sup2, subo, K, sp, lim)
                sup = sup2
            if K is not None:
                bank_advance(K, dt, sp.conv_p, sp.conv_v, sp.conv_conn, sp.conv_mode, True, sp.pre, sp.offline,
                             sp.active)
                vmin, vmax = book_supply(J, on_net, sup, dt, sp.onboard_w, True, bk.has_rheostat)
            else:
                vmin, vmax = book_supply(J, on_net, sup, dt, sup.accepted_w, False, bk.has_rheostat)
            if vmin <= vmax:
                bk.v_pant[0] = min(bk.v_pant[0], vmin)
                bk.v_pant[1] = max(bk.v_pant[1], vmax)
            tot = bk.tot
            tot[0] += src * dt
            tot[1] += grid * dt
            tot[2] += sloss * dt
            tot[3] += lloss * dt
            tot[4] += s_ch * dt
            tot[5] += s_dis * dt
            bk.cnt[0] += 1
            bk.cnt[1] += int(not conv)
            short = False
            for i in range(n):
                if on_net[i] and sup.curtailed_w[i] > 1.0:
                    short = True
                    bk.last_curtailed_t[i] = t0 + dt
            if short:
                bk.cnt[2] += 1
            if record:
                j = pos[1]
                sub_t[j] = t0 + dt
                for q in range(subo.voltage_v.shape[0]):
                    sub_rows[0, j, q] = subo.voltage_v[q]
                    sub_rows[1, j, q] = subo.current_a[q]
                    sub_rows[2, j, q] = subo.power_w[q]
                    sub_rows[3, j, q] = 1.0 if subo.conducting[q] else 0.0
                pos[1] = j + 1
                if K is not None:
                    j = pos[3]
                    bufs.st_t[j] = t0 + dt
                    bufs.st_rows[j, :, :] = K.last
                    pos[3] = j + 1
        if record:
            for i in range(n):
                head[i] = rt.start_c[i] + rt.direction[i] * st.s[i]
            if has_sup:
                for i in range(n):
                    w.acc[i, A_PP] = (sup.accepted_w[i] if on_net[i] else 0.0) * dt
                    w.acc[i, A_RH] += (sup.rheostat_w[i] if (on_net[i] and rheostat[i]) else 0.0) * dt
            start = pos[0]
            pos[0] = record_rows(rows, start, on_net, t0 + dt, head, st.v, w.v_start, w.acc, dt)
            if network:
                c = rows.shape[1] - 2
                for r in range(start, pos[0]):
                    i = int(rows[r, 0])
                    rows[r, c] = sup.voltage_v[i]
                    rows[r, c + 1] = sup.current_a[i]
        monitor_tick(mon, t0 + dt, st.status, rt.start_c, st.s, st.v)
        k += 1
    return k - k0, END_LIMIT, V


def _mutable(st, w, J, port_s, filtered_w) -> tuple:
    """The arrays a step writes that outlive it, grouped by type (float, int, bool 1-D; float 2-D): what a
    rollback restores (``port_s``: the network solves' warm start per train, ``NetArrays.port_s``; ``filtered_w``:
    the limiter filter's state, written by the first solve; the storage bank changes only once the tick can no
    longer roll back). The step's
    scratch arrays (``StepWork``: commands, forces, phase times, demand, ...) are not among them: every step writes
    each of them before it reads it (begin_step, next_phase, plan, loads, move), so the Python step re-running a
    rolled-back tick starts from the same state."""
    f1 = (st.s, st.v, st.pending, st.vmax_seen, st.anchor_s, st.anchor_t, port_s, filtered_w)
    i1 = (st.status, st.next_stop, st.brake_count)
    b1 = (st.latched, st.braking, st.brake_on, st.stalled)
    f2 = (J,)
    return f1, i1, b1, f2


def compiled_loop_applies(eng) -> bool:
    """Every part of this engine's step has a compiled form (see the module docstring)."""
    sup = eng.supply
    sc = eng.signalling
    return (_no_hooks(sc) or sc.hold is not None) and (sup is None or sup.net.rail is None)


def _no_hooks(sc) -> bool:
    """No signalling, or signalling without a station interlocking's hooks (those are Python)."""
    return sc is None or (sc.authority is None and sc.entry_gate is None)



class StretchRunner:
    """Runs stretches of ticks of an :class:`railnet.engine.core.Engine` in :func:`run_stretch` and hands the
    ticks that need Python to its :class:`railnet.engine.step.Stepper`."""

    def __init__(self, eng):
        from railnet.engine.kernels import Bound, TrainSupply

        self.eng = eng
        n = eng.n
        st, w = eng.state, eng.work
        supply = eng.supply
        self.mut = _mutable(st, w, eng.ledger.J, supply.port_s if supply is not None else np.zeros(0),
                            supply.filtered_w if supply is not None else np.zeros(0))
        self.bak = tuple(tuple(a.copy() for a in group) for group in self.mut)

        def sup_rec():
            return TrainSupply(np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, np.nan), np.zeros(n))

        self.no_supply = eng.stepper.no_supply
        self.sup1, self.sup2 = sup_rec(), sup_rec()
        self.head0 = np.zeros(n)
        self.network = supply is not None
        if supply is not None:
            self.na = supply.arrays
            self.sto = Storage(supply.bank_arrays, supply.plan, supply.limiter)
            ns = len(supply.net.sub_ids)
        else:
            self.na = NetArrays(np.zeros((0, 1)), np.zeros((0, 1), np.int64), np.zeros((0, 1)),
                                np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0),
                                np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(1),
                                np.zeros(n, np.int64), np.zeros(0), np.zeros(0), np.zeros((2, 0), np.int64),
                                np.zeros((6, 0)), Placement.linear(n), np.zeros(0))
            self.sto = Storage(None, storage_plan(n, 0), Limiter(0.0, 1.0, np.zeros(n)))
            ns = 0
        self.subo = SubOut(np.zeros(ns), np.zeros(ns), np.zeros(ns), np.zeros(ns, dtype=bool))
        b = eng.book
        self.bk = Book(np.zeros(N_TOT), np.zeros(N_CNT, np.int64), np.array([np.inf, -np.inf]),
                       b.last_curtailed_t if b is not None else np.zeros(n),
                       b.has_rheostat if b is not None else np.zeros(n, dtype=bool))
        self.events = np.zeros((max(4096, 8 * n), N_EV))
        self.pos = np.zeros(4, np.int64)
        self.bank = supply.bank if supply is not None else None
        self.rheostat = np.ascontiguousarray(eng.fleet.rheostat, dtype=bool)
        self._run = Bound(run_stretch)
        self._sig, self._save = Bound(_signal), Bound(_save)
        sc = eng.signalling
        self.sc = sc
        self.has_blocks = sc is not None and sc.blocks is not None
        nb = len(sc.blocks._all["boards"]) if self.has_blocks else 0
        self.bev = np.zeros((max(4096, 4 * (nb + n)), sigc.N_BEV))
        self.sev = np.zeros((max(4096, 20 * n), sigc.N_SEV))
        self.spos = np.zeros(2, np.int64)
        self.exits = np.zeros(N_EXIT, np.int64)
        self.want = np.zeros((n, 3))
        self.why = np.zeros(1, np.int64)
        self.rebuilt = 0  # ticks re-run in the loop after building the EOA tables they needed
        self._rebuilt_at = -1
        self.sig_out = sigc.SigOut(np.zeros(n), np.zeros(n), np.zeros(n, np.bool_), np.zeros(n, np.bool_))
        self._dir_i = np.asarray(eng.route_arrays.direction, dtype=np.int64)
        self._sbak: tuple | None = None
        self._hold = AuthorityHold.none(n)  # a station interlocking's held authorities (railnet.signalling.authority)
        self.calls = 0  # compiled calls (for the benchmarks' figures)

    # -- booking and buffers shared with the Python step ---------------------------------------------------------
    _TOT = ("substations", "grid_return", "substation_losses", "line_losses", "storage_charge",
            "storage_discharge")
    _CNT = ("snapshots", "non_converged_steps", "curtailed_steps")

    def _load(self) -> None:
        b, r = self.eng.book, self.eng.recorder
        if b is not None:
            for k, name in enumerate(self._TOT):
                self.bk.tot[k] = b.totals[name]
            for k, name in enumerate(self._CNT):
                self.bk.cnt[k] = b.counts[name]
            self.bk.v_pant[:] = b.v_pant
        self.pos[0], self.pos[1], self.pos[3] = r.pos, r.sub_pos, r.st_pos

    def _store(self) -> None:
        e = self.eng
        b, r = e.book, e.recorder
        if b is not None:
            for k, name in enumerate(self._TOT):
                b.totals[name] = float(self.bk.tot[k])
            for k, name in enumerate(self._CNT):
                b.counts[name] = int(self.bk.cnt[k])
            b.v_pant = (float(self.bk.v_pant[0]), float(self.bk.v_pant[1]))
        r.pos, r.sub_pos, r.st_pos = int(self.pos[0]), int(self.pos[1]), int(self.pos[3])
        self._log_events()
        self._log_signal_events()

    def _log_signal_events(self) -> None:
        if self.sc is not None:
            if self.spos[0]:
                self.sc.blocks.add_records(self.bev[: self.spos[0]], self.sc.ids)
            if self.spos[1]:
                sigc.log_supervision_events(self.sc.sup, self.sev[: self.spos[1]])
            self.spos[:] = 0

    def signal_tick(self, t0: float, dt: float):
        """The first phase's signalling of a tick the Python step runs, in compiled code as in the loop; returns
        its :class:`railnet.engine.signalling.SignalCommand`, or None where the Python signalling must run (the
        state is then as before the call)."""
        from railnet.engine.signalling import SignalCommand

        if self.sc is None or not _no_hooks(self.sc) or not self._primed():
            return None  # a station interlocking runs in Python in the Python step's ticks
        e = self.eng
        for attempt in range(2):
            sg = self._signalling()
            self._save(sg.smut, sg.sbak)
            x = self._sig(e.route_arrays, e.state, e.work, sg, self.has_blocks, float(t0), float(dt))
            if x == sigc.X_NONE:
                self._log_signal_events()
                o = self.sig_out
                return SignalCommand(o.a_cmd.copy(), o.request.copy(), o.emergency.copy(), o.changed.copy())
            self._save(sg.sbak, sg.smut)  # restore
            self.spos[:] = 0
            if not (x == sigc.X_TABLE and attempt == 0 and self._tables_fit()):
                return None
            sigc.build_tables(self.sc.sup, self.want)
        return None

    def _build_tables(self, tick: int) -> bool:
        """Build the EOA tables the last tick found missing (as its Python step would); False where that step
        must run instead: the same tick missed tables again, or the table cache would be cleared meanwhile."""
        if self._rebuilt_at == tick or not self._tables_fit():
            return False
        self._rebuilt_at = tick
        sigc.build_tables(self.sc.sup, self.want)
        self.rebuilt += 1
        return True

    def _tables_fit(self) -> bool:
        """The EOA tables in ``want`` fit in the supervisor's table cache without it being cleared meanwhile."""
        n_want = int(np.count_nonzero(self.want[:, 0]))
        return len(self.sc.sup._tables) + n_want <= TABLE_CACHE_MAX - TABLE_ROOM_MARGIN

    def _primed(self) -> bool:
        """The signalling has run once in Python (its per-train state is bound, the active speed restrictions
        known), and a station interlocking's hooks, if set, have held authorities."""
        sc = self.sc
        if not _no_hooks(sc):
            hold = sc.hold() if sc.hold is not None else None
            if hold is None:
                return False
            self._hold = hold
        bs = sc.blocks
        return bs is None or (bs._aspects_all is not None and bs._tsr_key is not None and bs._ids_ref is sc.ids
                              and len(bs._tsr_cache) == self.eng.n and sc._tsr_version == bs._tsr_version)

    def _signalling(self) -> SigRec:
        """The signalling's arrays as they are now (the Python step may have rebound some of them)."""
        sc, n = self.sc, self.eng.n  # a run without signalling passes None to run_stretch instead
        B = (sigc.block_arrays(sc.blocks, n, sc.length_m, sc.eb_decel, self._dir_i) if self.has_blocks
             else sigc.empty_block_arrays(n))
        S, D = sigc.sup_arrays(sc.sup), sigc.drv_arrays(sc.drv)
        f1, i1, b1 = sigc.state_arrays(B, S, D)
        smut = (f1, i1, b1, (np.zeros((0, 0)),))
        if self._sbak is None:
            self._sbak = tuple(tuple(a.copy() for a in g) for g in smut)
        return SigRec(B, S, D, self.sig_out, self.bev, self.sev, self.spos, smut, self._sbak, self.exits, self.want,
                      self.why, self._hold)

    def _log_events(self) -> None:
        from railnet.units import MPS_TO_KMH

        e = self.eng
        rt = e.route_arrays
        for t, i, kind, s, v, ts, tv in self.events[: self.pos[2]].tolist():
            i = int(i)
            if kind == EV_BRAKE_REQUEST:
                e.log.add(t, i, "brake_by_request", s, v, f"request {e.pack.request[i]:.3f}")
            else:
                tgt = rt.start_c[i] + rt.direction[i] * ts
                e.log.add(t, i, "braking_point", s, v, f"target {tv * MPS_TO_KMH:.1f} km/h at {tgt:.1f} m")
        self.pos[2] = 0

    def __call__(self, tick: int, limit: int) -> tuple[int, bool]:
        """Run ticks from ``tick`` up to ``limit`` (exclusive); returns (ticks run, the next tick needs Python)."""
        e = self.eng
        if self.sc is not None and not self._primed():
            return 0, False
        done = 0
        V = e.supply.net._V if self.network else np.zeros(0)
        rec = e.recorder
        while True:
            self._load()
            sg = self._signalling() if self.sc is not None else None
            self.calls += 1
            k, why, V = self._run(e.fleet_arrays, e.route_arrays, e.line_arrays, e.state, e.work, e.ledger.J,
                                  self.mut, self.bak, self.no_supply, self.sup1, self.sup2, self.subo, self.head0,
                                  self.na, V, self.bk, Bufs(rec.buf, rec.sub_t, rec.sub_buf, self.events, rec.st_t,
                                                            rec.st_buf, self.pos),
                                  sg, e.safety.arrays, self.sto.K, self.sto.sp,
                                  self.sto.lim, self.exits, self.why, int(tick + done), int(limit),
                                  float(e.cfg.dt_s), float(e.horizon_s),
                                  float(e.cfg.stall_time_s), self.network, bool(e.cfg.record), self.rheostat,
                                  self.has_blocks, not _no_hooks(self.sc))
            done += k
            self._store()
            if self.network:
                e.supply.net._V = V
            if why == END_PYTHON and self.why[0] == X_BASE + sigc.X_TABLE \
                    and self._build_tables(tick + done):
                continue  # the tick again, in the loop, with the tables it needs
            if why != END_FLUSH:
                return done, why == END_PYTHON
            if rec.pos + self.eng.n > len(rec.buf):
                rec.flush()
            if rec.sub_pos == len(rec.sub_t):
                rec.flush_substations()
            if rec.st_pos == len(rec.st_t):
                rec.flush_storage()
            if self.bank is not None:
                self.bank.spill()
