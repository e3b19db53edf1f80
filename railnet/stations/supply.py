"""The station area's DC network as the engine's supply for trains on the virtual line (railnet.stations.run)."""

from __future__ import annotations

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
        self.sec_ti = dict(zip(secs, self.net.track_index([station_track(x) for x in secs]), strict=True))
        self.base_of = np.array([self.bases[x] for x in secs])
        self._steps = [(it, np.array([secs.index(st.section) for st in it.steps])) for it in parts.itineraries]

    def solve(self, loads, dt_s: float):
        x = np.zeros(self.n)
        ti = np.zeros(self.n, dtype=np.int64)
        offs = self.parts.virtual.offsets_m
        secs = list(self.sec_ti)
        for i in np.flatnonzero(loads.on_net):
            it, sec_ix = self._steps[i]
            s = float(loads.chainage_m[i] - offs[i])
            k = int(it.piece(s))
            ti[i] = self.sec_ti[secs[sec_ix[k]]]
            x[i] = self.base_of[sec_ix[k]] + it.piece_off0_m[k] + it.piece_sign[k] * (s - it.piece_s0_m[k])
        self.track_index = ti
        return super().solve(loads._replace(chainage_m=x), dt_s)
