"""Pinned engine results on the bundled scenarios (no signalling): collect them, or write the fixture.

``python tests/engine/pinning.py`` rewrites ``tests/engine/data/pinned_results.json``; do that only for a
deliberate change of results, and say in the commit which figures moved and why. test_pinned_results.py
compares a fresh run with the fixture.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import railnet
from railnet import paths

FIXTURE = Path(__file__).parent / "data" / "pinned_results.json"
QUICK_UNTIL_S = 240.0  # the CI slice of every scenario
SAMPLE_EVERY = 97  # rows of the trains table kept (a prime, so that samples fall on varied step phases)
SAMPLE_COLUMNS = ("t_s", "position_m", "speed_mps", "accel_mps2", "tractive_force_n", "brake_electric_n",
                  "brake_pneumatic_n", "resistance_n", "gradient_force_n", "power_wheel_w", "power_pantograph_w",
                  "pantograph_voltage_v", "pantograph_current_a")
TRAIN_KEYS = ("depart_s", "arrival_s", "distance_m", "max_speed_kmh", "energy_drawn_kwh", "energy_regenerated_kwh",
              "energy_aux_kwh", "energy_rheostat_kwh", "brake_pneumatic_mj")


def scenarios() -> list[str]:
    """Bundled scenario files relative to the timetables directory."""
    root = paths.timetables_dir()
    return sorted(str(p.relative_to(root)) for d in ("single", "thesis") for p in (root / d).glob("*.yaml"))


def cases() -> list[tuple[str, float | None, str]]:
    """(scenario, until_s or None for the whole run, supply override) of every pinned case."""
    out: list[tuple[str, float | None, str]] = []
    for name in scenarios():
        out.append((name, QUICK_UNTIL_S, "auto"))
        out.append((name, None, "auto"))
    out.append(("single/etr1000_direttissima.yaml", None, "ideal"))
    out.append(("thesis/etr1000_twoway_sim2.yaml", None, "ideal"))
    return out


def key(name: str, until_s: float | None, supply: str) -> str:
    return f"{name}|{'full' if until_s is None else f'{until_s:g}'}|{supply}"


def _num(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def collect(name: str, until_s: float | None, supply: str) -> dict:
    """The pinned figures of one case."""
    scn = railnet.load_scenario(paths.timetables_dir() / name)
    kw: dict = {"signalling": False, "supply": supply}
    if until_s is not None:
        kw["until_s"] = until_s
    res = railnet.simulate(scn, **kw)
    s = res.summary
    tr = res.trains
    cols = [c for c in SAMPLE_COLUMNS if c in tr.columns]
    rows = tr.iloc[::SAMPLE_EVERY]
    return {
        "simulated_s": s["simulated_s"], "steps": s["steps"],
        "energy_kwh": {k: _num(v) for k, v in s["energy_kwh"].items()},
        "mechanical_energy_kwh": {k: _num(v) for k, v in s["mechanical_energy_kwh"].items()},
        "trains": {tid: {k: _num(t[k]) for k in TRAIN_KEYS} | {
            "stops": [[st["station"], _num(st["arrival_s"]), _num(st["departure_s"])] for st in t["stops"]]}
            for tid, t in s["trains"].items()},
        "final_position_m": {tid: _num(g["position_m"].iloc[-1]) for tid, g in tr.groupby("train_id")},
        "rows": len(tr),
        "samples": {"train_id": rows["train_id"].tolist(), **{c: [_num(x) for x in rows[c]] for c in cols}},
        "events": [[e.t_s, e.train_id, e.event] for e in res.events.itertuples()],
    }


def main() -> None:
    out = {}
    for c in cases():
        print(key(*c), file=sys.stderr)
        out[key(*c)] = collect(*c)
    FIXTURE.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
