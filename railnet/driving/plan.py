"""Build a :class:`Route` for each run of a scenario (stations, stops, limits, mission triggers)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from railnet.driving.route import Route, braking_targets, limits_in_running_direction, mrsp_with_train_length
from railnet.errors import InputError
from railnet.model.line import Topology
from railnet.model.scenario import MissionProfile, Run, TimetableProfile
from railnet.model.timetable import DrivingStyle
from railnet.physics.braking import eco_deceleration_mps2
from railnet.physics.vehicle import VehicleParams
from railnet.units import KMH


def styled_vehicle(veh: VehicleParams, style: DrivingStyle | None) -> VehicleParams:
    """The vehicle with the service deceleration a driving style asks for (the vehicle file is unchanged).

    A braking request r asks for r x the pneumatic brake's deceleration (maximum friction force over the
    inertial mass), the vehicle's full service braking without the electric brake. (``eco`` braking changes the
    route, not the vehicle: :func:`braking_deceleration`.)
    """
    if style is None:
        return veh
    if style.braking_deceleration_mps2 is not None:
        return replace(veh, service_deceleration_mps2=style.braking_deceleration_mps2)
    if style.braking_request is not None:
        return replace(veh, service_deceleration_mps2=style.braking_request * veh.pneumatic_max_n
                       / veh.inertial_mass_kg)
    return veh


def braking_deceleration(veh: VehicleParams, style: DrivingStyle | None) -> float | None:
    """The driver's own braking deceleration [m/s2] of a style, None for the vehicle's service deceleration.

    ``eco`` braking: the deceleration the electric brake alone sustains (railnet.physics.braking). It is the
    driver's, for the stops and speed limits of the route; ETCS train data and the driver's response to signals
    keep the vehicle's service deceleration (a restrictive aspect is braked for as every driver brakes for it).
    """
    if style is None or style.braking != "eco":
        return None
    return eco_deceleration_mps2(veh)


def eco_cruise(v_mps: np.ndarray, vcap_mps: float, style: DrivingStyle | None) -> tuple[np.ndarray, float]:
    """Line speed limits and the speed cap [m/s] with a style's eco cruise (a fraction of each limit, a maximum)."""
    if style is None:
        return v_mps, vcap_mps
    if style.cruise_fraction is not None:  # of the line speed, or of the vehicle's top speed where higher
        v_mps = np.minimum(v_mps, vcap_mps) * style.cruise_fraction
    if style.max_cruise_kmh is not None:
        vcap_mps = min(vcap_mps, style.max_cruise_kmh * KMH)
    return v_mps, vcap_mps


def build_route(topo: Topology, run: Run, veh: VehicleParams, file: str = "<scenario>", index: int = 0) -> Route:
    """Route of ``run`` on ``topo`` for vehicle ``veh``; errors name ``runs[index]`` in ``file``."""
    p = run.profile
    where = f"runs[{index}].profile"
    if isinstance(p, TimetableProfile):
        c0 = topo.station(p.origin).stop_km(run.track) * 1000.0
        c1 = topo.station(p.destination).stop_km(run.track) * 1000.0
        direction = 1 if c1 > c0 else -1
        total = abs(c1 - c0)
        stops_s, dwell, names, s_arr, s_dep = [], [], [], [], []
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
            s_arr.append(np.nan if st.arrival_s is None else st.arrival_s)
            s_dep.append(np.nan if st.departure_s is None else st.departure_s)
        stops_s.append(total)
        dwell.append(0.0)
        names.append(p.destination)
        s_arr.append(np.nan if p.arrival_s is None else p.arrival_s)
        s_dep.append(np.nan)
        lo, hi, v = limits_in_running_direction(topo, run.track, direction, c0)
        v, vcap = eco_cruise(v, veh.max_speed_mps, run.style)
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
    sched = isinstance(p, TimetableProfile) and p.scheduled
    return Route(track=run.track, direction=direction, start_chainage_m=c0, length_m=total,
                 mrsp_s_m=ms, mrsp_v_mps=mv, target_s_m=ts, target_v_mps=tv,
                 stop_s_m=np.array(stops_s), stop_dwell_s=np.array(dwell), stop_names=names,
                 brake_at_s_m=brake_at, brake_on_target=on_target, braking_request=request,
                 brake_at_t_s=brake_t, brake_after_run=brake_after,
                 coast_s_m=np.full(len(stops_s), np.inf),
                 sched_arrival_s=np.array(s_arr) if sched else None,
                 sched_departure_s=np.array(s_dep) if sched else None,
                 braking_deceleration_mps2=braking_deceleration(veh, run.style))
