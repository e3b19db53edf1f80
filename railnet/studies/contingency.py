"""N-1 contingency: the scenario run with each substation out in turn, against the run with all in service.

Each case is the scenario with one more outage (``outages: [{substation: ID}]`` over the whole run, see
railnet.model.outage), run through :func:`railnet.sweep.run_cases` (cached, resumable, local pool or Dask). Per
case: the lowest pantograph voltage of any train, the train-time below Umin1 (EN 50163, 2000 V on 3 kV DC, from
railnet.analysis.supply_quality), the traction energy the supply could not deliver (curtailed), the substations'
energy and the largest substation peak (the neighbours taking over), and the delays: each train's arrival
against the base run, and for timetabled runs the delay at the last stop against the timetable.
"""

from __future__ import annotations

import math
from dataclasses import replace
from html import escape
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet.errors import InputError, Problem
from railnet.report.html import cell_text
from railnet.sweep import case_function, run_cases, scenario_files

BASE = "none"  # the outage label of the run with every substation in service


@case_function(version="1")
def contingency_case(case: dict[str, Any]) -> dict[str, Any]:
    """One run of ``case["scenario"]`` with substation ``case["outage"]`` out for the whole run (None: the base);
    ``case["dt_s"]`` overrides the step [s] when not None. Returns the figures of :func:`run_figures`."""
    from railnet import load_scenario, simulate
    from railnet.model.outage import Outage

    scn = load_scenario(case["scenario"])
    if case.get("outage") is not None:
        spec = scn.spec.model_copy(update={"outages": [*scn.spec.outages, Outage(substation=case["outage"])]})
        scn = replace(scn, spec=spec)
    res = simulate(scn, dt_s=case.get("dt_s"), adequacy=False)
    return run_figures(res)


def run_figures(res: Any) -> dict[str, Any]:
    """The contingency figures of one run (``railnet.results.Results``): voltages [V], times [s], energies [kWh],
    powers [W], and per train its arrival [s] (None: did not arrive)."""
    s = res.summary
    q = s.get("supply_quality") or {}
    trains_q = q.get("trains", {})
    subs_q = q.get("substations", {})
    peaks = {k: v.get("peak_power_w") or 0.0 for k, v in subs_q.items()}
    worst = max(peaks, key=lambda k: peaks[k]) if peaks else None
    stop_delay = None
    if "stops" in res.table_names:
        st = res.table("stops")
        last = st.groupby("service_id", sort=False).tail(1) if len(st) else st
        d = last["delay_s"].to_numpy(dtype=float) if len(last) else np.zeros(0)
        stop_delay = float(np.nanmax(d)) if np.isfinite(d).any() else None
    e = s["energy_kwh"]
    return {
        "min_pantograph_voltage_v": s.get("min_pantograph_voltage_v"),
        "time_below_umin1_s": float(sum(t.get("time_below_umin1_s") or 0.0 for t in trains_q.values())),
        "umin1_v": q.get("umin1_v"),
        "u_mean_useful_v": (q.get("zone") or {}).get("u_mean_useful_v"),
        "curtailed_kwh": float(e.get("curtailed", 0.0)),
        "substations_kwh": float(e["substations"]),
        "line_losses_kwh": float(e["line_losses"]),
        "substation_losses_kwh": float(e["substation_losses"]),
        "max_substation_peak_w": peaks[worst] if worst else None,
        "max_peak_substation": worst,
        "arrival_s": {k: v["arrival_s"] for k, v in s["trains"].items()},
        "stalled_trains": len(s.get("stalled_trains", [])),
        "last_stop_delay_max_s": stop_delay,
    }


def substation_list(scenario: str | Path) -> list[tuple[str, float]]:
    """(id, km) of every substation of the scenario's line, in line order; InputError without a DC network."""
    from railnet import load_scenario

    scn = load_scenario(scenario)
    el = scn.topology.line.electrical
    if el is None or scn.spec.power.supply != "auto":
        raise InputError(Problem(str(scenario), "topology", "a contingency study needs a DC network: the line has "
                                                            "no electrical part or the scenario's supply is ideal"))
    return sorted(((s.id, float(s.km)) for s in el.substations), key=lambda x: x[1])


def contingency_study(scenario: str | Path, *, workers: int | None = 1, scheduler: str | None = None,
                      dask_local: bool = False, cache_dir: str | Path | None = None, dt_s: float | None = None,
                      progress: bool = True) -> pd.DataFrame:
    """One row for the base run (``outage`` = "none") and one per substation out, in line order.

    Columns: ``outage, km, min_pantograph_voltage_v, min_voltage_change_v, time_below_umin1_s, u_mean_useful_v,
    curtailed_kwh, substations_kwh, line_losses_kwh, substation_losses_kwh, max_substation_peak_mw,
    max_peak_substation, max_delay_s, total_delay_s, trains_not_arrived, stalled_trains, last_stop_delay_max_s``.
    Delays are arrival times against the base run [s] (a train that arrives in the base run but not with the
    outage counts in ``trains_not_arrived``, not in the delays)."""
    if dt_s is not None and not (math.isfinite(dt_s) and 0 < dt_s <= 10):
        raise InputError(Problem("--dt", "", f"must be in (0, 10] s, got {dt_s}"))
    subs = substation_list(scenario)
    files = scenario_files(scenario)
    labels: list[tuple[str, float | None]] = [(BASE, None), *subs]
    cases = [{"scenario": str(scenario), "outage": None if sid == BASE else sid, "dt_s": dt_s, "files": files}
             for sid, _ in labels]
    results = run_cases(contingency_case, cases, workers=workers, scheduler=scheduler, dask_local=dask_local,
                        cache_dir=cache_dir, progress=progress, description="contingency cases")
    base = results[0]
    rows = []
    for (sid, km), r in zip(labels, results, strict=True):
        delays, missing = [], 0
        for tid, t0 in base["arrival_s"].items():
            t1 = r["arrival_s"].get(tid)
            if t0 is None:
                continue
            if t1 is None:
                missing += 1
            else:
                delays.append(t1 - t0)
        vmin, vmin0 = r["min_pantograph_voltage_v"], base["min_pantograph_voltage_v"]
        peak = r["max_substation_peak_w"]
        rows.append({
            "outage": sid, "km": km, "min_pantograph_voltage_v": vmin,
            "min_voltage_change_v": None if vmin is None or vmin0 is None else vmin - vmin0,
            "time_below_umin1_s": r["time_below_umin1_s"], "u_mean_useful_v": r["u_mean_useful_v"],
            "curtailed_kwh": r["curtailed_kwh"], "substations_kwh": r["substations_kwh"],
            "line_losses_kwh": r["line_losses_kwh"], "substation_losses_kwh": r["substation_losses_kwh"],
            "max_substation_peak_mw": None if peak is None else peak / 1e6,
            "max_peak_substation": r["max_peak_substation"],
            "max_delay_s": max(delays) if delays else None, "total_delay_s": float(sum(delays)),
            "trains_not_arrived": missing, "stalled_trains": r["stalled_trains"],
            "last_stop_delay_max_s": r["last_stop_delay_max_s"],
        })
    return pd.DataFrame(rows)


def summary_lines(df: pd.DataFrame, umin1_v: float) -> list[str]:
    """Plain-text findings: the worst outage by minimum voltage, and every outage with time below Umin1."""
    out = df[df["outage"] != BASE]
    base = df[df["outage"] == BASE].iloc[0]
    lines = [f"base (all substations in service): lowest pantograph voltage {base['min_pantograph_voltage_v']:.0f} V, "
             f"{base['time_below_umin1_s']:.0f} train-s below Umin1 ({umin1_v:.0f} V), curtailed "
             f"{base['curtailed_kwh']:.1f} kWh"]
    if len(out):
        w = out.sort_values("min_pantograph_voltage_v", kind="stable").iloc[0]
        lines.append(f"worst single outage: {w['outage']} (km {w['km']:.1f}): lowest voltage "
                     f"{w['min_pantograph_voltage_v']:.0f} V ({w['min_voltage_change_v']:+.0f} V), "
                     f"{w['time_below_umin1_s']:.0f} train-s below Umin1, curtailed {w['curtailed_kwh']:.1f} kWh, "
                     f"largest delay {0.0 if pd.isna(w['max_delay_s']) else w['max_delay_s']:.0f} s")
        bad = out[out["time_below_umin1_s"] > 0]
        lines.append(f"{len(bad)} of {len(out)} outages take a train below Umin1" +
                     (": " + ", ".join(bad["outage"]) if len(bad) else ""))
    return lines


def figure_png(df: pd.DataFrame, path: Path, umin1_v: float, umin2_v: float | None = None) -> Path:
    """Per outage: lowest pantograph voltage (bars, with Umin1 and the base run as lines), the traction energy
    curtailed [kWh] (the base run's as a line), and the train-time below Umin1 and largest delay [s]."""
    from railnet.report.figures import pyplot, save_png

    out = df[df["outage"] != BASE]
    base = df[df["outage"] == BASE].iloc[0]
    with pyplot() as plt:
        fig, (a1, a3, a2) = plt.subplots(3, 1, figsize=(10.0, 8.4), sharex=True)
        x = np.arange(len(out))
        a1.bar(x, out["min_pantograph_voltage_v"].to_numpy(dtype=float), color="tab:blue")
        a1.axhline(float(base["min_pantograph_voltage_v"]), color="tab:green", lw=1, label="all in service")
        a1.axhline(umin1_v, color="tab:red", lw=1, ls="--", label=f"Umin1 {umin1_v:.0f} V")
        if umin2_v is not None:
            a1.axhline(umin2_v, color="tab:red", lw=1, ls=":", label=f"Umin2 {umin2_v:.0f} V")
        lo = min(float(np.nanmin(out["min_pantograph_voltage_v"].to_numpy(dtype=float))) if len(out) else umin1_v,
                 umin1_v)
        a1.set_ylim(max(lo - 200.0, 0.0), float(base["min_pantograph_voltage_v"]) + 200.0)
        a1.set_ylabel("lowest pantograph\nvoltage [V]")
        a1.set_title("N-1: each substation out in turn", fontsize=11)
        a1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        cur = out["curtailed_kwh"].fillna(0.0).to_numpy(dtype=float)
        a3.bar(x, cur, color="tab:orange", label="traction curtailed")
        a3.axhline(float(base.get("curtailed_kwh") or 0.0), color="tab:green", lw=1, label="all in service")
        a3.set_ylim(0.0, max(1.0, float(np.max(cur, initial=0.0))) * 1.15)
        a3.set_ylabel("traction curtailed\n[kWh]")
        for xi, v in zip(x, cur, strict=True):
            if v >= 0.05:
                a3.text(xi, v, f"{v:,.0f}" if v >= 10 else f"{v:.1f}", ha="center", va="bottom", fontsize=7)
        a3.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        below = out["time_below_umin1_s"].to_numpy(dtype=float)
        late = np.clip(out["max_delay_s"].fillna(0.0).to_numpy(dtype=float), 0.0, None)  # earlier: 0
        a2.bar(x - 0.2, below, 0.4, label="train-time below Umin1 [s]")
        a2.bar(x + 0.2, late, 0.4, label="largest delay [s]")
        a2.set_ylim(0.0, max(1.0, float(np.max(below, initial=0.0)), float(np.max(late, initial=0.0))) * 1.1)
        a2.set_xticks(x, [f"{o}\n{k:.0f} km" for o, k in zip(out["outage"], out["km"], strict=True)],
                      fontsize=8 if len(out) <= 20 else 7)
        a2.set_ylabel("time [s]")
        a2.set_xlabel("substation out of service")
        a2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        return save_png(fig, path)


#: the HTML table's columns and their headers (units in brackets)
REPORT_COLUMNS = {"outage": "substation out", "km": "km", "min_pantograph_voltage_v": "lowest pantograph voltage [V]",
                  "min_voltage_change_v": "change against all in service [V]",
                  "time_below_umin1_s": "train-time below Umin1 [s]", "u_mean_useful_v": "mean useful voltage [V]",
                  "curtailed_kwh": "traction curtailed [kWh]", "max_substation_peak_mw": "largest substation peak [MW]",
                  "max_peak_substation": "at substation", "max_delay_s": "largest delay [s]",
                  "trains_not_arrived": "trains not arrived",
                  "last_stop_delay_max_s": "largest delay at the last stop [s]"}


def report_html(df: pd.DataFrame, path: Path, scenario: str, lines: list[str], figure: str) -> Path:
    """A one-page HTML report: findings, the figure and the table of every case."""
    from railnet.io.writers import atomic_write

    cols = [c for c in REPORT_COLUMNS if c in df.columns]
    head = "".join(f"<th>{escape(REPORT_COLUMNS[c])}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{escape(cell_text(r[c]))}</td>" for c in cols) + "</tr>"
                   for _, r in df.iterrows())
    html = (f"<!doctype html><html><head><meta charset='utf-8'><title>N-1 contingency</title><style>"
            "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em}img{max-width:100%}"
            "table{border-collapse:collapse;font-size:12px;max-width:100%}th{background:#f0f0f0;"
            "vertical-align:bottom}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}</style></head><body>"
            f"<h1>N-1 contingency: {escape(scenario)}</h1><ul>"
            + "".join(f"<li>{escape(x)}</li>" for x in lines) +
            f"</ul><img src='{escape(figure)}' alt='contingency figure'><table><tr>{head}</tr>{body}</table>"
            "<p>Each substation is taken out for the whole run (rectifier open both ways; busbar, feeders and "
            "any storage at it stay connected). Delays: arrival against the run with every substation in "
            "service.</p></body></html>")
    atomic_write(path, lambda p: p.write_text(html))
    return path
