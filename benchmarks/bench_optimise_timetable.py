"""Benchmark: timetable-optimisation evaluations per second with 1 worker (in-process) and a 2-process pool, and
the wall time of an optimisation.

Evaluations: ``railnet.optimise.timetable_eval.evaluate_case`` on the two-service scenario of the tests
(tests/data/optimise/tiny_timetable.yaml: two E464 + 5 Vivalto regional services crossing at Bologna San Vitale on
the bundled Bologna - Rimini line), each candidate a different braking deceleration and departure offset, as one
generation of the optimiser submits them (one ``run_cases`` batch, no cache: every case is computed). Warm-up
first (kernels loaded, fork server started). Each worker count runs N and 2N candidates; ``evals_per_s_*`` is the
steady rate N / (wall(2N) - wall(N)) (the pool start left out), ``wall_s_*_2n`` the 2N batch as a user pays it.
With ``--optimise SCENARIO`` it also times a whole optimisation (``--per pattern --vars offsets,braking``, DE,
``--budget-evals``, 2 workers). Run: ``python benchmarks/bench_optimise_timetable.py [--cases 6]
[--optimise timetables/direttissima_peak.yaml --budget-evals 12]``; prints JSON. The figures depend on how busy
the machine is: the load average is printed beside them. Section plans are not kept on disk between runs
(``RAILNET_PLAN_CACHE=0``, see the comment below).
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
# section plans kept in memory for each run only: otherwise the first worker count's runs would store on disk the
# plans the second one then reads, and the comparison would be unfair (set RAILNET_PLAN_CACHE=1 to time with them)
os.environ.setdefault("RAILNET_PLAN_CACHE", "0")

from pool_rate import warm_up, worker_rates  # noqa: E402

from railnet.optimise.timetable_eval import evaluate_case  # noqa: E402
from railnet.sweep import scenario_files  # noqa: E402

SCENARIO = ROOT / "tests" / "data" / "optimise" / "tiny_timetable.yaml"


def cases(n: int) -> list[dict[str, Any]]:
    files = [str(f) for f in scenario_files(SCENARIO)]
    out = []
    for i in range(n):
        b = round(0.4 + 0.5 * i / max(n - 1, 1), 3)
        ch = {"A": {"offset_s": float(10 * i), "dwell_s": [], "coasting_pct": 0.0, "braking_mps2": b},
              "B": {"offset_s": 0.0, "dwell_s": [], "coasting_pct": 0.0, "braking_mps2": b}}
        out.append({"scenario": str(SCENARIO), "changes": ch, "files": files})
    return out


def bench_evaluations(n: int) -> dict[str, Any]:
    todo = cases(2 * n)
    warm_up(evaluate_case, todo)
    out: dict[str, Any] = {"candidates_n": n, "cpus": len(os.sched_getaffinity(0)),
                           "load_average_1min_before": round(os.getloadavg()[0], 2)}
    rates, results = worker_rates(evaluate_case, todo, n)
    out.update(rates)
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    out["same_results"] = [r["substations_net_kwh"] for r in results[1]] == [r["substations_net_kwh"]
                                                                              for r in results[2]]
    return out


def bench_optimisation(scenario: str, budget: int) -> dict[str, Any]:
    from railnet.optimise.timetable import Settings, optimise_timetable
    from railnet.optimise.timetable_output import summary
    from railnet.optimise.timetable_search import RunOptions
    from railnet.optimise.timetable_vars import parse_bounds

    with tempfile.TemporaryDirectory() as tmp:
        st = Settings(kinds=("offsets", "braking"), bounds=parse_bounds([]), per="pattern", budget_evals=budget,
                      seed=1, method="de", options=RunOptions(workers=2, cache_dir=str(Path(tmp) / "cache")))
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        outcome = optimise_timetable(scenario, st)
        wall = time.perf_counter() - t0
        s = summary(outcome)
    return {"scenario": scenario, "budget_evals": budget, "wall_s": round(wall, 1),
            "simulated": s["evaluations"]["simulated"], "saving_kwh": round(s["saving"]["substations_net_kwh"], 1),
            "saving_pct": round(s["saving"]["substations_net_pct"], 3),
            "lateness_vs_base_min": round(s["punctuality_cost"]["lateness_vs_base_min"], 1),
            "load_average_1min_before": round(load0, 2), "load_average_1min_after": round(os.getloadavg()[0], 2)}


def compare_methods(budget: int, workers: int) -> dict[str, Any]:
    """DE against the compass search on the tiny scenario (offsets and braking per service, 4 variables): the best
    objective after each evaluation [kWh]."""
    from railnet.optimise.timetable import Settings, optimise_timetable
    from railnet.optimise.timetable_search import RunOptions
    from railnet.optimise.timetable_vars import parse_bounds

    out: dict[str, Any] = {"scenario": str(SCENARIO.relative_to(ROOT)), "budget_evals": budget}
    for method in ("de", "pattern"):
        with tempfile.TemporaryDirectory() as tmp:
            st = Settings(kinds=("offsets", "braking"), bounds=parse_bounds([]), budget_evals=budget, seed=1,
                          method=method, min_headway_s=120.0,
                          options=RunOptions(workers=workers, cache_dir=str(Path(tmp) / "cache")))
            t0 = time.perf_counter()
            o = optimise_timetable(SCENARIO, st)
            best, curve = float("inf"), []
            for h in o.history:
                if h.feasible:
                    best = min(best, h.objective)
                curve.append(round(best, 2))
            out[method] = {"base_kwh": round(o.base.objective, 2), "best_kwh": round(o.best.objective, 2),
                           "saving_pct": round(100 * (o.base.objective - o.best.objective) / o.base.objective, 2),
                           "simulated": o.simulated, "best_after_each_candidate": curve,
                           "wall_s": round(time.perf_counter() - t0, 1)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=6, help="N (the second batch has 2N)")
    ap.add_argument("--optimise", default=None, help="also time an optimisation of this scenario")
    ap.add_argument("--budget-evals", type=int, default=12)
    ap.add_argument("--compare", type=int, default=0, help="also compare DE and compass search with this budget")
    ap.add_argument("--skip-rate", action="store_true", help="skip the evaluations-per-second measurement")
    args = ap.parse_args()
    out: dict[str, Any] = {} if args.skip_rate else {"evaluations": bench_evaluations(args.cases)}
    if args.compare:
        out["methods"] = compare_methods(args.compare, 2)
    if args.optimise:
        out["optimisation"] = bench_optimisation(args.optimise, args.budget_evals)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
