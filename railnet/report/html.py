"""``railnet report DIR``: a self-contained HTML report of a finished run (report.html, figures embedded) with the
figures also written as PNG beside it. Every user string is HTML-escaped; every file written stays inside DIR
(names derived from ids are sanitised)."""

from __future__ import annotations

import base64
import hashlib
import json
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
from railnet.report.htmlparts import LONG_TABLE_ROWS, cell_text, collapsed, esc, html_table, note, num
from railnet.report.htmlparts import clock as clock_text
from railnet.report.sections import loading_columns, supply_section, timetable_section
from railnet.report.supply_adequacy import adequacy_section

MAX_TRAIN_PANELS = 10  # per-train panels only for runs with at most this many trains
TABLES = ("trains", "substations", "storage", "events", "stops")
STATION_FIGURES = (("Platform occupation", "platform_gantt.png", "Each platform's trains over the run."),
                   ("Station layout", "station_layout.png", "Sections coloured by the share of the run a train held "
                    "them; the trains named where they stood at the median route-locking time."),
                   ("Time-distance in the station", "station_time_distance.png", "Head position of every train in "
                    "the station's own track coordinates (the layout's positions), by itinerary."),
                   ("Voltage map in the station", "station_voltage_map.png", "Lowest pantograph voltage of the trains "
                    "in each cell of time x schematic position; colour scale from Umin1 to Umax2."))
__all__ = ["build_report", "cell_text", "load_run", "safe_name"]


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
def _balance_html(summary: dict[str, Any]) -> str:
    rows = [[esc(label), kwh_text(kwh), esc(note_)] for _, label, kwh, note_ in balance_rows(summary)]
    return html_table(["", "kWh", "note"], rows, "balance")


def _trains_html(summary: dict[str, Any], clock: bool = False) -> str:
    """The per-train table; ``clock``: departure and arrival as times of day (timetabled runs)."""
    rows = []
    when = clock_text if clock else (lambda x: num(x, ",.0f"))
    for tid, t in (summary.get("trains") or {}).items():
        rows.append([esc(tid), esc(t.get("vehicle", "")), esc(t.get("track", "")), when(t.get("depart_s")),
                     when(t.get("arrival_s")), num((t.get("distance_m") or 0.0) / 1000.0, ",.2f"),
                     num(t.get("max_speed_kmh"), ",.0f"), num(t.get("energy_drawn_kwh")),
                     num(t.get("energy_regenerated_kwh")), num(t.get("energy_rheostat_kwh")),
                     num(t.get("energy_aux_kwh"))])
    unit = "[HH:MM:SS]" if clock else "[s]"
    return html_table(["train", "vehicle", "track", f"departure {unit}", f"arrival {unit}", "distance [km]",
                       "top speed [km/h]", "drawn [kWh]", "regenerated [kWh]", "rheostat [kWh]",
                       "auxiliaries [kWh]"], rows, "trains")


def _substations_html(summary: dict[str, Any]) -> str:
    """Energy and loading per substation: summary.json ``substations`` with the sliding-window loading of
    ``supply_quality``."""
    subs = summary.get("substations") or {}
    heads, load, truncated = loading_columns(summary)
    rows = [[esc(sid), num(s.get("km"), ",.2f"), num(s.get("energy_out_kwh")), num(s.get("energy_returned_kwh")),
             esc(s.get("storage_ids", "")), num(s.get("storage_stored_change_kwh")), num(s.get("energy_net_kwh")),
             num((s.get("peak_power_w") or 0.0) / 1e6, ",.2f"), *load.get(str(sid), ["-"] * len(heads)),
             num(s.get("rms_current_a"), ",.0f"), num(s.get("peak_current_a"), ",.0f")]
            for sid, s in subs.items()]
    text = ("Net = energy out - returned - change of energy stored in the devices at that busbar "
            "(docs/outputs.md); the same rows are in energy_by_substation.csv."
            + (" Largest mean power over a sliding window of the busbar power series." if heads else "")
            + (" *: the window is longer than the run (the run's length is used)." if truncated else ""))
    return (html_table(["substation", "km", "energy out [kWh]", "returned [kWh]", "storage", "stored change [kWh]",
                        "net [kWh]", "peak power [MW]", *heads, "RMS current [A]", "peak current [A]"], rows,
                       "substations") + note(text))


def _storage_html(summary: dict[str, Any]) -> str:
    devs = (summary.get("storage") or {}).get("devices") or {}
    rows = [[esc(d), num(100.0 * v.get("soc_final", 0.0), ".1f"), num(v.get("charge_kwh")),
             num(v.get("discharge_kwh")), num(v.get("stored_change_kwh")),
             num(v.get("equivalent_full_cycles"), ".3f"), num(v.get("rainflow_cycles"), ".1f"),
             num(100.0 * v.get("max_depth", 0.0), ".1f")]
            for d, v in devs.items()]
    return html_table(["device", "final SOC [%]", "charged [kWh]", "discharged [kWh]", "stored change [kWh]",
                       "equivalent full cycles", "rainflow cycles", "deepest cycle [% SOC]"], rows, "storage")


def _overview_html(s: dict[str, Any], n_trains: int, span_s: tuple[float, float] | None) -> str:
    """The run in one paragraph: what, how long (``span_s``: the clock times the trains ran, for timetabled
    runs), the supply, the energy net of storage, the voltage range, the punctuality."""
    e = {**(s.get("energy_kwh") or {}), **(s.get("energy_kwh_net") or {})}
    when = (f"trains running {clock_text(span_s[0])} - {clock_text(span_s[1])}" if span_s
            else f"{num(s.get('simulated_s'), ',.0f')} s simulated")
    bits = [f"{n_trains} train{'s' if n_trains != 1 else ''}",
            f"{when} in {num(s.get('steps'), ',d')} steps of {num(s.get('dt_s'), 'g')} s",
            f"supply: {esc(s.get('supply', ''))}"]
    if "substations_net" in e:
        bits.append(f"substations net of storage {kwh_text(float(e['substations_net']))} kWh")
    if s.get("min_pantograph_voltage_v") is not None:
        bits.append(f"pantograph voltage {num(s.get('min_pantograph_voltage_v'), ',.0f')} - "
                    f"{num(s.get('max_pantograph_voltage_v'), ',.0f')} V")
    p = s.get("punctuality") or {}
    if p.get("within_3_min") is not None:
        bits.append(f"{100.0 * p['within_3_min']:.1f} % of {p.get('arrivals', 0)} arrivals within 3 min")
    out = [f"<p>Topology {esc(s.get('topology', ''))}: " + "; ".join(bits) + ".</p>"]
    solver = s.get("solver") or {}
    if solver.get("non_converged_steps") or solver.get("curtailed_steps"):
        out.append(note(f"Solver: {solver.get('non_converged_steps', 0)} non-converged steps, "
                        f"{solver.get('curtailed_steps', 0)} steps with curtailed traction."))
    if s.get("stalled_trains"):
        out.append(note(f"{len(s['stalled_trains'])} trains stalled (summary.json stalled_trains)."))
    if s.get("not_departed"):
        out.append(note(f"{len(s['not_departed'])} trains had not departed when the run ended."))
    return "\n".join(out)


CSS = """body{font-family:sans-serif;margin:1.5em auto;max-width:72em;padding:0 1em;color:#222;line-height:1.35}
table{border-collapse:collapse;margin:0.5em 0 1.2em 0;font-size:0.85em;max-width:100%}
th,td{border:1px solid #ccc;padding:0.15em 0.5em;text-align:right}th{background:#f0f0f0;vertical-align:bottom}
td:first-child,th:first-child{text-align:left}figure{margin:0 0 1.8em 0}img{max-width:100%;height:auto}
figcaption{font-size:0.85em;color:#555}.note{color:#555;font-size:0.9em}
details{margin:0.4em 0 1em 0}summary{cursor:pointer;font-weight:bold;margin:0.3em 0}
.wide{overflow-x:auto;max-width:100%}"""


def _figures(data: RunData, add: Any) -> str:
    """Draw the run's figures through ``add(title, name, fig, caption)``; returns a note on what is not drawn."""
    s, trains, subs, storage = data.summary, data.table("trains"), data.table("substations"), data.table("storage")
    stops = data.table("stops")
    from railnet.report import signal_figures as SF
    from railnet.report import timetable_figures as TF
    from railnet.report import voltage_figures as VF

    n_trains = trains["train_id"].nunique()
    timed = not stops.empty  # timetabled: the run's clock is the time of day
    station = bool(s.get("station"))  # station runs: positions are the virtual line's, not the station's
    stations = TF.stop_positions_km(trains, stops) if timed and not station else []
    limits = VF.voltage_limits(s)
    has_v = "pantograph_voltage_v" in trains and trains["pantograph_voltage_v"].notna().any()
    if n_trains > 1 and not station:
        add("Time-distance diagram", "report_time_distance.png", F.time_distance_figure(trains, timed, stations),
            "Head position of every train against time" + ("; stations named on the right." if stations else "."))
    events = data.table("events")
    blocks = SF.block_occupations(events, float(trains["t_s"].max())) if not events.empty and not station else None
    if blocks is not None and len(blocks):
        add("Blocking-time stairs", "report_blocking.png", SF.blocking_figure(blocks, trains, timed, stations),
            "Each lineside block shaded from its entry signal turning red behind a train until it shows a proceed "
            "aspect again, over the block to the next signal (the signal_aspect events); black: the trains' heads. "
            "Stretches without lineside signals (ETCS level 2) have no blocks here.")
    if timed and stops["delay_s"].notna().any():
        add("Delays", "report_delays.png", TF.delay_figure(stops, timed),
            "Arrival delay of every scheduled arrival against its scheduled time, by stop.")
    if has_v and not station:
        add("Voltage map", "report_voltage_map.png", VF.voltage_map_figure(trains, limits, timed, stations),
            "Lowest pantograph voltage of the trains in each cell of time x position, per track (blank: no train); "
            "colour scale from Umin1 to Umax2.")
        sites = [(str(k), float(v["km"])) for k, v in (s.get("substations") or {}).items() if v.get("km") is not None]
        add("Voltage envelope along the line", "report_voltage_envelope.png",
            F.voltage_envelope_figure(F.voltage_envelope(trains), sites, limits),
            "Lowest and highest pantograph voltage per 500 m of each track over the whole run, where trains ran; "
            "grey lines: substations; EN 50163 limits dashed.")
    if has_v and "pantograph_current_a" in trains:
        add("Pantograph voltage and current", "report_pantograph.png", F.pantograph_figure(trains, timed, limits),
            ("Lowest, median and highest over the trains running at each instant" if n_trains > F.MAX_LEGEND
             else "Every train") + "; current positive when drawn; EN 50163 limits dashed.")
    if not subs.empty:
        order = list((s.get("substations") or {}).keys()) or None
        add("Substation power", "report_substations.png", F.substations_figure(subs, order, timed),
            f"Busbar power of every substation ({subs['id'].nunique()}).")
    if not storage.empty and "soc" in storage:
        add("State of charge", "report_soc.png", F.soc_figure(storage, timed),
            f"Every storage device ({storage['id'].nunique()}).")
    add("Speed", "report_speed.png", F.speed_figure(trains, timed, along_line=not station),
        f"Every train ({n_trains}), speed in km/h" + (" against position, per track." if n_trains > F.MAX_LEGEND
                                                      and not station else "."))
    if n_trains > MAX_TRAIN_PANELS:
        return f"Per-train panels are drawn for runs of up to {MAX_TRAIN_PANELS} trains; this run has {n_trains}."
    groups = dict(tuple(trains.groupby(trains["train_id"].astype(str), sort=False)))
    for tid in F._train_order(trains):
        onboard = storage[storage["id"].astype(str) == f"{tid}:onboard"] if not storage.empty else None
        add(f"Train {tid}", f"report_train_{safe_name(tid)}.png",
            F.train_panels_figure(groups[tid], str(tid), onboard), "Against time since departure.")
    return ""


def _figure_html(title: str, path: Path, caption: str) -> str:
    b64 = base64.b64encode(path.read_bytes()).decode("ascii")
    return (f'<figure><img alt="{esc(title)}" src="data:image/png;base64,{b64}">'
            f"<figcaption>{esc(title)}: {esc(caption)} ({esc(path.name)})</figcaption></figure>")


def build_report(run_dir: Path) -> list[Path]:
    """Write report.html and the figures' PNGs into ``run_dir``; returns the paths written (report.html last).

    Order: overview, energy balance, timetable results, supply quality, substations and storage (short tables),
    figures, then the long tables (collapsed)."""
    data = load_run(Path(run_dir))
    out = data.run_dir
    s = data.summary
    trains = data.table("trains")
    figs: list[tuple[str, Path, str]] = []  # (title, path, caption)

    def add(title: str, name: str, fig: Any, caption: str) -> None:
        figs.append((title, F.save_png(fig, _inside(out, name)), caption))

    panel_note = _figures(data, add)
    n_trains = trains["train_id"].nunique()
    timed = not data.table("stops").empty
    span = (float(trains["t_s"].min()), float(trains["t_s"].max())) if timed else None
    parts = [f"<h1>railnet report: {esc(s.get('scenario', ''))}</h1>", _overview_html(s, n_trains, span),
             "<h2>Energy balance</h2>", _balance_html(s)]
    long: list[str] = []
    tt, tt_long = timetable_section(data.table("stops"))
    sq, sq_long = supply_section(s)
    ad, ad_long = adequacy_section(s)
    parts += [tt, sq, ad]
    n_subs = len(s.get("substations") or {})
    if n_subs:
        if n_subs <= LONG_TABLE_ROWS:
            parts += ["<h2>Substations</h2>", _substations_html(s)]
        else:
            long.append(collapsed(f"Substations ({n_subs})", _substations_html(s)))
    if (s.get("storage") or {}).get("devices"):
        parts += ["<h2>Storage devices</h2>", _storage_html(s)]
    parts.append("<h2>Figures</h2>")
    parts += [_figure_html(*f) for f in figs]
    own = [(t, out / n, c) for t, n, c in STATION_FIGURES if (out / n).is_file()] if s.get("station") else []
    parts += [_figure_html(*f) for f in own]  # written by the run itself (railnet.stations.figures)
    if s.get("station"):
        parts.append(note("Station run: positions on the engine's chainage are those of a virtual line holding "
                          "each itinerary in its own window, so the figures along the line are replaced by the "
                          "station's own time-distance diagram and voltage map."))
    if panel_note:
        parts.append(note(panel_note))
    long = tt_long + sq_long + ad_long + long + [collapsed(f"Trains ({n_trains})", _trains_html(s, timed),
                                                 open_=n_trains <= LONG_TABLE_ROWS)]
    parts += ["<h2>Tables</h2>", *long]
    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           '<meta name="viewport" content="width=device-width, initial-scale=1">'
           f"<title>railnet report: {esc(s.get('scenario', ''))}</title><style>{CSS}</style></head><body>\n"
           + "\n".join(p for p in parts if p) + "\n</body></html>\n")
    report = _inside(out, "report.html")
    atomic_write(report, lambda p: p.write_text(doc, encoding="utf-8"))
    written = [p for _, p, _ in figs] + [report]
    record_report(out, s.get("run_id"), written)  # the next run into the directory removes them
    return written
