"""One Monte-Carlo run of the delays study as a sweep case: the scenario perturbed by the draws of (seed, run),
simulated, reduced to its figures (pure in its parameters and the bytes of the files it names)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from railnet.model.delays import DelayModel
from railnet.studies.delays.draw import Perturbation, apply, sampler
from railnet.sweep import case_function

FAN_BIN_S = 60.0  # the substation power series of a run: mean over bins of this width [s]
#: the figures of a run, in the order of the study's tables: (key, label with unit)
METRICS: dict[str, str] = {
    "substations_net_kwh": "substation energy net of storage [kWh]",
    "regen_reused_kwh": "regenerated energy reused on the line [kWh]",
    "rheostat_kwh": "braking energy sent to the rheostats [kWh]",
    "min_pantograph_voltage_v": "lowest pantograph voltage [V]",
    "time_below_umin1_s": "train-time below Umin1 [s]",
    "peak_substation_mw": "largest substation peak power [MW]",
    "within_1_min": "arrivals within 1 min [-]",
    "within_3_min": "arrivals within 3 min [-]",
    "within_5_min": "arrivals within 5 min [-]",
    "mean_delay_s": "mean arrival delay [s]",
    "knock_on_mean_s": "mean knock-on delay per service [s]",
    "knock_on_total_s": "knock-on delay, all services [s]",
    "saving_kwh": "saving of the lineside storage, net [kWh]",
}


def _model(doc: dict | None) -> DelayModel | None:
    return None if doc is None else DelayModel.model_validate(doc)


@case_function(version="1")
def delays_case(case: dict[str, Any]) -> dict[str, Any]:
    """Run ``case["run"]`` of seed ``case["seed"]`` of ``case["scenario"]`` with delay model ``case["delays"]``
    (a ``delays:`` mapping; None: the scenario's own or the default). ``run`` None: the deterministic run (no
    delays). ``without_storage``: also run the same draws without lineside storage (the saving).
    ``dt_s`` overrides the step [s]. Returns :func:`run_figures` with the draws (``drawn``) and, per service,
    its injected, terminus and knock-on delays."""
    from railnet import load_scenario

    scn = load_scenario(case["scenario"])
    smp = sampler(scn, _model(case.get("delays")))
    p = None if case.get("run") is None else smp.draw(scn, int(case["seed"]), int(case["run"]))
    out = simulate_perturbed(scn, p, smp.model, case.get("dt_s"))
    if case.get("without_storage"):
        bare = replace(scn, spec=scn.spec.model_copy(update={"storage": [], "replace_storage": True}))
        other = simulate_perturbed(bare, p, smp.model, case.get("dt_s"))
        out["substations_net_without_storage_kwh"] = other["substations_net_kwh"]
        out["saving_kwh"] = other["substations_net_kwh"] - out["substations_net_kwh"]
    out["drawn"] = [] if p is None else p.rows(smp.model)
    return out


def simulate_perturbed(scn: Any, p: Perturbation | None, model: DelayModel, dt_s: float | None) -> dict[str, Any]:
    """Simulate ``scn`` with ``p`` applied (None: as it is) and reduce the run to its figures."""
    from railnet import simulate

    run_scn = scn if p is None else apply(scn, p, model)
    res = simulate(run_scn, dt_s=dt_s, adequacy=False)
    injected = np.zeros(len(scn.spec.runs)) if p is None else p.injected_s()
    return run_figures(res, [r.id for r in scn.spec.runs], injected)


def run_figures(res: Any, ids: list[str], injected_s: np.ndarray) -> dict[str, Any]:
    """Figures of one run: energies [kWh], voltages [V], times [s], powers [MW], punctuality shares [-], per
    service (``services``: id, injected, terminus delay and knock-on [s]) and the total substation power per
    :data:`FAN_BIN_S` (``fan_t_s``, ``fan_mw``).

    Knock-on delay of a service: its delay at its terminus minus the delay injected into it (entry delay plus
    dwell extensions), counted when positive: the delay it took from other trains through the signalling (or
    the supply) rather than brought itself; a service that recovers time counts 0."""
    s = res.summary
    e, net = s["energy_kwh"], s.get("energy_kwh_net") or {}
    q = s.get("supply_quality") or {}
    subs_q = q.get("substations", {})
    peaks = [v.get("peak_power_w") or 0.0 for v in subs_q.values()]
    trains_q = q.get("trains", {})
    punct = s.get("punctuality") or {}
    term = punct.get("terminus_delay_s") or {}
    services, knock = [], []
    for sid, inj in zip(ids, injected_s, strict=True):
        d = term.get(sid)
        k = None if d is None else max(0.0, float(d) - float(inj))
        services.append({"service_id": sid, "injected_s": float(inj), "terminus_delay_s": d, "knock_on_s": k})
        if k is not None:
            knock.append(k)
    fan_t, fan_mw = _fan(res)
    return {
        "substations_net_kwh": float(net.get("substations_net", e["substations"])),
        "regen_reused_kwh": float(e["regen_to_line"]) - float(e.get("grid_return", 0.0)),
        "regen_to_line_kwh": float(e["regen_to_line"]),
        "rheostat_kwh": float(e["rheostat"]),
        "min_pantograph_voltage_v": _num(s.get("min_pantograph_voltage_v")),
        "time_below_umin1_s": float(sum(t.get("time_below_umin1_s") or 0.0 for t in trains_q.values())),
        "peak_substation_mw": max(peaks) / 1e6 if peaks else math.nan,
        "within_1_min": _num(punct.get("within_1_min")),
        "within_3_min": _num(punct.get("within_3_min")),
        "within_5_min": _num(punct.get("within_5_min")),
        "mean_delay_s": _num(punct.get("mean_delay_s")),
        "knock_on_mean_s": float(np.mean(knock)) if knock else math.nan,
        "knock_on_total_s": float(np.sum(knock)) if knock else math.nan,
        "not_arrived": sum(1 for v in s["trains"].values() if v.get("arrival_s") is None),
        "services": services,
        "fan_t_s": fan_t,
        "fan_mw": fan_mw,
    }


def _num(x: Any) -> float:
    return math.nan if x is None else float(x)


def _fan(res: Any) -> tuple[list[float], list[float]]:
    """The total substation busbar power [MW], mean per :data:`FAN_BIN_S` bin (empty without a network)."""
    sub = res.substations
    if sub is None or not len(sub):
        return [], []
    t = sub["t_s"].to_numpy(dtype=float)
    b = np.floor((t - 1e-9) / FAN_BIN_S) * FAN_BIN_S
    f = pd.DataFrame({"t": b, "p": sub["power_w"].to_numpy(dtype=float)})
    n_sub = max(1, sub["id"].nunique())
    g = f.groupby("t", sort=True)["p"]
    mw = g.sum() / (g.count() / n_sub) / 1e6  # per bin: sum over substations, mean over its steps
    return [float(x) for x in mw.index], [float(x) for x in mw.to_numpy()]
