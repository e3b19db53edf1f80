"""On-disk result cache: one authenticated pickle per case key, written atomically (temp file + os.replace).

Pickle rather than JSON: a result comes back exactly as the case function returned it (floats bit for bit,
NaN, tuples, numpy arrays, DataFrames), so a cached result equals a freshly computed one and a resumed sweep is
indistinguishable from an uninterrupted one. Pickle executes code when loaded, so every file carries an
HMAC-SHA256 over the case key, the version of railnet's sources and the pickled bytes, with a secret key kept
outside the cache (:func:`secret_key`: ``<railnet cache dir>/sweep-cache.key``, created once per user and
machine, mode 0600). A file whose tag does not verify (planted, damaged, written by another version of railnet
or on another machine) is never unpickled: its case is computed again.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import pickle
import secrets
from pathlib import Path
from typing import Any

from railnet import _numba_cache
from railnet.io.writers import atomic_write

_MISSING = object()
_ABSENT = object()
MAGIC = b"railnet.sweep-cache/2\n"
KEY_FILE = "sweep-cache.key"
_TAG_BYTES = 32
_process_key: bytes | None = None


def secret_key() -> bytes:
    """The authentication key of this user's caches on this machine (32 random bytes in ``KEY_FILE`` under the
    railnet cache directory, created with mode 0600). Where that directory cannot be written, a key for this
    process only (results are then reused within the run, never across runs)."""
    global _process_key
    path = _numba_cache.cache_base() / KEY_FILE
    for _attempt in range(2):
        try:
            data = _read_private(path)
            if data is not None and len(data) == _TAG_BYTES:
                return data
            break  # damaged or readable by others: not trusted, not overwritten
        except FileNotFoundError:
            pass
        except OSError:
            break
        tmp = path.with_name(f"{KEY_FILE}.{os.getpid()}.tmp")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            with os.fdopen(fd, "wb") as f:
                f.write(secrets.token_bytes(_TAG_BYTES))
            os.link(tmp, path)  # atomic: a key is never seen half-written; another process's first key wins
        except FileExistsError:
            pass
        except OSError:
            break
        finally:
            tmp.unlink(missing_ok=True)
    if _process_key is None:
        _process_key = secrets.token_bytes(_TAG_BYTES)
    return _process_key


def _read_private(path: Path) -> bytes | None:
    """The bytes of ``path`` if this user owns it and no one else can read or write it, else None."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(f.fileno())
        if st.st_uid != os.getuid() or st.st_mode & 0o077:
            return None
        return f.read(_TAG_BYTES + 1)


def _tag(key: str, payload: bytes) -> bytes:
    msg = MAGIC + _numba_cache.source_version().encode() + b"\0" + key.encode() + b"\0" + payload
    return hmac.new(secret_key(), msg, hashlib.sha256).digest()


class ResultCache:
    """Results keyed by :func:`railnet.sweep.case_key`, under ``root/<key[:2]>/<key>.pkl``."""

    def __init__(self, root: str | Path):
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.pkl"

    def get(self, key: str, default: Any = _MISSING) -> Any:
        """The stored result, or ``default`` (raises KeyError if none given) when absent, unauthenticated or
        unreadable."""
        try:
            data = self.path(key).read_bytes()
        except OSError:
            data = b""
        head = len(MAGIC) + _TAG_BYTES
        if data.startswith(MAGIC) and len(data) > head:
            payload = data[head:]
            if hmac.compare_digest(data[len(MAGIC):head], _tag(key, payload)):
                try:
                    return pickle.loads(payload)
                except (EOFError, pickle.UnpicklingError, AttributeError, ImportError, TypeError):
                    pass  # authentic but refers to code that changed: recompute
        if default is _MISSING:
            raise KeyError(key)
        return default

    def __contains__(self, key: str) -> bool:
        return self.get(key, _ABSENT) is not _ABSENT

    def put(self, key: str, result: Any) -> None:
        payload = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
        data = MAGIC + _tag(key, payload) + payload
        atomic_write(self.path(key), lambda p: p.write_bytes(data))

    def keys(self) -> list[str]:
        """Keys of the stored results (files present; :meth:`get` still checks each)."""
        return sorted(p.stem for p in self.root.glob("??/*.pkl"))
