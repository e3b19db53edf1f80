"""Compiled itineraries laid end to end on one virtual linear line, so the unchanged 1-D engine runs them.

Itinerary k gets the chainage window [offset_k, offset_k + length_k] on a single track ``VIRTUAL_TRACK``; the
windows are separated by level, straight gaps longer than any train. The line's gradients and curves in window
k are itinerary k's profiles in ``s``; its Route starts at ``offset_k`` running towards increasing chainage. The
engine's chainage of a train is then ``offset_k + s`` and :meth:`VirtualLine.locate` maps it back to
(section, offset) on the track graph.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from railnet.driving.route import Route
from railnet.model.line import Line, Topology
from railnet.stations.itinerary import CompiledItinerary

VIRTUAL_TRACK = "station"
KM = 1000.0


@dataclass
class VirtualLine:
    topology: Topology
    offsets_m: np.ndarray
    itineraries: list[CompiledItinerary]
    routes: list[Route]

    def locate(self, k: int, chainage_m: float) -> tuple[str, float]:
        """(section, offset_m) of train k's head at engine chainage ``chainage_m``."""
        return self.itineraries[k].locate(chainage_m - float(self.offsets_m[k]))


def virtual_line(its: list[CompiledItinerary], gap_m: float = 2000.0, name: str = "station area") -> VirtualLine:
    """One linear topology holding every itinerary's profile in its own chainage window (km to 1 mm)."""
    offsets, grads, curves, o = [], [], [], 0.0
    for it in its:
        o = round(o, 3)
        offsets.append(o)
        z = np.diff(it.elev_z_m)
        x = it.elev_s_m
        for a, b, dz in zip(x[:-1], x[1:], z, strict=True):
            if b > a:
                grads.append([round((o + a) / KM, 6), 1000.0 * dz / (b - a)])
        grads.append([round((o + x[-1]) / KM, 6), 0.0])
        for a, b, r in zip(it.curve_s_m[:-1], it.curve_s_m[1:], it.curve_r_m[:-1], strict=True):
            if np.isfinite(r) and b > a:
                curves.append({"from_km": round((o + a) / KM, 6), "to_km": round((o + b) / KM, 6), "radius_m": r})
        o += it.length_m + gap_m
    length_km = round(o / KM, 6)
    dedup: list[list[float]] = []
    for g in grads:  # keep the last entry per km (an empty piece at a window's end)
        if dedup and g[0] <= dedup[-1][0]:
            dedup[-1] = g
        else:
            dedup.append(g)
    line = Line(name=name, length_km=length_km, tracks=[{"id": VIRTUAL_TRACK, "direction": "increasing"}],
                gradients=[tuple(g) for g in dedup], curves=curves)
    routes = [replace(it.route, track=VIRTUAL_TRACK, start_chainage_m=off) for it, off in zip(its, offsets,
                                                                                             strict=True)]
    return VirtualLine(Topology(line, name), np.array(offsets), its, routes)
