"""Thesis 4.5 directions: with signalling less of the planned braking is recovered than without; more emergency
interventions save less; the third battery adds less than the second; the bundled headway restriction slows FR2
only; bad input exits 2."""

from __future__ import annotations

import pandas as pd
import pytest
from typer.testing import CliRunner

import railnet
from cli import app
from railnet.studies import signalling as sg
from railnet.studies.common import Runner, run_study_cases


def run_all(cases: list[tuple[dict, str]]) -> pd.DataFrame:
    """The labels and results of the study's cases, one row each, run on two workers."""
    res = run_study_cases(sg.signalling_case, [sg.file_case(f, lab.get("planned_train")) for lab, f in cases],
                          Runner(workers=2))
    return pd.DataFrame([{**lab, **r} for (lab, _), r in zip(cases, res, strict=True)])


def test_emergency_interventions_save_less(tmp_path):
    cases = sg.emergency_cases("e464", tmp_path, ["short"], [0, 1], dt_s=1.0)
    (l0, f0), (l1, f1) = cases
    r0, r1 = sg.run_file(f0), sg.run_file(f1)
    assert (r0["emergency_interventions"], r1["emergency_interventions"]) == (0, 1)
    saved0 = r0["regen_to_line_kwh"]
    saved1 = r1["regen_to_line_kwh"] - (r1["traction_kwh"] - r0["traction_kwh"])
    assert saved1 < saved0
    assert r1["pneumatic_brake_kwh"] > r0["pneumatic_brake_kwh"]


@pytest.mark.parametrize("vehicle", ["e464", "etr1000"])
def test_slowdown_one_service_intervention_recovers_less_than_the_driver(tmp_path, vehicle):
    """Figs 4.44-4.46: the late driver gets one service brake intervention (no release into full traction and the
    next intervention, no emergency brake: the E464 with electric_request blending brakes at its 0.65 m/s2 service
    brake, not its electric brake alone) and recovers less than the driver braking himself; the emergency
    intervention less still (thesis 4.5)."""
    r = {lab["handled_by"]: sg.run_file(f) for lab, f in sg.slowdown_cases(vehicle, tmp_path)}
    drv, sb, eb = r["driver"], r["service_intervention"], r["emergency_intervention"]
    assert (drv["service_interventions"], drv["emergency_interventions"]) == (0, 0)
    assert (sb["service_interventions"], sb["emergency_interventions"]) == (1, 0)
    assert (eb["service_interventions"], eb["emergency_interventions"]) == (0, 1)
    assert eb["regen_to_line_kwh"] < sb["regen_to_line_kwh"] < drv["regen_to_line_kwh"]
    assert drv["pneumatic_brake_kwh"] < sb["pneumatic_brake_kwh"] < eb["pneumatic_brake_kwh"]
    # the intervention costs little traction: the driver does not accelerate into it again
    assert sb["traction_kwh"] < 1.05 * drv["traction_kwh"]
    text = sg.slowdown_verdict(vehicle, pd.DataFrame.from_dict(r, orient="index"))
    assert "service brake intervention the train recovers less" in text


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["e464", "etr1000"])
def test_more_interventions_save_less_on_every_route(tmp_path, vehicle):
    """Figs 4.47-4.48, each intervention at cruising speed clear of the next braking (a full stop and restart)."""
    df = run_all(sg.emergency_cases(vehicle, tmp_path, ["short", "medium", "long"], [0, 1, 2, 3]))
    for _, g in df.groupby("route"):
        g = g.sort_values("interventions")
        assert list(g["emergency_interventions"]) == [0, 1, 2, 3]
        saved = g["regen_to_line_kwh"] - (g["traction_kwh"] - g["traction_kwh"].iloc[0])
        assert (saved.diff().dropna() < 0).all()
    # relative loss of three interventions is smaller on the long route (thesis Figs 4.47-4.48)
    rel = {r: (g.sort_values("interventions")["regen_to_line_kwh"].iloc[-1]
               - g.sort_values("interventions")["traction_kwh"].diff().sum()) / g["regen_to_line_kwh"].iloc[0]
           for r, g in df.groupby("route")}
    assert rel["long"] > rel["short"]


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["e464", "etr1000"])
def test_signalling_recovers_less_and_third_battery_adds_less(tmp_path, vehicle):
    """Figs 4.42-4.43: less is recovered with signalling (the held train cannot take the braking train's energy,
    and brakes itself); without signalling the third battery adds less than the second."""
    df = run_all(sg.batteries_cases(vehicle, tmp_path, [0, 1, 2, 3]))
    share = df.pivot_table(index="batteries", columns="signalling", values="recovered_pct_of_braking")
    planned = df.pivot_table(index="batteries", columns="signalling", values="planned_recovered_pct_of_braking")
    free = share[False]
    assert free[2] - free[1] > 0.5 and free[3] - free[2] < free[2] - free[1]
    assert (share[True].diff().dropna() >= -1e-6).all()  # a battery never lowers the share
    # without batteries the planned braking is recovered only by the running train: the red signal takes that away
    assert planned.loc[0, True] < 0.5 * planned.loc[0, False]
    if vehicle == "e464":
        assert (share[True] < share[False]).all()
        # below the limiter a battery absorbs the planned braking whether or not the other train draws
        assert (abs(planned.loc[[1, 2, 3], True] - planned.loc[[1, 2, 3], False]) < 3.0).all()
    else:
        # the ETR 1000 reaches the limiter: its planned braking loses the running train's draw at every count
        assert (planned[True] < planned[False] - 5.0).all()
        # all braking counted: the held train's own braking for the red signal (km 84.2) is extra braking work,
        # and the third battery (SSE07, km 88.6) is 4 km from it: with three batteries that braking is recovered
        # too, so signalling's share is then the higher (docs/studies.md)
        assert (share.loc[[0, 1, 2], True] < share.loc[[0, 1, 2], False]).all()
        held = df[df["signalling"]].set_index("batteries")
        assert held.loc[3, "regen_to_line_kwh"] - held.loc[2, "regen_to_line_kwh"] > 30.0
        assert share.loc[3, True] > share.loc[3, False]


def test_cli_bad_input_exit_2(tmp_path):
    for args, text in ((["--vehicles", "e999"], "unknown vehicle"), (["--parts", "cost"], "unknown part"),
                       (["--routes", "tiny"], "unknown route"), (["--interventions", "0,9"], "--interventions"),
                       (["--vehicles", ""], "empty list")):
        res = CliRunner().invoke(app, ["study", "signalling", "--out", str(tmp_path / "o"), *args])
        assert res.exit_code == 2 and text in res.output and "Traceback" not in res.output, (args, res.output)
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_headway_restriction_slows_fr2_only():
    res = railnet.simulate(railnet.load_scenario(railnet.paths.timetables_dir() / "signalling"
                                                 / "direttissima_headway.yaml"))
    tr = res.trains
    inside = tr[(tr["position_m"] > 80_500) & (tr["position_m"] < 85_000)]
    vmax = inside.groupby("train_id")["speed_mps"].max() * 3.6
    assert vmax["FR1"] > 200.0 and vmax["FR2"] <= 120.0 + 1.0


@pytest.mark.slow
def test_cli_batteries_part_resumes_from_its_cache(tmp_path):
    args = ["study", "signalling", "--vehicles", "e464", "--parts", "batteries", "--batteries", "0,1",
            "--workers", "2", "--out", str(tmp_path / "o")]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    df = pd.read_csv(tmp_path / "o" / "signalling_batteries.csv")
    assert len(df) == 4 and df["planned_recovered_pct_of_braking"].between(0, 100).all()
    assert (tmp_path / "o" / "signalling_batteries_e464.png").stat().st_size > 10_000
    cached = sorted(p.name for p in (tmp_path / "o" / "cache").glob("??/*.pkl"))
    assert len(cached) == 4
    again = CliRunner().invoke(app, args)  # every case from the cache: the same table
    assert again.exit_code == 0
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "o" / "signalling_batteries.csv"), df)
