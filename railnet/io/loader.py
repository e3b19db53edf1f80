"""Reading input files: kind inference, validation, cross-references between files.

The model's side of loading: it reads and checks everything a run needs and returns the validated input
(:class:`ScenarioInput`); compiling it for the runtime (vehicles in SI units, the run's time bound) is
:mod:`railnet.scenario`'s, which ``run``, ``validate`` and :func:`railnet.load_scenario` share.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from railnet import paths
from railnet.errors import InputError, Problem
from railnet.io.yamlio import read_yaml
from railnet.model.base import validate
from railnet.model.etcs_frame import FrameSpec
from railnet.model.line import Line, Topology
from railnet.model.plausible import AUXILIARY, POWER, line_warnings, vehicle_warnings
from railnet.model.rollingstock import EffortCurve, Vehicle
from railnet.model.scenario import MissionProfile, ScenarioFile, TimetableProfile, VehicleRef

KINDS = ("scenario", "topology", "rollingstock", "etcs_frame")


def infer_kind(data: Any) -> str | None:
    """Guess what a parsed YAML document is from its keys: the kind whose fields it shares most (None on a tie
    or when it shares none). A file with a key missing or misspelt is still recognised by its other keys."""
    if not isinstance(data, dict):
        return None
    if "runs" in data or "timetable" in data:
        return "scenario"
    fields = {"scenario": ScenarioFile, "topology": Line, "rollingstock": Vehicle, "etcs_frame": FrameSpec}
    keys = {str(k) for k in data}
    score = {kind: len(keys & (set(m.model_fields) | {f.alias for f in m.model_fields.values() if f.alias}))
             - (1 if "name" in keys and "name" in m.model_fields else 0)  # every kind has a name
             for kind, m in fields.items()}
    best = max(score.values())
    kinds = [k for k, v in score.items() if v == best]
    return kinds[0] if best > 0 and len(kinds) == 1 else None


_KIND_KEYS = {"topology": "'name', 'length_km' and 'tracks'", "rollingstock": "'name', 'traction' and 'resistance'",
              "scenario": "'name', 'topology', 'vehicles' and 'runs'"}


def _read_kind(path: str | Path, kind: str, referrer: tuple[str, str] | None = None) -> Any:
    """Read a file that must be of ``kind``; another kind of file is named as such, without its content.

    ``referrer``: (file, field) of the reference to this file, named in the error as well.
    """
    try:
        data = read_yaml(path)
    except InputError as exc:
        if referrer is None:
            raise
        raise InputError([Problem(referrer[0], referrer[1], f"cannot read the {kind} file {path}"), *exc.problems]
                         ) from None
    found = infer_kind(data)
    if found != kind:
        what = f"a {found} file" if found else "not a railnet input file"
        msg = f"expected a {kind} file (with {_KIND_KEYS[kind]}), this is {what}"
        if referrer is not None:
            raise InputError.single(referrer[0], referrer[1], f"{path}: {msg}")
        raise InputError.single(str(path), "", msg)
    return data


def load_topology(path: str | Path, referrer: tuple[str, str] | None = None) -> Topology:
    """Read and validate a topology (line) file (``referrer``: the scenario file and field naming it)."""
    data = _read_kind(path, "topology", referrer)
    return Topology(validate(Line, data, str(path)), str(path))


def load_vehicle(path: str | Path, referrer: tuple[str, str] | None = None) -> Vehicle:
    """Read and validate a rolling-stock file (``referrer``: the scenario file and field naming it)."""
    return validate(Vehicle, _read_kind(path, "rollingstock", referrer), str(path))


@dataclass
class ScenarioInput:
    """A validated scenario with its topology and vehicle models (file units), every cross-file check passed."""

    spec: ScenarioFile
    topology: Topology
    vehicle_models: dict[str, Vehicle]
    source: str
    warnings: list[Problem] = field(default_factory=list)  # unusual values (railnet.model.plausible)

    @property
    def dt_s(self) -> float:
        return self.spec.dt_s


def resolve_input(ref: str, base: Path, bundled: Path, file: str, where: str, what: str) -> Path:
    """The file ``ref`` names: a path relative to ``base`` or a bundled name in ``bundled``; an InputError at
    ``file``/``where`` when it is neither."""
    try:
        return paths.resolve(ref, base, bundled)
    except FileNotFoundError:
        raise InputError.single(file, where, f"{what} {ref!r} not found (neither a path relative to the "
                                             f"scenario nor a bundled name in {bundled})") from None


def _direction_problem(topo: Topology, run_track: str, direction: int, what: str) -> str | None:
    """A run against its track's running direction (``tracks[].direction`` of the topology), or None."""
    try:
        t = topo.track(run_track)
    except KeyError:
        return None
    if t.direction == "both" or (t.direction == "increasing") == (direction > 0):
        return None
    return (f"{what} runs towards {'increasing' if direction > 0 else 'decreasing'} km, but track {run_track!r} "
            f"of {topo.name} is run towards {t.direction} km (its 'direction'); use a track of that direction or "
            f"give the track direction: both")


def _check_runs(spec: ScenarioFile, topo: Topology, vehicles: dict[str, Vehicle], file: str) -> list[Problem]:
    """Runs against the line: tracks, stations, stops in running order, running direction, train length."""
    probs: list[Problem] = []
    names = {s.name for s in topo.line.stations}
    length_m = topo.length_m
    for i, run in enumerate(spec.runs):
        where = f"runs[{i}]"
        if run.track not in topo.track_ids:
            probs.append(Problem(file, f"{where}.track", f"unknown track {run.track!r}, expected one of "
                                                          f"{topo.track_ids}"))
            continue
        veh = vehicles.get(run.vehicle)
        p = run.profile
        route_m = None
        if isinstance(p, TimetableProfile):
            bad = False
            for key, st in (("from", p.origin), ("to", p.destination)):
                if st not in names:
                    probs.append(Problem(file, f"{where}.profile.{key}", f"unknown station {st!r} on {topo.name}"))
                    bad = True
            for j, s in enumerate(p.stops):
                if s.station not in names:
                    probs.append(Problem(file, f"{where}.profile.stops[{j}].station",
                                         f"unknown station {s.station!r} on {topo.name}"))
                    bad = True
            if p.origin == p.destination:
                probs.append(Problem(file, f"{where}.profile.to", "must differ from 'from'"))
                bad = True
            if bad:
                continue
            c0 = topo.station(p.origin).stop_km(run.track) * 1000.0
            c1 = topo.station(p.destination).stop_km(run.track) * 1000.0
            if c1 == c0:
                probs.append(Problem(file, f"{where}.profile.to", f"{p.destination!r} stops at the same km as "
                                                                  f"{p.origin!r} on track {run.track!r}"))
                continue
            d = 1 if c1 > c0 else -1
            route_m = abs(c1 - c0)
            last = 0.0
            for j, st in enumerate(p.stops):  # the checks of route planning (railnet.driving.plan), done here
                s_m = d * (topo.station(st.station).stop_km(run.track) * 1000.0 - c0)
                if not 0.0 < s_m < route_m:
                    probs.append(Problem(file, f"{where}.profile.stops[{j}].station",
                                         f"{st.station!r} is not between {p.origin!r} and {p.destination!r}"))
                elif s_m <= last:
                    probs.append(Problem(file, f"{where}.profile.stops[{j}].station",
                                         f"stops must be listed in running order, each once ({st.station!r} is not "
                                         "beyond the previous stop)"))
                last = max(last, s_m)
            msg = _direction_problem(topo, run.track, d, f"{p.origin} -> {p.destination}")
            if msg:
                probs.append(Problem(file, f"{where}.track", msg))
        elif isinstance(p, MissionProfile):
            d = 1 if p.direction == "increasing" else -1
            if not 0 <= p.start_km <= topo.line.length_km:
                probs.append(Problem(file, f"{where}.profile.start_km",
                                     f"must be within 0..{topo.line.length_km} km, got {p.start_km}"))
                continue
            route_m = length_m - p.start_km * 1000.0 if d > 0 else p.start_km * 1000.0
            if p.brake_at_km is not None:
                ahead = (p.brake_at_km - p.start_km) * d
                if ahead <= 0 or not 0 <= p.brake_at_km <= topo.line.length_km:
                    probs.append(Problem(file, f"{where}.profile.brake_at_km",
                                         f"must lie ahead of start_km within the line, got {p.brake_at_km}"))
            msg = _direction_problem(topo, run.track, d, f"a mission towards {p.direction} km")
            if msg:
                probs.append(Problem(file, f"{where}.profile.direction", msg))
        if veh is not None:
            if veh.length_m > length_m:
                probs.append(Problem(file, f"{where}.vehicle", f"the train ({veh.length_m:g} m) is longer than the "
                                                               f"line ({length_m:g} m)"))
            elif route_m is not None and veh.length_m > route_m:
                probs.append(Problem(file, f"{where}.vehicle", f"the train ({veh.length_m:g} m) is longer than its "
                                                               f"route ({route_m:g} m)"))
    return probs


def _check_storage(spec: ScenarioFile, topo: Topology, file: str) -> list[Problem]:
    """The scenario's devices with the topology's (unless ``replace_storage``), as the run will build them: places,
    references and ids unique across both files."""
    from railnet.model.storage import storage_problems

    el = topo.line.electrical
    if el is None:
        return [Problem(file, "storage", f"storage devices need a line with an electrical part; {topo.name} has none")]
    ids = topo.track_ids
    extents = {t: el.extent_km(t, topo.line.length_km) for t in ids}
    own = [] if spec.replace_storage else list(topo.line.storage)
    out = []
    for p, m in storage_problems(own + list(spec.storage), ids, topo.line.length_km, [x.id for x in el.substations],
                                 extents):
        head, _, rest = p.partition("]")
        k = int(head.removeprefix("storage["))
        if k >= len(own):
            out.append(Problem(file, f"storage[{k - len(own)}]{rest}",
                               m + (" (also a device of the topology)" if "duplicate" in m else "")))
    return out


def _check_signalling(spec: ScenarioFile, topo: Topology, vehicles: dict[str, Vehicle], file: str
                      ) -> list[Problem]:
    """Constraints must name existing signals, tracks and runs and lie on the line; conditional emergency stops
    must lie ahead of their trains; constraints need signalling enabled and a signalled line (they act through the
    block system: without it they would be silently ignored, so they are an error)."""
    from railnet.model.signalling import EmergencyStopSpec, RedSignalSpec, SpeedRestrictionSpec, check_targets

    sig = spec.signalling
    assert sig is not None
    line_sig = topo.line.signalling
    signals = {sid for t in (line_sig.tracks if line_sig else []) for sid, _ in t.signal_list()}
    probs: list[Problem] = []
    run_ids = [r.id for r in spec.runs]
    if sig.constraints and not sig.enabled:
        probs.append(Problem(file, "signalling.constraints", "constraints act only with signalling enabled: true "
                                                             "(remove them or enable signalling)"))
    elif sig.constraints and not (line_sig and line_sig.tracks):
        probs.append(Problem(file, "signalling.constraints", f"constraints need a signalled line, {topo.name} has no "
                                                             "signalling tracks (signalling.tracks of the topology)"))
    length = topo.line.length_km
    for k, c in enumerate(sig.constraints):
        where = f"signalling.constraints[{k}]"
        if isinstance(c, RedSignalSpec) and c.signal not in signals:
            probs.append(Problem(file, f"{where}.signal", f"unknown signal {c.signal!r} on {topo.name}"
                                 + ("" if signals else " (the topology has no signalling part)")))
        if isinstance(c, (SpeedRestrictionSpec, EmergencyStopSpec)) and c.track is not None \
                and c.track not in topo.track_ids:
            probs.append(Problem(file, f"{where}.track",
                                 f"unknown track {c.track!r}, expected one of {topo.track_ids}"))
        kms = [("from_km", c.from_km), ("to_km", c.to_km)] if isinstance(c, SpeedRestrictionSpec) else \
            [("km", c.km)] if isinstance(c, EmergencyStopSpec) and c.km is not None else []
        for key, km in kms:
            if km > length + 1e-9:
                probs.append(Problem(file, f"{where}.{key}", f"must lie within the line (0..{length} km), got {km}"))
    for j, tid in enumerate(sig.driver.late_trains):
        if tid not in run_ids:
            probs.append(Problem(file, f"signalling.driver.late_trains[{j}]",
                                 f"unknown run {tid!r}, expected one of {run_ids}"))
    model = sig.national_model or (line_sig.national_model if line_sig is not None else "subset026")
    if sig.enabled and model != "subset026":
        for key, veh in vehicles.items():
            if veh.braked_mass_percent is None and any(r.vehicle == key for r in spec.runs):
                probs.append(Problem(file, "signalling.national_model",
                                     f"{model} needs the braked mass percentage of every vehicle (rolling stock "
                                     f"field braked_mass_percent); missing for vehicle {key!r}"))
    names = {s.name for s in topo.line.stations}
    starts = {}
    for r in spec.runs:
        p = r.profile
        if r.track not in topo.track_ids:
            continue
        if isinstance(p, MissionProfile):
            starts[r.id] = (r.track, p.start_km, 1 if p.direction == "increasing" else -1)
        elif p.origin in names and p.destination in names:
            a, b = topo.station(p.origin).stop_km(r.track), topo.station(p.destination).stop_km(r.track)
            starts[r.id] = (r.track, a, 1 if b >= a else -1)
    try:
        check_targets(sig, starts, file, run_ids=run_ids)
    except InputError as exc:
        probs += exc.problems
    return probs


def _timetable_runs(spec: ScenarioFile, topo: Topology, base: Path, file: str) -> ScenarioFile:
    """The scenario with its timetable's services (YAML, patterns, CSV, GTFS) appended to its runs."""
    from railnet.io.gtfs import read_gtfs
    from railnet.io.timetable_csv import read_timetable_csv
    from railnet.model.scenario import expand_services
    from railnet.model.timetable import check_services, timetable_services

    tt = spec.timetable
    assert tt is not None
    _check_run_count(spec, file)  # before the patterns are expanded
    services, origins = timetable_services(tt, file)
    if tt.csv is not None:
        more = read_timetable_csv(resolve_input(tt.csv, base, base, file, "timetable.csv", "timetable CSV"))
        services, origins = services + more[0], origins + more[1]
    if tt.gtfs is not None:
        folder = base / tt.gtfs.path
        if not tt.gtfs.path.strip() or not folder.is_dir():
            raise InputError.single(file, "timetable.gtfs.path", f"GTFS feed directory {tt.gtfs.path!r} not found")
        gtfs_problems = _gtfs_config_problems(tt.gtfs, spec, topo, file)
        if gtfs_problems:
            raise InputError(gtfs_problems)
        more = read_gtfs(tt.gtfs, folder, [s.name for s in topo.line.stations], file,
                         max_trips=MAX_RUNS - len(spec.runs) - len(services))
        services, origins = services + more[0], origins + more[1]
    if len(spec.runs) + len(services) > MAX_RUNS:
        where = "timetable.gtfs" if tt.gtfs is not None else ("timetable.csv" if tt.csv is not None else "timetable")
        raise InputError.single(file, where, f"gives {len(spec.runs) + len(services):,} runs, more than the bound "
                                             f"of {MAX_RUNS:,} runs per scenario")
    problems = _service_id_problems(tt, services, origins, file)
    problems += check_services(services, origins, topo, list(spec.vehicles), {r.id for r in spec.runs})
    if problems:
        raise InputError(problems)
    return spec.model_copy(update={"runs": list(spec.runs) + expand_services(services)})


def _gtfs_config_problems(cfg: Any, spec: ScenarioFile, topo: Topology, file: str) -> list[Problem]:
    """The scenario's ``timetable.gtfs`` mapping checked against its vehicles and the topology before the feed is
    read, so that a wrong vehicle, track or station is named at the scenario's field (not at every trip)."""
    probs: list[Problem] = []
    vehicles = sorted(spec.vehicles)
    named = ([("timetable.gtfs.vehicle", cfg.vehicle)] if cfg.vehicle is not None else []) + [
        (f"timetable.gtfs.vehicles.{k}", v) for k, v in cfg.vehicles.items()]
    for where, v in named:
        if v not in spec.vehicles:
            probs.append(Problem(file, where, f"unknown vehicle {v!r}, expected one of {vehicles}"))
    for k, t in cfg.tracks.items():
        if t not in topo.track_ids:
            probs.append(Problem(file, f"timetable.gtfs.tracks.{k}", f"unknown track {t!r}: expected a track of "
                                                                      f"{topo.name}, one of {topo.track_ids}"))
    stations = {s.name for s in topo.line.stations}
    for k, name in cfg.stops.items():
        if name not in stations:
            probs.append(Problem(file, f"timetable.gtfs.stops.{k}", f"no station {name!r} on {topo.name}"))
    return probs


MAX_RUNS = 20_000  # runs per scenario (runs + timetable services): a resource bound checked before expansion


def _check_run_count(spec: ScenarioFile, file: str) -> None:
    """The runs a scenario's ``runs`` and timetable patterns give, counted before any pattern is expanded."""
    from railnet.model.timetable import pattern_count

    total = len(spec.runs) + (len(spec.timetable.services) if spec.timetable is not None else 0)
    for k, p in enumerate(spec.timetable.patterns if spec.timetable is not None else []):
        n = pattern_count(p) * (2 if p.return_ is not None else 1)
        total += n
        if total > MAX_RUNS:
            raise InputError.single(file, f"timetable.patterns[{k}].every",
                                    f"the timetable gives more than {MAX_RUNS:,} runs (this pattern alone "
                                    f"{n:,}), the bound of runs per scenario; got every {p.every:g} s")


# a pattern's services are named {id}_{HHMM[SS]} (hours up to 999): room for the longest suffix
_PATTERN_SUFFIX = "_9995959"


def _service_id_problems(tt: Any, services: list[Any], origins: list[Any], file: str) -> list[Problem]:
    """Service ids become run ids (file names, plot titles): each must be a safe id (``base.ID_RE``). Checked
    here, before the services become runs, at the field that gave the id: a pattern's ``id`` (with room for the
    ``_HHMM`` of its services) or ``return.id``, a YAML service's ``id``, a CSV row's ``service_id``, a GTFS trip."""
    from railnet.model.base import safe_id

    def bad(text: str) -> str | None:
        try:
            safe_id(text)
        except ValueError as exc:
            return str(exc)
        return None

    probs: list[Problem] = []
    for k, p in enumerate(tt.patterns):
        if not p.id.strip():
            probs.append(Problem(file, f"timetable.patterns[{k}].id", "required: a pattern's id names its services "
                                                                     "({id}_HHMM)"))
            continue
        legs = [("id", p.id, p.id)]  # (field, id given, id its services are named after)
        if p.return_ is not None:
            legs.append(("return.id", p.return_.id, p.return_.id) if p.return_.id else ("id", p.id, f"{p.id}R"))
        for key, given, stem in legs:
            if bad(stem + _PATTERN_SUFFIX) is None:
                continue
            room = 64 - len(_PATTERN_SUFFIX) - (len(stem) - len(given))
            why = bad(given) or (f"must be at most {room} characters (its services are named {stem}_HHMM), "
                                 f"got {len(given)}")
            probs.append(Problem(file, f"timetable.patterns[{k}].{key}", why))
    if probs:
        return probs  # the services' ids come from these
    for s, o in zip(services, origins, strict=True):
        why = bad(s.id)
        if why is None:
            continue
        if o.table:  # a CSV row's service_id, a GTFS stop_times row's trip_id: by row, without the cell's text
            from railnet.io.cells import without_value

            file, where = o.field(o.id_key or "service_id")
            probs.append(Problem(file, where, without_value(why.replace("must be", "a service id must be", 1))))
            continue
        probs.append(Problem(o.file, f"{o.path}.id", why.replace("must be", "a service id must be", 1)))
    return probs


def _check_power(spec: ScenarioFile, topo: Topology, file: str) -> list[Problem]:
    """The on-board limiter and the low-voltage limitation against the line's substation no-load voltages."""
    el = topo.line.electrical
    ps = spec.power
    if el is None or ps.supply != "auto":
        return []
    if ps.simplified and len({s.km for s in el.substations}) < 2:
        return [Problem(file, "power.simplified", f"the simplified topology needs substations at two different km; "
                                                  f"{topo.name} has them at one")]
    vs = [s.voltage_v for s in el.substations]
    top, low = max(vs), min(vs)
    probs = []
    if not top < ps.max_voltage_v <= 1.5 * top:
        probs.append(Problem(file, "power.max_voltage_v", f"must be above the highest substation no-load voltage "
                                                          f"of {topo.name} ({top:g} V) and at most 1.5 times it "
                                                          f"({1.5 * top:g} V), got {ps.max_voltage_v:g} V"))
    if ps.lv_limitation and ps.lv_zero_v >= low:
        probs.append(Problem(file, "power.lv_zero_v", f"must be below the lowest substation no-load voltage of "
                                                      f"{topo.name} ({low:g} V), got {ps.lv_zero_v:g} V (no train "
                                                      "could ever draw current)"))
    return probs


def _curve_problem(curve: EffortCurve, supply: str, power_override: bool) -> str | None:
    """Why an effort curve cannot be used on ``supply`` (with a power override), or None."""
    if curve.table_kmh_kn is not None:
        return "a power override needs a parametric effort curve" if power_override else None
    power = curve.power_kw
    if isinstance(power, dict) and supply not in power:
        return f"no power figure for supply system {supply!r}, available: {sorted(power)}"
    return None


_SUPPLY_RE = re.compile(r"(\d+(?:\.\d+)?)(k?)V_(DC|\d+(?:\.\d+)?Hz)")
DC_NO_LOAD_PER_NOMINAL = (0.9, 1.35)  # EN 50163, 3 kV DC: Un 3000 V, Umax1 3600 V, Umax2 3900 V (1.3 x Un)


def _line_supply_problem(system: str, topo: Topology) -> str | None:
    """Why a vehicle on supply ``system`` (``3kV_DC``, ``25kV_50Hz``) cannot draw from the line, or None. The
    line's DC network is railnet's model of its supply: an AC system, or a DC system whose nominal voltage does
    not match the substations' no-load voltage, is not the line's. A line without ``electrical`` (ideal supply)
    and a system name railnet cannot read are not checked."""
    el = topo.line.electrical
    m = _SUPPLY_RE.fullmatch(system)
    if el is None or m is None:
        return None
    top = max(s.voltage_v for s in el.substations)
    if m[3] != "DC":
        return (f"{topo.name} is electrified at DC (substations {top:g} V no-load), not {system}: choose the "
                "vehicle's DC system")
    nominal = float(m[1]) * (1000.0 if m[2] else 1.0)
    lo, hi = DC_NO_LOAD_PER_NOMINAL
    if not lo * nominal <= top <= hi * nominal:
        return (f"{system} (nominal {nominal:g} V) is not the system of {topo.name}: its substations' no-load "
                f"voltage {top:g} V should be {lo:g}-{hi:g} times the nominal voltage")
    return None


def _supply_problem(veh: Vehicle, ref: VehicleRef) -> str | None:
    """The vehicle's effort curves against the supply system and power figure the scenario asks for."""
    msg = _curve_problem(veh.traction, ref.supply_system, ref.traction_power_kw is not None)
    if msg is None and veh.electric_brake is not None:
        msg = _curve_problem(veh.electric_brake.effort, ref.supply_system, False)
    return msg


def read_scenario(path: str | Path) -> ScenarioInput:
    """Read and validate a scenario with its topology and vehicles (paths relative to the scenario)."""
    file = str(path)
    spec = validate(ScenarioFile, _read_kind(path, "scenario"), file)
    base = Path(path).resolve().parent
    topo_path = resolve_input(spec.topology, base, paths.topologies_dir(), file, "topology", "topology")
    topo = load_topology(topo_path, (file, "topology"))
    models: dict[str, Vehicle] = {}
    problems: list[Problem] = []
    warnings = line_warnings(topo.line, str(topo_path))
    for key, ref in spec.vehicles.items():
        vpath = resolve_input(ref.file, base, paths.rollingstock_dir(), file, f"vehicles.{key}.file", "vehicle")
        veh = load_vehicle(vpath, (file, f"vehicles.{key}.file"))
        warnings += vehicle_warnings(veh, str(vpath))
        warnings += POWER.check(file, f"vehicles.{key}.traction_power_kw", ref.traction_power_kw)
        warnings += AUXILIARY.check(file, f"vehicles.{key}.auxiliary_power_kw", ref.auxiliary_power_kw)
        if ref.blending is not None:
            veh = veh.model_copy(update={"blending": veh.blending.model_copy(update={"strategy": ref.blending})})
        if ref.supply_system not in veh.supply_systems:
            problems.append(Problem(file, f"vehicles.{key}.supply_system",
                                    f"{veh.name} does not run on {ref.supply_system!r}, expected one of "
                                    f"{veh.supply_systems}"))
            continue
        msg = _line_supply_problem(ref.supply_system, topo)
        if msg is not None:
            problems.append(Problem(file, f"vehicles.{key}.supply_system", msg))
            continue
        msg = _supply_problem(veh, ref)
        if msg is not None:
            problems.append(Problem(file, f"vehicles.{key}", msg))
        models[key] = veh
    if spec.timetable is not None:
        from railnet.model.plausible import pattern_warnings

        warnings += pattern_warnings(spec.timetable.patterns, file)
        spec = _timetable_runs(spec, topo, base, file)
    problems += _check_runs(spec, topo, models, file)
    problems += _check_power(spec, topo, file)
    if spec.storage:
        problems += _check_storage(spec, topo, file)
    if spec.signalling is not None:
        problems += _check_signalling(spec, topo, models, file)
        line_sig = topo.line.signalling
        if spec.signalling.enabled and not (line_sig and line_sig.tracks) and len(spec.runs) > 1:
            warnings.append(Problem(file, "signalling.enabled", f"warning: {topo.name} has no signalled tracks "
                                    "(signalling.tracks of the topology): each train is supervised (ETCS speed and "
                                    "braking curves) but no block spaces the trains, so they may overlap"))
    if spec.outages:
        from railnet.model.outage import outage_problems

        el = topo.line.electrical
        problems += [Problem(file, f, m) for f, m in outage_problems(
            spec.outages, None if el is None else [s.id for s in el.substations])]
    if problems:
        raise InputError(problems)
    return ScenarioInput(spec, topo, models, file, warnings)
