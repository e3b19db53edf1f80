"""One optimiser evaluation as a sweep case: the base scenario with a candidate's changes, simulated, reduced.

``evaluate_case`` is pure in its parameters (the scenario path and the per-service changes) and the
bytes of the scenario's files (declared, so a changed file is recomputed). It returns the substation energy
net of the storage change (``energy_kwh_net.substations_net``), the ledger figures around it, the actual arrival
at every scheduled stop, the braking/accelerating pairs of the trains table and the drawn/regenerated energy per
minute (small: the trains table itself is not kept).
"""

from __future__ import annotations

import hashlib
import math
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet.optimise.timetable_vars import apply_changes, params_to_changes, scheduled_services
from railnet.sweep import case_function, scenario_files

PAIR_RADIUS_KM = 20.0  # a drawing train within this distance can take a braking train's regenerated power
PAIR_MIN_POWER_W = 100e3  # below this a train is neither "braking" nor "accelerating" for the pair list


@lru_cache(maxsize=4)
def _load(path: str, digest: str) -> Any:
    from railnet import load_scenario

    return load_scenario(path)


def file_digest(files: list[str]) -> str:
    h = hashlib.sha256()
    for f in files:
        h.update(Path(f).read_bytes())
    return h.hexdigest()


def candidate_scenario(path: str, changes: dict[str, dict], files: list[str] | None = None) -> Any:
    """The base scenario of ``path`` with ``changes`` (``changes_to_params`` form) applied to its runs."""
    from railnet.scenario import Scenario

    files = files if files is not None else [str(p) for p in scenario_files(path)]
    scn = _load(str(path), file_digest(files))
    services = scheduled_services(scn.spec.runs, "service")
    runs = apply_changes(scn.spec.runs, services, params_to_changes(changes))
    return Scenario(scn.spec.model_copy(update={"runs": runs}), scn.topology, scn.vehicles, scn.source,
                    scn.vehicle_models)


@case_function(version="2")
def evaluate_case(case: dict[str, Any]) -> dict[str, Any]:
    """Simulate one candidate timetable (see the module docstring)."""
    from railnet import simulate
    from railnet.optimise.robust import perturbed

    scn = candidate_scenario(case["scenario"], case["changes"], list(case["files"]))
    if case.get("delays_run") is not None:  # robust: only the energy of a run with delays is wanted
        res = simulate(perturbed(scn, case), adequacy=False)
        return {"substations_net_kwh": float(res.summary["energy_kwh_net"]["substations_net"])}
    res = simulate(scn, adequacy=False)
    s = res.summary
    e = s["energy_kwh"]
    st = res.stops
    arrivals: dict[str, list[float | None]] = {}
    for sid, g in st.groupby("service_id", sort=False):
        arrivals[str(sid)] = [None if not math.isfinite(x) else float(x)
                              for x in g["actual_arrival_s"].to_numpy(dtype=float)[1:]]
    out = {
        "substations_net_kwh": float(s["energy_kwh_net"]["substations_net"]),
        "substations_kwh": float(e["substations"]), "grid_return_kwh": float(e["grid_return"]),
        "storage_stored_change_kwh": float(s["energy_kwh_net"]["storage_stored_change"]),
        "traction_kwh": float(e["traction"]), "regen_to_line_kwh": float(e["regen_to_line"]),
        "rheostat_kwh": float(e["rheostat"]), "mech_brake_kwh": float(e["mech_brake"]),
        "line_losses_kwh": float(e["line_losses"]), "substation_losses_kwh": float(e["substation_losses"]),
        "punctuality": s.get("punctuality"), "end_reason": s.get("end_reason"),
        "stalled": len(s.get("stalled_trains") or []), "arrivals": arrivals,
    }
    tr = res.trains_subset(["train_id", "t_s", "position_m", "power_pantograph_w"])
    out["pairs"] = braking_pairs(tr, float(s["dt_s"])).to_dict("records")
    out["power_profile"] = power_profile(tr, float(s["dt_s"])).to_dict("list")
    return out


def braking_pairs(trains: pd.DataFrame, dt_s: float, radius_km: float = PAIR_RADIUS_KM,
                  min_power_w: float = PAIR_MIN_POWER_W) -> pd.DataFrame:
    """Episodes where a braking train (regenerating into the line) had a drawing train within ``radius_km``.

    Each step, every train returning more than ``min_power_w`` to the line is paired with the nearest train
    drawing more than that; the power it could take is the smaller of the two [W]. Consecutive steps of one pair
    make an episode: start and end [s], braking and accelerating train, mean distance [km], where [km], energy
    [kWh] (an upper estimate: the line's losses and other loads are not split out)."""
    cols = ["t_start_s", "t_end_s", "braking", "accelerating", "distance_km", "at_km", "exchanged_kwh"]
    if trains.empty:
        return pd.DataFrame(columns=cols)
    p = trains["power_pantograph_w"].to_numpy(dtype=float)
    reg = trains[p < -min_power_w][["t_s", "train_id", "position_m", "power_pantograph_w"]]
    drw = trains[p > min_power_w][["t_s", "train_id", "position_m", "power_pantograph_w"]]
    if reg.empty or drw.empty:
        return pd.DataFrame(columns=cols)
    m = reg.merge(drw, on="t_s", suffixes=("_b", "_a"))
    m["dist_km"] = (m["position_m_b"] - m["position_m_a"]).abs() / 1000.0
    m = m[(m["dist_km"] <= radius_km) & (m["train_id_b"] != m["train_id_a"])]
    if m.empty:
        return pd.DataFrame(columns=cols)
    m = m.sort_values(["t_s", "train_id_b", "dist_km"]).drop_duplicates(["t_s", "train_id_b"])
    m["w"] = np.minimum(-m["power_pantograph_w_b"], m["power_pantograph_w_a"])
    m = m.sort_values(["train_id_b", "train_id_a", "t_s"])
    new = (m["train_id_b"] != m["train_id_b"].shift()) | (m["train_id_a"] != m["train_id_a"].shift()) | (
        m["t_s"].diff() > 2.0 * dt_s + 1e-9)
    m["episode"] = new.cumsum()
    g = m.groupby("episode", sort=False)
    out = pd.DataFrame({"t_start_s": g["t_s"].min(), "t_end_s": g["t_s"].max(), "braking": g["train_id_b"].first(),
                        "accelerating": g["train_id_a"].first(), "distance_km": g["dist_km"].mean(),
                        "at_km": g["position_m_b"].mean() / 1000.0,
                        "exchanged_kwh": g["w"].sum() * dt_s / 3.6e6})
    return out.sort_values("t_start_s").reset_index(drop=True)[cols]


def power_profile(trains: pd.DataFrame, dt_s: float, bin_s: float = 60.0) -> pd.DataFrame:
    """Per ``bin_s`` [s]: traction drawn and energy regenerated into the line by all trains [kWh]."""
    if trains.empty:
        return pd.DataFrame(columns=["t_s", "drawn_kwh", "regenerated_kwh"])
    p = trains["power_pantograph_w"].to_numpy(dtype=float)
    b = np.floor(trains["t_s"].to_numpy(dtype=float) / bin_s) * bin_s
    f = pd.DataFrame({"t_s": b, "drawn_kwh": np.maximum(p, 0) * dt_s / 3.6e6,
                      "regenerated_kwh": np.maximum(-p, 0) * dt_s / 3.6e6})
    return f.groupby("t_s", as_index=False).sum()
