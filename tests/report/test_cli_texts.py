"""What the terminal shows: the energy balance at the end of ``railnet run``, help texts with their units and
``a:b:step`` as written, figures with ids that look like mathtext."""

from __future__ import annotations

import json

import pandas as pd
from typer.testing import CliRunner

from cli import app
from railnet.report.plots import speed_forces_png
from report.netrun import net_scenario

runner = CliRunner()


def test_run_prints_the_energy_balance_table(tmp_path):
    scn = net_scenario(tmp_path, ("T1",))
    out = tmp_path / "out"
    r = runner.invoke(app, ["run", str(scn), "--out", str(out), "--format", "csv", "--no-plot"])
    assert r.exit_code == 0, r.output
    s = json.loads((out / "summary.json").read_text())
    e = {**s["energy_kwh"], **s["energy_kwh_net"]}
    for label, key in (("substations gave", "substations"), ("drawn at the pantographs", "traction"),
                       ("regenerated into the line", "regen_to_line"), ("line losses", "line_losses"),
                       ("burnt in the rheostats", "rheostat"), ("substations net of storage", "substations_net"),
                       ("change of stored energy", "storage_stored_change")):
        line = next(ln for ln in r.stdout.splitlines() if label in ln)
        assert f"{e[key]:,.1f}" in line, (label, line)
    assert (out / "energy_by_substation.csv").is_file()


def test_help_texts_keep_units_and_ranges_as_written():
    run_help = runner.invoke(app, ["run", "--help"], terminal_width=160).stdout
    assert "time step [s]" in run_help and "stop the clock at this time [s]" in run_help
    feas = runner.invoke(app, ["study", "feasibility", "--help"], terminal_width=160).stdout
    # rich markup would eat "[km]" and turn ":b:"-like text into emoji; the help is plain text
    assert "FROM:TO [km]" in feas and "FROM:TO:STEP" in feas and "0.1:1.0:0.1" in feas
    assert "\N{NEGATIVE SQUARED LATIN CAPITAL LETTER B}" not in feas


def test_speed_forces_png_takes_an_id_that_looks_like_mathtext(tmp_path):
    t = pd.DataFrame({"train_id": ["$\\foo{$"] * 3, "t_s": [0.0, 1.0, 2.0], "position_m": [0.0, 1.0, 3.0],
                      "speed_mps": [0.0, 1.0, 2.0], "tractive_force_n": [1e5] * 3, "brake_electric_n": [0.0] * 3,
                      "brake_pneumatic_n": [0.0] * 3})
    p = speed_forces_png(t, tmp_path / "speed_forces.png")
    assert p.stat().st_size > 1000


def test_version_and_untruncated_command_lists():
    from railnet import __version__

    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.stdout.strip() == f"railnet {__version__}"
    for args in ([], ["study"], ["optimise"]):
        text = runner.invoke(app, [*args, "--help"], terminal_width=80).stdout
        cut = [ln for ln in text.splitlines() if "..." in ln and not ln.startswith("Usage:")]
        assert not cut, cut  # click cuts a long first sentence with "..." unless given whole
    assert "signalling (4.5)" in runner.invoke(app, ["--help"], terminal_width=80).stdout


def test_until_takes_a_clock_time_and_refuses_nonsense_once(tmp_path):
    scn = net_scenario(tmp_path, ("T1",))
    out = tmp_path / "out"
    r = runner.invoke(app, ["run", str(scn), "--out", str(out), "--no-plot", "--until", "00:02:30"])
    assert r.exit_code == 0, r.output
    assert json.loads((out / "summary.json").read_text())["simulated_s"] <= 150.0 + 1e-9
    bad = runner.invoke(app, ["run", str(scn), "--out", str(tmp_path / "o2"), "--until", "8h"])
    assert bad.exit_code == 2 and bad.output.count("--until") == 1 and "HH:MM" in bad.output
    assert not (tmp_path / "o2").exists()


def test_feasibility_summary_says_nothing_recovered_without_storage():
    from railnet.studies.feasibility import summary_lines

    df = pd.DataFrame({"storage": [True, True, False, False], "braking_request": [0.1, 0.5, 0.1, 0.5],
                       "braking_position": [0.5] * 4, "recovered_kwh": [1.0, 3.0, 0.0, 0.0],
                       "peak_voltage_v": [3800.0, 3900.0, 3900.0, 3900.0], "rheostat_kwh": [0.0, 1.0, 2.0, 5.0],
                       "warning": [None] * 4})
    with_, without = summary_lines(df)
    assert "most recovered 3.0 kWh at request 50%" in with_
    assert "nothing recovered in any case" in without and "most recovered" not in without


def test_a_typo_in_a_mirrored_pattern_is_reported_once_at_its_own_stop(tmp_path):
    import yaml

    from railnet import paths

    doc = yaml.safe_load((paths.timetables_dir() / "direttissima_peak.yaml").read_text(encoding="utf-8"))
    pat = doc["timetable"]["patterns"][0]
    pat["stops"][0]["stop"] = "Firenze SMNx"
    del pat["return"]["stops"]  # the return runs the outbound stops mirrored
    p = tmp_path / "typo.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    r = runner.invoke(app, ["validate", str(p)])
    assert r.exit_code == 2
    lines = [ln for ln in r.output.splitlines() if "Firenze SMNx" in ln]
    assert len(lines) == 1 and "timetable.patterns[0].stops[0].stop" in lines[0], r.output
