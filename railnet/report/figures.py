"""Report figures of a run (matplotlib, Agg): each builder takes the run's long tables and returns a Figure;
:func:`save_png` writes it atomically. Text is never parsed as mathtext (ids such as ``$\\foo{$`` print as
written). Figures stay legible with many trains: legends sit outside the axes and are dropped above
:data:`MAX_LEGEND` entries (then colours follow the departure order); every substation is drawn (lines up to
:data:`MAX_LINES`, a heat map above).

Units shown: time [min] (clock time HH:MM for timetabled runs, ``clock=True``), speed [km/h], position [km],
voltage [V], current [A], power [MW], SOC [%].
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import pandas as pd

from railnet.report.canvas import colours as _colours
from railnet.report.canvas import pyplot, save_png  # noqa: F401  (save_png: the figure writers import it from here)
from railnet.report.canvas import time_axis as _time_axis
from railnet.units import MPS_TO_KMH

MAX_LEGEND = 12  # more series than this: no legend, colours by order
MAX_LINES = 8  # more substations than this: heat map instead of lines


def _legend(ax: Any, n: int, what: str) -> None:
    """Legend outside the axes (right) for up to MAX_LEGEND series; otherwise a note instead."""
    if n == 0:
        return
    if n <= MAX_LEGEND:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    else:
        ax.text(1.01, 1.0, f"{n} {what}\n(no legend;\ncolour: order\nof departure)", transform=ax.transAxes,
                va="top", fontsize=7)


def _train_order(trains: pd.DataFrame) -> list[str]:
    """Train ids in order of first appearance (departure)."""
    first = trains.groupby("train_id", sort=False)["t_s"].min().sort_values(kind="stable")
    return [str(t) for t in first.index]


def _by_train(trains: pd.DataFrame) -> Iterator[tuple[str, pd.DataFrame, Any]]:
    order = _train_order(trains)
    groups = dict(tuple(trains.groupby(trains["train_id"].astype(str), sort=False)))
    for tid, col in zip(order, _colours(len(order)), strict=True):
        yield tid, groups[tid], col


def _per_train_figure(trains: pd.DataFrame, column: str, scale: float, ylabel: str, title: str,
                      height_in: float, clock: bool = False) -> Any:
    """``column`` x ``scale`` against time [min] (``clock``: HH:MM), one line per train, legend as
    :func:`_legend` places it."""
    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(10, height_in))
        n = 0
        for tid, g, col in _by_train(trains):
            ax.plot(g["t_s"] / 60.0, g[column] * scale, lw=1.0, color=col, label=tid)
            n += 1
        _time_axis(ax, clock)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        _legend(ax, n, "trains")
        return fig


def speed_figure(trains: pd.DataFrame, clock: bool = False, along_line: bool = True) -> Any:
    """Speed [km/h] against time [min], one line per train; above :data:`MAX_LEGEND` trains (where the lines of
    successive trains cover each other in time) and ``along_line``, speed against position [km], one panel per
    track, so that the trains' speed profiles lie on top of each other and an outlier shows."""
    if trains["train_id"].nunique() <= MAX_LEGEND or not along_line:
        return _per_train_figure(trains, "speed_mps", MPS_TO_KMH, "speed [km/h]", "Speed of every train", 3.6,
                                 clock)
    tracks = sorted(set(trains["track"].astype(str))) if "track" in trains else ["all"]
    with pyplot() as plt:
        fig, axes = plt.subplots(len(tracks), 1, figsize=(10, 2.6 * len(tracks) + 0.6), sharex=True, squeeze=False)
        n = 0
        for ax, tr in zip(axes[:, 0], tracks, strict=True):
            sel = trains if tr == "all" else trains[trains["track"].astype(str) == tr]
            k = 0
            for tid, g, col in _by_train(trains):
                h = sel[sel["train_id"].astype(str) == tid] if tr != "all" else g
                if len(h):
                    ax.plot(h["position_m"] / 1000.0, h["speed_mps"] * MPS_TO_KMH, lw=0.6, color=col, label=tid)
                    k += 1
            n += k
            ax.set_ylabel("speed [km/h]")
            ax.set_title(f"Speed along the line, track {tr} ({k} trains)" if tr != "all" else "Speed along the line")
        axes[-1, 0].set_xlabel("position [km]")
        _legend(axes[0, 0], n, "trains")
        return fig


def time_distance_figure(trains: pd.DataFrame, clock: bool = False,
                         stations: Sequence[tuple[float, str]] = ()) -> Any:
    """Time-distance diagram: head position [km] against time [min], one line per train; above
    :data:`MAX_LEGEND` trains coloured by track (direction), with a legend of the tracks. ``stations`` (km, name)
    are named on the right-hand axis."""
    from railnet.report.timetable_figures import label_stations

    if trains["train_id"].nunique() <= MAX_LEGEND or "track" not in trains:
        fig = _per_train_figure(trains, "position_m", 1e-3, "position [km]", "Time-distance diagram", 4.5, clock)
        label_stations(fig.axes[0], list(stations))
        if stations and fig.axes[0].get_legend() is not None:  # the legend moves right of the station names
            fig.axes[0].legend(loc="upper left", bbox_to_anchor=(1.12, 1.0), fontsize=7, frameon=False)
        return fig
    tracks = sorted(set(trains["track"].astype(str)))
    colour = dict(zip(tracks, _colours(len(tracks)), strict=True))
    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(10, 4.5))
        count = dict.fromkeys(tracks, 0)
        for _tid, g, _col in _by_train(trains):
            tr = str(g["track"].iloc[0])
            ax.plot(g["t_s"] / 60.0, g["position_m"] / 1000.0, lw=0.8, color=colour[tr])
            count[tr] += 1
        for tr in tracks:
            ax.plot([], [], color=colour[tr], label=f"track {tr} ({count[tr]} trains)")
        _time_axis(ax, clock)
        ax.set_ylabel("position [km]")
        ax.set_title(f"Time-distance diagram, {sum(count.values())} trains")
        label_stations(ax, list(stations))
        ax.legend(loc="upper left", bbox_to_anchor=(1.12 if stations else 1.01, 1.0), fontsize=7, frameon=False)
        return fig


def _spread(trains: pd.DataFrame, column: str) -> pd.DataFrame:
    """Lowest, median and highest of ``column`` over the trains running at each time: index t_s."""
    v = trains[["t_s", column]].dropna()
    return v.groupby("t_s")[column].agg(["min", "median", "max"])


def pantograph_figure(trains: pd.DataFrame, clock: bool = False,
                      limits: Sequence[tuple[str, float]] = ()) -> Any:
    """Pantograph voltage [V] and current [A] against time [min], every train; above :data:`MAX_LEGEND` trains
    the lowest, median and highest over the trains running at each instant instead. ``limits`` (name, V): lines
    on the voltage panel (EN 50163 Umin1, Umax1, Umax2)."""
    from railnet.report.voltage_figures import draw_limits

    many = trains["train_id"].nunique() > MAX_LEGEND
    with pyplot() as plt:
        fig, (ax_v, ax_i) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
        n = 0
        if many:
            for ax, col in ((ax_v, "pantograph_voltage_v"), (ax_i, "pantograph_current_a")):
                sp = _spread(trains, col)
                t = sp.index.to_numpy(dtype=float) / 60.0
                ax.fill_between(t, sp["min"], sp["max"], color="tab:blue", alpha=0.25, lw=0,
                                label="lowest to highest")
                ax.plot(t, sp["median"], color="tab:blue", lw=0.8, label="median")
                ax.plot(t, sp["min" if col == "pantograph_voltage_v" else "max"], color="tab:red", lw=0.6,
                        label="lowest" if col == "pantograph_voltage_v" else "highest")
            n = trains["train_id"].nunique()
        else:
            for tid, g, col in _by_train(trains):
                ax_v.plot(g["t_s"] / 60.0, g["pantograph_voltage_v"], lw=0.8, color=col, label=tid)
                ax_i.plot(g["t_s"] / 60.0, g["pantograph_current_a"], lw=0.8, color=col, label=tid)
                n += 1
        draw_limits(ax_v, list(limits))
        ax_v.set_ylabel("pantograph voltage [V]")
        ax_i.set_ylabel("pantograph current [A]\n(+ drawn, - returned)")
        _time_axis(ax_i, clock)
        ax_v.set_title(f"Pantograph voltage and current over the {n} running trains" if many
                       else "Pantograph voltage and current")
        if many:
            for ax in (ax_v, ax_i):
                ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        else:
            _legend(ax_v, n, "trains")
        return fig


def substations_figure(subs: pd.DataFrame, order: Sequence[str] | None = None, clock: bool = False) -> Any:
    """Busbar power [MW] against time [min] of every substation (in ``order``, line order): lines up to
    MAX_LINES substations, a heat map (substation x time) above."""
    ids = list(order) if order else list(dict.fromkeys(subs["id"].astype(str)))
    groups = dict(tuple(subs.groupby(subs["id"].astype(str), sort=False)))
    ids = [s for s in ids if s in groups]
    with pyplot() as plt:
        if len(ids) <= MAX_LINES:
            fig, ax = plt.subplots(figsize=(10, 3.6))
            for sid, col in zip(ids, _colours(len(ids)), strict=True):
                g = groups[sid]
                ax.plot(g["t_s"] / 60.0, g["power_w"] / 1e6, lw=1.0, color=col, label=sid)
            _time_axis(ax, clock)
            ax.set_ylabel("busbar power [MW]")
            ax.set_title("Substation busbar power" + (f", all {len(ids)} substations" if len(ids) > 1 else ""))
            _legend(ax, len(ids), "substations")
            return fig
        t = np.unique(subs["t_s"].to_numpy(dtype=float))
        grid = np.full((len(ids), len(t)), np.nan)
        for r, sid in enumerate(ids):
            g = groups[sid]
            grid[r, np.searchsorted(t, g["t_s"].to_numpy(dtype=float))] = g["power_w"].to_numpy(dtype=float) / 1e6
        fig, ax = plt.subplots(figsize=(10, max(3.0, 0.22 * len(ids) + 1.2)))
        im = ax.imshow(grid, aspect="auto", interpolation="nearest", cmap="magma_r",
                       extent=(t[0] / 60.0, t[-1] / 60.0, len(ids) - 0.5, -0.5))
        ax.set_yticks(range(len(ids)), ids, fontsize=max(4, min(8, int(200 / len(ids)))))
        ax.grid(False)
        _time_axis(ax, clock)
        ax.set_title(f"Substation busbar power, all {len(ids)} substations (line order)")
        fig.colorbar(im, ax=ax, label="busbar power [MW]", pad=0.01)
        return fig


def soc_figure(storage: pd.DataFrame, clock: bool = False) -> Any:
    """State of charge [%] against time [min] of every storage device."""
    groups = dict(tuple(storage.groupby(storage["id"].astype(str), sort=False)))
    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(10, 3.2))
        for (sid, g), col in zip(groups.items(), _colours(len(groups)), strict=True):
            ax.plot(g["t_s"] / 60.0, g["soc"] * 100.0, lw=1.0, color=col, label=sid)
        _time_axis(ax, clock)
        ax.set_ylabel("state of charge [%]")
        ax.set_title("State of charge" + (f", all {len(groups)} storage devices" if len(groups) > 1 else ""))
        _legend(ax, len(groups), "devices")
        return fig


def voltage_envelope(trains: pd.DataFrame, bin_m: float = 500.0) -> pd.DataFrame:
    """Lowest and highest pantograph voltage [V] seen by any train per ``bin_m`` of line and track:
    columns ``track, km`` (bin centre), ``min_voltage_v, max_voltage_v, samples``."""
    v = trains["pantograph_voltage_v"].to_numpy(dtype=float)
    ok = np.isfinite(v) & (v > 0)
    d = pd.DataFrame({"track": trains["track"].astype(str).to_numpy()[ok],
                      "bin": np.floor(trains["position_m"].to_numpy(dtype=float)[ok] / bin_m), "v": v[ok]})
    if d.empty:
        return pd.DataFrame(columns=["track", "km", "min_voltage_v", "max_voltage_v", "samples"])
    agg = d.groupby(["track", "bin"], sort=True)["v"].agg(["min", "max", "size"]).reset_index()
    return pd.DataFrame({"track": agg["track"], "km": (agg["bin"] + 0.5) * bin_m / 1000.0,
                         "min_voltage_v": agg["min"], "max_voltage_v": agg["max"], "samples": agg["size"]})


def voltage_envelope_figure(envelope: pd.DataFrame, substations: Sequence[tuple[str, float]] = (),
                            limits: Sequence[tuple[str, float]] = ()) -> Any:
    """Voltage envelope along the line (per track: lowest and highest pantograph voltage [V] against km) over the
    stretch the trains ran (+ 2 km), with the substations (id, km) there as labelled vertical lines and the
    ``limits`` (name, V) as horizontal lines."""
    from railnet.report.voltage_figures import draw_limits

    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(10, 3.6))
        tracks = list(dict.fromkeys(envelope["track"]))
        for tr, col in zip(tracks, _colours(len(tracks)), strict=True):
            g = envelope[envelope["track"] == tr]
            ax.plot(g["km"], g["max_voltage_v"], color=col, lw=1.0, label=f"track {tr} highest")
            ax.plot(g["km"], g["min_voltage_v"], color=col, lw=1.0, ls="--", label=f"track {tr} lowest")
        lo, hi = ax.get_ylim()
        if hi - lo < 50.0:  # a flat envelope (e.g. every train at the limiter): show it on a readable axis
            mid = 0.5 * (lo + hi)
            lo, hi = mid - 100.0, mid + 100.0
            ax.set_ylim(lo, hi)
        draw_limits(ax, list(limits))
        lo, hi = ax.get_ylim()
        x0, x1 = (float(envelope["km"].min()) - 2.0, float(envelope["km"].max()) + 2.0) if len(envelope) else (0, 1)
        shown = [(sid, km) for sid, km in substations if x0 <= km <= x1]
        for k, (sid, km) in enumerate(shown):
            ax.axvline(km, color="0.6", lw=0.6, zorder=0, label="substation" if k == 0 else None)
            if len(shown) <= 30:
                ax.text(km, hi, f" {sid}", rotation=90, va="top", ha="right", fontsize=6, color="0.4")
        ax.set_xlim(x0, x1)
        ax.set_xlabel("position [km]")
        ax.set_ylabel("pantograph voltage [V]")
        ax.set_title("Voltage envelope along the line (lowest and highest pantograph voltage)")
        _legend(ax, 2 * len(tracks) + (1 if shown else 0), "series")
        return fig


def train_panels_figure(g: pd.DataFrame, title: str, soc: pd.DataFrame | None = None) -> Any:
    """One train: speed [km/h], pantograph current [A], voltage [V], power [MW] (and on-board SOC [%]) against
    time since departure [min]."""
    t0 = g["t_s"].iloc[0]
    panels = [("speed_mps", "speed [km/h]", 3.6), ("pantograph_current_a", "pantograph current [A]", 1.0),
              ("pantograph_voltage_v", "pantograph voltage [V]", 1.0),
              ("power_pantograph_w", "pantograph power [MW]", 1e-6)]
    panels = [p for p in panels if p[0] in g and g[p[0]].notna().any()]  # no empty panels on an ideal supply
    with pyplot() as plt:
        n = len(panels) + (1 if soc is not None and len(soc) else 0)
        fig, axes = plt.subplots(n, 1, figsize=(9, 1.9 * n), sharex=True)
        axes = [axes] if n == 1 else list(axes)
        for ax, (col, label, k) in zip(axes, panels, strict=False):
            ax.plot((g["t_s"] - t0) / 60.0, g[col] * k, lw=1.0)
            ax.set_ylabel(label)
        if soc is not None and len(soc):
            axes[-1].plot((soc["t_s"] - t0) / 60.0, soc["soc"] * 100.0, lw=1.0, color="tab:green")
            axes[-1].set_ylabel("on-board SOC [%]")
        axes[-1].set_xlabel("time since departure [min]")
        axes[0].set_title(title)
        return fig
