"""Where the trains of a station run sit on the area's DC network, as data for the engine's placement map
(:class:`railnet.engine.placement.Placement`): each train's pieces of contact line along its itinerary (the
station sections' pseudo-tracks of railnet.stations.power, with the position of each piece's start), the run on a
line track before the graph and beyond its edge. Tracks are named; the engine turns names into its network's
track indices."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railnet.model.stationgraph import exit_port
from railnet.stations.itinerary import CompiledItinerary
from railnet.stations.load import StationParts
from railnet.stations.power import section_bases, station_track

Run = tuple[float, str, float, float]  # (s [m], network track, chainage [m], sign); see TrainPlacement


@dataclass(frozen=True)
class TrainPlacement:
    """One train's map from its running position s [m] on its itinerary to (network track, chainage [m]).

    ``s0_m``, ``tracks``, ``x0_m``, ``sign``: the pieces (piece k from s0_m[k], on tracks[k] at
    ``x0_m[k] + sign[k] * (s - s0_m[k])``); ``prefix``: (length [m], line track, chainage at s = 0, sign) of a run
    on the line before the graph, or None; ``runout``: (s at the graph's edge, track, chainage there, sign) of the
    run beyond it (sign 0: held at the edge of a boundary with no line), or None."""

    s0_m: list[float]
    tracks: list[str]
    x0_m: list[float]
    sign: list[float]
    prefix: Run | None
    runout: Run | None


@dataclass(frozen=True)
class AreaPlacement:
    """Every train's :class:`TrainPlacement`, their offsets on the virtual line [m], and the network track the
    trains are put on before their first solve."""

    first_track: str
    offsets_m: np.ndarray
    trains: list[TrainPlacement]


def area_placement(parts: StationParts) -> AreaPlacement:
    """The placement data of a station run's trains (see the module doc)."""
    bases = section_bases(parts.graph.tg)
    trains = []
    for it in parts.itineraries:
        pieces_x0 = [bases[st.section] + float(o) for st, o in zip(it.steps, it.piece_off0_m, strict=True)]
        p = it.prefix
        prefix = None if p is None else (p.length_m, p.track, p.start_m, p.sign)
        trains.append(TrainPlacement(it.piece_s0_m.tolist(), [station_track(st.section) for st in it.steps],
                                     pieces_x0, it.piece_sign.tolist(), prefix, _runout(parts, it, bases)))
    return AreaPlacement(station_track(parts.itineraries[0].steps[0].section), parts.virtual.offsets_m, trains)


def _runout(parts: StationParts, it: CompiledItinerary, bases: dict[str, float]) -> Run | None:
    """Beyond the graph's edge (s > s_edge): on the line's track joined there (track, chainage at the edge [m],
    sign), or, at a boundary with no line, held at the edge (sign 0)."""
    if it.runout_m <= 0.0:
        return None
    st = it.steps[-1]
    s_edge = it.route.length_m - it.runout_m
    b = parts.graph.boundary_at(exit_port(st.section, st.direction))
    if b.track is not None and b.km is not None:
        return s_edge, b.track, b.km * 1000.0, 1.0 if b.line_towards == "increasing" else -1.0
    off = parts.graph.sections[st.section].length_m if st.direction == "up" else 0.0
    return s_edge, station_track(st.section), bases[st.section] + off, 0.0
