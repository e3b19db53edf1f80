"""Runs with storage devices, the limiter filter and a rail-potential model give the results pinned before they
moved into the compiled loop (tests/engine/storage_pinning.py; 1e-9 relative on every number)."""

from __future__ import annotations

import json
import math

import pytest
import storage_pinning as P

FIX = json.loads(P.FIXTURE.read_text())
REL = 1e-9


def _close(got, ref, path: str = "") -> list[str]:
    bad: list[str] = []
    if isinstance(ref, dict):
        if set(got) != set(ref):
            return [f"{path}: keys {sorted(set(got) ^ set(ref))}"]
        for k in ref:
            bad += _close(got[k], ref[k], f"{path}/{k}")
    elif isinstance(ref, list):
        if len(got) != len(ref):
            return [f"{path}: {len(got)} items, pinned {len(ref)}"]
        for i, (a, b) in enumerate(zip(got, ref, strict=True)):
            bad += _close(a, b, f"{path}[{i}]")
    elif isinstance(ref, float) and isinstance(got, float):
        if not math.isclose(got, ref, rel_tol=REL, abs_tol=1e-9):
            bad.append(f"{path}: {got!r}, pinned {ref!r}")
    elif got != ref:
        bad.append(f"{path}: {got!r}, pinned {ref!r}")
    return bad


def test_fixture_covers_every_case(tmp_path):
    assert set(P.cases(tmp_path)) == set(FIX)


@pytest.mark.parametrize("name", sorted(FIX))
def test_same_as_pinned(tmp_path, name):
    path, kw = P.cases(tmp_path)[name]
    bad = _close(P.collect(path, kw), FIX[name])
    assert not bad, "\n".join(bad[:20])
