"""The delays study on an external Dask cluster: a ``dask scheduler`` and a ``dask worker`` started as separate
processes on 127.0.0.1, the study run against them with ``--scheduler``; the distributions equal those of the
in-process run (the case results are bit for bit the same)."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from test_delays import _level

from railnet.studies.common import Runner
from railnet.studies.delays.study import delays_study

ROOT = Path(__file__).parents[2]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask() -> str:
    exe = Path(sys.executable).with_name("dask")
    return str(exe) if exe.is_file() else (shutil.which("dask") or "")


@pytest.mark.skipif(not _dask(), reason="the dask command (railnet[cluster]) is not installed")
def test_delays_study_on_an_external_scheduler_and_worker(tmp_path):
    pytest.importorskip("distributed")
    path = _level(tmp_path, delays={"entry": {"probability": 0.7, "mean_s": 90}, "dwell": {"probability": 0.5}})
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    procs = [subprocess.Popen([_dask(), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)]
    try:
        procs.append(subprocess.Popen([_dask(), "worker", addr, "--nworkers", "1", "--nthreads", "1",
                                       "--no-dashboard", "--local-directory", str(tmp_path / "dw")], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT,
                                      start_new_session=True))
        import distributed

        deadline = time.monotonic() + 120.0  # a fail-safe against a hang, not a timing assertion
        while True:
            try:
                with distributed.Client(addr, timeout="5s") as c:
                    if c.scheduler_info()["workers"]:
                        break
            except OSError:
                pass
            assert time.monotonic() < deadline, "the external Dask worker did not register"
            time.sleep(0.5)
        remote = delays_study(path, 3, 11, Runner(scheduler=addr, progress=False))
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    local = delays_study(path, 3, 11, Runner(progress=False))
    pd.testing.assert_frame_equal(remote.summary, local.summary, check_exact=True)
    pd.testing.assert_frame_equal(remote.drawn, local.drawn, check_exact=True)
