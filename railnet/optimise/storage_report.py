"""Output of ``railnet optimise storage``: tables (CSV), storage.json, storage.png and storage.html."""

from __future__ import annotations

import math
from html import escape
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet.io.writers import atomic_write, write_json, write_table
from railnet.optimise.storage import Outcome, PlacementProblem
from railnet.report.html import cell_text

CONFIG_COLUMNS = ["configuration", "devices", "investment_eur", "saving_kwh_per_run", "saving_pct",
                  "yearly_saving_mwh", "lifetime_saving_mwh", "replacement_cost_eur", "residual_value_eur", "npv_eur",
                  "kwh_per_eur", "substations_net_kwh", "stored_change_kwh", "rheostat_kwh",
                  "min_pantograph_voltage_v", "max_pantograph_voltage_v", "non_converged_steps"]


def configurations_table(out: Outcome) -> pd.DataFrame:
    """Every simulated configuration, best value first."""
    rows = []
    for r in out.evaluated:
        run = r["run"]
        rows.append({"configuration": r["label"], "devices": len(r["config"]), **{k: r[k] for k in (
            "investment_eur", "saving_kwh_per_run", "saving_pct", "yearly_saving_mwh", "lifetime_saving_mwh",
            "replacement_cost_eur", "residual_value_eur", "npv_eur", "kwh_per_eur")},
            "substations_net_kwh": run["substations_net_kwh"], "stored_change_kwh": run["stored_change_kwh"],
            "rheostat_kwh": run["rheostat_kwh"], "min_pantograph_voltage_v": run["min_pantograph_voltage_v"],
            "max_pantograph_voltage_v": run["max_pantograph_voltage_v"],
            "non_converged_steps": run["non_converged_steps"], "_value": r["value"]})
    df = pd.DataFrame(rows).sort_values(["_value", "devices"], ascending=[False, True], kind="stable")
    return df[CONFIG_COLUMNS].reset_index(drop=True)


def marginal_table(out: Outcome) -> pd.DataFrame:
    cols = ["step", "added", "site", "kind", "energy_kwh", "power_mw", "investment_eur", "marginal_saving_kwh_per_run",
            "saving_kwh_per_run", "marginal_npv_eur", "npv_eur", "marginal_kwh_per_eur", "lifetime_saving_mwh",
            "candidates_evaluated", "configuration"]
    return pd.DataFrame([{k: r[k] for k in cols} for r in out.marginal], columns=cols)


def singles_table(p: PlacementProblem, out: Outcome) -> pd.DataFrame:
    """Each option alone at each site (where simulated): the saving per run and the NPV."""
    rows = [{"site": p.sites[r["config"][0][0]].label, "option": p.options[r["config"][0][1]].label,
             "saving_kwh_per_run": r["saving_kwh_per_run"], "npv_eur": r["npv_eur"]}
            for r in out.evaluated if len(r["config"]) == 1]
    return pd.DataFrame(rows, columns=["site", "option", "saving_kwh_per_run", "npv_eur"])


def figure_png(p: PlacementProblem, out: Outcome, path: Path) -> Path:
    """Top: each option alone at each site (saving per run). Bottom: the marginal value of each added device."""
    from railnet.report.figures import pyplot, save_png

    singles = singles_table(p, out)
    mt = marginal_table(out)
    import textwrap

    with pyplot() as plt:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(10.0, 8.0))
        labels = [s.label for s in p.sites]
        x = np.arange(len(labels))
        opts = list(dict.fromkeys(singles["option"]))
        w = 0.8 / max(1, len(opts))
        for k, o in enumerate(opts):
            g = singles[singles["option"] == o].set_index("site").reindex(labels)
            a1.bar(x + (k - (len(opts) - 1) / 2) * w, g["saving_kwh_per_run"].to_numpy(dtype=float), w, label=o)
        many = len(labels) > 8
        a1.set_xticks(x, labels, fontsize=8, rotation=45 if many else 0, ha="right" if many else "center")
        a1.axhline(0.0, color="0.5", lw=0.8)
        a1.set_ylabel("saving per run, net of storage [kWh]")
        a1.set_title("one device alone at each site", fontsize=10)
        if opts:
            a1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        if len(mt):
            xs = mt["step"].to_numpy()
            a2.bar(xs, mt["marginal_saving_kwh_per_run"].to_numpy(dtype=float), color="tab:blue",
                   label="marginal saving [kWh per run]")
            width = max(10, int(90 / max(len(xs), 1)))  # the labels share the axis' width without touching
            a2.set_xticks(xs, ["\n".join(textwrap.wrap(f"{s}: {a}", width)) for s, a in
                               zip(mt["step"], mt["added"], strict=True)], fontsize=8)
            b = a2.twinx()
            b.plot(xs, mt["marginal_npv_eur"].to_numpy(dtype=float) / 1e3, "o-", color="tab:red",
                   label="marginal NPV [kEUR]")
            b.axhline(0.0, color="tab:red", lw=0.6, ls=":")
            b.set_ylabel("marginal NPV [kEUR]")
            b.grid(False)
            b.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.08, 0.85), frameon=False)
        a2.set_ylabel("marginal saving [kWh per run]")
        a2.set_title("greedy with re-evaluation: what each added device brings", fontsize=10)
        a2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.08, 1.0), frameon=False)
        return save_png(fig, path)


def findings(p: PlacementProblem, out: Outcome) -> list[str]:
    b, base = out.best, out.base
    lines = [f"without added devices: substations {base['run']['substations_net_kwh']:,.1f} kWh net of storage "
             f"per run; {len(out.evaluated)} configurations simulated ({out.method})",
             f"best: {b['label']}: saves {b['saving_kwh_per_run']:,.1f} kWh per run "
             f"({(b['saving_pct'] or 0.0):.2f} %), {b['yearly_saving_mwh']:,.1f} MWh a year, investment "
             f"{b['investment_eur']:,.0f} EUR, NPV {b['npv_eur']:,.0f} EUR over {p.econ.horizon_years} years"]
    most = max(out.evaluated, key=lambda r: (r["saving_kwh_per_run"], -r["investment_eur"]))
    if most["config"] and most["config"] != b["config"]:
        lines.append(f"most energy saved of the simulated configurations: {most['label']}: "
                     f"{most['saving_kwh_per_run']:,.1f} kWh per run, investment {most['investment_eur']:,.0f} EUR, "
                     f"NPV {most['npv_eur']:,.0f} EUR")
    bad = [r["label"] for r in out.evaluated if r["run"]["non_converged_steps"]]
    if bad:
        lines.append(f"WARNING: {len(bad)} configurations had network solves that did not converge "
                     f"(non_converged_steps in storage_configurations.csv): {', '.join(bad[:3])}")
    if out.milp:
        m = out.milp
        lines.append(f"MILP on single-device values: {m['configuration']} (predicted {m['predicted_value']:,.0f}, "
                     f"simulated together {m['simulated_value']:,.0f})")
    for r in out.marginal:
        lines.append(f"device {r['step']}: {r['added']}: +{r['marginal_saving_kwh_per_run']:,.1f} kWh per run, "
                     f"marginal NPV {r['marginal_npv_eur']:+,.0f} EUR")
    return lines + robust_lines(p, out)


def robust_lines(p: PlacementProblem, out: Outcome) -> list[str]:
    """Deterministic against robust answer, side by side (robust runs only)."""
    if p.robust is None or out.deterministic_best is None:
        return []
    rb, db = out.best, out.deterministic_best

    def both(r: dict) -> str:
        return (f"{r['label']}: deterministic saving {r.get('deterministic_saving_kwh_per_run', 0.0):,.1f} kWh, "
                f"with delays {p.robust.objective_text} {r.get('robust_saving_kwh_per_run', 0.0):,.1f} kWh "
                f"(P5 {r.get('delayed_saving_p5_kwh', 0.0):,.1f}, P95 {r.get('delayed_saving_p95_kwh', 0.0):,.1f})")
    return [f"robust ({p.robust.runs} runs with delays, seed {p.robust.seed}, common random numbers, objective "
            f"{p.robust.objective_text}): " + both(rb),
            "deterministic answer: " + both(db) + ("" if db["config"] != rb["config"] else " (the same)")]


def robust_doc(p: PlacementProblem, out: Outcome) -> dict[str, Any] | None:
    """storage.json's ``robust`` part: the deterministic and the robust answer with both their figures."""
    if p.robust is None or out.deterministic_best is None:
        return None
    keys = ("label", "investment_eur", "npv_eur", "deterministic_saving_kwh_per_run", "robust_saving_kwh_per_run",
            "delayed_saving_mean_kwh", "delayed_saving_p5_kwh", "delayed_saving_p50_kwh", "delayed_saving_p95_kwh")
    return {"runs": p.robust.runs, "seed": p.robust.seed, "objective": p.robust.objective_text,
            "robust": {k: out.best.get(k) for k in keys},
            "deterministic": {k: out.deterministic_best.get(k) for k in keys}}


def _clean(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    return x


def write_outputs(p: PlacementProblem, out: Outcome, out_dir: Path, inputs: dict[str, Any]) -> list[Path]:
    """Write every output file; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    conf = configurations_table(out)
    marg = marginal_table(out)
    paths = [write_table(out_dir / "storage_configurations", conf, "csv"),
             write_table(out_dir / "storage_marginal", marg, "csv")]
    fig = figure_png(p, out, out_dir / "storage.png")
    lines = findings(p, out)
    best = {k: v for k, v in out.best.items() if k not in ("run", "config")}
    best["devices"] = p.devices(out.best["config"])
    data = {"scenario": p.scenario, "inputs": inputs, "method": out.method, "simulations": out.simulations,
            "findings": lines, "best": best, "base_substations_net_kwh": out.base["run"]["substations_net_kwh"],
            "marginal": marg.to_dict("records"), "milp": out.milp, "robust": robust_doc(p, out)}
    write_json(out_dir / "storage.json", _clean(data))
    paths += [out_dir / "storage.json", fig, _html(out_dir / "storage.html", p, conf, marg, lines, fig.name)]
    return paths


#: storage.html's columns of each table and their headers (units in brackets); the CSV files keep every column
MARGINAL_HEADERS = {"step": "step", "added": "device added", "investment_eur": "investment [EUR]",
                    "marginal_saving_kwh_per_run": "marginal saving [kWh per run]",
                    "saving_kwh_per_run": "saving [kWh per run]", "marginal_npv_eur": "marginal NPV [EUR]",
                    "npv_eur": "NPV [EUR]", "marginal_kwh_per_eur": "marginal energy per EUR [kWh/EUR]",
                    "lifetime_saving_mwh": "saving over the horizon [MWh]",
                    "candidates_evaluated": "candidates simulated"}
CONFIG_HEADERS = {"configuration": "configuration", "devices": "devices", "investment_eur": "investment [EUR]",
                  "saving_kwh_per_run": "saving [kWh per run]", "saving_pct": "saving [%]",
                  "yearly_saving_mwh": "yearly saving [MWh]", "npv_eur": "NPV [EUR]",
                  "kwh_per_eur": "energy per EUR [kWh/EUR]", "substations_net_kwh": "substations net [kWh]",
                  "stored_change_kwh": "stored change [kWh]", "rheostat_kwh": "rheostat [kWh]",
                  "min_pantograph_voltage_v": "lowest pantograph voltage [V]",
                  "max_pantograph_voltage_v": "highest pantograph voltage [V]",
                  "non_converged_steps": "non-converged steps"}


def _html(path: Path, p: PlacementProblem, conf: pd.DataFrame, marg: pd.DataFrame, lines: list[str],
          fig: str) -> Path:
    def table(df: pd.DataFrame, headers: dict[str, str]) -> str:
        cols = [c for c in headers if c in df.columns]
        head = "".join(f"<th>{escape(headers[c])}</th>" for c in cols)
        body = "".join("<tr>" + "".join(f"<td>{escape(cell_text(v))}</td>" for v in row) + "</tr>"
                       for row in df[cols].itertuples(index=False))
        return f"<table><tr>{head}</tr>{body}</table>"
    e = p.econ
    html = ("<!doctype html><html><head><meta charset='utf-8'><title>storage placement</title><style>"
            "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em}img{max-width:100%}"
            "table{border-collapse:collapse;font-size:12px;margin-bottom:1em;max-width:100%}"
            "th{background:#f0f0f0;vertical-align:bottom}td,th{border:1px solid #ccc;padding:2px 6px;"
            "text-align:right}td:nth-child(2),td:first-child{text-align:left}"
            "</style></head><body>"
            f"<h1>Storage placement and sizing: {escape(p.scenario)}</h1><ul>"
            + "".join(f"<li>{escape(x)}</li>" for x in lines) + "</ul>"
            f"<p>Budget {p.budget_eur:,.0f} EUR; objective {escape(p.objective)}; the simulated run repeats "
            f"{e.runs_per_day:g} times a day, {e.days_per_year:g} days a year, energy at "
            f"{e.energy_price_eur_per_mwh:g} EUR/MWh, {e.horizon_years} years at {100 * e.discount_rate:g} %. "
            "Savings are the substations' energy net of the change of stored energy.</p>"
            f"<img src='{escape(fig)}' alt='storage figure'><h2>Marginal value of each added device</h2>"
            + table(marg, MARGINAL_HEADERS) + "<h2>Every simulated configuration</h2>" + table(conf, CONFIG_HEADERS)
            + "<p>Every column is in storage_marginal.csv and storage_configurations.csv.</p></body></html>")
    atomic_write(path, lambda q: q.write_text(html))
    return path
