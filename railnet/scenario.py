"""A scenario ready to run: the validated input (railnet.model.loader) with its vehicles compiled to SI parameters
(railnet.physics), and the checks ``validate`` makes exactly as ``run`` does (the run's time and step bound).

``run``, ``validate`` and :func:`railnet.load_scenario` go through here, so both accept the same files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from railnet.errors import InputError, Problem
from railnet.io.yamlio import read_yaml
from railnet.model.line import Topology
from railnet.model.loader import ScenarioInput, infer_kind, load_topology, load_vehicle, read_scenario
from railnet.model.rollingstock import Vehicle
from railnet.model.scenario import ScenarioFile
from railnet.physics.vehicle import VehicleParams


@dataclass
class Scenario:
    """A validated scenario with its topology and compiled vehicles."""

    spec: ScenarioFile
    topology: Topology
    vehicles: dict[str, VehicleParams]
    source: str
    vehicle_models: dict[str, Vehicle] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)  # unusual values: printed, not refused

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
        from railnet.stations.run import load_station_scenario

        return load_station_scenario(path)
    return compile_scenario(read_scenario(path))


def _is_station_scenario(path: str | Path) -> bool:
    try:
        data = read_yaml(path)
    except InputError:
        return False  # read_scenario names the problem
    from railnet.stations.scenario import is_station_scenario

    return is_station_scenario(data)


def check_budget(scn: Scenario) -> None:
    """The run's time and step bound as ``run`` checks it before any work (railnet.engine.clock), with the
    scenario's ``dt_s`` and ``until_s``: ``validate`` rejects what ``run`` would."""
    from railnet.driving.plan import build_route
    from railnet.engine.clock import check_budget as budget
    from railnet.engine.core import earliest_end_s

    runs = scn.spec.runs
    routes = [build_route(scn.topology, r, scn.vehicles[r.vehicle], scn.source, i) for i, r in enumerate(runs)]
    budget(scn.source, scn.spec.dt_s, scn.spec.until_s,
           earliest_end_s(routes, [scn.vehicles[r.vehicle] for r in runs], [r.depart_s for r in runs]))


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
        if getattr(scn, "station", None) is None:  # a station scenario's bound is the engine's, checked at run
            check_budget(scn)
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
