"""Safe YAML reading with errors that name the file.

Input rules enforced here, before any model sees the data: a regular file of at most :data:`MAX_FILE_BYTES`,
UTF-8 text, valid YAML, at most :data:`MAX_DEPTH` levels of nesting and :data:`MAX_NODES` nodes (aliases counted
each time they are used), no key given twice in one mapping, and (by default) a mapping at the top. Messages
never quote the file's content beyond a key name: a reference to another kind of file must not echo that file.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from railnet.errors import InputError, format_loc

MAX_FILE_BYTES = 20 * 1024 * 1024
MAX_DEPTH = 64
MAX_NODES = 2_000_000


# the safe loader (libyaml's parser when available: ~10x faster); duplicate keys, depth and size are checked on the node
# tree before construction (see :func:`_check_nodes`)
class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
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
_BRACKETS = re.compile(r"[^\[\]{}]+")


def _flow_depth(text: str) -> int:
    """Deepest nesting of flow brackets (an upper bound: brackets inside strings count too)."""
    depth = top = 0
    for ch in _BRACKETS.sub("", text):
        depth = depth + 1 if ch in "[{" else max(depth - 1, 0)
        top = max(top, depth)
    return top


def _key(node: yaml.Node) -> str | None:
    return node.value if isinstance(node, yaml.ScalarNode) else None


def _check_nodes(root: yaml.Node, file: str) -> None:
    """Depth, size and duplicate keys of a composed document, iteratively (no recursion on hostile input)."""
    stack: list[tuple[yaml.Node, tuple[str | int, ...]]] = [(root, ())]
    visited = 0
    while stack:
        node, loc = stack.pop()
        visited += 1
        if visited > MAX_NODES:
            raise InputError.single(file, "", f"too large: more than {MAX_NODES:,} YAML nodes (aliases counted "
                                              f"at each use)")
        if len(loc) > MAX_DEPTH:
            raise InputError.single(file, format_loc(loc[:MAX_DEPTH]), f"nested deeper than {MAX_DEPTH} levels")
        if isinstance(node, yaml.MappingNode):
            seen: dict[str, int] = {}
            for k, v in node.value:
                name = _key(k)
                if name is not None and name != "<<":
                    if name in seen:
                        raise InputError.single(file, format_loc((*loc, name)),
                                                f"duplicate key (also at line {seen[name] + 1}; a key may be given "
                                                f"once per mapping)")
                    seen[name] = k.start_mark.line
                stack.append((v, (*loc, name if name is not None else "?")))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((v, (*loc, i)) for i, v in enumerate(node.value))
        elif node.tag == "tag:yaml.org,2002:timestamp":  # an unquoted 2026-02-30 would fail at construction
            try:
                yaml.SafeLoader.construct_yaml_timestamp(yaml.SafeLoader(""), node)
            except ValueError:
                raise InputError.single(file, format_loc(loc), "not a day of the calendar (month 01-12, day "
                                                               "within the month)") from None


def parse_yaml(text: str, file: str) -> Any:
    """Parse YAML text (one document) with the rules of this module; errors name ``file`` and a line."""
    if _flow_depth(text) > MAX_DEPTH:
        raise InputError.single(file, "", f"nested deeper than {MAX_DEPTH} levels")
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _check_nodes(node, file)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except RecursionError:
        raise InputError.single(file, "", f"nested deeper than {MAX_DEPTH} levels") from None
    except (ValueError, OverflowError) as exc:  # a scalar its constructor refuses (an integer of 5,000 digits)
        raise InputError.single(file, "", f"invalid YAML value: {str(exc)[:120]}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = str(getattr(exc, "problem", None) or "not valid YAML")[:120]
        raise InputError.single(file, "", f"invalid YAML{where}: {problem}") from None


def read_text(path: str | Path) -> str:
    """A regular UTF-8 text file of bounded size; errors name the file and never show its content."""
    p = Path(path)
    f = str(p)
    try:
        if not p.exists():
            raise InputError.single(f, "", "file not found")
        if not p.is_file():
            raise InputError.single(f, "", "not a regular file")
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError.single(f, "", f"file too large: {size:,} bytes, at most {MAX_FILE_BYTES:,}")
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError.single(f, "", f"cannot read file: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise InputError.single(f, "", f"not a UTF-8 text file (byte 0x{raw[exc.start]:02x} at line {line}); "
                                       "save it as UTF-8") from None


def read_yaml(path: str | Path, mapping: bool = True) -> Any:
    """Load a YAML file safely (see the module docstring); every failure is an :class:`InputError`."""
    f = str(path)
    data = parse_yaml(read_text(path), f)
    if data is None:
        raise InputError.single(f, "", "file is empty, expected a YAML mapping")
    if mapping and not isinstance(data, dict):
        raise InputError.single(f, "", f"expected a YAML mapping of fields, got a {_kind(data)}: "
                                       "not a railnet input file")
    return data


def _kind(data: Any) -> str:
    return {list: "list", str: "text", int: "number", float: "number", bool: "boolean"}.get(type(data),
                                                                                       type(data).__name__)
