"""What compiling a vehicle needs (a power figure for the scenario's supply system; a parametric curve for a power
override) is checked by the input model, so ``validate`` and ``run`` reject the same files with the same message."""

from __future__ import annotations

import copy

import pytest
import yaml
from conftest import SIMPLE_VEHICLE, timetable_run
from typer.testing import CliRunner

from cli import app
from railnet import load_scenario
from railnet.errors import InputError
from railnet.io.loader import read_scenario

runner = CliRunner()


def _vehicle(**traction):
    v = copy.deepcopy(SIMPLE_VEHICLE)
    v["supply_systems"] = ["3kV_DC", "1.5kV_DC"]
    v["traction"] = traction
    return v


@pytest.mark.parametrize("traction, ref, message", [
    ({"max_force_kn": 300.0, "power_kw": {"1.5kV_DC": 3000.0}}, {},
     "vehicles.v: no power figure for supply system '3kV_DC', available: ['1.5kV_DC']"),
    ({"table_kmh_kn": [[0.0, 300.0], [100.0, 200.0], [250.0, 80.0]]}, {"traction_power_kw": 5000.0},
     "vehicles.v: a power override needs a parametric effort curve"),
])
def test_validate_and_run_reject_what_cannot_be_compiled(files, tmp_path, traction, ref, message):
    path = files.scenario([timetable_run()], vehicle=_vehicle(**traction))
    data = yaml.safe_load(path.read_text())
    data["vehicles"]["v"].update(ref)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    for load in (read_scenario, load_scenario):  # the model alone, and model + compile
        with pytest.raises(InputError) as exc:
            load(path)
        assert str(exc.value) == f"{path}: {message}"
    for cmd in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "out")]):
        res = runner.invoke(app, cmd)
        assert res.exit_code == 2 and message in res.output, res.output
    assert not (tmp_path / "out").exists()


def test_a_vehicle_with_its_supply_compiles(files):
    path = files.scenario([timetable_run()], vehicle=_vehicle(max_force_kn=300.0, power_kw={"3kV_DC": 6000.0}))
    assert load_scenario(path).vehicles["v"].traction.power_w == 6e6
