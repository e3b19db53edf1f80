"""Benchmark: ``railnet study delays`` on the bundled day (timetables/direttissima_day.yaml) with 1 and 2 local
workers and on a Dask LocalCluster of 2 workers (``--dask-local``), each from an empty study cache (the numba kernel
cache warm: a warm-up run first). Prints the wall times and the ratios against 1 worker; no timing is asserted.

``--peak-batteries OUT`` instead writes the bundled peak with the thesis's three batteries (the storage list of
timetables/thesis/etr1000_oneway_sim1.yaml, as benchmarks/bench_bundled.py builds it) to OUT/peak_batteries.yaml
and runs the delays study of docs/studies.md on it with ``--saving``.

    python benchmarks/bench_delays.py --runs 100
    python benchmarks/bench_delays.py --peak-batteries out/peak_bat --runs 40 --seed 1
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
TT = ROOT / "timetables"


def study(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "from cli import main; main()", "study", "delays", *args], cwd=ROOT,
                   check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def peak_batteries(out: Path) -> Path:
    scn = yaml.safe_load((TT / "direttissima_peak.yaml").read_text())
    scn["topology"] = str(ROOT / "topologies" / f"{scn['topology']}.yaml")
    scn["storage"] = yaml.safe_load((TT / "thesis" / "etr1000_oneway_sim1.yaml").read_text())["storage"]
    scn["name"] = "direttissima_peak_batteries"
    out.mkdir(parents=True, exist_ok=True)
    p = out / "peak_batteries.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return p


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--scenario", default=str(TT / "direttissima_day.yaml"))
    ap.add_argument("--peak-batteries", type=Path, default=None)
    ap.add_argument("--workers", type=int, default=2, help="the run on the cluster and on the pool")
    a = ap.parse_args()
    if a.peak_batteries is not None:
        p = peak_batteries(a.peak_batteries)
        wall = study([str(p), "--runs", str(a.runs), "--seed", str(a.seed), "--saving", "--workers",
                      str(a.workers), "--out", str(a.peak_batteries / "study")])
        print(f"delays study of {p} with --saving: {a.runs} runs in {wall:.1f} s; "
              f"{a.peak_batteries / 'study' / 'delays_summary.csv'}")
        return
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        study([a.scenario, "--runs", "1", "--out", str(tmp / "warm")])
        rows = []
        for name, extra in (("1 worker", ["--workers", "1"]), (f"{a.workers} workers", ["--workers", str(a.workers)]),
                            (f"--dask-local {a.workers} workers", ["--dask-local", "--workers", str(a.workers)])):
            out = tmp / name.replace(" ", "_")
            wall = study([a.scenario, "--runs", str(a.runs), "--seed", str(a.seed), "--out", str(out), *extra])
            summary = (out / "delays_summary.csv").read_text()
            rows.append({"case": name, "runs": a.runs, "wall_s": wall, "summary": summary})
            shutil.rmtree(out / "cache", ignore_errors=True)
    same = len({r["summary"] for r in rows}) == 1
    for r in rows:
        print(json.dumps({"case": r["case"], "runs": r["runs"], "wall_s": round(r["wall_s"], 1),
                          "speedup_vs_1": round(rows[0]["wall_s"] / r["wall_s"], 2)}))
    print(f"same distributions on every backend: {same}")


if __name__ == "__main__":
    main()
