"""Benchmark: the bundled scenarios timed as a user runs them, ``railnet run FILE --out DIR --no-plot``.

Each case is one ``railnet run`` process (a warm-up run first, so numba's kernel cache is loaded rather than
compiled); the figures are read from its summary.json: ``wall_s`` (the engine's wall time, scenario loaded to files
written), ``traffic_s`` (simulated time from the first departure to the end of the run) and ``real_time_factor``
(traffic_s / wall_s: the idle hours before the first departure, which the clock jumps, do not count), beside the
whole process's wall time. The peak with the thesis's three batteries (the storage list of
timetables/thesis/etr1000_oneway_sim1.yaml) is built from the bundled peak. Prints a table and, with ``--json``, one
JSON line per case. No timing is asserted anywhere.

    python benchmarks/bench_bundled.py
    python benchmarks/bench_bundled.py --only direttissima_peak --repeat 3
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
TT = ROOT / "timetables"


def _variant(base: Path, out: Path, name: str, signalling: bool, batteries: bool) -> Path:
    """The bundled scenario ``base`` with signalling on or off and optionally the thesis's batteries."""
    scn = yaml.safe_load(base.read_text())
    scn["topology"] = str(ROOT / "topologies" / f"{scn['topology']}.yaml") if not str(
        scn["topology"]).endswith(".yaml") else str((base.parent / scn["topology"]).resolve())
    scn["signalling"] = {**(scn.get("signalling") or {}), "enabled": signalling}
    if batteries:
        scn["storage"] = yaml.safe_load((TT / "thesis" / "etr1000_oneway_sim1.yaml").read_text())["storage"]
    p = out / f"{name}.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return p


def cases(tmp: Path) -> list[tuple[str, Path]]:
    peak = TT / "direttissima_peak.yaml"
    return [
        ("direttissima_peak, no signalling", _variant(peak, tmp, "peak_nosig", False, False)),
        ("direttissima_peak, signalling", peak),
        ("direttissima_peak + 3 batteries, no signalling", _variant(peak, tmp, "peak_bat_nosig", False, True)),
        ("direttissima_peak + 3 batteries, signalling", _variant(peak, tmp, "peak_bat_sig", True, True)),
        ("direttissima_dense (signalling)", TT / "signalling" / "direttissima_dense.yaml"),
        ("firenze_station_hour", TT / "firenze_station_hour.yaml"),
        ("direttissima_day", TT / "direttissima_day.yaml"),
    ]


def run_once(path: Path, out: Path) -> dict:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "from cli import main; main()", "run", str(path), "--out", str(out),
                    "--no-plot"], cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    process_s = time.perf_counter() - t0
    s = json.loads((out / "summary.json").read_text())
    return {"wall_s": s["wall_s"], "process_s": process_s, "traffic_s": s.get("traffic_s", s["simulated_s"]),
            "idle_s": s.get("idle_s", 0.0), "real_time_factor": s["real_time_factor"],
            "simulated_s": s["simulated_s"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", default=[], help="run the cases whose name contains this text")
    ap.add_argument("--repeat", type=int, default=1, help="runs per case (the fastest is reported)")
    ap.add_argument("--json", action="store_true", help="one JSON line per case")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        rows = []
        for name, path in cases(tmp):
            if a.only and not any(o in name for o in a.only):
                continue
            run_once(path, tmp / "warm")  # loads (or compiles) the kernels this case needs
            best = min((run_once(path, tmp / f"run{k}") for k in range(max(a.repeat, 1))), key=lambda r: r["wall_s"])
            rows.append({"case": name, **best})
            if a.json:
                print(json.dumps(rows[-1]))
    print(f"{'bundled scenario':<48} {'wall_s':>8} {'process_s':>9} {'traffic_s':>9} {'idle_s':>8} {'RTF':>8}")
    for r in rows:
        print(f"{r['case']:<48} {r['wall_s']:8.2f} {r['process_s']:9.2f} {r['traffic_s']:9.0f} {r['idle_s']:8.0f} "
              f"{r['real_time_factor']:8.0f}x")


if __name__ == "__main__":
    main()
