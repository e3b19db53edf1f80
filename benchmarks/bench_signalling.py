"""Benchmark: a 3 h peak on the Direttissima with and without ETCS signalling (real-time factor and profile).

ETR 1000 Firenze SMN -> Roma Termini on track 1 and Roma Termini -> Firenze SMN on track 2, one every 5 minutes each
way for 3 hours (72 runs, about 25 on the line at once), dt 1 s, the topology's signalling (ETCS L2 between
Rovezzano and Orvieto Sud, 3-aspect blocks elsewhere) and its DC network. The scenario is generated here (a
temporary YAML file); run this file to print the real-time factors and the top of a cProfile of the signalling-on
run: ``python benchmarks/bench_signalling.py [--every-min 5] [--hours 3] [--profile]``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import tempfile
import time
from pathlib import Path

import yaml


def peak_scenario(every_min: float = 5.0, hours: float = 3.0, dt_s: float = 1.0, signalling: bool = True) -> dict:
    """The peak as a scenario dict: one ETR 1000 each way every ``every_min`` minutes for ``hours``."""
    runs = []
    n = int(round(hours * 60.0 / every_min))
    for k in range(n):
        for track, a, b in (("1", "Firenze SMN", "Roma Termini"), ("2", "Roma Termini", "Firenze SMN")):
            runs.append({"id": f"FR{track}_{k:03d}", "vehicle": "etr1000", "track": track,
                         "depart_s": k * every_min * 60.0,
                         "profile": {"kind": "timetable", "from": a, "to": b, "stops": []}})
    return {"name": "bench_direttissima_peak", "topology": "direttissima", "dt_s": dt_s,
            "vehicles": {"etr1000": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800}},
            "signalling": {"enabled": signalling}, "runs": runs}


def run_once(signalling: bool, every_min: float, hours: float, profile: bool = False) -> dict:
    """Simulate the peak once; wall time [s], simulated time [s], real-time factor and optionally a profile."""
    import railnet

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "peak.yaml"
        path.write_text(yaml.safe_dump(peak_scenario(every_min, hours, signalling=signalling)))
        scn = railnet.load_scenario(path)
        prof = cProfile.Profile() if profile else None
        t0, c0 = time.perf_counter(), time.process_time()
        if prof is not None:
            prof.enable()
        res = railnet.simulate(scn)
        if prof is not None:
            prof.disable()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sim = res.summary["simulated_s"]
    out = {"signalling": signalling, "wall_s": wall, "cpu_s": cpu, "simulated_s": sim,
           "steps": res.summary["steps"], "real_time_factor": sim / wall, "cpu_real_time_factor": sim / cpu,
           "traction_kwh": res.summary["energy_kwh"]["traction"]}
    if prof is not None:
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("cumulative").print_stats(30)
        out["profile"] = buf.getvalue()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every-min", type=float, default=5.0)
    ap.add_argument("--hours", type=float, default=3.0)
    ap.add_argument("--profile", action="store_true", help="print a cProfile of the signalling-on run")
    a = ap.parse_args()
    run_once(True, 30.0, 0.5)  # warm-up: numba caches, imports
    for sig in (False, True):
        r = run_once(sig, a.every_min, a.hours, profile=a.profile and sig)
        print(f"signalling {'on ' if sig else 'off'}: {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU for "
              f"{r['simulated_s']:.0f} s simulated ({r['steps']} steps): {r['real_time_factor']:.0f}x real time "
              f"(wall), {r['cpu_real_time_factor']:.0f}x (CPU time: the figure to compare on a shared machine), "
              f"traction {r['traction_kwh']:.0f} kWh")
        if "profile" in r:
            print(r["profile"])


if __name__ == "__main__":
    main()
