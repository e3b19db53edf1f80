"""Cost analysis (thesis 4.6): Table 4.3 reproduced, Eq 4.3/4.4 by hand on an unseen case, NPV closed form,
capacity fade and replacement, the CLI (JSON object, bad input exit 2, --from-run)."""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

from cli import app
from railnet.errors import InputError
from railnet.studies.cost import CostInputs, cost_analysis, npv_annuity_eur

runner = CliRunner()

# Table 4.3 as printed: (E_rec MJ, cycles/day) -> (saving MWh, cost saving kEUR, payback years), with the unit of
# the last printed digit of each figure
TABLE_4_3 = {(400.0, 15.0): ((8200.0, 100.0), (820.0, 10.0), (8.5, 0.1)),
             (200.0, 18.0): ((4900.0, 100.0), (492.0, 1.0), (14.3, 0.1))}


def _cli_json(*args: str) -> dict:
    r = runner.invoke(app, ["cost", *args, "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


@pytest.mark.parametrize("case", list(TABLE_4_3))
def test_table_4_3_reproduced_to_its_printed_digits(case):
    e_mj, cycles = case
    r = _cli_json("--recovered-mj", f"{e_mj}", "--cycles-per-day", f"{cycles}")
    assert set(r) >= {"battery_energy_kwh", "investment_eur", "lifetime_saving_mwh", "cost_saving_eur",
                      "payback_years"}
    assert round(r["battery_energy_kwh"]) == 784  # Eq 4.3: 3700 V x 4 x 53 Ah
    assert abs(r["investment_eur"] - 470_000) < 1_000  # "about 470000 EUR"
    (sav, u_sav), (eur, u_eur), (pay, u_pay) = TABLE_4_3[case]
    # the table's figures are the inputs' results cut (not rounded) to the printed digit
    for ours, printed, unit in ((r["lifetime_saving_mwh"], sav, u_sav), (r["cost_saving_eur"] / 1e3, eur, u_eur),
                                (r["payback_years"], pay, u_pay)):
        assert printed <= ours < printed + unit + 1e-9, (ours, printed)


def test_the_first_payback_is_8_6_years_the_table_prints_8_5():
    r = cost_analysis(CostInputs(recovered_energy_j=400e6, cycles_per_day=15))
    assert round(r["payback_years"], 1) == 8.6  # 470,640 EUR / 54,750 EUR a year = 8.596 years
    assert round(cost_analysis(CostInputs(200e6, 18))["payback_years"], 1) == 14.3


def test_unseen_case_follows_eq_4_3_and_4_4_by_hand():
    inp = CostInputs(recovered_energy_j=123e6, cycles_per_day=7.0, nominal_voltage_v=1500.0, stack_capacity_ah=40.0,
                     stacks_parallel=3, battery_price_eur_per_kwh=450.0, battery_efficiency=0.85,
                     energy_price_eur_per_mwh=140.0, life_years=12.0)
    r = cost_analysis(inp)
    e_batt_kwh = 1500.0 * 3 * 40.0 / 1000.0  # Eq 4.3: 180 kWh
    cycles = 7.0 * 365.0 * 12.0  # O_batt
    e_sav_mwh = 123e6 / 3600.0 * 0.85 * cycles / 1e6  # Eq 4.4 in Wh -> MWh
    assert r["battery_energy_kwh"] == pytest.approx(e_batt_kwh, rel=1e-12)
    assert r["investment_eur"] == pytest.approx(e_batt_kwh * 450.0, rel=1e-12)
    assert r["lifetime_saving_mwh"] == pytest.approx(e_sav_mwh, rel=1e-12)
    assert r["cost_saving_eur"] == pytest.approx(e_sav_mwh * 140.0, rel=1e-12)
    assert r["payback_years"] == pytest.approx(e_batt_kwh * 450.0 / (e_sav_mwh * 140.0 / 12.0), rel=1e-12)
    assert r["replacements"] == 0 and r["residual_value_eur"] == 0.0


@pytest.mark.parametrize("rate", [0.0, 0.03, 0.08])
def test_npv_is_the_annuity_closed_form(rate):
    inp = CostInputs(recovered_energy_j=400e6, cycles_per_day=15, discount_rate=rate)
    r = cost_analysis(inp)
    yearly = r["cost_saving_eur"] / 15.0
    assert r["npv_eur"] == pytest.approx(npv_annuity_eur(r["investment_eur"], yearly, rate, 15), rel=1e-12)
    if rate == 0.0:
        assert r["npv_eur"] == pytest.approx(r["cost_saving_eur"] - r["investment_eur"], rel=1e-12)
        assert r["discounted_payback_years"] == pytest.approx(r["payback_years"], rel=1e-12)
    elif r["npv_eur"] < 0:  # at 8 % the 15 yearly savings are worth less than the investment
        assert r["discounted_payback_years"] is None
    else:
        # annual flows, linear within the paying year: between the simple payback and the annuity inversion's
        # next whole year
        n_exact = -math.log(1.0 - rate * r["investment_eur"] / yearly) / math.log(1.0 + rate)
        assert r["payback_years"] < r["discounted_payback_years"] <= math.ceil(n_exact)
        assert r["discounted_payback_years"] == pytest.approx(n_exact, abs=0.1)


def test_cycle_life_shorter_than_the_horizon_buys_a_replacement_and_leaves_a_residual_value():
    # 111.1 kWh a cycle of a 784.4 kWh battery: 0.1417 EFC a cycle, 775.6 EFC a year -> 6000 EFC in 7.74 years
    r = cost_analysis(CostInputs(400e6, 15, cycle_life_efc=6000.0))
    life = 6000.0 / (400e6 / (784.4 * 3.6e6) * 15 * 365)
    assert r["battery_life_years"] == pytest.approx(life, rel=1e-12)
    assert r["replacements"] == 1
    assert r["replacement_cost_eur"] == pytest.approx(r["investment_eur"])
    assert r["residual_value_eur"] == pytest.approx(r["investment_eur"] * (1.0 - (15.0 - life) / life), rel=1e-9)
    assert r["npv_eur"] == pytest.approx(r["cost_saving_eur"] - 2 * r["investment_eur"] + r["residual_value_eur"])


def test_capacity_fade_caps_the_energy_of_a_cycle():
    # E_rec of the whole battery each cycle: the faded capacity (linear to 80 % at end of life) binds every year
    e_batt_j = 784.4 * 3.6e6
    full = cost_analysis(CostInputs(e_batt_j, 1.0))
    faded = cost_analysis(CostInputs(e_batt_j, 1.0, cycle_life_efc=1e6, eol_capacity_fraction=0.8))
    # 365 EFC a year out of 1e6: fade 0.2 x 365 (y + 0.5) / 1e6 at mid-year y
    mean_keep = sum(1.0 - 0.2 * 365.0 * (y + 0.5) / 1e6 for y in range(15)) / 15
    assert faded["lifetime_saving_mwh"] == pytest.approx(full["lifetime_saving_mwh"] * mean_keep, rel=1e-12)


@pytest.mark.parametrize("args, option", [
    (["--recovered-mj", "-5", "--cycles-per-day", "15"], "--recovered-mj"),
    (["--recovered-mj", "nan", "--cycles-per-day", "15"], "--recovered-mj"),
    (["--recovered-mj", "400", "--cycles-per-day", "0"], "--cycles-per-day"),
    (["--recovered-mj", "400", "--cycles-per-day", "inf"], "--cycles-per-day"),
    (["--recovered-mj", "400", "--cycles-per-day", "15", "--efficiency", "1.5"], "--efficiency"),
    (["--recovered-mj", "400", "--cycles-per-day", "15", "--stacks", "0"], "--stacks"),
    (["--recovered-mj", "400"], "--cycles-per-day"),
    (["--from-run", "nowhere"], "--runs-per-day"),
])
def test_bad_input_is_a_clear_error_with_exit_2(args, option):
    r = runner.invoke(app, ["cost", *args])
    assert r.exit_code == 2, r.output
    assert option in r.stderr and "Traceback" not in r.output


def test_model_rejects_bad_inputs_naming_the_field():
    with pytest.raises(InputError) as e:
        cost_analysis(CostInputs(recovered_energy_j=1e6, cycles_per_day=1, discount_rate=float("nan")))
    assert "discount_rate" in str(e.value)


def test_several_batteries_add_up_and_pay_back_together():
    from railnet.commands.cost import total

    a = cost_analysis(CostInputs(400e6, 15))
    b = cost_analysis(CostInputs(200e6, 18))
    t = total({"a": a, "b": b})
    assert t["investment_eur"] == pytest.approx(2 * 470_640.0)
    assert t["cost_saving_eur"] == pytest.approx(a["cost_saving_eur"] + b["cost_saving_eur"])
    yearly = (a["cost_saving_eur"] + b["cost_saving_eur"]) / 15.0
    assert t["payback_years"] == pytest.approx(2 * 470_640.0 / yearly)
