"""A station area in the engine: its DC network as the supply (trains placed piece by piece along their
itineraries, :mod:`railnet.engine.placement`), its interlocking in the step's signalling hooks, and its outputs.
The component itself (graph, itineraries, interlocking, placement data) is railnet.stations'; this module is
where the one engine takes it in."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from railnet.engine.placement import Placement
from railnet.engine.supply import NetworkSupply
from railnet.stations.placement import AreaPlacement, area_placement

if TYPE_CHECKING:
    from railnet.results import Results
    from railnet.stations.control import StationControl
    from railnet.stations.load import StationParts


class StationSupply(NetworkSupply):
    """The station area's DC network (with its line) for trains on the virtual line: each solve places every
    train's head on the contact line of the track section under it (railnet.stations.power)."""

    def __init__(self, parts: StationParts, cfg: Any, ids: list[str]):
        area = area_placement(parts)
        super().__init__(parts.area, [area.first_track] * len(ids), cfg.power_options, cfg.limiter_tau_s,
                         cfg.limiter_gain, [], {}, ids, cfg.storage_source)
        self.placement = _placement(area, self.net.track_index)  # each solve places by it


def _placement(area: AreaPlacement, track_index) -> Placement:
    """The trains' piecewise maps (see :class:`railnet.engine.placement.Placement`; every train has pieces), the
    named tracks of ``area`` turned into the network's indices by ``track_index``."""
    ti = lambda name: int(track_index([name])[0])  # noqa: E731
    trains = area.trains
    n, k = len(trains), max(len(t.s0_m) for t in trains)
    pl = Placement(np.array([len(t.s0_m) for t in trains], dtype=np.int64),
                   np.asarray(area.offsets_m, dtype=float).copy(),
                   np.zeros((n, k)), np.zeros((n, k), np.int64), np.zeros((n, k)), np.zeros((n, k)),
                   np.full(n, -np.inf), np.zeros(n, np.int64), np.zeros(n), np.zeros(n),
                   np.full(n, np.inf), np.zeros(n, np.int64), np.zeros(n), np.zeros(n))
    for i, t in enumerate(trains):
        m = len(t.s0_m)
        pl.s0_m[i, :m], pl.ti[i, :m] = t.s0_m, track_index(t.tracks)
        pl.x0_m[i, :m], pl.sign[i, :m] = t.x0_m, t.sign
        if (pre := t.prefix) is not None:
            pl.pre_len_m[i], pl.pre_ti[i], pl.pre_x0_m[i], pl.pre_sign[i] = pre[0], ti(pre[1]), pre[2], pre[3]
        if (post := t.runout) is not None:
            pl.post_s_m[i], pl.post_ti[i], pl.post_x0_m[i], pl.post_sign[i] = post[0], ti(post[1]), post[2], post[3]
    return pl


def station_outputs(res: Results, parts: StationParts, ctl: StationControl, end_s: float) -> None:
    """The station's tables (route, section and platform occupancy) and summary.json ``station`` on ``res``; the
    component rides on it (``res.station``) for the figures of railnet.report.run_figures."""
    try:
        stops = res.stops
    except (AttributeError, KeyError):
        stops = None
    from railnet.stations.control import occupancy_tables

    for name, df in occupancy_tables(ctl, stops, end_s).items():
        res.set_table(name, df)
    res.summary["station"] = ctl.summary()
    res.station = parts
