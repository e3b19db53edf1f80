"""Storage placement and sizing: the MILP + greedy answer equals exhaustive search on a small case, the
marginal-value table decreases, savings are net of the change of stored energy, device sizes are what they say,
and bad input is a clear error with exit code 2."""

from __future__ import annotations

import json
import math

import pytest
from tiny_line import scenario
from typer.testing import CliRunner

import railnet
from cli import app
from railnet.model.storage import StorageDevice
from railnet.optimise.storage import PlacementProblem, optimise
from railnet.optimise.storage_model import Option, Site, device_doc, parse_sites, parse_sizes
from railnet.optimise.storage_value import Economics


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("opt")
    path = scenario(tmp)
    topo = railnet.load_scenario(path).topology
    prob = PlacementProblem(path, parse_sites("SB,SC", topo), parse_sizes(["battery=392/4", "reversible=2"],
                                                                              ["battery", "reversible"]),
                            1.0e6, Economics(runs_per_day=15))
    kw = {"workers": 1, "cache_dir": tmp / "cache", "progress": False}
    return prob, optimise(prob, method="exhaustive", **kw), optimise(prob, method="milp", **kw)


def test_milp_greedy_equals_exhaustive(case):
    prob, ex, mg = case
    assert ex.method == "exhaustive" and mg.method == "milp"
    assert len(ex.evaluated) == 1 + 4 + 4  # none, 2 sites x 2 options, 2 x 2 pairs (all within 1 MEUR)
    assert mg.best["config"] == ex.best["config"]
    assert mg.best["npv_eur"] == pytest.approx(max(r["npv_eur"] for r in ex.evaluated))
    assert mg.simulations < ex.simulations  # the MILP path simulated fewer configurations


def test_marginal_values_decrease(case):
    _, ex, mg = case
    for out in (ex, mg):
        m = out.marginal
        assert len(m) >= 2
        sav = [r["marginal_saving_kwh_per_run"] for r in m]
        npv = [r["marginal_npv_eur"] for r in m]
        assert all(a > b for a, b in zip(sav, sav[1:], strict=False)), sav
        assert all(a > b for a, b in zip(npv, npv[1:], strict=False)), npv
        assert m[0]["saving_kwh_per_run"] > 0


def test_saving_is_net_of_stored_energy(case):
    _, ex, _ = case
    base = ex.base["run"]
    for r in ex.evaluated:
        run = r["run"]
        assert run["substations_net_kwh"] == pytest.approx(run["substations_kwh"] - run["grid_return_kwh"]
                                                           - run["stored_change_kwh"], abs=1e-9)
        assert r["saving_kwh_per_run"] == pytest.approx(base["substations_net_kwh"] - run["substations_net_kwh"])
        assert abs(run["residual_kwh"]) < 1e-6
    batt = [r for r in ex.evaluated if r["label"] == "battery 392 kWh / 4 MW at SB"][0]
    assert batt["run"]["stored_change_kwh"] != 0.0  # the battery ends at another SOC: the correction matters


def test_device_sizes():
    site = Site("S", substation="S")
    b = StorageDevice.model_validate(device_doc("b", site, Option("battery", 392.2, 2e6)))
    assert b.battery.energy_kwh == pytest.approx(392.2) and b.converter.rated_power_w == 2e6
    c = StorageDevice.model_validate(device_doc("c", site, Option("supercap", 20.0, 3e6)))
    sc = c.supercapacitor
    assert 0.5 * sc.capacitance_f * (sc.v_max_v**2 - sc.v_min_v**2) / 3.6e6 == pytest.approx(20.0)
    r = StorageDevice.model_validate(device_doc("r", site, Option("reversible", 0.0, 2e6), 0.95))
    assert r.converter.discharge_power_w == 0.0 and r.converter.efficiency == 0.95 and r.battery.energy_kwh > 1e7


def test_cli_outputs(tmp_path):
    path = scenario(tmp_path)
    out = tmp_path / "o"
    r = CliRunner().invoke(app, ["optimise", "storage", path, "--candidates", "SA,SB", "--budget-eur", "300000",
                                 "--kinds", "battery", "--sizes", "battery=392", "--runs-per-day", "15",
                                 "--out", str(out)])
    assert r.exit_code == 0, r.output
    data = json.loads((out / "storage.json").read_text())
    assert data["best"]["label"] == "battery 392 kWh / 4 MW at SB" and data["method"] == "exhaustive"
    assert (out / "storage_configurations.csv").read_text().count("\n") == 1 + 3
    assert "battery 392 kWh / 4 MW at SB" in (out / "storage_marginal.csv").read_text()
    assert (out / "storage.png").stat().st_size > 1000 and "Marginal value" in (out / "storage.html").read_text()


@pytest.mark.parametrize(("args", "text"), [
    (["--candidates", "SA,SX"], "--candidates: unknown substation 'SX'"),
    (["--candidates", "1:45.0"], "'1:45.0': must be within track '1''s electrified extent 0.0..30.0 km"),
    (["--candidates", "9:5"], "unknown track '9'"),
    (["--candidates", " , "], "--candidates: give at least one site"),
    (["--candidates", "1:nan"], "km must be a finite number"),
    (["--budget-eur", "-5"], "--budget-eur: must be a finite amount >= 0 EUR, got -5"),
    (["--budget-eur", "nan"], "--budget-eur: must be a finite amount >= 0 EUR, got nan"),
    (["--budget-eur", "1000"], "--budget-eur: 1,000 EUR buys no device"),
    (["--sizes", "battery=nan"], "--sizes: battery: sizes must be finite and > 0"),
    (["--sizes", "battery=-1"], "--sizes: battery: sizes must be finite and > 0"),
    (["--kinds", "flywheel"], "--kinds: expected a comma list of battery, supercap, reversible"),
    (["--discount-rate", "nan"], "--discount-rate: must be"),
    (["--runs-per-day", "0"], "--runs-per-day: must be > 0"),
])
def test_bad_input_exit_2(tmp_path, args, text):
    base = {"--candidates": "SA", "--budget-eur": "1000000"}
    for k in args[::2]:
        base.pop(k, None)
    argv = ["optimise", "storage", scenario(tmp_path), "--out", str(tmp_path / "o"), "--kinds", "battery"]
    argv += [x for kv in base.items() for x in kv] + args
    r = CliRunner().invoke(app, argv)
    assert r.exit_code == 2, r.output
    assert text in r.output and "Traceback" not in r.output, r.output
    assert not (tmp_path / "o" / "storage.json").exists()


def test_unreadable_scenario_exit_2(tmp_path):
    r = CliRunner().invoke(app, ["optimise", "storage", str(tmp_path / "none.yaml"), "--candidates", "SA",
                                 "--budget-eur", "1e6", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "none.yaml" in r.output


def test_npv_objective_math_is_finite(case):
    _, ex, _ = case
    assert all(math.isfinite(r["npv_eur"]) for r in ex.evaluated)
