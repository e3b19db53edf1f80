"""Atomic writers: each file goes to a temporary name in the target directory, then os.replace.

Files get the mode a plain ``open`` would give them (0666 less the umask), not mkstemp's 0600.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp_path)`` and move the result to ``path``; no partial file is ever left at ``path``.

    SIGINT/SIGTERM are held while ``write`` runs and raised once it returns (before the move): a C extension
    writing the file calls back into Python (matplotlib's Agg renderer), and the interrupt raised in such a
    callback came out as an unrelated error ("ValueError: Invalid bounding box") and a traceback."""
    from railnet.io.signals import deferred_signals

    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        with deferred_signals():
            write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~current_umask())
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def current_umask() -> int:
    """The process umask (read without changing it where /proc tells it)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_json(path: Path, data: Any) -> None:
    atomic_write(path, lambda p: p.write_text(json.dumps(data, indent=2, allow_nan=False, default=_default) + "\n"))


def _default(obj: Any) -> Any:
    if hasattr(obj, "item"):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_table(path_stem: Path, df: pd.DataFrame, fmt: str) -> Path:
    """Write ``df`` as ``<stem>.parquet`` or ``<stem>.csv`` atomically; returns the path."""
    if fmt == "parquet":
        path = path_stem.with_suffix(".parquet")
        atomic_write(path, lambda p: df.to_parquet(p, index=False))
    elif fmt == "csv":
        path = path_stem.with_suffix(".csv")
        atomic_write(path, lambda p: df.to_csv(p, index=False))
    else:
        raise ValueError(f"unknown format {fmt!r}, expected parquet or csv")
    return path
