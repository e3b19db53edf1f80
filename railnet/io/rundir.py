"""Output directories that never mix two runs.

A run writes its files into a staging directory ``DIR/.railnet-staging-<run id>`` (same filesystem as DIR) and
moves them in as one set:

1. every file is complete in the staging directory, then ``summary.json`` is written there with the run id and a
   manifest of the set (``files``: name -> bytes, plus sha256 for files that are not Parquet; a Parquet file
   carries the run id in its schema metadata instead);
2. the commit plan (files to move, files of the previous run to remove) is written to ``.commit`` in the staging
   directory: from here on the new run is decided;
3. under a lock on DIR: the old ``summary.json`` is removed first, then the previous run's files that the new run
   does not write (e.g. ``trains.csv`` when writing Parquet; only files listed in the previous run's manifest and
   matching it), then the new files are moved in with ``os.replace``, ``summary.json`` last, and the staging
   directory is removed.

A staging directory is locked (``flock``) by the process writing it. One left by a killed process is cleaned by
the next run into DIR: removed if it was not committed, committed (step 3 completed) if it was;
:func:`check_run_dir` completes such a commit too before checking. SIGINT/SIGTERM are deferred during step 3, so
only SIGKILL can stop a run between steps 2 and 3. Files railnet did not write are never touched.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import os
import shutil
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from railnet.errors import InputError
from railnet.io.signals import Interrupted, deferred_signals, install_signal_handlers  # noqa: F401 - re-exported
from railnet.io.tables import DEFAULT_CHUNK_ROWS, TableStore, parquet_run_id
from railnet.io.writers import write_json

STAGING_PREFIX = ".railnet-staging-"
COMMIT_FILE = ".commit"
OWNER_FILE = ".owner"  # in a staging directory: "pid N" of the process writing it
SUMMARY = "summary.json"
REPORT_MANIFEST = ".railnet-report.json"  # the files `railnet report` wrote for the run in the directory


# -- locks and manifests -----------------------------------------------------------------------------
def _lock(path: Path, blocking: bool = True) -> int | None:
    """An exclusive ``flock`` on directory ``path``: its fd, or None when another process holds it."""
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
    except OSError as exc:
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
            return None
        raise
    return fd


def _unlock(fd: int | None) -> None:
    if fd is not None:
        os.close(fd)  # closing the descriptor releases the flock


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _manifest_entry(path: Path, run_id: str) -> dict[str, Any]:
    entry: dict[str, Any] = {"bytes": path.stat().st_size}
    if path.suffix == ".parquet":
        if parquet_run_id(path) != run_id:
            raise ValueError(f"{path}: Parquet file without this run's id")
    else:
        entry["sha256"] = _sha256(path)
    return entry


def _mismatch(path: Path, entry: Any, run_id: str) -> str | None:
    """Why ``path`` is not the file ``entry`` of run ``run_id`` (None when it is)."""
    if not path.is_file():
        return "missing"
    if not isinstance(entry, dict) or path.stat().st_size != entry.get("bytes"):
        return "size differs from the run's manifest"
    if path.suffix == ".parquet":
        try:
            rid = parquet_run_id(path)
        except Exception:  # noqa: BLE001 - any unreadable footer means "not this run's file"
            return "not a readable Parquet file"
        return None if rid == run_id else f"written by another run (run id {rid})"
    return None if _sha256(path) == entry.get("sha256") else "content differs from the run's manifest"


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _read_summary(target: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((target / SUMMARY).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _obsolete(target: Path, new_names: list[str]) -> list[str]:
    """Files of the previous railnet run in ``target`` (listed in its manifest and matching it) not in the new set."""
    old = _read_summary(target)
    out = [n for n in _report_files(target) if n not in new_names]
    if not old or not isinstance(old.get("run_id"), str) or not isinstance(old.get("files"), dict):
        return out
    for name, entry in old["files"].items():
        if name in new_names or name == SUMMARY or Path(name).name != name:
            continue
        if _mismatch(target / name, entry, old["run_id"]) is None:
            out.append(name)
    return out


def _report_files(target: Path) -> list[str]:
    """The files of the report in ``target`` (listed in its manifest and matching it, manifest included)."""
    try:
        rep = json.loads((target / REPORT_MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    files = rep.get("files") if isinstance(rep, dict) else None
    if not isinstance(files, dict):
        return [REPORT_MANIFEST]
    out = [n for n, e in files.items() if isinstance(n, str) and Path(n).name == n and n != SUMMARY
           and (target / n).is_file() and _mismatch(target / n, e, "") is None]
    return [*out, REPORT_MANIFEST]


def record_report(run_dir: Path, run_id: Any, written: list[Path]) -> None:
    """After a report of the run in ``run_dir``: remove the files of an earlier report that this one did not
    write again (a train no longer in the run, storage figures of a run without storage), then list this
    report's files in ``REPORT_MANIFEST`` so that the next run into the directory removes them with the run
    they describe (a report never stays beside another run's tables)."""
    names = {p.name for p in written}
    for name in _report_files(run_dir):
        if name not in names and name != REPORT_MANIFEST:
            (run_dir / name).unlink(missing_ok=True)
    here = Path(run_dir).resolve()
    files = {p.name: {"bytes": p.stat().st_size, "sha256": _sha256(p)} for p in written
             if Path(p).resolve().parent == here}
    write_json(run_dir / REPORT_MANIFEST, {"run_id": run_id if isinstance(run_id, str) else None, "files": files})


def _apply(staging: Path, target: Path, plan: dict[str, list[str]]) -> None:
    """Step 3 of the commit (idempotent, so a commit interrupted by SIGKILL can be completed later)."""
    (target / SUMMARY).unlink(missing_ok=True)
    _fsync_dir(target)
    for name in plan["remove"]:
        (target / name).unlink(missing_ok=True)
    for name in plan["files"]:
        if name != SUMMARY and (staging / name).exists():
            os.replace(staging / name, target / name)
    if (staging / SUMMARY).exists():
        os.replace(staging / SUMMARY, target / SUMMARY)
    _fsync_dir(target)
    shutil.rmtree(staging, ignore_errors=True)


def _staging_dirs(target: Path) -> Iterator[tuple[Path, int | None]]:
    """Each staging directory in ``target`` with a non-blocking ``flock`` on it held while the caller looks at it
    (None: a live run holds it)."""
    for d in sorted(target.glob(STAGING_PREFIX + "*")):
        if not d.is_dir() or d.is_symlink():
            continue
        fd = _lock(d, blocking=False)
        try:
            yield d, fd
        finally:
            _unlock(fd)


def _clean_stale(target: Path) -> list[str]:
    """Complete committed staging dirs of dead processes, remove uncommitted ones; call with ``target`` locked."""
    done = []
    for d, fd in _staging_dirs(target):
        if fd is None:
            continue  # a live run is writing it
        plan = _read_plan(d)
        if plan is not None:
            _apply(d, target, plan)
            done.append(f"completed the interrupted commit of {d.name}")
        else:
            shutil.rmtree(d, ignore_errors=True)
            done.append(f"removed {d.name}")
    return done


def _live_runs(target: Path) -> list[str]:
    """The runs writing into ``target`` now (their staging directories are locked): "pid N" or the run id."""
    out = []
    for d, fd in _staging_dirs(target):
        if fd is not None:
            continue
        try:
            out.append((d / OWNER_FILE).read_text(encoding="utf-8").strip()[:40] or d.name)
        except (OSError, UnicodeDecodeError):
            out.append(f"run {d.name[len(STAGING_PREFIX):]}")
    return out


def out_dir_problem(target: Path) -> str | None:
    """What is wrong with ``target`` as a run's output directory (None: it is a directory or can be made one)."""
    target = Path(target)
    if target.is_symlink() and not target.exists():
        return f"{target} is a symbolic link to {os.readlink(target)}, which does not exist"
    if target.exists():
        return None if target.is_dir() else f"{target} is a file, not a directory"
    for parent in target.absolute().parents:
        if parent.exists():
            return None if parent.is_dir() else f"{target} cannot be created: {parent} is a file, not a directory"
        if parent.is_symlink():
            return f"{target} cannot be created: {parent} is a symbolic link to {os.readlink(parent)}, " \
                   "which does not exist"
    return None


def _read_plan(staging: Path) -> dict[str, list[str]] | None:
    try:
        plan = json.loads((staging / COMMIT_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = isinstance(plan, dict) and all(isinstance(plan.get(k), list) for k in ("files", "remove"))
    return plan if ok and all(Path(n).name == n for n in plan["files"] + plan["remove"]) else None


# -- staging -----------------------------------------------------------------------------------------
class RunStaging:
    """The staging directory of one run into ``target``; ``commit`` moves its files in as one set."""

    def __init__(self, target: Path, run_id: str | None = None, chunk_rows: int = DEFAULT_CHUNK_ROWS,
                 owner: str | None = None, option: str = "--out"):
        self.target = Path(target)
        self.owner = owner  # the command, shown to a second process ("pid N, railnet study traffic")
        self.option = option  # the command-line argument naming target, in messages
        self.run_id = run_id or uuid.uuid4().hex
        self.path = self.target / f"{STAGING_PREFIX}{self.run_id}"
        self.chunk_rows = chunk_rows
        self.committed = False
        self.cleaned: list[str] = []
        self.created: list[Path] = []  # directories open() made, outermost first
        self._fd: int | None = None
        self._stores: dict[str, TableStore] = {}

    def open(self) -> RunStaging:
        """Create ``target`` and the staging directory (cleaning stale ones of earlier killed runs).

        :class:`InputError` (``--out``) when ``target`` cannot be a directory written by this user (a file, a
        dangling link, under a file, not writable) or another live run is writing into it (its staging
        directory is locked: the lock goes with that process, on exit or kill)."""
        problem = out_dir_problem(self.target)
        if problem is None:
            self.created = [p for p in (self.target, *self.target.absolute().parents) if not p.exists()][::-1]
            try:
                self.target.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                where = next((p for p in self.target.absolute().parents if p.is_dir()), None)
                problem = f"{self.target} cannot be created in {where}: {exc.strerror or exc}"
        if problem is not None:
            raise InputError.single(self.option, "", problem)
        with deferred_signals():
            tfd = _lock(self.target)
            try:
                self.cleaned = _clean_stale(self.target)
                busy = _live_runs(self.target)
                if busy:
                    other = " or choose another --out" if self.option == "--out" else ""
                    raise InputError.single(self.option, "", f"another railnet run ({busy[0]}) is writing into "
                                            f"{self.target}; wait for it to finish{other}")
                try:
                    self.path.mkdir()
                except OSError as exc:
                    raise InputError.single(self.option, "", f"cannot write into {self.target}: "
                                            f"{exc.strerror or exc}") from None
                self._fd = _lock(self.path)
                who = f"pid {os.getpid()}" + (f", {self.owner}" if self.owner else "")
                (self.path / OWNER_FILE).write_text(who + "\n", encoding="utf-8")
            finally:
                _unlock(tfd)
        return self

    def store(self, fmt: str) -> TableStore:
        """The table store streaming into the staging directory in ``fmt`` (one per format)."""
        if fmt not in self._stores:
            self._stores[fmt] = TableStore(self.path, fmt, self.run_id, self.chunk_rows)
        return self._stores[fmt]

    def commit(self, names: list[str], summary: dict[str, Any]) -> list[Path]:
        """Move the staged files ``names`` and ``summary`` (with run id and manifest) into ``target``."""
        if self._fd is None:
            raise RuntimeError("staging directory not open")
        names = [n for n in dict.fromkeys(names) if n != SUMMARY]
        summary["run_id"] = self.run_id
        summary["files"] = {n: _manifest_entry(self.path / n, self.run_id) for n in names}
        write_json(self.path / SUMMARY, summary)
        with deferred_signals():
            tfd = _lock(self.target)
            try:
                plan = {"files": [*names, SUMMARY], "remove": _obsolete(self.target, names)}
                write_json(self.path / COMMIT_FILE, plan)
                _apply(self.path, self.target, plan)
                self.committed = True
            finally:
                _unlock(tfd)
                self._release()
        return [self.target / n for n in plan["files"]]

    def _release(self) -> None:
        _unlock(self._fd)
        self._fd = None

    def close(self) -> None:
        """Remove the staging directory unless its commit was decided (signals deferred meanwhile).

        A decided commit that failed half-way (an OS error while moving files) is left for the next run or
        :func:`check_run_dir` to complete.
        """
        with deferred_signals():
            if not self.committed and self.path.exists() and not (self.path / COMMIT_FILE).exists():
                shutil.rmtree(self.path, ignore_errors=True)
            self._release()

    def remove_created(self) -> None:
        """Remove the directories :meth:`open` created for ``target`` while they are empty (a run refused
        before it wrote anything leaves no directory behind)."""
        for d in reversed(self.created):
            try:
                d.rmdir()
            except OSError:
                break

    def kept(self) -> str:
        """What ``target`` holds now, for the message after an interrupt."""
        if self.committed:
            return f"{self.target} holds the new run {self.run_id} (complete)"
        s = _read_summary(self.target)
        if s and s.get("run_id"):
            return f"{self.target} keeps the earlier run {s['run_id']}; no file of this run was kept"
        return f"no file of this run was kept in {self.target}"

    def __enter__(self) -> RunStaging:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextlib.contextmanager
def output_lock(target: Path, owner: str, option: str = "--out", create: bool = True) -> Iterator[Path]:
    """Hold ``target``'s output-directory lock while a command other than ``railnet run`` writes into it
    (studies, sweeps, optimisers, ``report``, ``cost --out``): the lock ``run`` takes, so that no two railnet
    processes write one directory at once, whichever commands they are.

    ``owner`` names the command for the message a second process prints ("another railnet run (pid N,
    railnet study traffic) is writing into OUT"). :class:`InputError` at ``option`` when ``target`` cannot be a
    directory or another process holds it. ``create`` False: a ``target`` that is not a directory is left to
    the command to report (``report`` of a missing run directory), no lock taken. Directories made here are
    removed again when the command fails and leaves them empty. The lock goes with the process on exit or kill.
    """
    target = Path(target)
    if not create and not target.is_dir():
        yield target
        return
    staging = RunStaging(target, owner=owner, option=option)
    staging.open()
    ok = False
    try:
        yield target
        ok = True
    finally:
        staging.close()
        if not ok:
            staging.remove_created()


# -- checking ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RunFiles:
    """The files of one complete run: ``files`` by name (summary.json included), ``tables`` by stem."""

    run_dir: Path
    run_id: str | None  # None: a summary.json without run id (written by hand or by an older railnet)
    summary: dict[str, Any]
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def verified(self) -> bool:
        """True when every file was checked against the run's manifest."""
        return self.run_id is not None

    @property
    def tables(self) -> dict[str, Path]:
        """Table files (``trains``, ``substations``, ... -> .parquet or .csv), energy.csv excluded."""
        return {p.stem: p for n, p in self.files.items() if p.suffix in (".parquet", ".csv") and n != "energy.csv"}


def check_run_dir(run_dir: Path) -> RunFiles:
    """The files of the complete run in ``run_dir``, or :class:`InputError` when there is none or it is mixed.

    Checks summary.json's run id and manifest against every file it lists (size; Parquet run id metadata,
    sha256 of others). Files not in the manifest (another format of an earlier run, the user's own) are ignored.
    A commit interrupted by SIGKILL is completed first. A summary.json without run id and manifest (written by
    hand or by an older railnet) gives the tables found by name (``run_id`` None), refused when a table is
    there as both .parquet and .csv.
    """
    d = Path(run_dir)
    where = str(d)
    if not d.is_dir():
        raise InputError.single(where, "", "not a directory")
    if any(d.glob(STAGING_PREFIX + "*")):
        with contextlib.suppress(OSError):
            tfd = _lock(d)
            try:
                _clean_committed(d)
            finally:
                _unlock(tfd)
    if not (d / SUMMARY).is_file():
        raise InputError.single(where, "", "no summary.json: not a complete railnet run directory")
    summary = _read_summary(d)
    if summary is None:
        raise InputError.single(str(d / SUMMARY), "", "not a readable JSON object")
    run_id, files = summary.get("run_id"), summary.get("files")
    if run_id is None and files is None:
        return _unverified(d, summary)
    if not isinstance(run_id, str) or not isinstance(files, dict):
        raise InputError.single(str(d / SUMMARY), "run_id" if not isinstance(run_id, str) else "files",
                                "must be the run id (text) and the manifest of the run's files (a map)")
    out = {SUMMARY: d / SUMMARY}
    for name, entry in files.items():
        if Path(name).name != name:
            raise InputError.single(str(d / SUMMARY), f"files.{name}", "must be a file name inside the directory")
        why = _mismatch(d / name, entry, run_id)
        if why is not None:
            raise InputError.single(where, name, f"{why}: the directory mixes two runs or is incomplete "
                                    f"(summary.json is run {run_id}); run the scenario again")
        out[name] = d / name
    return RunFiles(d, run_id, summary, out)


def _unverified(d: Path, summary: dict[str, Any]) -> RunFiles:
    """A directory whose summary.json has no run id: tables by name, refused when a table is there in both
    formats (which one belongs to the summary cannot be told)."""
    out = {SUMMARY: d / SUMMARY}
    stems = {p.stem for p in d.iterdir() if p.suffix in (".parquet", ".csv") and p.is_file()}
    for stem in sorted(stems):
        found = [d / f"{stem}{s}" for s in (".parquet", ".csv") if (d / f"{stem}{s}").is_file()]
        if len(found) > 1:
            raise InputError.single(str(d), stem, "both .parquet and .csv, and summary.json has no run id to tell "
                                    "which belongs to it: the directory may mix two runs; run the scenario again")
        out[found[0].name] = found[0]
    if (d / "speed_forces.png").is_file():
        out["speed_forces.png"] = d / "speed_forces.png"
    return RunFiles(d, None, summary, out)


def _clean_committed(target: Path) -> None:
    """Complete the commits of dead processes' staging dirs (uncommitted ones are left for the next run)."""
    for s in sorted(target.glob(STAGING_PREFIX + "*")):
        if not s.is_dir() or s.is_symlink() or _read_plan(s) is None:
            continue
        fd = _lock(s, blocking=False)
        if fd is None:
            continue
        try:
            plan = _read_plan(s)
            if plan is not None:
                _apply(s, target, plan)
        finally:
            _unlock(fd)
