"""The optimiser's cash flows follow the project's cost model: one battery without capacity fade gives
railnet.studies.cost.cost_analysis's NPV (replacement at end of cycle life, residual value, discounting); several
devices add their investments; the annuity closed form holds without replacement."""

from __future__ import annotations

import pytest

from railnet.optimise.storage_value import DEFAULT_COSTS, Economics, cash_flows, investment_eur, life_years
from railnet.studies.cost import CostInputs, cost_analysis, npv_annuity_eur


@pytest.mark.parametrize(("cycle_life", "rate", "horizon"), [(None, 0.0, 15), (5000.0, 0.04, 15), (2000.0, 0.07, 20),
                                                             (300.0, 0.0, 15)])
def test_single_battery_equals_cost_model(cycle_life, rate, horizon):
    saving_kwh, runs, efc = 40.0, 15.0, 0.06  # per run: saving and equivalent full cycles
    costs = {**DEFAULT_COSTS, "battery": DEFAULT_COSTS["battery"].__class__(600.0, 0.0, 15.0, cycle_life)}
    econ = Economics(runs_per_day=runs, horizon_years=horizon, discount_rate=rate, costs=costs)
    inv = investment_eur("battery", 784.4, 4e6, econ)
    cf = cash_flows(saving_kwh, [(inv, life_years("battery", efc, econ))], econ)
    ref = cost_analysis(CostInputs(recovered_energy_j=saving_kwh * 3.6e6, cycles_per_day=runs,
                                   nominal_voltage_v=3700.0, stack_capacity_ah=53.0, stacks_parallel=4,
                                   battery_efficiency=1.0, horizon_years=horizon, discount_rate=rate,
                                   cycle_life_efc=cycle_life, efc_per_cycle=efc, eol_capacity_fraction=1.0))
    assert inv == pytest.approx(ref["investment_eur"], rel=1e-3)  # 784.4 kWh vs 3700 V x 212 Ah
    inv_ref = ref["investment_eur"]
    cf = cash_flows(saving_kwh, [(inv_ref, life_years("battery", efc, econ))], econ)
    assert cf["npv_eur"] == pytest.approx(ref["npv_eur"], rel=1e-9, abs=1e-6)
    assert cf["replacement_cost_eur"] == pytest.approx(ref["replacement_cost_eur"])
    assert cf["residual_value_eur"] == pytest.approx(ref["residual_value_eur"])


def test_two_devices_and_annuity():
    econ = Economics(runs_per_day=10, discount_rate=0.05, horizon_years=15)
    one = cash_flows(30.0, [(100e3, 15.0)], econ)
    y = 30.0 * 10 * 365 / 1000 * 100.0
    assert one["npv_eur"] == pytest.approx(npv_annuity_eur(100e3, y, 0.05, 15))
    two = cash_flows(30.0, [(100e3, 15.0), (50e3, 15.0)], econ)
    assert two["npv_eur"] == pytest.approx(one["npv_eur"] - 50e3)
    long_life = cash_flows(30.0, [(100e3, 30.0)], econ)  # half its life left at the horizon
    assert long_life["residual_value_eur"] == pytest.approx(50e3)
    assert long_life["npv_eur"] == pytest.approx(one["npv_eur"] + 50e3 / 1.05**15)
