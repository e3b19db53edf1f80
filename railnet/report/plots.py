"""Plots (matplotlib, Agg backend): speed and forces against distance."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from railnet.io.writers import atomic_write


def select_trains(trains: dict[str, dict[str, Any]], ids: list[str], max_n: int) -> tuple[list[str], str]:
    """At most ``max_n`` of the run's trains ``ids`` for a per-train figure, and the sentence saying which: every
    train, or per track the same number of trains evenly spaced in order of departure (first and last included)
    from ``trains`` (summary.json ``trains``: ``track``, ``depart_s``)."""
    if len(ids) <= max_n:
        return list(ids), f"all {len(ids)} trains"
    by_track: dict[str, list[tuple[float, str]]] = {}
    for tid in ids:
        t = trains.get(tid) or {}
        dep = t.get("depart_s")
        by_track.setdefault(str(t.get("track", "")), []).append((float(dep) if dep is not None else 1e18, tid))
    quota = max(1, max_n // len(by_track))
    chosen: list[str] = []
    for tr in sorted(by_track):
        order = [tid for _, tid in sorted(by_track[tr])]
        k = min(quota, len(order))
        chosen += [order[int(round(j * (len(order) - 1) / max(k - 1, 1)))] for j in range(k)]
    chosen = list(dict.fromkeys(chosen))[:max_n]
    return chosen, (f"{len(chosen)} of {len(ids)} trains shown: {quota} per track, evenly spaced in order of "
                    f"departure (first and last included)")


def speed_forces_png(trains: pd.DataFrame, path: Path, selection: str = "") -> Path:
    """Speed [km/h] and forces [kN] against distance run [km] per train, one PNG. One colour per train; the
    force panel's line styles are traction (solid), electric brake (dashed), pneumatic brake (dotted).
    ``selection``: which trains these are (the title says so)."""
    from matplotlib.lines import Line2D

    from railnet.report.figures import _by_train, _legend, pyplot, save_png

    with pyplot() as plt:
        fig, (ax_v, ax_f) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        n = 0
        for tid, g, col in _by_train(trains):
            km = (g["position_m"] - g["position_m"].iloc[0]).abs() / 1000.0
            ax_v.plot(km, g["speed_mps"] * 3.6, color=col, lw=1.0, label=tid)
            ax_f.plot(km, g["tractive_force_n"] / 1e3, color=col, lw=1.0)
            ax_f.plot(km, -g["brake_electric_n"] / 1e3, color=col, lw=1.0, ls="--")
            ax_f.plot(km, -g["brake_pneumatic_n"] / 1e3, color=col, lw=1.0, ls=":")
            n += 1
        ax_v.set_ylabel("speed [km/h]")
        ax_v.set_title("Speed and forces against distance run" + (f": {selection}" if selection else ""),
                       fontsize=10)
        ax_f.set_ylabel("force [kN]")
        ax_f.set_xlabel("distance run [km]")
        _legend(ax_v, n, "trains")
        ax_f.legend([Line2D([], [], color="0.3", ls=ls) for ls in ("-", "--", ":")],
                    ["traction", "electric brake", "pneumatic brake"], loc="upper left", bbox_to_anchor=(1.01, 1.0),
                    fontsize=7, frameon=False)
        return save_png(fig, path)


def feasibility_png(df: pd.DataFrame, path: Path) -> Path:
    """Thesis Figs 4.11-4.13: braking distance, time and voltage peak against braking request, per position."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for pos, g in df.groupby("braking_position", sort=True):
        g = g.sort_values("braking_request")
        x = g["braking_request"] * 100
        axes[0].plot(x, g["braking_distance_m"], marker="o", label=f"x/l = {pos:.2f}")
        axes[1].plot(x, g["braking_time_s"], marker="o", label=f"x/l = {pos:.2f}")
        axes[2].plot(x, g["peak_voltage_v"], marker="o", label=f"x/l = {pos:.2f}")
    for ax, lab in zip(axes, ("braking distance [m]", "braking time [s]", "pantograph voltage peak [V]"),
                       strict=True):
        ax.set_xlabel("braking request [%]")
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, format="png", dpi=100))
    plt.close(fig)
    return path
