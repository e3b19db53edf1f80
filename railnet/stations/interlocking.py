"""Routes and the interlocking of a station area.

A *route* runs from a start signal to the next signal ahead (or to the graph's edge: a boundary or a buffer
stop) over set switches. Its resources are the track sections beyond the start signal's section up to and
including the end signal's section, and the switch points it passes; it also asks flank switches (the switch
at the far end of a leg the route does not take) to lie away from that leg. Two routes *conflict* when they share
a resource (a shared section covers opposing moves; a shared switch point covers crossing and fouling moves) or
need a switch in different positions (flank protection included).

The interlocking locks a requested route when none of its resources is held and no switch it needs is held in
another position; it releases each resource as the train's tail clears it (partial release: a section when the
tail has left it, a switch point, with the flank protection it asked for, when the tail has passed it).
Requests are served first-come-first-served (whatever can be set is set, in request order) or in timetable
order (a request never overtakes an earlier-scheduled conflicting one, unless yielding would close a cycle of
waiting trains). A train's authority ends at the start signal of its first route not yet locked.

:class:`TrainRoutes` lays the routes along one compiled itinerary (what to request, where, when to release).
Deadlock: trains standing at red signals each waiting for a resource another of them holds (a cycle of the
waits-for graph, found with networkx) can never move again; :meth:`Interlocking.deadlock` returns such a cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from railnet.model.stationgraph import UP, StationGraph
from railnet.stations.itinerary import CompiledItinerary

FCFS, TIMETABLE = "fcfs", "timetable"


def sec_res(section: str) -> str:
    return f"section:{section}"


def sw_res(switch: str) -> str:
    return f"switch:{switch}"


def block_res(block: str) -> str:
    return f"block:{block}"


@dataclass(frozen=True)
class RouteSpec:
    """A route of the station: start and end signal (None: the graph's edge), the sections it locks in
    running order, the switch positions on it and the flank positions it asks for."""

    id: str
    start: str | None
    end: str | None
    sections: tuple[str, ...]
    switches: tuple[tuple[str, str], ...]
    flank: tuple[tuple[str, str, str], ...] = ()  # (switch, position, the route's switch it protects)
    blocks: tuple[str, ...] = ()  # block sections of the line before the graph (named by their entry signal)

    @property
    def resources(self) -> frozenset[str]:
        return frozenset([sec_res(s) for s in self.sections] + [sw_res(w) for w, _ in self.switches]
                         + [block_res(b) for b in self.blocks])

    def positions(self) -> dict[str, str]:
        return {w: p for w, p, _ in self.flank} | dict(self.switches)


def flank_positions(g: StationGraph, switches: list[tuple[str, str]]) -> list[tuple[str, str, str]]:
    """For each switch on a route, the leg it does not take: if that leg's section has no signal protecting the
    switch (a crossover or a connecting piece) and its far end is a leg of another switch, that switch must lie
    in its other position (leading away from the route's switch)."""
    out = []
    for wid, pos in switches:
        w = g.switches[wid]
        other = w.diverging if pos == "straight" else w.straight
        sec, end = other.rpartition(":")[0], other.rpartition(":")[2]
        far = f"{sec}:{'end' if end == 'start' else 'start'}"
        if g.signals_on(sec, "down" if end == "start" else UP):
            continue  # a signal on the leg protects the switch
        for w2 in g.tg.switches:
            if w2.id != wid and far in (w2.straight, w2.diverging):
                out.append((w2.id, "diverging" if far == w2.straight else "straight", wid))
    return out


def conflicts(a: RouteSpec, b: RouteSpec) -> bool:
    """Routes that must never be locked together."""
    if a.resources & b.resources:
        return True
    pa, pb = a.positions(), b.positions()
    return any(pa[w] != pb[w] for w in pa.keys() & pb.keys())


def station_routes(g: StationGraph) -> dict[str, RouteSpec]:
    """Every route from each signal to the next signal (or the graph's edge) along every path (the station's
    route table)."""
    out: dict[str, RouteSpec] = {}
    for sg in g.tg.signals:
        ahead = [s for s in g.signals_on(sg.section, sg.direction)
                 if (s.offset_m > sg.offset_m if sg.direction == UP else s.offset_m < sg.offset_m)]
        if ahead:
            r = RouteSpec(f"{sg.id}-{ahead[0].id}", sg.id, ahead[0].id, (), ())
            out[r.id] = r
            continue
        stack: list[tuple[tuple[str, str], list[str], list[tuple[str, str]]]] = [((sg.section, sg.direction), [], [])]
        while stack:
            node, secs, sws = stack.pop()
            nxt = list(g.moves.successors(node))
            if not nxt:
                _add(out, g, sg.id, None, secs, sws)
            for v in nxt:
                if v[0] in secs or len(secs) > 64:
                    continue
                sw = g.moves.edges[node, v]["switch"]
                s2, w2 = secs + [v[0]], sws + ([sw] if sw else [])
                first = g.signals_on(v[0], v[1])
                if first:
                    _add(out, g, sg.id, first[0].id, s2, w2)
                else:
                    stack.append((v, s2, w2))
    return out


def _add(out: dict[str, RouteSpec], g: StationGraph, start: str, end: str | None, secs: list[str],
         sws: list[tuple[str, str]]) -> None:
    rid = f"{start}-{end or (secs[-1] + ':edge' if secs else 'edge')}"
    if rid in out:  # two paths between the same signals: name them by their switches
        rid += "/" + ",".join(f"{w}{p[0]}" for w, p in sws)
    out[rid] = RouteSpec(rid, start, end, tuple(secs), tuple(sws), tuple(flank_positions(g, sws)))


@dataclass
class Leg:
    """One route along a train's itinerary, in the train's running coordinate [m].

    ``s_signal_m``: the start signal (authority ends here until the route is locked; -inf for the entry leg);
    request once the head is at ``request_s_m`` and the time at ``request_t_s``; ``release``: (resource, head
    position at which the tail has cleared it); ``automatic``: a block signal of the line, clear as soon as its
    block is locked (no route-setting time)."""

    route: RouteSpec
    s_signal_m: float
    request_s_m: float
    request_t_s: float
    release: list[tuple[str, float]]
    automatic: bool = False


class TrainRoutes:
    """The routes of one train along its compiled itinerary (the first, ``entry``, holds the sections it starts
    on up to its first signal).

    A train starting on the line before the graph (``it.prefix``) runs through the line's block sections on the
    way: ``line_signals`` are the line's signals on that track in its running direction, (id, chainage [m]). Its
    entry leg holds the blocks it stands in, each later block is a leg from its entry signal (automatic: clear
    once locked), and the boundary is the start signal of its first route into the graph. A train leaving onto
    the line (``it.suffix``) takes the line's blocks from the boundary on in the same way (``exit_signals``; the
    boundary is the entry signal of the first); the block it stops in is held until it leaves the area. Without
    line signals the whole run on the line is one block."""

    def __init__(self, g: StationGraph, it: CompiledItinerary, train_length_m: float, approach_m: float = 1500.0,
                 departure_lead_s: float = 30.0, line_signals: list[tuple[str, float]] | None = None,
                 boundary: str = "line", exit_signals: list[tuple[str, float]] | None = None,
                 exit_boundary: str = "line"):
        self.it = it
        sigs = []  # (s, signal, step index)
        for k, st in enumerate(it.steps):
            a, b = it.section_span(k)
            for sg in g.signals_on(st.section, st.direction):
                s = it.s_of(k, sg.offset_m)
                if a - 1e-9 <= s <= b + 1e-9 and s > 1e-9:
                    sigs.append((s, sg.id, k))
        stops = list(zip(it.route.stop_s_m[:-1], it.route.sched_departure_s[:-1]
                         if it.route.sched_departure_s is not None else [np.nan] * (len(it.route.stop_s_m) - 1),
                         strict=True))
        n = len(it.steps)
        L = train_length_m
        bounds = [-1] + [k for _, _, k in sigs] + [n - 1]
        self.legs: list[Leg] = []
        P = it.prefix_m
        on_line = it.prefix is not None
        if on_line:
            self._line_legs(it, L, approach_m, line_signals or [], boundary)
        for j in range(len(sigs) + 1):
            k_lo, k_hi = bounds[j] + 1, bounds[j + 1]
            if j == len(sigs) and k_lo > k_hi:
                break
            secs = [it.steps[k].section for k in range(k_lo, k_hi + 1)]
            sws = [it.steps[k].switch for k in range(max(k_lo, 1), k_hi + 1) if it.steps[k].switch is not None]
            release = [(sec_res(it.steps[k].section), it.section_span(k)[1] + L) for k in range(k_lo, k_hi + 1)]
            release += [(sw_res(it.steps[k].switch[0]), float(it.piece_s0_m[k]) + L)
                        for k in range(max(k_lo, 1), k_hi + 1) if it.steps[k].switch is not None]
            start = sigs[j - 1][1] if j else None
            end = sigs[j][1] if j < len(sigs) else None
            last = it.route.stop_names[-1]  # a platform id, or "SECTION:exit" at the graph's edge
            end_label = end or (last if last.endswith(":exit") else f"platform {last}")
            rid = f"{start or (boundary if on_line else 'entry')}-{end_label}"
            spec = RouteSpec(rid, start or (boundary if on_line else None), end, tuple(secs), tuple(sws),
                             tuple(flank_positions(g, sws)))
            if j == 0:
                if on_line:  # from the boundary, as from a signal at the end of the line's last block
                    last = self.legs[-1].s_signal_m if len(self.legs) > 1 else 0.0
                    self.legs.append(Leg(spec, P, max(last, P - approach_m, 0.0), 0.0, release))
                else:
                    self.legs.append(Leg(spec, -np.inf, -np.inf, 0.0, release))
                continue
            s_sig = sigs[j - 1][0]
            prev_sig = sigs[j - 2][0] if j >= 2 else (P if on_line else 0.0)
            req_s, req_t = max(prev_sig, s_sig - approach_m, 0.0), 0.0
            for s_stop, t_dep in stops:  # a stop before this signal (and after the previous one): at departure
                if prev_sig <= s_stop <= s_sig:
                    req_s = max(req_s, float(s_stop) - 1.0)
                    req_t = max(req_t, float(t_dep) - departure_lead_s if np.isfinite(t_dep) else 0.0)
            self.legs.append(Leg(spec, s_signal_m=s_sig, request_s_m=req_s, request_t_s=req_t, release=release))
        if it.suffix is not None:
            self._exit_legs(it, L, approach_m, exit_signals or [], exit_boundary)

    def _exit_legs(self, it: CompiledItinerary, L: float, approach_m: float, line_signals: list[tuple[str, float]],
                   boundary: str) -> None:
        """The legs of the run on the line beyond the boundary (see the class docstring)."""
        post = it.suffix
        assert post is not None
        s_edge = it.route.length_m - it.runout_m
        marks = sorted((s_edge + post.sign * (x - post.start_m), sid) for sid, x in line_signals)
        ahead = [(s, sid) for s, sid in marks if s_edge + 1e-9 < s < it.route.length_m - 1e-9]
        starts = [(s_edge, boundary)] + ahead
        for k, (s_k, sid) in enumerate(starts):
            end = starts[k + 1][1] if k + 1 < len(starts) else "line stop"
            exit_s = starts[k + 1][0] if k + 1 < len(starts) else np.inf  # the last block: held to the end
            prev = self.legs[-1].s_signal_m if k == 0 else starts[k - 1][0]
            name = f"{post.track} after {boundary}" if k == 0 else sid
            self.legs.append(_block_leg(f"{sid}-{end}", sid, None if k + 1 == len(starts) else end, name, s_k,
                                        prev, exit_s + L, approach_m))

    def _line_legs(self, it: CompiledItinerary, L: float, approach_m: float, line_signals: list[tuple[str, float]],
                   boundary: str) -> None:
        """The legs of the run on the line before the boundary (see the class docstring)."""
        pre = it.prefix
        assert pre is not None
        P = it.prefix_m
        track = pre.track
        marks = sorted((pre.sign * (x - pre.start_m), sid) for sid, x in line_signals)
        marks = [(s, sid) for s, sid in marks if s < P - 1e-9]  # the boundary ends the last block
        behind = [m for m in marks if m[0] <= 1e-9]
        ahead = [m for m in marks if m[0] > 1e-9]
        # the blocks the train stands in: from the one holding its tail (entered behind -L) to its head's
        start = [m for m in behind if m[0] > -L]
        tail_block = [m for m in behind if m[0] <= -L][-1:]
        standing = [sid for _, sid in tail_block + start] or [f"{track} line"]
        exits = [s for s, _ in ahead] + [P]
        nxt = {sid: s for (_, sid), s in zip(behind, [s for s, _ in behind[1:]] + [exits[0]], strict=True)}
        release = [(block_res(b), nxt.get(b, exits[0]) + L) for b in standing]
        first = ahead[0][1] if ahead else boundary
        self.legs.append(Leg(RouteSpec(f"entry-{first}", None, first, (), (), blocks=tuple(standing)),
                             -np.inf, -np.inf, 0.0, release, automatic=True))
        for k, (s_k, sid) in enumerate(ahead):
            end = ahead[k + 1][1] if k + 1 < len(ahead) else boundary
            prev = ahead[k - 1][0] if k else 0.0
            self.legs.append(_block_leg(f"{sid}-{end}", sid, end, sid, s_k, prev, exits[k + 1] + L, approach_m))


def _block_leg(rid: str, start: str, end: str | None, block: str, s_signal_m: float, prev_signal_m: float,
               release_s_m: float, approach_m: float) -> Leg:
    """A block section of the line as an automatic route from its entry signal at ``s_signal_m``: requested
    ``approach_m`` before it (not before the previous signal), released when the head is at ``release_s_m``."""
    return Leg(RouteSpec(rid, start, end, (), (), blocks=(block,)), s_signal_m,
               max(prev_signal_m, s_signal_m - approach_m, 0.0), 0.0, [(block_res(block), release_s_m)],
               automatic=True)


@dataclass
class Request:
    train: int
    leg: int
    t_s: float
    order: float
    seq: int


@dataclass
class LockRecord:
    """A route lock: train, route id, locked at, set (its signal cleared) at, fully released at (NaN while
    held) [s]."""

    train: int
    route: str
    locked_s: float
    released_s: float = np.nan
    set_s: float = np.nan


class Interlocking:
    """Route locking for a set of trains, each with its :class:`TrainRoutes`.

    ``granted[i]``: how many of train i's legs are locked (the entry leg is locked when the train enters);
    ``holder``: resource -> train; ``positions``: switch -> (position, set of trains needing it)."""

    def __init__(self, trains: list[TrainRoutes], policy: str = FCFS, order_s: list[float] | None = None,
                 setting_s: float = 0.0):
        if policy not in (FCFS, TIMETABLE):
            raise ValueError(f"policy: expected {FCFS!r} or {TIMETABLE!r}, got {policy!r}")
        self.trains = trains
        self.policy = policy
        self.setting_s = float(setting_s)  # a locked route's signal clears this long after locking [s]
        self.set_at: list[list[float]] = [[np.inf] * len(t.legs) for t in trains]  # per train and leg [s]
        self.order_s = list(order_s) if order_s is not None else [0.0] * len(trains)
        self.granted = np.zeros(len(trains), dtype=int)
        self.requested = np.zeros(len(trains), dtype=int)
        self.holder: dict[str, int] = {}
        self.positions: dict[str, tuple[str, set[int]]] = {}
        self.held: list[list[tuple[str, float]]] = [[] for _ in trains]   # (resource, release head s)
        self.pending: list[Request] = []
        self.locks: list[LockRecord] = []
        self._open: dict[tuple[int, int], LockRecord] = {}
        self._seq = 0
        # audit logs: [resource, train, locked_s, released_s] and [switch, position, train, from_s, to_s]
        self.resource_log: list[list] = []
        self.position_log: list[list] = []
        self._res_open: dict[str, list] = {}
        self._pos_open: dict[tuple[str, int], list] = {}
        self.events: list[tuple[float, int, str, str]] = []  # (t_s, train, event, detail)
        # when update() has something to do for train i: head at the nearest release point, or head and time at
        # the next request's point (plain floats, checked every step); try_set() only after a change
        self._rel_s = [np.inf] * len(trains)
        self._req_s = [np.inf] * len(trains)
        self._req_t = [np.inf] * len(trains)
        self._dirty = True
        self.changes = 0  # counts every change of requests, locks and held resources
        for i in range(len(trains)):
            self._wake(i)

    # -- the train side ------------------------------------------------------------------------------------------
    def eoa_s(self, i: int, t_s: float = np.inf) -> float:
        """End of authority of train i at ``t_s`` in its running coordinate [m]: the start signal of its first
        route not yet locked, or locked but still being set (inf: every route set)."""
        k = self.eoa_leg(i, t_s)
        legs = self.trains[i].legs
        return legs[k].s_signal_m if k < len(legs) else np.inf

    def eoa_leg(self, i: int, t_s: float = np.inf) -> int:
        """Index of train i's first leg not locked or not yet set at ``t_s`` (its start signal is at red)."""
        g = int(self.granted[i])
        k = min(g, 1)  # the entry leg has no signal to clear
        at = self.set_at[i]
        while k < g and at[k] <= t_s + 1e-9:
            k += 1
        return k

    def clears_at_s(self, i: int, t_s: float) -> float:
        """When the signal now ending train i's authority clears [s] (inf: its route is not locked yet)."""
        k = self.eoa_leg(i, t_s)
        return self.set_at[i][k] if k < self.granted[i] else np.inf

    def can_enter(self, i: int, t_s: float) -> bool:
        """Whether train i's entry leg (the sections it starts on) is free at ``t_s`` [s]; lock it if so."""
        if self.granted[i] > 0:
            return True
        if self.requested[i] == 0:
            self._request(i, 0, t_s)
        self.try_set(t_s)
        return self.granted[i] > 0

    def update(self, t_s: float, i: int, head_s: float) -> None:
        """Train i's head at ``head_s`` [m] at ``t_s`` [s]: release what its tail cleared, request what is due."""
        if head_s < self._rel_s[i] - 1e-9 and (head_s < self._req_s[i] - 1e-9 or t_s < self._req_t[i] - 1e-9):
            return  # nothing cleared, nothing due
        cleared = [res for res, s_rel in self.held[i] if head_s >= s_rel - 1e-9]
        if cleared:
            self.held[i] = [(res, s_rel) for res, s_rel in self.held[i] if head_s < s_rel - 1e-9]
            for res in cleared:
                self._release(t_s, i, res)
        legs = self.trains[i].legs
        while 0 < self.requested[i] < len(legs):
            leg = legs[int(self.requested[i])]
            if head_s >= leg.request_s_m - 1e-9 and t_s >= leg.request_t_s - 1e-9:
                self._request(i, int(self.requested[i]), t_s)
            else:
                break
        self._wake(i)

    def _wake(self, i: int) -> None:
        held = self.held[i]
        self._rel_s[i] = min(s_rel for _, s_rel in held) if held else np.inf
        legs = self.trains[i].legs
        r = int(self.requested[i])
        if 0 < r < len(legs):
            self._req_s[i], self._req_t[i] = legs[r].request_s_m, legs[r].request_t_s
        else:
            self._req_s[i] = self._req_t[i] = np.inf

    def finish(self, t_s: float, i: int) -> None:
        """Train i has left the area (or its successor took it over elsewhere): release all it holds."""
        self.changes += 1
        cleared = [res for res, _ in self.held[i]]
        self.held[i] = []
        for res in cleared:
            self._release(t_s, i, res)
        self.pending = [r for r in self.pending if r.train != i]
        self._wake(i)
        self._dirty = True

    # -- the interlocking side -----------------------------------------------------------------------------------
    def _request(self, i: int, leg: int, t_s: float) -> None:
        self.changes += 1
        self._seq += 1
        order = t_s if self.policy == FCFS else self.order_s[i]
        self.pending.append(Request(i, leg, t_s, order, self._seq))
        self.requested[i] = leg + 1
        self._dirty = True
        self._wake(i)
        if leg:
            self.events.append((t_s, i, "route_requested", self.trains[i].legs[leg].route.id))

    def settable(self, i: int, leg: int) -> bool:
        r = self.trains[i].legs[leg].route
        if any(self.holder.get(x, i) != i for x in r.resources):
            return False
        return all(self.positions.get(w, (p, set()))[0] == p or not (self.positions[w][1] - {i})
                   for w, p in r.positions().items())

    def try_set(self, t_s: float) -> list[tuple[int, int]]:
        """Lock every pending route that can be set, in the policy's order; returns the (train, leg) locked."""
        if not self._dirty:  # nothing requested or released since the last pass: it would lock nothing
            return []
        self._dirty = False
        done = []
        waiting: list[RouteSpec] = []  # next routes still waiting, in order (timetable order: not overtaken)
        exempt = self._order_exempt() if self.policy == TIMETABLE and len(self.pending) > 1 else set()
        for rq in sorted(self.pending, key=lambda r: (r.order, r.seq)):
            if rq.leg != self.granted[rq.train]:  # routes of one train lock in running order
                continue
            spec = self.trains[rq.train].legs[rq.leg].route
            blocked_by_earlier = self.policy == TIMETABLE and rq.train not in exempt and any(
                conflicts(spec, w) for w in waiting)
            if not blocked_by_earlier and self.settable(rq.train, rq.leg):
                self._lock(t_s, rq.train, rq.leg)
                done.append((rq.train, rq.leg))
            else:
                waiting.append(spec)
        if done:
            got = set(done)
            self.pending = [r for r in self.pending if (r.train, r.leg) not in got]
        return done

    def _order_exempt(self) -> set[int]:
        """Trains that may overtake in timetable order: yielding would close a cycle of waiting trains (the
        earlier train waits, directly or through others, for something the later one holds)."""
        g = self.waits_for()
        exempt: set[int] = set()
        while True:
            try:
                cyc = nx.find_cycle(g)
            except nx.NetworkXNoCycle:
                return exempt
            order = [(u, v) for u, v in cyc if g.edges[u, v]["resource"] == "timetable order"]
            if not order:  # a cycle of held resources: a deadlock no ordering can break
                g.remove_edge(*cyc[0])
                continue
            u, _ = order[-1]
            exempt.add(u)
            g.remove_edges_from([(a, b) for a, b, d in list(g.out_edges(u, data=True))
                                 if d["resource"] == "timetable order"])

    def _lock(self, t_s: float, i: int, leg: int) -> None:
        self.changes += 1
        lg = self.trains[i].legs[leg]
        for res in sorted(lg.route.resources):
            self.holder[res] = i
            if res not in self._res_open:
                self._res_open[res] = rec_r = [res, i, t_s, np.nan]
                self.resource_log.append(rec_r)
        for w, p in lg.route.positions().items():
            _, who = self.positions.get(w, (p, set()))
            self.positions[w] = (p, who | {i})
            if (w, i) not in self._pos_open:
                self._pos_open[(w, i)] = rec_p = [w, p, i, t_s, np.nan]
                self.position_log.append(rec_p)
        self.held[i] += lg.release
        self.granted[i] = leg + 1
        self._wake(i)
        self.set_at[i][leg] = t_s + (self.setting_s if leg and not lg.automatic else 0.0)
        rec = LockRecord(i, lg.route.id, t_s, set_s=self.set_at[i][leg])
        self.locks.append(rec)
        self._open[(i, leg)] = rec
        if leg:
            self.events.append((t_s, i, "route_locked", lg.route.id))

    def _release(self, t_s: float, i: int, res: str) -> None:
        """Free ``res`` (already removed from ``held[i]``); a route whose resources are all free is released, and
        with it the flank positions it asked for."""
        self.changes += 1
        self._dirty = True
        if self.holder.get(res) == i:
            del self.holder[res]
            self._res_open.pop(res)[3] = t_s
        still = {r for r, _ in self.held[i]}
        if res.startswith("switch:"):  # the tail has passed it: its position and its flank protection go
            w = res.split(":", 1)[1]
            self._drop_position(i, w, t_s)
            for (ti, leg) in self._open:
                if ti == i:
                    for w2, _, prot in self.trains[i].legs[leg].route.flank:
                        if prot == w:
                            self._drop_position(i, w2, t_s)
        for (ti, leg), rec in list(self._open.items()):
            if ti != i:
                continue
            spec = self.trains[i].legs[leg].route
            if not (spec.resources & still):
                rec.released_s = t_s
                del self._open[(ti, leg)]

    def _drop_position(self, i: int, w: str, t_s: float = np.nan) -> None:
        rec = self._pos_open.pop((w, i), None)
        if rec is not None:
            rec[4] = t_s
        if w in self.positions:
            p, who = self.positions[w]
            who = who - {i}
            if who:
                self.positions[w] = (p, who)
            else:
                del self.positions[w]

    # -- deadlock ------------------------------------------------------------------------------------------------
    def waits_for(self) -> nx.DiGraph:
        """Train -> train edges: the next route a train waits for needs a resource (or a switch position) the
        other holds, or (timetable order) conflicts with the other's earlier-ordered waiting route."""
        g = nx.DiGraph()
        nxt = sorted((r for r in self.pending if r.leg == self.granted[r.train]), key=lambda r: (r.order, r.seq))
        for k, rq in enumerate(nxt):
            r = self.trains[rq.train].legs[rq.leg].route
            for x in r.resources:
                h = self.holder.get(x)
                if h is not None and h != rq.train:
                    g.add_edge(rq.train, h, resource=x)
            for w, p in r.positions().items():
                if w in self.positions and self.positions[w][0] != p:
                    for h in self.positions[w][1] - {rq.train}:
                        g.add_edge(rq.train, h, resource=f"position:{w}")
            if self.policy == TIMETABLE:
                for e in nxt[:k]:
                    er = self.trains[e.train].legs[e.leg].route
                    if e.train != rq.train and conflicts(r, er):
                        g.add_edge(rq.train, e.train, resource="timetable order")
        return g

    def deadlock(self, standing: np.ndarray | None = None) -> list[int] | None:
        """A cycle of trains waiting on each other's resources, all standing (``standing[i]``: train i is at a
        standstill; None: assume all), or None."""
        g = self.waits_for()
        if self.policy == TIMETABLE:
            for u in self._order_exempt():
                g.remove_edges_from([(a, b) for a, b, d in list(g.out_edges(u, data=True))
                                     if d["resource"] == "timetable order"])
        if standing is not None:
            g.remove_nodes_from([n for n in list(g.nodes) if not standing[n]])
        try:
            cyc = nx.find_cycle(g)
        except nx.NetworkXNoCycle:
            return None
        return [u for u, _ in cyc]

