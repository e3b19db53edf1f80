"""Bad input: a clear message naming file and field, exit code 2, no traceback, no output written."""

from __future__ import annotations

import copy

import pytest
from conftest import LEVEL_LINE, SIMPLE_VEHICLE, timetable_run
from typer.testing import CliRunner

from cli import app

runner = CliRunner()


def _run(files, tmp_path, **kw):
    return runner.invoke(app, ["run", str(kw.get("scenario", tmp_path / "scenario.yaml")), "--out",
                               str(tmp_path / "out")])


def _expect_error(result, *needles):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    for n in needles:
        assert n in result.output, result.output


@pytest.mark.parametrize(("edit", "needles"), [
    (lambda v: v.update(mass_t="heavy"), ["vehicle.yaml: mass_t:", "valid number"]),
    (lambda v: v.pop("length_m"), ["vehicle.yaml: length_m: required field is missing"]),
    (lambda v: v.update(mass_t=-3.0), ["vehicle.yaml: mass_t:", "must be within (0, 200000] t", "-3"]),
    (lambda v: v.update(length_m=0), ["vehicle.yaml: length_m:", "must be within [2, 10000] m, got 0"]),
    (lambda v: v.update(traction={"table_kmh_kn": [[10, 200], [100, 50]]}),
     ["vehicle.yaml: traction.table_kmh_kn[0]:", "must start at 0 km/h"]),
    (lambda v: v.update(colour="red"), ["vehicle.yaml: colour: unknown field"]),
])
def test_bad_rolling_stock(files, tmp_path, edit, needles):
    veh = copy.deepcopy(SIMPLE_VEHICLE)
    edit(veh)
    files.scenario([timetable_run()], vehicle=veh)
    res = _run(files, tmp_path)
    _expect_error(res, *needles)
    assert not (tmp_path / "out").exists()
    res = runner.invoke(app, ["validate", str(tmp_path / "vehicle.yaml")])
    _expect_error(res, *needles)


@pytest.mark.parametrize(("edit", "needles"), [
    (lambda t: t.update(length_km="long"), ["line.yaml: length_km:", "valid number"]),
    (lambda t: t.pop("name"), ["line.yaml: name: required field is missing"]),
    (lambda t: t.update(length_km=-5), ["line.yaml: length_km:", "must be within (0, 10000] km, got -5"]),
    (lambda t: t["stations"].append({"name": "Z", "km": 99.0}), ["line.yaml: stations[3].km: must be within 0..60"]),
    (lambda t: t.update(gradients=[[5, 1], [2, 3]]), ["line.yaml: gradients[1]:", "increasing km order"]),
    (lambda t: t.update(tracks=[{"id": "1"}, {"id": "1"}]), ["line.yaml: tracks[1].id:", "duplicate track id"]),
])
def test_bad_topology(files, tmp_path, edit, needles):
    line = copy.deepcopy(LEVEL_LINE)
    edit(line)
    files.scenario([timetable_run()], line=line)
    _expect_error(_run(files, tmp_path), *needles)
    assert not (tmp_path / "out").exists()
    _expect_error(runner.invoke(app, ["validate", str(tmp_path / "line.yaml")]), *needles)


@pytest.mark.parametrize(("run", "extra", "needles"), [
    ({**timetable_run(), "vehicle": "nope"}, {}, ["scenario.yaml: runs[0].vehicle: unknown vehicle 'nope'"]),
    (timetable_run(destination="Nowhere"), {}, ["scenario.yaml: runs[0].profile.to: unknown station 'Nowhere'"]),
    (timetable_run(stops=[{"station": "X"}]), {}, ["runs[0].profile.stops[0].station: unknown station 'X'"]),
    (timetable_run(track="7"), {}, ["scenario.yaml: runs[0].track: unknown track '7'"]),
    (timetable_run(), {"dt_s": "fast"}, ["scenario.yaml: dt_s:", "valid number"]),
    (timetable_run(), {"dt_s": -1}, ["scenario.yaml: dt_s:", "must be within [0.001, 10] s, got -1"]),
    ({**timetable_run(), "depart_s": -4}, {}, ["scenario.yaml: runs[0].depart_s:", "must be within [0, inf) s"]),
])
def test_bad_scenario(files, tmp_path, run, extra, needles):
    files.scenario([run], **extra)
    _expect_error(_run(files, tmp_path), *needles)
    assert not (tmp_path / "out").exists()
    _expect_error(runner.invoke(app, ["validate", str(tmp_path / "scenario.yaml")]), *needles)


def test_missing_and_unreadable_files(tmp_path):
    _expect_error(runner.invoke(app, ["validate", str(tmp_path / "none.yaml")]), "none.yaml: file not found")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    _expect_error(runner.invoke(app, ["validate", str(bad)]), "bad.yaml: invalid YAML at line")
    odd = tmp_path / "odd.yaml"
    odd.write_text("foo: 1\n")
    _expect_error(runner.invoke(app, ["validate", str(odd)]), "odd.yaml: cannot tell what this file is")


def test_missing_referenced_topology(files, tmp_path):
    p = files.scenario([timetable_run()])
    p.write_text(p.read_text().replace("topology: line.yaml", "topology: gone.yaml"))
    _expect_error(_run(files, tmp_path), "scenario.yaml: topology: topology 'gone.yaml' not found")


def test_bad_cli_options(files, tmp_path):
    p = files.scenario([timetable_run()])
    res = runner.invoke(app, ["run", str(p), "--out", str(tmp_path / "o"), "--format", "xls"])
    _expect_error(res, "--format", "parquet or csv")
    res = runner.invoke(app, ["run", str(p), "--out", str(tmp_path / "o"), "--dt", "0"])
    _expect_error(res, "--dt")
    assert not (tmp_path / "o").exists()


def test_valid_files_pass(files, tmp_path):
    p = files.scenario([timetable_run()])
    res = runner.invoke(app, ["validate", str(p), str(tmp_path / "line.yaml"), str(tmp_path / "vehicle.yaml")])
    assert res.exit_code == 0, res.output
    assert "valid scenario" in res.output and "valid topology" in res.output and "valid rollingstock" in res.output


def test_output_path_that_is_a_file(files, tmp_path):
    p = files.scenario([timetable_run()])
    f = tmp_path / "afile"
    f.write_text("x")
    _expect_error(runner.invoke(app, ["run", str(p), "--out", str(f)]), "--out", "must be a directory")
    assert f.read_text() == "x"
