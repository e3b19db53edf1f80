"""Power-supply quality figures over the engine's long-format tables (pure functions, pandas in, dicts out).

Definitions (docs/power.md, "Supply quality figures"):

- EN 50388-1 mean useful voltage. Zone: the mean of the pantograph voltages of all trains drawing traction power
  (``power_pantograph_w > 0``) in the zone over the period, every (train, step) sample weighted by the fixed step.
  Train: the same mean over one train's own traction samples.
- Time below Umin1 / above Umax1 [s]: steps with a finite pantograph voltage strictly below / above the
  threshold, times ``dt_s`` (EN 50163, 3 kV DC: Umin1 2000 V, Umax1 3600 V; configurable).
- Substation loading: peak power and current, and the largest sliding-window mean and RMS of power and current
  over windows of ``windows_s`` (default 1 min, 15 min, 1 h) of the fixed-step series (each sample holds for one
  step). A window longer than the run uses the run's length and is flagged ``truncated``.

Every figure is a float or None (never NaN), so the result can go into summary.json as it is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

UMIN1_3KV_V = 2000.0  # EN 50163, 3 kV DC (reference/standards.md)
UMAX1_3KV_V = 3600.0
WINDOWS_S: tuple[float, ...] = (60.0, 900.0, 3600.0)


def _f(x: object) -> float | None:
    """A finite float, or None."""
    if x is None:
        return None
    v = float(x)  # type: ignore[arg-type]
    return v if math.isfinite(v) else None


def _window_name(w_s: float) -> str:
    if w_s % 3600 == 0:
        return f"{int(w_s // 3600)}h"
    if w_s % 60 == 0:
        return f"{int(w_s // 60)}min"
    return f"{w_s:g}s"


def _traction_mask(trains: pd.DataFrame) -> np.ndarray:
    v = trains["pantograph_voltage_v"].to_numpy(dtype=float)
    p = trains["power_pantograph_w"].to_numpy(dtype=float)
    return np.isfinite(v) & (p > 0.0)


def _zone(trains: pd.DataFrame, period_s: tuple[float, float] | None, zone_m: tuple[float, float] | None,
          tracks: Sequence[str] | None) -> tuple[float | None, int]:
    if trains.empty or "pantograph_voltage_v" not in trains:
        return None, 0
    m = _traction_mask(trains)
    if period_s is not None:
        t = trains["t_s"].to_numpy(dtype=float)
        m &= (t >= period_s[0]) & (t <= period_s[1])
    if zone_m is not None:
        x = trains["position_m"].to_numpy(dtype=float)
        m &= (x >= zone_m[0]) & (x <= zone_m[1])
    if tracks is not None:
        m &= trains["track"].astype(str).isin([str(t) for t in tracks]).to_numpy()
    n = int(m.sum())
    if n == 0:
        return None, 0
    return _f(trains["pantograph_voltage_v"].to_numpy(dtype=float)[m].mean()), n


def zone_mean_useful_voltage(trains: pd.DataFrame, period_s: tuple[float, float] | None = None,
                             zone_m: tuple[float, float] | None = None,
                             tracks: Sequence[str] | None = None) -> float | None:
    """EN 50388-1 U_mean_useful of a zone [V]: mean pantograph voltage over all (train, step) samples drawing
    traction power, optionally only within ``period_s`` (t_from, t_to) [s], ``zone_m`` (from, to) chainage [m]
    and on ``tracks``; None when no train draws traction power there."""
    return _zone(trains, period_s, zone_m, tracks)[0]


def _longest_run_s(t: np.ndarray, flag: np.ndarray, dt_s: float) -> float:
    """Longest stretch of consecutive flagged steps [s] (samples further apart than 1.5 dt break a stretch)."""
    f = np.asarray(flag, dtype=bool)
    if not f.any():
        return 0.0
    gap = np.diff(t) > 1.5 * dt_s
    start = f & np.concatenate(([True], ~f[:-1] | gap))
    run = np.cumsum(start)
    return float(np.bincount(run[f]).max() * dt_s)


def train_figures(trains: pd.DataFrame, dt_s: float, umin1_v: float = UMIN1_3KV_V,
                  umax1_v: float = UMAX1_3KV_V) -> dict[str, dict[str, float | None]]:
    """Per train (by ``train_id``): ``u_mean_useful_v`` (EN 50388-1, over its traction time), ``traction_s``,
    ``time_below_umin1_s``, ``time_above_umax1_s``, ``longest_above_umax1_s``, ``min/max_pantograph_voltage_v``,
    ``max_pantograph_current_a`` (largest draw) and ``max_regen_current_a`` (largest returned current, >= 0)."""
    out: dict[str, dict[str, float | None]] = {}
    if trains.empty or "pantograph_voltage_v" not in trains or "pantograph_current_a" not in trains:
        return out
    for tid, g in trains.sort_values("t_s", kind="stable").groupby("train_id", sort=True):
        out[str(tid)] = train_series_figures(g["t_s"].to_numpy(dtype=float), g["pantograph_voltage_v"].to_numpy(
            dtype=float), g["pantograph_current_a"].to_numpy(dtype=float), g["power_pantograph_w"].to_numpy(
            dtype=float), dt_s, umin1_v, umax1_v)
    return out


def train_series_figures(t: np.ndarray, v: np.ndarray, i: np.ndarray, p: np.ndarray, dt_s: float,
                         umin1_v: float = UMIN1_3KV_V, umax1_v: float = UMAX1_3KV_V) -> dict[str, float | None]:
    """The figures of :func:`train_figures` for one train from its series in time order: times [s], pantograph
    voltage [V], current [A] and power [W]."""
    fin = np.isfinite(v)
    trac = fin & (p > 0.0)
    above = fin & (np.where(fin, v, 0.0) > umax1_v)
    below = fin & (np.where(fin, v, np.inf) < umin1_v)
    ifin = i[np.isfinite(i)]
    return {
        "u_mean_useful_v": _f(v[trac].mean()) if trac.any() else None,
        "traction_s": float(trac.sum() * dt_s),
        "time_below_umin1_s": float(below.sum() * dt_s),
        "time_above_umax1_s": float(above.sum() * dt_s),
        "longest_above_umax1_s": float(_longest_run_s(t, above, dt_s)),
        "min_pantograph_voltage_v": _f(v[fin].min()) if fin.any() else None,
        "max_pantograph_voltage_v": _f(v[fin].max()) if fin.any() else None,
        "max_pantograph_current_a": _f(max(ifin.max(), 0.0)) if ifin.size else None,
        "max_regen_current_a": _f(max(-ifin.min(), 0.0)) if ifin.size else None,
    }


def sliding_mean_rms(x: np.ndarray, n: int) -> tuple[float, float, int, int]:
    """Largest mean and largest RMS over all windows of ``n`` consecutive samples of ``x``.

    Returns (max mean, max RMS, start index of the max-mean window, start index of the max-RMS window);
    ``n`` is clipped to 1..len(x). ``x`` must be non-empty and finite.
    """
    return _sliding(_prefix_sums(np.asarray(x, dtype=float)), n)


def _prefix_sums(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Prefix sums of x and x^2, each starting with 0 (shared by the windows of one series)."""
    return np.concatenate(([0.0], np.cumsum(x))), np.concatenate(([0.0], np.cumsum(x * x)))


def _sliding(sums: tuple[np.ndarray, np.ndarray], n: int) -> tuple[float, float, int, int]:
    """:func:`sliding_mean_rms` from the series' prefix sums."""
    c1, c2 = sums
    n = max(1, min(int(n), c1.size - 1))
    mean = (c1[n:] - c1[:-n]) / n
    ms = np.maximum((c2[n:] - c2[:-n]) / n, 0.0)
    im, ir = int(np.argmax(mean)), int(np.argmax(ms))
    return float(mean[im]), float(math.sqrt(ms[ir])), im, ir


def _on_grid(t: np.ndarray, x: np.ndarray, t0: float, steps: int, dt_s: float) -> tuple[np.ndarray, int]:
    """Samples placed on the fixed-step grid t0 + k dt (k < steps); missing steps are 0 (and counted)."""
    k = np.rint((t - t0) / dt_s).astype(np.int64)
    ok = (k >= 0) & (k < steps) & np.isfinite(x)
    grid = np.zeros(steps)
    grid[k[ok]] = x[ok]
    have = np.zeros(steps, dtype=bool)
    have[k[ok]] = True
    return grid, int(steps - have.sum())


def substation_series_figures(t: np.ndarray, power_w: np.ndarray, current_a: np.ndarray, t0: float, steps: int,
                              dt_s: float, windows_s: Sequence[float] = WINDOWS_S) -> dict[str, Any]:
    """The figures of :func:`substation_loading` for one substation from its samples at times ``t`` [s] (power
    [W], current [A]), placed on the grid of ``steps`` steps of ``dt_s`` from ``t0``."""
    p, missing = _on_grid(t, power_w, t0, steps, dt_s)
    i, _ = _on_grid(t, current_a, t0, steps, dt_s)
    fig: dict[str, Any] = {
        "peak_power_w": _f(p.max()),
        "peak_current_a": _f(i.max()),
        "mean_power_w": _f(p.mean()),
        "rms_power_w": _f(math.sqrt(float(np.mean(p * p)))),
        "mean_current_a": _f(i.mean()),
        "rms_current_a": _f(math.sqrt(float(np.mean(i * i)))),
        "energy_kwh": _f(p.sum() * dt_s / 3.6e6),
        "missing_steps": missing,
        "windows": {},
    }
    sp, si = _prefix_sums(p), _prefix_sums(i)
    for w in windows_s:
        n_req = max(1, int(round(w / dt_s)))
        n = min(n_req, steps)
        pm, pr, ipm, _ = _sliding(sp, n)
        im, ir, _, _ = _sliding(si, n)
        fig["windows"][_window_name(float(w))] = {
            "window_s": float(w), "used_s": float(n * dt_s), "truncated": bool(n_req > steps),
            "max_mean_power_w": _f(pm), "max_rms_power_w": _f(pr),
            "max_mean_current_a": _f(im), "max_rms_current_a": _f(ir),
            "max_mean_power_t_s": _f(t0 + ipm * dt_s),
        }
    return fig


def substation_loading(substations: pd.DataFrame, dt_s: float,
                       windows_s: Sequence[float] = WINDOWS_S) -> dict[str, dict[str, Any]]:
    """Per substation (by ``id``): ``peak_power_w``, ``peak_current_a``, run ``mean_power_w``, ``rms_power_w``,
    ``mean_current_a``, ``rms_current_a``, ``energy_kwh``, ``missing_steps`` and, per window (key "1min",
    "15min", "1h", ...): ``window_s`` (asked), ``used_s``, ``truncated`` (window longer than the run),
    ``max_mean_power_w``, ``max_rms_power_w``, ``max_mean_current_a``, ``max_rms_current_a`` and
    ``max_mean_power_t_s`` (start of the worst mean-power window) [W, A, s]."""
    out: dict[str, dict[str, Any]] = {}
    if substations.empty:
        return out
    t_all = substations["t_s"].to_numpy(dtype=float)
    t0, t1 = float(np.nanmin(t_all)), float(np.nanmax(t_all))
    steps = int(round((t1 - t0) / dt_s)) + 1
    for sid, g in substations.groupby("id", sort=False):
        out[str(sid)] = substation_series_figures(g["t_s"].to_numpy(dtype=float), g["power_w"].to_numpy(dtype=float),
                                                  g["current_a"].to_numpy(dtype=float), t0, steps, dt_s, windows_s)
    return out


def supply_quality(trains: pd.DataFrame, substations: pd.DataFrame, dt_s: float, *,
                   umin1_v: float = UMIN1_3KV_V, umax1_v: float = UMAX1_3KV_V,
                   windows_s: Sequence[float] = WINDOWS_S, period_s: tuple[float, float] | None = None,
                   zone_m: tuple[float, float] | None = None, tracks: Sequence[str] | None = None,
                   zone_min_v: float | None = None, train_min_v: float | None = None) -> dict[str, Any]:
    """All supply figures as one JSON-ready dict: ``zone``, ``trains``, ``substations`` (see the module doc).

    ``period_s`` / ``zone_m`` / ``tracks`` restrict the zone figure (the trains' figures cover their whole run).
    ``zone_min_v`` / ``train_min_v``: acceptance limits of U_mean_useful; when given, ``zone.ok`` and each
    train's ``u_mean_useful_ok`` say whether it is met (None where there is no traction).
    """
    if dt_s <= 0 or not math.isfinite(dt_s):
        raise ValueError(f"dt_s: must be > 0, got {dt_s}")
    tr = train_figures(trains, dt_s, umin1_v, umax1_v)
    zone_u, n_trac = _zone(trains, period_s, zone_m, tracks)
    zone: dict[str, Any] = {"u_mean_useful_v": zone_u, "traction_samples": n_trac,
                            "period_s": [float(a) for a in period_s] if period_s else None,
                            "traction_s": float(n_trac * dt_s),
                            "zone_m": [float(a) for a in zone_m] if zone_m else None,
                            "tracks": [str(a) for a in tracks] if tracks is not None else None}
    if zone_min_v is not None:
        zone["min_v"] = float(zone_min_v)
        zone["ok"] = None if zone_u is None else bool(zone_u >= zone_min_v)
    if train_min_v is not None:
        for f in tr.values():
            u = f["u_mean_useful_v"]
            f["u_mean_useful_ok"] = None if u is None else bool(u >= train_min_v)  # type: ignore[assignment]
    return {"dt_s": float(dt_s), "umin1_v": float(umin1_v), "umax1_v": float(umax1_v), "zone": zone,
            "trains": tr, "substations": substation_loading(substations, dt_s, windows_s)}
