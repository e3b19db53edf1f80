"""Case identity: a SHA-256 over the case function, its version, the parameters and the input files' bytes."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from railnet.errors import InputError

KEY_SCHEMA = "railnet.sweep/1"  # bump if the key layout below changes
CASE_SOURCE = "sweep case"  # the "file" of a bad parameter (run_cases adds the case index to the path)


@dataclass(frozen=True)
class Case:
    """One case: JSON-like parameters (passed to the case function) and the input files it reads.

    ``fn(case)`` receives the Case; ``case.params`` holds the parameters, ``case.files`` the declared files (as
    given). Plain dicts are accepted wherever a Case is: the optional ``"files"`` entry becomes ``files`` and the
    rest ``params``, and the function then receives the dict itself.
    """

    params: Mapping[str, Any] = field(default_factory=dict)
    files: tuple[str, ...] = ()

    def __getitem__(self, name: str) -> Any:
        return self.params[name]

    def get(self, name: str, default: Any = None) -> Any:
        return self.params.get(name, default)


def case_function(version: str) -> Callable[[Callable], Callable]:
    """Decorator stamping a case function with a version string; change it when the function's results change."""
    def mark(fn: Callable) -> Callable:
        fn.__sweep_version__ = str(version)
        return fn
    return mark


def function_id(fn: Callable) -> str:
    """``module:qualname@version`` of a case function (version from :func:`case_function`, else ``0``)."""
    return f"{fn.__module__}:{fn.__qualname__}@{getattr(fn, '__sweep_version__', '0')}"


def split_case(case: Case | Mapping[str, Any]) -> tuple[Mapping[str, Any], tuple[str, ...]]:
    """(params, files) of a Case or of a dict with an optional ``files`` list."""
    if isinstance(case, Case):
        return case.params, tuple(str(f) for f in case.files)
    if isinstance(case, Mapping):
        files = case.get("files", ())
        if isinstance(files, str | Path):
            files = (files,)
        return {k: v for k, v in case.items() if k != "files"}, tuple(str(f) for f in files)
    raise TypeError(f"a case must be a railnet.sweep.Case or a dict, got {type(case).__name__}")


def _canonical(value: Any, where: str) -> Any:
    """A JSON-stable form of a parameter value; NaN/inf and unknown types are refused."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError.single(CASE_SOURCE, where, f"parameter must be finite, got {value}")
        return {"f": value.hex()}  # exact: 0.1 and 0.1000000000000001 differ
    if isinstance(value, Path):
        return {"path": str(value)}
    if hasattr(value, "item") and callable(value.item) and getattr(value, "ndim", 1) == 0:  # numpy scalar
        return _canonical(value.item(), where)
    if isinstance(value, Mapping):
        return {"m": [[str(k), _canonical(v, f"{where}.{k}")] for k, v in sorted(value.items(), key=lambda kv:
                                                                                    str(kv[0]))]}
    if isinstance(value, list | tuple):
        return [_canonical(v, f"{where}[{i}]") for i, v in enumerate(value)]
    raise InputError.single(CASE_SOURCE, where, f"parameter of type {type(value).__name__} cannot be hashed; use "
                                           "numbers, strings, booleans, None, lists, tuples or dicts")


def file_digest(path: str | Path) -> str:
    """SHA-256 of a file's bytes; a missing file is an InputError naming it."""
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except FileNotFoundError:
        raise InputError.single(str(path), "", "input file declared by a case does not exist") from None
    return h.hexdigest()


def case_key(fn: Callable, params: Mapping[str, Any], files: Iterable[str | Path] = (), *,
             _digests: dict[str, str] | None = None) -> str:
    """Hex SHA-256 identifying ``fn(params)`` over ``files``: any change of function version, parameter or
    file content gives a new key. Files are keyed by the path as given and the digest of their bytes."""
    digests = {} if _digests is None else _digests
    fkeys = []
    for f in files:
        s = str(f)
        if s not in digests:
            digests[s] = file_digest(s)
        fkeys.append([s, digests[s]])
    payload = {"schema": KEY_SCHEMA, "fn": function_id(fn), "params": _canonical(dict(params), "params"),
               "files": fkeys}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def scenario_files(path: str | Path) -> list[str]:
    """The files a scenario run reads: the scenario, its topology and its vehicle files (resolved as the loader
    resolves them), for a case's ``files`` list."""
    from railnet import paths
    from railnet.io.yamlio import read_yaml
    from railnet.model.base import validate
    from railnet.model.scenario import ScenarioFile

    spec = validate(ScenarioFile, read_yaml(path), str(path))
    base = Path(path).resolve().parent
    out = [str(path), str(paths.resolve(spec.topology, base, paths.topologies_dir()))]
    out += [str(paths.resolve(ref.file, base, paths.rollingstock_dir())) for ref in spec.vehicles.values()]
    return out
