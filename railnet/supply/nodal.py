"""The line's nodal model for the post-run checks, read from railnet.power.network (graph and assembly, not
changed): live electrical nodes, the conductors' Laplacian, the substations' Norton sources, the contact-line
segments and where each substation feeds each track."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from railnet.power.network import Matrices, assemble, build_graph


@dataclass
class FeedPoint:
    """Where substation ``sub`` (index into ``sub_ids``) feeds track ``track``: the contact-line segments leaving
    the feeding node upwards (``up``, index into the segments, or -1) and downwards (``down``)."""

    sub: int
    track: str
    km: float
    up: int
    down: int


@dataclass
class Net:
    """Nodal model: ``m`` (railnet.power.network.Matrices), dense conductance ``G`` [S] with the substations'
    Norton conductances, the same without them (``L``), and per segment its conductance ``seg_g`` [S]."""

    m: Matrices
    G: np.ndarray
    L: np.ndarray
    seg_g: np.ndarray
    feeds: list[FeedPoint]

    @property
    def n(self) -> int:
        return self.m.n

    def seg_live(self) -> np.ndarray:
        return (self.m.seg_a >= 0) & (self.m.seg_b >= 0)

    def track_segments(self, track: str) -> np.ndarray:
        """Live segments of a track in chainage order."""
        ti = self.m.track_ids.index(track)
        return np.flatnonzero((self.m.seg_track == ti) & self.seg_live())


def build_net(topology: Any) -> Net:
    """The nodal model of a topology with an electrical part (InputError as railnet.power.network raises)."""
    m = assemble(build_graph(topology))
    G = m.G.toarray()
    L = G.copy()
    np.add.at(L, (m.sub_node, m.sub_node), -1.0 / m.sub_r_ohm)
    seg_g = 1.0 / (m.seg_r_per_m * (m.seg_x1 - m.seg_x0))
    el = topology.line.electrical
    live = (m.seg_a >= 0) & (m.seg_b >= 0)
    feeds: list[FeedPoint] = []
    for s in el.substations:
        si = m.sub_ids.index(s.id)
        if m.sub_node[si] < 0:
            continue
        x = round(s.km * 1000.0, 6)
        for t in el.tracks_at(s.tracks, s.km, topology.track_ids, topology.line.length_km):
            ti = m.track_ids.index(t)
            on = live & (m.seg_track == ti)
            up = np.flatnonzero(on & (np.abs(m.seg_x0 - x) < 1e-6))
            down = np.flatnonzero(on & (np.abs(m.seg_x1 - x) < 1e-6))
            feeds.append(FeedPoint(si, t, float(s.km), int(up[0]) if len(up) else -1,
                                   int(down[0]) if len(down) else -1))
    return Net(m, G, L, seg_g, feeds)
