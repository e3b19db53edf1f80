"""Report of a timetable optimisation: convergence, saving against the base, punctuality cost, the
braking/accelerating pairs (PNG figures and one HTML page)."""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet.io.writers import atomic_write
from railnet.model.timetable import format_clock
from railnet.report.figures import pyplot, save_png


def _convergence(ev: pd.DataFrame) -> Any:
    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(7, 3.2))
        ok = ev[ev["feasible"]]
        ax.plot(ok["evaluation"], ok["objective_kwh"], "o", color="0.5", ms=4, label="candidate")
        ax.plot(ev["evaluation"], ev["best_so_far_kwh"], "-", color="C3", label="best so far")
        rej = ev[~ev["feasible"] & ev["substations_net_kwh"].notna()]
        if len(rej):
            ax.plot(rej["evaluation"], rej["substations_net_kwh"], "x", color="C0",
                    label="rejected after simulation (late, stalled)")
        ax.set_xlabel("evaluation")
        ax.set_ylabel("objective [kWh]")
        ax.set_title("Convergence: substation energy net of storage (+ punctuality penalty)")
        ax.legend(loc="best")
        return fig


def _saving(summ: dict[str, Any], services: pd.DataFrame) -> Any:
    b, o = summ["energy_kwh"]["base"], summ["energy_kwh"]["optimised"]
    keys = [("substations_net_kwh", "substations\n(net of storage)"), ("regen_to_line_kwh", "regenerated\nto line"),
            ("rheostat_kwh", "rheostats"), ("line_losses_kwh", "line\nlosses")]
    with pyplot() as plt:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4), gridspec_kw={"width_ratios": [3, 2]})
        x = np.arange(len(keys))
        a1.bar(x - 0.2, [b[k] for k, _ in keys], 0.4, label="base", color="0.6")
        a1.bar(x + 0.2, [o[k] for k, _ in keys], 0.4, label="optimised", color="C2")
        a1.set_xticks(x, [n for _, n in keys])
        a1.set_ylabel("kWh")
        s = summ["saving"]
        a1.set_title(f"Saving {s['substations_net_kwh']:,.1f} kWh ({s['substations_net_pct'] or 0:.2f} %) "
                     "net of storage")
        a1.legend()
        late = services["lateness_vs_base_s"].to_numpy(dtype=float) / 60.0
        a2.bar(np.arange(len(late)), late, color="C1")
        a2.set_xlabel("service (timetable order)")
        a2.set_ylabel("lateness vs base [min]")
        a2.set_title(f"Punctuality cost: {summ['punctuality_cost']['lateness_vs_base_min']:,.1f} min in all")
        return fig


def _pairs(base: pd.DataFrame, opt: pd.DataFrame) -> Any:
    from matplotlib.ticker import FuncFormatter

    clock = FuncFormatter(lambda x, _pos: format_clock(max(x, 0.0))[:5])
    with pyplot() as plt:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.6))
        for df, colour, label, marker in ((base, "0.5", "base", "o"), (opt, "C2", "optimised", "x")):
            if not len(df):
                continue
            t = (df["t_start_s"].to_numpy(float) + df["t_end_s"].to_numpy(float)) / 2.0
            a1.scatter(t, df["at_km"], s=14, color=colour, marker=marker, alpha=0.7,
                       label=f"{label}: {len(df)} pairs")
            order = np.argsort(t)
            a2.plot(t[order], np.cumsum(df["exchanged_kwh"].to_numpy(float)[order]), color=colour,
                    label=f"{label}: {df['exchanged_kwh'].sum():,.1f} kWh")
        for ax in (a1, a2):
            ax.xaxis.set_major_formatter(clock)
            ax.set_xlabel("time")
            ax.legend(loc="best")
        a1.set_ylabel("braking train at [km]")
        a1.set_title("Braking/accelerating pairs")
        a2.set_ylabel("kWh")
        a2.set_title("Regenerated energy a nearby accelerating train could take (cumulative)")
        return fig


def _table(df: pd.DataFrame, max_rows: int = 60) -> str:
    return df.head(max_rows).to_html(index=False, float_format=lambda x: f"{x:,.2f}", border=0, escape=True)


def write_report(summ: dict[str, Any], ev: pd.DataFrame, sv: pd.DataFrame, pb: pd.DataFrame, po: pd.DataFrame,
                 out_dir: Path) -> list[Path]:
    """report.html with convergence.png, saving.png, pairs.png from the summary and the tables of
    :mod:`railnet.optimise.timetable_output` (evaluations, services, base and optimised pairs)."""
    files = [save_png(_convergence(ev), out_dir / "convergence.png"),
             save_png(_saving(summ, sv), out_dir / "saving.png"),
             save_png(_pairs(pb, po), out_dir / "pairs.png")]
    s, pc, e = summ["saving"], summ["punctuality_cost"], summ["evaluations"]
    eb, eo = summ["energy_kwh"]["base"], summ["energy_kwh"]["optimised"]
    top = po.sort_values("exchanged_kwh", ascending=False) if len(po) else po
    esc = html.escape
    body = f"""<!doctype html><html><head><meta charset="utf-8"><title>Timetable optimisation</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}} table{{border-collapse:collapse;font-size:12px}}
td,th{{padding:2px 6px;border-bottom:1px solid #ddd;text-align:right}}</style></head><body>
<h1>Timetable optimisation: {esc(Path(summ['scenario']).name)}</h1>
<p><b>Saving: {s['substations_net_kwh']:,.1f} kWh ({s['substations_net_pct'] or 0:.2f} %)</b> of substation energy net
of storage ({eb['substations_net_kwh']:,.1f} &rarr; {eo['substations_net_kwh']:,.1f} kWh);
<b>punctuality cost: {pc['lateness_vs_base_min']:,.1f} min</b> of lateness against the base timetable over all
scheduled arrivals ({pc['lateness_per_service_min']:,.2f} min per service; the base itself:
{pc['base_lateness_vs_base_min']:,.1f} min).</p>
<p>Variables: {esc(', '.join(summ['variables']))} per {esc(summ['per'])} ({summ['decision_variables']} in all);
method {esc(summ['method'])}, seed {summ['seed']}; {e['simulated']} simulations ({e['rejected']} candidates rejected by
the headway repair), {e['search_wall_s']:,.0f} s. Minimum headways: {esc(str(summ['min_headway_s']))} s
({esc('; '.join(f'{k}: {v}' for k, v in summ['headway_from'].items()))}). Every headway and bound holds in the
optimised timetable (checked).</p>
<h2>Convergence</h2><img src="convergence.png">
<h2>Saving and punctuality cost</h2><img src="saving.png">
<table><tr><th></th><th>base</th><th>optimised</th></tr>
{''.join(f"<tr><td>{esc(k)}</td><td>{eb[k]:,.1f}</td><td>{eo[k]:,.1f}</td></tr>" for k in eb)}</table>
<h2>Braking/accelerating pairs</h2><p>{esc(summ['pairs']['definition'])}. Base: {summ['pairs']['base']['episodes']}
pairs, {summ['pairs']['base']['exchanged_kwh']:,.1f} kWh; optimised: {summ['pairs']['optimised']['episodes']} pairs,
{summ['pairs']['optimised']['exchanged_kwh']:,.1f} kWh.</p><img src="pairs.png">
<h3>Largest pairs in the optimised timetable</h3>{_table(top, 25)}
<h2>Services</h2>{_table(sv)}
<p>Files: {esc(', '.join(str(v) for v in summ['files'].values()))}, summary.json.</p></body></html>"""
    path = out_dir / "report.html"
    atomic_write(path, lambda p: p.write_text(body, encoding="utf-8"))
    return [*files, path]
