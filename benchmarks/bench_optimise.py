"""Benchmark: storage-optimiser evaluations per second with 1 worker (in-process) and a 2-process pool, and the
wall time of one optimisation on a bundled case.

Evaluations: :func:`railnet.optimise.storage.storage_case` on the bundled thesis scenario
timetables/thesis/etr1000_oneway_sim1.yaml (two ETR 1000, 635 s, 18 substations), each case one battery of a
different size (200-800 kWh, 4 MW) at SSE06; no cache, so every case is simulated. Warm-up first (kernels loaded
in this process, fork server started). Each worker count runs N and 2N cases: ``evals_per_s_*`` is the steady
rate N / (wall(2N) - wall(N)) (pool start left out), ``wall_s_*_2n`` the 2N run as a user pays it.

Optimisation: ``optimise()`` on the same scenario, candidates SSE05, SSE06, SSE07, options battery 392/2 MW and
784/4 MW and a 2 MW reversible substation, budget 1.5 MEUR (MILP + greedy path), fresh cache, 2 workers.

Run: ``python benchmarks/bench_optimise.py [--cases 6]``; prints JSON with the load average beside the figures
(the machine may be shared: figures move with its load).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pool_rate import warm_up, worker_rates  # noqa: E402

from railnet.optimise.storage import PlacementProblem, optimise, storage_case  # noqa: E402
from railnet.optimise.storage_model import Option, Site, device_doc, parse_sites, parse_sizes  # noqa: E402
from railnet.optimise.storage_value import Economics  # noqa: E402
from railnet.sweep import scenario_files  # noqa: E402

SCENARIO = ROOT / "timetables" / "thesis" / "etr1000_oneway_sim1.yaml"


def cases(n: int) -> list[dict[str, Any]]:
    files = scenario_files(SCENARIO)
    site = Site("SSE06", substation="SSE06")
    return [{"scenario": str(SCENARIO), "keep_storage": False, "dt_s": None, "files": files,
             "devices": [device_doc("B_SSE06", site, Option("battery", round(200.0 + 600.0 * i / max(n - 1, 1), 1),
                                                             4e6))]} for i in range(n)]


def run_bench(n_cases: int = 6) -> dict[str, Any]:
    todo = cases(2 * n_cases)
    warm_up(storage_case, todo)
    out: dict[str, Any] = {"scenario": str(SCENARIO.relative_to(ROOT)), "cases_n": n_cases,
                           "cpus": len(os.sched_getaffinity(0)),
                           "load_average_1min_before": round(os.getloadavg()[0], 2)}
    rates, results = worker_rates(storage_case, todo, n_cases)
    out.update(rates)
    out["same_results"] = results[1] == results[2]
    from railnet import load_scenario

    topo = load_scenario(SCENARIO).topology
    prob = PlacementProblem(str(SCENARIO), parse_sites("SSE05,SSE06,SSE07", topo),
                            parse_sizes(["battery=392.2/2,784.4/4", "reversible=2"], ["battery", "reversible"]),
                            1.5e6, Economics(runs_per_day=15))
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = optimise(prob, method="milp", workers=2, cache_dir=tmp, progress=False)
        out["optimisation_wall_s"] = round(time.perf_counter() - t0, 1)
    out["optimisation_simulations"] = res.simulations
    out["optimisation_best"] = res.best["label"]
    out["optimisation_marginal_kwh"] = [round(r["marginal_saving_kwh_per_run"], 1) for r in res.marginal]
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=6, help="N (the second run has 2N)")
    args = ap.parse_args()
    print(json.dumps(run_bench(args.cases), indent=2))


if __name__ == "__main__":
    main()
