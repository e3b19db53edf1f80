"""Pinned results of runs with storage devices, the limiter filter (tau > 0) and a rail-potential model.

``python tests/engine/storage_pinning.py`` rewrites ``tests/engine/data/pinned_storage.json``; do that only for a
deliberate change of results, and say in the commit which figures moved and why. test_storage_pinned.py compares
fresh runs with the fixture (1e-9 relative on every number of the summary and of the storage table's sums).

The cases are built from bundled files: the bundled peak with the thesis's three batteries (as
benchmarks/bench_bundled.py builds it) with and without signalling; a thesis scenario with a battery (Tremblay
OCV, an efficiency table, self-discharge, the thesis switch with the ``rear`` rule) and supercapacitors (one
leaky, on a track km); on-board storage (a table OCV) on a vehicle; the limiter filter with and without storage;
a small line with a rail resistance and a battery.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import yaml

import railnet
from railnet import paths

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/: run as a script (pinning) too
from rail_line import RAIL_LINE  # noqa: E402

FIXTURE = Path(__file__).parent / "data" / "pinned_storage.json"
TT = paths.timetables_dir()
TIMING_KEYS = {"wall_s", "real_time_factor"}
SIM1_STORAGE = yaml.safe_load((TT / "thesis" / "etr1000_oneway_sim1.yaml").read_text())["storage"]


def _topology(scn: dict, base: Path) -> None:
    t = str(scn["topology"])
    scn["topology"] = str((base.parent / t).resolve()) if t.endswith(".yaml") else \
        str(paths.timetables_dir().parent / "topologies" / f"{t}.yaml")


def _write(tmp: Path, name: str, scn: dict) -> Path:
    p = tmp / f"{name}.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return p


def _from(base: str, tmp: Path, name: str, **changes) -> Path:
    scn = yaml.safe_load((TT / base).read_text())
    _topology(scn, TT / base)
    scn.update(changes)
    return _write(tmp, name, scn)


def _mixed_storage() -> list[dict]:
    bat = {"cells_series": 1010, "stacks_parallel": 4, "cell_capacity_ah": 53.0, "soc_initial": 0.5,
           "cell_parallel_ohm": 2000.0, "max_charge_current_a": 900.0,
           "ocv": {"kind": "tremblay", "e0_v": 3.7, "k_v": 0.01, "a_v": 0.25, "b_per_ah": 0.2},
           "efficiency": {"current_a": [0.0, 500.0, 2000.0], "soc": [0.1, 0.5, 0.9],
                          "eta": [[0.99, 0.99, 0.98], [0.98, 0.975, 0.97], [0.96, 0.955, 0.95]]}}
    return [
        {"id": "B_SSE05", "substation": "SSE05", "battery": bat, "converter": {"rated_power_w": 6e6},
         "control": {"policy": "thesis_switch", "rule": "rear"}},
        {"id": "C_km70", "track": "1", "km": 70.0,
         "supercapacitor": {"capacitance_f": 40.0, "esr_ohm": 0.02, "v_min_v": 1800.0, "v_max_v": 3600.0,
                            "leakage_ohm": 2e5, "max_current_a": 1500.0},
         "converter": {"rated_power_w": 3e6, "charge_threshold_v": 3700.0, "discharge_threshold_v": 3450.0,
                       "droop_ohm": 0.01}},
        {"id": "C_SSE07", "substation": "SSE07",
         "supercapacitor": {"capacitance_f": 60.0, "v_min_v": 1500.0, "v_max_v": 3700.0, "soc_initial": 0.3},
         "converter": {"rated_power_w": 4e6}, "control": {"policy": "thesis_switch"}},
    ]


def _onboard_vehicle(tmp: Path) -> str:
    veh = yaml.safe_load((paths.rollingstock_dir() / "etr1000.yaml").read_text())
    veh["storage"] = {"battery": {"cells_series": 400, "stacks_parallel": 2, "soc_initial": 0.4,
                                  "ocv": {"soc": [0.0, 0.5, 1.0], "cell_v": [3.3, 3.65, 4.1]}},
                      "converter": {"rated_power_w": 1.5e6}, "weak_line_v": 3500.0}
    p = tmp / "etr1000_onboard.yaml"
    p.write_text(yaml.safe_dump(veh, sort_keys=False))
    return str(p)


def _rail_line(tmp: Path) -> Path:
    (tmp / "rail_line.yaml").write_text(yaml.safe_dump(RAIL_LINE))
    scn = {"name": "rail", "topology": str(tmp / "rail_line.yaml"), "vehicles": {"e": {"file": "e464_5vivalto"}},
           "storage": [{"id": "BR", "track": "1", "km": 10.0, "battery": {"cells_series": 1010}}],
           "runs": [{"id": "T", "vehicle": "e", "track": "1", "profile": {"kind": "timetable", "from": "A", "to": "B"}},
                    {"id": "U", "vehicle": "e", "track": "1", "depart_s": 400.0,
                     "profile": {"kind": "timetable", "from": "A", "to": "B"}}]}
    return _write(tmp, "rail", scn)


def cases(tmp: Path) -> dict[str, tuple[Path, dict]]:
    """name -> (scenario file, simulate keywords)."""
    peak = yaml.safe_load((TT / "direttissima_peak.yaml").read_text())
    _topology(peak, TT / "direttissima_peak.yaml")
    peak["storage"] = SIM1_STORAGE
    veh = _onboard_vehicle(tmp)
    two = yaml.safe_load((TT / "thesis" / "etr1000_twoway_sim2.yaml").read_text())
    _topology(two, TT / "thesis" / "etr1000_twoway_sim2.yaml")
    two["vehicles"]["train"]["file"] = veh
    two["replace_storage"] = True
    two["storage"] = []
    return {
        "peak_batteries": (_write(tmp, "peak_bat", peak), {"signalling": False}),
        "peak_batteries_signalling": (_write(tmp, "peak_bat_sig", peak), {"signalling": True}),
        "mixed_storage": (_from("thesis/etr1000_twoway_sim1.yaml", tmp, "mixed", storage=_mixed_storage(),
                                replace_storage=True), {"signalling": False}),
        "onboard": (_write(tmp, "onboard", two), {"signalling": False}),
        "limiter_tau_storage": (_from("thesis/etr1000_oneway_sim1.yaml", tmp, "tau_st",
                                      power={"max_voltage_v": 3900.0, "limiter_tau_s": 1.5}), {"signalling": False}),
        "limiter_tau": (_from("thesis/e464_twoway_sim2.yaml", tmp, "tau",
                              power={"max_voltage_v": 3900.0, "limiter_tau_s": 0.8, "limiter_gain": 0.9},
                              storage=[], replace_storage=True), {"signalling": False}),
        "rail_battery": (_rail_line(tmp), {"signalling": False}),
    }


def _num(x):
    if isinstance(x, dict):
        return {k: _num(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_num(v) for v in x]
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, (int, float, np.integer, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else repr(x)
    return str(x)


def collect(path: Path, kw: dict) -> dict:
    """The pinned figures of one case: the whole summary (less timings), the storage table's per-device sums."""
    res = railnet.simulate(railnet.load_scenario(path), **kw)
    s = {k: v for k, v in res.summary.items() if k not in TIMING_KEYS}
    out = {"summary": _num(s)}
    st = res.storage
    if st is not None and len(st):
        g = st.groupby("id")
        out["storage_rows"] = {d: {"rows": len(x), **{c: float(x[c].astype(float).sum()) for c in x.columns
                                                      if c not in ("id",)}} for d, x in g}
    tr = res.trains
    out["trains_rows"] = len(tr)
    out["trains_sums"] = {c: float(tr[c].astype(float).abs().sum()) for c in tr.columns
                          if c not in ("train_id",) and tr[c].dtype.kind in "fib"}
    return out


def main() -> None:
    import tempfile

    only = sys.argv[1:]
    with tempfile.TemporaryDirectory() as d:
        cs = cases(Path(d))
        data = json.loads(FIXTURE.read_text()) if FIXTURE.exists() else {}
        for name, (path, kw) in cs.items():
            if only and name not in only:
                continue
            data[name] = collect(path, kw)
            print(name, "done", flush=True)
    FIXTURE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
