"""``simulate(scenario)``: build routes and the engine, run it, and assemble :class:`Results` (numbers and tables;
figures are drawn by railnet.report.run_figures after the run)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from railnet.driving.plan import styled_vehicle
from railnet.engine.core import Engine, EngineConfig, EngineOutput
from railnet.engine.planning import plan_routes, station_routes
from railnet.engine.stops import departures, punctuality, stops_table
from railnet.results import EVENT_COLUMNS, Results, stream_supply_quality
from railnet.scenario import Scenario
from railnet.units import G_MPS2, J_PER_KWH, MPS_TO_KMH


def simulate(scenario: Scenario, progress: Callable[[float], None] | None = None, **overrides: Any) -> Results:
    """Run a scenario: a line's, or a station area's (``scenario.station``: its component runs in the engine as
    signalling does). Overrides: ``dt_s``, ``until_s``, ``record``, ``supply``, ``signalling`` (False: off; line
    runs), ``tables`` (a :class:`railnet.io.tables.TableStore` the time series stream to; default in memory,
    spilling to a temporary directory for big runs), ``adequacy`` (False: skip the supply-adequacy assessment of
    lines with ratings, railnet.supply, about a third of a peak run's time: the optimisers' and the studies'
    case runs, which read energies and voltages, pass it; `railnet study supply` and `railnet run` keep it)."""
    t_start = time.perf_counter()
    spec = scenario.spec
    station = scenario.station
    dt_s = float(overrides.get("dt_s") or spec.dt_s)
    cfg = _config(scenario, dt_s, overrides)
    if station is None:
        routes = plan_routes(scenario, dt_s)
        vehicles = [styled_vehicle(scenario.vehicles[r.vehicle], r.style) for r in spec.runs]
    else:  # the services on the station's virtual line
        routes = station_routes(scenario, dt_s)
        vehicles = [scenario.vehicles[r.vehicle] for r in spec.runs]
    ids = [r.id for r in spec.runs]
    eng = Engine(scenario.topology, vehicles, routes, [r.depart_s for r in spec.runs], ids, cfg, station)
    out = eng.run(progress)
    if eng.station is not None:
        eng.station.finish_run(out.arrival_s)
    res = assemble(scenario, eng, out, t_start, bool(overrides.get("adequacy", True)))
    if station is not None and eng.station is not None:
        from railnet.engine.station import station_outputs

        station_outputs(res, station, eng.station, out.simulated_s)
    return res


def _config(scenario: Scenario, dt_s: float, overrides: dict[str, Any]) -> EngineConfig:
    """The engine's configuration of a scenario with the overrides of :func:`simulate`. A station run has the
    station's signalling (always on) and no storage devices or outages."""
    from railnet.power.solver import PowerOptions

    spec, ps = scenario.spec, scenario.spec.power
    opts = PowerOptions(max_voltage_v=ps.max_voltage_v, lv_limitation=ps.lv_limitation, lv_full_v=ps.lv_full_v,
                        lv_zero_v=ps.lv_zero_v, substation_limit=ps.substation_limit, simplified=ps.simplified)
    common = dict(dt_s=dt_s, until_s=overrides.get("until_s", spec.until_s), curve_formula=spec.curve_formula,
                  record=bool(overrides.get("record", True)), supply=overrides.get("supply", ps.supply),
                  power_options=opts, limiter_tau_s=ps.limiter_tau_s, limiter_gain=ps.limiter_gain,
                  source=scenario.source, tables=overrides.get("tables"))
    if scenario.station is not None:
        return EngineConfig(**common, signalling=spec.signalling)
    return EngineConfig(**common,
                        storage_devices=(list(spec.storage) if spec.replace_storage
                                         else list(scenario.topology.line.storage) + list(spec.storage)),
                        storage_source=scenario.source,
                        signalling=None if overrides.get("signalling") is False else spec.signalling,
                        outages=[(o.substation, float(o.from_s or 0.0),
                                  np.inf if o.to_s is None else float(o.to_s)) for o in spec.outages])


def _mech_ledger(eng: Engine, out: EngineOutput) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    j = out.ledger.j
    kinetic = 0.5 * eng.fleet.inertial_mass_kg * eng.v**2
    per = {
        "traction_work": j["traction_work"], "kinetic_change": kinetic, "potential_change": j["potential_change"],
        "resistance": j["resistance"], "brake_electric": j["brake_electric"],
        "brake_pneumatic": j["brake_pneumatic"],
    }
    per["residual"] = (per["traction_work"] - per["kinetic_change"] - per["potential_change"] - per["resistance"]
                       - per["brake_electric"] - per["brake_pneumatic"])
    return {k: float(v.sum() / J_PER_KWH) for k, v in per.items()}, per


def _elec_ledger(out: EngineOutput) -> dict[str, float]:
    """The electrical ledger (DESIGN): from the network snapshots, or from an ideal receptive supply."""
    j = out.ledger.j
    tot = lambda k: float(j[k].sum() / J_PER_KWH)  # noqa: E731
    if out.network:
        st = {k: v / J_PER_KWH for k, v in out.supply_totals.items()}
        kwh = {"traction": tot("pant_draw"), "regen_to_line": tot("pant_return"),
               "rheostat": tot("rheostat") + tot("rheostat_line"), "aux": tot("aux"), "mech_brake": tot("mech_brake"),
               "curtailed": tot("curtailed")}
    else:
        kwh = {k: tot(k) for k in ("traction", "regen_to_line", "rheostat", "aux", "mech_brake")}
        kwh["curtailed"] = 0.0
        st = {"substations": kwh["traction"], "grid_return": kwh["regen_to_line"], "substation_losses": 0.0,
              "line_losses": 0.0}
    e = {**st, **kwh, "storage_charge": st.get("storage_charge", 0.0),
         "storage_discharge": st.get("storage_discharge", 0.0),
         "storage_losses": float(out.storage_summary.get("ledger_kwh", {}).get("storage_losses", 0.0))}
    e["residual"] = (e["substations"] - e["grid_return"] - e["substation_losses"] - e["line_losses"] - e["traction"]
                     + e["regen_to_line"] - e["storage_charge"] + e["storage_discharge"])
    return e


def assemble(scn: Scenario, eng: Engine, out: EngineOutput, t_start: float, adequacy: bool = True) -> Results:
    """Summary, energy table and events of an engine run (``adequacy``: with the supply-adequacy assessment)."""
    mech, per = _mech_ledger(eng, out)
    elec = _elec_ledger(out)
    j = out.ledger.j
    trains: dict[str, Any] = {}
    for i, run in enumerate(scn.spec.runs):
        arr = out.arrival_s[i]
        pn_mj = j["brake_pneumatic"][i] / 1e6
        trains[run.id] = {
            "vehicle": scn.vehicles[run.vehicle].name,
            "track": run.track,
            "depart_s": float(out.depart_s[i]),
            "arrival_s": None if not np.isfinite(arr) else float(arr),
            "running_time_s": None if not np.isfinite(arr) else float(arr - out.depart_s[i]),
            "distance_m": float(out.distance_m[i]),
            "max_speed_kmh": float(out.max_speed_mps[i] * MPS_TO_KMH),
            "energy_drawn_kwh": float(j["pant_draw" if out.network else "traction"][i] / J_PER_KWH),
            "energy_regenerated_kwh": float(j["pant_return" if out.network else "regen_to_line"][i] / J_PER_KWH),
            "energy_aux_kwh": float(j["aux"][i] / J_PER_KWH),
            "energy_rheostat_kwh": float((j["rheostat"][i] + j["rheostat_line"][i]) / J_PER_KWH),
            "brake_pneumatic_mj": float(pn_mj),
            "brake_pad_wear_cm3": float(pn_mj * eng.fleet.pad_wear[i]),
            "specific_energy_wh_per_tkm": (float(j["pant_draw" if out.network else "traction"][i]
                                                 - j["pant_return" if out.network else "regen_to_line"][i]) / 3600.0
                                           / (eng.fleet.mass_kg[i] / 1e3 * max(out.distance_m[i], 1.0) / 1e3)),
            "brake_applications": int(out.brake_applications[i]) if out.brake_applications is not None else 0,
            "stops": [{"station": s, "arrival_s": a, "departure_s": None if not np.isfinite(d) else d}
                      for s, a, d in out.stop_times[i]],
        }
    rows = []
    for i, run in enumerate(scn.spec.runs):
        row = {"train_id": run.id}
        keys = (("traction", "pant_draw"), ("regen_to_line", "pant_return")) if out.network else (
            ("traction", "traction"), ("regen_to_line", "regen_to_line"))
        for k, src in (*keys, ("aux", "aux"), ("rheostat", "rheostat"), ("mech_brake", "mech_brake")):
            row[f"{k}_kwh"] = float(j[src][i] / J_PER_KWH)
        if out.network:
            row["rheostat_kwh"] += float(j["rheostat_line"][i] / J_PER_KWH)
        for k, v in per.items():
            row[f"mech_{k}_kwh"] = float(v[i] / J_PER_KWH)
        rows.append(row)
    energy = pd.DataFrame(rows)
    events = pd.DataFrame([vars(e) for e in out.events], columns=EVENT_COLUMNS)
    summary: dict[str, Any] = {
        "scenario": scn.spec.name,
        "topology": scn.topology.name,
        "simulated_s": float(out.simulated_s),
        "dt_s": eng.cfg.dt_s,
        "steps": int(out.steps),
        "wall_s": 0.0,
        "real_time_factor": 0.0,
        "traffic_s": float(max(out.simulated_s - min(out.depart_s, default=0.0), 0.0)),
        "idle_s": float(out.idle_s),
        "energy_kwh": elec,
        "mechanical_energy_kwh": mech,
        "min_pantograph_voltage_v": _finite(out.pantograph_v[0]),
        "max_pantograph_voltage_v": _finite(out.pantograph_v[1]),
        "max_rail_potential_v": out.rail_max_v,
        "supply": "dc network" if out.network else "ideal (no network model)",
        "solver": out.solver or {"snapshots": 0, "non_converged_steps": 0, "curtailed_steps": 0},
        "trains": trains,
        "gravity_mps2": G_MPS2,
        "end_reason": out.end_reason,
        "stalled_trains": [s.as_dict() for s in out.stalled],
        "not_departed": list(out.not_departed),
        "safety": out.safety,
    }
    if scn.spec.outages:
        summary["outages"] = [o.model_dump() for o in scn.spec.outages]
    res = Results(summary, {"trains": out.trains, "substations": out.substations, "storage": out.storage,
                            "events": events}, energy)
    stops = stops_table(scn.spec.runs, out.stop_times, departures(eng.ids, out.events))
    if len(stops):
        res.set_table("stops", stops)
        summary["punctuality"] = punctuality(stops)
    if out.storage_summary:
        summary["storage"] = out.storage_summary
    if out.network and out.trains.columns and any(len(c) for c in res.iter_chunks("trains", ["t_s"])):
        summary["supply_quality"] = stream_supply_quality(res, eng.cfg.dt_s, series_rows=eng.steps)
    from railnet.analysis.energy import add_energy_figures, substation_sites

    topology, sites = scn.topology, None
    if scn.station is not None and out.network:  # the station area's line and graph (the virtual line has none)
        topology = scn.station.area
        sites = substation_sites(topology) + [{"id": s.id, "km": None, "reversible": s.reversible}
                                              for s in scn.station.graph.tg.electrical.substations]
    add_energy_figures(summary, res.iter_chunks("substations") if out.network else None, topology,
                       eng.cfg.storage_devices, sites)
    if adequacy and out.network and scn.station is None:
        # ratings and protection of the line (railnet.supply; nothing without electrical.ratings; station areas not
        # assessed)
        from railnet.supply.adequacy import add_supply_adequacy

        add_supply_adequacy(res, scn.topology, summary.get("outages", []), eng.cfg.storage_devices)
    summary["wall_s"] = time.perf_counter() - t_start
    summary["real_time_factor"] = real_time_factor(summary)
    return res


def real_time_factor(summary: dict[str, Any]) -> float:
    """Simulated time over the traffic (first departure to the end of the run) per wall second: the hours before
    the first departure, which the clock jumps, do not count."""
    return float(summary.get("traffic_s", summary["simulated_s"])) / max(float(summary["wall_s"]), 1e-9)


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None
