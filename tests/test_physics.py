"""Physics building blocks against their formulas: curves, adhesion, blending, efficiency, effort curves."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from conftest import SIMPLE_VEHICLE, timetable_run

import railnet
from railnet.model.rollingstock import Vehicle
from railnet.physics.forces import available_brake_n, resolve
from railnet.physics.resistance import G_MPS2, curve_resistance_per_mille
from railnet.physics.vehicle import Fleet, VehicleParams


def fleet(**changes) -> Fleet:
    data = copy.deepcopy(SIMPLE_VEHICLE)
    data.update(changes)
    return Fleet([VehicleParams.from_model(Vehicle.model_validate(data))])


def one(fl: Fleet, v: float, a_cmd: float, request: float = np.nan, grad: float = 0.0):
    return resolve(fl, np.array([v]), np.array([grad]), np.zeros(1), np.array([a_cmd]), np.array([request]),
                   np.zeros(1, bool), np.zeros(1, bool))


def test_curve_resistance_eq_3_4_and_roeckl():
    r = np.array([100.0, 300.0, 500.0, 2000.0, np.inf])
    np.testing.assert_allclose(curve_resistance_per_mille(r, "thesis"),
                               [5.0, 750 / 300, 650 / 445, 650 / 1945, 0.0])
    np.testing.assert_allclose(curve_resistance_per_mille(r, "roeckl"),
                               [500 / 70, 650 / 245, 650 / 445, 650 / 1945, 0.0])


def test_parametric_effort_curve_regions():
    veh = copy.deepcopy(SIMPLE_VEHICLE)
    veh["traction"] = {"max_force_kn": 300, "force_at_base_kn": 250, "power_kw": 5000, "isopower_end_kmh": 180,
                       "max_speed_kmh": 240}
    q = VehicleParams.from_model(Vehicle.model_validate(veh))
    vb, v2 = 5e6 / 250e3, 50.0
    f = q.traction.force_n(np.array([0.0, vb / 2, vb, 40.0, 60.0, 70.0]))
    np.testing.assert_allclose(f, [300e3, 275e3, 250e3, 5e6 / 40, 5e6 * v2 / 60**2, 0.0])


def test_supply_dependent_power_and_override():
    v = railnet.load_vehicle(railnet.paths.rollingstock_dir() / "etr1000.yaml")
    q3 = VehicleParams.from_model(v, "3kV_DC")
    q25 = VehicleParams.from_model(v, "25kV_50Hz")
    qt = VehicleParams.from_model(v, "3kV_DC", power_override_w=9.8e6)
    at = np.array([200 / 3.6])
    assert q3.traction.power_w_at(at)[0] == pytest.approx(6.9e6)
    assert q25.traction.power_w_at(at)[0] == pytest.approx(9.8e6)
    assert qt.traction.power_w_at(at)[0] == pytest.approx(9.8e6)


def test_adhesion_limits_traction_and_braking():
    fl = fleet(motored_mass_fraction=0.25, adhesion={"model": "mueller", "f0": 0.3, "k_mueller": 0.01})
    v = 20.0
    mu = 0.3 / (1 + 0.01 * 72.0)
    f = one(fl, v, np.inf)
    assert f.tractive_n[0] == pytest.approx(min(300e3, 6e6 / v, mu * 100e3 * G_MPS2))
    fb = one(fl, v, -np.inf)
    assert fb.brake_electric_n[0] == pytest.approx(min(200e3, mu * 100e3 * G_MPS2))
    assert fb.brake_electric_n[0] + fb.brake_pneumatic_n[0] == pytest.approx(min(200e3, mu * 100e3 * G_MPS2)
                                                                           + 1.2 * 400e3)
    tsi = fleet(adhesion={"model": "tsi", "tsi_braking_mu": 0.12})
    assert available_brake_n(tsi, np.array([v]))[0] == pytest.approx(0.12 * 400e3 * G_MPS2)


def test_blending_strategies_and_braking_request():
    fl = fleet(adhesion={"model": "none"})
    f = one(fl, 30.0, np.nan, request=0.5)
    total = min(200e3, 5e6 / 30.0) + 1.2 * 400e3
    assert f.brake_electric_n[0] + f.brake_pneumatic_n[0] == pytest.approx(0.5 * total)
    assert f.brake_electric_n[0] == pytest.approx(min(200e3, 5e6 / 30.0))  # electric first
    pn = one(fleet(adhesion={"model": "none"}, blending={"strategy": "pneumatic_only"}), 30.0, np.nan, 0.5)
    assert pn.brake_electric_n[0] == 0.0 and pn.brake_pneumatic_n[0] == pytest.approx(0.5 * 1.2 * 400e3)
    pr = one(fleet(adhesion={"model": "none"}, blending={"strategy": "proportional"}), 30.0, np.nan, 0.5)
    eb = min(200e3, 5e6 / 30.0)
    assert pr.brake_electric_n[0] == pytest.approx(0.5 * total * eb / total)


def test_regeneration_disabled_sends_braking_energy_to_the_rheostat(files):
    veh = copy.deepcopy(SIMPLE_VEHICLE)
    veh["electric_brake"]["regenerative"] = False
    res = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run()], vehicle=veh)))
    e = res.summary["energy_kwh"]
    m = res.summary["mechanical_energy_kwh"]
    assert e["regen_to_line"] == 0.0
    assert e["rheostat"] == pytest.approx(m["brake_electric"] * 0.98 * 0.95 * 0.97, rel=1e-9)


def test_efficiency_map_is_used(files):
    veh = copy.deepcopy(SIMPLE_VEHICLE)
    veh["efficiency"] = {"map_speeds_kmh": [0, 300], "map_forces_kn": [0, 400], "map_eta": [[0.8, 0.8], [0.8, 0.8]]}
    veh["electric_brake"]["regenerative"] = False
    veh["auxiliary_power_kw"] = 0.0
    res = railnet.simulate(railnet.load_scenario(files.scenario([timetable_run()], vehicle=veh)))
    m = res.summary["mechanical_energy_kwh"]
    assert res.summary["energy_kwh"]["traction"] == pytest.approx(m["traction_work"] / 0.8, rel=1e-9)
    assert res.summary["energy_kwh"]["rheostat"] == pytest.approx(m["brake_electric"] * 0.8, rel=1e-9)


def test_consist_adhesive_fraction_from_units():
    v = railnet.load_vehicle(railnet.paths.rollingstock_dir() / "e464_5vivalto.yaml")
    total = sum(u.count * u.mass_t for u in v.units)
    assert v.adhesive_fraction == pytest.approx(72.0 / total)


@pytest.mark.parametrize("blending", ["electric_request", "electric_first", "proportional", "pneumatic_only"])
def test_etcs_service_brake_is_the_vehicles_full_service_brake_whatever_the_blending(blending):
    """An ETCS service brake intervention brakes at the vehicle's service deceleration (the E464's 0.65 m/s2 at
    117 km/h), blended as its brakes are; with ``electric_request`` it is not a fraction of the electric curve."""
    from dataclasses import replace

    from railnet.physics.forces import SERVICE_BRAKE_REQUEST
    from railnet.units import KMH

    q = VehicleParams.from_model(railnet.load_vehicle(railnet.paths.rollingstock_dir() / "e464_5vivalto.yaml"))
    fl = Fleet([replace(q, blending=blending)])
    f = one(fl, 117.0 * KMH, -np.inf, request=SERVICE_BRAKE_REQUEST)
    brake = f.brake_electric_n[0] + f.brake_pneumatic_n[0]
    assert brake / q.inertial_mass_kg == pytest.approx(q.service_deceleration_mps2, rel=1e-12)
    assert f.tractive_n[0] == 0.0
    electric = q.electric_brake.force_n(np.array([117.0 * KMH]))[0]
    if blending in ("electric_request", "electric_first"):
        assert f.brake_electric_n[0] == pytest.approx(electric, rel=1e-9)
    elif blending == "pneumatic_only":
        assert f.brake_electric_n[0] == 0.0
    else:
        assert 0.0 < f.brake_electric_n[0] < electric
    # the driver's full request with electric_request is only the electric curve (thesis percen_fren)
    if blending == "electric_request":
        r = one(fl, 117.0 * KMH, np.nan, request=1.0)
        assert (r.brake_electric_n[0] + r.brake_pneumatic_n[0]) == pytest.approx(electric, rel=1e-9)
