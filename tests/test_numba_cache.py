"""The compiled-kernel cache is keyed by every source file of railnet, so an edit of a function that a kernel of
another module inlines recompiles (numba alone checks only the kernel's own file)."""

from __future__ import annotations

import os
from pathlib import Path

from railnet import _numba_cache


def _tree(root: Path, forces: str) -> None:
    (root / "physics").mkdir(parents=True)
    (root / "physics" / "forces.py").write_text(forces)
    (root / "kernels.py").write_text("from physics.forces import f\n")


def test_digest_follows_every_source_file(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _tree(a, "def f(x):\n    return x\n")
    _tree(b, "def f(x):\n    return 2 * x\n")  # only the called module differs
    assert _numba_cache.sources_digest(a) != _numba_cache.sources_digest(b)
    assert _numba_cache.sources_digest(a) == _numba_cache.sources_digest(a)


def test_configure_respects_user_choice_and_sets_keyed_dir(tmp_path, monkeypatch):
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)  # restored after the test
    _tree(tmp_path / "src", "def f(x):\n    return x\n")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert _numba_cache.configure(tmp_path / "src") is None
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("RAILNET_CACHE_DIR", str(tmp_path / "cache"))
    target = _numba_cache.configure(tmp_path / "src")
    assert target == tmp_path / "cache" / "numba" / _numba_cache.sources_digest(tmp_path / "src")
    assert target.is_dir() and os.environ["NUMBA_CACHE_DIR"] == str(target)
    assert numba.config.CACHE_DIR == str(target)
