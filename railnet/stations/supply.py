"""The station area's DC network as the engine's supply for trains on the virtual line (railnet.stations.run)."""

from __future__ import annotations

import numpy as np

from railnet.engine.placement import Placement
from railnet.engine.supply import NetworkSupply
from railnet.stations.graph import exit_port


class StationSupply(NetworkSupply):
    """The station area's DC network (with its line) for trains on the virtual line: each solve places every
    train's head on the contact line of the track section under it (railnet.stations.power)."""

    def __init__(self, parts, cfg, ids: list[str]):
        from railnet.stations.power import section_bases, station_track

        super().__init__(parts.area, [station_track(parts.itineraries[0].steps[0].section)] * len(ids),
                         cfg.power_options, cfg.limiter_tau_s, cfg.limiter_gain, [], {}, ids, cfg.storage_source)
        self.parts = parts
        self.bases = section_bases(parts.graph.tg)
        secs = list(parts.graph.sections)
        sec_ti = dict(zip(secs, self.net.track_index([station_track(x) for x in secs]).tolist(), strict=True))
        pieces = [(it.piece_s0_m.tolist(), [sec_ti[st.section] for st in it.steps],
                   [self.bases[st.section] + float(o) for st, o in zip(it.steps, it.piece_off0_m, strict=True)],
                   it.piece_sign.tolist()) for it in parts.itineraries]
        # a run on the line before the graph: (length [m], network track, chainage at s = 0 [m], sign) or None
        prefix = [None if (p := it.prefix) is None else
                  (p.length_m, int(self.net.track_index([p.track])[0]), p.start_m, p.sign)
                  for it in parts.itineraries]
        suffix = [self._runout(it, sec_ti) for it in parts.itineraries]
        self.placement = _placement(pieces, parts.virtual.offsets_m, prefix, suffix)  # each solve places by it

    def _runout(self, it, sec_ti: dict[str, int]) -> tuple[float, int, float, float] | None:
        """Beyond the graph's edge (s > s_edge): on the line's track joined there (network track, chainage at the
        edge [m], sign), or, at a boundary with no line, held at the edge (sign 0)."""
        if it.runout_m <= 0.0:
            return None
        st = it.steps[-1]
        s_edge = it.route.length_m - it.runout_m
        b = self.parts.graph.boundary_at(exit_port(st.section, st.direction))
        if b.track is not None and b.km is not None:
            return (s_edge, int(self.net.track_index([b.track])[0]), b.km * 1000.0,
                    1.0 if b.line_towards == "increasing" else -1.0)
        off = self.parts.graph.sections[st.section].length_m if st.direction == "up" else 0.0
        return s_edge, sec_ti[st.section], self.bases[st.section] + off, 0.0


def _placement(pieces, offsets_m: np.ndarray, prefix, suffix) -> Placement:
    """The trains' piecewise maps (see :class:`railnet.engine.placement.Placement`; every train has pieces)."""
    n, k = len(pieces), max(len(p[0]) for p in pieces)
    pl = Placement(np.array([len(p[0]) for p in pieces], dtype=np.int64), np.asarray(offsets_m, dtype=float).copy(),
                   np.zeros((n, k)), np.zeros((n, k), np.int64), np.zeros((n, k)), np.zeros((n, k)),
                   np.full(n, -np.inf), np.zeros(n, np.int64), np.zeros(n), np.zeros(n),
                   np.full(n, np.inf), np.zeros(n, np.int64), np.zeros(n), np.zeros(n))
    for i, (s0, tix, x0, sign) in enumerate(pieces):
        m = len(s0)
        pl.s0_m[i, :m], pl.ti[i, :m], pl.x0_m[i, :m], pl.sign[i, :m] = s0, tix, x0, sign
        if (pre := prefix[i]) is not None:
            pl.pre_len_m[i], pl.pre_ti[i], pl.pre_x0_m[i], pl.pre_sign[i] = pre
        if (post := suffix[i]) is not None:
            pl.post_s_m[i], pl.post_ti[i], pl.post_x0_m[i], pl.post_sign[i] = post
    return pl
