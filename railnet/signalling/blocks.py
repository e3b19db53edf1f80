"""Train separation: fixed blocks with track circuits and 3-aspect signals, ETCS Level 2 movement authorities to block
ends, moving block (Level 3, hard or soft wall), and dynamic constraints injected at given times.

Pure numpy, SI units. A :class:`TrackLayout` describes one track for one running direction by chainage [m]; inside it
works in the *line coordinate* ``u = direction * chainage`` (increasing in the running direction). Lines may mix
systems by section (``conventional``, ``etcs_l2``, ``etcs_l3``); the system of the section holding a train's front
decides how its authority is formed:

- **conventional**: 3-aspect block signals (red: block occupied or held; yellow: next signal red; green otherwise).
  The driver knows the aspect of the last signal passed and, within ``sighting_m``, of the next one: a yellow gives
  authority to the next signal, a green to the one after. Passing a red signal (a SPAD) trips the train (EB);
- **etcs_l2**: the RBC grants a movement authority to the start of the first unavailable block ahead (occupied, or
  its signal held at red); the SvL lies ``overlap_m`` beyond the EOA;
- **etcs_l3** (moving block): no blocks inside the section; the EOA is the tail of the train ahead minus
  ``margin_m`` (hard wall, Eq 2.3: the leader may stop dead where it is) or that point plus the leader's own braking
  distance (soft wall, Eq 2.4 read physically: S = R_d + BD_follower - BD_leader, never below the margin); the SvL is
  the EOA. Block constraints beyond the section's end still apply (its boundaries act as virtual block markers).

Occupancy is physical: every train on a track (either direction) occupies the track circuits under its extent
[tail, head]; a block is occupied when one of its track circuits is. A train whose own block is shared with a train
ahead (a start inside an occupied block) gets no authority beyond its front.

Dynamic constraints (:class:`RedSignal`, :class:`SpeedRestriction`, :class:`EmergencyStop`) are active on
``[from_s, until_s)``; an emergency stop with a location is conditional (the EOA is shortened to it for trains
before it), without one (or for trains already past it) it commands the emergency brake.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit

System = Literal["conventional", "etcs_l2", "etcs_l3"]
SYSTEMS: tuple[str, ...] = ("conventional", "etcs_l2", "etcs_l3")
CONVENTIONAL, ETCS_L2, ETCS_L3 = 0, 1, 2
RED, YELLOW, GREEN = 0, 1, 2
ASPECT_NAMES = ("red", "yellow", "green")
_STATE = ("_last_board_a", "_passed_a", "_spad_a", "_entry_lay", "_entry_own", "_entry_held")
_NONE = np.iinfo(np.int64).max  # "not seen yet" in the per-train state arrays


class BlockError(ValueError):
    """Inconsistent signalling layout or constraint; the message starts with the field name."""


@dataclass(frozen=True)
class Section:
    """A stretch of track [from_m, to_m) (chainage, m) under one signalling system."""

    from_m: float
    to_m: float
    system: System


@dataclass(frozen=True)
class TrackLayout:
    """Signals, track circuits and system sections of one track for one running direction (+1 / -1), chainage [m].

    ``signal_m`` are the block signals (or ETCS block markers) in increasing chainage, each protecting the block
    ahead of it in the running direction; ``track_circuit_m`` extra track-circuit joints (every signal is a joint);
    ``sections`` in increasing, non-overlapping order (gaps are conventional); the line extends over
    [start_m, end_m].
    """

    track: str
    direction: int
    signal_ids: tuple[str, ...]
    signal_m: tuple[float, ...]
    start_m: float
    end_m: float
    sections: tuple[Section, ...] = ()
    track_circuit_m: tuple[float, ...] = ()
    overlap_m: float = 50.0
    sighting_m: float = 300.0

    def __post_init__(self) -> None:
        if self.direction not in (1, -1):
            raise BlockError("direction: must be +1 (increasing chainage) or -1 (decreasing)")
        if not self.end_m > self.start_m:
            raise BlockError("end_m: must be > start_m")
        if len(self.signal_ids) != len(self.signal_m):
            raise BlockError("signal_ids: one id per signal is required")
        if len(set(self.signal_ids)) != len(self.signal_ids):
            raise BlockError("signal_ids: signal ids must be unique")
        for k in range(1, len(self.signal_m)):
            if self.signal_m[k] <= self.signal_m[k - 1]:
                raise BlockError(f"signal_m[{k}]: signals out of order ({self.signal_m[k]} m follows "
                                 f"{self.signal_m[k - 1]} m)")
        for k, x in enumerate(self.signal_m):
            if not self.start_m <= x <= self.end_m:
                raise BlockError(f"signal_m[{k}]: must lie within the line [{self.start_m}, {self.end_m}] m")
        for k in range(1, len(self.track_circuit_m)):
            if self.track_circuit_m[k] <= self.track_circuit_m[k - 1]:
                raise BlockError(f"track_circuit_m[{k}]: track-circuit joints out of order")
        for k, sec in enumerate(self.sections):
            if sec.system not in SYSTEMS:
                raise BlockError(f"sections[{k}].system: must be one of {', '.join(SYSTEMS)}")
            if not sec.to_m > sec.from_m:
                raise BlockError(f"sections[{k}].to_m: must be > from_m ({sec.from_m} m)")
            if k and sec.from_m < self.sections[k - 1].to_m - 1e-9:
                raise BlockError(f"sections[{k}].from_m: sections out of order or overlapping ({sec.from_m} m "
                                 f"before the end of the previous section at {self.sections[k - 1].to_m} m)")
        if self.overlap_m < 0 or self.sighting_m < 0:
            raise BlockError("overlap_m: overlap_m and sighting_m must be >= 0")

    @property
    def key(self) -> tuple[str, int]:
        return (self.track, self.direction)


@dataclass(frozen=True)
class MovingBlock:
    """Moving-block (ETCS L3) options: ``wall`` hard | soft, fixed ``margin_m`` [m] behind the leader's tail."""

    wall: Literal["hard", "soft"] = "hard"
    margin_m: float = 50.0

    def __post_init__(self) -> None:
        if self.margin_m < 0:
            raise BlockError("moving_block.margin_m: must be >= 0")


@dataclass(frozen=True)
class RedSignal:
    """Signal ``signal_id`` held at red on [from_s, until_s) [s]."""

    signal_id: str
    from_s: float
    until_s: float = np.inf


@dataclass(frozen=True)
class SpeedRestriction:
    """Temporary speed restriction (slowdown) of ``speed_mps`` on track ``track`` over [from_m, to_m) chainage,
    active on [from_s, until_s); ``direction`` None applies to both running directions."""

    track: str
    from_m: float
    to_m: float
    speed_mps: float
    from_s: float
    until_s: float = np.inf
    direction: int | None = None

    def __post_init__(self) -> None:
        if not self.to_m > self.from_m:
            raise BlockError("speed_restriction.to_m: must be > from_m")
        if self.speed_mps <= 0:
            raise BlockError("speed_restriction.speed: must be > 0")


@dataclass(frozen=True)
class EmergencyStop:
    """ETCS emergency stop on [from_s, until_s): conditional at ``location_m`` (chainage) when given, else
    unconditional; for trains ``train_ids`` (None: all) on ``track`` (None: every track)."""

    from_s: float
    until_s: float = np.inf
    track: str | None = None
    location_m: float | None = None
    train_ids: tuple[str, ...] | None = None


Constraint = RedSignal | SpeedRestriction | EmergencyStop


def _active(c: Constraint, t_s: float) -> bool:
    return c.from_s <= t_s + 1e-9 and t_s < c.until_s - 1e-9


@dataclass
class BlockEvent:
    """A signalling event: an aspect change (``aspect``), a SPAD (``spad``) or an emergency stop (``emergency``)."""

    t_s: float
    event: str
    subject: str      # signal id or train id
    position_m: float
    detail: str = ""


@dataclass
class BlockState:
    """Per-train output of :meth:`BlockSystem.update` (arrays over trains).

    Distances are measured from each train's front in its running direction: ``eoa_ahead_m`` / ``svl_ahead_m``
    (inf: no limit). ``head_u_m`` is the front in the line coordinate (u = direction * chainage); speed restrictions
    are (from_u, to_u, speed_mps) in that coordinate (``tsr_version`` changes whenever they do). Convert to a running
    coordinate s with s_x = s_front + (u_x - head_u_m). ``info_ahead_m`` is the distance to the next point where
    the authority can extend: the sighting point of the next signal in conventional sections, 0 under ETCS (the
    RBC can extend the authority at any moment).
    """

    eoa_ahead_m: np.ndarray
    svl_ahead_m: np.ndarray
    system: np.ndarray            # CONVENTIONAL / ETCS_L2 / ETCS_L3 at the front
    emergency: np.ndarray         # an EB is commanded (unconditional emergency stop or SPAD)
    head_u_m: np.ndarray
    next_aspect: np.ndarray       # aspect of the next signal ahead (-1: none)
    speed_restrictions: list[list[tuple[float, float, float]]] = field(default_factory=list)
    info_ahead_m: np.ndarray | None = None
    next_index: np.ndarray | None = None      # board index of the next signal in its layout (-1: none)
    next_layout: np.ndarray | None = None
    layouts: list = field(default_factory=list)
    tsr_version: int = 0

    @property
    def etcs(self) -> np.ndarray:
        """True where ETCS supervises the train (Level 2 or 3 section)."""
        return self.system != CONVENTIONAL

    @property
    def next_signal(self) -> list[str | None]:
        """Id of the next signal (or block marker) ahead of every train (None: none)."""
        if self.next_index is None or self.next_layout is None:
            return [None] * len(self.eoa_ahead_m)
        return [None if k < 0 else self.layouts[li]["ids"][k]
                for k, li in zip(self.next_index, self.next_layout, strict=True)]


def braking_distance_m(v_mps: np.ndarray | float, decel_mps2: np.ndarray | float) -> np.ndarray:
    """v^2 / (2 a) [m]."""
    v = np.asarray(v_mps, dtype=float)
    return v * v / (2.0 * np.asarray(decel_mps2, dtype=float))


def safety_distance_m(wall: Literal["hard", "soft"], v_follower_mps: np.ndarray | float,
                      v_leader_mps: np.ndarray | float, follower_decel_mps2: float, leader_decel_mps2: float,
                      reaction_s: float, margin_m: float) -> np.ndarray:
    """Minimum follower-front to leader-tail distance [m].

    Hard wall (Eq 2.3): S = R_d + BD_follower (R_d = v_f t_r, BD at the follower's maximum service deceleration).
    Soft wall (Eq 2.4 read physically): S = R_d + BD_follower - BD_leader (the leader needs its own braking distance
    to stop). Both never below ``margin_m``.
    """
    vf = np.asarray(v_follower_mps, dtype=float)
    s = vf * reaction_s + braking_distance_m(vf, follower_decel_mps2)
    if wall == "soft":
        s = s - braking_distance_m(v_leader_mps, leader_decel_mps2)
    return np.maximum(s, margin_m)


class BlockSystem:
    """Separation of the trains on a set of track layouts; call :meth:`update` once per step."""

    def __init__(self, layouts: Sequence[TrackLayout], moving_block: MovingBlock | None = None,
                 constraints: Sequence[Constraint] = ()):
        self.layouts = {lay.key: lay for lay in layouts}
        if len(self.layouts) != len(layouts):
            raise BlockError("layouts: one layout per (track, direction)")
        self.mb = moving_block or MovingBlock()
        self.constraints = list(constraints)
        self._signal_owner: dict[str, tuple[str, int]] = {}
        for lay in layouts:
            for sid in lay.signal_ids:
                if sid in self._signal_owner:
                    raise BlockError(f"signal_ids: duplicate signal id {sid!r}")
                self._signal_owner[sid] = lay.key
        for c in self.constraints:
            if isinstance(c, RedSignal) and c.signal_id not in self._signal_owner:
                raise BlockError(f"constraints: red_signal names an unknown signal {c.signal_id!r}")
            if not c.until_s > c.from_s:
                raise BlockError("constraints: until_s must be > from_s")
        self._prep = {k: self._prepare(lay) for k, lay in self.layouts.items()}
        self._spad: dict[str, bool] = {}
        self._events: list[BlockEvent] = []
        # records of the compiled loop (and the events after them), turned into events when they are read
        self._raw: list[tuple[np.ndarray, list[str]] | list[BlockEvent]] = []
        self._prep_list = list(self._prep.values())
        self._aspects_all: np.ndarray | None = None
        for key, P in self._prep.items():
            P["reds"] = [(P["index"][c.signal_id], c) for c in self.constraints
                         if isinstance(c, RedSignal) and self._signal_owner[c.signal_id] == key
                         and c.signal_id in P["index"]]
        self._all = self._concat()
        self._tsr_key: tuple | None = None
        self._tsr_cache: list[list[tuple[float, float, float]]] = []
        self._tsr_version = 0
        self._ids_ref = None
        self._track_ref = None
        self._ids_list: list = []
        self._track_list: list = []
        self._row: dict[str, int] = {}
        self._passed_a = np.zeros(0, dtype=np.int64)

    @property
    def events(self) -> list[BlockEvent]:
        """Aspect changes, SPADs and emergency stops so far, in the order they happened."""
        if self._raw:
            self._materialize()
        return self._events

    def add_records(self, buf: np.ndarray, ids: Sequence[str]) -> None:
        """Aspect-change and SPAD records of the compiled loop (railnet.signalling.compiled: rows t_s, kind,
        a, b, c) for trains ``ids``; they become :class:`BlockEvent` s when :attr:`events` is read."""
        self._raw.append((buf.copy(), list(ids)))

    def _add(self, events: list[BlockEvent]) -> None:
        """Events of :meth:`update`, after any pending records."""
        if self._raw:
            self._raw.append(events)
        else:
            self._events.extend(events)

    def _materialize(self) -> None:
        """The pending records as :class:`BlockEvent` s, as :meth:`update` writes them."""
        names, where = [], []
        for p in self._prep_list:
            names += list(p["ids"])
            where += [float(p["dir"] * u) for u in p["boards"]]
        text = [[f"{a} -> {b}" for b in ASPECT_NAMES] for a in ASPECT_NAMES]
        P, ev = self._prep_list, self._events
        raw, self._raw = self._raw, []
        for item in raw:
            if isinstance(item, list):
                ev.extend(item)
                continue
            buf, ids = item
            for t, kind, a, b, c in buf.tolist():
                if kind == 0.0:  # aspect: board index (all layouts), old, new
                    k = int(a)
                    ev.append(BlockEvent(t, "aspect", names[k], where[k], text[int(b)][int(c)]))
                else:  # SPAD: train, layout, board index in the layout
                    p, k = P[int(b)], int(c)
                    ev.append(BlockEvent(t, "spad", str(ids[int(a)]), float(p["dir"] * p["boards"][k]),
                                         f"passed signal {p['ids'][k]} at red"))

    # ---- layout preparation -----------------------------------------------------------------------------------------
    @staticmethod
    def _prepare(lay: TrackLayout) -> dict:
        d = lay.direction
        sec_lo = np.array([min(d * s.from_m, d * s.to_m) for s in lay.sections])
        sec_hi = np.array([max(d * s.from_m, d * s.to_m) for s in lay.sections])
        sec_sys = np.array([SYSTEMS.index(s.system) for s in lay.sections], dtype=int)
        order = np.argsort(sec_lo) if len(sec_lo) else np.zeros(0, dtype=int)
        sec_lo, sec_hi, sec_sys = sec_lo[order], sec_hi[order], sec_sys[order]
        u_start, u_end = sorted((d * lay.start_m, d * lay.end_m))

        def system_at(u: float) -> int:
            k = int(np.searchsorted(sec_lo, u, side="right")) - 1
            return int(sec_sys[k]) if 0 <= k < len(sec_lo) and u < sec_hi[k] else CONVENTIONAL

        boards, ids, virtual = [], [], []
        for sid, x in zip(lay.signal_ids, lay.signal_m, strict=True):
            u = d * x
            if system_at(u) != ETCS_L3:
                boards.append(u)
                ids.append(sid)
                virtual.append(False)
        for lo, hi, sy in zip(sec_lo, sec_hi, sec_sys, strict=True):
            if sy == ETCS_L3:
                for u in (lo, hi):
                    if u_start < u < u_end and not np.any(np.isclose(boards, u)):
                        boards.append(u)
                        ids.append(f"{lay.track}:{'+' if d > 0 else '-'}:L3@{d * u:.1f}")
                        virtual.append(True)
        if system_at(u_start) != ETCS_L3 and not (boards and min(boards) <= u_start + 1e-6):
            # the track before the first signal (a terminus throat, the first platform) is a block of its own,
            # protected by an origin signal at the line's start: a train standing there occupies it, so a second
            # train can neither start into it nor be given authority through it
            boards.append(u_start)
            ids.append(f"{lay.track}:{'+' if d > 0 else '-'}:origin")
            virtual.append(True)
        order = np.argsort(boards) if boards else np.zeros(0, dtype=int)
        boards_u = np.asarray(boards, dtype=float)[order]
        ids = [ids[k] for k in order]
        virtual_a = np.asarray(virtual, dtype=bool)[order]
        ends = np.concatenate([boards_u[1:], [u_end]]) if len(boards_u) else np.zeros(0)
        l3_block = np.array([system_at(0.5 * (a + b)) == ETCS_L3 for a, b in zip(boards_u, ends, strict=True)],
                            dtype=bool)
        tc = np.unique(np.concatenate([boards_u, d * np.asarray(lay.track_circuit_m, dtype=float)]))
        nb = len(boards_u)
        # track circuits before the first board belong to no block (-1)
        blk_of_tc = (np.clip(np.searchsorted(boards_u, tc, side="right") - 1, 0, max(nb - 1, 0)) if nb
                     else np.zeros(len(tc), dtype=np.int64))
        blk_of_tc = np.where(tc < (boards_u[0] if nb else np.inf), -1, blk_of_tc).astype(np.int64)
        return dict(boards=boards_u, ends=ends, ids=ids, virtual=virtual_a, l3=l3_block, tc=tc,
                    tc_ends=np.concatenate([tc[1:], [u_end]]), blk_of_tc=blk_of_tc,
                    sec_lo=sec_lo.astype(float), sec_hi=sec_hi.astype(float), sec_sys=sec_sys.astype(np.int64),
                    held0=np.zeros(nb, dtype=np.bool_), dir=d,
                    system_at=system_at, u_start=u_start, u_end=float(u_end),
                    index={sid: k for k, sid in enumerate(ids)})

    def _concat(self) -> dict:
        """Every layout's arrays end to end (offsets per layout) for the single compiled call of a step."""
        P = self._prep_list
        keys = list(self._prep)
        off = lambda name: np.concatenate([[0], np.cumsum([len(p[name]) for p in P])]).astype(np.int64)  # noqa: E731
        cat = lambda name, dt: (np.concatenate([p[name] for p in P]).astype(dt) if P  # noqa: E731
                                else np.zeros(0, dtype=dt))
        b_off = off("boards")
        reds = [(int(b_off[li]) + k_b, c) for li, p in enumerate(P) for k_b, c in p["reds"]]
        return dict(b_off=b_off, tc_off=off("tc"), sec_off=off("sec_lo"),
                    dir=np.array([p["dir"] for p in P], dtype=np.int64),
                    track=np.array([sorted({k[0] for k in keys}).index(k[0]) for k in keys], dtype=np.int64),
                    u_end=np.array([p["u_end"] for p in P], dtype=float),
                    overlap=np.array([self.layouts[k].overlap_m for k in keys], dtype=float),
                    sighting=np.array([self.layouts[k].sighting_m for k in keys], dtype=float),
                    boards=cat("boards", float), l3=cat("l3", np.bool_), virtual=cat("virtual", np.bool_),
                    tc=cat("tc", float), tc_ends=cat("tc_ends", float), blk_of_tc=cat("blk_of_tc", np.int64),
                    sec_lo=cat("sec_lo", float), sec_hi=cat("sec_hi", float), sec_sys=cat("sec_sys", np.int64),
                    held0=np.zeros(int(b_off[-1]), dtype=np.bool_), reds=reds)

    # ---- one update -------------------------------------------------------------------------------------------------
    def _bind(self, ids: Sequence[str], track: Sequence[str]) -> None:
        """Per-train index arrays for a list of trains (kept while the same trains are passed); the state of a
        train already known carries over."""
        old = {tid: k for tid, k in self._row.items()}
        state = [getattr(self, a, None) for a in _STATE]
        self._ids_ref, self._track_ref = ids, track
        self._ids_list, self._track_list = list(ids), list(track)
        n = len(ids)
        self._row = {str(t): k for k, t in enumerate(ids)}
        keys = list(self._prep)
        names = sorted({k[0] for k in keys})
        self._track_code = np.array([names.index(str(tr)) if str(tr) in names else -1 for tr in track], dtype=np.int64)
        self._track_names = np.array([str(tr) for tr in track], dtype=object)
        self._last_board_a = np.full(n, _NONE, dtype=np.int64)
        self._passed_a = np.full(n, GREEN, dtype=np.int64)
        self._spad_a = np.zeros(n, dtype=np.bool_)
        self._entry_lay = np.full(n, -1, dtype=np.int64)
        self._entry_own = np.full(n, _NONE, dtype=np.int64)
        self._entry_held = np.zeros(n, dtype=np.bool_)
        for tid, k_new in self._row.items():
            k_old = old.get(tid)
            if k_old is not None and state[0] is not None:
                for a, arr in zip(_STATE, state, strict=True):
                    getattr(self, a)[k_new] = arr[k_old]
            elif tid in self._spad:  # a reset/SPAD set before the first update
                self._spad_a[k_new] = self._spad[tid]
        self._emg_masks = []
        for c in self.constraints:
            if isinstance(c, EmergencyStop):
                tr_ok = np.ones(n, dtype=bool) if c.track is None else self._track_names == c.track
                id_ok = (np.ones(n, dtype=bool) if c.train_ids is None
                         else np.array([str(t) in c.train_ids for t in ids], dtype=bool))
                self._emg_masks.append((c, tr_ok & id_ok))
        self._tsr_key = None

    def update(self, t_s: float, ids: Sequence[str], track: Sequence[str], direction: np.ndarray,
               head_m: np.ndarray, length_m: np.ndarray, v_mps: np.ndarray,
               brake_decel_mps2: np.ndarray | None = None, present: np.ndarray | None = None) -> BlockState:
        """Authorities and constraints for N trains at ``t_s`` [s].

        ``head_m`` front chainage [m]; ``direction`` +1/-1; ``length_m`` [m]; ``v_mps`` [m/s];
        ``brake_decel_mps2``: the deceleration a leader is sure to reach (soft wall; default 1 m/s2);
        ``present``: trains on the network (absent ones neither occupy nor get authorities).
        Per layout one compiled call covers every train (no per-train Python loop).
        """
        n = len(ids)
        if ids is not self._ids_ref or track is not self._track_ref:
            if list(ids) == self._ids_list and list(track) == self._track_list:
                self._ids_ref, self._track_ref = ids, track
            else:
                self._bind(ids, track)
        direction = np.asarray(direction, dtype=np.int64)
        head_m = np.asarray(head_m, dtype=float)
        length_m = np.asarray(length_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        dec = np.ones(n) if brake_decel_mps2 is None else np.asarray(brake_decel_mps2, dtype=float)
        pres = np.ones(n, dtype=bool) if present is None else np.asarray(present, dtype=bool)
        A = self._all
        held = A["held0"].copy()
        for k_b, c in A["reds"]:
            if _active(c, t_s):
                held[k_b] = True
        (eoa, svl, info, system, emergency, next_idx, next_lay, next_asp, spad_new, aspects, head_u) = _block_step(
            A["b_off"], A["tc_off"], A["sec_off"], A["dir"], A["track"], A["u_end"], A["overlap"], A["sighting"],
            A["boards"], A["l3"], A["tc"], A["tc_ends"], A["blk_of_tc"], A["sec_lo"], A["sec_hi"], A["sec_sys"], held,
            self.mb.margin_m, self.mb.wall == "soft", self._track_code, pres, direction, head_m, length_m, v, dec,
            self._last_board_a, self._passed_a, self._spad_a, self._entry_lay, self._entry_own, self._entry_held)
        prev = self._aspects_all
        new_ev: list[BlockEvent] = []
        if prev is not None:
            for k in np.flatnonzero((prev != aspects) & ~A["virtual"]):  # events only
                li = int(np.searchsorted(A["b_off"], k, side="right")) - 1
                P, kl = self._prep_list[li], k - A["b_off"][li]
                new_ev.append(BlockEvent(float(t_s), "aspect", P["ids"][kl], float(P["dir"] * P["boards"][kl]),
                                         f"{ASPECT_NAMES[prev[k]]} -> {ASPECT_NAMES[aspects[k]]}"))
        self._aspects_all = aspects
        for i in np.flatnonzero(spad_new):  # events only
            P = self._prep_list[spad_new[i] - 1]
            k = int(self._last_board_a[i]) - 1
            new_ev.append(BlockEvent(float(t_s), "spad", str(ids[i]), float(P["dir"] * P["boards"][k]),
                                     f"passed signal {P['ids'][k]} at red"))
        if new_ev:
            self._add(new_ev)
        # emergency stops
        for c, mask in self._emg_masks:
            if not _active(c, t_s):
                continue
            m = pres & mask
            if c.location_m is None:
                emergency |= m
            else:
                dist = direction * (c.location_m - head_m)
                emergency |= m & (dist < 0)
                before = m & (dist >= 0)
                eoa = np.where(before, np.minimum(eoa, dist), eoa)
                svl = np.where(before, np.minimum(svl, dist), svl)
        srs = self._restrictions(t_s, track, direction, n)
        return BlockState(eoa, svl, system, emergency, head_u, next_asp, srs, info, next_idx, next_lay,
                          self._prep_list, self._tsr_version)

    @staticmethod
    def _aspect(unavailable: np.ndarray) -> np.ndarray:
        red = unavailable
        nxt_red = np.concatenate([red[1:], [False]])
        return np.where(red, RED, np.where(nxt_red, YELLOW, GREEN))

    def clear_spad(self, train_id: str) -> None:
        """Reset a train's SPAD trip (after its standstill, when the driver is authorised to restart)."""
        self._spad[str(train_id)] = False
        row = getattr(self, "_row", {}).get(str(train_id))
        if row is not None:
            self._spad_a[row] = False

    def _restrictions(self, t_s: float, track: Sequence[str], direction: np.ndarray, n: int
                      ) -> list[list[tuple[float, float, float]]]:
        """Active TSRs per train, rebuilt only when the set of active restrictions changes."""
        key = tuple(k for k, c in enumerate(self.constraints) if isinstance(c, SpeedRestriction) and _active(c, t_s))
        if key == self._tsr_key and len(self._tsr_cache) == n:
            return self._tsr_cache
        out: list[list[tuple[float, float, float]]] = [[] for _ in range(n)]
        for k in key:
            c = self.constraints[k]
            for i in np.flatnonzero(self._track_names == c.track):
                d = int(direction[i])
                if c.direction is None or c.direction == d:
                    a, b = sorted((d * c.from_m, d * c.to_m))
                    out[i].append((a, b, c.speed_mps))
        self._tsr_key, self._tsr_cache = key, out
        self._tsr_version += 1
        return out

    def aspects(self, track: str, direction: int) -> dict[str, str]:
        """Current aspect of every (non-virtual) signal of a layout, by id."""
        P = self._prep[(track, direction)]
        if self._aspects_all is None:
            return {}
        li = list(self._prep).index((track, direction))
        a = self._aspects_all[self._all["b_off"][li]:self._all["b_off"][li + 1]]
        return {sid: ASPECT_NAMES[a[k]] for k, sid in enumerate(P["ids"]) if not P["virtual"][k]}

    def prepared(self, track: str, direction: int) -> dict | None:
        """The prepared arrays of the layout of (track, direction) in the line coordinate u = direction * chainage
        (``boards``, ``ends``, ``l3``, ``system_at``, ``u_end``, ...), or None when the track has none."""
        return self._prep.get((track, direction))

    def signal_location(self, signal_id: str) -> tuple[str, int, float]:
        """(track, direction, chainage [m]) of a signal."""
        key = self._signal_owner[signal_id]
        lay = self.layouts[key]
        return lay.track, lay.direction, float(lay.signal_m[lay.signal_ids.index(signal_id)])


@njit(cache=True, error_model="numpy")
def _block_step(b_off, tc_off, sec_off, lay_dir, lay_track, lay_uend, lay_overlap, lay_sighting, boards, l3, tc,
                tc_ends, blk_of_tc, sec_lo, sec_hi, sec_sys, held, margin, soft, track_code, pres, direction, head_m,
                length_m, v, dec, last_board, passed, spad, entry_lay, entry_own,
                entry_held):  # pragma: no cover - compiled
    """Every layout of one step (see :func:`_layout_step`); returns the per-train outputs and all aspects."""
    n = head_m.shape[0]
    eoa = np.full(n, np.inf)
    svl = np.full(n, np.inf)
    info = np.zeros(n)
    system = np.full(n, CONVENTIONAL, dtype=np.int64)
    emergency = np.zeros(n, dtype=np.bool_)
    next_idx = np.full(n, -1, dtype=np.int64)
    next_lay = np.full(n, -1, dtype=np.int64)
    next_asp = np.full(n, -1, dtype=np.int64)
    spad_new = np.zeros(n, dtype=np.int64)  # layout index + 1 of a new SPAD
    aspects = np.empty(boards.shape[0], dtype=np.int64)
    head_u = direction * head_m
    lo_m = np.where(direction > 0, head_m - length_m, head_m)
    hi_m = np.where(direction > 0, head_m, head_m + length_m)
    for li in range(lay_dir.shape[0]):
        b0, b1 = b_off[li], b_off[li + 1]
        t0, t1 = tc_off[li], tc_off[li + 1]
        s0, s1 = sec_off[li], sec_off[li + 1]
        on_track = pres & (track_code == lay_track[li])
        aspects[b0:b1] = _layout_step(
            li, lay_dir[li], boards[b0:b1], l3[b0:b1], tc[t0:t1], tc_ends[t0:t1], blk_of_tc[t0:t1], sec_lo[s0:s1],
            sec_hi[s0:s1], sec_sys[s0:s1], lay_uend[li], lay_overlap[li], lay_sighting[li], margin, soft,
            held[b0:b1], on_track, direction, head_u, lo_m, hi_m, v, dec, last_board, passed, spad, entry_lay,
            entry_own, entry_held, eoa, svl, info, system, emergency, next_idx, next_lay, next_asp, spad_new)
    return eoa, svl, info, system, emergency, next_idx, next_lay, next_asp, spad_new, aspects, head_u


@njit(cache=True, error_model="numpy")
def _system_at(sec_lo, sec_hi, sec_sys, u):  # pragma: no cover - compiled
    k = np.searchsorted(sec_lo, u, side="right") - 1
    if k >= 0 and u < sec_hi[k]:
        return sec_sys[k]
    return CONVENTIONAL


@njit(cache=True, error_model="numpy")
def _layout_step(li, d, boards, l3, tc, tc_ends, blk_of_tc, sec_lo, sec_hi, sec_sys, u_end, overlap, sighting,
                 margin, soft, held, on_track, direction, head_u, lo_m, hi_m, v, dec, last_board, passed, spad,
                 entry_lay, entry_own, entry_held, eoa, svl, info, system, emergency, next_idx, next_lay, next_asp,
                 spad_new):  # pragma: no cover - compiled
    """Occupancy, aspects and authorities of every train running on one layout; returns the aspects.

    Blocks occupied by a train: the contiguous range of track circuits its extent [tail, head] meets. Per-train
    state (last board passed, aspect passed, SPAD, block entry) is updated in place.
    """
    n = head_u.shape[0]
    nb = boards.shape[0]
    ext_lo = np.empty(n)
    b_lo = np.full(n, 1, dtype=np.int64)
    b_hi = np.full(n, 0, dtype=np.int64)
    diff = np.zeros(nb + 1, dtype=np.int64)
    m = 0
    for j in range(n):
        a, b = d * lo_m[j], d * hi_m[j]
        lo, hi = min(a, b), max(a, b)
        ext_lo[j] = lo
        if not on_track[j]:
            continue
        m += 1
        if nb == 0:
            continue
        c0 = np.searchsorted(tc_ends, lo, side="right")
        c1 = np.searchsorted(tc, hi - 1e-6, side="left") - 1
        while c0 <= c1 and blk_of_tc[c0] < 0:
            c0 += 1
        if c0 <= c1:
            b_lo[j], b_hi[j] = blk_of_tc[c0], blk_of_tc[c1]
            diff[b_lo[j]] += 1
            diff[b_hi[j] + 1] -= 1
    count = np.cumsum(diff)[:nb]
    unavailable = (count > 0) | held
    aspects = np.empty(nb, dtype=np.int64)
    next_unav = np.full(nb + 1, -1, dtype=np.int64)
    for k in range(nb - 1, -1, -1):
        if unavailable[k]:
            aspects[k] = RED
        elif k + 1 < nb and unavailable[k + 1]:
            aspects[k] = YELLOW
        else:
            aspects[k] = GREEN
        next_unav[k] = k if (unavailable[k] and not l3[k]) else next_unav[k + 1]
    # trains on the track ordered by their rear end (the nearest obstacle ahead of a front)
    idx = np.empty(m, dtype=np.int64)
    q = 0
    for j in range(n):
        if on_track[j]:
            idx[q] = j
            q += 1
    order = idx[np.argsort(ext_lo[idx], kind="mergesort")]
    sorted_lo = ext_lo[order]
    for i in range(n):
        if not on_track[i] or direction[i] != d:
            continue
        u = head_u[i]
        sy = _system_at(sec_lo, sec_hi, sec_sys, u)
        system[i] = sy
        k0 = np.searchsorted(boards, u - 1e-6, side="left")
        if k0 < nb:
            next_idx[i] = k0
            next_lay[i] = li
            next_asp[i] = aspects[k0]
        p = np.searchsorted(sorted_lo, u - 1e-6, side="right")
        while p < m and order[p] == i:
            p += 1
        j_lead = order[p] if p < m else -1
        lead_u = ext_lo[j_lead] if j_lead >= 0 else np.inf
        e_blk = np.inf
        if k0 < nb and next_unav[k0] >= 0:
            e_blk = boards[next_unav[k0]]
        own = k0 - 1
        if entry_lay[i] != li or entry_own[i] != own:
            entry_lay[i] = li
            entry_own[i] = own
            entry_held[i] = own >= 0 and held[own]
        shared = own >= 0 and not l3[own] and j_lead >= 0 and b_lo[j_lead] <= own <= b_hi[j_lead]
        entered_held = entry_held[i] and own >= 0 and not l3[own]
        lead_in_l3 = j_lead >= 0 and _system_at(sec_lo, sec_hi, sec_sys, lead_u) == ETCS_L3
        inf_i = 0.0
        if sy == ETCS_L3 or (sy == ETCS_L2 and lead_in_l3 and lead_u < e_blk):
            e_mb = lead_u - margin
            if soft and j_lead >= 0 and direction[j_lead] == d:
                e_mb += v[j_lead] * v[j_lead] / (2.0 * dec[j_lead])
            if e_mb < e_blk:
                e, sv = e_mb, e_mb
            else:
                e, sv = e_blk, e_blk + overlap
        elif sy == ETCS_L2:
            if shared or entered_held:
                e, sv = boards[own], boards[own]
            else:
                e, sv = e_blk, e_blk + overlap
        else:
            last = last_board[i]
            if last == _NONE or k0 < last:  # first sight of this train: it knows the signal behind it
                passed[i] = _seen(k0 - 1, held, count, unavailable, b_lo[i], b_hi[i]) if k0 > 0 else GREEN
                spad[i] = False
            elif k0 > last:
                asp = _seen(k0 - 1, held, count, unavailable, b_lo[i], b_hi[i])
                passed[i] = asp
                if asp == RED and not spad[i]:
                    spad[i] = True
                    spad_new[i] = li + 1
            last_board[i] = k0
            if spad[i]:
                emergency[i] = True
            if shared:
                e = boards[k0 - 1]
            elif k0 < nb and u >= boards[k0] - sighting:
                a = aspects[k0]
                e = _board(boards, k0) if a == RED else (_board(boards, k0 + 1) if a == YELLOW
                                                          else _board(boards, k0 + 2))
            else:
                a = passed[i]
                e = _board(boards, k0) if a != GREEN else _board(boards, k0 + 1)
            sv = e
            # the next sighting point ahead: where the driver may see the authority extend
            if k0 < nb and u < boards[k0] - sighting:
                inf_i = boards[k0] - sighting - u
            elif k0 + 1 < nb:
                inf_i = max(boards[k0 + 1] - sighting - u, 0.0)
            else:
                inf_i = np.inf
        if j_lead >= 0 and direction[j_lead] != d and sy != ETCS_L3:
            # a train coming the other way on this track ahead: no authority beyond the next signal (a single
            # track's automatic block does not let two trains run at each other; if both stand, it is a deadlock)
            b = boards[k0] if k0 < nb else lead_u - margin
            if b < e:
                e = b
                sv = min(sv, b + (overlap if sy == ETCS_L2 else 0.0))
        info[i] = inf_i
        eoa[i] = e - u if np.isfinite(e) else np.inf
        svl[i] = sv - u if np.isfinite(sv) else np.inf
    return aspects


@njit(cache=True, error_model="numpy")
def _board(boards, k):  # pragma: no cover - compiled
    return boards[k] if k < boards.shape[0] else np.inf


@njit(cache=True, error_model="numpy")
def _seen(k, held, count, unavailable, own_lo, own_hi):  # pragma: no cover - compiled
    """The aspect signal ``k`` showed a train: its own occupation of block ``k`` does not count."""
    mine = 1 if own_lo <= k <= own_hi else 0
    if held[k] or count[k] - mine > 0:
        return RED
    if k + 1 < held.shape[0] and unavailable[k + 1]:
        return YELLOW
    return GREEN
