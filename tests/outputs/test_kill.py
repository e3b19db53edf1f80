"""Kill tests: `railnet run` stopped by SIGINT/SIGTERM/SIGKILL at random (seeded) moments never leaves a mix.

Afterwards the output directory holds either the earlier complete run or the new one (checked with
``check_run_dir``, which also completes a commit cut by SIGKILL), the user's own files untouched, and after
SIGINT/SIGTERM no staging directory or temporary file. A few moments run in CI; the sweep is marked slow.
"""

from __future__ import annotations

import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from conftest import LEVEL_LINE, SIMPLE_VEHICLE, timetable_run  # noqa: E402

from railnet.errors import InputError  # noqa: E402
from railnet.io.rundir import STAGING_PREFIX, RunFiles, check_run_dir  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
LINE = {**LEVEL_LINE, "electrical": {
    "contact_line_ohm_per_km": 0.05,
    "substations": [{"id": f"SSE{k}", "km": km, "voltage_v": 3700.0, "resistance_ohm": 0.09}
                    for k, km in enumerate((0.5, 15.0, 30.0, 45.0, 59.5))]}}
USER_FILE = "notes.txt"


def _cmd(scn: Path, out: Path, fmt: str) -> list[str]:
    return [sys.executable, "-c", "import sys; sys.argv[0] = 'railnet'; from cli import main; main()",
            "run", str(scn), "--out", str(out), "--format", fmt]


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    """The scenario, an earlier complete CSV run (template directory) and the duration of a whole run [s]."""
    d = tmp_path_factory.mktemp("kill")
    (d / "line.yaml").write_text(yaml.safe_dump(LINE))
    (d / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE))
    runs = [timetable_run("A1", stops=[{"station": "B", "dwell_s": 30}]),
            timetable_run("R1", track="2", origin="C", destination="A", depart_s=20.0)]
    scn = d / "scenario.yaml"
    scn.write_text(yaml.safe_dump({"name": "kill", "topology": "line.yaml", "dt_s": 0.5,
                                   "vehicles": {"v": {"file": "vehicle.yaml"}}, "runs": runs}))
    earlier = d / "earlier"
    earlier.mkdir()
    (earlier / USER_FILE).write_text("mine")
    t = time.perf_counter()
    p = subprocess.run(_cmd(scn, earlier, "csv"), cwd=ROOT, capture_output=True, text=True, timeout=600)
    duration = time.perf_counter() - t  # only to place the kill moments, never asserted
    assert p.returncode == 0, p.stderr
    return scn, earlier, check_run_dir(earlier), duration


def _entries(out: Path) -> set[str]:
    return {p.name for p in out.iterdir()} - {USER_FILE}


def _kill_and_check(setup, tmp_path, sig: signal.Signals, with_earlier: bool, frac: float) -> None:
    scn, template, earlier_run, duration = setup
    out = tmp_path / "out"
    if with_earlier:
        shutil.copytree(template, out)
    else:
        out.mkdir()
        (out / USER_FILE).write_text("mine")
    proc = subprocess.Popen(_cmd(scn, out, "parquet"), cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    time.sleep(frac * duration)
    if proc.poll() is None:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=600)
    rc = proc.returncode
    assert "Traceback" not in err, err
    if sig == signal.SIGKILL:
        assert rc in (0, -9), err
    else:
        # -sig: the signal came during interpreter start-up, before railnet installed its handlers (nothing
        # written yet: the checks below hold all the same)
        assert rc in (0, 128 + sig, -sig), (rc, err)
        if rc == 128 + sig:  # silent while starting up, else says what was kept
            assert err == "" or "interrupted" in err, (rc, err)
        left = [n for n in _entries(out) if n.startswith(STAGING_PREFIX) or n.endswith(".tmp")]
        assert not left, f"temporary files left after {sig.name}: {left}"
    assert (out / USER_FILE).read_text() == "mine"
    _assert_one_run(out, earlier_run if with_earlier else None, rc)
    if sig == signal.SIGKILL:  # the next run cleans what a killed run left
        p = subprocess.run(_cmd(scn, out, "parquet"), cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        rf = check_run_dir(out)
        assert _entries(out) == set(rf.files)


def _assert_one_run(out: Path, earlier: RunFiles | None, rc: int) -> None:
    try:
        rf = check_run_dir(out)
    except InputError:
        rf = None
    entries = {n for n in _entries(out) if not n.startswith(STAGING_PREFIX)}
    if rf is None:
        # no complete run: only possible when there was none before, and then no table may be there
        assert earlier is None, f"the earlier run was lost: {sorted(entries)}"
        assert not entries, f"files without a complete run: {sorted(entries)}"
        assert rc != 0
        return
    assert entries == set(rf.files), f"files of another run beside run {rf.run_id}: {sorted(entries)}"
    if earlier is not None and rf.run_id == earlier.run_id:
        assert rf.files.keys() == earlier.files.keys()
    else:
        assert all(n.endswith((".parquet", ".json", ".csv", ".png")) for n in rf.files)
        assert "trains.parquet" in rf.files
    if rc == 0:
        assert earlier is None or rf.run_id != earlier.run_id  # a finished run is the one in the directory


SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGKILL]
CI_CASES = [(s, w, random.Random(f"{s.name}{w}").uniform(0.3, 1.05)) for s in SIGNALS for w in (False, True)]
SLOW_CASES = [(s, w, f) for s in SIGNALS for w in (False, True)
              for f in random.Random(f"slow{s.name}{w}").sample([k / 20 for k in range(2, 24)], 6)]


@pytest.mark.parametrize(("sig", "with_earlier", "frac"), CI_CASES,
                         ids=[f"{s.name}-{'earlier' if w else 'empty'}-{f:.2f}" for s, w, f in CI_CASES])
def test_killed_run_leaves_one_run(setup, tmp_path, sig, with_earlier, frac):
    _kill_and_check(setup, tmp_path, sig, with_earlier, frac)


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "with_earlier", "frac"), SLOW_CASES,
                         ids=[f"{s.name}-{'earlier' if w else 'empty'}-{f:.2f}" for s, w, f in SLOW_CASES])
def test_killed_run_leaves_one_run_sweep(setup, tmp_path, sig, with_earlier, frac):
    _kill_and_check(setup, tmp_path, sig, with_earlier, frac)
