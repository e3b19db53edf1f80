"""Peak memory of `railnet run` against simulated time: a periodic ETR 1000 service on the Direttissima.

Writes a scenario with ETR 1000 runs every ``--every-min`` minutes each way (Firenze SMN -> Roma Termini on
track 1, Roma Termini -> Firenze SMN on track 2, non-stop, minimum running time) departing during ``--hours``
hours from 06:00, runs `railnet run` on it in a child process for each duration and reports the child's peak
resident memory (``ru_maxrss`` from ``os.wait4``), wall time and table sizes. With streamed outputs the peak
should not grow with simulated time (issue 8: whole day <= 500 MB, 3 h and 16 h within 10 %).

Measured 2026-12-16 on the 2-core development machine (dt 1 s, DC network, Parquet, no signalling), three runs
each: 3 h (72 runs) 363-369 MB, 16 h (384 runs) 375-382 MB peak RSS, +3.0-3.5 % (before this: 3 h 459-490 MB,
16 h 488-529 MB, +0 to +10 % from run to run: see docs/performance.md, "Peak memory of a day"); before
streaming, 3 h took 604 MB. About 210 MB of it is the interpreter with numpy/pandas/pyarrow/numba/scipy imported,
about 180 MB numba's runtime and the loaded compiled code, about 20 MB matplotlib for speed_forces.png.

    python benchmarks/bench_memory.py                      # 3 h and 16 h, every 5 min, DC network, parquet
    python benchmarks/bench_memory.py --hours 3 16 --format csv --signalling
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent


def scenario(hours: float, every_min: float, dt_s: float, signalling: bool) -> dict:
    """Runs departing every ``every_min`` min each way from 06:00 for ``hours`` h (last departure before the end)."""
    runs = []
    t0 = 6 * 3600.0
    n = int(round(hours * 60.0 / every_min))
    for k in range(n):
        t = t0 + k * every_min * 60.0
        hhmm = f"{int(t // 3600):02d}{int(t % 3600 // 60):02d}"
        runs.append({"id": f"FR_{hhmm}_FI_RM", "vehicle": "etr1000", "track": "1", "depart_s": t,
                     "profile": {"kind": "timetable", "from": "Firenze SMN", "to": "Roma Termini", "stops": []}})
        runs.append({"id": f"FR_{hhmm}_RM_FI", "vehicle": "etr1000", "track": "2", "depart_s": t,
                     "profile": {"kind": "timetable", "from": "Roma Termini", "to": "Firenze SMN", "stops": []}})
    scn = {"name": f"direttissima_every{every_min:g}min_{hours:g}h", "topology": "direttissima", "dt_s": dt_s,
           "vehicles": {"etr1000": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800}},
           "runs": runs}
    if signalling:
        scn["signalling"] = {"enabled": True}
    return scn


def run_one(path: Path, out: Path, fmt: str) -> dict:
    """`railnet run` in a child process: its peak RSS [MB] (ru_maxrss, kB on Linux), wall time [s], summary."""
    cmd = [sys.executable, "-c", "import sys; from cli import main; sys.argv[0] = 'railnet'; main()",
           "run", str(path), "--out", str(out), "--format", fmt]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    stdout, stderr = proc.stdout.read(), proc.stderr.read()  # type: ignore[union-attr]
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"railnet run failed:\n{stdout.decode()}\n{stderr.decode()}")
    summary = json.loads((out / "summary.json").read_text())
    sizes = {p.name: p.stat().st_size for p in out.iterdir() if p.is_file()}
    return {"peak_rss_mb": ru.ru_maxrss / 1024.0, "wall_s": wall, "summary": summary, "sizes": sizes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, nargs="+", default=[3.0, 16.0])
    ap.add_argument("--every-min", type=float, default=5.0)
    ap.add_argument("--dt", type=float, default=1.0)
    ap.add_argument("--format", default="parquet", choices=["parquet", "csv"])
    ap.add_argument("--signalling", action="store_true")
    ap.add_argument("--keep", type=Path, help="keep scenarios and outputs under this directory")
    a = ap.parse_args()
    base = a.keep or Path(tempfile.mkdtemp(prefix="railnet-bench-memory-"))
    base.mkdir(parents=True, exist_ok=True)
    rows = []
    for h in a.hours:
        p = base / f"scenario_{h:g}h.yaml"
        p.write_text(yaml.safe_dump(scenario(h, a.every_min, a.dt, a.signalling), sort_keys=False))
        r = run_one(p, base / f"out_{h:g}h", a.format)
        s = r["summary"]
        rows.append((h, r))
        print(f"{h:5.1f} h: {len(s['trains'])} runs, simulated {s['simulated_s']:.0f} s in {s['steps']} steps, "
              f"peak RSS {r['peak_rss_mb']:.0f} MB, wall {r['wall_s']:.1f} s (run {s['wall_s']:.1f} s), "
              f"trains table {r['sizes'].get('trains.' + a.format, 0) / 1e6:.1f} MB", flush=True)
    if len(rows) >= 2:
        lo, hi = rows[0][1]["peak_rss_mb"], rows[-1][1]["peak_rss_mb"]
        print(f"peak RSS {rows[-1][0]:g} h / {rows[0][0]:g} h: {hi / lo:.3f} ({(hi / lo - 1) * 100:+.1f} %)")
    if a.keep is None:
        import shutil

        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
