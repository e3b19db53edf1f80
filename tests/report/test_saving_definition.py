"""One definition of the energy a battery saves: the drop of the substations' energy net of the change of stored
energy against the same scenario without it. ``railnet optimise storage`` and ``railnet cost --from-run
--baseline`` run on one case give the same saving per run and the same NPV."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from tiny_line import scenario
from typer.testing import CliRunner

import railnet
from cli import app
from railnet.analysis.energy import storage_saving_kwh
from railnet.optimise.storage import PlacementProblem
from railnet.optimise.storage_model import parse_sites, parse_sizes
from railnet.optimise.storage_value import Economics

runner = CliRunner()


def test_optimise_storage_and_cost_from_run_agree_on_the_net_saving(tmp_path):
    path = scenario(tmp_path)
    opt = runner.invoke(app, ["optimise", "storage", path, "--candidates", "SB", "--budget-eur", "300000",
                              "--kinds", "battery", "--sizes", "battery=392", "--runs-per-day", "15",
                              "--out", str(tmp_path / "opt")])
    assert opt.exit_code == 0, opt.output
    best = json.loads((tmp_path / "opt" / "storage.json").read_text())["best"]
    assert best["label"] == "battery 392 kWh / 4 MW at SB"
    html = (tmp_path / "opt" / "storage.html").read_text()
    assert "<th>marginal saving [kWh per run]</th>" in html and "saving_kwh_per_run" not in html  # human headers

    # the same device in the scenario file (the optimiser's own device document), and the scenario without it
    topo = railnet.load_scenario(path).topology
    prob = PlacementProblem(path, parse_sites("SB", topo), parse_sizes(["battery=392"], ["battery"]), 3e5,
                            Economics(runs_per_day=15))
    doc = yaml.safe_load(Path(path).read_text())
    dirs = {}
    for name, devices in (("base", []), ("battery", prob.case(((0, 0),))["devices"])):
        p = tmp_path / f"{name}.yaml"
        p.write_text(yaml.safe_dump({**doc, "storage": devices, "replace_storage": True}))
        dirs[name] = tmp_path / f"run_{name}"
        r = runner.invoke(app, ["run", str(p), "--out", str(dirs[name]), "--no-plot"])
        assert r.exit_code == 0, r.output
    summaries = {k: json.loads((d / "summary.json").read_text()) for k, d in dirs.items()}
    saving = storage_saving_kwh(summaries["base"], summaries["battery"])
    assert saving == pytest.approx(best["saving_kwh_per_run"], rel=1e-9, abs=1e-9)

    cost = runner.invoke(app, ["cost", "--from-run", str(dirs["battery"]), "--baseline", str(dirs["base"]),
                               "--runs-per-day", "15", "--cycle-life-efc", "5000", "--json"])
    assert cost.exit_code == 0, cost.output
    c = json.loads(cost.stdout)
    assert c["saving_kwh_per_run"] == pytest.approx(best["saving_kwh_per_run"], rel=1e-9, abs=1e-9)
    assert c["investment_eur"] == pytest.approx(best["investment_eur"], rel=1e-9)
    assert c["npv_eur"] == pytest.approx(best["npv_eur"], rel=1e-9, abs=1e-6)
    assert c["lifetime_saving_mwh"] == pytest.approx(best["lifetime_saving_mwh"], rel=1e-9)


def test_baseline_needs_from_run(tmp_path):
    r = runner.invoke(app, ["cost", "--recovered-mj", "400", "--cycles-per-day", "15", "--baseline", str(tmp_path)])
    assert r.exit_code == 2 and "--baseline" in r.output
