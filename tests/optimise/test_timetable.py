"""Timetable optimisation end to end: on a small scenario the optimised timetable uses less substation energy
(net of storage) than the base, keeps every headway and bound, and is written as a scenario that runs to the same
energy; bad options exit 2 before any simulation. The bundled peak is a slow test."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

import railnet
from cli import app
from railnet.optimise.timetable import Settings, optimise_timetable
from railnet.optimise.timetable_output import SCENARIO_FILE, write_all
from railnet.optimise.timetable_search import RunOptions
from railnet.optimise.timetable_vars import apply_changes, check_feasible, parse_bounds

TINY = Path(__file__).parents[1] / "data" / "optimise" / "tiny_timetable.yaml"
runner = CliRunner()


@pytest.fixture(scope="module")
def tiny_outcome(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt_tiny")
    st = Settings(kinds=("braking",), bounds=parse_bounds(["braking=0.4:0.9"]), budget_evals=3, seed=3,
                  method="pattern", min_headway_s=120.0,
                  options=RunOptions(workers=1, cache_dir=str(out / "cache")))
    outcome = optimise_timetable(TINY, st)
    return outcome, write_all(outcome, out), out


def test_optimised_timetable_uses_less_substation_energy(tiny_outcome):
    outcome, summ, _ = tiny_outcome
    base, best = outcome.base_detail, outcome.best_detail
    assert best["substations_net_kwh"] < base["substations_net_kwh"]
    saving = summ["saving"]
    assert saving["substations_net_kwh"] == pytest.approx(base["substations_net_kwh"] - best["substations_net_kwh"])
    assert 0 < saving["substations_net_pct"] < 100
    assert summ["evaluations"]["simulated"] <= 3
    assert check_feasible(outcome.prob, outcome.best.changes) == []


def test_outputs_are_complete_and_the_scenario_runs_to_the_same_energy(tiny_outcome):
    outcome, summ, out = tiny_outcome
    for name in ("summary.json", "services.csv", "evaluations.csv", "pairs_base.csv", "pairs_optimised.csv",
                 "report.html", "convergence.png", "saving.png", "pairs.png", SCENARIO_FILE):
        assert (out / name).is_file(), name
    assert json.loads((out / "summary.json").read_text())["feasible"] is True
    sv = pd.read_csv(out / "services.csv")
    assert list(sv["service_id"]) == ["A", "B"]
    scn = railnet.load_scenario(out / SCENARIO_FILE)
    expected = apply_changes(outcome.scenario.spec.runs, outcome.prob.services, outcome.best.changes)
    assert [r.model_dump() for r in scn.spec.runs] == [r.model_dump() for r in expected]
    res = railnet.simulate(scn, record=False)
    assert res.summary["energy_kwh_net"]["substations_net"] == pytest.approx(
        outcome.best_detail["substations_net_kwh"], rel=1e-9)


@pytest.mark.parametrize(("args", "needle"), [
    (["--services", "Z9"], "unknown service 'Z9'"),
    (["--bounds", "offsets=30:-30"], "empty bounds"),
    (["--bounds", "braking=nan:0.5", "--vars", "braking"], "finite"),
    (["--min-headway-s", "nan"], "finite"),
    (["--bounds", "offsets=-90000:-80000"], "every candidate is infeasible"),
    (["--vars", "speed"], "unknown variable"),
    (["--budget-evals", "1"], "at least 2"),
])
def test_bad_input_exits_2_without_output(tmp_path, args, needle):
    out = tmp_path / "o"
    r = runner.invoke(app, ["optimise", "timetable", str(TINY), "--out", str(out), *args])
    assert r.exit_code == 2, r.output
    assert needle in r.output
    assert "Traceback" not in r.output
    assert not (out / "summary.json").exists()


@pytest.mark.slow
def test_bundled_peak_saves_energy(tmp_path):
    """Per pattern leg (2 legs): offsets and braking on the 72-service Direttissima peak."""
    peak = Path(railnet.__file__).parents[1] / "timetables" / "direttissima_peak.yaml"
    st = Settings(kinds=("offsets", "braking"), bounds=parse_bounds(["offsets=-120:120", "braking=0.4:0.9"]),
                  per="pattern", budget_evals=12, seed=1, method="de",
                  options=RunOptions(workers=2, cache_dir=str(tmp_path / "cache")))
    outcome = optimise_timetable(peak, st)
    summ = write_all(outcome, tmp_path)
    assert summ["saving"]["substations_net_kwh"] > 0
    assert check_feasible(outcome.prob, outcome.best.changes) == []
    assert railnet.load_scenario(tmp_path / SCENARIO_FILE).spec.runs


def test_a_rerun_resumes_from_the_cache_and_gives_the_same_answer(tiny_outcome):
    outcome, _, out = tiny_outcome
    cache = out / "cache"
    before = sorted(p.name for p in cache.rglob("*.pkl"))
    again = optimise_timetable(TINY, outcome.settings)
    assert sorted(p.name for p in cache.rglob("*.pkl")) == before  # nothing recomputed
    assert again.best.changes == outcome.best.changes
    assert again.best_detail["substations_net_kwh"] == outcome.best_detail["substations_net_kwh"]


def test_differential_evolution_is_never_worse_than_the_base(tmp_path):
    st = Settings(kinds=("offsets", "braking"), bounds=parse_bounds([]), budget_evals=6, seed=2, method="de",
                  min_headway_s=120.0, options=RunOptions(workers=1, cache_dir=str(tmp_path / "cache")))
    o = optimise_timetable(TINY, st)
    assert o.simulated <= 6
    assert o.best.objective <= o.base.objective
    assert check_feasible(o.prob, o.best.changes) == []
    assert len({h.generation for h in o.history}) >= 2  # the base, then one batch per DE generation
