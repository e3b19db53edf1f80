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
