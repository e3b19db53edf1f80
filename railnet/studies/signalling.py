"""Signalling impact studies of thesis 4.5.

- :func:`batteries_cases` (Figs 4.42-4.43): a two-train traffic scenario with 0..3 batteries, without signalling
  (the trains follow their optimised missions: one brakes while the other uses its energy) and with it (ETCS
  supervision; a red signal holds the running train while the other brakes). Recovered energy as a share of the
  braking work (electric + pneumatic at the wheels).
- :func:`emergency_cases` (Figs 4.47-4.48): one train on short, medium and long routes stopping at their stations,
  with 0..3 ETCS emergency interventions (pneumatic emergency brake to a stop, then on again) evenly spaced along
  the route; the energy saved by regeneration against their number.
- :func:`slowdown_cases` (Figs 4.44-4.46): one train meeting a sudden slowdown, handled by the driver, by an ETCS
  service brake intervention (late driver) or by an emergency intervention (late driver, no service brake command).

Cases are scenario files written into a work directory; :func:`signalling_case` simulates one from its text (a
pure function of the text and of the topology and vehicle files it names), through :mod:`railnet.sweep`.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from railnet.errors import InputError
from railnet.studies.common import thesis_battery_doc
from railnet.sweep import case_function

KMH = 1 / 3.6

#: thesis vehicles: bundled file, line, blending read from the thesis's figures (docs/studies.md), target speed
THESIS_VEHICLES: dict[str, dict[str, Any]] = {
    "e464": {"vehicle": {"file": "e464_5vivalto", "supply_system": "3kV_DC", "blending": "electric_request"},
             "topology": "rimini_bologna", "track": "1", "traffic": "e464_twoway_sim2", "origin": "Forli",
             # regional service stopping everywhere: short, medium, long routes (thesis: 10, 25, 50 km)
             "routes": {"short": ("Forlimpopoli-Bertinoro", ["Villa Selva"]),
                        "medium": ("Gambettola", ["Villa Selva", "Forlimpopoli-Bertinoro", "Cesena"]),
                        "long": ("Rimini", ["Villa Selva", "Forlimpopoli-Bertinoro", "Cesena", "Gambettola",
                                            "Savignano sul Rubicone", "Santarcangelo di Romagna",
                                            "Santa Giustina di Romagna", "Rimini Fiera"])}},
    "etr1000": {"vehicle": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800},
                "topology": "direttissima", "track": "1", "traffic": "etr1000_twoway_sim2",
                "origin": "Firenze Rovezzano",
                # stops at junctions every 25-50 km (thesis: 50, 100, 200 km)
                "routes": {"short": ("Arezzo Nord", ["Valdarno Nord"]),
                           "medium": ("Chiusi Nord", ["Valdarno Nord", "Arezzo Nord"]),
                           "long": ("Orte Sud", ["Valdarno Nord", "Arezzo Nord", "Chiusi Nord", "Orvieto Nord"])}},
}


def thesis_vehicle(name: str) -> dict[str, Any]:
    if name not in THESIS_VEHICLES:
        raise InputError.single("--vehicles", "", f"unknown vehicle {name!r}, expected one of "
                                                  f"{sorted(THESIS_VEHICLES)}")
    return THESIS_VEHICLES[name]


def run_file(path: str, planned_train: str | None = None) -> dict[str, float]:
    """Simulate a scenario file; the whole-run energies [kWh] and intervention counts. With ``planned_train``
    also that train's own regeneration and braking work (``planned_*``: the braking the schedule planned)."""
    from railnet.engine.simulate import simulate
    from railnet.scenario import load_scenario

    res = simulate(load_scenario(path), adequacy=False)
    e = res.summary["energy_kwh"]
    ev = res.events
    out = {f"{k}_kwh": float(v) for k, v in e.items() if k in (
        "substations", "traction", "regen_to_line", "rheostat", "mech_brake", "line_losses", "storage_charge",
        "storage_discharge")}
    status = ev.loc[ev["event"] == "status", "detail"].astype(str)
    # an emergency stop is logged as an emergency_brake event, a supervision EBI as a status change (or both)
    ebi = (status.str.startswith("EBI") & status.str.endswith("Intervention")).sum()
    out["emergency_interventions"] = int(max((ev["event"] == "emergency_brake").sum(), ebi))
    # every service brake intervention, whichever curve triggered it (target, ceiling)
    out["service_interventions"] = int((ev["event"] == "service_brake").sum())
    out["recovered_pct_of_traction"] = 100.0 * out["regen_to_line_kwh"] / max(out["traction_kwh"], 1e-9)
    tr = res.trains
    dt = float(res.summary["dt_s"])
    out["electric_brake_kwh"] = float((tr["brake_electric_n"] * tr["speed_mps"]).sum() * dt / 3.6e6)
    out["pneumatic_brake_kwh"] = float((tr["brake_pneumatic_n"] * tr["speed_mps"]).sum() * dt / 3.6e6)
    braking = out["electric_brake_kwh"] + out["pneumatic_brake_kwh"]
    out["recovered_pct_of_braking"] = 100.0 * out["regen_to_line_kwh"] / max(braking, 1e-9)
    out["simulated_s"] = float(res.summary["simulated_s"])
    if planned_train is not None:
        g = tr[tr["train_id"] == planned_train]
        out["planned_regen_kwh"] = float((-g["power_pantograph_w"]).clip(lower=0).sum() * dt / 3.6e6)
        out["planned_braking_kwh"] = float(((g["brake_electric_n"] + g["brake_pneumatic_n"]) * g["speed_mps"]).sum()
                                           * dt / 3.6e6)
        out["planned_recovered_pct_of_braking"] = 100.0 * out["planned_regen_kwh"] / max(out["planned_braking_kwh"],
                                                                                         1e-9)
    return out


@case_function(version="1")
def signalling_case(case: dict) -> dict[str, float]:
    """:func:`run_file` of the scenario text ``case["scenario_yaml"]`` (the sweep's case function): the text is the
    case, so a rerun finds it in the cache wherever the generated file was written."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="railnet-signalling-case-") as tmp:
        path = Path(tmp) / case["name"]
        path.write_text(case["scenario_yaml"])
        return run_file(str(path), case.get("planned_train"))


def file_case(path: str, planned_train: str | None = None) -> dict:
    """The sweep case of a generated scenario file: its text, its name, and its topology and vehicle files
    (``planned_train``: see :func:`run_file`)."""
    from railnet.sweep import scenario_files

    return {"scenario_yaml": Path(path).read_text(), "name": Path(path).name, "planned_train": planned_train,
            "files": scenario_files(path)[1:]}


def _write(doc: dict, path: Path) -> str:
    from railnet.io.writers import atomic_write
    from railnet.model.scenario import ScenarioFile

    ScenarioFile.model_validate(doc)
    text = yaml.safe_dump(doc, sort_keys=False)
    atomic_write(path, lambda p: p.write_text(text))
    return str(path)


def _substations(topology: str) -> list[tuple[str, float]]:
    from railnet import paths
    from railnet.io.loader import load_topology

    topo = load_topology(paths.topologies_dir() / f"{topology}.yaml")
    return [(s.id, s.km) for s in topo.line.electrical.substations]


# ------------------------------------------------------------------------------------------------------------------
# Figs 4.42-4.43: recovered energy with and without signalling, 0..3 batteries
# ------------------------------------------------------------------------------------------------------------------


def batteries_cases(vehicle: str, work: Path, counts: Sequence[int] = (0, 1, 2, 3),
                    notice_m: float = 4000.0) -> list[tuple[dict, str]]:
    """(labels, scenario file) per battery count and signalling on/off, from the bundled two-way scenario in which
    one train brakes while the other goes on and can use its energy (thesis 4.4, second simulation).

    Batteries are taken closest-first to the trains' planned braking points. With signalling, the train that goes
    on meets a red signal (the first one ``notice_m`` ahead of it a minute before the other starts braking), red
    until a minute after the other has stopped: it must brake for the signal while the other brakes, instead of
    taking the energy (the optimised schedule upset by a signalling constraint).
    """
    from railnet import paths

    tv = thesis_vehicle(vehicle)
    base = yaml.safe_load((paths.timetables_dir() / "thesis" / f"{tv['traffic']}.yaml").read_text())
    base["topology"] = tv["topology"]
    brake_km = [r["profile"]["brake_at_km"] for r in base["runs"] if "brake_at_km" in r["profile"]]
    subs = dict(_substations(tv["topology"]))
    own = [d["substation"] for d in base["storage"]]
    order = sorted(own, key=lambda s: min(abs(subs[s] - k) for k in brake_km))
    red, planned = _red_for_the_running_train(base, notice_m, work)
    cases = []
    for n in counts:
        if not 0 <= n <= len(order):
            raise InputError.single("--batteries", "", f"battery counts must be in 0..{len(order)}, got {n}")
        for sig in (False, True):
            doc = copy.deepcopy(base)
            doc["name"] = f"{vehicle}_batteries{n}_{'signalling' if sig else 'free'}"
            doc["storage"] = [thesis_battery_doc(f"B_{s.replace(' ', '_')}", s) for s in order[:n]]
            if sig:
                doc["signalling"] = {"enabled": True, "constraints": [red]}
            cases.append(({"vehicle": vehicle, "batteries": n, "signalling": sig, "planned_train": planned},
                          _write(doc, work / f"{doc['name']}.yaml")))
    return cases


def _red_for_the_running_train(base: dict, notice_m: float, work: Path) -> tuple[dict, str]:
    """The red-signal constraint for the train that goes on, and the id of the train that brakes first."""
    from railnet import paths
    from railnet.engine.simulate import simulate
    from railnet.io.loader import load_topology
    from railnet.scenario import load_scenario
    from railnet.signalling.inputs import build_layouts

    pre = copy.deepcopy(base)
    pre["storage"] = []
    pre["power"] = {"supply": "ideal"}
    res = simulate(load_scenario(_write(pre, work / "_pre.yaml")), adequacy=False)
    ev = res.events
    brakes = ev[ev["event"] == "brake_by_request"].sort_values("t_s")
    first, t_b = str(brakes["train_id"].iloc[0]), float(brakes["t_s"].iloc[0])
    t_stop = float(ev[(ev["event"] == "stop") & (ev["train_id"] == first)]["t_s"].min())
    other = next(r for r in base["runs"] if r["id"] != first)
    tr = res.trains[res.trains["train_id"] == other["id"]]
    t_see = max(0.0, t_b - 60.0)
    pos = float(np.interp(t_see, tr["t_s"], tr["position_m"]))
    d = 1 if other["profile"].get("direction", "increasing") == "increasing" else -1
    topo = load_topology(paths.topologies_dir() / f"{base['topology']}.yaml")
    lay = next(x for x in build_layouts(topo.line.signalling, topo.line.length_km)
               if x.track == str(other["track"]) and x.direction == d)
    ahead = [(sid, m) for sid, m in zip(lay.signal_ids, lay.signal_m, strict=True) if d * (m - pos) >= notice_m]
    sid = min(ahead, key=lambda p: d * (p[1] - pos))[0]
    return {"kind": "red_signal", "signal": sid, "from_s": t_see, "until_s": t_stop + 60.0}, first


# ------------------------------------------------------------------------------------------------------------------
# Figs 4.47-4.48: saved energy against the number of emergency interventions
# ------------------------------------------------------------------------------------------------------------------


def _km(topology: str, station: str) -> float:
    from railnet import paths
    from railnet.io.loader import load_topology

    return load_topology(paths.topologies_dir() / f"{topology}.yaml").station(station).km


HOLD_S = 120.0  # an emergency stop is held this long [s]: the train stops, waits and goes on


def route_doc(vehicle: str, route: str, emergency_at_s: Sequence[float] = (), hold_s: float = HOLD_S,
              ideal: bool = False, dt_s: float = 0.5) -> dict:
    """One train on a timetable route (``short``/``medium``/``long``) stopping at its stations, with a battery at
    every substation of the route; an unconditional emergency stop at each time of ``emergency_at_s`` (active
    ``hold_s``: the train stops, waits and goes on)."""
    tv = thesis_vehicle(vehicle)
    if route not in tv["routes"]:
        raise InputError.single("--routes", "", f"unknown route {route!r}, expected one of {sorted(tv['routes'])}")
    dest, stops = tv["routes"][route]
    start, end = _km(tv["topology"], tv["origin"]), _km(tv["topology"], dest)
    subs = _feeding(tv["topology"], start, end)
    return {
        "name": f"{vehicle}_{route}_eb{len(emergency_at_s)}", "topology": tv["topology"], "dt_s": dt_s,
        "power": {"max_voltage_v": 3900.0, **({"supply": "ideal"} if ideal else {})},
        "vehicles": {"train": dict(tv["vehicle"])},
        "storage": [] if ideal else [thesis_battery_doc(f"B_{s.replace(' ', '_')}", s)
                                     for s in subs],
        "signalling": {"enabled": True, "constraints": [
            {"kind": "emergency_stop", "from_s": float(t), "until_s": float(t) + hold_s, "trains": ["T"]}
            for t in emergency_at_s]},
        "runs": [{"id": "T", "vehicle": "train", "track": tv["track"],
                  "profile": {"kind": "timetable", "from": tv["origin"], "to": dest,
                              "stops": [{"station": x, "dwell_s": 60.0} for x in stops]}}]}


def _feeding(topology: str, a_km: float, b_km: float) -> list[str]:
    """Substations from the last one at or before ``a_km`` to the first one at or beyond ``b_km``."""
    subs = sorted(_substations(topology), key=lambda p: p[1])
    kms = [km for _, km in subs]
    lo = max([k for k, km in enumerate(kms) if km <= a_km], default=0)
    hi = min([k for k, km in enumerate(kms) if km >= b_km], default=len(kms) - 1)
    return [s for s, _ in subs[lo:hi + 1]]


def route_length_km(vehicle: str, route: str) -> float:
    tv = thesis_vehicle(vehicle)
    return abs(_km(tv["topology"], tv["routes"][route][0]) - _km(tv["topology"], tv["origin"]))


def _time_at_km(doc: dict, km: float, work: Path) -> float:
    """First time [s] the train passes ``km`` at 70 % or more of its top speed in that run (not in a station)."""
    from railnet.engine.simulate import simulate
    from railnet.scenario import load_scenario

    res = simulate(load_scenario(_write(doc, work / "_pre.yaml")), adequacy=False)
    tr = res.trains
    v = tr["speed_mps"].to_numpy()
    ok = (tr["position_m"].to_numpy() >= km * 1000.0) & (v >= 0.7 * v.max())
    return float(tr["t_s"].iloc[int(np.argmax(ok))])


#: an emergency intervention is placed where the train cruises: at this share of the run's top speed or more, ...
CRUISE_SHARE = 0.9
#: ... not braking, and far enough before its next braking to reach that speed again after the stop: the distance
#: the train needed from its first departure to that speed, plus this margin [m]
CLEAR_OF_BRAKING_M = 3000.0


def _intervention_time(doc: dict, km: float, after_s: float, work: Path) -> float:
    """Time [s] of an emergency intervention aimed at ``km``: the moment, later than ``after_s``, nearest to ``km``
    at which the train of the pre-run ``doc`` cruises (:data:`CRUISE_SHARE` of its top speed, not braking) so far
    before it next brakes that, stopped there, it would reach cruising speed again (its own acceleration distance
    from the first departure + :data:`CLEAR_OF_BRAKING_M`). So every intervention costs a full stop from cruising
    speed and a full restart; one just before a planned stop would cost little (the train was about to brake
    anyway and restarts only for the last stretch). Without such a moment (routes that never cruise that long):
    the first passage of ``km`` at 70 % of the top speed."""
    from railnet.engine.simulate import simulate
    from railnet.scenario import load_scenario

    res = simulate(load_scenario(_write(doc, work / "_pre.yaml")), adequacy=False)
    tr = res.trains
    t, x, v = (tr[c].to_numpy() for c in ("t_s", "position_m", "speed_mps"))
    braking = (tr["brake_electric_n"].to_numpy() + tr["brake_pneumatic_n"].to_numpy()) > 0.0
    cruise = v >= CRUISE_SHARE * v.max()
    accel_m = abs(x[int(np.argmax(cruise))] - x[0])
    next_brake_m = np.empty_like(x)  # position where the train next brakes (inf: never again)
    nxt = np.inf
    for i in range(len(x) - 1, -1, -1):
        if braking[i]:
            nxt = x[i]
        next_brake_m[i] = nxt
    ok = cruise & ~braking & (next_brake_m - x >= accel_m + CLEAR_OF_BRAKING_M) & (t > after_s)
    if not ok.any():
        late = (x >= km * 1000.0) & (v >= 0.7 * v.max()) & (t > after_s)
        return float(t[int(np.argmax(late))])
    idx = np.flatnonzero(ok)
    return float(t[idx[int(np.argmin(np.abs(x[idx] - km * 1000.0)))]])


def emergency_cases(vehicle: str, work: Path, routes: Sequence[str] = ("short", "medium", "long"),
                    counts: Sequence[int] = (0, 1, 2, 3), dt_s: float = 0.5) -> list[tuple[dict, str]]:
    """(labels, scenario file) per route and number of emergency interventions. The n interventions are aimed at
    origin + length k / (n + 1), k = 1..n, each moved to the nearest moment the train cruises clear of its next
    braking (:func:`_intervention_time`; times from pre-runs on an ideal supply, each with the earlier
    interventions in place)."""
    tv = thesis_vehicle(vehicle)
    cases = []
    for route in routes:
        start = _km(tv["topology"], tv["origin"])
        length = route_length_km(vehicle, route) if route in tv["routes"] else 0.0
        for n in counts:
            if not 0 <= n <= 5:
                raise InputError.single("--interventions", "", f"must be in 0..5, got {n}")
            times: list[float] = []
            for k in range(1, n + 1):
                after = times[-1] + HOLD_S if times else 0.0
                times.append(_intervention_time(route_doc(vehicle, route, times, ideal=True, dt_s=dt_s),
                                                start + length * k / (n + 1), after, work))
            doc = route_doc(vehicle, route, times, dt_s=dt_s)
            cases.append(({"vehicle": vehicle, "route": route, "route_km": length, "interventions": n},
                          _write(doc, work / f"{doc['name']}.yaml")))
    return cases


# ------------------------------------------------------------------------------------------------------------------
# Figs 4.44-4.46: a sudden slowdown handled by the driver, a service or an emergency intervention
# ------------------------------------------------------------------------------------------------------------------


def slowdown_cases(vehicle: str, work: Path, route: str = "short", slowdown_kmh: float = 100.0,
                   notice_m: float = 2500.0) -> list[tuple[dict, str]]:
    """(labels, scenario file) for the three ways of meeting a speed restriction that appears ``notice_m`` before
    the train at cruising speed, halfway along the route: the driver brakes for it; a late driver gets an ETCS
    service brake intervention; a late driver without the service brake command gets an emergency intervention."""
    tv = thesis_vehicle(vehicle)
    start = _km(tv["topology"], tv["origin"])
    dest, stops = tv["routes"][route]
    first = stops[0] if stops else dest
    end = _km(tv["topology"], first)
    mid = 0.5 * (start + end)

    def doc_to_first_stop(ideal: bool) -> dict:
        d = route_doc(vehicle, route, ideal=ideal)
        d["runs"][0]["profile"].update({"to": first, "stops": []})
        return d

    t_appear = _time_at_km(doc_to_first_stop(True), mid - notice_m / 1000.0, work)
    cases = []
    for how in ("driver", "service_intervention", "emergency_intervention"):
        doc = doc_to_first_stop(False)
        doc["name"] = f"{vehicle}_slowdown_{how}"
        sig: dict[str, Any] = {"enabled": True, "constraints": [
            {"kind": "speed_restriction", "track": tv["track"], "from_km": mid, "to_km": mid + 2.0,
             "speed_kmh": slowdown_kmh, "from_s": t_appear}]}
        if how != "driver":  # a late driver who reacts only well after the Warning: the on-board intervenes
            sig["driver"] = {"late": True, "reaction_s": 30.0}
        if how == "emergency_intervention":
            sig["service_brake_command"] = False
        doc["signalling"] = sig
        cases.append(({"vehicle": vehicle, "handled_by": how}, _write(doc, work / f"{doc['name']}.yaml")))
    return cases


def slowdown_verdict(vehicle: str, table) -> str:
    """One sentence on the slowdown cases of ``vehicle`` (a table indexed by ``handled_by``): how much a service
    and an emergency intervention recover against the driver's own braking (thesis 4.5: an intervention cuts the
    recovery), with the measured figures, whichever way they go."""
    drv = float(table.loc["driver", "regen_to_line_kwh"])
    parts = []
    for how, name in (("service_intervention", "a service brake intervention"),
                      ("emergency_intervention", "an emergency intervention")):
        if how not in table.index:
            continue
        x = float(table.loc[how, "regen_to_line_kwh"])
        word = "less" if x < drv else "not less"
        parts.append(f"with {name} the train recovers {word} than with the driver's own braking ({x:.1f} kWh "
                     f"against {drv:.1f}, {100.0 * (x - drv) / max(drv, 1e-9):+.0f} %)")
    return f"{vehicle} slowdown: " + "; ".join(parts) + "."
