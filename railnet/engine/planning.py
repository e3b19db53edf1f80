"""Route planning before a run: each run's route, with coasting points and cruise caps that spend its running-time
supplement, found by simulating its sections alone (railnet.driving.coasting).

Planning costs scale with the distinct sections, not with the services: a section plan is keyed by everything it
depends on (railnet.driving.plan_cache) and made once per run, and once per version of railnet on a machine (on
disk). The retiming after each departure reads the plan's variants (``Route.coast_tables``) at run time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from railnet.driving.coasting import (
    SectionPlan,
    SegmentTimer,
    coasting_points,
    section_plan,
    section_targets,
    timetable_coasting,
)
from railnet.driving.plan import build_route, styled_vehicle
from railnet.driving.plan_cache import PlanCache, content_digest, environment, plans_dir
from railnet.driving.route import Route
from railnet.engine.core import Engine, EngineConfig
from railnet.model.scenario import TimetableProfile
from railnet.physics.vehicle import VehicleParams
from railnet.scenario import Scenario


def segment_runner(scn: Scenario, veh: VehicleParams, dt_s: float, curve_formula: str, supply: str = "auto"
                   ) -> Callable[[Route, float | None], tuple[float, float]]:
    """Simulate one segment alone within ``until_s`` (None: the engine's bound): (running time [s], running
    position [m] where top speed is first reached)."""

    def run_segment(route: Route, until_s: float | None) -> tuple[float, float]:
        cfg = EngineConfig(dt_s=dt_s, record=True, curve_formula=curve_formula, until_s=until_s, source=scn.source,
                           supply=supply)
        out = Engine(scn.topology, [veh], [route], [0.0], ["segment"], cfg).run()
        t = float(out.arrival_s[0]) if np.isfinite(out.arrival_s[0]) else np.inf
        tr = out.trains.read()
        v = tr["speed_mps"].to_numpy()
        first_top = int(np.argmax(v >= 0.995 * v.max())) if len(v) else 0
        s_top = float(abs(tr["position_m"].to_numpy()[first_top] - route.start_chainage_m)) if len(v) else 0.0
        return t, s_top
    return run_segment


def _encode_plan(p: tuple[float, float, SectionPlan]) -> dict[str, np.ndarray]:
    x, cap, plan = p
    return {"x_cap": np.array([x, cap], dtype=float), "time_s": plan.time_s, "coast_s_m": plan.coast_s_m,
            "cap_mps": plan.cap_mps, "family": plan.family}


def _decode_plan(a: dict[str, np.ndarray]) -> tuple[float, float, SectionPlan]:
    x, cap = (float(v) for v in a["x_cap"])
    return x, cap, SectionPlan(a["time_s"], a["coast_s_m"], a["cap_mps"], a["family"])


class Planner:
    """Plans of one scenario's runs: section runs memoised per vehicle and style, plans per distinct section."""

    def __init__(self, scn: Scenario, dt_s: float, cache: PlanCache | None = None):
        self.scn, self.dt_s = scn, dt_s
        self.cache = cache if cache is not None else PlanCache(plans_dir())
        self.timers: dict[str, SegmentTimer] = {}
        # what every plan of this scenario depends on besides the section, its target and the vehicle
        self.context = content_digest(environment(), scn.topology.line, float(dt_s), scn.spec.curve_formula)

    def section_runs(self) -> int:
        """Sections simulated so far (memo misses of every timer)."""
        return sum(t.runs for t in self.timers.values())

    def scheduled(self, route: Route, veh: VehicleParams, depart_s: float) -> Route:
        """A timetabled run's route driven to its scheduled times, each section's plan attached for retiming.

        A route with its own (eco) braking deceleration keeps it only where the timetable leaves time for it: if
        a section's minimum running time with it exceeds the scheduled time, the run brakes at the vehicle's
        service deceleration (decided per run, before it runs).
        """
        # section runs are memoised per vehicle and braking deceleration (eco and service runs differ)
        vkey = content_digest(self.context, veh, route.braking_deceleration_mps2)

        def plan_section(seg: Route, target_s: float) -> tuple[float, float, SectionPlan]:
            def make() -> tuple[float, float, SectionPlan]:
                timer = self.timers.get(vkey)
                if timer is None:  # planned with an ideal supply: the section alone, not the line's load
                    timer = self.timers[vkey] = SegmentTimer(segment_runner(
                        self.scn, veh, self.dt_s, self.scn.spec.curve_formula, supply="ideal"), veh.max_speed_mps)
                return section_plan(seg, target_s, timer)
            return self.cache.get(content_digest("section_plan", vkey, seg, float(target_s)), make, _encode_plan,
                                  _decode_plan)

        targets = section_targets(route, depart_s)
        planned, plans = timetable_coasting(route, targets, plan_section)
        if route.braking_deceleration_mps2 is not None and any(
                np.isfinite(t) and p.time_s[0] > t for p, t in zip(plans, targets, strict=True)):
            return self.scheduled(replace(route, braking_deceleration_mps2=None), veh, depart_s)
        return replace(planned, coast_tables=plans)

    def supplement(self, route: Route, veh: VehicleParams, percent: float) -> Route:
        """A run with a running-time supplement [%] spent by coasting (sections run on the line's network)."""
        key = content_digest("coasting_points", self.context, veh, route, float(percent))
        runner = segment_runner(self.scn, veh, self.dt_s, self.scn.spec.curve_formula)
        pts = self.cache.get(key, lambda: coasting_points(route, percent, runner), lambda a: {"points": a},
                             lambda d: np.asarray(d["points"], dtype=float))
        return replace(route, coast_s_m=pts)


def plan_routes(scn: Scenario, dt_s: float, planner: Planner | None = None) -> list[Route]:
    """Routes of every run, with coasting points where a running-time supplement is asked for."""
    planner = planner if planner is not None else Planner(scn, dt_s)
    routes = []
    for i, run in enumerate(scn.spec.runs):
        veh = styled_vehicle(scn.vehicles[run.vehicle], run.style)
        route = build_route(scn.topology, run, veh, scn.source, i)
        p = run.profile
        extra = run.style.supplement_percent if run.style is not None else None
        if isinstance(p, TimetableProfile) and p.scheduled:
            route = planner.scheduled(route, veh, run.depart_s)
        elif isinstance(p, TimetableProfile) and (p.supplement_percent > 0 or extra):
            route = planner.supplement(route, veh, extra or p.supplement_percent)
        routes.append(route)
    return routes


def station_routes(scn: Scenario, dt_s: float) -> list[Route]:
    """A station run's routes: the services' routes on the virtual line (railnet.stations) driven to their
    scheduled running times as a line timetable's are (coasting points and cruise caps of each section, and the
    plans for retiming at each departure): without them every service ran at minimum time and stood early."""
    parts = scn.station
    assert parts is not None
    planner = Planner(scn, dt_s)
    out = []
    for run, r in zip(scn.spec.runs, parts.virtual.routes, strict=True):
        timed = r.sched_arrival_s is not None and np.isfinite(r.sched_arrival_s).any()
        out.append(planner.scheduled(r, scn.vehicles[run.vehicle], run.depart_s) if timed else r)
    return out
