"""Shared pydantic configuration and the conversion of validation errors to :class:`InputError`."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Any, TypeVar

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, ValidationError

from railnet.errors import InputError, Problem, format_loc

M = TypeVar("M", bound=BaseModel)
# model-level validators report a field path as the message prefix: "stations[2].km: must be ..." (a field
# validator of a list may start with the entry: "[3]: must be ...")
_PATH_PREFIX = re.compile(r"^((?:[A-Za-z_][\w]*|\[\d+\])(?:\[\d+\]|\.[\w]+)*): (.+)$", re.S)
_MAX_INPUT_REPR = 60


class Strict(BaseModel):
    """Base for every input-file model: unknown keys are errors, numbers must be finite, models are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False)


# Identifiers that may name a file, a table column or a plot title (runs, substations, storage devices, tracks,
# paralleling posts, feeders, vehicles): ASCII letters, digits, _ . + - and inner spaces ("Forli Villanova"), not
# starting with . or -, 1-64 characters: no path separator, no $ or backslash, nothing a shell or mathtext
# interprets. Station names also allow non-ASCII letters, spaces and ' ( ) (they appear in titles, never in
# file names). Signal ids also allow / (never in file names either).
ID_RE = re.compile(r"^[A-Za-z0-9_+](?:[A-Za-z0-9_.+ -]{0,62}[A-Za-z0-9_.+-])?$")
SIGNAL_ID_RE = re.compile(r"^[A-Za-z0-9_+](?:[A-Za-z0-9_.+/ -]{0,62}[A-Za-z0-9_.+/-])?$")
NAME_RE = re.compile(r"^[^\W_][\w .+'()-]{0,79}$")


def _check_pattern(v: object, pattern: re.Pattern[str], what: str) -> object:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        v = str(v)
    if isinstance(v, str) and not pattern.match(v):
        shown = v if len(v) <= _MAX_INPUT_REPR else v[:_MAX_INPUT_REPR] + "..."
        raise ValueError(f"{what}, got {shown!r}")
    return v


def safe_id(v: object) -> object:
    """An id (see ``ID_RE``); numbers are read as their text ("1" for track 1)."""
    return _check_pattern(v, ID_RE, "must be 1-64 characters of letters, digits, _ . + - and inner spaces (not "
                                    "starting with . or -)")


def safe_signal_id(v: object) -> object:
    return _check_pattern(v, SIGNAL_ID_RE, "must be 1-64 characters of letters, digits, _ . + - / and inner "
                                           "spaces (not starting with . - or /)")


def safe_name(v: object) -> object:
    """A station name (see ``NAME_RE``)."""
    return _check_pattern(v, NAME_RE, "must be 1-80 characters of letters, digits, spaces and _ . + - ' ( ), "
                                      "starting with a letter or digit")


SafeId = Annotated[str, BeforeValidator(safe_id)]
SignalId = Annotated[str, BeforeValidator(safe_signal_id)]
SafeName = Annotated[str, BeforeValidator(safe_name)]


def bounded(lo: float | None, hi: float | None, unit: str, lo_open: bool = False, hi_open: bool = False):
    """A float field within a physical range; the message states the range with its unit."""
    lo_s = "" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
    hi_s = "" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
    rng = f"{lo_s or '(-inf'}, {hi_s or 'inf)'} {unit}".rstrip()

    def check(v: float) -> float:
        below = lo is not None and (v <= lo if lo_open else v < lo)
        above = hi is not None and (v >= hi if hi_open else v > hi)
        if below or above:
            raise ValueError(f"must be within {rng}, got {v:g}")
        return v
    # the range in the JSON schema too (railnet schema, docs/formats.md), as pydantic states its own ge/le
    schema: dict[str, Any] = {}
    if lo is not None:
        schema["exclusiveMinimum" if lo_open else "minimum"] = lo
    if hi is not None:
        schema["exclusiveMaximum" if hi_open else "maximum"] = hi
    if unit:
        schema["x-unit"] = unit
    return Annotated[float, AfterValidator(check), Field(json_schema_extra=schema)]


def zero_or_bounded(lo: float, hi: float, unit: str):
    """A float field that is 0 (none) or within [lo, hi]: a tiny positive figure is a slip, not a figure."""
    def check(v: float) -> float:
        if v != 0.0 and not lo <= v <= hi:
            raise ValueError(f"must be 0 (none) or within [{lo:g}, {hi:g}] {unit}, got {v:g}")
        return v
    schema = {"minimum": 0.0, "maximum": hi, "x-range": f"0 or {lo:g} .. {hi:g} {unit}"}
    return Annotated[float, AfterValidator(check), Field(json_schema_extra=schema)]


def _message(err: dict[str, Any]) -> str:
    kind = err.get("type", "")
    msg = str(err.get("msg", "invalid"))
    if kind == "missing":
        return "required field is missing"
    if kind == "extra_forbidden":
        return "unknown field"
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    if kind == "finite_number":
        return f"must be a finite number (NaN and infinity are not allowed), got {err.get('input')!r}"
    if "got " in msg:
        return msg
    if "input" in err and kind not in ("missing",) and not isinstance(err["input"], (dict, list)):
        shown = repr(err["input"])
        if len(shown) > _MAX_INPUT_REPR:
            shown = shown[:_MAX_INPUT_REPR] + "..."
        return f"{msg}, got {shown}"
    if kind in ("model_type", "dict_type", "model_attributes_type") or kind.endswith("_type"):
        return f"{msg}, got a {_kind(err.get('input'))}"
    return msg


def _kind(v: Any) -> str:
    return {list: "list", dict: "mapping", tuple: "list"}.get(type(v), type(v).__name__)


_NO_DATA = object()


def _data_loc(loc: tuple[Any, ...], data: Any, missing: bool) -> list[str | int]:
    """The error location as a path in the input data: union member tags ("float", "mission", ...) and
    validator names are not keys of the data and are dropped."""
    out: list[str | int] = []
    node = data
    for k, p in enumerate(loc):
        if isinstance(p, str) and p.startswith("function-"):
            continue
        if node is not _NO_DATA:
            if isinstance(node, dict) and p in node:
                node = node[p]
            elif isinstance(node, (list, tuple)) and isinstance(p, int) and 0 <= p < len(node):
                node = node[p]
            elif isinstance(node, dict) and missing and k == len(loc) - 1:
                node = _NO_DATA  # the missing key itself
            elif isinstance(p, str):
                continue  # a union tag
            else:
                node = _NO_DATA
        out.append(p)
    return out


def problems_from_validation(file: str | Path, exc: ValidationError, prefix: str = "",
                             data: Any = _NO_DATA) -> list[Problem]:
    """Turn a pydantic ValidationError into one Problem per field, with dotted field paths.

    Of a union's alternatives, type mismatches are dropped where another alternative reports a more specific
    problem at or below the same path.
    """
    found: list[tuple[str, str, bool]] = []
    for err in exc.errors():
        parts = _data_loc(err["loc"], data, err.get("type") == "missing") if data is not _NO_DATA else \
            [p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-"))]
        loc = format_loc(parts)
        msg = _message(err)
        m = _PATH_PREFIX.match(msg) if err.get("type") == "value_error" else None
        if m:
            sub = m.group(1)
            loc = (f"{loc}{sub}" if sub.startswith("[") else f"{loc}.{sub}") if loc else sub
            msg = m.group(2)
        path = f"{prefix}.{loc}" if prefix and loc else (prefix or loc)
        found.append((path, msg, str(err.get("type", "")).endswith("_type")))
    out: list[Problem] = []
    seen: set[str] = set()
    for path, msg, is_type in found:
        if is_type and any(q != (path, msg, is_type) and not t and (q == path or q.startswith(path + ".")
                                                                     or q.startswith(path + "[") or not path)
                           for q, _, t in found):
            continue
        if is_type and path in seen:
            continue
        seen.add(path)
        out.append(Problem(str(file), path, msg))
    return out


def validate(model: type[M], data: Any, file: str | Path, prefix: str = "") -> M:
    """Validate ``data`` into ``model`` or raise :class:`InputError` naming ``file`` and the field."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise InputError(problems_from_validation(file, exc, prefix, data)) from None
    except RecursionError:
        raise InputError(Problem(str(file), prefix, "nested too deeply")) from None
