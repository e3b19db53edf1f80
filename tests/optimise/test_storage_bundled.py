"""On the bundled thesis scenario (etr1000_oneway_sim1: two ETR 1000 braking together in adjacent spans), three
thesis batteries (784 kWh) at the spans' substations: each added battery is worth less than the one before (the
thesis's "a third battery adds little" as a measured result). Slow: about 15 simulations of a 635 s run."""

from __future__ import annotations

from pathlib import Path

import pytest

import railnet
from railnet.optimise.storage import PlacementProblem, optimise
from railnet.optimise.storage_model import parse_sites, parse_sizes
from railnet.optimise.storage_value import Economics

SCENARIO = Path(__file__).resolve().parents[2] / "timetables" / "thesis" / "etr1000_oneway_sim1.yaml"


@pytest.mark.slow
def test_marginal_value_of_batteries_decreases(tmp_path):
    topo = railnet.load_scenario(SCENARIO).topology
    prob = PlacementProblem(str(SCENARIO), parse_sites("SSE05,SSE06,SSE07", topo),
                            parse_sizes(["battery=784.4/12"], ["battery"]), 1.5e6, Economics(runs_per_day=15))
    out = optimise(prob, method="milp", workers=2, cache_dir=tmp_path, progress=False)
    m = out.marginal
    assert [r["step"] for r in m] == [1, 2, 3]
    sav = [r["marginal_saving_kwh_per_run"] for r in m]
    assert sav[0] > sav[1] > sav[2] and sav[2] < 0.5 * sav[0], sav
    assert m[0]["site"] == "SSE06"  # between the two braking trains
