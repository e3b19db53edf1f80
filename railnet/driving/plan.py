"""Build a :class:`Route` for each run of a scenario (stations, stops, limits, mission triggers)."""

from __future__ import annotations

import numpy as np

from railnet.driving.route import Route, braking_targets, limits_in_running_direction, mrsp_with_train_length
from railnet.errors import InputError
from railnet.model.line import Topology
from railnet.model.scenario import MissionProfile, Run, TimetableProfile
from railnet.physics.vehicle import VehicleParams
from railnet.units import KMH


def build_route(topo: Topology, run: Run, veh: VehicleParams, file: str = "<scenario>", index: int = 0) -> Route:
    """Route of ``run`` on ``topo`` for vehicle ``veh``; errors name ``runs[index]`` in ``file``."""
    p = run.profile
    where = f"runs[{index}].profile"
    if isinstance(p, TimetableProfile):
        c0 = topo.station(p.origin).stop_km(run.track) * 1000.0
        c1 = topo.station(p.destination).stop_km(run.track) * 1000.0
        direction = 1 if c1 > c0 else -1
        total = abs(c1 - c0)
        stops_s, dwell, names = [], [], []
        for j, st in enumerate(p.stops):
            s = direction * (topo.station(st.station).stop_km(run.track) * 1000.0 - c0)
            if not 0.0 < s < total:
                raise InputError.single(file, f"{where}.stops[{j}].station",
                                        f"{st.station!r} is not between {p.origin!r} and {p.destination!r}")
            if stops_s and s <= stops_s[-1]:
                raise InputError.single(file, f"{where}.stops[{j}].station",
                                        "stops must be listed in running order")
            stops_s.append(s)
            dwell.append(st.dwell_s)
            names.append(st.station)
        stops_s.append(total)
        dwell.append(0.0)
        names.append(p.destination)
        vcap = veh.max_speed_mps
        lo, hi, v = limits_in_running_direction(topo, run.track, direction, c0)
        brake_at, on_target, request = np.inf, False, np.nan
        brake_t, brake_after = np.inf, None
    else:
        assert isinstance(p, MissionProfile)
        c0 = p.start_km * 1000.0
        direction = 1 if p.direction == "increasing" else -1
        total = topo.length_m - c0 if direction > 0 else c0
        stops_s, dwell, names = [total], [0.0], ["end of line"]
        vcap = min(veh.max_speed_mps, p.target_speed_kmh * KMH)
        if p.respect_speed_limits:
            lo, hi, v = limits_in_running_direction(topo, run.track, direction, c0)
        else:
            lo, hi, v = np.array([-np.inf]), np.array([np.inf]), np.array([np.inf])
        brake_at = np.inf if p.brake_at_km is None else direction * (p.brake_at_km * 1000.0 - c0)
        brake_t = np.inf if p.brake_at_s is None else p.brake_at_s
        brake_after = p.brake_after_stop_of
        on_target = p.brake_at_km is None and p.brake_at_s is None and p.brake_after_stop_of is None
        request = p.braking_request
    ms, mv = mrsp_with_train_length(lo, hi, v, veh.length_m, vcap)
    ts, tv = braking_targets(ms, mv, np.array(stops_s))
    return Route(track=run.track, direction=direction, start_chainage_m=c0, length_m=total,
                 mrsp_s_m=ms, mrsp_v_mps=mv, target_s_m=ts, target_v_mps=tv,
                 stop_s_m=np.array(stops_s), stop_dwell_s=np.array(dwell), stop_names=names,
                 brake_at_s_m=brake_at, brake_on_target=on_target, braking_request=request,
                 brake_at_t_s=brake_t, brake_after_run=brake_after,
                 coast_s_m=np.full(len(stops_s), np.inf))
