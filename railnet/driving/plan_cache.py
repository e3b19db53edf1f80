"""Section plans memoised by content: each distinct section is planned once per run, and once per version of
railnet on a machine.

A plan (coasting point, cruise cap, the tabulated variants used for retiming) is a pure function of the section
(its route: track, direction, ends, speed profile, braking targets), the running-time target, the vehicle as the
driving style compiles it, the line, the time step, the curve-resistance formula and the code. The key is a
SHA-256 over all of them in a canonical form (floats exact, arrays with dtype and shape), so two sections share a
plan only if planning them would give the same result; nothing is bucketed or rounded. Plans on disk live under
``<railnet cache dir>/plans/<source digest>/`` (see :mod:`railnet._numba_cache`) as plain arrays: an edit of any
source file starts a fresh directory. ``RAILNET_PLAN_CACHE=0`` keeps plans in memory only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import platform
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pydantic

from railnet import _numba_cache
from railnet.io.writers import atomic_write

T = TypeVar("T")
KEY_SCHEMA = "railnet.plans/1"  # bump if the key layout below changes


def _feed(h: Any, obj: Any) -> None:
    """Feed a canonical, type-tagged encoding of ``obj`` into hash ``h``; unknown types are refused."""
    if obj is None or isinstance(obj, bool):
        h.update(f"<{obj!r}>".encode())
    elif isinstance(obj, int | np.integer):
        h.update(f"i{int(obj)};".encode())
    elif isinstance(obj, float | np.floating):
        x = float(obj)
        h.update(f"f{x.hex() if math.isfinite(x) else repr(x)};".encode())
    elif isinstance(obj, str):
        b = obj.encode()
        h.update(f"s{len(b)}:".encode() + b)
    elif isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(f"a{a.dtype.str}{a.shape}:".encode() + a.tobytes())
    elif isinstance(obj, pydantic.BaseModel):
        b = obj.model_dump_json().encode()
        h.update(f"m{type(obj).__qualname__}{len(b)}:".encode() + b)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(f"d{type(obj).__qualname__}(".encode())
        for f in dataclasses.fields(obj):
            h.update(f.name.encode() + b"=")
            _feed(h, getattr(obj, f.name))
        h.update(b")")
    elif isinstance(obj, list | tuple):
        h.update(f"l{len(obj)}[".encode())
        for x in obj:
            _feed(h, x)
        h.update(b"]")
    elif isinstance(obj, dict):
        h.update(f"m{len(obj)}{{".encode())
        for k in sorted(obj, key=str):
            _feed(h, str(k))
            _feed(h, obj[k])
        h.update(b"}")
    else:
        raise TypeError(f"cannot key a plan on a {type(obj).__name__}")


def content_digest(*parts: Any) -> str:
    """SHA-256 (hex) of ``parts`` in a canonical form: equal digests mean equal content, bit for bit."""
    h = hashlib.sha256(KEY_SCHEMA.encode())
    _feed(h, list(parts))
    return h.hexdigest()


def environment() -> tuple[str, ...]:
    """What besides railnet's own sources can change a plan's floats: Python, numpy and numba versions, and the
    machine (architecture and the CPU numba compiles for: a plan from another machine is planned again)."""
    import llvmlite.binding
    import numba

    return (_numba_cache.source_version(), platform.python_version(), np.__version__, numba.__version__,
            platform.machine(), llvmlite.binding.get_host_cpu_name())


def plans_dir() -> Path | None:
    """Where plans are kept on disk for this version of the code (None: in memory only)."""
    if os.environ.get("RAILNET_PLAN_CACHE", "1").strip().lower() in ("0", "off", "false", "no"):
        return None
    return _numba_cache.cache_base() / "plans" / _numba_cache.source_version()


Arrays = dict[str, np.ndarray]


class PlanCache:
    """Plans by content key: in memory for the process, and on disk if a directory is given, as one ``.npz`` of
    plain arrays each (no pickle: reading a cache file executes nothing), written atomically. A plan goes to disk
    through ``encode`` (plan -> named arrays) and comes back through ``decode``; an unreadable or foreign file is
    planned again. Counts look-ups answered from memory, from disk and by planning (``made``)."""

    def __init__(self, directory: Path | None = None):
        self.memory: dict[str, Any] = {}
        self.directory = directory
        self.hits_memory = self.hits_disk = self.made = 0

    def path(self, key: str) -> Path:
        assert self.directory is not None
        return self.directory / key[:2] / f"{key}.npz"

    def _read(self, key: str) -> Arrays | None:
        if self.directory is None:
            return None
        try:
            with np.load(self.path(key), allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile):
            return None  # absent, partial or not ours: plan again
        return arrays if str(arrays.pop("_key", "")) == key else None

    def _write(self, key: str, arrays: Arrays) -> None:
        if self.directory is None:
            return
        data = {"_key": np.array(key), **arrays}

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as f:
                np.savez(f, **data)
        try:
            atomic_write(self.path(key), write)
        except OSError:  # a read-only or full cache directory: plan again next time
            pass

    def get(self, key: str, make: Callable[[], T], encode: Callable[[T], Arrays],
            decode: Callable[[Arrays], T]) -> T:
        """The plan stored under ``key``, or ``make()`` stored under it."""
        if key in self.memory:
            self.hits_memory += 1
            return self.memory[key]
        arrays = self._read(key)
        value: T | None = None
        if arrays is not None:
            try:
                value = decode(arrays)
                self.hits_disk += 1
            except (KeyError, ValueError, IndexError):
                value = None
        if value is None:
            value = make()
            self.made += 1
            self._write(key, encode(value))
        self.memory[key] = value
        return value
