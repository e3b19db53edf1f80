"""The DC traction network as a networkx graph, and its nodal (conductance) matrices.

Graph nodes (keys):
  ``("line", track, position_m, side)``  a point of a track's contact line; ``side`` is 0, or -1 / +1 for the
                                         lower / upper end at an open point (section insulator, neutral section)
  ``("substation", id)``                 a substation's positive busbar (source: no-load voltage behind R)
  ``("post", i)``                        a paralleling post's busbar (i = index in ``paralleling_posts``)
Every node has ``kind`` (line | busbar | post) and ``position_m``; busbars carry the substation's parameters.
Edges carry ``kind`` (contact_line | busbar_connection | bond | switch | feeder) and ``resistance_ohm``;
contact_line edges also ``track``, ``from_m``, ``to_m``, ``ohm_per_m``. Trains are inserted on contact_line
edges at solve time. Zero-resistance edges are merged into one electrical node when the matrices are built.
Storage devices (a later issue) will be further nodes with their own source kind.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from railnet.errors import InputError, Problem

if TYPE_CHECKING:
    from railnet.model.electrical import Electrical
    from railnet.model.line import Topology

LineNode = tuple[str, str, float, int]


def _m(km: float) -> float:
    return round(km * 1000.0, 6)


def check_electrical(topology: Topology) -> Electrical:
    """The topology's electrical block, checked against the line; :class:`InputError` naming the field."""
    el = topology.line.electrical
    if el is None:
        raise InputError.single(topology.source, "electrical", "required field is missing (no electrical "
                                "installations: the power network cannot be built)")
    probs = el.problems(topology.track_ids, topology.line.length_km)
    if probs:
        raise InputError([Problem(topology.source, f"electrical.{p}", msg) for p, msg in probs])
    return el


def build_graph(topology: Topology) -> nx.MultiGraph:
    """The electrical network of ``topology`` as an undirected multigraph (see module docstring)."""
    el = check_electrical(topology)
    L = topology.line.length_km
    tracks = topology.track_ids
    g = nx.MultiGraph(name=topology.name, tracks=tracks, length_m=topology.length_m)

    # open points per track: (start_m, end_m) of the dead stretch (equal for a plain section insulator)
    opens: dict[str, list[tuple[float, float]]] = {t: [] for t in tracks}
    for si in el.section_insulators:
        opens[si.track].append((_m(si.km - si.length_m / 2000.0), _m(si.km + si.length_m / 2000.0)))
    points: dict[str, set[float]] = {t: set() for t in tracks}
    for t in tracks:
        a, b = el.extent_km(t, L)
        points[t].update((_m(a), _m(b)))
    for s in el.substations:
        for t in el.tracks_at(s.tracks, s.km, tracks, L):
            points[t].add(_m(s.km))
    for p in el.paralleling_posts:
        for t in el.tracks_at(p.tracks, p.km, tracks, L):
            points[t].add(_m(p.km))
    for w in el.switches:
        for t in w.tracks:
            points[t].add(_m(w.km))
    for f in el.feeders:
        points[f.track].add(_m(f.km))
        if f.from_track is not None and f.from_km is not None:
            points[f.from_track].add(_m(f.from_km))
    if topology.line.track_graph is not None:  # where a station area's contact lines join (railnet.stations)
        from railnet.stations.power import line_points

        for t, x in line_points(topology):
            points[t].add(x)

    at: dict[tuple[str, float], list[LineNode]] = {}  # (track, x) -> nodes at x, lower side first
    for t in tracks:
        lo_m, hi_m = (_m(k) for k in el.extent_km(t, L))
        ohm_per_m = el.loop_ohm_per_m(t)
        starts = {a: b for a, b in opens[t]}
        ends = {b for _, b in opens[t]}
        xs = sorted(x for x in points[t] | set(starts) | ends if lo_m - 1e-6 <= x <= hi_m + 1e-6)
        prev: LineNode | None = None
        for x in xs:
            here: list[LineNode] = []
            if x in starts and starts[x] == x:  # plain insulator: two ends at the same point
                here = [("line", t, x, -1), ("line", t, x, 1)]
            elif x in starts:
                here = [("line", t, x, -1)]
            elif x in ends:
                here = [("line", t, x, 1)]
            else:
                here = [("line", t, x, 0)]
            for n in here:
                g.add_node(n, kind="line", track=t, position_m=x)
            first = here[0]
            if prev is not None and prev[3] != -1 and first[3] != 1:
                g.add_edge(prev, first, kind="contact_line", track=t, from_m=prev[2], to_m=x,
                           ohm_per_m=ohm_per_m, resistance_ohm=ohm_per_m * (x - prev[2]))
            prev = here[-1]
            at[(t, x)] = here

    def lower(t: str, km: float) -> LineNode:
        return at[(t, _m(km))][0]

    for s in el.substations:
        bus = ("substation", s.id)
        g.add_node(bus, kind="busbar", position_m=_m(s.km), id=s.id, voltage_v=s.voltage_v,
                   resistance_ohm=s.resistance_ohm, reversible=s.reversible, return_efficiency=s.return_efficiency,
                   max_power_w=s.max_power_w, max_current_a=s.max_current_a)
        for t in el.tracks_at(s.tracks, s.km, tracks, L):
            for n in at[(t, _m(s.km))]:  # both sides of an insulator at the substation
                g.add_edge(bus, n, kind="busbar_connection", resistance_ohm=s.feeder_resistance_ohm)
    for i, p in enumerate(el.paralleling_posts):
        post = ("post", i)
        g.add_node(post, kind="post", position_m=_m(p.km), id=p.id if p.id is not None else f"PP{i + 1}")
        for t in el.tracks_at(p.tracks, p.km, tracks, L):
            g.add_edge(post, lower(t, p.km), kind="bond", resistance_ohm=p.resistance_ohm / 2.0)
    for w in el.switches:
        g.add_edge(lower(w.tracks[0], w.km), lower(w.tracks[1], w.km), kind="switch", resistance_ohm=w.resistance_ohm)
    for i, f in enumerate(el.feeders):
        src = ("substation", f.substation) if f.substation is not None else lower(f.from_track, f.from_km)  # type: ignore[arg-type]
        g.add_edge(src, lower(f.track, f.km), kind="feeder", resistance_ohm=f.resistance_ohm,
                   id=f.id if f.id is not None else f"F{i + 1}")
    if topology.line.track_graph is not None and topology.line.track_graph.electrical is not None:
        from railnet.stations.power import add_station  # the station area's contact lines (railnet.stations)

        add_station(g, topology, lower)
    return g


@dataclass
class Matrices:
    """Nodal description of a graph: merged electrical nodes, conductance matrix, sources, contact segments."""

    node_of: dict  # graph node key -> electrical node index (-1: dead, no source reachable)
    n: int  # live electrical nodes
    G: sp.csc_matrix  # conductance matrix of conductors + substation Norton conductances [S]
    edge_a: np.ndarray  # resistive edges (merged nodes), for losses and checks
    edge_b: np.ndarray
    edge_g: np.ndarray  # [S]
    edge_contact: np.ndarray  # bool: the edge is a contact-line segment (the solver splits these at trains)
    node_position_m: np.ndarray  # chainage of each electrical node [m] (the nodal solver's ordering key)
    sub_ids: list[str]
    sub_node: np.ndarray
    sub_emf_v: np.ndarray
    sub_r_ohm: np.ndarray
    sub_reversible: np.ndarray
    sub_eff: np.ndarray
    sub_pmax_w: np.ndarray  # inf = unlimited
    sub_imax_a: np.ndarray
    seg_track: np.ndarray  # contact-line segments, sorted by (track, from_m)
    seg_x0: np.ndarray
    seg_x1: np.ndarray
    seg_a: np.ndarray  # electrical node at x0 / x1 (-1 dead)
    seg_b: np.ndarray
    seg_r_per_m: np.ndarray
    track_ids: list[str]


def assemble(g: nx.MultiGraph) -> Matrices:
    """Merge zero-resistance edges, drop parts no substation can reach, build the sparse nodal matrix."""
    keys = list(g.nodes)
    idx = {k: i for i, k in enumerate(keys)}
    parent = list(range(len(keys)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    res = []
    for u, v, d in g.edges(data=True):
        r = float(d["resistance_ohm"])
        if r <= 0.0:
            a, b = find(idx[u]), find(idx[v])
            if a != b:
                parent[max(a, b)] = min(a, b)
        else:
            res.append((idx[u], idx[v], r, d["kind"] == "contact_line"))
    roots = sorted({find(i) for i in range(len(keys))})
    merged = {r: j for j, r in enumerate(roots)}
    m_of = np.array([merged[find(i)] for i in range(len(keys))])
    nm = len(roots)
    ea = np.array([m_of[e[0]] for e in res], dtype=np.int64)
    eb = np.array([m_of[e[1]] for e in res], dtype=np.int64)
    eg = np.array([1.0 / e[2] for e in res])
    ec = np.array([e[3] for e in res], dtype=bool)
    keep = ea != eb  # a resistor between merged points carries no current
    ea, eb, eg, ec = ea[keep], eb[keep], eg[keep], ec[keep]

    subs = [(k, d) for k, d in g.nodes(data=True) if d["kind"] == "busbar"]
    sub_m = np.array([m_of[idx[k]] for k, _ in subs], dtype=np.int64)
    # live = connected (through conductors) to at least one substation
    ground = nm
    rows = np.concatenate([ea, sub_m])
    cols = np.concatenate([eb, np.full(len(sub_m), ground)])
    adj = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(nm + 1, nm + 1))
    _, comp = connected_components(adj, directed=False)
    live = comp[:nm] == comp[ground]
    live_idx = np.full(nm, -1, dtype=np.int64)
    live_idx[live] = np.arange(int(live.sum()))
    n = int(live.sum())
    node_of = {k: int(live_idx[m_of[idx[k]]]) for k in keys}

    ea, eb = live_idx[ea], live_idx[eb]
    ok = (ea >= 0) & (eb >= 0)
    ea, eb, eg, ec = ea[ok], eb[ok], eg[ok], ec[ok]
    pos = np.full(n, np.inf)
    for k in keys:
        i = node_of[k]
        if i >= 0:
            pos[i] = min(pos[i], float(g.nodes[k]["position_m"]))
    sub_node = live_idx[sub_m]
    sub_r = np.array([d["resistance_ohm"] for _, d in subs], dtype=float)
    diag = np.zeros(n)
    np.add.at(diag, sub_node, 1.0 / sub_r)
    G = sp.coo_matrix((np.concatenate([eg, eg, -eg, -eg]),
                       (np.concatenate([ea, eb, ea, eb]), np.concatenate([ea, eb, eb, ea]))), shape=(n, n)).tocsc()
    G = (G + sp.diags(diag)).tocsc()

    tracks = list(g.graph.get("tracks", []))
    tix = {t: i for i, t in enumerate(tracks)}
    segs = []
    for u, v, d in g.edges(data=True):
        if d["kind"] == "contact_line":
            a, b = (u, v) if u[2] <= v[2] else (v, u)
            segs.append((tix[d["track"]], a[2], b[2], node_of[a], node_of[b], d["ohm_per_m"]))
    segs.sort()
    sa = np.array(segs, dtype=float).reshape(-1, 6)

    def opt(name: str, default: float) -> np.ndarray:
        return np.array([default if d[name] is None else float(d[name]) for _, d in subs])

    return Matrices(
        node_of=node_of, n=n, G=G, edge_a=ea, edge_b=eb, edge_g=eg, edge_contact=ec, node_position_m=pos,
        sub_ids=[d["id"] for _, d in subs], sub_node=sub_node,
        sub_emf_v=np.array([d["voltage_v"] for _, d in subs], dtype=float), sub_r_ohm=sub_r,
        sub_reversible=np.array([bool(d["reversible"]) for _, d in subs]),
        sub_eff=np.array([d["return_efficiency"] for _, d in subs], dtype=float),
        sub_pmax_w=opt("max_power_w", np.inf), sub_imax_a=opt("max_current_a", np.inf),
        seg_track=sa[:, 0].astype(np.int64), seg_x0=sa[:, 1], seg_x1=sa[:, 2],
        seg_a=sa[:, 3].astype(np.int64), seg_b=sa[:, 4].astype(np.int64), seg_r_per_m=sa[:, 5],
        track_ids=tracks,
    )


def simplified_topology(topology: Topology, span_index: int = 0) -> tuple[Topology, float, float]:
    """The thesis's simplified topology: one bilateral span (between the ``span_index``-th and next distinct
    substation chainage) standing for the whole line, crossed periodically.

    Returns the one-span topology, the span's start [m] on the real line and its length [m].
    """
    from railnet.model.line import Line, Topology

    el = check_electrical(topology)
    kms = sorted({s.km for s in el.substations})
    if len(kms) < 2:
        raise InputError.single(topology.source, "electrical.substations",
                                "the simplified topology needs substations at two different km")
    span_index = min(max(span_index, 0), len(kms) - 2)
    a, b = kms[span_index], kms[span_index + 1]

    def inside(km: float) -> bool:
        return a - 1e-9 <= km <= b + 1e-9

    def shift(items: list, key: str = "km") -> list:
        return [it.model_copy(update={key: max(getattr(it, key) - a, 0.0)}) for it in items if inside(getattr(it, key))]

    subs = [s for s in el.substations if s.km in (a, b)]
    feeders = [f for f in el.feeders if inside(f.km) and (f.substation is None and inside(f.from_km or 0.0)
                                                          or f.substation in {s.id for s in subs})]
    feeders = [f.model_copy(update={"km": f.km - a, "from_km": None if f.from_km is None else f.from_km - a})
               for f in feeders]
    tr = {}
    for t, o in el.tracks.items():
        lo, hi = el.extent_km(t, topology.line.length_km)
        tr[t] = o.model_copy(update={"from_km": max(lo, a) - a, "to_km": min(hi, b) - a})
    new_el = el.model_copy(update={
        "substations": shift(subs), "paralleling_posts": shift(el.paralleling_posts),
        "switches": shift(el.switches), "section_insulators": shift(el.section_insulators),
        "feeders": feeders, "tracks": tr})
    line = Line.model_construct(**{**dict(topology.line), "length_km": b - a, "electrical": new_el,
                                   "stations": [], "curves": [], "gradients": []})
    return Topology(line, topology.source + " (simplified)"), a * 1000.0, (b - a) * 1000.0
