"""Figures and the HTML page of the delays study."""

from __future__ import annotations

import math
from html import escape
from pathlib import Path

import numpy as np

from railnet.report.html import cell_text
from railnet.studies.delays.study import DelaysStudy

HIST_METRICS = ["substations_net_kwh", "saving_kwh", "regen_reused_kwh", "rheostat_kwh",
                "min_pantograph_voltage_v", "time_below_umin1_s", "peak_substation_mw", "within_3_min",
                "mean_delay_s", "knock_on_mean_s"]


def histograms_png(st: DelaysStudy, path: Path) -> Path:
    """One histogram per figure of the runs, the deterministic run's value and the mean marked."""
    from railnet.report.figures import pyplot, save_png

    keys = [k for k in HIST_METRICS if k in st.runs.columns]
    labels = dict(zip(st.summary["metric"], st.summary["label"], strict=True))
    ncol = 3
    nrow = max(1, math.ceil(len(keys) / ncol))
    with pyplot() as plt:
        fig, axes = plt.subplots(nrow, ncol, figsize=(12.0, 2.8 * nrow), squeeze=False)
        for ax, k in zip(axes.flat, keys, strict=False):
            v = st.runs[k].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            if len(v):
                ax.hist(v, bins=min(30, max(5, len(v) // 3)), color="tab:blue", alpha=0.8)
                ax.axvline(float(v.mean()), color="black", lw=1, label="mean")
            d = st.deterministic.get(k)
            if d is not None:
                ax.axvline(float(d), color="tab:red", lw=1.2, ls="--", label="deterministic")
            ax.set_xlabel(labels.get(k, k), fontsize=8)
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[len(keys):]:
            ax.set_visible(False)
        axes.flat[0].legend(fontsize=7)
        fig.suptitle(f"delays study: {len(st.runs)} runs, seed {st.seed}", fontsize=11)
        fig.tight_layout()
        return save_png(fig, path)


def fan_png(st: DelaysStudy, path: Path) -> Path:
    """The total substation power over the day: median, P25-P75 and P5-P95 of the runs, the deterministic run."""
    from railnet.report.figures import pyplot, save_png

    with pyplot() as plt:
        fig, ax = plt.subplots(figsize=(11.0, 4.2))
        t_h = st.fan_t_s / 3600.0
        if st.fan_mw.size:
            f = np.where(np.isfinite(st.fan_mw), st.fan_mw, 0.0)  # a run without rows in a bin drew nothing
            p5, p25, p50, p75, p95 = np.percentile(f, [5, 25, 50, 75, 95], axis=0)
            ax.fill_between(t_h, p5, p95, color="tab:blue", alpha=0.2, lw=0, label="P5-P95")
            ax.fill_between(t_h, p25, p75, color="tab:blue", alpha=0.35, lw=0, label="P25-P75")
            ax.plot(t_h, p50, color="tab:blue", lw=1, label="median")
            ax.plot(t_h, np.where(np.isfinite(st.deterministic_fan_mw), st.deterministic_fan_mw, 0.0),
                    color="tab:red", lw=0.8, ls="--", label="deterministic")
        ax.set_xlabel("time of day [h]")
        ax.set_ylabel("substations, total busbar power [MW]\n(1 min means)")
        ax.set_title("substation power over the runs", fontsize=11)
        if st.fan_mw.size:
            ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        else:
            ax.text(0.5, 0.5, "no DC network: no substation power", ha="center", transform=ax.transAxes)
        fig.tight_layout()
        return save_png(fig, path)


def findings(st: DelaysStudy) -> list[str]:
    """Plain-text lines: per figure, mean [95 % CI], P5/P50/P95 against the deterministic run."""
    out = []
    for _, r in st.summary.iterrows():
        d = r["deterministic"]
        det = "n/a" if d is None or (isinstance(d, float) and not math.isfinite(d)) else f"{d:,.4g}"
        out.append(f"{r['label']}: mean {r['mean']:,.4g} [{r['ci_low']:,.4g}, {r['ci_high']:,.4g}], "
                   f"P5 {r['p5']:,.4g}, P50 {r['p50']:,.4g}, P95 {r['p95']:,.4g}; deterministic {det}")
    return out


COLUMNS = {"label": "figure", "deterministic": "deterministic", "mean": "mean", "ci_low": "95 % CI of the mean, low",
           "ci_high": "high", "p5": "P5", "p50": "P50", "p95": "P95", "std": "std", "n": "runs"}


def report_html(st: DelaysStudy, path: Path, figures: list[str]) -> Path:
    """A one-page HTML report: the delay model, the distribution table and the figures."""
    from railnet.io.writers import atomic_write

    head = "".join(f"<th>{escape(v)}</th>" for v in COLUMNS.values())
    body = "".join("<tr>" + "".join(f"<td>{escape(cell_text(r[c]))}</td>" for c in COLUMNS) + "</tr>"
                   for _, r in st.summary.iterrows())
    model = escape(st.model.model_dump_json(indent=1))
    imgs = "".join(f"<img src='{escape(f)}' alt='{escape(f)}'>" for f in figures)
    html = ("<!doctype html><html><head><meta charset='utf-8'><title>delays study</title><style>"
            "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em}img{max-width:100%}"
            "table{border-collapse:collapse;font-size:12px}th{background:#f0f0f0}td,th{border:1px solid #ccc;"
            "padding:2px 6px;text-align:right}pre{font-size:11px;background:#f8f8f8}</style></head><body>"
            f"<h1>Delays study: {escape(st.scenario)}</h1>"
            f"<p>{len(st.runs)} Monte-Carlo runs of seed {st.seed} (run k draws from SeedSequence([seed, k])), "
            "beside the deterministic run without delays. Knock-on delay: a service's delay at its terminus "
            "minus the delay injected into it (entry delay and dwell extensions), when positive.</p>"
            f"<table><tr>{head}</tr>{body}</table>{imgs}<h2>Delay model</h2><pre>{model}</pre></body></html>")
    atomic_write(path, lambda p: p.write_text(html))
    return path
