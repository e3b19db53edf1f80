"""Demand-charge valuation (issue 23 item 6, the part done): the 15-min peak reduction priced per kW and month,
added to the NPV of ``railnet cost --baseline``."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from cli import app
from railnet.commands.cost import net_saving_analysis
from railnet.studies.cost import CostInputs
from railnet.supply.demand import demand_saving, peak_15min_kw, present_value


def _summary(peaks_kw: dict[str, float], substations_kwh: float, metered: bool = True) -> dict:
    key = "peak_grid_power_w_15min_metered" if metered else "peak_power_w_15min"
    return {"energy_kwh": {"substations": substations_kwh, "grid_return": 0.0},
            "energy_kwh_net": {"storage_stored_change": 0.0, "substations_net": substations_kwh},
            "substations": {s: {key: p * 1e3} for s, p in peaks_kw.items()}}


def test_peak_reduction_priced_per_kw_and_month():
    base, run = _summary({"A": 6000.0, "B": 5000.0}, 1000.0), _summary({"A": 5200.0, "B": 5100.0}, 990.0)
    d = demand_saving(base, run, 8.0)
    assert d["peak_reduction_kw"] == {"A": pytest.approx(800.0), "B": pytest.approx(-100.0)}
    assert d["yearly_demand_saving_eur"] == pytest.approx(700.0 * 8.0 * 12)


def test_supply_quality_window_is_the_fallback_peak():
    s = {"substations": {"A": {}}, "supply_quality": {"substations": {"A": {"windows": {"15min": {
        "max_mean_power_w": 4.2e6}}}}}}
    assert peak_15min_kw(s) == {"A": pytest.approx(4200.0)}
    assert peak_15min_kw(_summary({"A": 3000.0}, 1.0, metered=False)) == {"A": pytest.approx(3000.0)}


def test_npv_gains_the_present_value_of_the_demand_saving():
    base, run = _summary({"A": 6000.0}, 1000.0), _summary({"A": 5000.0}, 990.0)
    batts = {"X": {"nominal_energy_kwh": 800.0, "equivalent_full_cycles": 0.1}}
    inp = CostInputs(recovered_energy_j=1.0, cycles_per_day=1.0, discount_rate=0.04)
    energy = net_saving_analysis(run, base, batts, inp, 10.0)
    both = net_saving_analysis(run, base, batts, inp, 10.0, demand_eur_per_kw_month=5.0)
    pv = present_value(1000.0 * 5.0 * 12, 15, 0.04)
    assert both["npv_energy_only_eur"] == pytest.approx(energy["npv_eur"])
    assert both["npv_eur"] == pytest.approx(energy["npv_eur"] + pv)
    assert pv == pytest.approx(60000.0 * (1 - 1.04**-15) / 0.04)


@pytest.mark.parametrize(("args", "text"), [
    (["--recovered-mj", "400", "--cycles-per-day", "15", "--demand-charge-eur-per-kw-month", "5"],
     "only with --from-run and --baseline"),
    (["--recovered-mj", "400", "--cycles-per-day", "15", "--demand-charge-eur-per-kw-month", "-1"],
     "must be within [0, 1000] EUR/kW/month, got -1"),
])
def test_demand_charge_bad_input(args, text):
    r = CliRunner().invoke(app, ["cost", *args])
    assert r.exit_code == 2 and text in r.output, r.output
