"""Demand-charge valuation: what a grid tariff charges for the 15-min peak, and what storage saves on it.

A tariff with a demand charge bills, per metering point (substation) and month, a price per kW of the month's
largest 15-min mean power. Taking the run as the month's busiest period (its peak is the month's peak), a
storage run saves ``sum over substations of (baseline peak - run peak) [kW] x price [EUR/kW/month] x 12`` a year
(a substation whose peak rises counts against the saving).
"""

from __future__ import annotations

from typing import Any

MONTHS_PER_YEAR = 12


def peak_15min_kw(summary: dict[str, Any]) -> dict[str, float]:
    """Per substation its 15-min peak [kW]: at the meter (``peak_grid_power_w_15min_metered``, runs with ratings),
    else the busbar's sliding 15-min peak (``peak_power_w_15min``, or ``supply_quality``'s 15-min window)."""
    out: dict[str, float] = {}
    for sid, f in (summary.get("substations") or {}).items():
        w = f.get("peak_grid_power_w_15min_metered") or f.get("peak_power_w_15min")
        if w is None:
            q = ((summary.get("supply_quality") or {}).get("substations") or {}).get(sid) or {}
            w = ((q.get("windows") or {}).get("15min") or {}).get("max_mean_power_w")
        if w is not None:
            out[sid] = float(w) / 1e3
    return out


def demand_saving(baseline: dict[str, Any], run: dict[str, Any], eur_per_kw_month: float) -> dict[str, Any]:
    """The 15-min peak reduction per substation [kW] of ``run`` against ``baseline`` (summary.json dicts), its
    sum and its yearly value [EUR] at ``eur_per_kw_month``."""
    b, r = peak_15min_kw(baseline), peak_15min_kw(run)
    red = {sid: b[sid] - r[sid] for sid in b if sid in r}
    total = float(sum(red.values()))
    return {"peak_reduction_kw": red, "peak_reduction_total_kw": total, "demand_charge_eur_per_kw_month":
            float(eur_per_kw_month), "yearly_demand_saving_eur": total * eur_per_kw_month * MONTHS_PER_YEAR}


def present_value(yearly_eur: float, years: int, rate: float) -> float:
    """Present value of ``yearly_eur`` at the end of each of ``years`` years at discount ``rate``."""
    return float(sum(yearly_eur / (1.0 + rate) ** y for y in range(1, years + 1)))
