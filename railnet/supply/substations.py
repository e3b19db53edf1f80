"""Substation rating use: peaks over 1/15/60 min, time above the rating, the thermal state by duty class, the
grid-side (meter) energy with the groups' losses, and the 15-min metering table. Pure functions, SI in and out
(powers W, energies kWh, times s) except where a name says otherwise.

Duty check (railnet.supply.duty): for every point (k, D) of the groups' classes and for the continuous rating
(1.0 pu over a day), the largest RMS of x over a window D (the run's length where the run is shorter) must not
exceed k.

Load sharing: the groups in service share the busbar power in proportion to their ratings, so every group runs
at the same per-unit load x = |P| / (sum of the in-service ratings). Thermal state by duty point (k, D): the RMS
of x over the trailing window D divided by k (losses go with the square of the load); the thermal utilisation is
the largest of these over the groups' classes, and the limit is reached where it exceeds 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from railnet.model.supply_ratings import SubstationRating
from railnet.supply.duty import CONTINUOUS_WINDOW_S, DUTY_CLASSES, NO_OVERLOAD_WINDOW_S
from railnet.supply.series import sliding_max_mean, trailing_rms, window_steps

PEAK_WINDOWS_S = {"1min": 60.0, "15min": 900.0, "60min": 3600.0}
METER_INTERVAL_S = 900.0
J_PER_KWH = 3.6e6


@dataclass(frozen=True)
class Losses:
    """Losses of the groups in service at rated load [W]: no-load (constant), load (x^2), rectifier (x)."""

    rated_w: float
    no_load_w: float
    load_w: float
    rectifier_w: float

    @classmethod
    def of(cls, rating: SubstationRating) -> Losses:
        gs = rating.in_service()
        return cls(sum(g.rated_power_kw for g in gs) * 1e3, sum(g.no_load_loss_kw for g in gs) * 1e3,
                   sum(g.load_loss_kw for g in gs) * 1e3, sum(g.rectifier_loss_kw for g in gs) * 1e3)

    def grid_power_w(self, p_w: np.ndarray, energised: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """AC power at the meter per step [W] from the busbar power [W] (negative: returned), and the losses by
        kind [W]; a group not energised (substation out) has no losses and no power."""
        x = np.abs(p_w) / self.rated_w
        on = np.asarray(energised, dtype=float)
        parts = {"no_load": self.no_load_w * on, "load": self.load_w * x * x * on,
                 "rectifier": self.rectifier_w * x * on}
        return (p_w * on + parts["no_load"] + parts["load"] + parts["rectifier"]), parts


def thermal_utilisation(x: np.ndarray, rating: SubstationRating, dt_s: float) -> tuple[np.ndarray, list[dict]]:
    """Per step the thermal utilisation (>1: beyond the duty class) of per-unit load ``x``, and per duty point
    its figures: ``duty_class``, ``overload_pu``, ``duration_s``, ``max_rms_pu`` (largest trailing RMS over the
    duration), ``ok``."""
    u = np.zeros(len(x))
    points: list[dict] = []
    seen: set[tuple[float, float]] = set()
    for cls_name in dict.fromkeys(g.duty_class for g in rating.in_service()):
        cls = DUTY_CLASSES[cls_name]
        pts = (*(cls.points or ((1.0, NO_OVERLOAD_WINDOW_S),)), (1.0, CONTINUOUS_WINDOW_S))
        for k, d in pts:
            if (k, d) in seen:
                continue
            seen.add((k, d))
            r = trailing_rms(x, window_steps(d, dt_s, len(x))) if len(x) else np.zeros(0)
            u = np.maximum(u, r / k)
            m = float(r.max()) if len(r) else 0.0
            points.append({"duty_class": cls_name, "overload_pu": k, "duration_s": d,
                           "used_s": min(d, len(x) * dt_s), "max_rms_pu": m, "ok": bool(m <= k + 1e-12)})
    return u, points


def substation_figures(t_s: np.ndarray, p_w: np.ndarray, energised: np.ndarray, dt_s: float,
                       rating: SubstationRating | None) -> dict[str, Any]:
    """The adequacy figures of one substation from its busbar power on the step grid (times ``t_s`` [s], power
    [W], ``energised`` bool per step). Without a rating: peaks and busbar energy only."""
    n = len(p_w)
    out: dict[str, Any] = {}
    for name, w in PEAK_WINDOWS_S.items():
        m, i = sliding_max_mean(p_w, window_steps(w, dt_s, n)) if n else (0.0, 0)
        out[f"peak_power_w_{name}"] = m
        out[f"peak_power_t_s_{name}"] = float(t_s[i] - dt_s) if n else None  # start of the window
    out["dc_energy_kwh"] = float(p_w.sum() * dt_s / J_PER_KWH)
    out["tripped"] = False  # flag mode: groups are never taken out during the run
    if rating is None:
        out.update(rated_power_w=None, groups=None, groups_in_service=None, overload_s=None, grid_energy_kwh=None)
        return out
    loss = Losses.of(rating)
    x = np.abs(p_w) / loss.rated_w
    u, points = thermal_utilisation(x, rating, dt_s)
    ac, parts = loss.grid_power_w(p_w, energised)
    over = u > 1.0 + 1e-12
    out.update({
        "rated_power_w": loss.rated_w,
        "groups": sum(g.count for g in rating.groups),
        "groups_in_service": len(rating.in_service()),
        "duty_classes": sorted({g.duty_class for g in rating.groups}),
        "overload_s": float(np.count_nonzero(x > 1.0 + 1e-12) * dt_s),
        "max_load_pu": float(x.max()) if n else 0.0,
        "thermal_utilisation_max": float(u.max()) if n else 0.0,
        "thermal_limit_s": float(np.count_nonzero(over) * dt_s),
        "thermal_limit_first_t_s": float(t_s[np.argmax(over)]) if over.any() else None,
        "duty_points": points,
        "adequate": bool(all(p["ok"] for p in points)),
        "grid_energy_kwh": float(ac.sum() * dt_s / J_PER_KWH),
        "grid_losses_kwh": {k: float(v.sum() * dt_s / J_PER_KWH) for k, v in parts.items()},
    })
    return out


def metering_rows(sid: str, t_s: np.ndarray, p_w: np.ndarray, ac_w: np.ndarray | None, dt_s: float,
                  interval_s: float = METER_INTERVAL_S) -> list[dict[str, Any]]:
    """Energy per metering interval (clock-aligned, ``interval_s``): a step ending at t belongs to the interval
    holding its middle t - dt/2. DC (busbar) and AC (meter) energy [kWh] and mean powers [kW]."""
    if not len(t_s):
        return []
    k = np.floor((t_s - dt_s / 2.0) / interval_s).astype(np.int64)
    rows = []
    for kk in np.unique(k):
        sel = k == kk
        e_dc = float(p_w[sel].sum() * dt_s / J_PER_KWH)
        e_ac = float(ac_w[sel].sum() * dt_s / J_PER_KWH) if ac_w is not None else None
        rows.append({"id": sid, "interval_start_s": float(kk * interval_s),
                     "interval_end_s": float((kk + 1) * interval_s), "dc_energy_kwh": e_dc, "ac_energy_kwh": e_ac,
                     "dc_mean_power_kw": e_dc * 3600.0 / interval_s,
                     "ac_mean_power_kw": None if e_ac is None else e_ac * 3600.0 / interval_s})
    return rows


METERING_COLUMNS = ["id", "interval_start_s", "interval_end_s", "dc_energy_kwh", "ac_energy_kwh",
                    "dc_mean_power_kw", "ac_mean_power_kw"]


def energised_mask(sid: str, t_s: np.ndarray, dt_s: float, outages: Sequence[dict[str, Any]]) -> np.ndarray:
    """In service per step (the step's start outside every outage of ``sid``: ``substation, from_s, to_s``)."""
    on = np.ones(len(t_s), dtype=bool)
    start = t_s - dt_s
    for o in outages:
        if o.get("substation") == sid:
            a = float(o.get("from_s") or 0.0)
            b = np.inf if o.get("to_s") is None else float(o["to_s"])
            on &= ~((start >= a - 1e-9) & (start < b - 1e-9))
    return on


def evaluate_substations(subs: pd.DataFrame, dt_s: float, ids: Sequence[str], ratings: Any,
                         outages: Sequence[dict[str, Any]]) -> tuple[dict[str, dict[str, Any]], pd.DataFrame]:
    """Per substation of ``ids`` its figures (:func:`substation_figures`) and the metering table of all of them
    (columns METERING_COLUMNS), from the long substations table (``t_s, id, power_w``)."""
    figs: dict[str, dict[str, Any]] = {}
    rows: list[dict[str, Any]] = []
    if not len(subs):
        return figs, pd.DataFrame(columns=METERING_COLUMNS)
    t_all = subs["t_s"].to_numpy(dtype=float)
    t0, t1 = float(np.nanmin(t_all)), float(np.nanmax(t_all))
    steps = int(round((t1 - t0) / dt_s)) + 1
    grid_t = t0 + dt_s * np.arange(steps)
    from railnet.supply.series import on_grid

    groups = {str(k): g for k, g in subs.groupby(subs["id"].astype(str), sort=False)}
    for sid in ids:
        g = groups.get(sid)
        p = on_grid(g["t_s"].to_numpy(), g["power_w"].to_numpy(), t0, steps, dt_s) if g is not None \
            else np.zeros(steps)
        rating = ratings.rating_of(sid) if ratings is not None else None
        on = energised_mask(sid, grid_t, dt_s, outages)
        figs[sid] = substation_figures(grid_t, p, on, dt_s, rating)
        ac = Losses.of(rating).grid_power_w(p, on)[0] if rating is not None else None
        mrows = metering_rows(sid, grid_t, p, ac, dt_s)
        if mrows and ac is not None:
            figs[sid]["peak_grid_power_w_15min_metered"] = max(r["ac_mean_power_kw"] for r in mrows) * 1e3
        rows += mrows
    return figs, pd.DataFrame(rows, columns=METERING_COLUMNS)
