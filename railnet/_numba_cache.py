"""Where numba keeps railnet's compiled kernels: one directory per version of railnet's sources.

numba's own cache checks the modification time of the file that holds a kernel, but not of the files holding the
functions it calls and inlines (a kernel in ``engine/kernels.py`` calling ``physics/forces.py``): after an upgrade or
an edit of such a function it would load stale machine code. Keying the cache directory by a hash of every source
file of the package makes any change recompile. Set ``RAILNET_CACHE_DIR`` to choose the parent directory
(default ``$XDG_CACHE_HOME/railnet`` or ``~/.cache/railnet``); a ``NUMBA_CACHE_DIR`` set by the user is respected.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
from pathlib import Path


def sources_digest(root: Path) -> str:
    """SHA-256 (16 hex digits) over the relative paths and bytes of every ``.py`` file under ``root``."""
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def cache_base() -> Path:
    """railnet's cache directory: ``RAILNET_CACHE_DIR``, else ``$XDG_CACHE_HOME/railnet`` or ``~/.cache/railnet``."""
    return Path(os.environ.get("RAILNET_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "railnet"))


@functools.lru_cache(maxsize=1)
def source_version() -> str:
    """:func:`sources_digest` of the installed railnet package (computed once per process)."""
    return sources_digest(Path(__file__).parent)


_COLD: list[bool] = [False]


def cold() -> bool:
    """True when this process found no compiled kernel for these sources: the first run of this railnet version on
    this machine (or under this cache directory) compiles them."""
    return _COLD[0]


def configure(root: Path) -> Path | None:
    """Point numba's cache at a directory keyed by the sources under ``root``; the directory, or None when the
    user chose one (``NUMBA_CACHE_DIR``) or none can be created (numba then caches beside the sources)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    target = cache_base() / "numba" / sources_digest(root)
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    _COLD[0] = not any(target.rglob("*.nbi"))
    numba = sys.modules.get("numba")
    if numba is not None:  # imported before railnet: its configuration was read already
        numba.config.CACHE_DIR = str(target)
    return target
