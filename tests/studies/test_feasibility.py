"""Thesis 4.3 feasibility directions (Figs 4.13-4.15, 4.18-4.19) with the thesis's batteries in parallel with the
span's substations (its reversible system): on a small line with diode substations the E464's voltage peak rises
with the braking request, stays below the limiter and is lower near a substation, and the energy recovered while
braking rises as braking moves towards the substation; on the bundled Direttissima the ETR 1000 reaches the
limiter mid-span but not at 80 % of the span; braking-phase energies close; bad input is a clear error with exit
code 2."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from cli import app
from railnet.errors import InputError
from railnet.studies.common import Runner
from railnet.studies.feasibility import feasibility_sweep, mission_scenario
from railnet.sweep import ResultCache

SPAN = {
    "name": "span", "length_km": 50.0, "tracks": [{"id": "1"}, {"id": "2"}],
    "electrical": {"contact_line_ohm_per_km": 0.05, "substations": [
        {"id": f"SS{i}", "km": km, "voltage_v": 3700, "resistance_ohm": 0.09, "reversible": False,
         "tracks": ["1", "2"]} for i, km in enumerate((0.0, 15.0, 30.0, 45.0))]},
}


def write(tmp, start_km: float = 8.0, target: float = 140.0) -> str:
    """E464 + 5 Vivalto with the thesis's braking (electric_request blending) on a 50 km line, span 15-30 km."""
    (tmp / "span.yaml").write_text(yaml.safe_dump(SPAN))
    scn = {"name": "feasibility", "topology": "span.yaml", "dt_s": 1.0,
           "vehicles": {"e464": {"file": "e464_5vivalto", "blending": "electric_request"}},
           "runs": [{"id": "F", "vehicle": "e464", "track": "1",
                     "profile": {"kind": "mission", "start_km": start_km, "target_speed_kmh": target,
                                 "brake_at_km": 20.0, "respect_speed_limits": False}}]}
    (tmp / "scn.yaml").write_text(yaml.safe_dump(scn))
    return str(tmp / "scn.yaml")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> pd.DataFrame:
    path = write(tmp_path_factory.mktemp("feas"))
    return feasibility_sweep(path, [0.2, 0.6, 1.0], [0.5, 0.9], (15.0, 30.0), compare_without_storage=False)


def at(df: pd.DataFrame, pos: float) -> pd.DataFrame:
    return df[df["braking_position"] == pos].sort_values("braking_request").set_index("braking_request")


def test_thesis_directions(sweep):
    mid, near = at(sweep, 0.5), at(sweep, 0.9)
    # Fig 4.18: the E464's peak grows with the request but stays below the 3900 V limiter even mid-span, so
    # nothing goes to the rheostat ...
    peaks = mid["peak_voltage_v"].to_numpy()
    assert np.all(np.diff(peaks) > 0) and peaks[0] < 3800.0 and peaks[-1] < 3899.0
    assert (sweep["rheostat_kwh"] < 1e-6).all()
    # ... and is lower near the substation with its battery
    assert (near["peak_voltage_v"] < mid["peak_voltage_v"]).all()
    # Figs 4.14-4.15: towards the substation the recovered energy does not fall, the line losses fall and more
    # reaches the batteries (below the limiter what the train returns cannot depend on where it brakes: only the
    # losses on its way to the batteries do; docs/studies.md)
    assert (near["recovered_kwh"] > mid["recovered_kwh"] - 1e-6).all()
    assert (near["line_losses_kwh"] < mid["line_losses_kwh"]).all()
    assert (near["storage_charge_kwh"] > mid["storage_charge_kwh"]).all()
    # Fig 4.19 (E464): the recovered energy rises with the braking request
    assert np.all(np.diff(near["recovered_kwh"].to_numpy()) > 0)
    # Figs 4.11-4.12: distance and time fall with the request
    assert np.all(np.diff(mid["braking_distance_m"]) < 0) and np.all(np.diff(mid["braking_time_s"]) < 0)


def test_etr1000_limiter_mid_span_not_near_the_substation(tmp_path):
    """Fig 4.13 / thesis 4.3: at 45 % request the ETR 1000 reaches the 3900 V limiter at x/l 0.5 (the rheostat
    works) but not at x/l 0.8, where the battery at SSE06 (2.9 km away) takes the braking power. With a converter
    that charges only 100 V above the no-load voltage (the traffic scenarios' storage) 0.8 limits too: the
    direction rests on the storage taking energy from the no-load voltage up (docs/studies.md)."""
    scn = mission_scenario("etr1000", "direttissima", (59.0, 73.5), tmp_path / "etr.yaml")
    rev = feasibility_sweep(scn, [0.45], [0.5, 0.8], (59.0, 73.5), False)
    mid, near = at(rev, 0.5).iloc[0], at(rev, 0.8).iloc[0]
    assert mid["peak_voltage_v"] == pytest.approx(3900.0, abs=0.5) and mid["rheostat_kwh"] > 0.5
    assert near["peak_voltage_v"] < 3890.0 and near["rheostat_kwh"] == 0.0
    assert near["line_losses_kwh"] < 0.7 * mid["line_losses_kwh"]
    conv = feasibility_sweep(scn, [0.45], [0.8], (59.0, 73.5), False, charge_offset_v=100.0).iloc[0]
    assert conv["peak_voltage_v"] == pytest.approx(3900.0, abs=0.5) and conv["rheostat_kwh"] > 5.0


def test_braking_phase_energy_closes(sweep):
    """What the train returned reached the batteries or was lost in the line; the electric brake's work covers
    what reached the line plus the rheostat; both brakes' work is a bit below the kinetic energy."""
    assert (sweep["storage_charge_kwh"] <= sweep["recovered_kwh"] + sweep["substations_kwh"] + 1e-9).all()
    assert (sweep["line_losses_kwh"] > 0).all()
    assert (sweep["electric_brake_kwh"] >= sweep["recovered_kwh"] + sweep["rheostat_kwh"] - 1e-6).all()
    work = sweep["electric_brake_kwh"] + sweep["pneumatic_brake_kwh"]
    assert (work < sweep["kinetic_kwh"]).all() and (work > 0.5 * sweep["kinetic_kwh"]).all()
    assert (sweep["warning"] == "").all()


def test_without_storage_nothing_is_recovered(tmp_path):
    """Diode substations and no other train: without the batteries everything goes to the rheostat."""
    df = feasibility_sweep(write(tmp_path), [1.0], [0.9], (15.0, 30.0), compare_without_storage=True)
    on, off = df[df["storage"]].iloc[0], df[~df["storage"]].iloc[0]
    assert off["recovered_kwh"] < 0.01 and off["peak_voltage_v"] > 3899.0
    assert off["rheostat_kwh"] > 0.5 * on["recovered_kwh"] > 1.0


def test_warning_where_braking_starts_below_the_target(tmp_path):
    path = write(tmp_path, start_km=14.0, target=140.0)
    df = feasibility_sweep(path, [1.0], [0.0, 0.5], (15.0, 30.0), compare_without_storage=False)
    early, late = df.sort_values("braking_position")["warning"].tolist()
    assert "below the target 140 km/h" in early and late == ""


def test_cases_run_through_the_sweep_cache(tmp_path):
    """The study's cases go through railnet.sweep: a second run with the same cache recomputes nothing (the
    cached rows are the computed ones), a changed case is computed; bad --workers is an InputError."""
    path = write(tmp_path)
    runner = Runner(workers=1, cache_dir=tmp_path / "cache", progress=False)
    first = feasibility_sweep(path, [1.0], [0.9], (15.0, 30.0), False, runner)
    assert len(ResultCache(tmp_path / "cache").keys()) == 1
    again = feasibility_sweep(path, [1.0, 0.5], [0.9], (15.0, 30.0), False, runner)
    assert len(ResultCache(tmp_path / "cache").keys()) == 2
    pd.testing.assert_frame_equal(again.iloc[[0]], first)
    with pytest.raises(InputError, match="--workers"):
        feasibility_sweep(path, [1.0], [0.9], (15.0, 30.0), False, Runner(workers=0))


def test_cli_two_by_two(tmp_path):
    path = write(tmp_path)
    res = CliRunner().invoke(app, ["study", "feasibility", path, "--span", "15:30", "--out", str(tmp_path / "out"),
                                   "--requests", "0.5,1.0", "--positions", "0.5,0.9", "--workers", "1",
                                   "--no-without-storage"])
    assert res.exit_code == 0, res.output
    df = pd.read_csv(tmp_path / "out" / "feasibility.csv")
    assert len(df) == 4 and df["storage"].all() and set(df["storage_at"]) == {"SS1 SS2"}
    for f in ("feasibility_maps.png", "feasibility_lines.png"):
        assert (tmp_path / "out" / f).stat().st_size > 10_000
    assert "with storage: voltage peak" in res.output


@pytest.mark.parametrize(("args", "where"), [
    (["--span", "30:15"], "--span"),
    (["--span", "15:20"], "no substation at km 20"),
    (["--span", "15:60"], "off the line"),
    (["--span", "15:30", "--requests", "0.5:0.1:0.1"], "--requests"),
    (["--span", "15:30", "--requests", ""], "empty range"),
    (["--span", "15:30", "--positions", "0.5,1.5"], "--positions"),
    (["--span", "15:30", "--charge-offset-v", "-5"], "--charge-offset-v"),
    (["--span", "15:30", "--scheduler", "tcp://127.0.0.1:1", "--dask-local"], "not both"),
    (["--span", "15:30", "--workers", "0"], "--workers"),
])
def test_bad_input_exit_2(tmp_path, args, where):
    res = CliRunner().invoke(app, ["study", "feasibility", write(tmp_path), "--out", str(tmp_path / "o"), *args])
    assert res.exit_code == 2, res.output
    assert where in res.output and "Traceback" not in res.output
    assert not (tmp_path / "o" / "feasibility.csv").exists()


def test_unknown_vehicle_exit_2(tmp_path):
    res = CliRunner().invoke(app, ["study", "feasibility", "--vehicle", "e999", "--topology", "direttissima",
                                   "--span", "59:73.5", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "--vehicle" in res.output and "etr1000" in res.output
    assert not (tmp_path / "o").exists()


def test_python_api_rejects_a_timetable_scenario(tmp_path):
    with pytest.raises(InputError, match="mission"):
        feasibility_sweep("timetables/single/e464_rimini_bologna.yaml", [0.5], [0.5], (78.2, 94.3))


def test_etr1000_level_span_both_thesis_claims(tmp_path):
    """Thesis 4.3 on the level, straight span SSE03-SSE04 (km 29.0-44.2, docs/validation.md): with the reversible
    storage (the study's default) the recovered energy rises as the braking point moves towards the substation
    (Figs 4.14-4.15) and the limiter acts mid-span but not at x/l 0.8 (Fig 4.13), both at once; on the bundled
    59-73.5 km span the synthetic gradients change the braking work by more than the limiter clips."""
    span = (29.0, 44.2)
    scn = mission_scenario("etr1000", "direttissima", span, tmp_path / "etr.yaml")
    rev = feasibility_sweep(scn, [0.4], [0.5, 0.8], span, False)
    mid, near = at(rev, 0.5).iloc[0], at(rev, 0.8).iloc[0]
    assert mid["electric_brake_kwh"] == pytest.approx(near["electric_brake_kwh"], rel=1e-3)  # level: same braking
    assert mid["peak_voltage_v"] == pytest.approx(3900.0, abs=0.5) and mid["rheostat_kwh"] > 3.0
    assert near["peak_voltage_v"] < 3890.0 and near["rheostat_kwh"] == 0.0
    assert near["recovered_kwh"] > mid["recovered_kwh"] + 3.0
    assert mid["recovered_kwh"] == pytest.approx(166.1, rel=0.02) and near["recovered_kwh"] == pytest.approx(
        171.5, rel=0.02)
