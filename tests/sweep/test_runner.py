"""run_cases: the same results in-process, on a process pool and on a Dask LocalCluster; caching and resumption."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from railnet.errors import InputError
from railnet.sweep import Case, CaseFailed, ResultCache, SweepError, run_cases
from sweep.casefns import counted, work


def _cases(tmp_path: Path, n: int = 6, **extra):
    counter = tmp_path / "counter.txt"
    return [{"x": float(i) - 1.0, "seed": 100 + i, "counter": str(counter), **extra} for i in range(n)], counter


def _same(a, b) -> bool:
    """Equal results, NaN equal to NaN."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b and type(a) is type(b)


def _direct(cases):
    return [work(c) for c in cases]


def test_pool_equals_in_process(tmp_path: Path):
    cases, counter = _cases(tmp_path)
    expected = _direct(cases)
    assert _same(run_cases(work, cases, workers=1, progress=False), expected)
    assert _same(run_cases(work, cases, workers=2, progress=False), expected)
    assert len(counted(counter)) == 3 * len(cases)  # nothing cached without cache_dir


def test_cache_resumes_and_duplicates_run_once(tmp_path: Path):
    cases, counter = _cases(tmp_path, n=4)
    cases = cases + [dict(cases[1])]  # a duplicate case
    first = run_cases(work, cases, workers=1, cache_dir=tmp_path / "cache", progress=False)
    assert len(counted(counter)) == 4
    assert first[4] == first[1]
    assert len(ResultCache(tmp_path / "cache").keys()) == 4
    again = run_cases(work, cases, workers=2, cache_dir=tmp_path / "cache", progress=False)
    assert len(counted(counter)) == 4 and _same(again, first)
    cases[2]["x"] = 7.5  # a changed parameter: that case only
    third = run_cases(work, cases, workers=1, cache_dir=tmp_path / "cache", progress=False)
    assert counted(counter)[4:] == ["7.5"] and third[2]["x"] == 7.5 and _same(third[3], first[3])


def test_changed_file_recomputes_exactly_the_cases_reading_it(tmp_path: Path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text("line: a\n")
    b.write_text("line: b\n")
    cases, counter = _cases(tmp_path, n=6)
    for i, c in enumerate(cases):
        c["files"] = [str(a)] if i % 3 == 0 else [str(a), str(b)] if i % 3 == 1 else []
    cache = tmp_path / "cache"
    first = run_cases(work, cases, workers=2, cache_dir=cache, progress=False)
    assert len(counted(counter)) == 6
    b.write_text("line: b changed\n")
    second = run_cases(work, cases, workers=2, cache_dir=cache, progress=False)
    recomputed = sorted(counted(counter)[6:])
    assert recomputed == sorted(str(cases[i]["x"]) for i in (1, 4))
    assert all(_same(second[i], first[i]) for i in (0, 2, 3, 5))
    assert second[1]["files_sha"] != first[1]["files_sha"]


def test_failing_case_is_named_and_earlier_results_kept(tmp_path: Path):
    cases, counter = _cases(tmp_path, n=4)
    cases[2]["fail"] = True
    with pytest.raises(CaseFailed, match=r"case 2 \(x=1.0, .*fail=True\) failed: ValueError: asked to fail"):
        run_cases(work, cases, workers=1, cache_dir=tmp_path / "cache", progress=False)
    assert len(ResultCache(tmp_path / "cache").keys()) == 2
    with pytest.raises(CaseFailed, match="case 2"):
        run_cases(work, cases, workers=2, progress=False)


def test_bad_options():
    with pytest.raises(SweepError, match="not both"):
        run_cases(work, [], scheduler="tcp://127.0.0.1:1", dask_local=True)
    with pytest.raises(SweepError, match="at least 1"):
        run_cases(work, [], workers=0)
    with pytest.raises(InputError, match=r"^sweep case: cases\[1\]\.params\.x: parameter must be finite, got nan$"):
        run_cases(work, [{"x": 1.0}, {"x": float("nan")}])


def test_missing_dask_gives_install_hint(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    cases, _ = _cases(tmp_path, n=1)
    with pytest.raises(SweepError, match=r"pip install 'railnet\[cluster\]'"):
        run_cases(work, cases, dask_local=True, progress=False)


def test_dask_local_cluster_equals_pool(tmp_path: Path):
    distributed = pytest.importorskip("distributed", reason="dask.distributed not installed (pip install "
                                                            "'railnet[cluster]')")
    cases, counter = _cases(tmp_path, n=6)
    pool = run_cases(work, cases, workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
                                  host="127.0.0.1", protocol="tcp") as cluster:  # real TCP on loopback
        on_dask = run_cases(work, cases, scheduler=cluster.scheduler_address, cache_dir=tmp_path / "cache",
                            progress=False)
    assert _same(on_dask, pool)
    assert len(counted(counter)) == 12


def test_dask_local_starts_worker_processes_and_resumes(tmp_path: Path):
    pytest.importorskip("distributed", reason="dask.distributed not installed (pip install 'railnet[cluster]')")
    cases, counter = _cases(tmp_path, n=3)
    cache = tmp_path / "cache"
    first = run_cases(work, cases[:2], workers=1, cache_dir=cache, progress=False)
    local = run_cases(work, cases, dask_local=True, workers=1, cache_dir=cache, progress=False)
    assert _same(local[:2], first) and _same(local[2], work(cases[2]))
    assert counted(counter) == ["-1.0", "0.0", "1.0", "1.0"]  # the third computed once on dask, once here


def test_case_objects_and_quiet_progress(tmp_path: Path, capsys: pytest.CaptureFixture):
    cases, _ = _cases(tmp_path, n=3)
    typed = [Case({k: v for k, v in c.items()}, ()) for c in cases]
    assert _same(run_cases(work, typed, workers=2, cache_dir=tmp_path / "c"), _direct(cases))
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""  # progress=True but not a terminal: nothing printed
