"""The storage input model: accepted forms, and bad input naming the field."""

from __future__ import annotations

import pytest
import yaml

from railnet.errors import InputError
from railnet.model.base import validate
from railnet.model.storage import StorageList
from railnet.power import PowerNetwork
from railnet.power.storage import StorageBank

from .helpers import line4

MINIMAL = """
storage:
  - {id: B1, substation: S1, battery: {}}
  - id: PP2
    track: "2"
    km: 18.0
    supercapacitor: {capacitance_f: 30, esr_ohm: 0.03, v_min_v: 1200, v_max_v: 2400}
    converter: {charge_threshold_v: 3780, discharge_threshold_v: 3500, rated_power_w: 2.0e6}
    control: {policy: thesis_switch}
"""


def test_minimal_accepted():
    s = validate(StorageList, yaml.safe_load(MINIMAL), "line.yaml")
    b = s.storage[0].battery
    assert b.energy_kwh == pytest.approx(784.4) and b.soc_initial == 0.5
    assert s.storage[1].control.policy == "thesis_switch" and s.storage[1].converter.rated_power_w == 2e6
    bank = StorageBank(s.storage, PowerNetwork(line4()))
    assert bank.v_charge_v.tolist() == [3800.0, 3780.0] and bank.v_discharge_v.tolist() == [3550.0, 3500.0]


@pytest.mark.parametrize("edit, path, needle", [
    ({"battery": {"soc_initial": 1.5}}, "storage[0].battery.soc_initial", "0..1"),
    ({"battery": {"soc_min": -0.1}}, "storage[0].battery.soc_min", "0..1"),
    ({"battery": {"soc_min": 0.6, "soc_max": 0.4}}, "storage[0].battery.soc_max", "must be > soc_min"),
    ({"battery": {"cell_capacity_ah": 0}}, "storage[0].battery.cell_capacity_ah", "(0, 100000] Ah"),
    ({"battery": None, "supercapacitor": {"capacitance_f": 0, "v_min_v": 1, "v_max_v": 2}},
     "storage[0].supercapacitor.capacitance_f", "(0, 1e+07] F"),
    ({"battery": None, "supercapacitor": {"capacitance_f": 1, "v_min_v": 3, "v_max_v": 2}},
     "storage[0].supercapacitor.v_max_v", "must be > v_min_v"),
    ({"converter": {"charge_threshold_v": 3500, "discharge_threshold_v": 3600}},
     "storage[0].converter.discharge_threshold_v", "must be < charge_threshold_v"),
    ({"converter": {"efficiency": 1.2}}, "storage[0].converter.efficiency", "(0, 1]"),
    ({"battery": {"ocv": {"soc": [0, 0.5, 0.4], "cell_v": [3, 3.5, 3.6]}}}, "storage[0].battery.ocv.soc[2]",
     "increasing"),
    ({"substation": None}, "storage[0]", "needs 'substation'"),
    ({"track": "1", "km": 3.0}, "storage[0]", "not both"),
    ({"colour": "red"}, "storage[0].colour", "unknown field"),
])
def test_bad_input_names_the_field(edit, path, needle):
    d = {"id": "B1", "substation": "S1", "battery": {}}
    for k, v in edit.items():
        if v is None:
            d.pop(k, None)
        elif isinstance(v, dict) and isinstance(d.get(k), dict):
            d[k] = {**d[k], **v}
        else:
            d[k] = v
    with pytest.raises(InputError) as ei:
        validate(StorageList, {"storage": [d]}, "line.yaml")
    probs = ei.value.problems
    assert any(p.path == path and needle in p.message for p in probs), [str(p) for p in probs]
    assert all(p.file == "line.yaml" for p in probs)


@pytest.mark.parametrize("dev, path, needle", [
    ({"id": "X", "track": "9", "km": 3.0, "battery": {}}, "storage[1].track", "unknown track '9'"),
    ({"id": "X", "track": "1", "km": 40.0, "battery": {}}, "storage[1].km", "electrified extent"),
    ({"id": "X", "substation": "S9", "battery": {}}, "storage[1].substation", "unknown substation 'S9'"),
    ({"id": "B1", "substation": "S2", "battery": {}}, "storage[1].id", "duplicate"),
])
def test_line_consistency_errors(dev, path, needle):
    s = validate(StorageList, {"storage": [{"id": "B1", "substation": "S1", "battery": {}}, dev]}, "line.yaml")
    with pytest.raises(InputError) as ei:
        StorageBank(s.storage, PowerNetwork(line4()), source="line.yaml")
    assert any(p.path == path and needle in p.message and p.file == "line.yaml" for p in ei.value.problems), \
        [str(p) for p in ei.value.problems]
