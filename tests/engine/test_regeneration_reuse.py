"""Braking trains feed others in a timetable: the first services of the Direttissima peak run together and each
alone on the DC network (issue 8: the rheostats burn less together, and regeneration reaches the line)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import yaml

import railnet

ROOT = Path(__file__).resolve().parents[2]
KEYS = ("substations", "rheostat", "regen_to_line", "traction", "substation_losses", "residual")


@pytest.fixture(scope="module")
def peak_slice(tmp_path_factory):
    """07:00-07:10 of the bundled peak without signalling: 2 services each way, on the line together."""
    spec = yaml.safe_load((ROOT / "timetables" / "direttissima_peak.yaml").read_text(encoding="utf-8"))
    spec["signalling"] = {"enabled": False}
    spec["timetable"]["patterns"][0]["until"] = "07:10"
    spec["topology"] = str(ROOT / "topologies" / "direttissima.yaml")
    path = tmp_path_factory.mktemp("reuse") / "peak_slice.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return railnet.load_scenario(path)


def _energy(res) -> dict[str, float]:
    return {k: res.summary["energy_kwh"][k] for k in KEYS}


def test_trains_braking_together_send_less_to_the_rheostats_than_each_alone(peak_slice):
    together = _energy(railnet.simulate(peak_slice))
    runs = peak_slice.spec.runs
    assert len(runs) == 4
    alone = dict.fromkeys(KEYS, 0.0)
    for run in runs:
        one = replace(peak_slice, spec=peak_slice.spec.model_copy(update={"runs": [run]}))
        for k, v in _energy(railnet.simulate(one)).items():
            alone[k] += v
    # alone, a braking train on diode substations has no receiver: what its auxiliaries do not take is burnt
    assert alone["regen_to_line"] == pytest.approx(0.0, abs=1e-6)
    assert alone["rheostat"] > 50.0
    # together, part of it reaches the line and feeds the trains that are motoring
    assert together["regen_to_line"] > 10.0
    assert together["rheostat"] < alone["rheostat"] - 0.5 * together["regen_to_line"]
    # the same services drive the same way: traction at the wheel within 0.1 %
    assert together["traction"] == pytest.approx(alone["traction"], rel=1e-3)
    # concurrent load raises the substations' losses (current squared), which can outweigh the reuse
    assert together["substation_losses"] > alone["substation_losses"]
    for e in (together, alone):
        assert abs(e["residual"]) < 1e-6 * e["substations"]
