"""``railnet schema``: JSON Schema of the input files, generated from the pydantic models, and the markdown
reference docs/formats.md rendered from it (``python scripts/make_formats_doc.py``)."""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer

KINDS = ("scenario", "topology", "rollingstock", "etcs_frame")
TITLES = {"scenario": "Scenario file (timetables/)", "topology": "Topology file (topologies/)",
          "rollingstock": "Rolling-stock file (railnet/rollingstock/)",
          "etcs_frame": "ETCS frame file (railnet etcs curves)"}
CONSTRAINTS = (("exclusiveMinimum", "> {}"), ("minimum", ">= {}"), ("exclusiveMaximum", "< {}"),
               ("maximum", "<= {}"), ("minLength", "length >= {}"), ("maxLength", "length <= {}"),
               ("minItems", "items >= {}"), ("maxItems", "items <= {}"), ("pattern", "pattern `{}`"),
               ("x-unit", "[{}]"))


def model_of(kind: str) -> Any:
    """The pydantic model that validates a file of ``kind``."""
    if kind == "scenario":
        from railnet.model.scenario import ScenarioFile

        return ScenarioFile
    if kind == "topology":
        from railnet.model.line import Line

        return Line
    if kind == "rollingstock":
        from railnet.model.rollingstock import Vehicle

        return Vehicle
    if kind == "etcs_frame":
        from railnet.signalling.frame import FrameSpec

        return FrameSpec
    raise KeyError(kind)


def json_schema(kind: str) -> dict[str, Any]:
    """JSON Schema (draft 2020-12, as pydantic writes it) of a file of ``kind``."""
    s = model_of(kind).model_json_schema(mode="validation")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", **s, "title": TITLES[kind]}


# ----------------------------------------------------------------------------- markdown
def _ref_name(ref: str) -> str:
    return ref.rsplit("/", 1)[-1]


def _type(s: dict[str, Any]) -> str:
    """A short type expression of a property schema, with links to definitions."""
    if "$ref" in s:
        n = _ref_name(s["$ref"])
        return f"[{n}](#{n.lower()})"
    if "const" in s:
        return f"`{json.dumps(s['const'])}`"
    if "enum" in s:
        return " | ".join(f"`{json.dumps(v)}`" for v in s["enum"])
    if "anyOf" in s or "oneOf" in s:
        alts = [_type(a) for a in s.get("anyOf", s.get("oneOf", []))]
        return " or ".join(dict.fromkeys(alts))
    t = s.get("type")
    if t == "array":
        if "prefixItems" in s:
            return "[" + ", ".join(_type(x) for x in s["prefixItems"]) + "]"
        return f"list of {_type(s.get('items', {}))}"
    if t == "object":
        ap = s.get("additionalProperties")
        return f"map of {_type(ap)}" if isinstance(ap, dict) else "mapping"
    if isinstance(t, list):
        return " or ".join(t)
    return t or "any"


def _own(s: dict[str, Any]) -> list[str]:
    """Constraints of one schema node (a fixed-length tuple's item counts are in its type already)."""
    tup = "prefixItems" in s
    if "x-range" in s:  # zero_or_bounded: 0 or a range
        return [s["x-range"]]
    return [fmt.format(_num(s[k])) for k, fmt in CONSTRAINTS
            if k in s and not (tup and k in ("minItems", "maxItems"))]


def _num(v: Any) -> Any:
    """A bound as written in the models (1e+06 as 1000000, 0.0 as 0)."""
    return f"{v:g}" if isinstance(v, float) and v.is_integer() and abs(v) < 1e15 and f"{v:g}".isdigit() else \
        (int(v) if isinstance(v, float) and v.is_integer() and abs(v) < 1e15 else v)


def _constraints(s: dict[str, Any]) -> str:
    out = _own(s)
    for alt in s.get("anyOf", []):
        out += _own(alt)
        if alt.get("type") == "array" and isinstance(alt.get("items"), dict):
            out += [f"each {c}" for c in _own(alt["items"])]
    if s.get("type") == "array" and isinstance(s.get("items"), dict):
        out += [f"each {c}" for c in _own(s["items"])]
    return ", ".join(dict.fromkeys(out))


def _cell(text: Any) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _model_md(name: str, s: dict[str, Any], level: str = "###") -> list[str]:
    lines = [f"{level} {name}", ""]
    if s.get("description"):
        lines += [" ".join(s["description"].split()), ""]
    props = s.get("properties", {})
    if not props:
        return lines + ["(no fields)", ""]
    req = set(s.get("required", []))
    lines += ["| field | type | required / default | constraints | description |", "|---|---|---|---|---|"]
    for f, p in props.items():
        dflt = "required" if f in req else ("default " + _cell(f"`{json.dumps(p['default'])}`")
                                             if "default" in p else "optional")
        lines.append(f"| `{f}` | {_cell(_type(p))} | {dflt} | {_cell(_constraints(p))} | "
                     f"{_cell(p.get('description', ''))} |")
    return lines + [""]


def formats_markdown() -> str:
    """docs/formats.md: every field of every input file kind, from the JSON Schemas."""
    out = ["# Input file formats", "",
           "Generated from the pydantic models by `python scripts/make_formats_doc.py` (the same schemas as",
           "`railnet schema KIND`); tests/test_formats_doc.py fails when this page is out of date. Do not edit by",
           "hand. Files are YAML; unknown fields are errors. Units are in the field names (`_km`, `_kmh`, `_kw`,",
           "`_v`, `_ohm`, ...); constraints here are the schema's, further checks (ordering, positions within the",
           "line, cross-references) are made when a file is loaded (`railnet validate`).", ""]
    defs: dict[str, dict[str, Any]] = {}
    for kind in KINDS:
        s = json_schema(kind)
        out += _model_md(f"{kind}: {TITLES[kind]}", s, "##")
        for n, d in s.get("$defs", {}).items():
            if n in defs and defs[n] != d:
                raise ValueError(f"two different models named {n} in the input schemas")
            defs[n] = d
    out += ["## Definitions", "", "Models used by the files above, in alphabetical order.", ""]
    for n in sorted(defs):
        out += _model_md(n, defs[n])
    return "\n".join(out).rstrip() + "\n"


def schema(kind: Annotated[str, typer.Argument(help="scenario, topology, rollingstock or etcs_frame")]) -> None:
    """Print the JSON Schema of an input file kind (generated from the input models; docs/formats.md is the same
    as a readable reference).

    Example: railnet schema scenario > scenario.schema.json
    """
    if kind not in KINDS:
        typer.echo(f"railnet schema: KIND: must be one of {', '.join(KINDS)}, got {kind!r}", err=True)
        raise typer.Exit(2)
    typer.echo(json.dumps(json_schema(kind), indent=2))
