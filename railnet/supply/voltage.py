"""EN 50163 voltage limits with their durations, per train and per zone (feeding section between substations).

Per voltage system (nominal Un): Umin2, Umin1, Umax1, Umax2 [V]. What EN 50163 allows, as railnet checks it:
the pantograph voltage between Umax1 and Umax2 for at most 5 min, between Umin2 and Umin1 for at most 2 min,
never below Umin2 or above Umax2. The figures are the time beyond those durations (per stretch of consecutive
steps, summed) and the time below Umin2 / above Umax2 at all.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from railnet.supply.series import beyond, stretches

# (Un, Umin2, Umin1, Umax1, Umax2) [V] of the DC systems (EN 50163 Table 1)
SYSTEMS: dict[str, tuple[float, float, float, float, float]] = {
    "3kV_DC": (3000.0, 2000.0, 2000.0, 3600.0, 3900.0),
    "1.5kV_DC": (1500.0, 1000.0, 1000.0, 1800.0, 1950.0),
    "750V_DC": (750.0, 500.0, 500.0, 900.0, 1000.0),
}
# per-sample flags -> the names of their durations [s] in the output
NAMES = {"above_umax1": "above_umax1_s", "above_umax1_beyond": "above_umax1_beyond_5min_s",
         "below_umin1": "below_umin1_s", "below_umin1_beyond": "below_umin1_beyond_2min_s",
         "below_umin2": "below_umin2_s", "above_umax2": "above_umax2_s",
         "above_umax1_regen": "above_umax1_regenerating_s"}
UMAX1_ALLOWED_S = 300.0
UMIN1_ALLOWED_S = 120.0


def system_of(no_load_v: float) -> str:
    """The DC system of a line from its substations' no-load voltage [V] (the nearest nominal)."""
    return min(SYSTEMS, key=lambda k: abs(SYSTEMS[k][0] - no_load_v))


def _train(t: np.ndarray, v: np.ndarray, p: np.ndarray, dt_s: float, lim: tuple[float, ...]) -> dict[str, np.ndarray]:
    """Per-sample flags of one train's series in time order."""
    _, umin2, umin1, umax1, umax2 = lim
    fin = np.isfinite(v)
    vv = np.where(fin, v, np.nan)
    above1 = fin & (vv > umax1)
    below1 = fin & (vv < umin1)
    n5, n2 = int(round(UMAX1_ALLOWED_S / dt_s)), int(round(UMIN1_ALLOWED_S / dt_s))
    return {"above_umax1": above1, "above_umax1_beyond": beyond(above1, n5, t, dt_s),
            "below_umin1": below1, "below_umin1_beyond": beyond(below1, n2, t, dt_s),
            "below_umin2": fin & (vv < umin2), "above_umax2": fin & (vv > umax2),
            "above_umax1_regen": above1 & (p < 0.0)}


def voltage_durations(trains: pd.DataFrame, dt_s: float, system: str, zone_edges_m: Sequence[float],
                      zone_names: Sequence[str]) -> dict[str, Any]:
    """EN 50163 durations [s] per train and per zone from the trains table (``train_id, t_s, position_m,
    pantograph_voltage_v, power_pantograph_w``). Zone i spans ``zone_edges_m[i]``..``zone_edges_m[i+1]``."""
    lim = SYSTEMS[system]
    keys = tuple(NAMES)
    edges = np.asarray(zone_edges_m, dtype=float)
    zones = {z: dict.fromkeys(keys, 0.0) for z in zone_names}
    per: dict[str, dict[str, Any]] = {}
    if len(trains) and "pantograph_voltage_v" in trains:
        for tid, g in trains.sort_values(["train_id", "t_s"], kind="stable").groupby("train_id", sort=True):
            t = g["t_s"].to_numpy(dtype=float)
            f = _train(t, g["pantograph_voltage_v"].to_numpy(dtype=float),
                       g["power_pantograph_w"].to_numpy(dtype=float), dt_s, lim)
            s, e = stretches(f["above_umax1"])
            per[str(tid)] = {
                "above_umax1_s": float(f["above_umax1"].sum() * dt_s),
                "longest_above_umax1_s": float(((e - s).max() if len(s) else 0) * dt_s),
                "above_umax1_beyond_5min_s": float(f["above_umax1_beyond"].sum() * dt_s),
                "below_umin1_s": float(f["below_umin1"].sum() * dt_s),
                "below_umin1_beyond_2min_s": float(f["below_umin1_beyond"].sum() * dt_s),
                "below_umin2_s": float(f["below_umin2"].sum() * dt_s),
                "above_umax2_s": float(f["above_umax2"].sum() * dt_s),
            }
            if len(edges) > 1:
                z = np.clip(np.searchsorted(edges, g["position_m"].to_numpy(dtype=float), side="right") - 1,
                            0, len(zone_names) - 1)
                for k in keys:
                    c = np.bincount(z[f[k]], minlength=len(zone_names)) * dt_s
                    for i, name in enumerate(zone_names):
                        zones[name][k] += float(c[i])
    bad = {tid: f for tid, f in per.items()
           if f["above_umax1_beyond_5min_s"] > 0 or f["below_umin1_beyond_2min_s"] > 0 or f["below_umin2_s"] > 0
           or f["above_umax2_s"] > 0}
    total = {k: float(sum(z[k] for z in zones.values())) for k in keys}
    return {"system": system, "umin2_v": lim[1], "umin1_v": lim[2], "umax1_v": lim[3], "umax2_v": lim[4],
            "umax1_allowed_s": UMAX1_ALLOWED_S, "umin1_allowed_s": UMIN1_ALLOWED_S,
            "trains_outside_limits": sorted(bad), "trains": per,
            "zones": {z: {NAMES[k]: v for k, v in d.items()} for z, d in zones.items()},
            "total_train_s": {NAMES[k]: v for k, v in total.items()}}


def explain(durations: dict[str, Any], no_load_v: float) -> list[str]:
    """Plain-text reading of the durations: what a no-load voltage above Umax1 means."""
    out = []
    umax1 = durations["umax1_v"]
    tot = durations["total_train_s"]
    if no_load_v > umax1:
        regen = tot.get("above_umax1_regenerating_s", 0.0)
        share = regen / tot["above_umax1_s"] if tot["above_umax1_s"] > 0 else 0.0
        out.append(f"the substations' no-load voltage {no_load_v:.0f} V is above Umax1 ({umax1:.0f} V): a train "
                   f"near a substation that draws little sees more than Umax1 whatever it does, so time above "
                   f"Umax1 comes from the supply setting ({1 - share:.0%} of it while not regenerating), not from "
                   f"regenerative braking; EN 50163 allows Umax1..Umax2 for 5 min at a time, so "
                   f"{tot['above_umax1_beyond_5min_s']:.0f} train-s beyond 5 min would need a lower no-load "
                   f"setting or reversible substations to comply")
    if tot["below_umin1_beyond_2min_s"] > 0 or tot["below_umin2_s"] > 0:
        out.append(f"{tot['below_umin1_beyond_2min_s']:.0f} train-s below Umin1 beyond 2 min and "
                   f"{tot['below_umin2_s']:.0f} train-s below Umin2: the supply is too weak where it happens")
    return out
