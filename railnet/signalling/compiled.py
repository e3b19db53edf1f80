"""The signalling of one engine step in one compiled call, for the compiled multi-step loop (railnet.engine.stretch).

:func:`signal_step` does what :meth:`railnet.engine.signalling.SignallingControl.apply` does for every train
(blocks -> EOA / SvL and constraints, supervision against the packed curve tables, the driver, the brake
commands) with the same compiled kernels, on the very state arrays of :class:`BlockSystem`, :class:`Supervisor`
and :class:`DriverModel` (written in place), and logs aspect changes, SPADs and supervision events into event
buffers that Python turns into the usual event records after the call (:meth:`BlockSystem.add_records`,
:func:`log_supervision_events`). Where Python is needed it changes nothing the caller cannot roll back and
returns a reason (``X_*``):

- the set of active temporary speed restrictions changes (the MRSPs are rebuilt in Python);
- an EOA / SvL changes to one whose curve table is not built yet (tables are built in Python, then kept in
  the supervisor's table store, which mirrors its table cache), or its rounding to the mm is ambiguous
  (numpy's and Python's rounding could differ there);
- a next station stop needs its table (``supervise_stops``).

Curve tables and the EOA slots are a cache (their content is a function of their key), so a slot loaded in a
tick that is then rolled back stays valid.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railnet.physics.forces import SERVICE_BRAKE_REQUEST
from railnet.signalling.blocks import CONVENTIONAL, _block_step
from railnet.signalling.driver_model import _drive
from railnet.signalling.supervision import (
    EMERGENCY_BRAKE,
    INDICATION,
    INTERVENTION,
    NO_BRAKE,
    NORMAL,
    OVERSPEED,
    SERVICE_BRAKE,
    STATUS_NAMES,
    WARNING,
    ZONE_NAMES,
    _changed_eoa,
    _supervision_step,
)

# why signal_step needs Python (0: it does not)
X_NONE, X_TSR, X_TABLE, X_ROUNDING, X_STOP = 0, 1, 2, 3, 4
# block event buffer: t_s, kind (aspect / spad), a, b, c
BEV_ASPECT, BEV_SPAD = 0, 1
N_BEV = 5
# supervision event buffer: t_s, kind, train, position [m], speed [m/s], a, b, c, d
SEV_TRIP, SEV_RELEASE, SEV_INTERVENTION, SEV_ZONE, SEV_STATUS = range(5)
N_SEV = 9
_RUNNING, _DWELL, _STALLED = 1, 2, 4  # railnet.driving.driver statuses


class BlockArrays(NamedTuple):
    """A :class:`BlockSystem`'s layouts (as ``_block_step`` takes them), its constraints as arrays (red signals:
    board index and active window [s]; emergency stops: window, location [m chainage, NaN: unconditional], train
    mask; speed restrictions: window and whether each is in the active set now) and its per-train state."""

    b_off: np.ndarray
    tc_off: np.ndarray
    sec_off: np.ndarray
    lay_dir: np.ndarray
    lay_track: np.ndarray
    u_end: np.ndarray
    overlap: np.ndarray
    sighting: np.ndarray
    boards: np.ndarray
    l3: np.ndarray
    virtual: np.ndarray
    tc: np.ndarray
    tc_ends: np.ndarray
    blk_of_tc: np.ndarray
    sec_lo: np.ndarray
    sec_hi: np.ndarray
    sec_sys: np.ndarray
    held0: np.ndarray
    red_k: np.ndarray
    red_from: np.ndarray
    red_until: np.ndarray
    es_from: np.ndarray
    es_until: np.ndarray
    es_loc: np.ndarray
    es_mask: np.ndarray
    sr_from: np.ndarray
    sr_until: np.ndarray
    sr_on: np.ndarray
    margin: float
    soft: bool
    track_code: np.ndarray
    length_m: np.ndarray
    eb_decel: np.ndarray
    direction: np.ndarray  # int64
    last_board: np.ndarray
    passed: np.ndarray
    spad: np.ndarray
    entry_lay: np.ndarray
    entry_own: np.ndarray
    entry_held: np.ndarray
    aspects: np.ndarray


class SupArrays(NamedTuple):
    """A :class:`Supervisor`'s packed arrays (MRSPs, static targets and their tables, EOA and stop slots), its
    table store and its per-train state, with the configuration ``_supervision_step`` takes."""

    stops: np.ndarray
    n_stops: np.ndarray
    mb: np.ndarray
    mv: np.ndarray
    fixed: np.ndarray
    sx: np.ndarray
    sv: np.ndarray
    stab: np.ndarray
    sd: np.ndarray
    svg: np.ndarray
    snv: np.ndarray
    eoa_d: np.ndarray
    eoa_v: np.ndarray
    eoa_nv: np.ndarray
    eoa_rel: np.ndarray
    eoa_key: np.ndarray
    stop_d: np.ndarray
    stop_v: np.ndarray
    stop_nv: np.ndarray
    stop_rel: np.ndarray
    stop_key: np.ndarray
    tsm_kind: np.ndarray
    tsm_x: np.ndarray
    sbc: np.ndarray
    trip: np.ndarray
    intervention: np.ndarray
    zone: np.ndarray
    status: np.ndarray
    tkey: np.ndarray
    store_key: np.ndarray
    store_d: np.ndarray
    store_v: np.ndarray
    store_nv: np.ndarray
    store_rel: np.ndarray
    store_n: int
    supervise_stops: bool
    eoa_trip: bool
    trip_tol: float
    eb_permitted: bool


class DrvArrays(NamedTuple):
    """A :class:`DriverModel`'s settings and reaction state (written in place)."""

    reaction: np.ndarray
    late: np.ndarray
    decel: np.ndarray
    margin: np.ndarray
    stop_margin: np.ndarray
    release_margin: np.ndarray
    ramp: np.ndarray
    cue_since: np.ndarray
    sb_t: np.ndarray
    sb_perm: np.ndarray
    engaged: np.ndarray
    alert: np.ndarray


class SigOut(NamedTuple):
    """Per train: acceleration command [m/s2], service brake request (NaN or SERVICE_BRAKE_REQUEST), emergency
    brake, whether the signalling changes the mission command (as :class:`railnet.engine.signalling.SignalCommand`)."""

    a_cmd: np.ndarray
    request: np.ndarray
    emergency: np.ndarray
    changed: np.ndarray


def _active(c, t_s: float) -> bool:
    return c.from_s <= t_s + 1e-9 and t_s < c.until_s - 1e-9


def block_arrays(bs, n: int, length_m: np.ndarray, eb_decel: np.ndarray, direction: np.ndarray) -> BlockArrays:
    """The arrays of a :class:`BlockSystem` already bound to its ``n`` trains (its state arrays, not copies)."""
    from railnet.signalling.blocks import SpeedRestriction

    A = bs._all
    reds = A["reds"]
    es = [(c, m) for c, m in bs._emg_masks]
    srs = [c for c in bs.constraints if isinstance(c, SpeedRestriction)]
    sr_idx = [k for k, c in enumerate(bs.constraints) if isinstance(c, SpeedRestriction)]
    on = set(bs._tsr_key or ())
    return BlockArrays(
        A["b_off"], A["tc_off"], A["sec_off"], A["dir"], A["track"], A["u_end"], A["overlap"], A["sighting"],
        A["boards"], A["l3"], A["virtual"], A["tc"], A["tc_ends"], A["blk_of_tc"], A["sec_lo"], A["sec_hi"],
        A["sec_sys"], A["held0"],
        np.array([k for k, _ in reds], dtype=np.int64), np.array([c.from_s for _, c in reds], dtype=float),
        np.array([c.until_s for _, c in reds], dtype=float),
        np.array([c.from_s for c, _ in es], dtype=float), np.array([c.until_s for c, _ in es], dtype=float),
        np.array([np.nan if c.location_m is None else c.location_m for c, _ in es], dtype=float),
        np.array([m for _, m in es], dtype=np.bool_).reshape(len(es), n),
        np.array([c.from_s for c in srs], dtype=float), np.array([c.until_s for c in srs], dtype=float),
        np.array([k in on for k in sr_idx], dtype=np.bool_),
        float(bs.mb.margin_m), bs.mb.wall == "soft", bs._track_code, length_m, eb_decel, direction,
        bs._last_board_a, bs._passed_a, bs._spad_a, bs._entry_lay, bs._entry_own, bs._entry_held,
        bs._aspects_all)


def empty_block_arrays(n: int) -> BlockArrays:
    """Block arrays of a line without blocks (every array empty, of the right type)."""
    f, i, b = np.zeros(0), np.zeros(0, np.int64), np.zeros(0, np.bool_)
    return BlockArrays(np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros(1, np.int64), i, i, f, f, f, f, b,
                       b, f, f, i, f, f, i, b, i, f, f, f, f, f, np.zeros((0, n), np.bool_), f, f, b, 0.0, False,
                       np.zeros(n, np.int64), np.zeros(n), np.ones(n), np.zeros(n, np.int64), i, i, b, i, i, b, i)


def sup_arrays(sp) -> SupArrays:
    """The arrays of a :class:`Supervisor` (its state arrays, not copies)."""
    c = sp.cfg
    return SupArrays(sp._stops, sp._n_stops, sp._mb, sp._mv, sp._fixed, sp._sx, sp._sv, sp._stab, sp._sd, sp._svg,
                     sp._snv, sp._eoa_d, sp._eoa_v, sp._eoa_nv, sp._eoa_rel, sp._eoa_key, sp._stop_d, sp._stop_v,
                     sp._stop_nv, sp._stop_rel, sp._stop_key, sp._tsm_kind, sp._tsm_x, sp._sbc, sp.trip,
                     sp.intervention, sp.zone, sp.status, sp._tkey, sp._store_key, sp._store_d, sp._store_v,
                     sp._store_nv, sp._store_rel, int(sp._store_n), bool(c.supervise_stops), bool(c.eoa_trip),
                     float(c.trip_tolerance_m), c.eb_release == "permitted")


def drv_arrays(d) -> DrvArrays:
    """The arrays of a :class:`DriverModel` (its state arrays, not copies)."""
    return DrvArrays(d.reaction_s, d.late, d.decel, d.margin, d.stop_margin, d.release_margin, d.ramp, d.cue_since,
                     d.sb_t, d.sb_perm, d.engaged, d.alert)


def state_arrays(B: BlockArrays, S: SupArrays, D: DrvArrays) -> tuple:
    """What :func:`signal_step` writes besides caches, grouped by type (float, int, bool 1-D): a rollback
    restores these."""
    return ((S.tsm_x, D.cue_since, D.sb_t, D.sb_perm),
            (B.last_board, B.passed, B.entry_lay, B.entry_own, B.aspects, S.tsm_kind, S.intervention, S.zone,
             S.status),
            (B.spad, B.entry_held, S.trip, D.engaged, D.alert))


@njit(cache=True, error_model="numpy")
def _ambiguous(x):  # pragma: no cover - compiled
    """``x`` rounded to the mm could differ between numpy (scale, rint) and Python (exact decimal) rounding."""
    if not np.isfinite(x):
        return False
    y = x * 1000.0
    f = y - np.floor(y)
    return abs(f - 0.5) < 1e-6


@njit(cache=True, error_model="numpy")
def _lookup(S, tk, e, sv):  # pragma: no cover - compiled
    for k in range(S.store_n):
        q = S.store_key[k]
        if q[0] == tk and q[1] == e and q[2] == sv:
            return k
    return -1


@njit(cache=True, error_model="numpy")
def signal_step(t_s, s, v, head, present, on_track, nxt, a_mis, dt, has_blocks, B, S, D, out, bev, sev, spos,
                want, auth_eoa, auth_svl):  # pragma: no cover - compiled
    """The signalling of every train for the step starting at ``t_s`` (see the module docstring) into ``out``.

    ``s``/``v``/``head``: running position [m], speed [m/s], front chainage [m]; ``present``: trains driven
    (supervised), ``on_track``: every train occupying track; ``nxt``: next stop index; ``a_mis``: the mission's
    acceleration command [m/s2]; ``auth_eoa``/``auth_svl``: an interlocking's EOA and SvL [m] (inf: none), as
    :meth:`SignallingControl.apply` takes them from its ``authority``. Events go to ``bev``/``sev`` at ``spos``.
    Returns ``X_NONE`` or why Python is needed; with ``X_TABLE``, ``want`` holds (1, EOA, SvL) for every train
    whose EOA table the Python step would ask the supervisor for (0 elsewhere), in the train order it would:
    :func:`build_tables`."""
    n = s.shape[0]
    eoa = np.full(n, np.inf)
    svl = np.full(n, np.inf)
    etcs = np.ones(n, np.bool_)
    emergency = np.zeros(n, np.bool_)
    info = np.full(n, np.nan)
    if has_blocks:
        for k in range(B.sr_from.shape[0]):
            if (B.sr_from[k] <= t_s + 1e-9 and t_s < B.sr_until[k] - 1e-9) != B.sr_on[k]:
                return X_TSR
        held = B.held0.copy()
        for q in range(B.red_k.shape[0]):
            if B.red_from[q] <= t_s + 1e-9 and t_s < B.red_until[q] - 1e-9:
                held[B.red_k[q]] = True
        (e_a, sv_a, info, system, emergency, _ni, _nl, _na, spad_new, aspects, _hu) = _block_step(
            B.b_off, B.tc_off, B.sec_off, B.lay_dir, B.lay_track, B.u_end, B.overlap, B.sighting, B.boards, B.l3,
            B.tc, B.tc_ends, B.blk_of_tc, B.sec_lo, B.sec_hi, B.sec_sys, held, B.margin, B.soft, B.track_code,
            on_track, B.direction, head, B.length_m, v, B.eb_decel, B.last_board, B.passed, B.spad, B.entry_lay,
            B.entry_own, B.entry_held)
        p = spos[0]
        prev = B.aspects
        for k in range(aspects.shape[0]):
            if prev[k] != aspects[k] and not B.virtual[k]:
                r = bev[p]
                r[0], r[1], r[2], r[3], r[4] = t_s, BEV_ASPECT, k, prev[k], aspects[k]
                p += 1
            prev[k] = aspects[k]
        for i in range(n):
            if spad_new[i]:
                r = bev[p]
                r[0], r[1], r[2], r[3], r[4] = t_s, BEV_SPAD, i, spad_new[i] - 1, B.last_board[i] - 1
                p += 1
        spos[0] = p
        for c in range(B.es_from.shape[0]):
            if not (B.es_from[c] <= t_s + 1e-9 and t_s < B.es_until[c] - 1e-9):
                continue
            loc = B.es_loc[c]
            for i in range(n):
                if not (on_track[i] and B.es_mask[c, i]):
                    continue
                if loc != loc:
                    emergency[i] = True
                else:
                    dist = B.direction[i] * (loc - head[i])
                    if dist < 0:
                        emergency[i] = True
                    else:
                        e_a[i] = _fmin(e_a[i], dist)
                        sv_a[i] = _fmin(sv_a[i], dist)
        for i in range(n):
            etcs[i] = system[i] != CONVENTIONAL
            if present[i]:
                eoa[i] = s[i] + e_a[i]
                svl[i] = s[i] + sv_a[i]
    for i in range(n):  # red start signals of an interlocking's routes not yet set
        if present[i]:
            eoa[i] = _fmin(eoa[i], auth_eoa[i])
            svl[i] = _fmin(svl[i], auth_svl[i])
    # supervision (Supervisor.update)
    act = np.empty(n, np.bool_)
    emg = np.empty(n, np.bool_)
    svm = np.empty(n)
    for i in range(n):
        act[i] = etcs[i] and present[i]
        emg[i] = emergency[i] and present[i]
        svm[i] = _fmax(svl[i], eoa[i])
    need = _changed_eoa(s, eoa, svm, act, S.eoa_key)
    missing = False
    for i in range(n):
        want[i, 0] = 0.0
        if not need[i]:
            continue
        if _ambiguous(eoa[i]) or _ambiguous(svm[i]):
            return X_ROUNDING
        er, sr = np.round(eoa[i], 3), np.round(svm[i], 3)
        k = _lookup(S, S.tkey[i], er, sr)
        want[i, 0], want[i, 1], want[i, 2] = 1.0, eoa[i], svm[i]  # the table, as the Python step asks for it
        if k < 0:
            missing = True
        if missing:
            continue
        S.eoa_d[i] = S.store_d[k]
        S.eoa_v[i] = S.store_v[k]
        S.eoa_nv[i] = S.store_nv[k]
        S.eoa_rel[i] = S.store_rel[k]
        S.eoa_key[i, 0] = er
        S.eoa_key[i, 1] = sr
    if missing:
        return X_TABLE
    if S.supervise_stops:
        for i in range(n):
            if act[i] and nxt[i] < S.n_stops[i] and nxt[i] != S.stop_key[i]:
                return X_STOP
    old = S.intervention
    lim, zone, new, status, reason, trip_ev, changed = _supervision_step(
        s, v, eoa, nxt, act, emg, S.supervise_stops, S.stops, S.n_stops, dt, S.mb, S.mv, S.fixed, S.sx, S.sv,
        S.stab, S.sd, S.svg, S.snv, S.eoa_d, S.eoa_v, S.eoa_nv, S.eoa_rel, S.stop_d, S.stop_v, S.stop_nv,
        S.stop_rel, S.tsm_kind, S.tsm_x, S.sbc, S.eoa_trip, S.trip_tol, S.eb_permitted, S.trip, old, S.zone,
        S.status)
    if changed:
        spos[1] = _sup_events(t_s, head, v, old, new, reason, trip_ev, S.zone, zone, S.status, status, sev,
                              spos[1])
    # driver (DriverModel.command) and interventions (brake_commands)
    perm = lim[:, 4].copy()
    perm_a = lim[:, 6].copy()
    a_drv = np.empty(n)
    lim_out = np.empty(n)
    _drive(t_s, s, v, a_mis, max(dt, 1e-6), act, perm, perm_a, status, new, eoa, info, D.reaction, D.late, D.decel,
           D.margin, D.stop_margin, D.release_margin, D.ramp, D.cue_since, D.sb_t, D.sb_perm, D.engaged, D.alert, a_drv,
           lim_out)
    for i in range(n):
        S.intervention[i] = new[i]
        S.zone[i] = zone[i]
        S.status[i] = status[i]
        sb = new[i] == SERVICE_BRAKE
        eb = new[i] == EMERGENCY_BRAKE
        a = -np.inf if (sb or eb) else a_drv[i]
        out.a_cmd[i] = a
        out.request[i] = SERVICE_BRAKE_REQUEST if sb else np.nan
        out.emergency[i] = eb
        out.changed[i] = present[i] and (a < a_mis[i] - 1e-9 or sb or eb)
    return X_NONE


@njit(cache=True, error_model="numpy", inline="always")
def _fmin(x, y):  # pragma: no cover - compiled
    """``np.minimum`` of two floats (NaN propagates)."""
    return x if (x < y or x != x) else y


@njit(cache=True, error_model="numpy", inline="always")
def _fmax(x, y):  # pragma: no cover - compiled
    """``np.maximum`` of two floats (NaN propagates)."""
    return x if (x > y or x != x) else y


@njit(cache=True, error_model="numpy")
def _sup_events(t_s, pos, v, old, new, reason, trip_ev, zone_old, zone, status_old, status, sev, p
                ):  # pragma: no cover - compiled
    """The records :meth:`Supervisor._emit_changes` would write, in its order."""
    n = pos.shape[0]
    for i in range(n):
        if trip_ev[i]:
            p = _sev(sev, p, t_s, SEV_TRIP, i, pos[i], v[i], 0, 0, 0, 0)
    for i in range(n):
        if new[i] != old[i]:
            if new[i] == NO_BRAKE:
                p = _sev(sev, p, t_s, SEV_RELEASE, i, pos[i], v[i], old[i], 0, 0, 0)
            else:
                p = _sev(sev, p, t_s, SEV_INTERVENTION, i, pos[i], v[i], new[i], reason[i], zone[i], 0)
    for i in range(n):
        if zone[i] != zone_old[i]:
            p = _sev(sev, p, t_s, SEV_ZONE, i, pos[i], v[i], zone_old[i], zone[i], 0, 0)
        if status[i] != status_old[i]:
            p = _sev(sev, p, t_s, SEV_STATUS, i, pos[i], v[i], status_old[i], status[i], zone[i], new[i])
    return p


@njit(cache=True, error_model="numpy", inline="always")
def _sev(sev, p, t, kind, i, x, v, a, b, c, d):  # pragma: no cover - compiled
    r = sev[p]
    r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8] = t, kind, i, x, v, a, b, c, d
    return p + 1


def build_tables(sp, want: np.ndarray) -> None:
    """Build the EOA tables :func:`signal_step` found missing, as the Python step's supervision would (same
    trains, same order, same values), so that the table cache and its store hold what they would then hold."""
    for i in np.flatnonzero(want[:, 0]):
        sp.table(int(i), "eoa_svl", float(want[i, 1]), 0.0, float(want[i, 2]))


def log_supervision_events(sp, buf: np.ndarray) -> None:
    """Append the records of ``buf`` to ``sp.events`` as :meth:`Supervisor._emit_changes` writes them."""
    from railnet.signalling.supervision import _R_EBI, _R_EOA, _R_ESTOP, _R_SBI

    for t, kind, i, pos, v, a, b, c, d in buf.tolist():
        i, a, b, c, d = int(i), int(a), int(b), int(c), int(d)
        if kind == SEV_TRIP:
            sp._emit(t, i, "trip", pos, v, "EOA", "front passed the end of authority")
        elif kind == SEV_RELEASE:
            sp._emit(t, i, "release", pos, v, "emergency_brake" if a == EMERGENCY_BRAKE else "service_brake",
                     "intervention revoked")
        elif kind == SEV_INTERVENTION:
            txt = {_R_ESTOP: "emergency stop", _R_EOA: "EOA", _R_EBI: sp._curve(c, "EBI"),
                   _R_SBI: sp._curve(c, "SBI")}.get(b, "-")
            sp._emit(t, i, "emergency_brake" if a == EMERGENCY_BRAKE else "service_brake", pos, v, txt,
                     "intervention")
        elif kind == SEV_ZONE:
            sp._emit(t, i, "zone", pos, v, ZONE_NAMES[b], f"{ZONE_NAMES[a] if a >= 0 else '-'} -> {ZONE_NAMES[b]}")
        else:
            curve = {WARNING: "Warning", OVERSPEED: "Permitted", INDICATION: "Indication",
                     INTERVENTION: "SBI" if d == SERVICE_BRAKE else "EBI"}.get(b, "-")
            sp._emit(t, i, "status", pos, v, sp._curve(c, curve) if b != NORMAL else "-",
                     f"{STATUS_NAMES[a] if a >= 0 else '-'} -> {STATUS_NAMES[b]}")


__all__ = ["BlockArrays", "DrvArrays", "SigOut", "SupArrays", "block_arrays", "build_tables", "drv_arrays",
           "empty_block_arrays", "log_supervision_events", "signal_step", "state_arrays", "sup_arrays"]
