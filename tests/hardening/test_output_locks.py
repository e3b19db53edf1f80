"""One railnet process at a time writes an output directory, whatever the command (issue 20 item 4): studies,
optimisers and ``report`` take the lock ``railnet run`` takes (railnet.io.rundir.output_lock), and ``validate``
refuses what ``run`` refuses for size, station scenarios included."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from cli import app

REPO = Path(__file__).resolve().parents[2]
SCN = REPO / "timetables/single/etr1000_direttissima.yaml"

# every command that writes an output directory, with just enough arguments to parse (the lock comes first)
WRITERS = {
    "study feasibility": ["study", "feasibility", "--out", "{out}"],
    "study traffic": ["study", "traffic", "--out", "{out}"],
    "study signalling": ["study", "signalling", "--out", "{out}"],
    "study contingency": ["study", "contingency", str(SCN), "--out", "{out}"],
    "study delays": ["study", "delays", str(SCN), "--runs", "1", "--out", "{out}"],
    "study supply": ["study", "supply", str(SCN), "--out", "{out}"],
    "optimise storage": ["optimise", "storage", str(SCN), "--candidates", "SSE05", "--budget-eur", "1e6",
                         "--out", "{out}"],
    "optimise timetable": ["optimise", "timetable", str(SCN), "--out", "{out}"],
    "report": ["report", "{out}"],
    "run": ["run", str(SCN), "--out", "{out}", "--until", "5"],
}


def _cli(args: list[str], out: Path):
    return CliRunner().invoke(app, [a.replace("{out}", str(out)) for a in args])


@pytest.mark.parametrize("command", sorted(WRITERS))
def test_a_directory_being_written_is_refused(tmp_path, command):
    """While another process writes D (its staging directory locked), every writer exits 2 at once, naming it;
    D is left as it was."""
    from railnet.io.rundir import output_lock

    out = tmp_path / "D"
    with output_lock(out, "railnet study traffic"):
        before = sorted(p.name for p in out.iterdir())
        res = _cli(WRITERS[command], out)
        assert res.exit_code == 2, res.output
        assert f"another railnet run (pid {os.getpid()}, railnet study traffic) is writing into {out}" in res.output
        assert "Traceback" not in res.output
        assert sorted(p.name for p in out.iterdir()) == before
    assert list(out.iterdir()) == []  # the lock's staging directory went with it


def test_a_study_holds_the_lock_while_it_runs(tmp_path):
    """The decorated command runs holding the lock (a run into its directory meanwhile is refused), and releases
    it on return, on a refused input and on an exception."""
    from railnet.cliutil import writes_output_dir
    from railnet.errors import InputError
    from railnet.io.rundir import RunStaging

    seen = []
    demo = typer.Typer()

    @demo.command()
    @writes_output_dir("demo", param="out")
    def write(out: Path, fail: str = "") -> None:
        with pytest.raises(InputError, match=r"another railnet run \(pid \d+, railnet demo\)"):
            RunStaging(out).open()
        (out / "result.txt").write_text("x")
        seen.append(out)
        if fail == "exit":
            raise typer.Exit(2)
        if fail == "error":
            raise RuntimeError("boom")

    runner = CliRunner()
    for fail, code in (("", 0), ("exit", 2), ("error", 1)):
        res = runner.invoke(demo, [str(tmp_path / "D"), "--fail", fail])
        assert res.exit_code == code, res.output
        assert sorted(p.name for p in (tmp_path / "D").iterdir()) == ["result.txt"]  # no lock left behind
        RunStaging(tmp_path / "D").open().close()  # free again
    assert len(seen) == 3


def test_a_refused_study_leaves_no_directory(tmp_path):
    out = tmp_path / "a" / "b"
    res = _cli(["study", "feasibility", "--out", "{out}"], out)  # no --span: refused after the lock
    assert res.exit_code == 2 and "--span: required" in res.output, res.output
    assert not (tmp_path / "a").exists()
    res = _cli(["report", "{out}"], out)  # report does not create its directory
    assert res.exit_code == 2 and "not a directory" in res.output and not (tmp_path / "a").exists()


def test_bad_out_paths_for_a_study(tmp_path):
    (tmp_path / "f").write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    for out, why in ((tmp_path / "dangling", "is a symbolic link to"), (tmp_path / "f" / "sub", "is a file")):
        res = _cli(["study", "traffic", "--out", "{out}"], out)
        assert res.exit_code == 2 and f"--out: {out}" in res.output and why in res.output, res.output


def test_the_lock_is_held_across_processes(tmp_path):
    """A study in another process holds D: a run here is refused; once that process is killed, D is free."""
    out = tmp_path / "D"
    code = ("import sys, time; from pathlib import Path; from railnet.io.rundir import output_lock\n"
            "with output_lock(Path(sys.argv[1]), 'railnet study traffic'):\n"
            "    print('open', flush=True); time.sleep(60)\n")
    p = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE, text=True, cwd=REPO,
                         env={**os.environ, "PYTHONPATH": str(REPO)})
    try:
        assert p.stdout is not None and p.stdout.readline().strip() == "open"
        res = _cli(WRITERS["run"], out)
        assert res.exit_code == 2 and f"(pid {p.pid}, railnet study traffic)" in res.output, res.output
    finally:
        p.kill()
        p.wait()
    from railnet.io.rundir import RunStaging

    st = RunStaging(out).open()
    assert any("removed" in n for n in st.cleaned)
    st.close()


def test_validate_refuses_what_run_refuses_for_size(tmp_path):
    """Reported for line scenarios and fixed there; a station scenario's time, step and work bounds were only the
    engine's, so validate accepted a station hour at dt 0.01 s over a week (60,000,000 steps). Now both refuse it
    with the same message before any work."""
    import yaml

    data = yaml.safe_load((REPO / "timetables/firenze_station_hour.yaml").read_text())
    data.update(topology=str(REPO / "topologies/firenze_station.yaml"), dt_s=0.01, until_s=600000)
    p = tmp_path / "station.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    v = CliRunner().invoke(app, ["validate", str(p)])
    r = CliRunner().invoke(app, ["run", str(p), "--out", str(tmp_path / "out")])
    want = "dt_s: 0.01 s over 600000 s (until_s) is 6e+07 steps, more than the step bound of a run"
    assert v.exit_code == 2 and want in v.output, v.output
    assert r.exit_code == 2 and want in r.output, r.output
    assert not (tmp_path / "out").exists()
    data.update(dt_s=0.5, until_s=30600)  # as bundled: both accept (run only up to its size check here)
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    assert CliRunner().invoke(app, ["validate", str(p)]).exit_code == 0


def test_every_writing_command_is_listed():
    """Every study and optimise command (each writes --out) is in WRITERS, so a new one cannot skip the lock test."""
    import typer.main

    from cli import app as root

    group = typer.main.get_command(root)
    for sub in ("study", "optimise"):
        names = set(group.commands[sub].commands)
        missing = sorted(f"{sub} {n}" for n in names if f"{sub} {n}" not in WRITERS)
        assert not missing, missing
