"""Storage over steps with no train on the network (not solved, skipped by the clock): devices self-discharge.

Oracles: a supercapacitor's leakage discharge is exponential, v(t) = v0 exp(-t / (R_l C)); a battery's follows the
step law at zero terminal current (V_oc / R_p through the coulombic efficiency, Eq 3.27), stepped as the engine
steps. A converter that would exchange power with the unloaded line leaves the steps to the network solve.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import railnet
from railnet.model.base import validate
from railnet.model.storage import StorageList
from railnet.power import PowerNetwork
from railnet.power.storage import StorageBank

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tiny_line import LINE  # noqa: E402

CAP = {"id": "SC", "substation": "SB",
       "supercapacitor": {"capacitance_f": 30.0, "esr_ohm": 0.03, "v_min_v": 1200.0, "v_max_v": 2400.0,
                          "v_initial_v": 2200.0, "leakage_ohm": 200.0}}
BATT = {"id": "BT", "substation": "SA", "battery": {"cell_parallel_ohm": 50.0}}


def _bank(*devices: dict) -> StorageBank:
    from railnet.model.line import Line, Topology

    specs = validate(StorageList, {"storage": list(devices)}, "line.yaml").storage
    return StorageBank(specs, PowerNetwork(Topology(Line.model_validate(LINE), "test")))


def test_rest_self_discharges_as_the_closed_form_and_the_step_law():
    bank = _bank(CAP, BATT)
    stepped = _bank(BATT)
    v0 = bank.caps.v_c[0]
    assert bank.rest(1.0, 3600)
    tau = 200.0 * 30.0
    assert bank.caps.v_c[0] == pytest.approx(v0 * np.exp(-3600.0 / tau), rel=1e-12)
    for _ in range(3600):  # the law of a step at zero terminal current, 1 s steps (rest takes 60 s ones)
        stepped.batt.advance_current(1.0, np.zeros(1))
    assert 0.5 - bank.batt.soc[0] == pytest.approx(0.5 - stepped.batt.soc[0], rel=1e-5)
    # about V_oc / R_p for an hour, through the coulombic efficiency (V_oc hardly moves)
    i_leak = bank.batt.ocv()[0] / bank.batt.r_p[0]
    assert 0.5 - bank.batt.soc[0] == pytest.approx(i_leak / 0.98 / (3600.0 * bank.batt.q_ah[0]) * 3600.0, rel=1e-3)
    led = bank.ledger.j
    cap_j = 0.5 * 30.0 * (bank.caps.v_c[0] ** 2 - v0**2)
    assert bank.device_j[2, 0] == pytest.approx(cap_j, rel=1e-12)
    assert led["storage_stored_change"] < 0
    assert led["storage_stored_change"] == pytest.approx(bank.device_j[2].sum(), rel=1e-12)
    assert led["storage_losses"] == -led["storage_stored_change"]
    assert bank.ledger.residual_j() == pytest.approx(0.0, abs=1e-6)
    assert bank.net._V.tolist() == bank.net._V0.tolist()  # the probe solve left the warm start alone


def test_a_converter_exchanging_with_the_unloaded_line_leaves_the_steps_to_the_solve():
    dev = {**BATT, "converter": {"charge_threshold_v": 3900.0, "discharge_threshold_v": 3800.0}}  # above no load
    bank = _bank(dev)
    soc = bank.soc.copy()
    assert not bank.rest(1.0, 100)
    assert bank.soc.tolist() == soc.tolist() and bank.ledger.j["storage_stored_change"] == 0.0


def _scenario(tmp: Path, depart_s: float, until_s: float, converter: dict | None = None) -> str:
    (tmp / "line.yaml").write_text(yaml.safe_dump(LINE))
    cap = {**CAP, **({"converter": converter} if converter else {})}
    scn = {"name": "idle", "topology": "line.yaml", "dt_s": 1.0, "until_s": until_s, "storage": [cap],
           "vehicles": {"t": {"file": "etr1000", "traction_power_kw": 9800}},
           "runs": [{"id": "A", "vehicle": "t", "track": "1", "depart_s": depart_s,
                     "profile": {"kind": "mission", "start_km": 1.0, "target_speed_kmh": 200,
                                 "brake_at_km": 20.0, "respect_speed_limits": False}}]}
    (tmp / "scn.yaml").write_text(yaml.safe_dump(scn))
    return str(tmp / "scn.yaml")


def test_engine_run_waiting_for_a_departure_self_discharges_its_supercapacitor(tmp_path):
    res = railnet.simulate(railnet.load_scenario(_scenario(tmp_path, 900.0, 900.0)))
    s = res.summary
    assert s["steps"] == 900 and s["solver"]["snapshots"] == 0  # every tick idle: jumped over, never solved
    v1 = 2200.0 * np.exp(-900.0 / (200.0 * 30.0))
    led = s["storage"]["ledger_kwh"]
    assert led["storage_stored_change"] == pytest.approx(0.5 * 30.0 * (v1**2 - 2200.0**2) / 3.6e6, rel=1e-12)
    assert led["storage_losses"] == pytest.approx(-led["storage_stored_change"], rel=1e-15)
    soc1 = (v1**2 - 1200.0**2) / (2400.0**2 - 1200.0**2)
    assert s["storage"]["devices"]["SC"]["soc_final"] == pytest.approx(soc1, rel=1e-12)
    assert abs(s["storage"]["residual_kwh"]) < 1e-12


def test_engine_solves_idle_steps_when_a_converter_exchanges_with_the_unloaded_line(tmp_path):
    conv = {"charge_threshold_v": 3900.0, "discharge_threshold_v": 3800.0, "rated_power_w": 1.0e5}
    res = railnet.simulate(railnet.load_scenario(_scenario(tmp_path, 60.0, 60.0, conv)))
    s = res.summary
    assert s["solver"]["snapshots"] == 60  # solved as loaded steps, with no train
    led = s["storage"]["ledger_kwh"]
    assert led["storage_discharge"] > 0.0  # the supercapacitor feeds the line up to its threshold
    assert len(res.storage) == 60 and len(res.substations) == 60 * 3
    assert abs(s["energy_kwh"]["residual"]) < 1e-9 and abs(s["storage"]["residual_kwh"]) < 1e-9
