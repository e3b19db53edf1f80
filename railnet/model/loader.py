"""Loading input files: kind inference, validation, cross-references between files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from railnet import paths
from railnet.errors import InputError, Problem
from railnet.io.yamlio import read_yaml
from railnet.model.base import validate
from railnet.model.line import Line, Topology
from railnet.model.rollingstock import Vehicle
from railnet.model.scenario import MissionProfile, ScenarioFile, TimetableProfile
from railnet.physics.vehicle import VehicleParams

KINDS = ("scenario", "topology", "rollingstock", "etcs_frame")


def infer_kind(data: Any) -> str | None:
    """Guess what a parsed YAML document is from its keys."""
    if not isinstance(data, dict):
        return None
    if "runs" in data:
        return "scenario"
    if "tracks" in data or "length_km" in data:
        return "topology"
    if "traction" in data or "resistance" in data:
        return "rollingstock"
    if "train" in data and "target" in data:
        return "etcs_frame"
    return None


def load_topology(path: str | Path) -> Topology:
    """Read and validate a topology (line) file."""
    data = read_yaml(path)
    return Topology(validate(Line, data, str(path)), str(path))


def load_vehicle(path: str | Path) -> Vehicle:
    """Read and validate a rolling-stock file."""
    return validate(Vehicle, read_yaml(path), str(path))


@dataclass
class Scenario:
    """A validated scenario with its topology and compiled vehicles."""

    spec: ScenarioFile
    topology: Topology
    vehicles: dict[str, VehicleParams]
    source: str
    vehicle_models: dict[str, Vehicle] = field(default_factory=dict)

    @property
    def dt_s(self) -> float:
        return self.spec.dt_s


def _resolve(ref: str, base: Path, bundled: Path, file: str, where: str, what: str) -> Path:
    try:
        return paths.resolve(ref, base, bundled)
    except FileNotFoundError:
        raise InputError.single(file, where, f"{what} {ref!r} not found (neither a path relative to the "
                                             f"scenario nor a bundled name in {bundled})") from None


def _check_runs(spec: ScenarioFile, topo: Topology, file: str) -> list[Problem]:
    probs: list[Problem] = []
    names = {s.name for s in topo.line.stations}
    for i, run in enumerate(spec.runs):
        if run.track not in topo.track_ids:
            probs.append(Problem(file, f"runs[{i}].track", f"unknown track {run.track!r}, expected one of "
                                                           f"{topo.track_ids}"))
        p = run.profile
        if isinstance(p, TimetableProfile):
            for key, st in (("from", p.origin), ("to", p.destination)):
                if st not in names:
                    probs.append(Problem(file, f"runs[{i}].profile.{key}",
                                         f"unknown station {st!r} on {topo.name}"))
            for j, s in enumerate(p.stops):
                if s.station not in names:
                    probs.append(Problem(file, f"runs[{i}].profile.stops[{j}].station",
                                         f"unknown station {s.station!r} on {topo.name}"))
            if p.origin == p.destination:
                probs.append(Problem(file, f"runs[{i}].profile.to", "must differ from 'from'"))
        elif isinstance(p, MissionProfile):
            if not 0 <= p.start_km <= topo.line.length_km:
                probs.append(Problem(file, f"runs[{i}].profile.start_km",
                                     f"must be within 0..{topo.line.length_km}, got {p.start_km}"))
            if p.brake_at_km is not None:
                ahead = (p.brake_at_km - p.start_km) * (1 if p.direction == "increasing" else -1)
                if ahead <= 0 or not 0 <= p.brake_at_km <= topo.line.length_km:
                    probs.append(Problem(file, f"runs[{i}].profile.brake_at_km",
                                         f"must lie ahead of start_km within the line, got {p.brake_at_km}"))
    return probs


def _check_storage(spec: ScenarioFile, topo: Topology, file: str) -> list[Problem]:
    from railnet.model.storage import storage_problems

    el = topo.line.electrical
    if el is None:
        return [Problem(file, "storage", f"storage devices need a line with an electrical part; {topo.name} has none")]
    ids = topo.track_ids
    extents = {t: el.extent_km(t, topo.line.length_km) for t in ids}
    return [Problem(file, p, m) for p, m in storage_problems(spec.storage, ids, topo.line.length_km,
                                                            [x.id for x in el.substations], extents)]


def _check_signalling(spec: ScenarioFile, topo: Topology, file: str) -> list[Problem]:
    """Constraints must name existing signals and tracks; conditional emergency stops must lie ahead of their trains."""
    from railnet.model.signalling import EmergencyStopSpec, RedSignalSpec, SpeedRestrictionSpec, check_targets

    sig = spec.signalling
    assert sig is not None
    signals = {sid for t in (topo.line.signalling.tracks if topo.line.signalling else []) for sid, _ in t.signal_list()}
    probs: list[Problem] = []
    for k, c in enumerate(sig.constraints):
        where = f"signalling.constraints[{k}]"
        if isinstance(c, RedSignalSpec) and c.signal not in signals:
            probs.append(Problem(file, f"{where}.signal", f"unknown signal {c.signal!r} on {topo.name}"
                                 + ("" if signals else " (the topology has no signalling part)")))
        if isinstance(c, (SpeedRestrictionSpec, EmergencyStopSpec)) and c.track is not None \
                and c.track not in topo.track_ids:
            probs.append(Problem(file, f"{where}.track",
                                 f"unknown track {c.track!r}, expected one of {topo.track_ids}"))
    names = {s.name for s in topo.line.stations}
    starts = {}
    for r in spec.runs:
        p = r.profile
        if isinstance(p, MissionProfile):
            starts[r.id] = (r.track, p.start_km, 1 if p.direction == "increasing" else -1)
        elif p.origin in names and p.destination in names:
            a, b = topo.station(p.origin).stop_km(r.track), topo.station(p.destination).stop_km(r.track)
            starts[r.id] = (r.track, a, 1 if b >= a else -1)
    try:
        check_targets(sig, starts, file)
    except InputError as exc:
        probs += exc.problems
    return probs


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario with its topology and vehicles (paths relative to the scenario)."""
    file = str(path)
    spec = validate(ScenarioFile, read_yaml(path), file)
    base = Path(path).resolve().parent
    topo_path = _resolve(spec.topology, base, paths.topologies_dir(), file, "topology", "topology")
    topo = load_topology(topo_path)
    vehicles: dict[str, VehicleParams] = {}
    models: dict[str, Vehicle] = {}
    problems: list[Problem] = []
    for key, ref in spec.vehicles.items():
        vpath = _resolve(ref.file, base, paths.rollingstock_dir(), file, f"vehicles.{key}.file", "vehicle")
        veh = load_vehicle(vpath)
        if ref.blending is not None:
            veh = veh.model_copy(update={"blending": veh.blending.model_copy(update={"strategy": ref.blending})})
        if ref.supply_system not in veh.supply_systems:
            problems.append(Problem(file, f"vehicles.{key}.supply_system",
                                    f"{veh.name} does not run on {ref.supply_system!r}, expected one of "
                                    f"{veh.supply_systems}"))
            continue
        try:
            vehicles[key] = VehicleParams.from_model(
                veh, ref.supply_system,
                None if ref.traction_power_kw is None else ref.traction_power_kw * 1e3,
                None if ref.auxiliary_power_kw is None else ref.auxiliary_power_kw * 1e3)
        except (KeyError, ValueError) as exc:
            problems.append(Problem(file, f"vehicles.{key}", str(exc).strip("'\"")))
        models[key] = veh
    problems += _check_runs(spec, topo, file)
    if spec.storage:
        problems += _check_storage(spec, topo, file)
    if spec.signalling is not None:
        problems += _check_signalling(spec, topo, file)
    if problems:
        raise InputError(problems)
    return Scenario(spec, topo, vehicles, file, models)


def validate_file(path: str | Path) -> str:
    """Validate any input file, inferring its kind; returns the kind or raises InputError."""
    data = read_yaml(path)
    kind = infer_kind(data)
    if kind == "scenario":
        load_scenario(path)
    elif kind == "topology":
        load_topology(path)
    elif kind == "rollingstock":
        load_vehicle(path)
    elif kind == "etcs_frame":
        from railnet.signalling.frame import load_frame

        load_frame(path)
    else:
        raise InputError.single(str(path), "", "cannot tell what this file is: expected a scenario (with 'runs'), "
                                               "a topology (with 'tracks' and 'length_km'), rolling stock (with "
                                               "'traction' and 'resistance') or an ETCS frame (with 'train' and "
                                               "'target')")
    return kind
