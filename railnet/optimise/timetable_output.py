"""Files of a timetable optimisation: the optimised scenario (YAML, runnable), services.csv, evaluations.csv,
pairs_*.csv and summary.json (I/O only; the figures and HTML are :mod:`railnet.optimise.timetable_report`)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from railnet.io.writers import atomic_write, write_json
from railnet.io.yamlio import read_yaml
from railnet.model.scenario import Run, TimetableProfile
from railnet.model.timetable import format_clock
from railnet.optimise.timetable_vars import apply_changes, describe, service_times

SCENARIO_FILE = "optimised_scenario.yaml"


def _t(x: float) -> str | float:
    """A clock time when whole seconds, else seconds."""
    return format_clock(x) if abs(x - round(x)) < 1e-9 else float(x)


def _service(run: Run) -> dict[str, Any]:
    """A scheduled run in the ``timetable.services`` form (clock times)."""
    p = run.profile
    assert isinstance(p, TimetableProfile)
    first: dict[str, Any] = {"stop": p.origin, "departure": _t(run.depart_s)}
    if p.origin_platform:
        first["platform"] = p.origin_platform
    stops = [first]
    for s in p.stops:
        d: dict[str, Any] = {"stop": s.station, "arrival": _t(float(s.arrival_s)),
                             "departure": _t(float(s.departure_s)), "min_dwell_s": float(s.dwell_s)}
        if s.platform:
            d["platform"] = s.platform
        stops.append(d)
    last: dict[str, Any] = {"stop": p.destination, "arrival": _t(float(p.arrival_s))}
    if p.destination_platform:
        last["platform"] = p.destination_platform
    stops.append(last)
    out: dict[str, Any] = {"id": run.id, "vehicle": run.vehicle, "route": run.track, "stops": stops}
    if run.style is not None:
        out["style"] = run.style.model_dump(exclude_none=True)
    return out


def _ref(ref: str, base: Path, out_dir: Path) -> str:
    """A file reference of the base scenario as seen from ``out_dir`` (bundled names unchanged)."""
    p = base / ref
    return os.path.relpath(p.resolve(), out_dir.resolve()) if p.is_file() else ref


def scenario_document(outcome: Any, out_dir: Path) -> dict[str, Any]:
    """The optimised scenario: the base file's settings, its explicit runs, the timetable as services."""
    scn, prob = outcome.scenario, outcome.prob
    src = Path(scn.source)
    raw = read_yaml(src)
    n_explicit = len(raw.get("runs") or [])
    runs = apply_changes(scn.spec.runs, prob.services, outcome.best.changes)
    doc = {k: v for k, v in raw.items() if k not in ("runs", "timetable")}
    doc["name"] = f"{raw.get('name', src.stem)}_optimised"
    doc["notes"] = list(raw.get("notes") or []) + [
        f"TIMETABLE OPTIMISED by railnet optimise timetable from {src.name} (method {outcome.settings.method}, "
        f"seed {outcome.settings.seed}, {outcome.simulated} evaluations): variables "
        f"{', '.join(outcome.settings.kinds)}; minimum headways "
        f"{', '.join(f'track {k}: {v:g} s' for k, v in prob.headway_s.items())}. The timetable is written as "
        f"services with clock times."]
    doc["topology"] = _ref(str(raw["topology"]), src.parent, out_dir)
    vehicles = {}
    for k, v in (raw.get("vehicles") or {}).items():
        if isinstance(v, str):
            vehicles[k] = _ref(v, src.parent, out_dir)
        else:
            vehicles[k] = {**v, "file": _ref(str(v["file"]), src.parent, out_dir)}
    doc["vehicles"] = vehicles
    explicit = [r.model_dump(mode="json", by_alias=True, exclude_none=True) for r in runs[:n_explicit]]
    if explicit:
        doc["runs"] = explicit
    if runs[n_explicit:]:
        doc["timetable"] = {"services": [_service(r) for r in runs[n_explicit:]]}
    return doc


def write_scenario(outcome: Any, out_dir: Path) -> Path:
    path = out_dir / SCENARIO_FILE
    text = yaml.safe_dump(scenario_document(outcome, out_dir), sort_keys=False, allow_unicode=True, width=120)
    atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
    return path


def services_table(outcome: Any) -> pd.DataFrame:
    """One row per service: base and optimised departure, offset, dwell/style changes, terminus times, lateness."""
    rows = []
    best, base = outcome.best, outcome.base
    for s in outcome.prob.services:
        c = best.changes.get(s.id)
        a, d = service_times(s, c)
        act = (best.result or {}).get("arrivals", {}).get(s.id) or []
        act_base = (base.result or {}).get("arrivals", {}).get(s.id) or []
        late = sum(max(0.0, x - t) for x, t in zip(act, s.arrival_s[1:], strict=False) if x is not None)
        rows.append({
            "service_id": s.id, "group": s.group, "track": s.track,
            "base_departure": format_clock(s.departure_s[0]), "optimised_departure": format_clock(float(d[0])),
            "offset_s": float(d[0] - s.departure_s[0]),
            "dwell_change_s": " ".join(f"{x:+.0f}" for x in (c.dwell_s if c and c.dwell_s else ())),
            "coasting_pct": c.coasting_pct if c else 0.0,
            "braking_mps2": (c.braking_mps2 if c and c.braking_mps2 is not None
                             else outcome.prob.base_braking_mps2[s.id]),
            "base_arrival": format_clock(s.arrival_s[-1]), "optimised_arrival": format_clock(float(a[-1])),
            "actual_arrival_base_s": act_base[-1] if act_base else None,
            "actual_arrival_optimised_s": act[-1] if act else None,
            "lateness_vs_base_s": late, "change": describe(c) if c else "unchanged"})
    return pd.DataFrame(rows)


def evaluations_table(outcome: Any) -> pd.DataFrame:
    rows = []
    best = math.inf
    for h in outcome.history:
        if h.feasible:
            best = min(best, h.objective)
        seen: dict[str, str] = {}
        for sv in outcome.prob.services:  # one description per group (its first service)
            c = h.changes.get(sv.id)
            if sv.group not in seen and c is not None:
                seen[sv.group] = describe(c)
        rows.append({"evaluation": h.index, "generation": h.generation, "feasible": h.feasible,
                     "candidate": "; ".join(f"{g}: {d}" for g, d in seen.items()) or "base",
                     "substations_net_kwh": h.energy_kwh, "lateness_min": h.lateness_min,
                     "objective_kwh": h.objective if h.feasible else None,
                     "best_so_far_kwh": best if math.isfinite(best) else None, "rejected_because": h.why})
    return pd.DataFrame(rows)


def pairs_table(detail: dict[str, Any]) -> pd.DataFrame:
    return pd.DataFrame(detail.get("pairs") or [], columns=["t_start_s", "t_end_s", "braking", "accelerating",
                                                            "distance_km", "at_km", "exchanged_kwh"])


def _energy(r: dict[str, Any]) -> dict[str, float]:
    keys = ("substations_net_kwh", "substations_kwh", "grid_return_kwh", "storage_stored_change_kwh",
            "traction_kwh", "regen_to_line_kwh", "rheostat_kwh", "mech_brake_kwh", "line_losses_kwh",
            "substation_losses_kwh")
    return {k: float(r[k]) for k in keys}


def summary(outcome: Any) -> dict[str, Any]:
    """summary.json: the saving net of storage, the punctuality cost next to it, the search's figures."""
    b, o = outcome.base_detail, outcome.best_detail
    e_b, e_o = _energy(b), _energy(o)
    saving = e_b["substations_net_kwh"] - e_o["substations_net_kwh"]
    pb, po = pairs_table(b), pairs_table(o)
    st = outcome.settings
    n_serv = len(outcome.prob.services)
    late = outcome.best.lateness_min
    return {
        "scenario": str(outcome.scenario.source), "method": st.method, "seed": st.seed,
        "variables": list(st.kinds), "per": st.per, "bounds": {k: list(v) for k, v in outcome.prob.bounds.items()
                                                                 if k in st.kinds},
        "decision_variables": len(outcome.prob.variables), "services": n_serv,
        "min_headway_s": outcome.prob.headway_s, "headway_from": outcome.prob.headway_source,
        "punctuality_weight_kwh_per_min": st.weight_kwh_per_min,
        "energy_kwh": {"base": e_b, "optimised": e_o},
        "saving": {"substations_net_kwh": saving,
                   "substations_net_pct": 100.0 * saving / e_b["substations_net_kwh"] if e_b["substations_net_kwh"]
                   else None,
                   "note": "substation energy net of the change of energy stored in lineside storage "
                           "(energy_kwh_net.substations_net of each run)"},
        "punctuality_cost": {
            "lateness_vs_base_min": late, "base_lateness_vs_base_min": outcome.base.lateness_min,
            "lateness_per_service_min": late / n_serv if n_serv else 0.0,
            "definition": "sum over every scheduled arrival of how much later the train arrived than the base "
                          "timetable said (early counts 0)",
            "punctuality_base": b.get("punctuality"), "punctuality_optimised": o.get("punctuality")},
        "pairs": {"base": {"episodes": len(pb), "exchanged_kwh": float(pb["exchanged_kwh"].sum()) if len(pb) else 0.0},
                  "optimised": {"episodes": len(po),
                                "exchanged_kwh": float(po["exchanged_kwh"].sum()) if len(po) else 0.0},
                  "definition": "steps where a train returning > 100 kW to the line had a train drawing > 100 kW "
                                "within 20 km; energy: the smaller of the two powers, an upper estimate"},
        "evaluations": {"simulated": outcome.simulated, "candidates": len(outcome.history),
                        "rejected": sum(1 for h in outcome.history if not h.feasible),
                        "generations": max((h.generation for h in outcome.history), default=0) + 1,
                        "budget": st.budget_evals, "search_wall_s": outcome.search_wall_s,
                        "wall_s": outcome.wall_s,
                        "evaluations_per_s": (outcome.simulated / outcome.search_wall_s if outcome.search_wall_s
                                              else None),
                        "workers": st.options.workers, "dask": bool(st.options.scheduler or st.options.dask_local)},
        "feasible": True,
        "files": {"scenario": SCENARIO_FILE, "services": "services.csv", "evaluations": "evaluations.csv",
                  "pairs": ["pairs_base.csv", "pairs_optimised.csv"], "report": "report.html"},
    }


def write_all(outcome: Any, out_dir: Path) -> dict[str, Any]:
    """Every file; summary.json last (written only when the rest is)."""
    from railnet.io.writers import write_table
    from railnet.optimise.timetable_report import write_report

    out_dir.mkdir(parents=True, exist_ok=True)
    write_scenario(outcome, out_dir)
    ev, sv = evaluations_table(outcome), services_table(outcome)
    pb, po = pairs_table(outcome.base_detail), pairs_table(outcome.best_detail)
    write_table(out_dir / "services", sv, "csv")
    write_table(out_dir / "evaluations", ev, "csv")
    write_table(out_dir / "pairs_base", pb, "csv")
    write_table(out_dir / "pairs_optimised", po, "csv")
    summ = summary(outcome)
    write_report(summ, ev, sv, pb, po, out_dir)
    write_json(out_dir / "summary.json", summ)
    return summ
