"""Issue 20, item 7: a cache file planted in OUT/cache never runs its code; a cache written with another key (another
user or machine) or by another version of railnet is computed again."""

from __future__ import annotations

import os
import pickle
import stat

import numpy as np
import pytest

from railnet import _numba_cache
from railnet.sweep import cache as cache_mod
from railnet.sweep import run_cases
from railnet.sweep.cache import ResultCache


@pytest.fixture(autouse=True)
def _own_cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("RAILNET_CACHE_DIR", str(tmp_path / "railnet-cache"))


class _Boom:
    def __reduce__(self):
        return (os.system, ("touch PLANTED_RAN",))


def _square(case):
    return {"x": case["x"] ** 2, "a": np.arange(3.0)}


def test_planted_pickle_is_not_loaded(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out" / "cache"
    first = run_cases(_square, [{"x": 2}], workers=1, cache_dir=out, progress=False)
    (path,) = list(out.rglob("*.pkl"))
    # the old format: a bare pickle; and the new header with a forged tag
    for planted in (pickle.dumps({"key": path.stem, "result": _Boom()}),
                    cache_mod.MAGIC + b"\0" * 32 + pickle.dumps(_Boom())):
        path.write_bytes(planted)
        again = run_cases(_square, [{"x": 2}], workers=1, cache_dir=out, progress=False)
        assert not (tmp_path / "PLANTED_RAN").exists()
        assert again[0]["x"] == first[0]["x"] == 4
        assert path.read_bytes().startswith(cache_mod.MAGIC)  # recomputed and stored again, authenticated


def test_other_key_or_version_is_recomputed(tmp_path, monkeypatch):
    c = ResultCache(tmp_path / "c")
    c.put("ab" * 32, {"v": 1.5})
    assert c.get("ab" * 32) == {"v": 1.5}
    monkeypatch.setattr(_numba_cache, "source_version", lambda: "another-version")
    assert "ab" * 32 not in c
    monkeypatch.undo()
    monkeypatch.setenv("RAILNET_CACHE_DIR", str(tmp_path / "another-machine"))
    assert "ab" * 32 not in c


def test_key_file_is_private(tmp_path):
    key = cache_mod.secret_key()
    path = _numba_cache.cache_base() / cache_mod.KEY_FILE
    assert path.read_bytes() == key and len(key) == 32
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    path.chmod(0o644)  # readable by others: not trusted (a key others can read authenticates nothing)
    assert cache_mod.secret_key() != key


def test_plan_cache_never_unpickles(tmp_path, monkeypatch):
    """A plan file holding an object array (a pickle inside the .npz) is planned again, its code never run."""
    from railnet.driving.plan_cache import PlanCache, environment

    monkeypatch.chdir(tmp_path)
    pc = PlanCache(tmp_path / "plans")
    key = "cd" * 32
    pc.path(key).parent.mkdir(parents=True)
    with open(pc.path(key), "wb") as f:
        np.savez(f, _key=np.array(key), x=np.array([_Boom()], dtype=object))
    made = pc.get(key, lambda: np.arange(2.0), lambda a: {"x": a}, lambda d: d["x"])
    assert not (tmp_path / "PLANTED_RAN").exists() and pc.made == 1
    assert made.tolist() == [0.0, 1.0]
    assert PlanCache(tmp_path / "plans").get(key, lambda: None, lambda a: {"x": a}, lambda d: d["x"]).tolist() == [0, 1]
    assert environment()[-2:][0]  # the machine is part of every plan's key
