"""Figures of a station run: the track layout with the sections' occupation, and the platforms' Gantt chart.

Both read only the run's tables (``section_occupancy``, ``stops``) and the station's track graph, so they can be
drawn again from a finished run directory. The schematic places sections left to right along the ``up``
direction (longest path through the graph, long approaches drawn shortened) and spreads them vertically by
averaging their neighbours' lanes with the platform tracks fixed, which draws ladders and crossovers as
diagonals.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from railnet.model.stationgraph import UP, StationGraph  # noqa: E402
from railnet.model.trackgraph import connections, port_end, port_section  # noqa: E402

DRAW_MAX_M = 350.0  # longer sections are drawn this long


def _platform_id(x: object) -> str | None:
    """A platform id as text (a CSV read back gives 4 or 4.0 for platform "4"; NaN: none)."""
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return None
    if isinstance(x, (float, np.floating)) and float(x).is_integer():
        return str(int(x))
    return str(x)


def schematic_coordinates(g: StationGraph) -> dict[str, tuple[float, float, float]]:
    """Per section (x_start, x_end, y) for drawing [m of drawing, lanes]."""
    w = {s: min(sec.length_m, DRAW_MAX_M) for s, sec in g.sections.items()}
    dag = nx.DiGraph()
    dag.add_nodes_from(g.sections)
    for (a, da), (b, db) in g.moves.edges:
        if da == UP and db == UP:
            dag.add_edge(a, b)
    x0: dict[str, float] = {s: 0.0 for s in g.sections}
    if nx.is_directed_acyclic_graph(dag):
        for s in nx.topological_sort(dag):
            for t in dag.successors(s):
                x0[t] = max(x0[t], x0[s] + w[s])
    plats = sorted(g.platforms.values(), key=lambda p: p.id)
    fixed = {p.section: float(k) for k, p in enumerate(plats)}
    y = {s: fixed.get(s, (len(plats) - 1) / 2.0) for s in g.sections}
    nb = nx.Graph()
    nb.add_nodes_from(g.sections)
    nb.add_edges_from((port_section(a), port_section(b)) for a, b in connections(g.tg))
    for _ in range(300):
        for s in g.sections:
            if s not in fixed and nb.degree(s):
                y[s] = float(np.mean([y[t] for t in nb.neighbors(s)]))
    return {s: (x0[s], x0[s] + w[s], y[s]) for s in g.sections}


def _share(occ: pd.DataFrame, t0: float, t1: float) -> dict[str, float]:
    out: dict[str, float] = {}
    span = max(t1 - t0, 1e-9)
    for r in occ.itertuples(index=False):
        if not str(r.resource).startswith("section:"):
            continue
        b = r.released_s if np.isfinite(r.released_s) else t1
        sec = str(r.resource).split(":", 1)[1]
        out[sec] = out.get(sec, 0.0) + max(0.0, min(b, t1) - max(r.locked_s, t0)) / span
    return out


def layout_png(g: StationGraph, occ: pd.DataFrame, path: Path, at_s: float | None = None,
               title: str = "") -> Path:
    """The track layout, each section coloured by the share of the run it was held by a train; with ``at_s``,
    the trains holding sections at that time are named on them."""
    xy = schematic_coordinates(g)
    t0 = float(occ.locked_s.min()) if len(occ) else 0.0
    t1 = float(np.nanmax(occ.released_s.to_numpy())) if len(occ) and np.isfinite(occ.released_s).any() else t0 + 1
    share = _share(occ, t0, t1)
    cmap = plt.get_cmap("viridis")
    fig, ax = plt.subplots(figsize=(14, 5.5))

    def end_xy(port: str) -> tuple[float, float]:
        a, b, yy = xy[port_section(port)]
        return (a if port_end(port) == "start" else b), yy

    for p, q in connections(g.tg):
        (xa, ya), (xb, yb) = end_xy(p), end_xy(q)
        ax.plot([xa, xb], [ya, yb], color="0.55", lw=1.5, zorder=1)
    for s, (a, b, yy) in xy.items():
        ax.plot([a, b], [yy, yy], color=cmap(min(share.get(s, 0.0), 1.0)), lw=5, solid_capstyle="butt", zorder=2)
        ax.text((a + b) / 2, yy + 0.13, s, ha="center", va="bottom", fontsize=7)
    for p in g.platforms.values():
        a, b, yy = xy[p.section]
        L = g.sections[p.section].length_m
        fa, fb = a + (b - a) * p.from_m / L, a + (b - a) * p.to_m / L
        ax.fill_between([fa, fb], yy - 0.42, yy - 0.22, color="0.85", zorder=0)
        ax.text(fa, yy - 0.32, f"platform {p.id}", fontsize=7, va="center")
    for sg in g.tg.signals:
        a, b, yy = xy[sg.section]
        L = g.sections[sg.section].length_m
        x = a + (b - a) * sg.offset_m / L
        ax.plot([x], [yy - 0.12], marker=">" if sg.direction == UP else "<", color="tab:red", ms=5, zorder=3)
    if at_s is not None:
        now = occ[(occ.locked_s <= at_s) & ((occ.released_s > at_s) | occ.released_s.isna())
                  & occ.resource.str.startswith("section:")]
        for r in now.itertuples(index=False):
            a, b, yy = xy[str(r.resource).split(":", 1)[1]]
            ax.text((a + b) / 2, yy - 0.2, str(r.train_id), ha="center", va="top", fontsize=8, color="tab:blue")
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 1))
    fig.colorbar(sm, ax=ax, fraction=0.03, pad=0.01, label="share of the run held by a train")
    ax.set_yticks([])
    ax.set_xlabel("schematic position [m, approaches shortened]")
    when = "" if at_s is None else (f" (blue: trains holding sections at {int(at_s // 3600):02d}:"
                                    f"{int(at_s // 60 % 60):02d}:{int(at_s % 60):02d})")
    ax.set_title(title or "track layout: share of the run each section was held by a train" + when, fontsize=10)
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def platform_gantt_png(g: StationGraph, occ: pd.DataFrame, stops: pd.DataFrame | None, path: Path,
                       title: str = "") -> Path:
    """One row per platform track: light bars while a train's route holds the platform section, dark bars from
    arrival to departure at the platform (a terminating train until the service turning back leaves; red edge:
    departed more than 60 s late), the service named."""
    plats = sorted(g.platforms.values(), key=lambda p: p.id)
    row = {p.section: k for k, p in enumerate(plats)}
    fig, ax = plt.subplots(figsize=(14, 0.6 * len(plats) + 1.6))
    for r in occ.itertuples(index=False):
        sec = str(r.resource).split(":", 1)[1]
        if not str(r.resource).startswith("section:") or sec not in row:
            continue
        b = r.released_s if np.isfinite(r.released_s) else r.locked_s
        ax.barh(row[sec], b - r.locked_s, left=r.locked_s, height=0.7, color="tab:blue", alpha=0.25)
    if stops is not None and len(stops):
        sec_of = {p.id: p.section for p in plats}
        ends: dict[str, list] = {}    # a train terminating at the platform: (arrival, service)
        starts: dict[str, list] = {}  # a train starting from it (turning back): (departure, service, delay)
        bars = []
        for r in stops.itertuples(index=False):
            pid = _platform_id(r.platform)
            if pid not in sec_of:
                continue
            a, d = r.actual_arrival_s, r.actual_departure_s
            if np.isfinite(a) and np.isfinite(d):
                bars.append((pid, a, d, str(r.service_id), r.departure_delay_s))
            elif np.isfinite(a):
                ends.setdefault(pid, []).append((a, str(r.service_id)))
            elif np.isfinite(d):
                starts.setdefault(pid, []).append((d, str(r.service_id), r.departure_delay_s))
        for pid, arr in ends.items():  # a terminating train stands until the next departure from its platform
            deps = sorted(starts.get(pid, []))
            if not deps:  # unscheduled departures (turning back) have no stops rows: the platform's next lock
                sec_rows = occ[occ.resource == f"section:{sec_of[pid]}"]
                deps = sorted((float(x.locked_s), str(x.train_id), np.nan) for x in sec_rows.itertuples(index=False))
            for a, sid in sorted(arr):
                nxt = [x for x in deps if x[0] > a]
                if nxt:
                    deps.remove(nxt[0])
                    bars.append((pid, a, nxt[0][0], f"{sid}/{nxt[0][1]}", nxt[0][2]))
        for pid, a, d, label, delay in bars:
            late = np.isfinite(delay) and delay > 60.0
            ax.barh(row[sec_of[pid]], d - a, left=a, height=0.45, color="tab:blue",
                    edgecolor="tab:red" if late else "none", lw=1.5)
            ax.text(a, row[sec_of[pid]] + 0.45, label, fontsize=6, va="bottom")
    ax.set_yticks(range(len(plats)), [f"platform {p.id}" for p in plats])
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(
        lambda t, _: f"{int(t // 3600):02d}:{int(t // 60 % 60):02d}"))
    ax.set_xlim(max(float(occ.locked_s.min()) - 60.0, 0.0) if len(occ) else 0.0, None)
    ax.set_xlabel("time")
    ax.invert_yaxis()
    ax.set_title(title or "platform occupation: route holds the platform (light), train at the platform (dark)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def station_positions(g: StationGraph, virtual, k: int, chainage_m: np.ndarray) -> np.ndarray:
    """Schematic position [m of drawing, as :func:`layout_png` draws it] of train ``k``'s head at engine chainages
    ``chainage_m`` [m] on the virtual line: its itinerary's section there, and the place along the drawn
    section (clamped to the section where the train is beyond the graph)."""
    xy = schematic_coordinates(g)
    it = virtual.itineraries[k]
    s_m = np.asarray(chainage_m, dtype=float) - float(virtual.offsets_m[k])
    piece = np.asarray(it.piece(s_m))
    off = it.piece_off0_m[piece] + it.piece_sign[piece] * (s_m - it.piece_s0_m[piece])
    sec = [it.steps[j].section for j in range(len(it.steps))]
    a = np.array([xy[x][0] for x in sec])[piece]
    b = np.array([xy[x][1] for x in sec])[piece]
    length = np.array([g.sections[x].length_m for x in sec])[piece]
    return a + (b - a) * np.clip(off / np.maximum(length, 1e-9), 0.0, 1.0)


def time_distance_png(g: StationGraph, virtual, ids: list[str], trains: pd.DataFrame, path: Path) -> Path:
    """Time-distance diagram in the station's own coordinates: every train's head at its schematic position
    (:func:`station_positions`) against the time of day, one colour per itinerary (the signals it runs between),
    the platforms' extent shaded."""
    xy = schematic_coordinates(g)
    by_id = dict(tuple(trains.groupby(trains["train_id"].astype(str), sort=False)))
    names = [f"{it.steps[0].section} - {it.steps[-1].section}" for it in virtual.itineraries]
    kinds = list(dict.fromkeys(names))
    cmap = plt.get_cmap("tab10" if len(kinds) <= 10 else "tab20")
    fig, ax = plt.subplots(figsize=(14, 6))
    for k, tid in enumerate(ids):
        h = by_id.get(str(tid))
        if h is None or not len(h):
            continue
        x = station_positions(g, virtual, k, h["position_m"].to_numpy(dtype=float))
        ax.plot(h["t_s"].to_numpy(dtype=float), x, lw=1.0, color=cmap(kinds.index(names[k]) % cmap.N))
    for j, kind in enumerate(kinds):
        ax.plot([], [], color=cmap(j % cmap.N), label=kind)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False, title="itinerary (sections)",
              title_fontsize=7)
    plats = sorted(g.platforms.values(), key=lambda p: p.id)
    if plats:
        lo = min(xy[p.section][0] for p in plats)
        hi = max(xy[p.section][1] for p in plats)
        ax.axhspan(lo, hi, color="0.9", zorder=0)
        ax.text(1.0, (lo + hi) / 2, " platforms " + ", ".join(p.id for p in plats), transform=ax.get_yaxis_transform(),
                va="center", fontsize=8)
    lo, hi = ax.get_xlim()
    ax.xaxis.set_major_locator(matplotlib.ticker.MultipleLocator(
        next((m for m in (300.0, 600.0, 900.0, 1800.0, 3600.0) if (hi - lo) / m <= 12), 7200.0)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(
        lambda t, _: f"{int(t // 3600):02d}:{int(t // 60 % 60):02d}"))
    ax.set_xlabel("time of day [HH:MM]")
    ax.set_ylabel("schematic position [m, approaches shortened]\n(as in station_layout.png)")
    ax.set_title(f"time-distance in the station, {len(ids)} trains, one colour per itinerary", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def in_station_coordinates(g: StationGraph, virtual, ids: list[str], trains: pd.DataFrame) -> pd.DataFrame:
    """``trains`` with ``position_m`` replaced by each train's schematic position (:func:`station_positions`) and
    one ``track`` for the whole station (its schematic is one drawing)."""
    parts = []
    for k, tid in enumerate(ids):
        h = trains[trains["train_id"].astype(str) == str(tid)]
        if len(h):
            parts.append(h.assign(position_m=station_positions(g, virtual, k, h["position_m"].to_numpy(float)),
                                  track="station"))
    return pd.concat(parts, ignore_index=True) if parts else trains.iloc[0:0]


def voltage_map_png(g: StationGraph, virtual, ids: list[str], trains: pd.DataFrame, limits, path: Path) -> Path:
    """The voltage map of the report (railnet.report.voltage_figures) in the station's schematic positions."""
    from railnet.report.figures import save_png
    from railnet.report.voltage_figures import voltage_map_figure

    fig = voltage_map_figure(in_station_coordinates(g, virtual, ids, trains), limits, clock=True)
    fig.axes[0].set_ylabel("schematic position [km of drawing]\n(as in station_layout.png)")
    fig.axes[0].set_title("Lowest pantograph voltage in the station (schematic positions)")
    return save_png(fig, path, dpi=100)


def figure_writers(g: StationGraph, results, virtual=None) -> list:
    """Writers ``f(directory) -> path`` of the figures of a station run (station_layout.png with the trains at
    the median route-locking time, platform_gantt.png and, given the ``virtual`` line, station_time_distance.png),
    for :meth:`railnet.results.Results.write`."""

    def stops() -> pd.DataFrame | None:
        try:
            return results.stops
        except (AttributeError, KeyError):
            return None

    def layout(d: Path) -> Path:
        occ = results.section_occupancy
        mid = float(np.nanmedian(occ.locked_s.to_numpy())) if len(occ) else None
        return layout_png(g, occ, Path(d) / "station_layout.png", at_s=mid)

    def gantt(d: Path) -> Path:
        return platform_gantt_png(g, results.section_occupancy, stops(), Path(d) / "platform_gantt.png")

    def time_distance(d: Path) -> Path:
        ids = list((results.summary.get("trains") or {}).keys())
        trains = results.trains_subset(["train_id", "t_s", "position_m"])
        return time_distance_png(g, virtual, ids, trains, Path(d) / "station_time_distance.png")

    def voltage_map(d: Path) -> Path:
        from railnet.report.voltage_figures import voltage_limits

        ids = list((results.summary.get("trains") or {}).keys())
        trains = results.trains_subset(["train_id", "t_s", "position_m", "pantograph_voltage_v"])
        return voltage_map_png(g, virtual, ids, trains, voltage_limits(results.summary),
                               Path(d) / "station_voltage_map.png")

    out = [layout, gantt]
    if virtual is not None:
        out.append(time_distance)
        if results.summary.get("supply") == "dc network":
            out.append(voltage_map)
    return out
