"""The track graph of a station area in networkx: the layout (ports and sections) and the moves a train can make.

Two graphs are built from a :class:`railnet.model.trackgraph.TrackGraph`:

- ``layout`` (``nx.MultiGraph``): a node per section end ("ports", ``"A:start"``), an edge per section (``kind``
  ``section``, ``length_m``) and per connection (``joint``, ``switch`` with its ``leg``); buffer stops and
  boundaries are nodes of their own. It answers what is joined to what (electrical sections, schematics).
- ``moves`` (``nx.DiGraph``): a node per (section, running direction ``up``|``down``); an edge where a train
  leaving one section enters the next, with the switch it passes and the position that needs (``straight`` or
  ``diverging``). A switch is traversed stem -> leg or leg -> stem, never leg -> leg, so paths in ``moves`` are
  the paths a train can run.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from itertools import pairwise

import networkx as nx

from railnet.model.trackgraph import TrackGraph, port_end, port_section

UP, DOWN = "up", "down"


def exit_port(section: str, direction: str) -> str:
    return f"{section}:{'end' if direction == UP else 'start'}"


def entry_port(section: str, direction: str) -> str:
    return f"{section}:{'start' if direction == UP else 'end'}"


def entered_from(port: str) -> tuple[str, str]:
    """(section, direction) of a train entering a section through ``port``."""
    return port_section(port), UP if port_end(port) == "start" else DOWN


@dataclass(frozen=True)
class Step:
    """One section of a path: the section, the running direction, and the switch (id, position) passed on
    entering it (None: a plain joint or the path's first section)."""

    section: str
    direction: str
    switch: tuple[str, str] | None = None


class PathError(ValueError):
    """A sequence of sections or signals that no train can run; ``index``: the offending entry."""

    def __init__(self, index: int, message: str):
        super().__init__(message)
        self.index = index


class StationGraph:
    """networkx views of a track graph and path look-ups on it."""

    def __init__(self, tg: TrackGraph):
        self.tg = tg
        self.sections = {s.id: s for s in tg.sections}
        self.signals = {s.id: s for s in tg.signals}
        self.platforms = {p.id: p for p in tg.platforms}
        self.switches = {w.id: w for w in tg.switches}
        self.boundaries = {b.id: b for b in tg.boundaries}
        self._boundary_at = {b.port: b for b in tg.boundaries}

    def boundary_at(self, port: str):
        """The line boundary at section end ``port`` (``SECTION:start|end``), or None."""
        return self._boundary_at.get(port)

    @cached_property
    def layout(self) -> nx.MultiGraph:
        g = nx.MultiGraph()
        for s in self.tg.sections:
            g.add_edge(f"{s.id}:start", f"{s.id}:end", key=s.id, kind="section", length_m=s.length_m,
                       electrical_section=s.electrical_section)
        for a, b in self.tg.joints:
            g.add_edge(a, b, kind="joint")
        for w in self.tg.switches:
            g.add_edge(w.stem, w.straight, key=f"{w.id}/straight", kind="switch", switch=w.id, leg="straight")
            g.add_edge(w.stem, w.diverging, key=f"{w.id}/diverging", kind="switch", switch=w.id, leg="diverging")
        for b in self.tg.buffer_stops:
            g.add_edge(b.port, f"buffer:{b.id}", kind="buffer_stop")
        for b in self.tg.boundaries:
            g.add_edge(b.port, f"boundary:{b.id}", kind="boundary", track=b.track, km=b.km)
        return g

    @cached_property
    def moves(self) -> nx.DiGraph:
        g = nx.DiGraph()
        for s in self.tg.sections:
            g.add_node((s.id, UP), length_m=s.length_m)
            g.add_node((s.id, DOWN), length_m=s.length_m)
        for a, b in self.tg.joints:
            for x, y in ((a, b), (b, a)):
                g.add_edge((port_section(x), UP if port_end(x) == "end" else DOWN), entered_from(y), switch=None)
        for w in self.tg.switches:
            for leg in ("straight", "diverging"):
                p = getattr(w, leg)
                stem_exit = (port_section(w.stem), UP if port_end(w.stem) == "end" else DOWN)
                leg_exit = (port_section(p), UP if port_end(p) == "end" else DOWN)
                g.add_edge(stem_exit, entered_from(p), switch=(w.id, leg))
                g.add_edge(leg_exit, entered_from(w.stem), switch=(w.id, leg))
        return g

    def boundary_entries(self) -> list[tuple[str, str]]:
        """(section, direction) of trains entering the graph at each boundary."""
        return [entered_from(b.port) for b in self.tg.boundaries]

    def reachable_sections(self) -> set[str]:
        """Sections a train can reach from some boundary (in either running direction, reversals included)."""
        seen: set[str] = set()
        for start in self.boundary_entries():
            seen |= {n[0] for n in nx.descendants(self.moves, start)} | {start[0]}
        # a train may turn back where it stops: reaching a section in one direction reaches it in both
        frontier = set(seen)
        while frontier:
            new: set[str] = set()
            for sec in frontier:
                for d in (UP, DOWN):
                    new |= {n[0] for n in nx.descendants(self.moves, (sec, d))}
            frontier = new - seen
            seen |= new
        return seen

    def path_by_sections(self, sections: list[str], first_direction: str | None = None) -> list[Step]:
        """Steps of a train over ``sections`` in order; the direction on the first section follows from the
        second one (or ``first_direction``). PathError names the entry that does not connect."""
        for i, sec in enumerate(sections):
            if sec not in self.sections:
                raise PathError(i, f"unknown section {sec!r}")
        if len(sections) == 1:
            return [Step(sections[0], first_direction or UP)]
        dirs = [first_direction] if first_direction else [UP, DOWN]
        best: list[Step] | None = None
        fail = (1, "")
        for d0 in dirs:
            steps = [Step(sections[0], d0)]
            for i in range(1, len(sections)):
                cur = (steps[-1].section, steps[-1].direction)
                nxt = [n for n in self.moves.successors(cur) if n[0] == sections[i]]
                if not nxt:
                    if i >= fail[0]:
                        fail = (i, f"section {sections[i]!r} does not follow {sections[i - 1]!r} running {cur[1]} "
                                   "(no joint or switch leg leads there)")
                    steps = []
                    break
                steps.append(Step(nxt[0][0], nxt[0][1], self.moves.edges[cur, nxt[0]]["switch"]))
            if steps:
                best = steps
                break
        if best is None:
            raise PathError(*fail)
        return best

    def path_by_signals(self, signals: list[str]) -> list[Step]:
        """Steps from the first signal's section to the last signal's, each signal passed in its own direction
        (the shortest run between consecutive signals)."""
        for i, sid in enumerate(signals):
            if sid not in self.signals:
                raise PathError(i, f"unknown signal {sid!r}")
        first = self.signals[signals[0]]
        steps = [Step(first.section, first.direction)]
        for i in range(1, len(signals)):
            a, b = self.signals[signals[i - 1]], self.signals[signals[i]]
            src, dst = (a.section, a.direction), (b.section, b.direction)
            if src == dst and _ahead(a.offset_m, b.offset_m, a.direction):
                continue
            try:
                nodes = nx.shortest_path(self.moves, src, dst, weight=lambda u, v, e: self.sections[v[0]].length_m)
            except nx.NetworkXNoPath:
                raise PathError(i, f"signal {b.id!r} (section {b.section}, {b.direction}) cannot be reached from "
                                   f"signal {a.id!r} (section {a.section}, {a.direction})") from None
            if src == dst:  # behind on the same section: needs a loop, which a station does not have
                raise PathError(i, f"signal {b.id!r} lies behind signal {a.id!r} on section {a.section}")
            for u, v in pairwise(nodes):
                steps.append(Step(v[0], v[1], self.moves.edges[u, v]["switch"]))
        return steps

    def signals_on(self, section: str, direction: str) -> list:
        """Signals facing ``direction`` on ``section``, in running order."""
        sg = [s for s in self.tg.signals if s.section == section and s.direction == direction]
        return sorted(sg, key=lambda s: s.offset_m if direction == UP else -s.offset_m)


def _ahead(a_m: float, b_m: float, direction: str) -> bool:
    return b_m > a_m if direction == UP else b_m < a_m
