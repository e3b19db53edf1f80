"""Run directories: one set per run, checked by run id and manifest; commits completed after a crash."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import pandas as pd
import pytest

from railnet.errors import InputError
from railnet.io import rundir
from railnet.io.rundir import (
    STAGING_PREFIX,
    Interrupted,
    RunStaging,
    check_run_dir,
    deferred_signals,
    install_signal_handlers,
)
from railnet.report.run_figures import draw
from railnet.results import Results

TRAINS = pd.DataFrame({"train_id": ["a", "a", "b"], "track": ["1", "1", "2"], "t_s": [1.0, 2.0, 1.0],
                       "position_m": [0.0, 10.0, 5.0], "speed_mps": [0.0, 1.0, 2.0], "tractive_force_n": 1.0,
                       "brake_electric_n": 0.0, "brake_pneumatic_n": 0.0})


def _write(out: Path, fmt: str, value: float = 0.0, plot: bool = False) -> Results:
    tr = TRAINS.assign(position_m=TRAINS["position_m"] + value)
    res = Results({"simulated_s": 2.0}, {"trains": tr}, energy=pd.DataFrame({"train_id": ["a"], "x_kwh": [value]}))
    res.write(out, fmt, plot=draw if plot else None)
    return res


def _railnet_files(out: Path) -> set[str]:
    return {p.name for p in out.iterdir() if not p.name.startswith("user")}


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_check_run_dir_lists_the_runs_files_and_refuses_a_mix(tmp_path, fmt):
    out = tmp_path / "out"
    res = _write(out, fmt)
    rf = check_run_dir(out)
    assert rf.run_id == res.summary["run_id"]
    assert set(rf.tables) == {"trains", "substations", "storage", "events"}
    assert rf.tables["trains"].name == f"trains.{fmt}"
    other = tmp_path / "other"
    _write(other, fmt, value=1.0)
    os.replace(other / f"trains.{fmt}", out / f"trains.{fmt}")  # a table of another run
    with pytest.raises(InputError) as e:
        check_run_dir(out)
    msg = str(e.value)
    assert f"trains.{fmt}" in msg and "mixes two runs" in msg


def test_check_run_dir_errors(tmp_path):
    with pytest.raises(InputError, match="not a directory"):
        check_run_dir(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="no summary.json"):
        check_run_dir(tmp_path / "empty")
    legacy = tmp_path / "empty"
    (legacy / "summary.json").write_text(json.dumps({"simulated_s": 1.0}))
    TRAINS.to_csv(legacy / "trains.csv", index=False)
    rf = check_run_dir(legacy)  # no run id (hand-written): tables by name, not verified
    assert rf.run_id is None and not rf.verified and rf.tables == {"trains": legacy / "trains.csv"}
    TRAINS.to_parquet(legacy / "trains.parquet")
    with pytest.raises(InputError, match="trains: both .parquet and .csv"):
        check_run_dir(legacy)
    (legacy / "summary.json").write_text(json.dumps({"simulated_s": 1.0, "run_id": 3, "files": {}}))
    with pytest.raises(InputError, match="run_id: must be the run id"):
        check_run_dir(legacy)
    out = tmp_path / "out"
    _write(out, "csv")
    (out / "events.csv").unlink()
    with pytest.raises(InputError, match="events.csv: missing"):
        check_run_dir(out)


def test_a_run_of_the_other_format_replaces_only_railnets_files(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "user_notes.txt").write_text("mine")
    _write(out, "csv", plot=True)
    assert (out / "speed_forces.png").is_file()
    _write(out, "parquet", plot=False)
    names = _railnet_files(out)
    assert names == {"summary.json", "energy.csv", "trains.parquet", "substations.parquet", "storage.parquet",
                     "events.parquet"}  # the CSV tables and the old plot went, they were the previous run's
    assert (out / "user_notes.txt").read_text() == "mine"
    # a file railnet did not write (not in the previous manifest, or changed since) is never removed
    (out / "trains.csv").write_text("train_id\nmine\n")
    summary = json.loads((out / "summary.json").read_text())
    _write(out, "csv")
    summary2 = json.loads((out / "summary.json").read_text())
    assert summary2["run_id"] != summary["run_id"]
    assert (out / "trains.csv").read_text() != "train_id\nmine\n"  # replaced by the new run's table (its name)
    (out / "trains.parquet").write_bytes(b"not parquet")  # not railnet's any more
    _write(out, "csv")
    assert (out / "trains.parquet").read_bytes() == b"not parquet"
    check_run_dir(out)


class _Crash(BaseException):
    pass


@pytest.mark.parametrize("crash_at", range(10))
def test_a_commit_stopped_at_any_move_is_completed_later(tmp_path, monkeypatch, crash_at):
    """Simulates SIGKILL inside the commit: after os.replace call ``crash_at`` the process 'dies'."""
    out = tmp_path / "out"
    old = _write(out, "csv", plot=True).summary["run_id"]
    calls = {"n": 0}
    real_replace = os.replace

    def replace(a, b):
        if calls["n"] == crash_at:
            raise _Crash
        calls["n"] += 1
        real_replace(a, b)

    st = RunStaging(out).open()
    res = Results({"simulated_s": 1.0}, {"trains": TRAINS}, energy=pd.DataFrame({"x": [1.0]}))
    monkeypatch.setattr(rundir.os, "replace", replace)
    try:
        res.write(out, "parquet", plot=False, staging=st)
        finished = True
    except _Crash:
        finished = False
        st._release()  # the lock goes with the dead process; nothing else is cleaned
    monkeypatch.setattr(rundir.os, "replace", real_replace)
    rf = check_run_dir(out)
    # os.replace calls: 0 energy.csv, 1 summary.json and 2 .commit into staging; 3-7 the tables and energy.csv
    # into the directory, 8 summary.json; from 3 on the commit plan stands and is completed
    decided = crash_at >= 3
    assert rf.run_id == (st.run_id if decided or finished else old)
    assert not list(out.glob(STAGING_PREFIX + "*")) or not decided
    if rf.run_id == st.run_id:
        assert _railnet_files(out) == set(rf.files)  # no table of the earlier run left beside the new one
    # the next run cleans whatever is left and writes a complete set
    _write(out, "csv")
    assert not list(out.glob(STAGING_PREFIX + "*"))
    check_run_dir(out)


def test_stale_staging_of_a_dead_run_is_removed_but_not_a_live_one(tmp_path):
    out = tmp_path / "out"
    live = RunStaging(out).open()
    dead = out / f"{STAGING_PREFIX}deadbeef"
    dead.mkdir()
    (dead / "trains.parquet").write_bytes(b"partial")
    second = RunStaging(out)
    with pytest.raises(InputError, match="another railnet run .pid "):  # issue 20: one live run per directory
        second.open()
    assert not dead.exists() and live.path.is_dir()
    live.close()
    (dead := out / f"{STAGING_PREFIX}deadbeef").mkdir()
    st = RunStaging(out).open()
    assert any("deadbeef" in n for n in st.cleaned)
    st.close()
    assert not list(out.iterdir())


def test_signals_are_deferred_during_a_commit():
    install_signal_handlers()
    try:
        with pytest.raises(Interrupted) as e:
            with deferred_signals():
                os.kill(os.getpid(), signal.SIGTERM)
                done = True
        assert done and e.value.exit_code == 143
        again = type(e.value)(*e.value.args)  # simpy re-raises a process's exception this way
        assert again.exit_code == 143 and str(again) == "SIGTERM"
        with pytest.raises(Interrupted) as e:
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                pass
        assert e.value.exit_code == 130
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
