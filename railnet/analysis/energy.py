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
from collections.abc import Iterable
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


def storage_saving_kwh(baseline: dict[str, Any], run: dict[str, Any]) -> float:
    """The energy the storage of ``run`` saves [kWh]: the drop of the substations' energy net of the change of
    stored energy (``energy_kwh_net.substations_net``) against ``baseline``, the same scenario without it (both
    summary.json dicts). The one definition of railnet cost --baseline and railnet optimise storage."""
    def net(s: dict[str, Any]) -> float:
        n = s.get("energy_kwh_net") or net_energy_kwh(s["energy_kwh"], 0.0)
        return float(n["substations_net"])

    return net(baseline) - net(run)


SUBSTATION_INPUT_COLUMNS = ["t_s", "id", "power_w", "current_a", "conducting"]


def substation_rows(substations: pd.DataFrame | Iterable[pd.DataFrame], dt_s: float, sites: list[dict[str, Any]],
                    device_stored_kwh: dict[str, float], device_site: dict[str, str]) -> list[dict[str, Any]]:
    """One row per substation of ``sites`` (``id``, ``km`` or None, ``reversible``, in line order) from the long
    ``substations`` table (``t_s, id, power_w, current_a``, optional ``conducting``; each sample held for ``dt_s``
    [s]), given whole or as chunks (a streamed table), accumulated per substation.

    ``device_site`` maps a lineside storage device to the substation whose busbar it sits on; its
    ``device_stored_kwh`` is subtracted from that substation's energy in ``energy_net_kwh``."""
    chunks = [substations] if isinstance(substations, pd.DataFrame) else substations
    # per id: [energy out J, energy returned J, max power, sum p, sum p^2, max |i|, sum i^2, conducting, samples]
    acc: dict[str, np.ndarray] = {}
    for c in chunks:
        if not len(c):
            continue
        p = c["power_w"].to_numpy(dtype=float)
        i = c["current_a"].to_numpy(dtype=float)
        cond = c["conducting"].to_numpy(dtype=bool) if "conducting" in c else np.ones(len(c), dtype=bool)
        codes, uniques = pd.factorize(c["id"].astype(str), sort=False)
        order = np.argsort(codes.astype(np.int16 if len(uniques) < 2**15 else np.int64), kind="stable")  # radix
        cs = codes[order]
        at = np.concatenate(([0], np.flatnonzero(cs[1:] != cs[:-1]) + 1))
        p, i, cond = p[order], i[order], cond[order]
        p0, i0 = np.where(np.isnan(p), 0.0, p), np.where(np.isnan(i), 0.0, i)  # sums skip missing samples
        sums = np.add.reduceat(np.column_stack((np.maximum(p0, 0.0) * dt_s, np.maximum(-p0, 0.0) * dt_s, p0,
                                                p0 * p0, i0 * i0, cond.astype(float))), at, axis=0)
        n = np.diff(np.append(at, len(cs))).astype(float)
        g = np.column_stack((sums[:, 0], sums[:, 1], np.fmax.reduceat(p, at), sums[:, 2], sums[:, 3],
                             np.fmax.reduceat(np.abs(i), at), sums[:, 4], sums[:, 5], n))
        for sid, row in zip((str(uniques[k]) for k in cs[at]), g, strict=True):
            a = acc.get(sid)
            if a is None:
                acc[sid] = row.copy()
            else:
                a[[0, 1, 3, 4, 6, 7, 8]] += row[[0, 1, 3, 4, 6, 7, 8]]
                a[2], a[5] = max(a[2], row[2]), max(a[5], row[5])
    rows = []
    for site in sites:
        sid = str(site["id"])
        devs = sorted(d for d, s in device_site.items() if s == sid)
        stored = float(sum(device_stored_kwh.get(d, 0.0) for d in devs))
        a = acc.get(sid)
        e_out, e_ret = (float(a[0] / 3.6e6), float(a[1] / 3.6e6)) if a is not None else (0.0, 0.0)
        n = float(a[8]) if a is not None else 0.0
        rows.append({
            "id": sid, "km": None if site.get("km") is None else float(site["km"]),
            "reversible": bool(site.get("reversible", False)),
            "energy_out_kwh": e_out, "energy_returned_kwh": e_ret, "storage_ids": " ".join(devs),
            "storage_stored_change_kwh": stored, "energy_net_kwh": e_out - e_ret - stored,
            "peak_power_w": _fin(float(a[2])) if n else None,
            "mean_power_w": _fin(float(a[3] / n)) if n else None,
            "rms_power_w": _fin(float(np.sqrt(a[4] / n))) if n else None,
            "peak_current_a": _fin(float(a[5])) if n else None,
            "rms_current_a": _fin(float(np.sqrt(a[6] / n))) if n else None,
            "conducting_share": _fin(float(a[7] / n)) if n else None,
        })
    return rows


def substation_sites(topology: Any) -> list[dict[str, Any]]:
    """``id``, ``km``, ``reversible`` of the line substations of a Topology (none without a network)."""
    el = topology.line.electrical
    return [] if el is None else [{"id": s.id, "km": s.km, "reversible": s.reversible} for s in el.substations]


def add_energy_figures(summary: dict[str, Any], substations: pd.DataFrame | Iterable[pd.DataFrame] | None,
                       topology: Any, storage_devices: list[Any], sites: list[dict[str, Any]] | None = None) -> None:
    """The hook of ``simulate``'s assembly: adds ``energy_kwh_net`` (``storage_stored_change``,
    ``substations_net``) and ``substations`` (the per-substation rows keyed by id) to ``summary``.

    ``substations``: the long substations table, whole or as chunks (None or empty: no network, no rows);
    ``topology``: the run's Topology (substation ids, km, reversibility), or ``sites`` (:func:`substation_sites`'s
    rows; ``km`` None for a substation not on the line, e.g. a station area's); ``storage_devices``: the
    lineside StorageDevice specs of the run (their ``substation`` places them at a busbar)."""
    dev = summary.get("storage", {}).get("devices", {})
    stored_total = float(summary.get("storage", {}).get("ledger_kwh", {}).get("storage_stored_change", 0.0))
    summary["energy_kwh_net"] = net_energy_kwh(summary["energy_kwh"], stored_total)
    for d in storage_devices:  # what the cost analysis needs (railnet cost --from-run)
        b = getattr(d, "battery", None)
        if b is not None and d.id in dev:
            dev[d.id].update(nominal_voltage_v=b.nominal_voltage_v, capacity_ah=b.capacity_ah,
                             nominal_energy_kwh=b.energy_kwh)
    sites = substation_sites(topology) if sites is None else sites
    if not sites or substations is None or summary.get("supply") != "dc network":
        return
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
