"""A sweep killed half-way (SIGKILL to its process group) and restarted computes only the missing cases."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from railnet.sweep import ResultCache, run_cases
from sweep.casefns import counted, work

HERE = Path(__file__).resolve().parent
N_CASES, KILL_AFTER = 8, 3


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=pytest.mark.slow)])  # 2: ~10 s, two imports
def test_killed_sweep_resumes_computing_only_missing_cases(tmp_path: Path, workers: int):
    cache, counter = tmp_path / "cache", tmp_path / "counter.txt"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE.parent), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, str(HERE / "resume_script.py"), str(cache), str(counter),
                             str(N_CASES), str(workers)], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    store = ResultCache(cache)
    deadline = time.monotonic() + 120.0  # a fail-safe against a hang, not a timing assertion
    try:
        while len(store.keys()) < KILL_AFTER:
            assert proc.poll() is None, f"sweep ended before it was killed: {proc.stderr.read().decode()[-2000:]}"
            assert time.monotonic() < deadline, "sweep made no progress"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    cached = len(store.keys())
    assert KILL_AFTER <= cached < N_CASES, "the kill must land half-way for this test to mean anything"
    before = len(counted(counter))

    cases = [{"x": float(i), "seed": i, "counter": str(counter), "sleep_s": 0.2} for i in range(N_CASES)]
    results = run_cases(work, cases, workers=workers, cache_dir=cache, progress=False)
    assert len(counted(counter)) - before == N_CASES - cached
    expected = [work({**c, "counter": str(tmp_path / "other.txt"), "sleep_s": 0}) for c in cases]
    assert results == expected
    assert len(store.keys()) == N_CASES
