"""What a set of storage devices is worth: investment, service life from cycling, net present value.

The cash-flow rules are those of the project's cost model (railnet.studies.cost, thesis 4.6 Eq 4.3-4.4 and its
extensions), applied to several devices sharing one energy saving:

- the saving of a simulated run, net of the change of stored energy [kWh], happens ``runs_per_day`` times a day,
  ``days_per_year`` days a year, at ``energy_price_eur_per_mwh`` (Eq 4.4 with the efficiency already inside the
  simulation);
- each device costs its investment at year 0: energy [kWh] x price per kWh + power [kW] x price per kW
  (Eq 4.3 gives a battery's energy);
- a device's life is its calendar life or its cycle life, whichever ends first; its equivalent full cycles per
  year come from the simulated throughput; a device whose life ends inside the horizon is replaced at its
  investment; the device in service at the horizon keeps a straight-line residual value;
- cash flows are discounted at ``discount_rate`` at the end of each year.

With one battery, no capacity fade and a saving per cycle below its capacity this is exactly
:func:`railnet.studies.cost.cost_analysis`'s ``npv_eur`` (tests/optimise/test_storage_value.py). Capacity fade
is priced through the replacement at end of cycle life, not as a smaller saving.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from railnet.errors import InputError, Problem


@dataclass(frozen=True)
class KindCost:
    """Prices [EUR/kWh of usable energy, EUR/kW of rating] and lives [years, equivalent full cycles or None]."""

    eur_per_kwh: float
    eur_per_kw: float
    calendar_life_years: float
    cycle_life_efc: float | None


DEFAULT_COSTS = {
    # thesis 4.6: 600 EUR/kWh for the battery, 15 years; 5000 full cycles to end of life is an assumption
    "battery": KindCost(600.0, 0.0, 15.0, 5000.0),
    # assumptions (order of magnitude of wayside supercapacitor banks): 10 000 EUR/kWh usable + the converter
    "supercap": KindCost(10_000.0, 100.0, 15.0, 1.0e6),
    # assumption: an inverter of a reversible substation, 200 EUR/kW, 25 years, no cycle wear
    "reversible": KindCost(0.0, 200.0, 25.0, None),
}


@dataclass(frozen=True)
class Economics:
    """How a saving per simulated run becomes money (defaults: the thesis's 4.6 figures, no discounting)."""

    runs_per_day: float = 1.0
    days_per_year: float = 365.0
    energy_price_eur_per_mwh: float = 100.0
    horizon_years: int = 15
    discount_rate: float = 0.0
    costs: dict[str, KindCost] = field(default_factory=lambda: dict(DEFAULT_COSTS))

    def problems(self) -> list[Problem]:
        """Every input out of range (NaN and inf included), as ``--option`` problems."""
        out = []
        checks = [("--runs-per-day", self.runs_per_day, 0.0, False, 1e6), ("--days-per-year", self.days_per_year,
                  0.0, False, 366.0), ("--energy-price", self.energy_price_eur_per_mwh, 0.0, True, 1e6),
                  ("--horizon-years", self.horizon_years, 1, True, 100), ("--discount-rate", self.discount_rate,
                  -0.5, False, 1.0)]
        for opt, v, lo, lo_in, hi in checks:
            if not (isinstance(v, int | float) and math.isfinite(v) and (v >= lo if lo_in else v > lo) and v <= hi):
                out.append(Problem(opt, "", f"must be {'>=' if lo_in else '>'} {lo:g} and <= {hi:g}, got {v!r}"))
        for kind, c in self.costs.items():
            for name, v in (("eur-per-kwh", c.eur_per_kwh), ("eur-per-kw", c.eur_per_kw)):
                if not (math.isfinite(v) and v >= 0):
                    out.append(Problem(f"--{kind}-{name}", "", f"must be a finite price >= 0, got {v!r}"))
        return out

    def as_dict(self) -> dict:
        return {**{k: v for k, v in asdict(self).items() if k != "costs"},
                "costs": {k: asdict(v) for k, v in self.costs.items()}}


def investment_eur(kind: str, energy_kwh: float, power_w: float, econ: Economics) -> float:
    """A device's investment [EUR]."""
    c = econ.costs[kind]
    return energy_kwh * c.eur_per_kwh + power_w / 1e3 * c.eur_per_kw


def life_years(kind: str, efc_per_run: float, econ: Economics) -> float:
    """Service life [years]: calendar life, or cycle life at the simulated cycling, whichever ends first."""
    c = econ.costs[kind]
    efc_per_year = efc_per_run * econ.runs_per_day * econ.days_per_year
    if c.cycle_life_efc is not None and efc_per_year > 0:
        return min(c.calendar_life_years, c.cycle_life_efc / efc_per_year)
    return c.calendar_life_years


def cash_flows(saving_kwh_per_run: float, devices: list[tuple[float, float]], econ: Economics) -> dict[str, float]:
    """NPV and its parts for ``devices`` = [(investment EUR, life years)] sharing one saving [kWh per run].

    Returns ``investment_eur``, ``replacement_cost_eur`` (undiscounted), ``residual_value_eur`` (at the horizon,
    undiscounted), ``yearly_saving_mwh``, ``yearly_saving_eur``, ``lifetime_saving_mwh`` and ``npv_eur``."""
    h = econ.horizon_years
    r = econ.discount_rate
    yearly_kwh = saving_kwh_per_run * econ.runs_per_day * econ.days_per_year
    yearly_eur = yearly_kwh / 1000.0 * econ.energy_price_eur_per_mwh
    inv = sum(i for i, _ in devices)
    npv, repl_total, residual = -inv, 0.0, 0.0
    for y in range(1, h + 1):
        repl = 0.0
        for i, life in devices:  # replacements at k x life inside (y - 1, y], strictly before the horizon
            repl += i * sum(1 for k in range(1, int(h / life) + 2) if y - 1 < k * life <= y and k * life < h - 1e-9)
        repl_total += repl
        npv += (yearly_eur - repl) / (1.0 + r) ** y
    for i, life in devices:
        age = h - life * math.floor(h / life - 1e-9)
        residual += max(1.0 - age / life, 0.0) * i
    npv += residual / (1.0 + r) ** h
    return {"investment_eur": inv, "replacement_cost_eur": repl_total, "residual_value_eur": residual,
            "yearly_saving_mwh": yearly_kwh / 1000.0, "yearly_saving_eur": yearly_eur,
            "lifetime_saving_mwh": yearly_kwh * h / 1000.0, "npv_eur": npv}


def check(econ: Economics) -> None:
    """Raise InputError for economics out of range."""
    probs = econ.problems()
    if probs:
        raise InputError(probs)
