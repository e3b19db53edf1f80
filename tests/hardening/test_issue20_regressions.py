"""Issue 20 (hardening, round two): each reproducer as reported, then the behaviour now."""

from __future__ import annotations

from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def test_section_plan_of_a_train_that_never_arrives():
    """Reported: traction_power_kw 1e-9 -> IndexError in section_plan (no variant of the section is finite). Now
    the plan is minimum-time running with an infinite time (the engine's stall handling takes over)."""
    from railnet import load_scenario
    from railnet.driving.coasting import SegmentTimer, section_plan, segment_route
    from railnet.driving.plan import build_route

    scn = load_scenario(REPO / "timetables/single/etr1000_direttissima.yaml")
    r = scn.spec.runs[0]
    route = build_route(scn.topology, r, scn.vehicles[r.vehicle], scn.source, 0)
    timer = SegmentTimer(lambda seg, until: (np.inf, float(seg.length_m)))
    x, cap, plan = section_plan(segment_route(route, 0), 3600.0, timer)
    assert (x, cap) == (np.inf, np.inf)
    assert plan.time_s.tolist() == [np.inf] and plan.for_time(3600.0) == (np.inf, np.inf)


# -- item 4: one run at a time into an output directory; item 5: exits about the --out path -----------------------
SINGLE = REPO / "timetables/single/etr1000_direttissima.yaml"


def _cli(*args: str):
    from typer.testing import CliRunner

    from cli import app

    return CliRunner().invoke(app, [str(a) for a in args])


def test_a_second_run_into_a_busy_directory_fails_at_once(tmp_path):
    """Reported: two runs into D both exit 0 and one's results are silently lost. Now the second exits 2 naming
    the run writing there, before it loads anything; D is untouched."""
    from railnet.io.rundir import RunStaging

    out = tmp_path / "D"
    live = RunStaging(out).open()  # a run writing into D (its staging directory locked)
    try:
        res = _cli("run", SINGLE, "--out", out, "--until", "5")
        assert res.exit_code == 2, res.output
        assert f"another railnet run (pid {__import__('os').getpid()}) is writing into {out}" in res.output
        assert "Traceback" not in res.output
        assert [p.name for p in out.iterdir()] == [live.path.name]
    finally:
        live.close()


def test_the_lock_goes_with_a_killed_run(tmp_path):
    import signal
    import subprocess
    import sys

    from railnet.io.rundir import RunStaging

    out = tmp_path / "D"
    code = ("import sys, time; from pathlib import Path; from railnet.io.rundir import RunStaging; "
            "RunStaging(Path(sys.argv[1])).open(); print('open', flush=True); time.sleep(60)")
    p = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "open"
        with __import__("pytest").raises(Exception, match="another railnet run"):
            RunStaging(out).open()
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=30)
    finally:
        p.kill()
        p.wait()
    st = RunStaging(out).open()  # free again; the dead run's staging directory removed
    assert any("removed" in n for n in st.cleaned)
    st.close()


def test_out_paths_that_cannot_be_a_directory(tmp_path):
    """Reported: a dangling symlink, file/sub and /proc/x as --out exit 1 ('File exists'). Now exit 2 saying
    what is wrong with the path, and nothing is created."""
    (tmp_path / "f").write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    cases = {tmp_path / "dangling": "is a symbolic link to", tmp_path / "f" / "sub": "is a file, not a directory"}
    if Path("/proc/self").is_dir():
        cases[Path("/proc/x")] = "/proc/x cannot be created in /proc:"
    for out, why in cases.items():
        res = _cli("run", SINGLE, "--out", out, "--until", "5")
        assert res.exit_code == 2 and f"--out: {out}" in res.output and why in res.output, res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling", "f"]
    res = _cli("run", tmp_path / "missing.yaml", "--out", tmp_path / "a" / "b")  # refused input: no directory left
    assert res.exit_code == 2 and not (tmp_path / "a").exists()


def test_report_completes_a_commit_interrupted_by_a_kill(tmp_path):
    """Reported: a kill inside the commit window leaves D without summary.json and `railnet report D` refuses.
    The window's state is made by hand: the plan written, the earlier summary removed, nothing moved yet."""
    import json

    from railnet.io.rundir import COMMIT_FILE, STAGING_PREFIX

    out = tmp_path / "D"
    assert _cli("run", SINGLE, "--out", out, "--until", "20", "--no-plot", "--format", "csv").exit_code == 0
    staging = out / f"{STAGING_PREFIX}{json.loads((out / 'summary.json').read_text())['run_id']}"
    staging.mkdir()
    names = [p.name for p in out.iterdir() if p.is_file()]
    for n in names:
        (out / n).rename(staging / n)
    (staging / COMMIT_FILE).write_text(json.dumps({"files": names, "remove": []}))
    assert not (out / "summary.json").exists()
    res = _cli("report", out)
    assert res.exit_code == 0, res.output
    assert (out / "summary.json").is_file() and (out / "report.html").is_file() and not staging.exists()


# -- items 1-3: GTFS date and size bound, CSV header content -----------------------------------------------------
DATA = REPO / "tests/hardening/data"


def _gtfs_scenario(tmp_path, date: str) -> Path:
    import shutil

    shutil.copytree(DATA / "feed", tmp_path / "feed")
    text = (DATA / "gtfs.yaml").read_text().replace('date: "2026-12-15"', f"date: {date}")
    text = text.replace("topology: direttissima", f"topology: {REPO / 'topologies/direttissima.yaml'}")
    (tmp_path / "gtfs.yaml").write_text(text)
    return tmp_path / "gtfs.yaml"


def test_gtfs_date_not_in_the_calendar(tmp_path):
    """Reported: date 2026-02-30 -> ValueError 'day is out of range for month' in validate and run."""
    for k, date in enumerate(('"2026-02-30"', '"20261301"', "2026-02-30")):
        p = _gtfs_scenario(tmp_path / str(k), date)
        for args in (("validate", p), ("run", p, "--out", p.parent / "o")):
            res = _cli(*args)
            assert res.exit_code == 2 and "Traceback" not in res.output, res.output
            assert "gtfs.yaml: timetable.gtfs.date: not a day of the calendar" in res.output, res.output


def test_gtfs_trip_bound_before_stop_times_are_read(tmp_path):
    """Reported: 300,000 trips on the date (21 MB) still in validate after 60 s. Now the trips running on the date
    are counted from trips.txt and calendar.txt, before stop_times.txt is parsed (here it is not even UTF-8)."""
    p = _gtfs_scenario(tmp_path, '"2026-12-15"')
    n = 25_000
    (tmp_path / "feed/trips.txt").write_text("route_id,service_id,trip_id,direction_id\n"
                                             + "".join(f"FR,WK,T{i},0\n" for i in range(n)))
    (tmp_path / "feed/stop_times.txt").write_bytes(b"\xff\xfe not a table")
    res = _cli("validate", p)
    assert res.exit_code == 2
    assert f"timetable.gtfs: {n:,} trips of the feed run on 20261215, more than the 20,000 runs left" in res.output


def test_csv_header_is_never_echoed(tmp_path):
    """Reported: timetable: {csv: ../../../../etc/passwd} prints the file's first line as an unknown column. Now an
    unknown column is named by its position; known column names are still named."""
    secret = "root:x:0:0:root:/root:/bin/bash"
    (tmp_path / "t.csv").write_text(f"{secret}\nline two\n")
    (tmp_path / "u.csv").write_text("service_id,vehicle,route,stop,arrival,departure,min_dwell_s,TOKEN_abc\n"
                                    "a,etr1000,1,Firenze SMN,,0,,x\n")
    for name, expect in (("t.csv", "missing column(s) ['service_id'"), ("u.csv", "unknown column(s) at position 8")):
        text = (REPO / "timetables/single/etr1000_direttissima.yaml").read_text()
        scn = tmp_path / f"{name}.yaml"
        scn.write_text("name: leak\n" + f"topology: {REPO / 'topologies/direttissima.yaml'}\n"
                       + text[text.index("vehicles:"):text.index("runs:")] + f"timetable: {{csv: {name}}}\n")
        res = _cli("validate", scn)
        assert res.exit_code == 2 and expect in res.output, res.output
        assert secret not in res.output and "TOKEN" not in res.output and "line two" not in res.output


# -- item 6: plausible ranges ---------------------------------------------------------------------------------------
def _yaml_edit(src: Path, dst: Path, edit) -> Path:
    import yaml

    data = yaml.safe_load(src.read_text())
    edit(data)
    dst.write_text(yaml.safe_dump(data, sort_keys=False))
    return dst


def _scenario_with(tmp_path, edit, vehicle_edit=None, topology_edit=None) -> Path:
    def scn(d):
        d["topology"] = str(REPO / "topologies/direttissima.yaml")
        if topology_edit is not None:
            d["topology"] = str(_yaml_edit(REPO / "topologies/direttissima.yaml", tmp_path / "topo.yaml",
                                           topology_edit))
        if vehicle_edit is not None:
            d["vehicles"]["etr1000"]["file"] = str(_yaml_edit(REPO / "railnet/rollingstock/etr1000.yaml",
                                                              tmp_path / "veh.yaml", vehicle_edit))
        edit(d)
    return _yaml_edit(REPO / "timetables/direttissima_day.yaml", tmp_path / "scn.yaml", scn)


def _etr(d):
    return d["vehicles"]["etr1000"]


RANGE_CASES = [
    # (scenario edit, vehicle edit, topology edit, field named, text)
    (lambda d: _etr(d).update(traction_power_kw=1e-9), None, None, "vehicles.etr1000.traction_power_kw",
     "must be within [10, 100000] kW, got 1e-09"),
    (lambda d: _etr(d).update(auxiliary_power_kw=1e-9), None, None, "vehicles.etr1000.auxiliary_power_kw",
     "must be 0 (none) or within [1, 1e+06] kW"),
    (lambda d: None, lambda v: v["electric_brake"]["effort"].update(power_kw=1e-9), None,
     "electric_brake.effort.power_kw", "must be within [10, 100000] kW"),
    (lambda d: None, lambda v: v.update(auxiliary_power_kw=1e-9), None, "auxiliary_power_kw",
     "must be 0 (none) or within [1, 1e+06] kW"),
    (lambda d: None, lambda v: v.update(length_m=1e-9), None, "length_m", "must be within [2, 10000] m"),
    (lambda d: None, lambda v: v.update(braked_mass_percent=1e-9), None, "braked_mass_percent",
     "must be within [10, 300] %"),
    (lambda d: None, None, lambda t: t["electrical"].update(contact_line_ohm_per_km=1e-9),
     "electrical.contact_line_ohm_per_km", "must be within [0.001, 100] ohm/km"),
    (lambda d: _etr(d).update(supply_system="25kV_50Hz"), None, None, "vehicles.etr1000.supply_system",
     "Direttissima Firenze - Roma is electrified at DC (substations 3700 V no-load), not 25kV_50Hz"),
    (lambda d: _etr(d).update(supply_system="1.5kV_DC"), None, None, "vehicles.etr1000.supply_system",
     "1.5kV_DC (nominal 1500 V) is not the system of Direttissima"),
]


def test_physically_meaningless_values_are_errors(tmp_path):
    """Reported: 1e-9 kW of traction, electric brake and auxiliary power, a 1e-9 m train, 1e-9 % braked mass, a
    1e-9 ohm/km contact line and an ETR 1000 on 25kV_50Hz on the 3 kV DC line were all accepted (the first ran
    into an IndexError). Each is now an error at its field, in validate and in run alike."""
    for k, (edit, veh, topo, where, text) in enumerate(RANGE_CASES):
        d = tmp_path / str(k)
        d.mkdir()
        p = _scenario_with(d, edit, veh, topo)
        for args in (("validate", p), ("run", p, "--out", d / "o", "--until", "10")):
            res = _cli(*args)
            assert res.exit_code == 2, (where, res.output)
            assert f"{where}: {text}" in res.output, (where, res.output)


def test_unusual_values_are_warnings(tmp_path):
    """Inside the error bounds but unusual (an expert may mean it): a warning naming the field, exit 0."""
    p = _scenario_with(tmp_path, lambda d: _etr(d).update(traction_power_kw=40.0),
                       lambda v: v.update(length_m=1800.0, braked_mass_percent=20.0),
                       lambda t: t["electrical"].update(contact_line_ohm_per_km=0.9))
    res = _cli("validate", p)
    assert res.exit_code == 0, res.output
    for where in ("vehicles.etr1000.traction_power_kw: warning: power 40 kW", "length_m: warning: train length 1800 m",
                  "braked_mass_percent: warning: brake percentage 20 %",
                  "electrical.contact_line_ohm_per_km: warning: conductor resistance 0.9 ohm/km"):
        assert where in res.output, res.output
    assert "valid scenario" in res.output


# -- item 2: a run's size before it starts, progress, the work bound ---------------------------------------------
def test_run_size_and_work_bound(monkeypatch):
    """Reported: 10,000 repetitions validate in 12 s, then `run` is silent for minutes. The size is known before
    anything is allocated (validate and run count it alike) and work beyond the bound is refused."""
    from railnet import load_scenario
    from railnet import scenario as scenario_mod
    from railnet.errors import InputError

    scn = load_scenario(REPO / "timetables/direttissima_day.yaml")
    size = scenario_mod.check_budget(scn)
    assert size.runs == 64 and size.until_given is False
    # each ETR 1000 at least its 260.6 km route at its top speed, 360 km/h, plus the 30 s least dwell at Roma
    # Tiburtina: 2,636 s on the line
    assert size.train_steps == __import__("pytest").approx(64 * (260_600 / (360 / 3.6) + 30), rel=0.01)
    assert "64 runs, at least" in str(size) and "rough estimate" in str(size)
    monkeypatch.setattr(scenario_mod, "MAX_TRAIN_STEPS", 100_000)
    try:
        scenario_mod.check_budget(scn)
        raise AssertionError("the work bound was not applied")
    except InputError as exc:
        assert "train-steps at dt_s 1 s, more than the work bound of a run, 100,000" in str(exc)
    res = _cli("validate", REPO / "timetables/direttissima_day.yaml")
    assert res.exit_code == 2 and "direttissima_day.yaml: runs: 64 runs give at least" in res.output


def test_a_long_run_states_its_size_and_shows_progress(monkeypatch, tmp_path):
    """The size line before the run (estimates over LONG_RUN_S; here the threshold is lowered), then progress
    lines on a stderr that is not a terminal."""
    from railnet import cliutil

    monkeypatch.setattr(cliutil, "LONG_RUN_S", 0.0)
    monkeypatch.setattr(cliutil, "PROGRESS_EVERY_S", 0.0)
    res = _cli("run", SINGLE, "--out", tmp_path / "o", "--until", "600", "--no-plot")
    assert res.exit_code == 0, res.output
    assert "etr1000_direttissima.yaml: 1 run, up to 600 s simulated (1,200 steps)" in res.output
    assert __import__("re").search(r"simulated [\d,]+ s of 600 s \(\d+ %\), \d+ s elapsed", res.output)


def test_platform_shorter_than_the_train_is_a_warning(tmp_path):
    """Reported: a 50 m platform for a ~150 m train was accepted silently. Now a warning naming the service and the
    platform (an expert may mean it: selective door opening), in validate and run."""
    import yaml

    topo = yaml.safe_load((REPO / "topologies/firenze_station.yaml").read_text())
    for p in topo["track_graph"]["platforms"]:
        if p["id"] == "3":
            p["from_m"] = p["to_m"] - 50.0
            p.pop("stop_up_m", None), p.pop("stop_down_m", None)
    (tmp_path / "area.yaml").write_text(yaml.safe_dump(topo, sort_keys=False))
    scn = yaml.safe_load((REPO / "timetables/firenze_station_hour.yaml").read_text())
    scn["topology"] = str(tmp_path / "area.yaml")
    (tmp_path / "hour.yaml").write_text(yaml.safe_dump(scn, sort_keys=False))
    res = _cli("validate", tmp_path / "hour.yaml")
    assert res.exit_code == 0, res.output
    assert "warning: platform 3 is 50 m long, shorter than the train of service R3101 (150 m)" in res.output
    res = _cli("validate", REPO / "timetables/firenze_station_hour.yaml")
    assert res.exit_code == 0 and "warning" not in res.output


def test_gtfs_calendar_dates_are_days(tmp_path):
    """Found by the extended mutation sample: end_date 'abc' was accepted (it sorts after every date, so the
    service ran for ever). Every calendar row's start_date and end_date is now a day of the calendar."""
    p = _gtfs_scenario(tmp_path, '"2026-12-15"')
    cal = tmp_path / "feed/calendar.txt"
    cal.write_text(cal.read_text().replace("20260101,20261231\nWE", "20260101,abc\nWE"))
    res = _cli("validate", p)
    assert res.exit_code == 2 and "calendar.txt: row 2.end_date: must be a day of the calendar YYYYMMDD" in res.output
