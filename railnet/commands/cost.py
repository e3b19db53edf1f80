"""``railnet cost``: preliminary cost analysis of a lineside battery (thesis 4.6, Table 4.3; docs/cost.md)."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from railnet.cliutil import exit_with_problems
from railnet.errors import InputError, Problem
from railnet.studies.cost import J_PER_KWH, CostInputs, cost_analysis

# CostInputs field -> the option that sets it (for error messages)
OPTION_OF = {
    "recovered_energy_j": "--recovered-mj", "cycles_per_day": "--cycles-per-day",
    "nominal_voltage_v": "--voltage-v", "stack_capacity_ah": "--stack-ah", "stacks_parallel": "--stacks",
    "battery_price_eur_per_kwh": "--battery-eur-per-kwh", "battery_efficiency": "--efficiency",
    "energy_price_eur_per_mwh": "--energy-eur-per-mwh", "life_years": "--life-years",
    "days_per_year": "--days-per-year", "horizon_years": "--horizon-years", "discount_rate": "--discount-rate",
    "cycle_life_efc": "--cycle-life-efc", "eol_capacity_fraction": "--eol-capacity",
    "usable_fraction": "--usable-fraction", "replacement_cost_fraction": "--replacement-cost",
}
SUMMED = ("battery_energy_kwh", "investment_eur", "lifetime_saving_mwh", "cost_saving_eur", "npv_eur",
          "replacements", "replacement_cost_eur", "residual_value_eur")


def _fail(problems: list[Problem]) -> None:
    exit_with_problems(problems)


def _analyse(inp: CostInputs, from_run: bool = False) -> dict[str, Any]:
    probs = inp.problems()
    if probs:
        msgs = []
        for f, m in probs:
            if f == "recovered_energy_j":
                m = f"must be > 0 MJ, got {inp.recovered_energy_j / 1e6!r}"
            opt = "--runs-per-day" if from_run and f == "cycles_per_day" else OPTION_OF.get(f, f)
            msgs.append(Problem("railnet cost", opt, m))
        _fail(msgs)
    return cost_analysis(inp)


def run_devices(run_dir: Path, device: str | None) -> dict[str, dict[str, Any]]:
    """The lineside batteries of a finished run: ``{id: summary.json storage.devices entry}`` (InputError if the
    directory is not a run, has no battery, or lacks the per-device figures)."""
    src = str(run_dir / "summary.json")
    try:
        summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError.single(str(run_dir), "", "no summary.json: not a complete railnet run directory") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError.single(src, "", f"cannot be read as JSON: {exc}") from None
    devices = (summary.get("storage") or {}).get("devices") or {}
    batts = {k: v for k, v in devices.items() if isinstance(v, dict) and v.get("nominal_energy_kwh") is not None}
    if not batts:
        if devices and not any("charge_kwh" in v for v in devices.values() if isinstance(v, dict)):
            raise InputError.single(src, "storage.devices", "no per-device charge_kwh / nominal_energy_kwh: the run "
                                    "was written by an older railnet; run it again")
        raise InputError.single(src, "storage.devices", "the run has no lineside battery")
    if device is not None:
        if device not in batts:
            raise InputError.single(src, "storage.devices", f"no battery {device!r}; batteries: "
                                    + ", ".join(sorted(batts)))
        batts = {device: batts[device]}
    return batts


def from_run_inputs(base: CostInputs, dev: dict[str, Any], runs_per_day: float) -> CostInputs | None:
    """Cost inputs of one battery of a run: E_rec = the energy it took from the line in the run, one cycle per
    repetition of the run (``runs_per_day`` a day), its equivalent full cycles per run for the fade; its own
    V_0 and C_0. None when it took nothing."""
    charge_j = float(dev.get("charge_kwh", 0.0)) * J_PER_KWH
    if not charge_j > 0:
        return None
    return replace(base, recovered_energy_j=charge_j, cycles_per_day=runs_per_day,
                   nominal_voltage_v=float(dev["nominal_voltage_v"]), stack_capacity_ah=float(dev["capacity_ah"]),
                   stacks_parallel=1, efc_per_cycle=float(dev.get("equivalent_full_cycles", 0.0)))


def total(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Sum of several batteries' analyses; paybacks of the whole investment."""
    out: dict[str, Any] = {k: sum(r[k] for r in results.values()) for k in SUMMED}
    yearly = sum(r["investment_eur"] / r["payback_years"] for r in results.values() if r["payback_years"])
    out["payback_years"] = out["investment_eur"] / yearly if yearly > 0 else None
    return out


def _table(rows: list[tuple[str, str]], title: str) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(title=title, show_header=False)
    t.add_column("figure")
    t.add_column("value", justify="right")
    for k, v in rows:
        t.add_row(k, v)
    Console().print(t)


def _fmt(r: dict[str, Any]) -> list[tuple[str, str]]:
    def yrs(x: float | None) -> str:
        return "not within the horizon" if x is None else f"{x:.1f} years"

    return [
        ("battery energy (Eq 4.3)", f"{r['battery_energy_kwh']:,.0f} kWh"),
        ("investment", f"{r['investment_eur'] / 1e3:,.1f} kEUR"),
        ("saving energy over the horizon (Eq 4.4)", f"{r['lifetime_saving_mwh']:,.0f} MWh"),
        ("electrical energy cost saving", f"{r['cost_saving_eur'] / 1e3:,.1f} kEUR"),
        ("payback time", yrs(r["payback_years"])),
        ("net present value", f"{r['npv_eur'] / 1e3:,.0f} kEUR"),
        ("discounted payback", yrs(r.get("discounted_payback_years"))),
        ("battery replacements", f"{r['replacements']} ({r['replacement_cost_eur'] / 1e3:,.0f} kEUR)"),
        ("residual value at the horizon", f"{r['residual_value_eur'] / 1e3:,.0f} kEUR"),
    ]


def cost(
    recovered_mj: Annotated[float | None, typer.Option(help="energy recovered into the battery per cycle [MJ]")] = None,
    cycles_per_day: Annotated[float | None, typer.Option(help="battery cycles a day")] = None,
    from_run: Annotated[Path | None, typer.Option(
        help="take E_rec and the cycles from a run directory (its lineside batteries)")] = None,
    runs_per_day: Annotated[float | None, typer.Option(
        help="with --from-run: how many times a day the simulated service repeats (one battery cycle each)")] = None,
    device: Annotated[str | None, typer.Option(help="with --from-run: one battery id (default: all)")] = None,
    baseline: Annotated[Path | None, typer.Option(
        help="with --from-run: the same scenario run without the batteries; the saving is then the drop of the "
             "substations' energy net of stored energy, as railnet optimise storage counts it")] = None,
    voltage_v: Annotated[float, typer.Option(help="nominal battery voltage V_0 [V]")] = 3700.0,
    stack_ah: Annotated[float, typer.Option(help="capacity of one stack [Ah]")] = 53.0,
    stacks: Annotated[int, typer.Option(help="stacks in parallel (C_0 = stacks x stack capacity)")] = 4,
    battery_eur_per_kwh: Annotated[float, typer.Option(help="battery price [EUR/kWh]")] = 600.0,
    efficiency: Annotated[float, typer.Option(help="battery efficiency eta_batt (0-1]")] = 0.9,
    energy_eur_per_mwh: Annotated[float, typer.Option(help="price of electrical energy [EUR/MWh]")] = 100.0,
    life_years: Annotated[float, typer.Option(help="calendar life of a battery [years]")] = 15.0,
    days_per_year: Annotated[float, typer.Option(help="operating days a year")] = 365.0,
    horizon_years: Annotated[float | None, typer.Option(help="evaluation period [years] (default: one life)")] = None,
    discount_rate: Annotated[float, typer.Option(help="discount rate a year for the NPV, e.g. 0.04")] = 0.0,
    cycle_life_efc: Annotated[float | None, typer.Option(
        help="cycle life in equivalent full cycles (default: calendar life only)")] = None,
    eol_capacity: Annotated[float, typer.Option(help="capacity left at the end of the cycle life (0-1]")] = 0.8,
    usable_fraction: Annotated[float, typer.Option(help="share of the capacity one cycle may use (0-1]")] = 1.0,
    replacement_cost: Annotated[float, typer.Option(help="replacement cost as a share of the investment")] = 1.0,
    demand_charge: Annotated[float, typer.Option(
        "--demand-charge-eur-per-kw-month", help="with --baseline: a grid tariff's demand charge [EUR per kW of "
        "15-min peak per month]; the peak reduction at the substations is valued beside the energy")] = 0.0,
    as_json: Annotated[bool, typer.Option("--json", help="print only the JSON object")] = False,
) -> None:
    """Preliminary cost analysis of a lineside battery (thesis 4.6): battery energy (Eq 4.3), saving over its life
    (Eq 4.4), cost saving and payback; beyond the thesis NPV, capacity fade and replacements. The defaults are the
    thesis's (4 x 1010 cells, 3700 V, 53 Ah per stack, 600 EUR/kWh, 90 %, 100 EUR/MWh, 15 years).

    Example: railnet cost --recovered-mj 400 --cycles-per-day 15
    """
    base = CostInputs(recovered_energy_j=1.0, cycles_per_day=1.0, nominal_voltage_v=voltage_v,
                      stack_capacity_ah=stack_ah, stacks_parallel=stacks, battery_price_eur_per_kwh=battery_eur_per_kwh,
                      battery_efficiency=efficiency, energy_price_eur_per_mwh=energy_eur_per_mwh,
                      life_years=life_years, days_per_year=days_per_year, horizon_years=horizon_years,
                      discount_rate=discount_rate, cycle_life_efc=cycle_life_efc, eol_capacity_fraction=eol_capacity,
                      usable_fraction=usable_fraction, replacement_cost_fraction=replacement_cost)
    if not (math.isfinite(demand_charge) and 0.0 <= demand_charge <= 1000.0):
        _fail([Problem("railnet cost", "--demand-charge-eur-per-kw-month", f"must be within [0, 1000] EUR/kW/month, "
                       f"got {demand_charge:g}")])
    if demand_charge > 0 and baseline is None:
        _fail([Problem("railnet cost", "--demand-charge-eur-per-kw-month", "only with --from-run and --baseline "
                       "(the peak reduction is the run's against the baseline's)")])
    if from_run is None:
        missing = [Problem("railnet cost", o, "required (or give --from-run RUN_DIR)")
                   for o, v in (("--recovered-mj", recovered_mj), ("--cycles-per-day", cycles_per_day)) if v is None]
        if runs_per_day is not None or device is not None or baseline is not None:
            missing.append(Problem("railnet cost", "--runs-per-day/--device/--baseline", "only with --from-run"))
        if missing:
            _fail(missing)
        assert recovered_mj is not None and cycles_per_day is not None
        r = _analyse(replace(base, recovered_energy_j=recovered_mj * 1e6 if math.isfinite(recovered_mj)
                             else recovered_mj, cycles_per_day=cycles_per_day))
        if as_json:
            typer.echo(json.dumps(r, indent=2))
            return
        _table([("recovered energy", f"{recovered_mj:g} MJ"), ("battery cycles a day", f"{cycles_per_day:g}"),
                *_fmt(r)], "Battery cost analysis (thesis 4.6)")
        return
    if recovered_mj is not None or cycles_per_day is not None:
        _fail([Problem("railnet cost", "--from-run", "give either --from-run or --recovered-mj/--cycles-per-day")])
    if runs_per_day is None:
        _fail([Problem("railnet cost", "--runs-per-day", "required with --from-run (repetitions of the run a day)")])
    assert runs_per_day is not None
    try:
        batts = run_devices(from_run, device)
    except InputError as exc:
        _fail(exc.problems)
    if baseline is not None:
        if device is not None:
            _fail([Problem("railnet cost", "--device", "not with --baseline: the saving is the run's, all its "
                           "batteries together")])
        _net_saving(from_run, baseline, batts, base, runs_per_day, as_json, demand_charge)
        return
    results: dict[str, dict[str, Any]] = {}
    inputs: dict[str, CostInputs] = {}
    for did, dev in batts.items():
        inp = from_run_inputs(base, dev, runs_per_day)
        if inp is None:
            continue
        inputs[did] = inp
        results[did] = _analyse(inp, from_run=True)
    if not results:
        _fail([Problem(str(from_run / "summary.json"), "storage.devices", "no battery took energy from the line "
                       "in this run: nothing to save")])
    tot = total(results)
    if as_json:
        typer.echo(json.dumps({**tot, "devices": results}, indent=2))
        return
    for did, r in results.items():
        inp = inputs[did]
        _table([("recovered energy per run", f"{inp.recovered_energy_j / 1e6:.1f} MJ"),
                ("runs (cycles) a day", f"{runs_per_day:g}"),
                ("equivalent full cycles per run", f"{inp.efc_per_cycle:.3f}"), *_fmt(r)], f"Battery {did}")
    if len(results) > 1:
        _table([(k, v) for k, v in _fmt({**tot, "discounted_payback_years": None}) if "discounted" not in k],
               f"All {len(results)} batteries")


def _read_summary(run_dir: Path) -> dict[str, Any]:
    try:
        return json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError.single(str(run_dir), "", "no summary.json: not a complete railnet run directory") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError.single(str(run_dir / "summary.json"), "", f"cannot be read as JSON: {exc}") from None


def net_saving_analysis(run: dict[str, Any], baseline: dict[str, Any], batts: dict[str, dict[str, Any]],
                        base: CostInputs, runs_per_day: float, demand_eur_per_kw_month: float = 0.0) -> dict[str, Any]:
    """The batteries of ``run`` priced on the net saving against ``baseline`` (summary.json dicts): the saving per
    run of :func:`railnet.analysis.energy.storage_saving_kwh`, each battery's investment (its Eq 4.3 energy x price)
    and life (calendar, or cycle life at its simulated cycling), the cash flows of
    :func:`railnet.optimise.storage_value.cash_flows` (railnet optimise storage's); the efficiency is inside the
    simulation and not applied again. ``demand_eur_per_kw_month`` > 0 adds the demand charge saved on the
    substations' 15-min peaks (railnet.supply.demand) to the yearly saving and the NPV."""
    from railnet.analysis.energy import storage_saving_kwh
    from railnet.optimise.storage_value import Economics, KindCost, cash_flows, investment_eur, life_years

    horizon = base.horizon_years if base.horizon_years is not None else base.life_years
    if float(horizon) != int(horizon):
        raise InputError.single("railnet cost", "--horizon-years", f"must be whole years with --baseline, got "
                                f"{horizon:g}")
    econ = Economics(runs_per_day=runs_per_day, days_per_year=base.days_per_year,
                     energy_price_eur_per_mwh=base.energy_price_eur_per_mwh, horizon_years=int(horizon),
                     discount_rate=base.discount_rate,
                     costs={"battery": KindCost(base.battery_price_eur_per_kwh, 0.0, base.life_years,
                                                base.cycle_life_efc)})
    devs = {d: (investment_eur("battery", float(v["nominal_energy_kwh"]), 0.0, econ),
                life_years("battery", float(v.get("equivalent_full_cycles", 0.0)), econ)) for d, v in batts.items()}
    saving = storage_saving_kwh(baseline, run)
    cf = cash_flows(saving, list(devs.values()), econ)
    if demand_eur_per_kw_month > 0:
        from railnet.supply.demand import demand_saving, present_value

        d = demand_saving(baseline, run, demand_eur_per_kw_month)
        cf["npv_energy_only_eur"] = cf["npv_eur"]
        cf["npv_eur"] += present_value(d["yearly_demand_saving_eur"], econ.horizon_years, econ.discount_rate)
        cf["demand"] = d
    return {"saving_kwh_per_run": saving, **cf,
            "devices": {d: {"investment_eur": i, "life_years": life} for d, (i, life) in devs.items()}}


def _net_saving(run_dir: Path, baseline_dir: Path, batts: dict[str, dict[str, Any]], base: CostInputs,
                runs_per_day: float, as_json: bool, demand_charge: float = 0.0) -> None:
    try:
        r = net_saving_analysis(_read_summary(run_dir), _read_summary(baseline_dir), batts, base, runs_per_day,
                                demand_charge)
    except InputError as exc:
        _fail(exc.problems)
    if as_json:
        typer.echo(json.dumps(r, indent=2))
        return
    _table([("batteries", ", ".join(batts)),
            ("saving per run (net of stored energy, against the baseline)", f"{r['saving_kwh_per_run']:,.1f} kWh"),
            ("runs a day", f"{runs_per_day:g}"),
            ("investment", f"{r['investment_eur'] / 1e3:,.1f} kEUR"),
            ("yearly saving", f"{r['yearly_saving_mwh']:,.1f} MWh ({r['yearly_saving_eur'] / 1e3:,.1f} kEUR)"),
            ("saving energy over the horizon", f"{r['lifetime_saving_mwh']:,.0f} MWh"),
            ("replacements (undiscounted)", f"{r['replacement_cost_eur'] / 1e3:,.0f} kEUR"),
            ("residual value at the horizon", f"{r['residual_value_eur'] / 1e3:,.0f} kEUR"),
            *([("15-min peak reduction (all substations)", f"{r['demand']['peak_reduction_total_kw']:,.0f} kW"),
               ("yearly demand-charge saving", f"{r['demand']['yearly_demand_saving_eur'] / 1e3:,.1f} kEUR"),
               ("net present value, energy only", f"{r['npv_energy_only_eur'] / 1e3:,.1f} kEUR")]
              if "demand" in r else []),
            ("net present value", f"{r['npv_eur'] / 1e3:,.1f} kEUR")],
           f"Batteries of {run_dir} against {baseline_dir}")
