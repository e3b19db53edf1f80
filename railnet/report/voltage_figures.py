"""Voltage figures of network runs: the EN 50163 limits drawn on voltage axes, and the voltage map (time x
position, colour = lowest pantograph voltage of the trains there)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from railnet.report.canvas import pyplot
from railnet.report.canvas import time_axis as _time_axis

UMAX2_3KV_V = 3900.0  # EN 50163, 3 kV DC (Umin1 and Umax1 come from summary.json supply_quality)


def voltage_limits(summary: dict[str, Any]) -> list[tuple[str, float]]:
    """(label, V) of Umin1, Umax1 (the run's supply-quality thresholds, EN 50163 3 kV by default) and Umax2."""
    sq = summary.get("supply_quality") or {}
    return [("Umin1", float(sq.get("umin1_v") or 2000.0)), ("Umax1", float(sq.get("umax1_v") or 3600.0)),
            ("Umax2", UMAX2_3KV_V)]


def draw_limits(ax: Any, limits: list[tuple[str, float]]) -> None:
    """The voltage limits as labelled horizontal lines across ``ax`` (its y axis in V)."""
    style = {"Umin1": ("tab:red", "--"), "Umax1": ("tab:orange", "--"), "Umax2": ("tab:red", ":")}
    for name, v in limits:
        col, ls = style.get(name, ("0.4", "--"))
        ax.axhline(v, color=col, ls=ls, lw=0.9, zorder=1)
        ax.annotate(f"{name} {v:,.0f} V", (1.0, v), xycoords=("axes fraction", "data"), xytext=(-2, 2),
                    textcoords="offset points", ha="right", va="bottom", fontsize=7, color=col)


def voltage_grid(trains: pd.DataFrame, bin_s: float, bin_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time edges [s], position edges [m], lowest pantograph voltage [V] per (position bin, time bin), NaN where
    no train was) over the samples of ``trains`` with a finite voltage."""
    v = trains["pantograph_voltage_v"].to_numpy(dtype=float)
    t = trains["t_s"].to_numpy(dtype=float)
    x = trains["position_m"].to_numpy(dtype=float)
    ok = np.isfinite(v) & (v > 0)
    t, x, v = t[ok], x[ok], v[ok]
    t0, x0 = np.floor(t.min() / bin_s) * bin_s, np.floor(x.min() / bin_m) * bin_m
    it = ((t - t0) // bin_s).astype(np.int64)
    ix = ((x - x0) // bin_m).astype(np.int64)
    nt, nx = int(it.max()) + 1, int(ix.max()) + 1
    grid = np.full(nx * nt, np.inf)
    np.minimum.at(grid, ix * nt + it, v)
    grid = grid.reshape(nx, nt)
    grid[~np.isfinite(grid)] = np.nan
    return t0 + bin_s * np.arange(nt + 1), x0 + bin_m * np.arange(nx + 1), grid


def voltage_map_figure(trains: pd.DataFrame, limits: list[tuple[str, float]], clock: bool = False,
                       stations: list[tuple[float, str]] | None = None) -> Any:
    """Lowest pantograph voltage [V] over time x position, one panel per track, on a colour scale from Umin1
    (dark red) through the nominal range to Umax2; cells with no train are blank."""
    from matplotlib.colors import TwoSlopeNorm

    from railnet.report.timetable_figures import label_stations

    tracks = sorted(set(trains["track"].astype(str))) if "track" in trains else ["all"]
    span_s = float(trains["t_s"].max() - trains["t_s"].min()) or 1.0
    span_m = float(trains["position_m"].max() - trains["position_m"].min()) or 1.0
    bin_s = max(10.0, float(np.ceil(span_s / 200.0 / 10.0) * 10.0))  # about 200 columns
    bin_m = max(100.0, float(np.ceil(span_m / 60.0 / 100.0) * 100.0))  # about 60 rows: a train's trace is whole
    lim = dict(limits)
    lo, hi = lim.get("Umin1", 2000.0), lim.get("Umax2", UMAX2_3KV_V)
    vmin = float(np.nanmin(trains["pantograph_voltage_v"].to_numpy(dtype=float)))
    norm = TwoSlopeNorm(vcenter=0.5 * (lo + lim.get("Umax1", 3600.0)), vmin=min(lo, vmin), vmax=hi)
    with pyplot() as plt:
        fig, axes = plt.subplots(len(tracks), 1, figsize=(10, 2.8 * len(tracks) + 0.8), sharex=True, squeeze=False)
        im = None
        for ax, tr in zip(axes[:, 0], tracks, strict=True):
            sel = trains if tr == "all" else trains[trains["track"].astype(str) == tr]
            te, xe, grid = voltage_grid(sel, bin_s, bin_m)
            im = ax.pcolormesh(te / 60.0, xe / 1000.0, grid, cmap="RdYlBu", norm=norm, shading="flat")
            ax.set_ylabel("position [km]")
            ax.set_title(f"Lowest pantograph voltage, track {tr}" if tr != "all" else "Lowest pantograph voltage")
            ax.grid(False)
            label_stations(ax, stations or [])
        _time_axis(axes[-1, 0], clock)
        cb = fig.colorbar(im, ax=axes[:, 0].tolist(), pad=0.16 if stations else 0.02,
                          label=f"lowest pantograph voltage [V] per {bin_s:.0f} s x {bin_m / 1000.0:g} km")
        marks = {v: f"{name} {v:,.0f}" for name, v in limits if norm.vmin <= v <= norm.vmax}
        for v in marks:
            cb.ax.axhline(v, color="k", lw=0.8)
        plain = [v for v in np.arange(np.ceil(norm.vmin / 500.0) * 500.0, norm.vmax, 500.0)
                 if all(abs(v - m) > 0.06 * (norm.vmax - norm.vmin) for m in marks)]
        ticks = sorted([*marks, *plain])
        cb.set_ticks(ticks, labels=[marks.get(v, f"{v:,.0f}") for v in ticks], fontsize=7)
        return fig
