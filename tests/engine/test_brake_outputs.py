"""Brake applications per train and the rheostat / pneumatic power columns of the trains table."""

from __future__ import annotations

import pytest
from conftest import SIMPLE_VEHICLE, timetable_run

import railnet


@pytest.mark.parametrize("stops, expected", [([], 1), ([{"station": "B", "dwell_s": 30.0}], 2)])
def test_one_brake_application_per_stop_on_a_level_line(files, stops, expected):
    scn = railnet.load_scenario(files.scenario([timetable_run(stops=stops)], dt_s=0.5))
    s = railnet.simulate(scn).summary
    assert s["trains"]["T1"]["brake_applications"] == expected


def test_power_columns_integrate_to_the_ledger(files):
    # no regeneration: the electric brake burns in the rheostat; a weak electric brake leaves work to the pneumatic
    veh = dict(SIMPLE_VEHICLE, electric_brake={"effort": {"max_force_kn": 60.0, "power_kw": 2000.0},
                                               "regenerative": False, "rheostat": True})
    scn = railnet.load_scenario(files.scenario([timetable_run()], vehicle=veh, dt_s=0.5))
    res = railnet.simulate(scn)
    tr, t = res.trains, res.summary["trains"]["T1"]
    dt = res.summary["dt_s"]
    assert t["energy_rheostat_kwh"] > 1.0 and t["brake_pneumatic_mj"] > 1.0
    assert tr["power_rheostat_w"].sum() * dt / 3.6e6 == pytest.approx(t["energy_rheostat_kwh"], rel=1e-9)
    assert tr["power_pneumatic_w"].sum() * dt / 1e6 == pytest.approx(t["brake_pneumatic_mj"], rel=1e-9)
    assert (tr["power_rheostat_w"] >= 0).all() and (tr["power_pneumatic_w"] >= 0).all()


def test_without_a_rheostat_refused_regeneration_is_braked_pneumatically_not_burnt(files):
    from test_runs_end import _fed_line

    out = {}
    for rheo in (True, False):
        veh = dict(SIMPLE_VEHICLE, electric_brake={"effort": {"max_force_kn": 200.0, "power_kw": 5000.0},
                                                   "regenerative": True, "rheostat": rheo})
        scn = railnet.load_scenario(files.scenario([timetable_run()], line=_fed_line(), vehicle=veh, dt_s=0.5))
        out[rheo] = railnet.simulate(scn)
    with_r, without = out[True].summary, out[False].summary
    assert with_r["trains"]["T1"]["energy_rheostat_kwh"] > 1.0  # a lone train: the diode substations refuse
    assert without["trains"]["T1"]["energy_rheostat_kwh"] == 0.0
    assert (out[False].trains["power_rheostat_w"] == 0.0).all()
    assert without["trains"]["T1"]["brake_pneumatic_mj"] > with_r["trains"]["T1"]["brake_pneumatic_mj"] + 1.0
    m = without["mechanical_energy_kwh"]
    assert abs(m["residual"]) <= 1e-9 * m["traction_work"]
