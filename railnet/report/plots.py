"""Plots (matplotlib, Agg backend): speed and forces against distance."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from railnet.io.writers import atomic_write


def speed_forces_png(trains: pd.DataFrame, path: Path) -> Path:
    """Speed [km/h] and forces [kN] against distance run [km] per train, one PNG. One colour per train; the
    force panel's line styles are traction (solid), electric brake (dashed), pneumatic brake (dotted)."""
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
