"""Safe YAML reading with errors that name the file."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from railnet.errors import InputError


class _Loader(yaml.SafeLoader):
    """Safe loader without YAML 1.1 base-60 numbers: ``10:00`` stays the clock-time string, not 600."""


_INT = r"^(?:[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+)$"
_FLOAT = (r"^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?|\.[0-9_]+(?:[eE][-+][0-9]+)?"
          r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$")
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if not (tag.endswith((":int", ":float")) and (rx.match("1:00")
                                                                               or rx.match("1:30.5")))]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(_INT), list("-+0123456789"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(_FLOAT), list("-+0123456789."))


def read_yaml(path: str | Path) -> Any:
    """Load a YAML file safely; a missing file or a syntax error becomes an :class:`InputError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError.single(str(p), "", "file not found") from None
    except OSError as exc:
        raise InputError.single(str(p), "", f"cannot read file: {exc.strerror}") from None
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise InputError.single(str(p), "", f"invalid YAML{where}: {getattr(exc, 'problem', exc)}") from None
    if data is None:
        raise InputError.single(str(p), "", "file is empty, expected a YAML mapping")
    return data
