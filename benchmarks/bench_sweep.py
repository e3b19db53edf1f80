"""Benchmark: cases per second of ``railnet.sweep.run_cases`` with 1 worker (in-process) and a 2-process pool.

Case: the bundled single-train scenario timetables/single/etr1000_direttissima.yaml (ETR 1000, Firenze - Roma on
the Direttissima's DC network), the first ``--until-s`` seconds (default 600 s at dt 0.5 s), with the ETR 1000's
traction power varied between 6.0 and 9.8 MW across cases; each case returns the train's traction energy and
distance run. No cache: every case is computed. Warm-up first: one in-process case (loads or compiles the numba
kernels) and one 2-case pool run (starts the fork server, once per process). Each worker count then runs N and 2N
cases: ``wall_s_*`` is the 2N run, as a user pays it (a new pool each call: its workers start and load the kernels
from numba's cache); ``cases_per_s_*`` is the steady rate N / (wall(2N) - wall(N)), which leaves the pool start
out. Run: ``python benchmarks/bench_sweep.py [--cases 8] [--until-s 600]``; prints JSON.
The figures depend on how busy the machine is: the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pool_rate import warm_up, worker_rates  # noqa: E402

from railnet.sweep import case_function, scenario_files  # noqa: E402

SCENARIO = ROOT / "timetables" / "single" / "etr1000_direttissima.yaml"


@case_function(version="1")
def etr1000_run(case: dict[str, Any]) -> dict[str, float]:
    """One short run with the ETR 1000's traction power set to ``traction_power_kw``."""
    import railnet
    from railnet.physics.vehicle import VehicleParams

    scn = railnet.load_scenario(case["scenario"])
    ref = scn.spec.vehicles["etr1000"]
    scn.vehicles["etr1000"] = VehicleParams.from_model(scn.vehicle_models["etr1000"], ref.supply_system,
                                                       case["traction_power_kw"] * 1e3, None)
    res = railnet.simulate(scn, until_s=case["until_s"])
    pos = res.trains["position_m"]
    return {"traction_power_kw": case["traction_power_kw"], "traction_kwh": res.summary["energy_kwh"]["traction"],
            "distance_m": float(pos.iloc[-1] - pos.iloc[0])}


def cases(n: int, until_s: float) -> list[dict[str, Any]]:
    files = scenario_files(SCENARIO)
    return [{"scenario": str(SCENARIO), "until_s": until_s, "files": files,
             "traction_power_kw": round(6000.0 + 3800.0 * i / max(n - 1, 1), 1)} for i in range(n)]


def run_bench(n_cases: int = 8, until_s: float = 600.0) -> dict[str, Any]:
    todo = cases(2 * n_cases, until_s)
    warm_up(etr1000_run, todo)
    out: dict[str, Any] = {"cases_n": n_cases, "until_s": until_s, "cpus": len(os.sched_getaffinity(0)),
                           "load_average_1min_before": round(os.getloadavg()[0], 2)}
    rates, results = worker_rates(etr1000_run, todo, n_cases, unit="cases")
    out.update(rates)
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    out["same_results"] = results[1] == results[2]
    out["traction_kwh_range"] = [round(results[1][0]["traction_kwh"], 1), round(results[1][-1]["traction_kwh"], 1)]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=8, help="N (the second run has 2N)")
    ap.add_argument("--until-s", type=float, default=600.0)
    args = ap.parse_args()
    print(json.dumps(run_bench(args.cases, args.until_s), indent=2))


if __name__ == "__main__":
    main()
