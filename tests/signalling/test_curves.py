"""SUBSET-026 curve properties: ordering, monotonicity, inverses, conversion model, ceiling margins."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from railnet.signalling.frame import load_frame
from railnet.signalling.subset026 import (
    KMH,
    BrakingCurves,
    CurveError,
    GradientProfile,
    NationalValues,
    SpeedSteps,
    Target,
    TrainData,
    ceiling_limits,
    conversion_build_up_times,
    conversion_deceleration,
    dv_ebi,
    lambda_train,
)

DATA = Path(__file__).resolve().parents[1] / "data" / "etcs"
ORDER = ("EBD", "EBI", "SBI2", "Warning", "Permitted", "Indication")


@pytest.mark.parametrize("name", ["era_gamma_passenger.yaml", "lambda_passenger.yaml"])
def test_ordering_and_monotonic_growth_above_release_speed(name: str) -> None:
    frame = load_frame(DATA / name)
    c = frame.curves
    v = np.linspace(c.release_speed_mps() + 0.01, frame.train.max_speed_mps, 300)
    d = np.array([c.distance(k, v) for k in ORDER])
    assert np.all(np.diff(d, axis=0) >= -1e-9)
    assert np.all(np.diff(d, axis=1) > 0)


def _era() -> BrakingCurves:
    return load_frame(DATA / "era_gamma_passenger.yaml").curves


@settings(max_examples=60, deadline=None)
@given(st.floats(min_value=31 / 3.6, max_value=180 / 3.6))
def test_inverse_curves_round_trip(v: float) -> None:
    c = _CURVES
    for dist, speed in ((c.ebd_distance, c.ebd_speed), (c.ebi_distance, c.ebi_speed),
                        (c.sbi_distance, c.sbi_speed), (c.warning_distance, c.warning_speed),
                        (c.permitted_distance, c.permitted_speed), (c.indication_distance, c.indication_speed),
                        (c.sbd_distance, c.sbd_speed), (c.guidance_distance, c.guidance_speed)):
        assert float(speed(dist(v))) == pytest.approx(v, abs=1e-6)


_CURVES = _era()


def test_inverse_is_vectorised_and_clamped() -> None:
    c = _CURVES
    d = np.array([-100.0, 0.0, 305.1, 5000.0])
    p = c.permitted_speed(d)
    assert p.shape == (4,) and p[0] == 0.0 and p[1] < 2 * KMH
    assert c.ebi_speed(305.1) == pytest.approx(80 * KMH, abs=1e-3)
    assert np.all(np.diff(c.warning_speed(np.linspace(0, 2000, 50))) >= 0)


def test_ebi_terms_traction_cut_off_and_build_up() -> None:
    """EBI - EBD = V (T_traction + T_berem) at zero acceleration; acceleration adds V_delta terms."""
    gp = GradientProfile.flat()
    base = dict(max_speed_mps=50.0, length_m=200.0, emergency_decel=SpeedSteps.constant(1.0), t_brake_emergency_s=3.0,
                service_decel=SpeedSteps.constant(0.8), t_brake_service_s=4.0, service_brake_command=True,
                traction_cut_off_interface=True, t_traction_cut_off_s=7.0)
    nv = NationalValues(q_nvinhsmicperm=True)
    c = BrakingCurves(TrainData(**base), nv, gp, Target(5000.0, ebd_foot="zero"))
    assert c.t_traction_s == pytest.approx(max(7.0 - (2.0 + 4.0), 0.0))
    assert c.t_berem_s == pytest.approx(2.0)
    v = 30.0
    assert float(c.ebi_distance(v) - c.ebd_distance(v)) == pytest.approx(v * 3.0)
    assert float(c.sbi2_distance(v) - c.ebi_distance(v)) == pytest.approx(v * 4.0)
    assert c.uses_sbd and float(c.sbi_distance(v)) == pytest.approx(max(c.sbi1_distance(v), c.sbi2_distance(v)))
    from railnet.signalling.subset026 import Conditions
    a = 0.3
    ca = BrakingCurves(TrainData(**base), nv, gp, Target(5000.0, ebd_foot="zero"), conditions=Conditions(a))
    t_tr, t_berem = 1.0, 2.0
    v_bec = v + a * t_tr + min(a, 0.4) * t_berem
    d_bec = (v + a * t_tr / 2) * t_tr + (v + a * t_tr + a * t_berem / 2) * t_berem
    assert float(ca.ebi_distance(v)) == pytest.approx(v_bec**2 / 2.0 + d_bec)


def test_conversion_model() -> None:
    lam = 150.0
    a = conversion_deceleration(lam)
    assert float(a(0.0)) == pytest.approx(0.0075 * lam + 0.076)
    v_lim = 16.85 * lam**0.428
    assert a.from_speed_mps[1] == pytest.approx(v_lim * KMH)
    assert float(a(170 * KMH)) == pytest.approx(0.00000003 * lam**3 - 0.00000385 * lam**2 + 0.00552 * lam + 0.048)
    t_eb, t_sb = conversion_build_up_times("passenger_p", 400.0)
    assert t_eb == pytest.approx(2.3 + 0.17 * 16) and t_sb == pytest.approx(3.0 + 1.5 * 4 + 0.1 * 16)
    t_eb2, _ = conversion_build_up_times("passenger_p", 400.0, target_speed_zero=False)
    assert t_eb2 == pytest.approx(1.2 * t_eb)
    with pytest.raises(CurveError):
        lambda_train(20.0, "passenger_p", 200.0, 40.0)
    with pytest.raises(CurveError):
        lambda_train(120.0, "passenger_p", 1000.0, 40.0)


def test_lambda_integrated_correction_factors() -> None:
    tr = lambda_train(120.0, "passenger_p", 300.0, 140 * KMH)
    nv = NationalValues(kt_int=1.1, kr_int=((0.0, 0.9), (250.0, 0.8)), kv_int_from_speed_mps=(0.0, 100 * KMH),
                        kv_int_a=(0.7, 0.6), kv_int_b=(0.9, 0.8), a_nvp12_mps2=0.5, a_nvp23_mps2=1.5)
    c = BrakingCurves(tr, nv, GradientProfile.flat(), Target(4000.0))
    a_max = max(tr.emergency_decel.values)
    w = (a_max - 0.5) / 1.0
    for v in (10.0, 150 * KMH):
        kv = (0.7 + 0.2 * w) if v < 100 * KMH else (0.6 + 0.2 * w)
        assert float(c.brake_safe(v)) == pytest.approx(kv * 0.8 * float(tr.emergency_decel(v)))
    assert c.t_be_s == pytest.approx(1.1 * tr.t_brake_emergency_s)


def test_ceiling_margins() -> None:
    v = np.array([50.0, 110.0, 160.0, 210.0, 300.0]) * KMH
    assert np.allclose(dv_ebi(v) * 3.6, [7.5, 7.5, 11.25, 15.0, 15.0])
    lim = ceiling_limits(np.array([160.0]) * KMH)
    assert lim["ebi"][0] * 3.6 == pytest.approx(171.25)
    assert lim["sbi"][0] * 3.6 == pytest.approx(160 + 5.5 + 4.5 * 50 / 100)
    assert lim["warning"][0] * 3.6 == pytest.approx(165.0)


def test_speed_restriction_target_and_release_speed() -> None:
    tr = TrainData(max_speed_mps=200 * KMH, length_m=300, emergency_decel=SpeedSteps.constant(0.9),
                   t_brake_emergency_s=2.0, service_decel=SpeedSteps.constant(0.7), t_brake_service_s=3.0)
    c = BrakingCurves(tr, NationalValues(), GradientProfile.flat(), Target(3000.0, 80 * KMH, "speed_restriction"))
    assert float(c.ebd_speed(0.0)) == pytest.approx(87.5 * KMH)
    assert float(c.permitted_distance(70 * KMH)) == 0.0
    svl = BrakingCurves(tr, NationalValues(q_nvinhsmicperm=True), GradientProfile.flat(),
                        Target(3000.0, svl_location_m=3100.0, ebd_foot="zero"))
    v_rel = svl.release_speed_mps()
    assert float(svl.ebi_distance(v_rel)) == pytest.approx(0.0, abs=1e-6)
    assert v_rel > 0


def test_steep_downhill_raises() -> None:
    tr = TrainData(max_speed_mps=50.0, length_m=100, emergency_decel=SpeedSteps.constant(0.3),
                   t_brake_emergency_s=2.0, service_decel=SpeedSteps.constant(0.3), t_brake_service_s=3.0)
    with pytest.raises(CurveError):
        BrakingCurves(tr, NationalValues(), GradientProfile((0.0,), (-40.0,)), Target(1000.0))


def test_release_speed_matches_a_bisection_of_the_ebi_curve():
    from railnet.signalling.subset026 import (
        BrakingCurves,
        GradientProfile,
        NationalValues,
        SpeedSteps,
        Target,
        TrainData,
    )

    tr = TrainData(max_speed_mps=80.0, length_m=200.0, emergency_decel=SpeedSteps.constant(0.9),
                   t_brake_emergency_s=2.0, service_decel=SpeedSteps.constant(0.8), t_brake_service_s=3.0)
    speeds = []
    for svl in (0.0, 50.0, 300.0):
        bc = BrakingCurves(tr, NationalValues(), GradientProfile((0.0,), (-4.0,)),
                           Target(5000.0, kind="eoa_svl", svl_location_m=5000.0 + svl, ebd_foot="zero"),
                           v_cap_mps=120.0)
        v = bc.release_speed_mps()
        assert abs(v - float(bc._invert(bc.ebi_distance, np.asarray(0.0)))) < 1e-8
        assert v == 0.0 or (bc.ebi_distance(v) <= 1e-9 and bc.ebi_distance(v + 1e-6) > 0.0)
        speeds.append(v)
    assert speeds[0] == 0.0 and 0.0 < speeds[1] < speeds[2]
