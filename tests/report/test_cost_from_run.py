"""``railnet cost --from-run``: each battery's energy and cycles taken from a run directory."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from cli import app
from railnet.studies.cost import CostInputs, cost_analysis

runner = CliRunner()


def _cli_json(*args: str) -> dict:
    r = runner.invoke(app, ["cost", *args, "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_from_run_takes_each_batterys_energy_and_cycles(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    dev = summary["storage"]["devices"]["B1"]
    r = _cli_json("--from-run", str(run_dir), "--runs-per-day", "40")
    by_hand = cost_analysis(CostInputs(recovered_energy_j=dev["charge_kwh"] * 3.6e6, cycles_per_day=40.0,
                                       nominal_voltage_v=dev["nominal_voltage_v"], stack_capacity_ah=dev["capacity_ah"],
                                       stacks_parallel=1, efc_per_cycle=dev["equivalent_full_cycles"]))
    assert r["devices"]["B1"] == pytest.approx(by_hand)
    assert r["lifetime_saving_mwh"] == pytest.approx(by_hand["lifetime_saving_mwh"])
    bad = runner.invoke(app, ["cost", "--from-run", str(run_dir), "--runs-per-day", "40", "--device", "nope"])
    assert bad.exit_code == 2 and "B1" in bad.stderr
