"""``railnet study supply``: the supply-adequacy study of a scenario (railnet.supply): the run with every
substation in service, optional variants with one transformer + rectifier group out at a substation
(``groups_out``), and optionally its N-1 cases (each substation out for the whole run), each assessed against
the line's ``electrical.ratings``.

A group out is the substation with one group fewer: its rating drops by that group's and its internal resistance
rises as the groups in parallel are fewer (R x n / (n - 1) for n equal groups in service), so the run itself
sees the weaker substation.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import pandas as pd

from railnet.errors import InputError, Problem
from railnet.sweep import case_function, scenario_files

BASE = "base"
SUBSTATION_COLUMNS = ["case", "substation", "rated_power_w", "groups_in_service", "peak_power_w_1min",
                      "peak_power_w_15min", "peak_power_w_60min", "overload_s", "thermal_utilisation_max",
                      "adequate", "tripped", "grid_energy_kwh", "dc_energy_kwh", "min_busbar_voltage_v"]


def with_group_out(scn: Any, substation: str, option: str = "--groups-out") -> Any:
    """The scenario with one more group of ``substation`` out of service (module doc); InputError naming
    ``option`` when the substation is unknown, unrated or has a single group left."""
    from railnet.model.line import Topology

    topo = scn.topology
    el = topo.line.electrical
    ids = [s.id for s in el.substations] if el is not None else []
    if substation not in ids:
        raise InputError(Problem(option, "", f"unknown substation {substation!r}, expected one of {ids}"))
    r = el.ratings.rating_of(substation) if el.ratings is not None else None
    if r is None:
        raise InputError(Problem(option, "", f"substation {substation!r} has no rating (electrical.ratings)"))
    n = len(r.in_service())
    if n < 2:
        raise InputError(Problem(option, "", f"substation {substation!r} has {n} group in service: taking it out "
                                             "is a substation outage (use --n-1)"))
    ratings = el.ratings.model_copy(update={"substations": {**el.ratings.substations,
                                                            substation: r.model_copy(update={"groups_out":
                                                                                             r.groups_out + 1})}})
    subs = [s.model_copy(update={"resistance_ohm": s.resistance_ohm * n / (n - 1)}) if s.id == substation else s
            for s in el.substations]
    line = topo.line.model_copy(update={"electrical": el.model_copy(update={"substations": subs,
                                                                            "ratings": ratings})})
    return replace(scn, topology=Topology(line, topo.source))


@case_function(version="1")
def supply_case(case: dict[str, Any]) -> dict[str, Any]:
    """One run of ``case["scenario"]`` with ``case["outage"]`` (a substation out, or None) and the substations of
    ``case["groups_out"]`` each with one group out; returns its adequacy sections (railnet.supply)."""
    from railnet import load_scenario, simulate
    from railnet.model.outage import Outage

    scn = load_scenario(case["scenario"])
    for sid in case.get("groups_out") or []:
        scn = with_group_out(scn, sid)
    if case.get("outage") is not None:
        scn = replace(scn, spec=scn.spec.model_copy(update={"outages": [*scn.spec.outages,
                                                                        Outage(substation=case["outage"])]}))
    res = simulate(scn, dt_s=case.get("dt_s"))
    s = res.summary
    keep = ("substations", "protection", "conductors", "voltage_limits", "supply_adequacy")
    out = {k: s.get(k) for k in keep}
    out["metering"] = res.table("metering").to_dict("records") if "metering" in res.table_names else []
    out["min_pantograph_voltage_v"] = s.get("min_pantograph_voltage_v")
    return out


def check_scenario(scenario: str | Path) -> list[str]:
    """Substation ids of a scenario whose line has a DC network and ratings; InputError otherwise."""
    from railnet import load_scenario

    scn = load_scenario(scenario)
    el = scn.topology.line.electrical
    if getattr(scn, "station", None) is not None:
        raise InputError(Problem(str(scenario), "", "a supply study runs a line scenario, not a station area"))
    if el is None or scn.spec.power.supply != "auto":
        raise InputError(Problem(str(scenario), "topology", "a supply study needs a DC network: the line has no "
                                                            "electrical part or the scenario's supply is ideal"))
    if el.ratings is None:
        raise InputError(Problem(scn.topology.source, "electrical.ratings", "required for a supply study: the "
                                 "substations' groups, breakers and conductor ratings (docs/formats.md)"))
    return [s.id for s in el.substations]


def cases(scenario: str | Path, groups_out: list[str], n_1: bool, dt_s: float | None) -> list[dict[str, Any]]:
    """The study's cases: the base run, one per ``groups_out`` substation, and with ``n_1`` one per substation."""
    ids = check_scenario(scenario)
    from railnet import load_scenario

    scn = load_scenario(scenario)
    for sid in groups_out:
        with_group_out(scn, sid)  # refuses a bad id before anything runs
    files = scenario_files(scenario)
    out = [{"label": BASE, "scenario": str(scenario), "outage": None, "groups_out": [], "dt_s": dt_s, "files": files}]
    out += [{"label": f"{sid} one group out", "scenario": str(scenario), "outage": None, "groups_out": [sid],
             "dt_s": dt_s, "files": files} for sid in groups_out]
    if n_1:
        out += [{"label": f"{sid} out", "scenario": str(scenario), "outage": sid, "groups_out": [], "dt_s": dt_s,
                 "files": files} for sid in ids]
    return out


def substation_rows(label: str, r: dict[str, Any]) -> list[dict[str, Any]]:
    return [{"case": label, "substation": sid, **{k: f.get(k) for k in SUBSTATION_COLUMNS[2:]}}
            for sid, f in (r.get("substations") or {}).items()]


def case_lines(label: str, r: dict[str, Any]) -> list[str]:
    """A case's findings, prefixed with its label."""
    return [f"{label}: {x}" for x in (r.get("supply_adequacy") or {}).get("findings", [])]


def tables(labels: list[str], results: list[dict[str, Any]]) -> dict[str, pd.DataFrame]:
    """The study's tables: substations (every case), protection and conductors (per case), metering (base)."""
    subs = pd.DataFrame([row for lab, r in zip(labels, results, strict=True) for row in substation_rows(lab, r)],
                        columns=SUBSTATION_COLUMNS)
    prot = pd.DataFrame([{"case": lab, "section": sec["section"], "substation": b["substation"],
                          "direction": b["direction"], "setting_a": b.get("setting_a"), "max_load_a": b["max_load_a"],
                          "min_fault_a_both_ends": b["min_fault_a_both_ends"], "at_km_both_ends": b["at_km_both_ends"],
                          "min_fault_a_neighbour_out": b["min_fault_a_neighbour_out"],
                          "at_km_neighbour_out": b["at_km_neighbour_out"], "section_ok": sec["ok"]}
                         for lab, r in zip(labels, results, strict=True)
                         for sec in (r.get("protection") or {}).get("sections", []) for b in sec["breakers"]])
    cond = pd.DataFrame([{"case": lab, "track": s["track"], "from_km": s["from_km"], "to_km": s["to_km"],
                          "type": s.get("type"),
                          **{f"rms_a_{w}": s["rms_a"].get(w) for w in ("5min", "15min", "60min")},
                          "max_loading": s.get("max_loading")}
                         for lab, r in zip(labels, results, strict=True)
                         for s in (r.get("conductors") or {}).get("segments", [])])
    return {"substations": subs, "protection": prot, "conductors": cond,
            "metering": pd.DataFrame(results[0].get("metering") or [])}


def report_html(path: Path, scenario: str, labels: list[str], results: list[dict[str, Any]]) -> Path:
    """adequacy.html: the base case's adequacy section and every case's findings."""
    from railnet.io.writers import atomic_write
    from railnet.report.html import CSS
    from railnet.report.htmlparts import esc
    from railnet.report.supply_adequacy import adequacy_section

    parts = [f"<h1>Supply adequacy: {esc(scenario)}</h1>"]
    short, long = adequacy_section(results[0])
    parts += [short, *long]
    for lab, r in zip(labels[1:], results[1:], strict=True):
        s, lg = adequacy_section(r)
        parts += [f"<h2>Case: {esc(lab)}</h2>", s.replace("<h2>Supply adequacy</h2>", ""), *lg]
    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Supply adequacy</title>"
           f"<style>{CSS}</style></head><body>\n" + "\n".join(parts) + "\n</body></html>\n")
    atomic_write(path, lambda p: p.write_text(doc, encoding="utf-8"))
    return path
