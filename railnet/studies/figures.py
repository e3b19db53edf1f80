"""PNG figures of the chapter 4 studies (matplotlib, Agg), written atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from railnet.io.writers import atomic_write


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    plt = _plt()
    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, format="png", dpi=100))
    plt.close(fig)
    return path


HEAT = [("peak_voltage_v", "pantograph voltage peak [V]"), ("recovered_kwh", "recovered (to the line) [kWh]"),
        ("line_losses_kwh", "line losses while braking [kWh]"), ("rheostat_kwh", "on-board rheostat [kWh]")]
#: smallest colour range per map, so that a flat map (all cases at the limiter, nothing recovered) reads as flat
MIN_SPAN = {"peak_voltage_v": 50.0, "recovered_kwh": 1.0, "line_losses_kwh": 1.0, "rheostat_kwh": 1.0}


def feasibility_heatmaps_png(df: pd.DataFrame, path: Path) -> Path:
    """Figs 4.13/4.18-style maps over braking request (x) and braking position (y), one row per storage case."""
    plt = _plt()
    groups = list(df.groupby("storage", sort=False))
    fig, axes = plt.subplots(len(groups), len(HEAT), figsize=(4.2 * len(HEAT), 3.4 * len(groups)), squeeze=False)
    for r, (st, g) in enumerate(groups):
        for c, (col, label) in enumerate(HEAT):
            ax = axes[r][c]
            piv = g.pivot_table(index="braking_position", columns="braking_request", values=col)
            x, y = piv.columns.to_numpy() * 100, piv.index.to_numpy() * 100
            z = piv.to_numpy()
            hi = float(np.nanmax(z)) if np.isfinite(z).any() else 1.0
            lo = float(np.nanmin(z)) if np.isfinite(z).any() else 0.0
            if col != "peak_voltage_v":
                lo = min(lo, 0.0)
            if hi - lo < MIN_SPAN[col]:
                lo = hi - MIN_SPAN[col] if col == "peak_voltage_v" else lo
                hi = lo + MIN_SPAN[col] if col != "peak_voltage_v" else hi
            im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis", extent=_extent(x, y), vmin=lo, vmax=hi)
            fig.colorbar(im, ax=ax, label=label)
            ax.set_xlabel("braking request [%]")
            ax.set_ylabel("braking position x/l [%]")
            ax.set_title(f"{label.split(' [')[0]} ({'with' if st else 'without'} storage)", fontsize=9)
    return _save(fig, path)


def _extent(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    def edges(v: np.ndarray) -> tuple[float, float]:
        if len(v) == 1:
            return v[0] - 5, v[0] + 5
        d = np.diff(v).min() / 2
        return v[0] - d, v[-1] + d

    return (*edges(x), *edges(y))


def feasibility_lines_png(df: pd.DataFrame, path: Path) -> Path:
    """Figs 4.11-4.12 (distance, time against request) and 4.14-4.15 (braking-phase energies against request at
    the positions nearest 50 % and 80 %), with storage."""
    plt = _plt()
    g = df[df["storage"]] if df["storage"].any() else df
    pos = sorted(g["braking_position"].unique())
    picks = sorted({min(pos, key=lambda p: abs(p - t)) for t in (0.5, 0.8)})
    fig, axes = plt.subplots(1, 2 + len(picks), figsize=(4.6 * (2 + len(picks)), 4.0), squeeze=False)
    ax = axes[0]
    for p, h in g.groupby("braking_position"):
        h = h.sort_values("braking_request")
        ax[0].plot(h["braking_request"] * 100, h["braking_distance_m"], marker="o", label=f"x/l {p:.2f}")
        ax[1].plot(h["braking_request"] * 100, h["braking_time_s"], marker="o", label=f"x/l {p:.2f}")
    ax[0].set_ylabel("braking distance [m]")
    ax[1].set_ylabel("braking time [s]")
    ax[1].legend(fontsize=7, ncol=2)
    cols = [("recovered_kwh", "recovered"), ("storage_charge_kwh", "into storage"),
            ("line_losses_kwh", "line losses"), ("rheostat_kwh", "rheostat"), ("pneumatic_brake_kwh", "pneumatic")]
    for k, p in enumerate(picks):
        h = g[g["braking_position"] == p].sort_values("braking_request")
        a = ax[2 + k]
        for col, lab in cols:
            a.plot(h["braking_request"] * 100, h[col], marker="o", label=lab)
        a.set_ylabel("energy in the braking phase [kWh]")
        a.set_title(f"braking position {p:.0%}", fontsize=9)
        a.legend(fontsize=7)
    for a in ax:
        a.set_xlabel("braking request [%]")
        a.grid(True, alpha=0.3)
    return _save(fig, path)


def soc_png(storage: pd.DataFrame, path: Path, title: str) -> Path:
    """State of charge of every battery against time (Figs 4.24, 4.27, 4.29, 4.31, 4.34-4.38)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    for sid, g in storage.groupby("id", sort=False):
        ax.plot(g["t_s"], g["soc"] * 100, label=str(sid))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("state of charge [%]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return _save(fig, path)


MAX_UPRIGHT_BARS = 24  # more bars than this are drawn horizontally (labels readable, width bounded)


def bars_png(table: pd.DataFrame, columns: list[tuple[str, str]], path: Path, ylabel: str, title: str = "") -> Path:
    """Grouped bars: one group per row of ``table`` (index = labels), one bar per (column, label). The figure is
    10 in wide whatever the number of groups: up to :data:`MAX_UPRIGHT_BARS` bars upright, more horizontal (one
    group per row, the figure as tall as the groups need)."""
    plt = _plt()
    n, m = len(table), max(1, len(columns))
    w = 0.8 / m
    x = np.arange(n)
    labels = [str(i) for i in table.index]
    upright = n * m <= MAX_UPRIGHT_BARS
    fig, ax = plt.subplots(figsize=(10.0, 4.6) if upright else (10.0, 1.4 + 0.16 * n * m))
    for k, (col, lab) in enumerate(columns):
        at = x + (k - (m - 1) / 2) * w
        v = table[col].to_numpy()
        if upright:
            ax.bar(at, v, w, label=lab)
        else:
            ax.barh(at, v, w, label=lab)
    if upright:
        ax.set_xticks(x, labels, rotation=20 if max(map(len, labels), default=0) > 10 else 0, ha="right", fontsize=9)
        ax.set_ylabel(ylabel, fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    else:
        ax.set_yticks(x, labels, fontsize=9)
        ax.invert_yaxis()  # the table's first row on top
        ax.set_xlabel(ylabel, fontsize=10)
        ax.grid(True, axis="x", alpha=0.3)
    ax.tick_params(labelsize=9)
    if title:
        ax.set_title(title, fontsize=11)
    ax.legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return _save(fig, path)


def lines_png(series: dict[str, tuple[np.ndarray, np.ndarray]], path: Path, xlabel: str, ylabel: str,
              title: str = "") -> Path:
    """One line with markers per named series (x, y)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    for name, (x, y) in series.items():
        ax.plot(x, y, marker="o", label=name)
    if all(np.allclose(np.asarray(x), np.round(x)) for x, _ in series.values()):
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)
