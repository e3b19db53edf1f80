"""``railnet report DIR``: a self-contained HTML report of a finished run (report.html, figures embedded) with the
figures also written as PNG beside it. Every user string is HTML-escaped; every file written stays inside DIR
(names derived from ids are sanitised)."""

from __future__ import annotations

import base64
import hashlib
import html
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from railnet.errors import InputError
from railnet.io.rundir import record_report
from railnet.io.writers import atomic_write
from railnet.report import figures as F
from railnet.report.balance import balance_rows, kwh_text

MAX_TRAIN_PANELS = 10  # per-train panels only for runs with at most this many trains
TABLES = ("trains", "substations", "storage", "events", "stops")


@dataclass
class RunData:
    """What a run directory holds: summary.json and the long tables (empty frames when absent)."""

    run_dir: Path
    summary: dict[str, Any]
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)

    def table(self, name: str) -> pd.DataFrame:
        return self.tables.get(name, pd.DataFrame())


def safe_name(text: str, max_len: int = 48) -> str:
    """A file-name fragment from a user id: ``[A-Za-z0-9_.-]`` only, no leading dot, bounded length; a short
    hash of the id is appended whenever anything was changed, so two ids never share a name."""
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(text)).lstrip(".")[:max_len] or "id"
    if s != text:
        s += "-" + hashlib.sha1(str(text).encode("utf-8")).hexdigest()[:8]
    return s


def _inside(run_dir: Path, name: str) -> Path:
    p = (run_dir / name).resolve()
    if p.parent != run_dir.resolve():
        raise InputError.single(str(run_dir), "", f"refusing to write {name!r} outside the run directory")
    return p


def _table_file(run_dir: Path, stem: str) -> Path | None:
    """``stem.parquet`` or ``stem.csv``; if both are there (a run of the other format left one), the newer."""
    found = [p for p in (run_dir / f"{stem}.parquet", run_dir / f"{stem}.csv") if p.is_file()]
    return max(found, key=lambda p: p.stat().st_mtime_ns) if found else None


def _checked_tables(run_dir: Path) -> dict[str, Path] | None:
    """The run's table files as the shared run-directory check lists them (it refuses mixed or incomplete
    directories), or None where the code base has no such check."""
    try:
        from railnet.io.rundir import check_run_dir  # type: ignore[attr-defined]
    except ImportError:
        return None
    tables = getattr(check_run_dir(run_dir), "tables", None)
    return {str(k): Path(v) for k, v in tables.items()} if isinstance(tables, dict) else None


def load_run(run_dir: Path, check_consistent: bool = True) -> RunData:
    """Read summary.json and the tables of a run directory; InputError (naming the file) if it is not a complete
    run, a table cannot be read or (``check_consistent``) the tables do not match summary.json."""
    run_dir = Path(run_dir)
    sp = run_dir / "summary.json"
    if not run_dir.is_dir():
        raise InputError.single(str(run_dir), "", "not a directory")
    listed = _checked_tables(run_dir)  # first: it completes a commit interrupted by SIGKILL (summary.json last)
    if not sp.is_file():
        raise InputError.single(str(run_dir), "", "no summary.json: not a complete railnet run directory")
    try:
        summary = json.loads(sp.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError.single(str(sp), "", f"cannot be read as JSON: {exc}") from None
    if not isinstance(summary, dict) or "energy_kwh" not in summary:
        raise InputError.single(str(sp), "energy_kwh", "missing: not a railnet summary")
    data = RunData(run_dir, summary)
    for stem in TABLES:
        p = listed.get(stem) if listed is not None else _table_file(run_dir, stem)
        if p is None:
            continue
        try:
            data.tables[stem] = pd.read_parquet(p) if p.suffix == ".parquet" else pd.read_csv(p)
        except Exception as exc:  # noqa: BLE001 - any reader failure is a damaged file for the user
            raise InputError.single(str(p), "", f"cannot be read: {exc}") from None
    trains = data.table("trains")
    if trains.empty:
        raise InputError.single(str(run_dir), "trains", "no trains table (trains.parquet or trains.csv) or empty")
    missing = {"train_id", "t_s", "position_m", "speed_mps"} - set(trains.columns)
    if missing:
        raise InputError.single(str(_table_file(run_dir, "trains")), "", f"missing columns {sorted(missing)}")
    if check_consistent:
        _check_tables_match_summary(data)
    return data


def _check_tables_match_summary(data: RunData) -> None:
    """Refuse tables that cannot belong to this summary.json (a directory mixing two runs): trains or
    substations summary.json does not know, or rows past the simulated time."""
    s = data.summary
    where = str(data.run_dir)
    trains = data.table("trains")
    known = {str(k) for k in (s.get("trains") or {})}
    extra = sorted(set(trains["train_id"].astype(str)) - known)
    if known and extra:
        raise InputError.single(where, "trains", f"the trains table has trains summary.json does not list "
                                f"({', '.join(extra[:5])}): the directory mixes two runs")
    t_end = float(s.get("simulated_s") or 0.0) + float(s.get("dt_s") or 0.0) + 1e-6
    for name in ("trains", "substations", "storage"):
        t = data.table(name)
        if len(t) and "t_s" in t and float(t["t_s"].max()) > t_end:
            raise InputError.single(where, name, f"rows up to t = {float(t['t_s'].max()):.1f} s but summary.json "
                                    f"simulated {s.get('simulated_s')} s: the directory mixes two runs")
    subs = data.table("substations")
    known_subs = {str(k) for k in (s.get("substations") or {})}
    if known_subs and len(subs) and not set(subs["id"].astype(str)) <= known_subs:
        raise InputError.single(where, "substations", "the substations table has substations summary.json does "
                                "not list: the directory mixes two runs")


# ----------------------------------------------------------------------------- HTML pieces
def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _num(x: Any, fmt: str = ",.1f") -> str:
    if x is None or (isinstance(x, float) and x != x):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int | float):
        return format(x, fmt)
    return _e(x)


def cell_text(x: Any) -> str:
    """A table cell's text: "-" for a missing value, two decimals below 100, whole numbers above, with thousands
    separators."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float):
        return f"{x:,.2f}" if abs(x) < 100 else f"{x:,.0f}"
    return str(x)


def _html_table(headers: list[str], rows: list[list[str]], cls: str) -> str:
    """Cells are already escaped/formatted."""
    head = "".join(f"<th>{_e(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _balance_html(summary: dict[str, Any]) -> str:
    rows = [[_e(label), kwh_text(kwh), _e(note)] for _, label, kwh, note in balance_rows(summary)]
    return _html_table(["", "kWh", "note"], rows, "balance")


def _clock(t_s: Any) -> str:
    """HH:MM:SS of a time of day [s] (hours may pass 24); '-' when absent."""
    if not isinstance(t_s, int | float) or t_s != t_s:
        return "-"
    k = int(round(float(t_s)))
    return f"{k // 3600:02d}:{k % 3600 // 60:02d}:{k % 60:02d}"


def _trains_html(summary: dict[str, Any], clock: bool = False) -> str:
    """The per-train table; ``clock``: departure and arrival as times of day (timetabled runs)."""
    rows = []
    when = (lambda x: _clock(x)) if clock else (lambda x: _num(x, ",.0f"))  # noqa: E731
    for tid, t in (summary.get("trains") or {}).items():
        rows.append([_e(tid), _e(t.get("vehicle", "")), _e(t.get("track", "")), when(t.get("depart_s")),
                     when(t.get("arrival_s")), _num((t.get("distance_m") or 0.0) / 1000.0, ",.2f"),
                     _num(t.get("max_speed_kmh"), ",.0f"), _num(t.get("energy_drawn_kwh")),
                     _num(t.get("energy_regenerated_kwh")), _num(t.get("energy_rheostat_kwh")),
                     _num(t.get("energy_aux_kwh"))])
    unit = "[HH:MM:SS]" if clock else "[s]"
    return _html_table(["train", "vehicle", "track", f"departure {unit}", f"arrival {unit}", "distance [km]",
                        "top speed [km/h]", "drawn [kWh]", "regenerated [kWh]", "rheostat [kWh]",
                        "auxiliaries [kWh]"], rows, "trains")


def _substations_html(summary: dict[str, Any]) -> str:
    subs = summary.get("substations") or {}
    rows = [[_e(sid), _num(s.get("km"), ",.2f"), _num(s.get("energy_out_kwh")), _num(s.get("energy_returned_kwh")),
             _e(s.get("storage_ids", "")), _num(s.get("storage_stored_change_kwh")), _num(s.get("energy_net_kwh")),
             _num((s.get("peak_power_w") or 0.0) / 1e6, ",.2f"), _num(s.get("rms_current_a"), ",.0f")]
            for sid, s in subs.items()]
    return _html_table(["substation", "km", "energy out [kWh]", "returned [kWh]", "storage", "stored change [kWh]",
                        "net [kWh]", "peak power [MW]", "RMS current [A]"], rows, "substations")


def _storage_html(summary: dict[str, Any]) -> str:
    devs = (summary.get("storage") or {}).get("devices") or {}
    rows = [[_e(d), _num(100.0 * v.get("soc_final", 0.0), ".1f"), _num(v.get("charge_kwh")),
             _num(v.get("discharge_kwh")), _num(v.get("stored_change_kwh")), _num(v.get("equivalent_full_cycles"),
                                                                                     ".3f"),
             _num(v.get("rainflow_cycles"), ".1f"), _num(100.0 * v.get("max_depth", 0.0), ".1f")]
            for d, v in devs.items()]
    return _html_table(["device", "final SOC [%]", "charged [kWh]", "discharged [kWh]", "stored change [kWh]",
                        "equivalent full cycles", "rainflow cycles", "deepest cycle [% SOC]"], rows, "storage")


CSS = """body{font-family:sans-serif;margin:2em;max-width:80em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em 0;font-size:0.9em}
th,td{border:1px solid #ccc;padding:0.2em 0.6em;text-align:right}th{background:#f0f0f0}
td:first-child,th:first-child{text-align:left}figure{margin:0 0 1.5em 0}img{max-width:100%}
figcaption{font-size:0.85em;color:#555}.note{color:#555;font-size:0.9em}"""


def build_report(run_dir: Path) -> list[Path]:
    """Write report.html and the figures' PNGs into ``run_dir``; returns the paths written (report.html last)."""
    data = load_run(Path(run_dir))
    out = data.run_dir
    s = data.summary
    trains = data.table("trains")
    subs = data.table("substations")
    storage = data.table("storage")
    figs: list[tuple[str, Path, str]] = []  # (title, path, caption)

    def add(title: str, name: str, fig: Any, caption: str) -> None:
        figs.append((title, F.save_png(fig, _inside(out, name)), caption))

    n_trains = trains["train_id"].nunique()
    clock = not data.table("stops").empty  # timetabled: the run's clock is the time of day
    add("Speed", "report_speed.png", F.speed_figure(trains, clock),
        f"Every train ({n_trains}), speed in km/h" + (" against position, per track." if n_trains > F.MAX_LEGEND
                                                      else "."))
    if n_trains > 1:
        add("Time-distance diagram", "report_time_distance.png", F.time_distance_figure(trains, clock),
            "Head position of every train against time.")
    has_v = "pantograph_voltage_v" in trains and trains["pantograph_voltage_v"].notna().any()
    if has_v and "pantograph_current_a" in trains:
        add("Pantograph voltage and current", "report_pantograph.png", F.pantograph_figure(trains, clock),
            ("Lowest, median and highest over the trains running at each instant" if n_trains > F.MAX_LEGEND
             else "Every train") + "; current positive when drawn.")
        env = F.voltage_envelope(trains)
        sites = [(str(k), float(v["km"])) for k, v in (s.get("substations") or {}).items() if v.get("km") is not None]
        add("Voltage envelope along the line", "report_voltage_envelope.png", F.voltage_envelope_figure(env, sites),
            "Lowest and highest pantograph voltage per 500 m of each track over the whole run, where trains ran; "
            "grey lines: substations.")
    if not subs.empty:
        order = list((s.get("substations") or {}).keys()) or None
        n_subs = subs["id"].nunique()
        add("Substation power", "report_substations.png", F.substations_figure(subs, order, clock),
            f"Busbar power of every substation ({n_subs}).")
    if not storage.empty and "soc" in storage:
        add("State of charge", "report_soc.png", F.soc_figure(storage, clock),
            f"Every storage device ({storage['id'].nunique()}).")
    panel_note = ""
    if n_trains <= MAX_TRAIN_PANELS:
        groups = dict(tuple(trains.groupby(trains["train_id"].astype(str), sort=False)))
        for tid in F._train_order(trains):
            onboard = storage[storage["id"].astype(str) == f"{tid}:onboard"] if not storage.empty else None
            add(f"Train {tid}", f"report_train_{safe_name(tid)}.png",
                F.train_panels_figure(groups[tid], str(tid), onboard), "Against time since departure.")
    else:
        panel_note = f"Per-train panels are drawn for runs of up to {MAX_TRAIN_PANELS} trains; this run has {n_trains}."

    parts = [f"<h1>railnet report: {_e(s.get('scenario', ''))}</h1>",
             f"<p>Topology {_e(s.get('topology', ''))}; supply: {_e(s.get('supply', ''))}; "
             f"{_num(s.get('simulated_s'), ',.1f')} s simulated in {_num(s.get('steps'), ',d')} steps of "
             f"{_num(s.get('dt_s'), 'g')} s; pantograph voltage {_num(s.get('min_pantograph_voltage_v'), ',.0f')}"
             f" - {_num(s.get('max_pantograph_voltage_v'), ',.0f')} V.</p>"]
    solver = s.get("solver") or {}
    if solver.get("non_converged_steps") or solver.get("curtailed_steps"):
        parts.append(f"<p class=\"note\">Solver: {_num(solver.get('non_converged_steps', 0), 'd')} non-converged "
                     f"steps, {_num(solver.get('curtailed_steps', 0), 'd')} steps with curtailed traction.</p>")
    parts += ["<h2>Energy balance</h2>", _balance_html(s), "<h2>Trains</h2>", _trains_html(s, clock)]
    if s.get("substations"):
        parts += ["<h2>Substations</h2>", _substations_html(s),
                  '<p class="note">Net = energy out - returned - change of energy stored in the devices at that '
                  "busbar (docs/outputs.md).</p>"]
    if (s.get("storage") or {}).get("devices"):
        parts += ["<h2>Storage devices</h2>", _storage_html(s)]
    parts.append("<h2>Figures</h2>")
    for title, path, caption in figs:
        b64 = base64.b64encode(path.read_bytes()).decode("ascii")
        parts.append(f'<figure><img alt="{_e(title)}" src="data:image/png;base64,{b64}">'
                     f"<figcaption>{_e(title)}: {_e(caption)} ({_e(path.name)})</figcaption></figure>")
    if panel_note:
        parts.append(f'<p class="note">{_e(panel_note)}</p>')
    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           f"<title>railnet report: {_e(s.get('scenario', ''))}</title><style>{CSS}</style></head><body>\n"
           + "\n".join(parts) + "\n</body></html>\n")
    report = _inside(out, "report.html")
    atomic_write(report, lambda p: p.write_text(doc, encoding="utf-8"))
    written = [p for _, p, _ in figs] + [report]
    record_report(out, s.get("run_id"), written)  # the next run into the directory removes them
    return written
