"""Checks of a station area's track graph that need the line or the whole graph: boundary tracks and km,
platforms no train can reach from a boundary (on :class:`railnet.model.stationgraph.StationGraph`'s move graph),
feeders naming unknown substations, and contact lines with no feed. Each check returns (path, message) pairs."""

from __future__ import annotations

from railnet.model.trackgraph import TrackGraph, connections, contact_lines_joined, port_section


def track_graph_problems(tg: TrackGraph, track_ids: list[str], length_km: float,
                         line_substations: list[str] | None = None, line_has_electrical: bool = False
                         ) -> list[tuple[str, str]]:
    """(path, message) of what needs the line or the whole graph: boundary tracks and km, platforms that no
    train can reach from a boundary, feeders' substations and electrical sections without a feed."""
    out: list[tuple[str, str]] = []
    for i, b in enumerate(tg.boundaries):
        if b.track is None or b.km is None:
            continue
        if b.track not in track_ids:
            out.append((f"boundaries[{i}].track", f"unknown track {b.track!r}, expected one of {track_ids}"))
        if b.km > length_km + 1e-9:
            out.append((f"boundaries[{i}].km", f"beyond the end of the line (length_km {length_km}), got "
                                               f"{b.km}"))
    if tg.electrical is not None:
        out += electrical_problems(tg, line_substations, line_has_electrical)
    if tg.boundaries:
        from railnet.model.stationgraph import StationGraph  # networkx only for station areas

        reach = StationGraph(tg).reachable_sections()
        for i, p in enumerate(tg.platforms):
            if p.section not in reach:
                out.append((f"platforms[{i}].section", f"platform {p.id!r} on section {p.section!r} cannot "
                                                       "be reached from any boundary"))
    return out


def electrical_problems(tg: TrackGraph, line_substations: list[str] | None, line_has_electrical: bool
                        ) -> list[tuple[str, str]]:
    """Feeders naming unknown substations; electrical sections with no feed (no feeder, not joined to a fed
    section, not joined to the line at a boundary)."""
    el = tg.electrical
    assert el is not None
    out: list[tuple[str, str]] = []
    known = [s.id for s in el.substations] + list(line_substations or [])
    for i, f in enumerate(el.feeders):
        if f.substation not in known:
            out.append((f"electrical.feeders[{i}].substation", f"unknown substation {f.substation!r}, expected "
                                                                f"one of {known}"))
    esec = {s.id: s.electrical_section for s in tg.sections}
    parent: dict[str, str] = {s: s for s in esec}  # track sections whose contact lines are one conductor

    def find(x: str) -> str:
        while parent[x] != x:
            x = parent[x]
        return x

    for a, b in connections(tg):
        sa, sb = port_section(a), port_section(b)
        if contact_lines_joined(el, esec[sa], esec[sb]):
            parent[find(sa)] = find(sb)
    fed = {find(f.section) for f in el.feeders}
    if line_has_electrical:
        fed |= {find(port_section(b.port)) for b in tg.boundaries
                if b.track is not None and b.id not in el.insulated_boundaries}
    for k, s in enumerate(tg.sections):
        if find(s.id) not in fed:
            out.append((f"sections[{k}].electrical_section", f"the contact line of section {s.id!r} (electrical "
                                                              f"section {s.electrical_section!r}) has no feed: no "
                                                              "feeder, not joined to a fed section or to the line"))
            fed.add(find(s.id))  # one message per unfed group of tracks
    return out
