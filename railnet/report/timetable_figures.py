"""Figures of timetabled runs: the arrival delays, and where the stops lie along each track (for the station names
of the time-distance diagram). Pure functions of the run's ``trains`` and ``stops`` tables."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from railnet.report.canvas import colours as _colours
from railnet.report.canvas import pyplot
from railnet.report.canvas import time_axis as _time_axis


def stop_positions_km(trains: pd.DataFrame, stops: pd.DataFrame) -> list[tuple[float, str]]:
    """(km, stop name) of every stop the run's trains reached, in km order: the median head position of the trains
    at their actual arrival (at the origin: departure) there, over all tracks (the tracks share the line's
    chainage)."""
    if stops.empty or trains.empty:
        return []
    groups = dict(tuple(trains.groupby(trains["train_id"].astype(str), sort=False)))
    at: dict[str, list[float]] = {}
    for r in stops.itertuples(index=False):
        t = r.actual_arrival_s if np.isfinite(r.actual_arrival_s) else r.actual_departure_s
        g = groups.get(str(r.service_id))
        if g is None or not np.isfinite(t):
            continue
        at.setdefault(str(r.stop), []).append(float(np.interp(t, g["t_s"].to_numpy(float),
                                                              g["position_m"].to_numpy(float))))
    return sorted(((float(np.median(v)) / 1000.0, k) for k, v in at.items()), key=lambda x: x[0])


def spread_labels(y: list[float], min_gap: float) -> list[float]:
    """Label positions near ``y`` (ascending) at least ``min_gap`` apart, each moved as little as the others allow
    (pushed up from the lowest, then the whole set centred back on the data)."""
    out: list[float] = []
    for v in y:
        out.append(max(v, out[-1] + min_gap) if out else v)
    shift = (sum(y) - sum(out)) / len(out) if out else 0.0
    return [v + shift for v in out]


def label_stations(ax: Any, stations: list[tuple[float, str]]) -> None:
    """Station names right of a km-vertical axes ``ax`` (close stations' names spread apart, each joined to its
    km by a short line), with light horizontal lines at the stations."""
    if not stations:
        return
    from matplotlib.transforms import blended_transform_factory

    lo, hi = ax.get_ylim()
    stations = [(km, n) for km, n in stations if min(lo, hi) <= km <= max(lo, hi)]  # those on this axis
    if not stations:
        return
    kms = [km for km, _ in stations]
    ys = spread_labels(kms, 0.045 * abs(hi - lo))
    tr = blended_transform_factory(ax.transAxes, ax.transData)
    for (km, name), y in zip(stations, ys, strict=True):
        ax.axhline(km, color="0.75", lw=0.5, zorder=0)
        ax.plot([1.0, 1.02], [km, y], transform=tr, color="0.5", lw=0.6, clip_on=False)
        ax.text(1.025, y, name, transform=tr, va="center", fontsize=8, clip_on=False)
    ax.set_ylim(lo, hi)


def delay_figure(stops: pd.DataFrame, clock: bool = True) -> Any:
    """Arrival delay [min] at each stop against the scheduled arrival time, one colour per stop (early below 0),
    with the 3 min line."""
    arr = stops[stops["scheduled_arrival_s"].notna() & stops["delay_s"].notna()]
    names = list(dict.fromkeys(arr["stop"].astype(str)))
    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(10, 3.4))
        for name, col in zip(names, _colours(len(names)), strict=True):
            g = arr[arr["stop"].astype(str) == name]
            ax.plot(g["scheduled_arrival_s"] / 60.0, g["delay_s"] / 60.0, "o", ms=3.5, color=col,
                    label=f"{name} ({len(g)})")
        ax.axhline(0.0, color="0.3", lw=0.8)
        ax.axhline(3.0, color="tab:red", lw=0.8, ls="--", label="3 min")
        _time_axis(ax, clock)
        ax.set_xlabel("scheduled arrival " + ax.get_xlabel())
        ax.set_ylabel("arrival delay [min]\n(- early)")
        ax.set_title(f"Arrival delays, {len(arr)} arrivals")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        return fig
