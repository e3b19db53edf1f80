"""Preliminary cost analysis of a lineside battery (thesis 4.6, Eq 4.3-4.4, Table 4.3) and its extensions.

Thesis model: battery energy E_batt = V_0 C_0 (Eq 4.3) with C_0 = stacks x cell capacity; investment = E_batt x
battery price; lifetime saving E_sav = E_rec / 3600 s x eta_batt x O_batt (Eq 4.4) with O_batt = cycles per day x
days per year x battery life; cost saving = E_sav x energy price; payback = investment / yearly cost saving.

Beyond the thesis (all neutral by default, so the defaults give Table 4.3): a discount rate for the net present
value and a discounted payback; capacity fade with equivalent full cycles (linear down to ``eol_capacity_fraction``
at ``cycle_life_efc``) that caps the energy a cycle can store, and battery replacement when the cycle life or the
calendar life ends inside the horizon.

Units: energies in J inside, kWh/MWh in the results' names; money in EUR; time in years.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from railnet.errors import InputError, Problem

J_PER_KWH = 3.6e6


@dataclass(frozen=True)
class CostInputs:
    """Inputs of the cost model; defaults are the thesis's (4.6): 4 x 1010 cells, 3700 V, 53 Ah per stack,
    600 EUR/kWh, 90 % battery efficiency, 100 EUR/MWh, 15 years, 365 days a year."""

    recovered_energy_j: float  # E_rec: energy recovered into the battery per cycle [J]
    cycles_per_day: float  # battery cycles a day (thesis: 15 high-speed line, 18 commuter line)
    nominal_voltage_v: float = 3700.0
    stack_capacity_ah: float = 53.0
    stacks_parallel: int = 4
    battery_price_eur_per_kwh: float = 600.0
    battery_efficiency: float = 0.9
    energy_price_eur_per_mwh: float = 100.0
    life_years: float = 15.0  # calendar life of a battery (thesis: 15 years)
    days_per_year: float = 365.0
    horizon_years: float | None = None  # evaluation period; None: one battery life
    discount_rate: float = 0.0  # per year, for the NPV and the discounted payback
    cycle_life_efc: float | None = None  # equivalent full cycles to end of life; None: calendar life only
    efc_per_cycle: float | None = None  # EFC per battery cycle; None: E_rec / E_batt (one charge and discharge)
    eol_capacity_fraction: float = 0.8  # capacity left at end of cycle life (linear fade)
    usable_fraction: float = 1.0  # share of the capacity a cycle may use (the SOC window)
    replacement_cost_fraction: float = 1.0  # replacement cost as a share of the investment

    def problems(self) -> list[tuple[str, str]]:
        """``[(field, message)]`` for every input out of its range (NaN and inf included)."""
        out: list[tuple[str, str]] = []
        for name, (lo, lo_in, hi, hi_in, unit) in RANGES.items():
            v = getattr(self, name)
            if v is None and name in OPTIONAL:
                continue
            ok = (isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                  and (v >= lo if lo_in else v > lo) and (v <= hi if hi_in else v < hi))
            if name == "stacks_parallel":
                ok = ok and isinstance(v, int)
            if not ok:
                if math.isinf(hi):
                    what = f"{'>=' if lo_in else '>'} {lo:g}{unit}"
                else:
                    what = f"in {'[' if lo_in else '('}{lo:g}, {hi:g}{']' if hi_in else ')'}{unit}"
                out.append((name, f"must be {what}, got {v!r}"))
        return out


INF = math.inf
# field: (lower bound, lower included, upper bound, upper included, unit)
RANGES: dict[str, tuple[float, bool, float, bool, str]] = {
    "recovered_energy_j": (0, False, INF, False, " J"), "cycles_per_day": (0, False, INF, False, " a day"),
    "nominal_voltage_v": (0, False, INF, False, " V"), "stack_capacity_ah": (0, False, INF, False, " Ah"),
    "stacks_parallel": (1, True, INF, False, " (an integer)"),
    "battery_price_eur_per_kwh": (0, True, INF, False, " EUR/kWh"), "battery_efficiency": (0, False, 1, True, ""),
    "energy_price_eur_per_mwh": (0, False, INF, False, " EUR/MWh"), "life_years": (0, False, 100, True, " years"),
    "days_per_year": (0, False, 366, True, " days"), "horizon_years": (0, False, 100, True, " years"),
    "discount_rate": (-0.5, False, 1, True, " a year"),
    "cycle_life_efc": (0, False, INF, False, " equivalent full cycles"), "efc_per_cycle": (0, True, INF, False, ""),
    "eol_capacity_fraction": (0, False, 1, True, ""), "usable_fraction": (0, False, 1, True, ""),
    "replacement_cost_fraction": (0, True, INF, False, ""),
}
OPTIONAL = {"horizon_years", "cycle_life_efc", "efc_per_cycle"}


def battery_energy_j(voltage_v: float, stack_capacity_ah: float, stacks_parallel: int) -> float:
    """Eq 4.3: E_batt = V_0 C_0 [J], C_0 = stacks in parallel x stack capacity [Ah]."""
    return voltage_v * stacks_parallel * stack_capacity_ah * 3600.0


def lifetime_saving_j(recovered_energy_j: float, efficiency: float, cycles: float) -> float:
    """Eq 4.4: E_sav = E_rec x eta_batt x O_batt [J] (the thesis divides by 3600 s to express E_rec in Wh)."""
    return recovered_energy_j * efficiency * cycles


def npv_annuity_eur(investment_eur: float, yearly_saving_eur: float, rate: float, years: int) -> float:
    """Closed form NPV of a constant yearly saving paid at the end of each of ``years`` years."""
    if rate == 0:
        return -investment_eur + yearly_saving_eur * years
    return -investment_eur + yearly_saving_eur * (1.0 - (1.0 + rate) ** -years) / rate


def _life_years(inp: CostInputs, e_batt_j: float) -> float:
    """Service life of one battery [years]: its calendar life or its cycle life, whichever ends first."""
    efc_per_cycle = inp.efc_per_cycle if inp.efc_per_cycle is not None else inp.recovered_energy_j / e_batt_j
    efc_per_year = inp.cycles_per_day * inp.days_per_year * efc_per_cycle
    if inp.cycle_life_efc is not None and efc_per_year > 0:
        return min(inp.life_years, inp.cycle_life_efc / efc_per_year)
    return inp.life_years


def _yearly(inp: CostInputs, e_batt_j: float) -> tuple[list[float], list[int], list[float]]:
    """Per year of the horizon (the last one possibly partial): energy saved [J], batteries replaced, share of the
    year covered. Capacity fades linearly with equivalent full cycles since the last replacement; a battery is
    replaced when its cycle life or its calendar life ends inside the horizon."""
    horizon = inp.horizon_years if inp.horizon_years is not None else inp.life_years
    cycles_per_year = inp.cycles_per_day * inp.days_per_year
    efc_per_cycle = inp.efc_per_cycle if inp.efc_per_cycle is not None else inp.recovered_energy_j / e_batt_j
    efc_per_year = cycles_per_year * efc_per_cycle
    life = _life_years(inp, e_batt_j)
    swaps = [k * life for k in range(1, int(horizon / life) + 2) if k * life < horizon - 1e-9]
    saved, replaced, shares = [], [], []
    for y in range(math.ceil(horizon - 1e-9)):
        t0, t1 = float(y), min(float(y + 1), horizon)
        fade = 0.0
        if inp.cycle_life_efc is not None:  # capacity at the middle of the year
            age_efc = ((0.5 * (t0 + t1)) % life) * efc_per_year
            fade = (1.0 - inp.eol_capacity_fraction) * min(age_efc / inp.cycle_life_efc, 1.0)
        per_cycle_j = min(inp.recovered_energy_j, e_batt_j * (1.0 - fade) * inp.usable_fraction)
        saved.append(lifetime_saving_j(per_cycle_j, inp.battery_efficiency, cycles_per_year * (t1 - t0)))
        replaced.append(sum(1 for t in swaps if t0 < t <= t1))
        shares.append(t1 - t0)
    return saved, replaced, shares


def cost_analysis(inp: CostInputs, source: str = "cost") -> dict[str, float | int | None]:
    """Thesis Table 4.3 figures (``battery_energy_kwh, investment_eur, lifetime_saving_mwh, cost_saving_eur,
    payback_years``) for one battery, plus ``npv_eur``, ``discounted_payback_years`` and replacements.

    ``lifetime_saving_mwh`` and ``cost_saving_eur`` are over the horizon (one battery life by default), after
    capacity fade; ``payback_years`` is the thesis's simple payback: investment / first year's cost saving (None
    when nothing is saved); ``discounted_payback_years``: when the discounted cash flow, replacements included,
    turns positive (None: not within the horizon); ``npv_eur`` includes the ``residual_value_eur`` of the battery
    in service at the end of the horizon (straight-line over its life); ``battery_life_years``: calendar or cycle
    life, whichever ends first. Raises InputError for inputs out of range.
    """
    probs = inp.problems()
    if probs:
        raise InputError([Problem(source, f, m) for f, m in probs])
    e_batt = battery_energy_j(inp.nominal_voltage_v, inp.stack_capacity_ah, inp.stacks_parallel)
    investment = e_batt / J_PER_KWH * inp.battery_price_eur_per_kwh
    eur_per_j = inp.energy_price_eur_per_mwh / (1000.0 * J_PER_KWH)
    saved, replaced, shares = _yearly(inp, e_batt)
    repl_cost = investment * inp.replacement_cost_fraction
    r = inp.discount_rate
    npv, disc_payback = -investment, None
    for y, (e, n) in enumerate(zip(saved, replaced, strict=True)):
        flow = (e * eur_per_j - n * repl_cost) / (1.0 + r) ** (y + 1)
        if disc_payback is None and flow > 0 and npv + flow >= 0:
            disc_payback = y + shares[y] * (-npv / flow)  # linear within the year
        npv += flow
    # the battery in service at the end of the horizon keeps the value of its remaining life (straight line)
    horizon = inp.horizon_years if inp.horizon_years is not None else inp.life_years
    life = _life_years(inp, e_batt)
    age = horizon - life * math.floor(horizon / life - 1e-9)
    residual = max(1.0 - age / life, 0.0) * (repl_cost if sum(replaced) else investment)
    npv += residual / (1.0 + r) ** horizon
    first_year_eur = saved[0] * eur_per_j / shares[0]
    return {
        "battery_energy_kwh": e_batt / J_PER_KWH,
        "investment_eur": investment,
        "lifetime_saving_mwh": sum(saved) / (1000.0 * J_PER_KWH),
        "cost_saving_eur": sum(saved) * eur_per_j,
        "payback_years": investment / first_year_eur if first_year_eur > 0 else None,
        "npv_eur": npv,
        "discounted_payback_years": disc_payback,
        "replacements": sum(replaced),
        "replacement_cost_eur": sum(replaced) * repl_cost,
        "residual_value_eur": residual,
        "battery_life_years": life,
        "horizon_years": horizon,
    }


def inputs_dict(inp: CostInputs) -> dict[str, float | int | None]:
    """The inputs as a flat dict (for the JSON output)."""
    return asdict(inp)
