"""Blocking-time stairs of signalled runs from the events table: each lineside block shown occupied from its
entry signal turning red behind a train until it shows a proceed aspect again, over the block from that signal
to the next one in the running direction, with the trains' time-distance lines on top."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from railnet.report.canvas import pyplot
from railnet.report.canvas import time_axis as _time_axis

BLOCK_COLUMNS = ["signal", "track", "from_m", "to_m", "t_from_s", "t_to_s"]


def block_occupations(events: pd.DataFrame, end_s: float) -> pd.DataFrame:
    """One row per block occupation: ``signal`` (``track/direction/id``), ``track``, the block's extent
    ``from_m``..``to_m`` (from its signal to the next signal of the same track and direction), and the time
    ``t_from_s``..``t_to_s`` its signal showed red (``end_s`` when still red at the end of the run). Empty
    without ``signal_aspect`` events."""
    a = events[events["event"] == "signal_aspect"] if "event" in events else events.iloc[0:0]
    if a.empty:
        return pd.DataFrame(columns=BLOCK_COLUMNS)
    parts = a["detail"].astype(str).str.split()
    sig = parts.str[0]
    to = parts.str[-1]
    d = pd.DataFrame({"signal": sig.to_numpy(), "to": to.to_numpy(), "t_s": a["t_s"].to_numpy(dtype=float),
                      "pos": a["position_m"].to_numpy(dtype=float)})
    d["track"] = d["signal"].str.split("/").str[0]
    d["dir"] = d["signal"].str.split("/").str[1]
    pos = d.groupby("signal")["pos"].first()
    ends: dict[str, float] = {}
    for (_tr, dr), g in pos.groupby([pos.index.str.split("/").str[0], pos.index.str.split("/").str[1]]):
        order = g.sort_values(ascending=dr != "-")
        nxt = order.shift(-1)
        for s, x in nxt.items():
            ends[s] = float(x) if np.isfinite(x) else np.nan
    rows = []
    for s, g in d.sort_values("t_s", kind="stable").groupby("signal", sort=False):
        t_red = None
        for t, new in zip(g["t_s"], g["to"], strict=True):
            if new == "red" and t_red is None:
                t_red = float(t)
            elif new != "red" and t_red is not None:
                rows.append((s, float(t), t_red))
                t_red = None
        if t_red is not None:
            rows.append((s, end_s, t_red))
    out = pd.DataFrame([{"signal": s, "track": s.split("/")[0], "from_m": float(pos[s]), "to_m": ends.get(s, np.nan),
                         "t_from_s": t0, "t_to_s": t1} for s, t1, t0 in rows], columns=BLOCK_COLUMNS)
    return out[np.isfinite(out["to_m"])].reset_index(drop=True)


DETAIL_S = 1800.0  # the detail panel: this long from the first train's entry on the track ...
DETAIL_M = 25_000.0  # ... over this stretch from where it starts


def _draw(ax: Any, b: pd.DataFrame, on: pd.DataFrame) -> None:
    from matplotlib.collections import PolyCollection

    t0, t1 = b["t_from_s"].to_numpy() / 60.0, b["t_to_s"].to_numpy() / 60.0
    x0, x1 = b["from_m"].to_numpy() / 1000.0, b["to_m"].to_numpy() / 1000.0
    polys = [[(a, c), (a, d), (e, d), (e, c)] for a, e, c, d in zip(t0, t1, x0, x1, strict=True)]
    ax.add_collection(PolyCollection(polys, facecolors="tab:orange", edgecolors="tab:red", linewidths=0.3,
                                     alpha=0.6))
    for _, g in on.groupby("train_id", sort=False):
        ax.plot(g["t_s"] / 60.0, g["position_m"] / 1000.0, color="k", lw=0.5)
    ax.autoscale_view()


def blocking_figure(blocks: pd.DataFrame, trains: pd.DataFrame, clock: bool = False,
                    stations: list[tuple[float, str]] | None = None) -> Any:
    """Blocking-time stairs: per track, each block occupation as a shaded rectangle (time x block extent [km])
    under the trains' head positions; beside the whole run, a detail of the first :data:`DETAIL_S` from the first
    train's entry over :data:`DETAIL_M` from where it starts, where the stairs of single blocks show."""
    from railnet.report.timetable_figures import label_stations

    tracks = sorted(set(blocks["track"].astype(str)))
    with pyplot() as plt:
        fig, axes = plt.subplots(len(tracks), 2, figsize=(12, 3.6 * len(tracks) + 0.6), squeeze=False,
                                 gridspec_kw={"width_ratios": [1.7, 1.0], "wspace": 0.35, "hspace": 0.45})
        for (ax, dx), tr in zip(axes, tracks, strict=True):
            b = blocks[blocks["track"].astype(str) == tr]
            on = trains[trains["track"].astype(str) == tr] if "track" in trains else trains
            _draw(ax, b, on)
            ax.set_ylabel("position [km]")
            ax.set_title(f"Blocks occupied, track {tr} ({len(b)} block occupations, "
                         f"{b['signal'].nunique()} signals)", fontsize=10)
            label_stations(ax, stations or [])
            _time_axis(ax, clock)
            first = on.sort_values("t_s", kind="stable").iloc[0] if len(on) else None
            if first is None:
                dx.set_visible(False)
                continue
            t_a, x_a = float(first["t_s"]), float(first["position_m"])
            grow = 1.0 if on["position_m"].max() - x_a >= x_a - on["position_m"].min() else -1.0
            xs = sorted((x_a, x_a + grow * DETAIL_M))
            _draw(dx, b[(b["t_to_s"] >= t_a) & (b["t_from_s"] <= t_a + DETAIL_S)
                        & (b[["from_m", "to_m"]].max(axis=1) >= xs[0]) & (b[["from_m", "to_m"]].min(axis=1) <= xs[1])],
                  on[(on["t_s"] >= t_a) & (on["t_s"] <= t_a + DETAIL_S)])
            dx.set_xlim(t_a / 60.0, (t_a + DETAIL_S) / 60.0)
            dx.set_ylim(*(np.array(xs) / 1000.0))
            dx.set_title(f"detail: {DETAIL_S / 60:.0f} min, {DETAIL_M / 1000:.0f} km", fontsize=10)
            _time_axis(dx, clock)
        return fig
