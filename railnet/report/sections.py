"""The report's result sections as HTML: timetable results (punctuality, delays per stop, the stops table) and
supply quality (EN 50388-1 mean useful voltage per zone and train, EN 50163 durations outside Umin1/Umax1,
the substations' loading over sliding windows). The first two return (summary part, long tables for the end of
the report)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from railnet.engine.stops import EARLY_S  # one definition of an early arrival, as punctuality counts it
from railnet.report.htmlparts import LONG_TABLE_ROWS, clock, collapsed, esc, html_table, note, num


def minutes(x_s: float, digits: int = 2) -> str:
    """A delay [s] as signed minutes with ``digits`` decimals ("+0.00", never "-0.00"); "-" when not finite."""
    if x_s is None or not np.isfinite(x_s):
        return "-"
    v = round(float(x_s) / 60.0, digits)
    return f"{v + 0.0:+.{digits}f}"


def punctuality_rows(stops: pd.DataFrame) -> list[tuple[str, str]]:
    """(figure, value) rows of the arrivals' punctuality from the stops table: arrivals reached, shares within 1,
    3 and 5 min (early counts as on time), early arrivals, mean and largest delay, earliest arrival."""
    arr = stops[stops["scheduled_arrival_s"].notna()]
    d = arr["delay_s"].to_numpy(dtype=float)
    d = d[np.isfinite(d)]
    rows = [("scheduled arrivals", f"{len(arr):,d}"), ("arrivals made", f"{len(d):,d}")]
    if len(d):
        for m in (1, 3, 5):
            rows.append((f"within {m} min of schedule (or early)", f"{100.0 * np.mean(d <= 60.0 * m):.1f} %"))
        early = d <= -EARLY_S
        rows += [(f"early (at least {EARLY_S:.0f} s before schedule)",
                  f"{int(early.sum()):,d} ({100.0 * early.mean():.1f} %)"),
                 ("mean delay (early negative)", f"{minutes(d.mean())} min"),
                 ("largest delay", f"{minutes(d.max())} min"),
                 ("earliest arrival", f"{minutes(d.min())} min")]
    return rows


def per_stop_rows(stops: pd.DataFrame) -> list[list[str]]:
    """Per stop (in order of first appearance): arrivals scheduled and made, mean and largest arrival delay
    [min], share within 3 min [%], early arrivals; departures' mean delay [min]."""
    out = []
    for name, g in stops.groupby("stop", sort=False):
        a = g[g["scheduled_arrival_s"].notna()]
        d = a["delay_s"].to_numpy(dtype=float)
        d = d[np.isfinite(d)]
        dd = g["departure_delay_s"].to_numpy(dtype=float)
        dd = dd[np.isfinite(dd)]
        out.append([esc(name), f"{len(a):,d}", f"{len(d):,d}",
                    minutes(d.mean()) if len(d) else "-", minutes(d.max()) if len(d) else "-",
                    num(100.0 * np.mean(d <= 180.0), ".1f") if len(d) else "-",
                    f"{int((d <= -EARLY_S).sum()):,d}" if len(d) else "-",
                    minutes(dd.mean()) if len(dd) else "-"])
    return out


def stops_table_html(stops: pd.DataFrame) -> str:
    """Every scheduled stop: service, stop, platform, scheduled and actual times [HH:MM:SS], delays [min]."""
    rows = [[esc(r.service_id), esc(r.stop), esc("" if r.platform is None or r.platform != r.platform
                                                 else r.platform),
             clock(r.scheduled_arrival_s), clock(r.actual_arrival_s), minutes(r.delay_s, 1)
             if np.isfinite(r.scheduled_arrival_s) else "-",
             clock(r.scheduled_departure_s), clock(r.actual_departure_s), minutes(r.departure_delay_s, 1)]
            for r in stops.itertuples(index=False)]
    return html_table(["service", "stop", "platform", "scheduled arrival", "actual arrival", "arrival delay [min]",
                       "scheduled departure", "actual departure", "departure delay [min]"], rows, "stops")


def timetable_section(stops: pd.DataFrame) -> tuple[str, list[str]]:
    """The timetable results (punctuality, delays per stop) and, for the end, the stops table."""
    if stops.empty:
        return "", []
    part = ["<h2>Timetable results</h2>",
            html_table(["arrivals", ""], [[esc(a), esc(b)] for a, b in punctuality_rows(stops)], "punctuality"),
            html_table(["stop", "arrivals scheduled", "made", "mean delay [min]", "largest delay [min]",
                        "within 3 min [%]", "early", "mean departure delay [min]"], per_stop_rows(stops), "perstop"),
            note("Delay = actual - scheduled time (negative: early); a service's origin has a departure only. "
                 "The figure 'Delays' below shows every arrival; the table of every stop is at the end.")]
    n = len(stops)
    long = [collapsed(f"Every scheduled stop ({n} rows)", stops_table_html(stops), open_=n <= LONG_TABLE_ROWS)]
    return "\n".join(part), long


def _worst(items: dict[str, dict[str, Any]], key: str, lowest: bool) -> tuple[str, float] | None:
    vals = [(k, float(v[key])) for k, v in items.items() if v.get(key) is not None]
    if not vals:
        return None
    return (min if lowest else max)(vals, key=lambda kv: kv[1])


def supply_section(summary: dict[str, Any]) -> tuple[str, list[str]]:
    """Supply quality: the zone's and the worst train's EN 50388-1 mean useful voltage, EN 50163 durations
    outside Umin1/Umax1, the substations' loading; the per-train table for the end."""
    sq = summary.get("supply_quality") or {}
    if not sq:
        return "", []
    tr: dict[str, dict[str, Any]] = sq.get("trains") or {}
    u1, ux = sq.get("umin1_v"), sq.get("umax1_v")
    zone = sq.get("zone") or {}
    rows = [["zone mean useful voltage (EN 50388-1)", f"{num(zone.get('u_mean_useful_v'), ',.0f')} V",
             f"over {num(zone.get('traction_s'), ',.0f')} s of train traction"]]
    w = _worst(tr, "u_mean_useful_v", lowest=True)
    if w:
        rows.append(["lowest train mean useful voltage", f"{w[1]:,.0f} V", esc(w[0])])
    below = {k: float(v.get("time_below_umin1_s") or 0.0) for k, v in tr.items()}
    above = {k: float(v.get("time_above_umax1_s") or 0.0) for k, v in tr.items()}
    n_below = sum(1 for x in below.values() if x > 0)
    rows.append([f"time below Umin1 = {num(u1, ',.0f')} V (EN 50163)", f"{sum(below.values()):,.0f} s",
                 f"{n_below} of {len(tr)} trains"])
    rows.append([f"time above Umax1 = {num(ux, ',.0f')} V (EN 50163)", f"{sum(above.values()):,.0f} s",
                 f"{sum(1 for x in above.values() if x > 0)} of {len(tr)} trains"])
    w = _worst(tr, "longest_above_umax1_s", lowest=False)
    if w and w[1] > 0:
        rows.append(["longest stretch above Umax1", f"{w[1]:,.0f} s", esc(w[0])])
    w = _worst(tr, "min_pantograph_voltage_v", lowest=True)
    if w:
        rows.append(["lowest pantograph voltage", f"{w[1]:,.0f} V", esc(w[0])])
    part = ["<h2>Supply quality</h2>", html_table(["figure", "value", "where"], rows, "supply"),
            note("Mean useful voltage: mean pantograph voltage of the trains while drawing traction power "
                 "(docs/power.md). EN 50163 bounds the time above Umax1; the figures 'Voltage map' and "
                 "'Pantograph voltage' below show where and when.")]
    trows = [[esc(k), num(v.get("u_mean_useful_v"), ",.0f"), num(v.get("traction_s"), ",.0f"),
              num(v.get("time_below_umin1_s"), ",.0f"), num(v.get("time_above_umax1_s"), ",.0f"),
              num(v.get("longest_above_umax1_s"), ",.0f"), num(v.get("min_pantograph_voltage_v"), ",.0f"),
              num(v.get("max_pantograph_voltage_v"), ",.0f"), num(v.get("max_pantograph_current_a"), ",.0f"),
              num(v.get("max_regen_current_a"), ",.0f")] for k, v in tr.items()]
    table = html_table(["train", "mean useful voltage [V]", "traction [s]", "below Umin1 [s]", "above Umax1 [s]",
                        "longest above Umax1 [s]", "lowest [V]", "highest [V]", "largest current drawn [A]",
                        "largest current returned [A]"], trows, "supplytrains")
    long = [collapsed(f"Supply quality per train ({len(trows)} trains)", table, open_=len(trows) <= LONG_TABLE_ROWS)]
    return "\n".join(part), long


def loading_columns(summary: dict[str, Any]) -> tuple[list[str], dict[str, list[str]], bool]:
    """The substations' loading (summary.json supply_quality): headers of the largest mean busbar power per sliding
    window [MW], the cells per substation id, and whether a window was longer than the run (cells marked *)."""
    subs = (summary.get("supply_quality") or {}).get("substations") or {}
    if not subs:
        return [], {}, False
    names = list((next(iter(subs.values())).get("windows") or {}).keys())
    cells: dict[str, list[str]] = {}
    truncated = False
    for sid, f in subs.items():
        win = f.get("windows") or {}
        row = []
        for n in names:
            w = win.get(n) or {}
            truncated |= bool(w.get("truncated"))
            row.append(num((w.get("max_mean_power_w") or 0.0) / 1e6, ",.2f") + (" *" if w.get("truncated") else ""))
        cells[str(sid)] = row
    return [f"largest {n} mean power [MW]" for n in names], cells, truncated
