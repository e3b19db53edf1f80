"""The station area's contact lines in the DC network graph (railnet.power.network), following the tracks.

Each track section's contact line becomes a pseudo-track ``station:SECTION`` of the network graph, with nodes at
its ends and feeder points and contact-line edges (loop resistance per m) between them. Where sections meet
(joints, switch legs) their contact lines are one node when the electrical section is the same or the pair is
joined; otherwise the section insulator leaves them apart. Joined boundaries tie the approach's end to the line's
contact line at the boundary's track and km; feeders tie a busbar (the station's own substations or the line's)
to a point of a section.

Ordering. The nodal solver numbers nodes by their ``position_m`` key. Station sections are laid out one after
another in reverse Cuthill-McKee order of their adjacency (networkx, whose RCM takes a start: the line, so the
sections joined to it come next to km 0), at negative keys before the line's km 0, a busbar at the median of its
feeder points, so the station's part of the matrix stays banded (half-bandwidth 14 nodes on the bundled station
against 31 numbering the sections as listed); a train on a station section is inserted at ``base + offset`` on
its pseudo-track (:func:`station_position`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from railnet.model.trackgraph import TrackGraph, connections, contact_lines_joined, port_section

if TYPE_CHECKING:
    import networkx as nx

    from railnet.model.line import Topology

PREFIX = "station:"
GAP_M = 1.0


def station_track(section: str) -> str:
    return PREFIX + section


def section_bases(tg: TrackGraph) -> dict[str, float]:
    """Position key [m] of each section's start: the sections in reverse Cuthill-McKee order of their adjacency
    (touching sections, sections fed by one busbar, sections joined to the line), started at the line so that
    the sections joined to it lie next to km 0."""
    import networkx as nx

    adj = nx.Graph()
    adj.add_nodes_from(s.id for s in tg.sections)
    adj.add_edges_from((port_section(a), port_section(b)) for a, b in connections(tg))
    if tg.electrical is not None:
        adj.add_edges_from((("busbar", f.substation), f.section) for f in tg.electrical.feeders)
    joined = [port_section(b.port) for b in tg.boundaries if b.track is not None]
    adj.add_edges_from((("line",), s) for s in joined)
    start = ("line",) if joined else None
    order = [k for k in cuthill_mckee(adj, start)[::-1] if isinstance(k, str)]
    lengths = {s.id: s.length_m for s in tg.sections}
    x = 0.0
    bases: dict[str, float] = {}
    for sid in order[::-1]:  # the last in RCM order (next to the start) nearest km 0
        x -= lengths[sid] + GAP_M
        bases[sid] = round(x, 6)
    return bases


def cuthill_mckee(adj: nx.Graph, start=None) -> list:
    """Cuthill-McKee order of ``adj``'s nodes, deterministic: each component breadth-first from ``start`` (if in
    it) or else from its first node of least degree, neighbours by increasing degree, ties in insertion order
    (networkx's ordering breaks ties in set order, which follows the process's string hashing)."""
    index = {n: k for k, n in enumerate(adj.nodes)}

    def key(v) -> tuple[int, int]:
        return adj.degree(v), index[v]

    seen: set = set()
    out: list = []
    for root in ([start] if start is not None else []) + sorted(adj.nodes, key=key):
        if root in seen:
            continue
        seen.add(root)
        queue = [root]
        k = 0
        while k < len(queue):
            u = queue[k]
            k += 1
            out.append(u)
            nxt = sorted((v for v in adj[u] if v not in seen), key=key)
            seen.update(nxt)
            queue += nxt
    return out


def station_position(bases: dict[str, float], section: str, offset_m: float) -> tuple[str, float]:
    """(network track, position_m) of a point of a track section (a train's load in a snapshot);
    ``bases``: :func:`section_bases` of the track graph."""
    return station_track(section), bases[section] + float(offset_m)


def line_points(topology: Topology) -> list[tuple[str, float]]:
    """(track, position_m) of the line's contact line where joined boundaries meet it (nodes needed there)."""
    tg = topology.line.track_graph
    if tg is None or tg.electrical is None:
        return []
    return [(b.track, round(b.km * 1000.0, 6)) for b in tg.boundaries
            if b.track is not None and b.km is not None and b.id not in tg.electrical.insulated_boundaries]


def add_station(g: nx.MultiGraph, topology: Topology, line_node) -> None:
    """Add the station area's contact lines, substations and feeders to the network graph ``g``;
    ``line_node(track, km)`` is the line's node at a chainage."""
    tg = topology.line.track_graph
    assert tg is not None and tg.electrical is not None
    el = tg.electrical
    bases = section_bases(tg)
    rho = el.contact_line_ohm_per_km / 1000.0
    esec = {s.id: s.electrical_section for s in tg.sections}
    pts: dict[str, set[float]] = {s.id: {0.0, s.length_m} for s in tg.sections}
    for f in el.feeders:
        pts[f.section].add(float(f.offset_m))

    def node(sec: str, off: float) -> tuple:
        x = round(bases[sec] + off, 6)
        return ("line", station_track(sec), x, 0)

    tracks = list(g.graph.get("tracks", []))
    for s in tg.sections:
        trk = station_track(s.id)
        tracks.append(trk)
        xs = sorted(pts[s.id])
        for off in xs:
            n = node(s.id, off)
            g.add_node(n, kind="line", track=trk, position_m=n[2])
        for a, b in zip(xs[:-1], xs[1:], strict=True):
            na, nb = node(s.id, a), node(s.id, b)
            g.add_edge(na, nb, kind="contact_line", track=trk, from_m=na[2], to_m=nb[2], ohm_per_m=rho,
                       resistance_ohm=rho * (b - a))
    g.graph["tracks"] = tracks
    length = {s.id: s.length_m for s in tg.sections}

    def port_node(port: str) -> tuple:
        sec, _, end = port.rpartition(":")
        return node(sec, 0.0 if end == "start" else length[sec])

    for a, b in connections(tg):
        if contact_lines_joined(el, esec[port_section(a)], esec[port_section(b)]):
            g.add_edge(port_node(a), port_node(b), kind="switch", resistance_ohm=0.0)
    if topology.line.electrical is not None:
        for b in tg.boundaries:
            if b.track is not None and b.km is not None and b.id not in el.insulated_boundaries:
                g.add_edge(port_node(b.port), line_node(b.track, b.km), kind="switch", resistance_ohm=0.0)
    for s in el.substations:
        fed = [f for f in el.feeders if f.substation == s.id]
        pos = float(np.median([bases[f.section] + f.offset_m for f in fed])) if fed else -GAP_M
        g.add_node(("substation", s.id), kind="busbar", position_m=pos, id=s.id, voltage_v=s.voltage_v,
                   resistance_ohm=s.resistance_ohm, reversible=s.reversible, return_efficiency=s.return_efficiency,
                   max_power_w=s.max_power_w, max_current_a=s.max_current_a)
    for f in el.feeders:
        g.add_edge(("substation", f.substation), node(f.section, f.offset_m), kind="feeder",
                   resistance_ohm=f.resistance_ohm, id=f.id)
