"""The station area's DC network as the engine's supply for trains on the virtual line (railnet.stations.run)."""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

from railnet.engine.supply import NetworkSupply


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
        # per train, per piece of its itinerary (plain floats: a few trains per solve, looked up by bisection):
        # where the piece starts in s [m], its section's network track, (section base + offset there) [m], sign
        self._pieces = [(it.piece_s0_m.tolist(), [sec_ti[st.section] for st in it.steps],
                         [self.bases[st.section] + float(o) for st, o in zip(it.steps, it.piece_off0_m, strict=True)],
                         it.piece_sign.tolist()) for it in parts.itineraries]
        self._offsets = parts.virtual.offsets_m.tolist()
        # a run on the line before the graph: (length [m], network track, chainage at s = 0 [m], sign) or None
        self._prefix = [None if (p := it.prefix) is None else
                        (p.length_m, int(self.net.track_index([p.track])[0]), p.start_m, p.sign)
                        for it in parts.itineraries]
        self._suffix = [self._runout(it, sec_ti) for it in parts.itineraries]
        self._ti = np.zeros(self.n, dtype=np.int64)

    def _runout(self, it, sec_ti: dict[str, int]) -> tuple[float, int, float, float] | None:
        """Beyond the graph's edge (s > s_edge): on the line's track joined there (network track, chainage at the
        edge [m], sign), or, at a boundary with no line, held at the edge (sign 0)."""
        if it.runout_m <= 0.0:
            return None
        st = it.steps[-1]
        port = f"{st.section}:{'end' if st.direction == 'up' else 'start'}"
        s_edge = it.route.length_m - it.runout_m
        b = next(x for x in self.parts.graph.tg.boundaries if x.port == port)
        if b.track is not None and b.km is not None:
            return (s_edge, int(self.net.track_index([b.track])[0]), b.km * 1000.0,
                    1.0 if b.line_towards == "increasing" else -1.0)
        off = self.parts.graph.sections[st.section].length_m if st.direction == "up" else 0.0
        return s_edge, sec_ti[st.section], self.bases[st.section] + off, 0.0

    def solve(self, loads, dt_s: float):
        x = np.zeros(self.n)
        ti = self._ti
        chain = loads.chainage_m
        for i in np.flatnonzero(loads.on_net).tolist():
            s0, tix, x0, sign = self._pieces[i]
            s = float(chain[i]) - self._offsets[i]
            pre = self._prefix[i]
            if pre is not None and s < pre[0]:  # still on the line
                ti[i] = pre[1]
                x[i] = pre[2] + pre[3] * s
                continue
            post = self._suffix[i]
            if post is not None and s > post[0]:  # running out beyond the edge
                ti[i] = post[1]
                x[i] = post[2] + post[3] * (s - post[0])
                continue
            k = min(max(bisect_right(s0, s) - 1, 0), len(s0) - 1)  # CompiledItinerary.piece
            ti[i] = tix[k]
            x[i] = x0[k] + sign[k] * (s - s0[k])
        self.track_index = ti
        return super().solve(loads._replace(chainage_m=x), dt_s)
