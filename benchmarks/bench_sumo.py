"""railnet against SUMO on the same line and departures: the Direttissima peak (ETR 1000 every 5 min each way).

SUMO (eclipse-sumo from PyPI, the bench-only extra ``railnet[bench]`` or a virtual environment given with
``--sumo-venv``, created if missing) runs the same double-track line built from the bundled topology: one
one-way rail edge chain per track, split at every block signal (the topology's block spacing, rail_signal
junctions), at every speed-limit change and at every substation; its overhead-wire circuit solver is on with
one traction substation per railnet substation (nominal 3700 V) feeding the wire of both tracks from the midpoint
before it to the midpoint after it; the trains carry SUMO's elecHybrid device. SUMO writes no outputs. railnet
runs the same 72 services (non-stop Firenze SMN <-> Roma Termini) with its DC network, with and without
signalling, writing its outputs. Both are timed in this one process on this machine, wall clock from start to
end of the simulation (SUMO: the whole ``sumo`` process including network loading; railnet: ``railnet run`` as a
subprocess, interpreter start included, after a warm-up run that fills numba's cache), and the CPU time of each
process (user + system; on a shared, loaded machine the fairer comparison of the two).

    python benchmarks/bench_sumo.py [--hours 3] [--headway-min 5] [--sumo-venv ~/.cache/railnet-sumo]

Prints one line per simulator and the ratios; ``--json`` prints a JSON object instead. Not a test: timing figures
depend on the machine and belong in docs/performance.md, as ratios measured in one run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import yaml

ROOT = Path(__file__).resolve().parents[1]
TOPOLOGY = ROOT / "topologies" / "direttissima.yaml"
SUMO_VERSION = "1.28.0"
KMH = 1 / 3.6


def sumo_home_of_venv(path: Path) -> Path:
    """SUMO_HOME of a virtual environment holding eclipse-sumo (the environment is created if missing)."""
    py = path / "bin" / "python"
    if not (path / "bin" / "sumo").is_file():
        subprocess.run([sys.executable, "-m", "venv", str(path)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", f"eclipse-sumo=={SUMO_VERSION}"], check=True)
    out = subprocess.run([str(py), "-c", "import sumo; print(sumo.SUMO_HOME)"], check=True, capture_output=True,
                         text=True)
    return Path(out.stdout.strip())


def sumo_home_here() -> Path | None:
    """SUMO_HOME when eclipse-sumo is installed in this interpreter (``pip install 'railnet[bench]'``)."""
    try:
        import sumo  # type: ignore[import-not-found]
    except ImportError:
        return None
    return Path(sumo.SUMO_HOME)


# -- the line ---------------------------------------------------------------------------------------------------
def _line() -> dict:
    return yaml.safe_load(TOPOLOGY.read_text(encoding="utf-8"))


def _breakpoints_km(line: dict) -> list[float]:
    """Chainages [km] where SUMO's edges end: block signals, speed-limit changes, substations, the two ends."""
    length = float(line["length_km"])
    pts = {0.0, length}
    for t in line.get("signalling", {}).get("tracks", [])[:1]:
        bs = t["block_spacing"]
        x = float(bs["from_km"])
        while x <= float(bs["to_km"]) + 1e-9:
            pts.add(round(x, 4))
            x += float(bs["length_m"]) / 1e3
    pts.update(float(km) for km, _ in line["speed_limits"])
    pts.update(float(s["km"]) for s in line["electrical"]["substations"])
    return sorted(p for p in pts if 0.0 <= p <= length)


def _speed_at(line: dict, km: float) -> float:
    """Line speed [km/h] at chainage ``km`` (piecewise constant from each breakpoint)."""
    v = line["speed_limits"][0][1]
    for a, vk in line["speed_limits"]:
        if km + 1e-9 >= a:
            v = vk
    return float(v)


def write_sumo_case(work: Path, hours: float, headway_s: float, step_s: float) -> tuple[Path, int]:
    """Write the SUMO network, routes, overhead wires and configuration into ``work``; (config, vehicles)."""
    line = _line()
    pts = _breakpoints_km(line)
    nodes = ['<nodes>']
    for track, y in (("1", 0.0), ("2", 10.0)):
        for k, km in enumerate(pts):
            kind = "dead_end" if k in (0, len(pts) - 1) else "rail_signal"
            nodes.append(f'  <node id="t{track}_{k}" x="{km * 1e3:.2f}" y="{y}" type="{kind}"/>')
    nodes.append('</nodes>')
    edges, e1, e2 = ['<edges>'], [], []
    for k in range(len(pts) - 1):
        v = _speed_at(line, pts[k]) * KMH
        edges.append(f'  <edge id="e1_{k}" from="t1_{k}" to="t1_{k + 1}" numLanes="1" speed="{v:.3f}" '
                     f'allow="rail_electric"/>')
        e1.append(f"e1_{k}")
        edges.append(f'  <edge id="e2_{k}" from="t2_{k + 1}" to="t2_{k}" numLanes="1" speed="{v:.3f}" '
                     f'allow="rail_electric"/>')
        e2.append(f"e2_{k}")
    edges.append('</edges>')
    (work / "line.nod.xml").write_text("\n".join(nodes) + "\n")
    (work / "line.edg.xml").write_text("\n".join(edges) + "\n")
    net = work / "line.net.xml"
    return net, _write_rest(work, line, pts, e1, e2, hours, headway_s, step_s)


def _write_rest(work: Path, line: dict, pts: list[float], e1: list[str], e2: list[str], hours: float,
                headway_s: float, step_s: float) -> int:
    subs = line["electrical"]["substations"]
    sub_km = [float(s["km"]) for s in subs]
    bounds = [0.0] + [(a + b) / 2 for a, b in zip(sub_km, sub_km[1:], strict=False)] + [float(line["length_km"])]
    add = ['<additionals>']
    for i, s in enumerate(subs):
        lo, hi = bounds[i], bounds[i + 1]
        add.append(f'  <tractionSubstation id={quoteattr(s["id"])} voltage="{float(s["voltage_v"]):.0f}" '
                   f'currentLimit="1000000"/>')
        segs = []
        for k in range(len(pts) - 1):
            mid = 0.5 * (pts[k] + pts[k + 1])
            if not lo <= mid < hi:
                continue
            for e, start_km in ((e1[k], pts[k]), (e2[k], pts[k + 1])):
                sid = f"ow_{e}"
                source = "true" if abs(start_km - sub_km[i]) < 1e-6 else "false"
                add.append(f'  <overheadWireSegment id="{sid}" lane="{e}_0" voltageSource="{source}"/>')
                segs.append(sid)
        add.append(f'  <overheadWire segments="{" ".join(segs)}" substationId={quoteattr(s["id"])}/>')
    add.append('</additionals>')
    (work / "wires.add.xml").write_text("\n".join(add) + "\n")
    n_each = int(round(hours * 3600.0 / headway_s))
    params = {"has.elechybrid.device": "true", "maximumPower": 9.8e6, "vehicleMass": 5e5, "frontSurfaceArea": 11,
              "airDragCoefficient": 0.25, "rollDragCoefficient": 0.001, "constantPowerIntake": 5e5,
              "propulsionEfficiency": 0.85, "recuperationEfficiency": 0.8, "maximumBatteryCapacity": 0}
    rou = ['<routes>',
           '  <vType id="etr1000" vClass="rail_electric" length="202" maxSpeed="83.33" accel="0.7" decel="0.9" '
           'emergencyDecel="1.2" sigma="0" minGap="0" emissionClass="Energy/unknown">',
           *(f'    <param key="{k}" value="{v}"/>' for k, v in params.items()), '  </vType>',
           f'  <route id="r1" edges="{" ".join(e1)}"/>', f'  <route id="r2" edges="{" ".join(reversed(e2))}"/>']
    for k in range(n_each):
        t = k * headway_s
        for r in ("1", "2"):
            rou.append(f'  <vehicle id="FR{r}_{k:03d}" type="etr1000" route="r{r}" depart="{t:.0f}" '
                       f'departSpeed="0" arrivalPos="max" arrivalSpeed="0"/>')
    rou.append('</routes>')
    (work / "trains.rou.xml").write_text("\n".join(rou) + "\n")
    cfg = f"""<configuration>
  <input><net-file value="line.net.xml"/><route-files value="trains.rou.xml"/>
    <additional-files value="wires.add.xml"/></input>
  <time><step-length value="{step_s}"/></time>
  <processing><overhead-wire.solver value="true"/><overhead-wire.recuperation value="true"/>
    <overhead-wire.substation-current-limits value="false"/></processing>
  <report><no-step-log value="true"/><duration-log.disable value="true"/><no-warnings value="true"/></report>
</configuration>
"""
    (work / "line.sumocfg").write_text(cfg)
    return 2 * n_each


_MEASURE = """
import json, resource, subprocess, sys, time
t0 = time.perf_counter()
p = subprocess.run(sys.argv[1:], capture_output=True, text=True)
wall = time.perf_counter() - t0
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"rc": p.returncode, "wall_s": wall, "err": p.stderr[-2000:], "peak_kb": r.ru_maxrss,
                  "cpu_s": r.ru_utime + r.ru_stime}))
"""


def _timed(cmd: list[str], cwd: Path, env: dict | None = None) -> tuple[float, float, float]:
    """(wall time [s], peak resident memory [MB], CPU time [s]) of one command, measured by a fresh parent process
    of its own (getrusage of the children of that parent is then the command's own peak and CPU time)."""
    out = subprocess.run([sys.executable, "-c", _MEASURE, *cmd], cwd=cwd, env=env, capture_output=True, text=True,
                         check=True)
    m = json.loads(out.stdout)
    if m["rc"] != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({m['rc']}):\n{m['err']}")
    return float(m["wall_s"]), m["peak_kb"] / 1024.0, float(m["cpu_s"])


def run_sumo(home: Path, work: Path, hours: float, headway_s: float, step_s: float) -> dict:
    net, n = write_sumo_case(work, hours, headway_s, step_s)
    env = dict(os.environ, SUMO_HOME=str(home))
    subprocess.run([str(home / "bin" / "netconvert"), "-n", "line.nod.xml", "-e", "line.edg.xml", "-o", net.name,
                    "--no-turnarounds", "true", "--offset.disable-normalization", "true"], cwd=work, check=True,
                   capture_output=True, env=env)
    wall, mem, cpu = _timed([str(home / "bin" / "sumo"), "-c", "line.sumocfg"], work, env)
    return {"simulator": f"SUMO {SUMO_VERSION} (overhead-wire solver on, no outputs)", "vehicles": n,
            "wall_s": wall, "peak_mb": mem, "cpu_s": cpu}


# -- railnet ----------------------------------------------------------------------------------------------------
def write_railnet_case(work: Path, hours: float, headway_s: float, step_s: float, signalling: bool) -> Path:
    """The same services as a railnet scenario (``runs:`` form), ETR 1000 at the thesis's 9.8 MW."""
    n_each = int(round(hours * 3600.0 / headway_s))
    runs = []
    for k in range(n_each):
        for track, a, b in (("1", "Firenze SMN", "Roma Termini"), ("2", "Roma Termini", "Firenze SMN")):
            runs.append({"id": f"FR{track}_{k:03d}", "vehicle": "etr1000", "track": track, "depart_s": k * headway_s,
                         "profile": {"kind": "timetable", "from": a, "to": b}})
    scn = {"name": "bench_direttissima_peak", "topology": str(TOPOLOGY), "dt_s": step_s,
           "vehicles": {"etr1000": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800}},
           "runs": runs}
    if signalling:
        scn["signalling"] = {"enabled": True}
    path = work / f"peak_{'sig' if signalling else 'nosig'}.yaml"
    path.write_text(yaml.safe_dump(scn, sort_keys=False))
    return path


def run_railnet(work: Path, hours: float, headway_s: float, step_s: float, signalling: bool) -> dict:
    scn = write_railnet_case(work, hours, headway_s, step_s, signalling)
    cmd = [sys.executable, "-m", "cli", "run", str(scn), "--out", str(work / f"out_{scn.stem}"), "--no-plot"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    _timed(cmd + ["--until", "60"], ROOT, env)  # warm-up: numba cache
    wall, mem, cpu = _timed(cmd, ROOT, env)
    summary = json.loads((work / f"out_{scn.stem}" / "summary.json").read_text())
    return {"simulator": f"railnet ({'signalling on' if signalling else 'no signalling'}, DC network, outputs)",
            "vehicles": len(summary["trains"]), "wall_s": wall, "peak_mb": mem, "cpu_s": cpu,
            "simulated_s": summary["simulated_s"], "engine_wall_s": summary.get("wall_s")}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hours", type=float, default=3.0, help="length of the departure window [h]")
    ap.add_argument("--headway-min", type=float, default=5.0, help="interval between departures each way [min]")
    ap.add_argument("--dt", type=float, default=1.0, help="time step of both simulators [s]")
    ap.add_argument("--sumo-venv", type=Path, default=None,
                    help="virtual environment with eclipse-sumo (created if missing); default: this interpreter's")
    ap.add_argument("--json", action="store_true", help="print a JSON object")
    a = ap.parse_args(argv)
    home = sumo_home_of_venv(a.sumo_venv) if a.sumo_venv is not None else sumo_home_here()
    if home is None:
        print("eclipse-sumo is not installed: pip install 'railnet[bench]' or pass --sumo-venv DIR", file=sys.stderr)
        return 2
    headway = a.headway_min * 60.0
    with tempfile.TemporaryDirectory(prefix="railnet-bench-sumo-") as tmp:
        work = Path(tmp)
        rows = [run_sumo(home, work, a.hours, headway, a.dt)]
        for sig in (False, True):
            rows.append(run_railnet(work, a.hours, headway, a.dt, sig))
    base = rows[0]["wall_s"]
    for r in rows:
        r["wall_vs_sumo"] = r["wall_s"] / base
        r["cpu_vs_sumo"] = r["cpu_s"] / rows[0]["cpu_s"]
    if a.json:
        print(json.dumps(rows, indent=2))
        return 0
    for r in rows:
        extra = ""
        if "simulated_s" in r:
            eng = r["engine_wall_s"]
            extra = (f", simulated {r['simulated_s']:.0f} s, real-time factor {r['simulated_s'] / r['wall_s']:,.0f}x "
                     f"(process) / {r['simulated_s'] / eng:,.0f}x (summary wall_s {eng:.2f} s: load to last file, "
                     f"interpreter start and imports excluded)")
        print(f"{r['simulator']}: {r['vehicles']} trains, wall {r['wall_s']:.2f} s ({r['wall_vs_sumo']:.2f}x SUMO), "
              f"CPU {r['cpu_s']:.2f} s ({r['cpu_vs_sumo']:.2f}x SUMO), peak {r['peak_mb']:.0f} MB{extra}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
