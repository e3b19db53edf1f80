"""Feasibility analysis of thesis 4.3: one train braking in a span, swept over braking request and position.

For each braking request (Eq 4.1) and braking position x / l (Eq 4.2, the start of braking as a fraction of the
span between two substations) the scenario's mission run is repeated: the train accelerates to its target speed,
cruises, and brakes from that position to a stop. As in the thesis, batteries sit in parallel with the span's two
substations ("to represent a reversible system"); the same cases run without them for comparison.
Per case: braking distance and time, the pantograph voltage peak while braking (Fig 4.13) and the energies of
the braking phase only (Figs 4.14-4.17). Every case is a pure function of its inputs (:func:`run_case`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import pandas as pd

from railnet.errors import InputError
from railnet.model.scenario import MissionProfile
from railnet.scenario import Scenario, load_scenario
from railnet.studies.common import Runner, run_study_cases, thesis_battery, window_energy
from railnet.sweep import case_function

KMH = 1 / 3.6
#: braking that starts more than this below the target speed is flagged (the train had not reached it)
TARGET_TOLERANCE_KMH = 1.0
SUBSTATION_TOLERANCE_KM = 0.5
#: thesis 4.3: storage "in parallel with the ESSs, to represent a reversible system": it charges from the
#: substation's no-load voltage up (docs/studies.md: with the converter's default +100 V the ETR 1000 limits)
REVERSIBLE_OFFSET_V = 0.0


@dataclass(frozen=True)
class FeasibilityCase:
    """One case: scenario file, braking request [-], braking position x/l [-], span [km], battery substations."""

    scenario: str
    request: float
    position: float
    span_km: tuple[float, float]
    storage_at: tuple[str, ...]
    #: the batteries' charge threshold above the substation no-load voltage [V] (0: the thesis's reversible system)
    charge_offset_v: float = REVERSIBLE_OFFSET_V

    def as_case(self) -> dict:
        """The case for :func:`railnet.sweep.run_cases`: its fields as parameters, the files the run reads."""
        from railnet.sweep import scenario_files

        return {"scenario": self.scenario, "request": self.request, "position": self.position,
                "span_km": list(self.span_km), "storage_at": list(self.storage_at),
                "charge_offset_v": self.charge_offset_v, "files": scenario_files(self.scenario)}


@lru_cache(maxsize=4)
def _load(path: str) -> Scenario:
    return load_scenario(path)


def span_substations(scn: Scenario, span_km: tuple[float, float]) -> tuple[str, str]:
    """Ids of the substations at the two ends of the span (within 0.5 km) feeding the run's track."""
    a, b = span_km
    el = scn.topology.line.electrical
    length = scn.topology.line.length_km
    src = scn.source
    if el is None:
        raise InputError.single(src, "topology", f"{scn.topology.name} has no electrical part: no substations")
    track = scn.spec.runs[0].track
    subs = [s for s in el.substations if s.tracks is None or track in s.tracks]
    ids = []
    for km in (a, b):
        if not 0.0 <= km <= length:
            raise InputError.single("--span", "", f"km {km} is off the line {scn.topology.name} (0..{length} km)")
        near = min(subs, key=lambda s: abs(s.km - km), default=None)
        if near is None or abs(near.km - km) > SUBSTATION_TOLERANCE_KM:
            where = ", ".join(f"{s.id} {s.km:g}" for s in subs)
            raise InputError.single("--span", "", f"no substation at km {km} (within {SUBSTATION_TOLERANCE_KM} km); "
                                                  f"the span's ends must be substations: {where}")
        ids.append(near.id)
    return ids[0], ids[1]


def check_scenario(scn: Scenario, span_km: tuple[float, float]) -> None:
    """The sweep needs one mission run whose direction crosses the span after its start km."""
    src = scn.source
    if len(scn.spec.runs) != 1 or not isinstance(scn.spec.runs[0].profile, MissionProfile):
        raise InputError.single(src, "runs", "the feasibility sweep needs exactly one run with a mission profile "
                                             "(kind: mission)")
    a, b = span_km
    if not b > a:
        raise InputError.single("--span", "", f"the span's end must be beyond its start, got {a}:{b} km")
    prof = scn.spec.runs[0].profile
    start = prof.start_km
    ahead = start < a if prof.direction == "increasing" else start > b
    if not ahead:
        raise InputError.single(src, "runs[0].profile.start_km",
                                f"the train must start before the span {a}..{b} km in its direction "
                                f"({prof.direction}), got {start} km")


def _case_scenario(scn: Scenario, case: FeasibilityCase) -> tuple[Scenario, float]:
    a, b = case.span_km
    run = scn.spec.runs[0]
    prof = run.profile
    x = case.position if prof.direction == "increasing" else 1.0 - case.position
    km = a + x * (b - a)
    new_prof = prof.model_copy(update={"braking_request": case.request, "brake_at_km": km, "brake_at_s": None,
                                       "brake_after_stop_of": None})
    spec = scn.spec.model_copy(update={
        "runs": [run.model_copy(update={"profile": new_prof})],
        "storage": list(scn.spec.storage) + [thesis_battery(f"FEAS_{s}", s, case.charge_offset_v)
                                          for s in case.storage_at],
        "until_s": None})
    return replace(scn, spec=spec), km


def run_case(case: FeasibilityCase) -> dict[str, float | str | bool]:
    """Simulate one case; a row of the feasibility table (SI-suffixed columns, energies in kWh)."""
    from railnet.engine.simulate import simulate

    scn, km = _case_scenario(_load(case.scenario), case)
    res = simulate(scn, adequacy=False)
    ev = res.events
    rid = scn.spec.runs[0].id
    b = ev[(ev["event"] == "brake_by_request") & (ev["train_id"] == rid)]
    s = ev[(ev["event"] == "stop") & (ev["train_id"] == rid)]
    prof = scn.spec.runs[0].profile
    row: dict[str, float | str | bool] = {
        "braking_request": case.request, "braking_position": case.position, "brake_at_km": km,
        "storage": bool(case.storage_at), "storage_at": " ".join(case.storage_at)}
    if not len(b) or not len(s):
        row["warning"] = "the train never braked by request (did it reach the braking km?)"
        return row
    t0, t1 = float(b["t_s"].iloc[0]), float(s["t_s"].iloc[0])
    v0 = float(b["speed_mps"].iloc[0])
    tr = res.trains[(res.trains["train_id"] == rid) & (res.trains["t_s"] > t0) & (res.trains["t_s"] <= t1)]
    w = window_energy(res, t0, t1, [rid])
    mi = scn.vehicles[scn.spec.runs[0].vehicle].inertial_mass_kg
    warn = ""
    if v0 / KMH < prof.target_speed_kmh - TARGET_TOLERANCE_KMH:
        warn = (f"braking starts at {v0 / KMH:.1f} km/h, below the target {prof.target_speed_kmh:g} km/h "
                "(not reached before the braking position)")
    rheo = float(res.energy.loc[res.energy["train_id"] == rid, "rheostat_kwh"].sum())
    clean = lambda x: 0.0 if abs(x) < 1e-3 else float(x)  # noqa: E731 - below 1 Wh: solver round-off
    row.update({
        "brake_speed_kmh": v0 / KMH,
        "braking_distance_m": float(abs(s["position_m"].iloc[0] - b["position_m"].iloc[0])),
        "braking_time_s": t1 - t0,
        "peak_voltage_v": round(float(tr["pantograph_voltage_v"].max()), 2) if len(tr) else float("nan"),
        "kinetic_kwh": 0.5 * mi * v0 * v0 / 3.6e6,
        "electric_brake_kwh": clean(w.electric_brake_kwh), "pneumatic_brake_kwh": clean(w.pneumatic_brake_kwh),
        "recovered_kwh": clean(w.regen_to_line_kwh), "storage_charge_kwh": clean(w.storage_charge_kwh),
        "substations_kwh": clean(w.substations_kwh), "line_losses_kwh": clean(w.line_losses_kwh),
        # a mission run regenerates only while braking by request: its whole-run rheostat energy is this phase's
        "rheostat_kwh": clean(rheo),
        "warning": warn,
    })
    return row


@case_function(version="1")
def feasibility_case(case: dict) -> dict[str, float | str | bool]:
    """:func:`run_case` of a case made by :meth:`FeasibilityCase.as_case` (the sweep's case function)."""
    return run_case(FeasibilityCase(case["scenario"], float(case["request"]), float(case["position"]),
                                    (float(case["span_km"][0]), float(case["span_km"][1])),
                                    tuple(case["storage_at"]), float(case["charge_offset_v"])))


def feasibility_cases(scenario: str | Path, requests: Sequence[float], positions: Sequence[float],
                      span_km: tuple[float, float], storage: bool | Sequence[str] = True,
                      charge_offset_v: float = REVERSIBLE_OFFSET_V) -> list[FeasibilityCase]:
    """The case list: with ``storage`` True batteries at the span's two substations, False none, or the given
    substation ids. Validates the scenario and the span (InputError on bad input)."""
    scn = _load(str(scenario))
    check_scenario(scn, span_km)
    if storage is True:
        at: tuple[str, ...] = span_substations(scn, span_km)
    elif storage is False:
        at = ()
    else:
        at = tuple(storage)
    return [FeasibilityCase(str(scenario), float(r), float(x), (float(span_km[0]), float(span_km[1])), at,
                            float(charge_offset_v)) for r in requests for x in positions]


def feasibility_sweep(scenario: str | Path, requests: Sequence[float], positions: Sequence[float],
                      span_km: tuple[float, float], compare_without_storage: bool = True,
                      runner: Runner | None = None, charge_offset_v: float = REVERSIBLE_OFFSET_V) -> pd.DataFrame:
    """The study table: one row per (storage, request, position), with storage first, then without; cases run
    as ``runner`` says (default: in this process, no cache)."""
    cases = feasibility_cases(scenario, requests, positions, span_km, True, charge_offset_v)
    if compare_without_storage:
        cases += feasibility_cases(scenario, requests, positions, span_km, False)
    return pd.DataFrame(run_study_cases(feasibility_case, [c.as_case() for c in cases], runner,
                                        "feasibility cases"))


def summary_lines(df: pd.DataFrame) -> list[str]:
    """A short text summary of a feasibility table."""
    out = []
    for st, g in df.groupby("storage", sort=False):
        i = g["recovered_kwh"].idxmax()
        most = (f"most recovered {g.loc[i, 'recovered_kwh']:.1f} kWh at request {g.loc[i, 'braking_request']:.0%}, "
                f"x/l {g.loc[i, 'braking_position']:.2f}" if g.loc[i, "recovered_kwh"] >= 0.05 else
                "nothing recovered in any case")
        out.append(f"{'with' if st else 'without'} storage: voltage peak {g['peak_voltage_v'].min():.0f}.."
                   f"{g['peak_voltage_v'].max():.0f} V; {most}; rheostat up to {g['rheostat_kwh'].max():.1f} kWh")
    n = int((df["warning"].fillna("") != "").sum())
    if n:
        out.append(f"{n} case(s) with a warning (see the warning column), e.g.: "
                   f"{df.loc[df['warning'].fillna('') != '', 'warning'].iloc[0]}")
    return out


def mission_scenario(vehicle: str, topology: str, span_km: tuple[float, float], path: Path,
                     target_kmh: float | None = None, start_km: float | None = None, dt_s: float = 0.5,
                     blending: str | None = None) -> Path:
    """Write the thesis's feasibility mission (accelerate, cruise, brake in the span) as a scenario file.

    ``vehicle`` / ``topology``: bundled names or paths. Target speed: the vehicle's top speed capped by the line's
    highest limit; start: 20 km before the span (or the line start). Track limits are not applied (thesis 4.3).
    ``blending``: overrides the vehicle's strategy (``electric_request``: the thesis's E464 braking).
    """
    from railnet import paths
    from railnet.io.loader import load_topology, load_vehicle
    from railnet.io.writers import atomic_write

    def find(name: str, base: Path, option: str, kind: str) -> Path:
        for cand in (Path(name), base / name, base / f"{name}.yaml"):
            if cand.is_file():
                return cand.resolve()
        known = ", ".join(sorted(p.stem for p in base.glob("*.yaml")))
        raise InputError.single(option, "", f"unknown {kind} {name!r}: expected a file or one of {known}")

    vpath = find(vehicle, paths.rollingstock_dir(), "--vehicle", "vehicle")
    tpath = find(topology, paths.topologies_dir(), "--topology", "topology")
    veh, topo = load_vehicle(vpath), load_topology(tpath)
    a, b = span_km
    if not b > a:
        raise InputError.single("--span", "", f"the span's end must be beyond its start, got {a}:{b} km")
    if target_kmh is None:
        limits = [v for _, v in topo.line.speed_limits]
        target_kmh = min(veh.max_speed_kmh, max(limits)) if limits else veh.max_speed_kmh
    if start_km is None:
        start_km = max(0.0, a - 20.0)
    supply = "3kV_DC" if "3kV_DC" in veh.supply_systems else veh.supply_systems[0]
    doc = {"name": f"feasibility {veh.name} on {topo.name}", "topology": str(tpath), "dt_s": dt_s,
           "description": "thesis 4.3 feasibility mission (generated by railnet study feasibility)",
           "vehicles": {"train": {"file": str(vpath), "supply_system": supply,
                                  **({"blending": blending} if blending else {})}},
           "runs": [{"id": "train", "vehicle": "train", "track": topo.track_ids[0],
                     "profile": {"kind": "mission", "start_km": float(start_km), "target_speed_kmh": float(target_kmh),
                                 "brake_at_km": float(b), "respect_speed_limits": False}}]}
    import yaml

    atomic_write(path, lambda p: p.write_text(yaml.safe_dump(doc, sort_keys=False)))
    return path
