"""A scenario ready to run: the validated input (railnet.io.loader) with its vehicles compiled to SI parameters
(railnet.physics), and the checks ``validate`` makes exactly as ``run`` does (the run's time and step bound).

``run``, ``validate`` and :func:`railnet.load_scenario` go through here, so both accept the same files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from railnet.errors import InputError, Problem
from railnet.io.loader import ScenarioInput, infer_kind, load_topology, load_vehicle, read_scenario
from railnet.io.yamlio import read_yaml
from railnet.model.line import Topology
from railnet.model.rollingstock import Vehicle
from railnet.model.scenario import ScenarioFile
from railnet.physics.vehicle import VehicleParams

if TYPE_CHECKING:
    from railnet.stations.load import StationParts


@dataclass
class Scenario:
    """A validated scenario with its topology and compiled vehicles."""

    spec: ScenarioFile
    topology: Topology
    vehicles: dict[str, VehicleParams]
    source: str
    vehicle_models: dict[str, Vehicle] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)  # unusual values: printed, not refused
    station: StationParts | None = None  # a station area's component (railnet.stations.load), run by the engine

    @property
    def dt_s(self) -> float:
        return self.spec.dt_s


def compile_scenario(inp: ScenarioInput) -> Scenario:
    """The vehicles of a validated scenario compiled for their supply system and power figures (SI units)."""
    vehicles = {}
    for key, veh in inp.vehicle_models.items():
        ref = inp.spec.vehicles[key]
        vehicles[key] = VehicleParams.from_model(
            veh, ref.supply_system, None if ref.traction_power_kw is None else ref.traction_power_kw * 1e3,
            None if ref.auxiliary_power_kw is None else ref.auxiliary_power_kw * 1e3)
    return Scenario(inp.spec, inp.topology, vehicles, inp.source, dict(inp.vehicle_models), list(inp.warnings))


def load_scenario(path: str | Path) -> Scenario:
    """Read, validate and compile a scenario with its topology and vehicles (paths relative to the scenario)."""
    if _is_station_scenario(path):  # traffic through a station area's track graph (railnet.stations)
        from railnet.stations.load import load_station_scenario

        st = load_station_scenario(path)
        scn = Scenario(st.spec, st.topology, st.vehicles, str(path), {}, station=st.station)
        scn.warnings += platform_warnings(scn)
        return scn
    return compile_scenario(read_scenario(path))


def platform_warnings(scn: Scenario) -> list[Problem]:
    """A station service stopping at a platform shorter than its train: a warning (its tail stands beyond the
    platform's end; an expert may mean it, selective door opening), per service and platform once."""
    parts = scn.station
    if parts is None:
        return []
    spec = parts.file
    lengths = {p.id: p.to_m - p.from_m for p in parts.graph.tg.platforms}
    out = []
    for i, (s, train_m) in enumerate(zip(spec.station_services, parts.lengths_m, strict=True)):
        named = [(f"station_services[{i}].stops[{k}].platform", st.platform) for k, st in enumerate(s.stops)]
        named += [(f"station_services[{i}].{f}", getattr(s, f)) for f in ("start_platform", "end_platform")]
        for where, pid in named:
            if pid in lengths and lengths[pid] < train_m:
                out.append(Problem(scn.source, where, f"warning: platform {pid} is {lengths[pid]:g} m long, shorter "
                                                      f"than the train of service {s.id} ({train_m:g} m): its "
                                                      "tail stands beyond the platform"))
    return out


def _is_station_scenario(path: str | Path) -> bool:
    try:
        data = read_yaml(path)
    except InputError:
        return False  # read_scenario names the problem
    from railnet.stations.scenario import is_station_scenario

    return is_station_scenario(data)


MAX_TRAIN_STEPS = 500_000_000  # train-steps per run (runs x their least running time / dt_s): a work bound
# wall time per train-step of that lower bound, measured on the bundled Direttissima day (64 services, signalling
# on, dt 1 s: 207,000 train-steps in 16.7 s on a shared 2-core machine); an estimate within a factor of ~3
WALL_PER_TRAIN_STEP_S = 80e-6


@dataclass(frozen=True)
class RunSize:
    """How big a run is before it starts: runs, the clock's horizon [s] and steps, and train-steps (each run's
    least time on the line, departure to its earliest end, over the step: a lower bound of the work)."""

    runs: int
    horizon_s: float  # until_s, or (until_given False) the latest earliest end: the clock runs at least that long
    steps: int
    train_steps: float
    until_given: bool = False

    @property
    def estimate_s(self) -> float:
        """Rough wall time [s] of the simulation (``WALL_PER_TRAIN_STEP_S``)."""
        return self.train_steps * WALL_PER_TRAIN_STEP_S

    def __str__(self) -> str:
        est = self.estimate_s
        when = f"{est / 60:.0f} min" if est >= 90 else f"{est:.0f} s"
        span = "up to" if self.until_given else "at least"
        runs = f"{self.runs:,} run{'' if self.runs == 1 else 's'}"
        return (f"{runs}, {span} {self.horizon_s:,.0f} s simulated ({self.steps:,} steps), at least "
                f"{self.train_steps:,.0f} train-steps: about {when} to simulate (a rough estimate)")


def check_budget(scn: Scenario, dt_s: float | None = None, until_s: float | None = None) -> RunSize:
    """The run's time, step and work bounds as ``run`` checks them before any work (railnet.engine.clock), with
    the scenario's ``dt_s`` and ``until_s`` unless given: ``validate`` rejects what ``run`` would. Returns the
    run's size."""
    from railnet.driving.plan import build_route
    from railnet.engine.clock import check_budget as budget
    from railnet.engine.clock import end_tick
    from railnet.engine.core import earliest_end_s

    runs = scn.spec.runs
    dt = float(dt_s if dt_s is not None else scn.spec.dt_s)
    until = until_s if until_s is not None else scn.spec.until_s
    station = getattr(scn, "station", None)
    if station is not None:  # a station scenario's runs on its virtual line (their length and dwells, as the engine)
        routes = list(station.virtual.routes)
    else:
        routes = [build_route(scn.topology, r, scn.vehicles[r.vehicle], scn.source, i) for i, r in enumerate(runs)]
    ends = earliest_end_s(routes, [scn.vehicles[r.vehicle] for r in runs], [r.depart_s for r in runs])
    horizon = budget(scn.source, dt, until, ends)
    last = min(horizon, max(ends, default=0.0))
    train_steps = sum(max(0.0, min(e, horizon) - r.depart_s) for e, r in zip(ends, runs, strict=True)) / dt
    if train_steps > MAX_TRAIN_STEPS:
        raise InputError.single(scn.source, "runs", f"{len(runs):,} runs give at least {train_steps:,.0f} "
                                f"train-steps at dt_s {dt:g} s, more than the work bound of a run, "
                                f"{MAX_TRAIN_STEPS:,}; use fewer runs, a larger dt_s or a shorter until_s")
    shown = last if until is None else horizon
    return RunSize(len(runs), shown, end_tick(shown, dt), train_steps, until is not None)


def validate_file(path: str | Path, warnings: list[Problem] | None = None) -> str:
    """Validate any input file, inferring its kind; returns the kind or raises InputError. Warnings about unusual
    values (railnet.model.plausible) are appended to ``warnings``."""
    from railnet.model.plausible import line_warnings, vehicle_warnings

    data = read_yaml(path)
    kind = infer_kind(data)
    found: list[Problem] = []
    if kind == "scenario":
        scn = load_scenario(path)
        found = list(scn.warnings)
        check_budget(scn)  # the bounds `run` checks before any work, station scenarios included
    elif kind == "topology":
        found = line_warnings(load_topology(path).line, str(path))
    elif kind == "rollingstock":
        found = vehicle_warnings(load_vehicle(path), str(path))
    elif kind == "etcs_frame":
        from railnet.signalling.frame import load_frame

        load_frame(path)
    else:
        raise InputError.single(str(path), "", "cannot tell what this file is: expected a scenario (with 'runs'), "
                                               "a topology (with 'tracks' and 'length_km'), rolling stock (with "
                                               "'traction' and 'resistance') or an ETCS frame (with 'train' and "
                                               "'target')")
    if warnings is not None:
        warnings += found
    return kind
