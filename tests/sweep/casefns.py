"""Case functions for the sweep tests: pure in their parameters and files, each call appends to a counter file."""

from __future__ import annotations

import hashlib
import time
from pathlib import Path
from typing import Any

import numpy as np

from railnet.sweep import case_function


def _count(case: Any) -> None:
    with open(case["counter"], "a") as f:
        f.write(f"{case['x']}\n")


@case_function(version="1")
def work(case: dict[str, Any]) -> dict[str, Any]:
    """A few seeded random numbers, the parameter's sine and the digest of the files the case reads."""
    _count(case)
    if case.get("sleep_s"):
        time.sleep(case["sleep_s"])
    if case.get("fail"):
        raise ValueError("asked to fail")
    rng = np.random.default_rng(case["seed"])
    text = b"".join(Path(f).read_bytes() for f in case.get("files", []))
    return {"x": case["x"], "sine": float(np.sin(case["x"])), "draws": rng.normal(size=3).tolist(),
            "files_sha": hashlib.sha256(text).hexdigest(), "nan": float("nan") if case["x"] < 0 else 0.0}


def counted(counter: Path) -> list[str]:
    """Lines of a counter file: one per computation."""
    return counter.read_text().split() if counter.exists() else []
