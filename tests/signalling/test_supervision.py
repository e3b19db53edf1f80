"""Supervision unit checks: MRSP with the train-length rule, zones, statuses, interventions, bad data."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from railnet.errors import InputError
from railnet.model.base import validate
from railnet.model.signalling import ScenarioSignalling, Signalling, check_targets, supervision_error
from railnet.signalling.subset026 import SpeedSteps, TrainData
from railnet.signalling.supervision import (
    CSM,
    EMERGENCY_BRAKE,
    NO_BRAKE,
    NORMAL,
    OVERSPEED,
    PIM,
    RSM,
    SERVICE_BRAKE,
    TSM,
    WARNING,
    SupervisedTrain,
    SupervisionConfig,
    SupervisionError,
    Supervisor,
    mrsp_profile,
)


def _train(sbc: bool = True, length: float = 200.0, decel: float = 1.0) -> TrainData:
    return TrainData(max_speed_mps=50.0, length_m=length, emergency_decel=SpeedSteps.constant(decel),
                     t_brake_emergency_s=1.0, service_decel=SpeedSteps.constant(0.8), t_brake_service_s=1.5,
                     service_brake_command=sbc)


def _sup(sbc: bool = True, cfg: SupervisionConfig | None = None, limits=((-np.inf, np.inf, 60.0),)) -> Supervisor:
    lo, hi, v = (np.array(x) for x in zip(*limits, strict=True))
    return Supervisor([SupervisedTrain(_train(sbc), lo, hi, v)], ["t"], cfg)


def test_mrsp_train_length_rule_and_max_speed():
    bps, vals = mrsp_profile(np.array([-np.inf, 1000.0, 2000.0]), np.array([1000.0, 2000.0, np.inf]),
                             np.array([40.0, 20.0, 60.0]), 300.0, 50.0)
    assert list(vals) == [40.0, 20.0, 50.0]
    assert list(bps[1:]) == [1000.0, 2300.0]  # the 20 m/s limit holds until the tail has left it


def test_ceiling_statuses_and_revocation():
    sup = _sup()
    vm = 50.0  # capped by the train's maximum speed
    # at 180 km/h: dV_warning 5 km/h, dV_sbi 8.65 km/h, dV_ebi 12.75 km/h
    for v, status, interv in [(49.0, NORMAL, NO_BRAKE), (50.5, OVERSPEED, NO_BRAKE), (51.5, WARNING, NO_BRAKE),
                              (52.3, WARNING, NO_BRAKE), (52.5, 4, SERVICE_BRAKE), (51.0, 4, SERVICE_BRAKE),
                              (vm, NORMAL, NO_BRAKE), (vm + 3.6, 4, EMERGENCY_BRAKE), (30.0, 4, EMERGENCY_BRAKE),
                              (0.0, NORMAL, NO_BRAKE)]:
        st = sup.update(0.0, np.array([0.0]), np.array([v]))
        assert (st.status[0], st.intervention[0]) == (status, interv), v
        assert st.zone[0] == CSM
    kinds = [e.event for e in sup.events]
    assert kinds.count("service_brake") == 1 and kinds.count("emergency_brake") == 1 and kinds.count("release") == 2


def test_without_service_brake_command_the_sbi_commands_the_emergency_brake():
    sup = _sup(sbc=False)
    st = sup.update(0.0, np.array([0.0]), np.array([52.5]))
    assert st.intervention[0] == EMERGENCY_BRAKE


def test_eb_release_when_permitted():
    sup = _sup(cfg=SupervisionConfig(eb_release="permitted"))
    assert sup.update(0.0, np.array([0.0]), np.array([54.0])).intervention[0] == EMERGENCY_BRAKE
    assert sup.update(1.0, np.array([50.0]), np.array([51.0])).intervention[0] == EMERGENCY_BRAKE
    assert sup.update(2.0, np.array([100.0]), np.array([49.0])).intervention[0] == NO_BRAKE


def test_zones_towards_an_eoa_and_limit_ordering():
    sup = _sup()
    eoa = np.array([5000.0])
    zones = []
    for s in np.arange(0.0, 5000.0, 50.0):
        v = 40.0 if s < 2000 else max(np.sqrt(max(2 * 0.3 * (4990.0 - s), 0.0)), 0.0)
        st = sup.update(s / 40.0, np.array([s]), np.array([v]), eoa, eoa + 50.0)
        lim = [st.indication_mps[0], st.permitted_mps[0], st.warning_mps[0], st.sbi_mps[0], st.ebi_mps[0]]
        assert all(a <= b + 1e-9 for a, b in zip(lim, lim[1:], strict=False)), (s, lim)
        zones.append(int(st.zone[0]))
    # CSM, then PIM, TSM and finally RSM close to the EOA; never back
    first = [zones.index(z) for z in (CSM, PIM, TSM, RSM)]
    assert first == sorted(first)
    assert zones[-1] == RSM


def test_speed_restriction_target_and_tsr():
    sup = _sup(limits=((-np.inf, 3000.0, 50.0), (3000.0, np.inf, 20.0)))
    st = sup.update(0.0, np.array([1000.0]), np.array([49.0]))
    assert st.zone[0] == CSM and st.status[0] == NORMAL
    st = sup.update(0.0, np.array([2900.0]), np.array([49.0]))
    assert st.permitted_mps[0] < 40.0 and st.zone[0] == TSM and st.intervention[0] == EMERGENCY_BRAKE
    assert any(e.event == "emergency_brake" and e.curve == "EBI" for e in sup.events)
    sup = _sup(limits=((-np.inf, np.inf, 50.0),))
    sup.set_speed_restrictions(0, [(1500.0, 1800.0, 10.0)])
    st = sup.update(0.0, np.array([1400.0]), np.array([30.0]))
    assert st.permitted_mps[0] < 30.0 and st.status[0] in (OVERSPEED, WARNING, 4)
    assert sup.update(0.0, np.array([1600.0]), np.array([10.0])).permitted_mps[0] == 10.0
    assert sup.update(0.0, np.array([1900.0]), np.array([10.0])).permitted_mps[0] == 10.0  # train length rule


def test_rfi_models_supervise():
    tr = TrainData(max_speed_mps=50.0, length_m=150.0, emergency_decel=SpeedSteps.constant(1.0),
                   t_brake_emergency_s=1.0, service_decel=SpeedSteps.constant(0.8), t_brake_service_s=1.5,
                   brake_percentage=125.0)
    for model in ("rfi_a1", "rfi_a2"):
        sup = Supervisor([SupervisedTrain(tr, np.array([-np.inf]), np.array([np.inf]), np.array([50.0]),
                                          national_model=model)], ["t"])
        st = sup.update(0.0, np.array([0.0]), np.array([40.0]), np.array([3000.0]))
        assert 0 < st.permitted_mps[0] <= st.warning_mps[0] <= st.sbi_mps[0] <= st.ebi_mps[0]


def test_trip_when_passing_the_eoa():
    sup = _sup()
    st = sup.update(0.0, np.array([1001.0]), np.array([3.0]), np.array([1000.0]))
    assert st.intervention[0] == EMERGENCY_BRAKE
    assert any(e.event == "trip" and e.curve == "EOA" for e in sup.events)


@pytest.mark.parametrize("edit, field", [
    (dict(emergency_decel=SpeedSteps.constant(0.0)), "train.emergency_decel"),
    (dict(service_decel=SpeedSteps.constant(-1.0)), "train.service_decel"),
    (dict(length_m=0.0), "train.length_m"),
])
def test_bad_train_data_names_the_field(edit, field):
    base = dict(max_speed_mps=50.0, length_m=200.0, emergency_decel=SpeedSteps.constant(1.0),
                t_brake_emergency_s=1.0, service_decel=SpeedSteps.constant(0.8), t_brake_service_s=1.5)
    base.update(edit)
    with pytest.raises(SupervisionError) as ei:
        SupervisedTrain(TrainData(**base), np.array([-np.inf]), np.array([np.inf]), np.array([50.0]))
    err = supervision_error(ei.value, "stock.yaml", "vehicles[0]")
    assert err.problems[0].path == f"vehicles[0].{field}" and "> 0" in err.problems[0].message


TOPO = """
tracks:
  - track: "1"
    sections: [{from_km: 0, to_km: 6.95, system: conventional}, {from_km: 6.95, to_km: 156.61, system: etcs_l2}]
    signals: [{id: A, km: 1.0}, {id: B, km: 2.5}]
"""


@pytest.mark.parametrize("edit, path, needle", [
    (lambda d: d["tracks"][0]["sections"].reverse(), "tracks[0].sections[1].from_km", "out of order"),
    (lambda d: d["tracks"][0]["signals"].reverse(), "tracks[0].signals[1].km", "increasing"),
    (lambda d: d["tracks"][0]["sections"][0].update(system="etcs_l4"), "tracks[0].sections[0].system", ""),
    (lambda d: d["tracks"][0].update(sightng_m=3), "tracks[0].sightng_m", "unknown field"),
    (lambda d: d.update(national_values={"a_nvmaxredadh": [1.0, 0.0, 0.7]}), "national_values.a_nvmaxredadh[1]",
     "greater than 0"),
])
def test_bad_topology_signalling_is_an_input_error_naming_the_field(edit, path, needle):
    d = yaml.safe_load(TOPO)
    edit(d)
    with pytest.raises(InputError) as ei:
        validate(Signalling, d, "line.yaml", "signalling")
    paths = [p.path for p in ei.value.problems]
    assert f"signalling.{path}" in paths and needle in str(ei.value), paths


@pytest.mark.parametrize("c, path, needle", [
    ({"kind": "driver_stop", "from_s": 0}, "constraints[0]", "kind"),
    ({"kind": "speed_restriction", "track": "1", "from_km": 3, "to_km": 4, "speed_kmh": 60, "from_s": 10,
      "until_s": 5}, "constraints[0].until_s", "must be >"),
    ({"kind": "red_signal", "signal": "A", "from_s": 0, "colour": "red"}, "constraints[0].colour",
     "unknown"),
])
def test_bad_scenario_constraints(c, path, needle):
    with pytest.raises(InputError) as ei:
        validate(ScenarioSignalling, {"constraints": [c]}, "sc.yaml", "signalling")
    assert any(p.path.startswith(f"signalling.{path}") for p in ei.value.problems), [str(p) for p in ei.value.problems]
    assert needle in str(ei.value)


def test_target_behind_the_train_and_driver_deceleration():
    sc = validate(ScenarioSignalling, {"constraints": [
        {"kind": "emergency_stop", "from_s": 0, "km": 3.0, "trains": ["r1"], "track": "1"}]}, "sc.yaml")
    with pytest.raises(InputError) as ei:
        check_targets(sc, {"r1": ("1", 5.0, 1)}, "sc.yaml")
    assert ei.value.problems[0].path == "signalling.constraints[0].km" and "behind" in str(ei.value)
    check_targets(sc, {"r1": ("1", 5.0, -1)}, "sc.yaml")  # running towards decreasing km: ahead
    with pytest.raises(InputError) as ei:
        validate(ScenarioSignalling, {"driver": {"stop_deceleration_mps2": 0}}, "sc.yaml", "signalling")
    assert ei.value.problems[0].path == "signalling.driver.stop_deceleration_mps2"
