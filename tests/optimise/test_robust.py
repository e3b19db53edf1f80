"""Robust optimisation under delays (issue 24): candidates scored on K seeded runs with common random numbers,
the objective a mean or a quantile, the deterministic and robust answers side by side."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml
from tiny_line import scenario
from typer.testing import CliRunner

import railnet
from cli import app
from railnet.optimise.robust import RobustSpec, perturbed
from railnet.optimise.storage import PlacementProblem, optimise
from railnet.optimise.storage_model import parse_sites, parse_sizes
from railnet.optimise.storage_value import Economics

DELAYS = {"entry": {"probability": 1.0, "distribution": "exponential", "mean_s": 40.0}}


def _with_delays(tmp) -> str:
    path = scenario(tmp)
    doc = yaml.safe_load(open(path))
    doc["delays"] = DELAYS
    with open(path, "w") as f:
        yaml.safe_dump(doc, f)
    return path


@pytest.fixture(scope="module")
def robust(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("robust")
    path = _with_delays(tmp)
    topo = railnet.load_scenario(path).topology
    kw = {"workers": 1, "cache_dir": tmp / "cache", "progress": False}

    def run(spec):
        prob = PlacementProblem(path, parse_sites("SB", topo), parse_sizes(["battery=392/4", "reversible=2"],
                                                                           ["battery", "reversible"]),
                                1.0e6, Economics(runs_per_day=15), robust=spec)
        return prob, optimise(prob, method="exhaustive", **kw)
    return path, run(RobustSpec(3, 9)), run(RobustSpec(3, 9, quantile=0.0)), run(None)


def test_same_draws_for_every_candidate(robust):
    path = robust[0]
    scn = railnet.load_scenario(path)
    with_dev = replace(scn, spec=scn.spec.model_copy(update={"storage": [], "replace_storage": True}))
    case = {"delays_seed": 9, "delays_run": 1}
    a, b = perturbed(scn, case), perturbed(with_dev, case)
    assert [r.depart_s for r in a.spec.runs] == [r.depart_s for r in b.spec.runs]
    assert [r.depart_s for r in a.spec.runs] != [r.depart_s for r in scn.spec.runs]


def test_robust_answer_beside_the_deterministic(robust):
    _, (prob, out), (_, q0), (_, det) = robust
    assert out.simulations == 3 * (1 + 3)  # none, battery, reversible: each deterministic + 3 with delays
    for r in out.evaluated:
        assert r["saving_kwh_per_run"] == r["robust_saving_kwh_per_run"]
        assert r["delayed_saving_p5_kwh"] <= r["delayed_saving_mean_kwh"] <= r["delayed_saving_p95_kwh"]
    assert out.deterministic_best is not None
    # the deterministic figures inside the robust study are those of the plain deterministic optimiser
    by_label = {r["label"]: r for r in det.evaluated}
    for r in out.evaluated:
        assert r["deterministic_saving_kwh_per_run"] == pytest.approx(by_label[r["label"]]["saving_kwh_per_run"],
                                                                      abs=1e-9)
    assert out.deterministic_best["config"] == det.best["config"]
    # quantile 0: the worst of the paired savings, never above the mean
    by = lambda r: r["label"]  # noqa: E731
    for a, b in zip(sorted(q0.evaluated, key=by), sorted(out.evaluated, key=by), strict=True):
        assert a["robust_saving_kwh_per_run"] <= b["robust_saving_kwh_per_run"] + 1e-12
    assert any(np.isfinite(r["robust_saving_kwh_per_run"]) and r["config"] for r in out.evaluated)


def test_cli_robust_storage_and_bad_options(tmp_path):
    path = _with_delays(tmp_path)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["optimise", "storage", path, "--candidates", "SB", "--budget-eur", "1000000",
                                 "--kinds", "reversible", "--sizes", "reversible=2", "--out", str(out),
                                 "--delays-runs", "2", "--delays-seed", "4"])
    assert r.exit_code == 0, r.output
    assert "robust (2 runs with delays" in r.output and "deterministic answer" in r.output
    doc = json.loads((out / "storage.json").read_text())
    assert doc["robust"]["runs"] == 2 and doc["robust"]["robust"]["label"]
    for bad, opt in ((["--delays-runs", "-1"], "--delays-runs"), (["--delays-quantile", "0.5"], "--delays-quantile"),
                     (["--delays-runs", "2", "--delays-quantile", "1.5"], "--delays-quantile")):
        r = CliRunner().invoke(app, ["optimise", "storage", path, "--candidates", "SB", "--budget-eur", "1000000",
                                     "--out", str(out), *bad])
        assert r.exit_code == 2 and opt in r.output and "Traceback" not in r.output, r.output


def test_robust_timetable_reports_both_answers(tmp_path):
    from pathlib import Path

    src = Path(__file__).parents[1] / "data" / "optimise" / "tiny_timetable.yaml"
    doc = yaml.safe_load(src.read_text())
    doc["delays"] = {"entry": {"probability": 1.0, "mean_s": 60.0}}
    path = tmp_path / "tt.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["optimise", "timetable", str(path), "--vars", "braking", "--bounds",
                                 "braking=0.4:0.9", "--budget-evals", "3", "--min-headway-s", "120",
                                 "--delays-runs", "2", "--delays-seed", "3", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "robust answer" in r.output and "deterministic answer" in r.output
    rob = json.loads((out / "robust.json").read_text())
    assert rob["runs"] == 2 and len(rob["robust"]["delayed_net_kwh"]) == 2
    assert rob["robust"]["robust_net_kwh"] == pytest.approx(np.mean(rob["robust"]["delayed_net_kwh"]))
