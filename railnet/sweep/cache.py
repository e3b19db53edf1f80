"""On-disk result cache: one pickle per case key, written atomically (temp file + os.replace).

Pickle rather than JSON: a result comes back exactly as the case function returned it (floats bit for bit,
NaN, tuples, numpy arrays, DataFrames), so a cached result equals a freshly computed one and a resumed sweep is
indistinguishable from an uninterrupted one. Pickle executes code when loaded: read only cache directories you
(or your sweeps) wrote.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

from railnet.io.writers import atomic_write

_MISSING = object()
_ABSENT = object()


class ResultCache:
    """Results keyed by :func:`railnet.sweep.case_key`, under ``root/<key[:2]>/<key>.pkl``."""

    def __init__(self, root: str | Path):
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.pkl"

    def get(self, key: str, default: Any = _MISSING) -> Any:
        """The stored result, or ``default`` (raises KeyError if none given) when absent or unreadable."""
        p = self.path(key)
        try:
            with open(p, "rb") as f:
                record = pickle.load(f)
            if record.get("key") == key:
                return record["result"]
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError, KeyError, TypeError):
            pass  # absent, or written by another version of the code: recompute
        if default is _MISSING:
            raise KeyError(key)
        return default

    def __contains__(self, key: str) -> bool:
        return self.get(key, _ABSENT) is not _ABSENT

    def put(self, key: str, result: Any) -> None:
        data = pickle.dumps({"key": key, "result": result}, protocol=pickle.HIGHEST_PROTOCOL)
        atomic_write(self.path(key), lambda p: p.write_bytes(data))

    def keys(self) -> list[str]:
        """Keys of the stored results (finished cases)."""
        return sorted(p.stem for p in self.root.glob("??/*.pkl"))
