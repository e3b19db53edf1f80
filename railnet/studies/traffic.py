"""Traffic scenarios of thesis 4.4: two trains, one way or two ways, braking together or apart, with batteries in
parallel with the substations of the spans involved (the bundled timetables/thesis/* scenarios).

Per scenario: the energy fluxes of the braking window (first braking by request to the last stop), the state of
charge of every battery (Figs 4.24-4.38), its rise over the braking window and its range over the run. Each
scenario is a pure function of its file (:func:`run_scenario`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from railnet.errors import InputError
from railnet.studies.common import Runner, run_study_cases, window_energy
from railnet.sweep import case_function, scenario_files


@dataclass
class TrafficResult:
    """One scenario's table row, per-battery rows and SOC time series (t_s, id, soc)."""

    row: dict
    batteries: list[dict]
    soc: pd.DataFrame


def bundled_scenarios() -> list[Path]:
    """The ten thesis traffic scenarios shipped with railnet."""
    from railnet import paths

    return sorted((paths.timetables_dir() / "thesis").glob("*.yaml"))


def run_scenario(path: str) -> TrafficResult:
    """Simulate one traffic scenario file."""
    from railnet.engine.simulate import simulate
    from railnet.scenario import load_scenario

    scn = load_scenario(path)
    res = simulate(scn, adequacy=False)
    ev = res.events
    brakes = ev.loc[ev["event"] == "brake_by_request", "t_s"]
    stops = ev.loc[ev["event"] == "stop", "t_s"]
    t0 = float(brakes.min()) if len(brakes) else 0.0
    t1 = float(stops.max()) if len(stops) else float(res.summary["simulated_s"])
    w = window_energy(res, t0, t1)
    e = res.summary["energy_kwh"]
    st = res.storage
    bats = [battery_row(scn.spec.name, str(sid), g.sort_values("t_s"), t0, t1, float(res.summary["dt_s"]))
            for sid, g in st.groupby("id", sort=False)]
    gains = [b["soc_gain_pct"] for b in bats]
    row = {"scenario": scn.spec.name, "trains": len(scn.spec.runs), "batteries": len(bats),
           "braking_from_s": t0, "braking_to_s": t1,
           "recovered_kwh": w.regen_to_line_kwh, "storage_charge_kwh": w.storage_charge_kwh,
           "traction_in_window_kwh": w.traction_kwh, "substations_in_window_kwh": w.substations_kwh,
           "line_losses_in_window_kwh": w.line_losses_kwh,
           "electric_brake_kwh": w.electric_brake_kwh, "pneumatic_brake_kwh": w.pneumatic_brake_kwh,
           # mission runs regenerate only while braking by request: the whole-run rheostat is the window's
           "rheostat_kwh": float(e["rheostat"]),
           "max_soc_gain_pct": max(gains) if gains else 0.0,
           "max_soc_range_pct": max((b["soc_range_pct"] for b in bats), default=0.0),
           "peak_voltage_v": float(res.summary["max_pantograph_voltage_v"])}
    return TrafficResult(row, bats, st[["t_s", "id", "soc"]].copy())


def battery_row(scenario: str, battery: str, g: pd.DataFrame, t0_s: float, t1_s: float, dt_s: float) -> dict:
    """One battery's SOC figures from its rows ``g`` (time-sorted ``t_s``, ``soc``, ``line_power_w``).

    ``soc_gain_pct`` is the SOC rise over the braking window [t0, t1] as the thesis reads its SOC plots: the
    largest rise within the window (from the SOC when the window opens, or from a lower SOC reached inside it), so
    a battery that discharged to feed the trains before they brake still shows what the braking put back;
    ``soc_range_pct`` is the whole run's highest minus lowest SOC. Per cent points of the nominal capacity.
    """
    soc = g["soc"].to_numpy()
    t = g["t_s"].to_numpy()
    inside = (t > t0_s) & (t <= t1_s)
    # the window's samples, led by the last one at or before t0 (the SOC when the window opens)
    first = max(int(np.searchsorted(t, t0_s, side="right")) - 1, 0)
    w = soc[first:][(t[first:] <= t1_s)]
    rise = float(np.max(w - np.minimum.accumulate(w))) if len(w) else 0.0
    return {"scenario": scenario, "battery": battery, "soc_start": float(soc[0]), "soc_window_open": float(soc[first]),
            "soc_max": float(soc.max()), "soc_min": float(soc.min()), "soc_end": float(soc[-1]),
            "soc_gain_pct": 100.0 * rise,
            "soc_range_pct": 100.0 * float(soc.max() - soc.min()),
            "charged_in_window_kwh": float(g.loc[inside, "line_power_w"].clip(lower=0).sum()) * dt_s / 3.6e6}


@case_function(version="2")
def traffic_case(case: dict) -> TrafficResult:
    """:func:`run_scenario` of ``case["scenario"]`` (the sweep's case function)."""
    return run_scenario(case["scenario"])


def traffic_study(paths_: Sequence[str | Path] | None = None, runner: Runner | None = None) -> list[TrafficResult]:
    """Run the given scenario files (default: the bundled ten) as ``runner`` says (default: in this process)."""
    files = [str(p) for p in (bundled_scenarios() if not paths_ else paths_)]
    for f in files:
        if not Path(f).is_file():
            raise InputError.single(f, "", "no such scenario file")
    cases = [{"scenario": f, "files": scenario_files(f)} for f in files]
    return run_study_cases(traffic_case, cases, runner, "traffic scenarios")


#: what thesis 4.4 reports per scenario (text of Section 4.4), for the comparison column of the table
THESIS_SOC_TEXT = {
    "etr1000_oneway_sim1": "central battery about 5 %, span ends 2-3 %",
    "etr1000_oneway_sim2": "recovered energy lower than sim 1 (the leader uses it)",
    "etr1000_twoway_sim1": "four batteries about 2 %; about 222 kWh recovered",
    "etr1000_twoway_sim2": "the running train uses the energy: storage almost unnecessary",
    "etr1000_twoway_sim3": "the two span batteries 4-5 %",
    "e464_oneway_sim1": "first-span and central batteries highest, end battery negligible",
    "e464_oneway_sim2": "central battery gain not enough to justify storage",
    "e464_twoway_sim1": "same trends as the ETR 1000 (not shown)",
    "e464_twoway_sim2": "SOC slope changes when the second train brakes",
    "e464_twoway_sim3": "each span battery about 7 %",
}
