"""Energy figures an engineer reads first (pure functions; docs/outputs.md):

- the net substation energy of a storage run: what the substations gave, corrected by the change of energy stored
  in the devices over the run (a battery that ends emptier than it started has supplied energy the substations
  would otherwise have given: its saving is not a saving until it is charged again);
- a flat per-substation table (``energy_by_substation.csv``): busbar energy out and returned, the storage at that
  busbar, net energy, peak power, RMS current.

Energies in kWh (as in summary.json), powers in W, currents in A.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet.io.writers import write_table

SUBSTATION_TABLE_COLUMNS = ["id", "km", "reversible", "energy_out_kwh", "energy_returned_kwh", "storage_ids",
                            "storage_stored_change_kwh", "energy_net_kwh", "peak_power_w", "mean_power_w",
                            "rms_power_w", "peak_current_a", "rms_current_a", "conducting_share"]


def _fin(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def net_energy_kwh(energy_kwh: dict[str, float], stored_change_kwh: float) -> dict[str, float]:
    """``storage_stored_change`` and ``substations_net = substations - grid_return - storage_stored_change`` [kWh].

    Without storage the two figures are 0 and ``substations - grid_return``."""
    net = energy_kwh["substations"] - energy_kwh.get("grid_return", 0.0) - stored_change_kwh
    return {"storage_stored_change": float(stored_change_kwh), "substations_net": float(net)}


def substation_rows(substations: pd.DataFrame, dt_s: float, sites: list[dict[str, Any]],
                    device_stored_kwh: dict[str, float], device_site: dict[str, str]) -> list[dict[str, Any]]:
    """One row per substation of ``sites`` (``id``, ``km``, ``reversible``, in line order) from the long
    ``substations`` table (``t_s, id, power_w, current_a, conducting``, each sample held for ``dt_s`` [s]).

    ``device_site`` maps a lineside storage device to the substation whose busbar it sits on; its
    ``device_stored_kwh`` is subtracted from that substation's energy in ``energy_net_kwh``."""
    groups = dict(tuple(substations.groupby("id", sort=False))) if len(substations) else {}
    rows = []
    for site in sites:
        sid = site["id"]
        g = groups.get(sid)
        devs = sorted(d for d, s in device_site.items() if s == sid)
        stored = float(sum(device_stored_kwh.get(d, 0.0) for d in devs))
        if g is None or g.empty:
            p = i = np.zeros(0)
            cond = np.zeros(0, dtype=bool)
        else:
            p = g["power_w"].to_numpy(dtype=float)
            i = g["current_a"].to_numpy(dtype=float)
            cond = g["conducting"].to_numpy(dtype=bool) if "conducting" in g else np.ones(len(g), dtype=bool)
        e_out = float(np.maximum(p, 0.0).sum() * dt_s / 3.6e6)
        e_ret = float(np.maximum(-p, 0.0).sum() * dt_s / 3.6e6)
        rows.append({
            "id": sid, "km": float(site["km"]), "reversible": bool(site.get("reversible", False)),
            "energy_out_kwh": e_out, "energy_returned_kwh": e_ret, "storage_ids": " ".join(devs),
            "storage_stored_change_kwh": stored, "energy_net_kwh": e_out - e_ret - stored,
            "peak_power_w": _fin(float(p.max())) if len(p) else None,
            "mean_power_w": _fin(float(p.mean())) if len(p) else None,
            "rms_power_w": _fin(float(np.sqrt(np.mean(p**2)))) if len(p) else None,
            "peak_current_a": _fin(float(np.abs(i).max())) if len(i) else None,
            "rms_current_a": _fin(float(np.sqrt(np.mean(i**2)))) if len(i) else None,
            "conducting_share": _fin(float(cond.mean())) if len(cond) else None,
        })
    return rows


def add_energy_figures(summary: dict[str, Any], substations: pd.DataFrame, topology: Any,
                       storage_devices: list[Any]) -> None:
    """The hook of ``simulate``'s assembly: adds ``energy_kwh.storage_stored_change``,
    ``energy_kwh.substations_net`` and ``substations`` (the per-substation rows keyed by id) to ``summary``.

    ``topology``: the run's Topology (substation ids, km, reversibility); ``storage_devices``: the lineside
    StorageDevice specs of the run (their ``substation`` places them at a busbar)."""
    dev = summary.get("storage", {}).get("devices", {})
    stored_total = float(summary.get("storage", {}).get("ledger_kwh", {}).get("storage_stored_change", 0.0))
    summary["energy_kwh"].update(net_energy_kwh(summary["energy_kwh"], stored_total))
    for d in storage_devices:  # what the cost analysis needs (railnet cost --from-run)
        b = getattr(d, "battery", None)
        if b is not None and d.id in dev:
            dev[d.id].update(nominal_voltage_v=b.nominal_voltage_v, capacity_ah=b.capacity_ah,
                             nominal_energy_kwh=b.energy_kwh)
    el = topology.line.electrical
    if el is None or substations is None or substations.empty:
        return
    sites = [{"id": s.id, "km": s.km, "reversible": s.reversible} for s in el.substations]
    device_site = {d.id: d.substation for d in storage_devices if getattr(d, "substation", None)}
    stored = {d: float(v.get("stored_change_kwh", 0.0)) for d, v in dev.items()}
    rows = substation_rows(substations, float(summary["dt_s"]), sites, stored, device_site)
    summary["substations"] = {r["id"]: {k: v for k, v in r.items() if k != "id"} for r in rows}


def energy_by_substation(summary: dict[str, Any]) -> pd.DataFrame:
    """The flat per-substation table from ``summary["substations"]`` (columns SUBSTATION_TABLE_COLUMNS)."""
    subs = summary.get("substations") or {}
    return pd.DataFrame([{"id": k, **v} for k, v in subs.items()], columns=SUBSTATION_TABLE_COLUMNS)


def write_energy_by_substation(out_dir: Path, summary: dict[str, Any]) -> Path | None:
    """Write ``energy_by_substation.csv`` into ``out_dir`` (atomically); None when the run has no network."""
    if not summary.get("substations"):
        return None
    return write_table(Path(out_dir) / "energy_by_substation", energy_by_substation(summary), "csv")
