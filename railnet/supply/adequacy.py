"""The supply-adequacy evaluation of a finished run: every check of railnet.supply as summary.json sections.

``evaluate(...)`` returns the per-substation keys (merged into ``summary.substations.<id>``), the top-level
``protection``, ``conductors``, ``voltage_limits`` and ``supply_adequacy`` (findings in plain text, totals), and the
15-min metering table. Flag mode: the run is assessed after it ends; nothing is tripped.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from railnet.supply.conductors import conductor_loading, feeder_load_currents, segment_currents
from railnet.supply.nodal import build_net
from railnet.supply.protection import discrimination, setting_warnings
from railnet.supply.substations import evaluate_substations
from railnet.supply.voltage import explain, system_of, voltage_durations

TRAIN_COLUMNS = ["train_id", "t_s", "track", "position_m", "pantograph_voltage_v", "pantograph_current_a",
                 "power_pantograph_w"]
SUBSTATION_KEYS = ("rated_power_w", "peak_power_w_1min", "peak_power_w_15min", "peak_power_w_60min", "overload_s",
                   "tripped", "grid_energy_kwh")


def _max_train_current(trains: pd.DataFrame) -> dict[str, tuple[float, str, float]]:
    """Per track the largest pantograph current drawn [A], by which train and when [s]."""
    out: dict[str, tuple[float, str, float]] = {}
    if not len(trains) or "pantograph_current_a" not in trains:
        return out
    cur = trains["pantograph_current_a"].to_numpy(dtype=float)
    for track, idx in trains.groupby(trains["track"].astype(str)).indices.items():
        c = np.where(np.isfinite(cur[idx]), cur[idx], -np.inf)
        j = idx[int(np.argmax(c))]
        if np.isfinite(cur[j]) and cur[j] > 0:
            out[str(track)] = (float(cur[j]), str(trains["train_id"].iloc[j]), float(trains["t_s"].iloc[j]))
    return out


def _zones(topology: Any) -> tuple[list[float], list[str]]:
    """Chainage edges [m] and names of the zones between consecutive substations (and the line ends)."""
    subs = sorted(topology.line.electrical.substations, key=lambda s: s.km)
    L = topology.line.length_km
    edges = [0.0] + [s.km for s in subs if 0.0 < s.km < L] + [L]
    names_at = {s.km: s.id for s in subs}
    names = [f"km {a:g}-{b:g} ({names_at.get(a, 'end')}-{names_at.get(b, 'end')})"
             for a, b in zip(edges[:-1], edges[1:], strict=True)]
    return [e * 1000.0 for e in edges], names


def evaluate(topology: Any, substations: pd.DataFrame, trains: pd.DataFrame, dt_s: float,
             outages: Sequence[dict[str, Any]] = (), storage: pd.DataFrame | None = None,
             device_site: dict[str, str] | None = None) -> tuple[dict[str, Any], pd.DataFrame]:
    """(summary sections, metering table) of a run on ``topology`` (module doc). ``substations``: the long
    substations table; ``trains``: TRAIN_COLUMNS of the trains table; ``outages``: the scenario's outages
    (``substation, from_s, to_s``); ``storage`` and ``device_site`` (device -> substation): lineside storage."""
    el = topology.line.electrical
    ratings = el.ratings
    ids = [s.id for s in el.substations]
    subs_fig, metering = evaluate_substations(substations, dt_s, ids, ratings, outages)
    if len(substations):
        vmin = substations.groupby(substations["id"].astype(str))["voltage_v"].min()
        for sid, f in subs_fig.items():
            f["min_busbar_voltage_v"] = float(vmin[sid]) if sid in vmin.index and np.isfinite(vmin[sid]) else None
    no_load = float(np.median([s.voltage_v for s in el.substations]))
    system = system_of(no_load)
    edges, names = _zones(topology)
    volt = voltage_durations(trains, dt_s, system, edges, names)
    net = build_net(topology)
    t0 = float(substations["t_s"].min()) if len(substations) else 0.0
    steps = int(round((float(substations["t_s"].max()) - t0) / dt_s)) + 1 if len(substations) else 0
    seg_i, imbalance = segment_currents(net, t0, steps, dt_s, substations, trains, storage, device_site)
    cond = conductor_loading(net, seg_i, dt_s, ratings)
    cond["kcl_imbalance_a"] = imbalance
    mt = _max_train_current(trains)
    prot = discrimination(net, ratings, feeder_load_currents(net, seg_i), {k: v[0] for k, v in mt.items()})
    prot["warnings"] = setting_warnings(ratings, mt)
    umin1 = volt["umin1_v"]
    for sid, f in subs_fig.items():
        g = substations[substations["id"].astype(str) == sid] if len(substations) else substations
        f["busbar_below_umin1_s"] = float((g["voltage_v"].to_numpy(dtype=float) < umin1).sum() * dt_s) if len(g) \
            else 0.0
    findings = _findings(topology, subs_fig, prot, cond, volt, no_load)
    rated = [f for f in subs_fig.values() if f.get("rated_power_w")]
    adequacy = {
        "assessed": ratings is not None, "mode": "flag", "findings": findings,
        "substations_over_rating": sorted(s for s, f in subs_fig.items() if (f.get("overload_s") or 0) > 0),
        "substations_beyond_duty_class": sorted(s for s, f in subs_fig.items() if f.get("adequate") is False),
        "grid_energy_kwh": float(sum(f["grid_energy_kwh"] for f in rated)) if rated else None,
        "busbar_energy_kwh": float(sum(f["dc_energy_kwh"] for f in subs_fig.values())),
        "grid_losses_kwh": {k: float(sum(f["grid_losses_kwh"][k] for f in rated))
                            for k in ("no_load", "load", "rectifier")} if rated else None,
    }
    return {"substations": subs_fig, "protection": prot, "conductors": cond, "voltage_limits": volt,
            "supply_adequacy": adequacy}, metering


def _duration(s: float) -> str:
    return "a day" if s >= 86400 else f"{s / 3600:g} h" if s >= 3600 else f"{s / 60:g} min" if s >= 60 else f"{s:g} s"


def _findings(topology: Any, subs: dict[str, dict[str, Any]], prot: dict[str, Any], cond: dict[str, Any],
              volt: dict[str, Any], no_load_v: float) -> list[str]:
    """Plain-text findings: where the supply is not adequate, and what the voltage durations mean."""
    km = {s.id: s.km for s in topology.line.electrical.substations}
    out = []
    for sid, f in subs.items():
        if not f.get("rated_power_w"):
            continue
        pk = f["peak_power_w_15min"] / f["rated_power_w"]
        if f.get("adequate") is False:
            bad = [p for p in f["duty_points"] if not p["ok"]]
            worst = max(bad, key=lambda p: p["max_rms_pu"] / p["overload_pu"])
            out.append(f"{sid} (km {km[sid]:g}) overloads: {f['groups_in_service']} group(s) in service, "
                       f"{f['rated_power_w'] / 1e6:.1f} MW rated; load {worst['max_rms_pu']:.2f} pu RMS over "
                       f"{worst['used_s']:.0f} s against {worst['overload_pu']:.2f} pu allowed by duty class "
                       f"{worst['duty_class']} for {_duration(worst['duration_s'])} "
                       f"(from t = {f['thermal_limit_first_t_s']:.0f} s, "
                       f"{f['thermal_limit_s']:.0f} s beyond the class); 15-min peak {pk:.0%} of rating")
        elif (f.get("overload_s") or 0) > 0:
            out.append(f"{sid} (km {km[sid]:g}) is above its rating for {f['overload_s']:.0f} s (peak "
                       f"{f['max_load_pu']:.2f} pu) within what duty class {'/'.join(f['duty_classes'])} allows; "
                       f"15-min peak {pk:.0%} of rating")
    if prot["failing"]:
        out.append(f"protection: {len(prot['failing'])} feeding section(s) fail discrimination: "
                   + "; ".join(prot["failing"][:6]) + (" ..." if len(prot["failing"]) > 6 else ""))
    out += prot.get("warnings", [])
    if cond["overloaded"]:
        out.append(f"conductors: {len(cond['overloaded'])} contact-line segment(s) above their rating: "
                   + "; ".join(cond["overloaded"][:6]) + (" ..." if len(cond["overloaded"]) > 6 else ""))
    out += explain(volt, no_load_v)
    if not out:
        out.append("supply adequate: every substation within its duty class, every feeding section discriminates, "
                   "no conductor above its rating, no EN 50163 duration exceeded")
    return out


def merge_into_summary(summary: dict[str, Any], sections: dict[str, Any]) -> None:
    """Merge the evaluation into a run's summary (the per-substation keys into ``substations.<id>``)."""
    subs = summary.setdefault("substations", {})
    for sid, f in sections["substations"].items():
        subs.setdefault(sid, {}).update(f)
    for k in ("protection", "conductors", "voltage_limits", "supply_adequacy"):
        summary[k] = sections[k]


def add_supply_adequacy(res: Any, topology: Any, outages: Sequence[dict[str, Any]], storage_devices: Sequence[Any],
                        ) -> None:
    """The hook of ``simulate``'s assembly: evaluate a DC-network run whose line has ``electrical.ratings``,
    merge the result into ``res.summary`` and add the ``metering`` table. Nothing for other runs."""
    el = topology.line.electrical
    if el is None or el.ratings is None or res.summary.get("supply") != "dc network":
        return
    cols = [c for c in TRAIN_COLUMNS if c in res.source("trains").columns]
    trains = res.trains_subset(cols) if "pantograph_current_a" in cols else pd.DataFrame(columns=TRAIN_COLUMNS)
    site = {d.id: d.substation for d in storage_devices if getattr(d, "substation", None)}
    # read, not res.substations: the table is not kept in the Results' cache once evaluated
    sections, metering = evaluate(topology, res.source("substations").read(), trains, float(res.summary["dt_s"]),
                                  outages, res.source("storage").read() if site else None, site)
    merge_into_summary(res.summary, sections)
    res.set_table("metering", metering)
