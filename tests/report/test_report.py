"""``railnet report``: the HTML report holds its figures and tables, figures show the data they claim to, hostile
ids stay literal and inside the run directory, many trains and substations stay legible."""

from __future__ import annotations

import base64
import json
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from cli import app
from railnet.report import figures as F
from railnet.report.html import build_report, safe_name

runner = CliRunner()


class _Report(HTMLParser):
    """Collects the <img> sources and the tables (rows of cell texts) of a report."""

    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.tables: list[list[list[str]]] = []
        self.classes: list[str] = []
        self.text: list[str] = []
        self._cell: list[str] | None = None
        self._in_body = False

    def handle_starttag(self, tag, attrs):  # noqa: ANN001
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "table":
            self.tables.append([])
            self.classes.append(a.get("class", ""))
        elif tag == "tbody":
            self._in_body = True
        elif tag == "tr" and self._in_body:
            self.tables[-1].append([])
        elif tag == "td":
            self._cell = []

    def handle_endtag(self, tag):  # noqa: ANN001
        if tag == "td" and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell))
            self._cell = None
        elif tag == "tbody":
            self._in_body = False

    def handle_data(self, data):  # noqa: ANN001
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)


def _parse(path: Path) -> _Report:
    r = _Report()
    r.feed(path.read_text(encoding="utf-8"))
    return r


@pytest.fixture(scope="module")
def report(run_dir: Path) -> tuple[Path, list[Path]]:
    result = runner.invoke(app, ["report", str(run_dir)])
    assert result.exit_code == 0, result.output
    written = [Path(line) for line in result.stdout.split()]
    return run_dir / "report.html", written


def test_report_holds_every_figure_and_table_not_empty(report, run_dir):
    html_path, written = report
    assert written[-1] == html_path and html_path.is_file()
    r = _parse(html_path)
    pngs = [p for p in written if p.suffix == ".png"]
    names = {p.name for p in pngs}
    assert {"report_speed.png", "report_time_distance.png", "report_pantograph.png", "report_voltage_envelope.png",
            "report_voltage_map.png",
            "report_substations.png", "report_soc.png", "report_train_T1.png", "report_train_T2.png"} <= names
    assert len(r.images) == len(pngs)
    for src, p in zip(r.images, pngs, strict=True):
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1])
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
        assert p.parent == run_dir and p.read_bytes() == data  # the PNG beside the report is the embedded one
    # energy balance first, then supply quality, substations, storage; the per-train tables last
    assert r.classes == ["balance", "supply", "substations", "storage", "supplytrains", "trains"]
    for t in r.tables:
        assert t and all(row and row[0].strip() for row in t)
    tables = dict(zip(r.classes, r.tables, strict=True))
    balance = {row[0]: row[1] for row in tables["balance"]}
    s = json.loads((run_dir / "summary.json").read_text())
    assert balance["substations gave"] == f"{s['energy_kwh']['substations']:,.1f}"
    assert balance["substations net of storage"] == f"{s['energy_kwh_net']['substations_net']:,.1f}"
    assert [row[0] for row in tables["trains"]] == ["T1", "T2"]
    assert [row[0] for row in tables["substations"]] == ["S0", "S1", "S2", "S3"]
    assert [row[0] for row in tables["storage"]] == ["B1"]
    assert [row[0] for row in tables["supplytrains"]] == ["T1", "T2"]
    u = s["supply_quality"]["trains"]["T1"]["u_mean_useful_v"]
    assert tables["supplytrains"][0][1] == f"{u:,.0f}"
    text = "".join(r.text)
    assert text.index("Energy balance") < text.index("Supply quality") < text.index("Figures") < text.index(
        "Tables")


def test_speed_and_time_distance_figures_show_the_trains_table(run_dir):
    trains = pd.read_csv(run_dir / "trains.csv")
    fig = F.speed_figure(trains)
    ax = fig.axes[0]
    assert len(ax.lines) == trains["train_id"].nunique() == 2
    for line in ax.lines:
        g = trains[trains["train_id"] == line.get_label()]
        np.testing.assert_allclose(line.get_ydata(), g["speed_mps"] * 3.6)  # km/h, not m/s
        np.testing.assert_allclose(line.get_xdata(), g["t_s"] / 60.0)
    lo, hi = ax.get_xlim()
    assert lo <= trains["t_s"].min() / 60.0 and hi >= trains["t_s"].max() / 60.0
    assert ax.get_ylim()[1] >= trains["speed_mps"].max() * 3.6
    assert ax.get_legend() is not None
    td = F.time_distance_figure(trains).axes[0]
    assert [ln.get_label() for ln in td.lines] == ["T1", "T2"]
    np.testing.assert_allclose(td.lines[1].get_ydata(), trains[trains["train_id"] == "T2"]["position_m"] / 1000.0)


def test_voltage_envelope_is_the_min_and_max_per_bin(run_dir):
    trains = pd.read_csv(run_dir / "trains.csv")
    env = F.voltage_envelope(trains, bin_m=500.0)
    v = trains["pantograph_voltage_v"]
    ok = trains[np.isfinite(v) & (v > 0)]
    for _, row in env.sample(5, random_state=1).iterrows():
        lo = (row["km"] - 0.25) * 1000.0
        sel = ok[(ok["track"].astype(str) == row["track"]) & (ok["position_m"] >= lo - 1e-6)
                 & (ok["position_m"] < lo + 500.0 - 1e-6)]
        assert row["min_voltage_v"] == pytest.approx(sel["pantograph_voltage_v"].min())
        assert row["max_voltage_v"] == pytest.approx(sel["pantograph_voltage_v"].max())
        assert row["samples"] == len(sel)
    ax = F.voltage_envelope_figure(env, [("S0", 0.0), ("S1", 12.0), ("S2", 24.0), ("S3", 36.0)]).axes[0]
    assert ax.get_ylim()[0] <= env["min_voltage_v"].min() and ax.get_ylim()[1] >= env["max_voltage_v"].max()


def test_soc_figure_has_every_device_in_percent(run_dir):
    st = pd.read_csv(run_dir / "storage.csv")
    ax = F.soc_figure(st).axes[0]
    assert len(ax.lines) == st["id"].nunique()
    np.testing.assert_allclose(ax.lines[0].get_ydata(), st["soc"] * 100.0)


def _synthetic_run(root: Path, train_ids: list[str], n_subs: int, n_t: int = 30) -> Path:
    """A run directory written by hand: summary.json, trains.csv and substations.csv."""
    root.mkdir(parents=True, exist_ok=True)
    t = np.arange(n_t, dtype=float)
    rows = []
    for k, tid in enumerate(train_ids):
        for ti in t:
            rows.append({"train_id": tid, "track": "1", "t_s": ti + k, "position_m": 100.0 * ti + 50.0 * k,
                         "speed_mps": 10.0 + k % 7, "pantograph_voltage_v": 3500.0 + k, "pantograph_current_a": 100.0,
                         "power_pantograph_w": 3.5e5})
    pd.DataFrame(rows).to_csv(root / "trains.csv", index=False)
    sub_ids = [f"SS{i:02d}" for i in range(n_subs)]
    pd.DataFrame([{"t_s": ti, "id": sid, "voltage_v": 3600.0, "current_a": 10.0 * i, "power_w": 1e5 * i,
                   "conducting": True} for ti in t for i, sid in enumerate(sub_ids)]).to_csv(
        root / "substations.csv", index=False)
    summary = {"scenario": "synthetic", "topology": "t", "simulated_s": float(n_t + len(train_ids)), "steps": n_t,
               "dt_s": 1.0,
               "supply": "dc network", "energy_kwh": {"substations": 1.0, "traction": 1.0, "residual": 0.0},
               "trains": {tid: {"vehicle": "v"} for tid in train_ids},
               "substations": {sid: {"km": float(i), "energy_out_kwh": 1.0} for i, sid in enumerate(sub_ids)},
               "solver": {"non_converged_steps": 0, "curtailed_steps": 0}}
    (root / "summary.json").write_text(json.dumps(summary))
    return root


def test_hostile_ids_stay_literal_escaped_and_inside_the_run_directory(tmp_path):
    ids = ["$\\foo{$", "../../../../x", "<script>alert(1)</script>", ".hidden"]
    run = _synthetic_run(tmp_path / "run", ids, 3)
    written = build_report(run)
    assert all(p.resolve().parent == run.resolve() for p in written)
    assert not (tmp_path / "x.png").exists() and not any(tmp_path.glob("*.png"))
    doc = (run / "report.html").read_text(encoding="utf-8")
    assert "<script>" not in doc and "&lt;script&gt;alert(1)&lt;/script&gt;" in doc
    assert "$\\foo{$" in doc  # literal, not mathtext
    trains = pd.read_csv(run / "trains.csv")
    ax = F.speed_figure(trains).axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()][0] == "$\\foo{$"
    assert len({safe_name(i) for i in ids}) == len(ids)
    assert all("/" not in safe_name(i) and not safe_name(i).startswith(".") for i in ids)


def test_hundred_trains_and_eighteen_substations_stay_legible(tmp_path):
    ids = [f"R{i:03d}" for i in range(100)]
    run = _synthetic_run(tmp_path / "run", ids, 18)
    trains = pd.read_csv(run / "trains.csv")
    ax = F.speed_figure(trains).axes[0]
    assert len(ax.lines) == 100 and ax.get_legend() is None  # no legend covering the axes
    assert any("100 trains" in t.get_text() for t in ax.texts)
    subs = pd.read_csv(run / "substations.csv")
    fig = F.substations_figure(subs, [f"SS{i:02d}" for i in range(18)])
    hm = fig.axes[0]
    assert hm.images[0].get_array().shape == (18, 30)  # every substation, every step
    assert [t.get_text() for t in hm.get_yticklabels()] == [f"SS{i:02d}" for i in range(18)]
    np.testing.assert_allclose(hm.images[0].get_array()[17], 1.7)  # MW
    written = build_report(run)
    assert not any(p.name.startswith("report_train_") for p in written)  # per-train panels only up to 10 trains
    assert "this run has 100" in (run / "report.html").read_text(encoding="utf-8")


def test_the_newer_of_a_csv_and_a_parquet_table_is_read(tmp_path, run_dir):
    run = tmp_path / "run"
    shutil.copytree(run_dir, run)
    stale = pd.read_csv(run / "trains.csv")
    stale["speed_mps"] = 0.0
    stale.to_parquet(run / "trains.parquet", index=False)
    import os

    old = (run / "trains.csv").stat().st_mtime_ns - 10**9
    os.utime(run / "trains.parquet", ns=(old, old))
    from railnet.report.html import load_run

    assert load_run(run).table("trains")["speed_mps"].max() > 0


@pytest.mark.parametrize("setup", ["missing", "no_summary", "bad_json"])
def test_report_on_a_bad_directory_is_a_clear_error(tmp_path, setup):
    d = tmp_path / "d"
    if setup != "missing":
        d.mkdir()
    if setup == "bad_json":
        (d / "summary.json").write_bytes(b"\xff\xfe{")
    r = runner.invoke(app, ["report", str(d)])
    assert r.exit_code == 2 and str(d) in r.stderr and "Traceback" not in r.output


def test_a_directory_mixing_two_runs_is_refused(tmp_path, run_dir):
    run = tmp_path / "run"
    shutil.copytree(run_dir, run)
    s = json.loads((run / "summary.json").read_text())
    s["trains"].pop("T2")
    s["simulated_s"] = 300.0
    (run / "summary.json").write_text(json.dumps(s))
    r = runner.invoke(app, ["report", str(run)])
    assert r.exit_code == 2 and "mixes two runs" in r.stderr


def test_clock_axes_for_timetabled_runs(run_dir):
    """A timetabled run's clock is the time of day: ticks HH:MM at whole minutes, the data unchanged (minutes)."""
    trains = pd.read_csv(run_dir / "trains.csv").assign(t_s=lambda d: d["t_s"] + 7 * 3600.0)  # from 07:00
    ax = F.speed_figure(trains, clock=True).axes[0]
    ax.figure.canvas.draw()
    labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert labels and all(len(x) == 5 and x[2] == ":" for x in labels) and "07:00" in labels
    assert ax.get_xlabel() == "time of day [HH:MM]"
    np.testing.assert_allclose(ax.lines[0].get_xdata(), trains[trains["train_id"] == "T1"]["t_s"] / 60.0)
    assert F.speed_figure(trains).axes[0].get_xlabel() == "time [min]"


def test_many_trains_pantograph_spread_and_tracks(tmp_path):
    """Above MAX_LEGEND trains the pantograph figure shows the lowest / median / highest over the running trains
    (checked against the table), the time-distance diagram one colour and legend entry per track."""
    ids = [f"R{i:03d}" for i in range(30)]
    trains = pd.read_csv(_synthetic_run(tmp_path / "run", ids, 2) / "trains.csv", dtype={"track": str})
    trains.loc[trains["train_id"].isin(ids[::2]), "track"] = "2"
    ax_v = F.pantograph_figure(trains).axes[0]
    median, lowest = ax_v.lines[0], ax_v.lines[1]
    expect = trains.groupby("t_s")["pantograph_voltage_v"]
    np.testing.assert_allclose(lowest.get_ydata(), expect.min().to_numpy())
    np.testing.assert_allclose(median.get_ydata(), expect.median().to_numpy())
    td = F.time_distance_figure(trains).axes[0]
    assert [t.get_text() for t in td.get_legend().get_texts()] == ["track 1 (15 trains)", "track 2 (15 trains)"]
    sp = F.speed_figure(trains)
    assert len(sp.axes) == 2 and sum(len(a.lines) for a in sp.axes) == 30


def test_timetabled_trains_table_in_clock_time():
    from railnet.report.html import _trains_html

    s = {"trains": {"FR_0700": {"vehicle": "ETR 1000", "depart_s": 25200.0, "arrival_s": 29819.9994}}}
    doc = _trains_html(s, clock=True)
    assert "departure [HH:MM:SS]" in doc and "07:00:00" in doc and "08:17:00" in doc
    assert "25,200" in _trains_html(s) and "departure [s]" in _trains_html(s)
