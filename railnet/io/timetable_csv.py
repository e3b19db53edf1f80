"""The CSV form of a timetable: one row per stop, rows of a service together and in running order.

Columns: ``service_id, vehicle, route, stop, arrival, departure, min_dwell_s`` and optionally ``platform``
(times as ``HH:MM[:SS]`` or seconds; an empty cell is no time; an empty ``min_dwell_s`` is the default).
"""

from __future__ import annotations

import csv
from pathlib import Path

from pydantic import ValidationError

from railnet.errors import InputError, Problem
from railnet.io.cells import read_error, without_value
from railnet.io.yamlio import MAX_FILE_BYTES
from railnet.model.base import problems_from_validation
from railnet.model.timetable import Origin, Service

REQUIRED = ("service_id", "vehicle", "route", "stop", "arrival", "departure", "min_dwell_s")
OPTIONAL = ("platform",)


def read_timetable_csv(path: str | Path) -> tuple[list[Service], list[Origin]]:
    """Services of a timetable CSV with the origin (file, ``row N``) of each stop; InputError on bad rows."""
    file = str(path)
    try:
        size = Path(path).stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError.single(file, "", f"file too large: {size:,} bytes, at most {MAX_FILE_BYTES:,}")
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.DictReader(fh, skipinitialspace=True))
            header = [c.strip() for c in (rows[0].keys() if rows else [])]
    except FileNotFoundError:
        raise InputError.single(file, "", "file not found") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError.single(file, "", f"cannot read CSV: {read_error(exc)}") from None
    if not rows:
        raise InputError.single(file, "", f"no rows; expected a header {', '.join(REQUIRED)} and one row per stop")
    missing = [c for c in REQUIRED if c not in header]
    # an unknown column by its position only: the file's text is never echoed (a header may be anything, even
    # the first line of a file that is not a timetable)
    unknown = [str(k) for k, c in enumerate(header, start=1) if c not in REQUIRED + OPTIONAL]
    if missing or unknown:
        msg = (f"missing column(s) {missing}" if missing else "") + ("; " if missing and unknown else "")
        msg += f"unknown column(s) at position {', '.join(unknown)} (1: first)" if unknown else ""
        raise InputError.single(file, "header", f"{msg}; expected {', '.join(REQUIRED)}[, platform]")
    groups: dict[str, list[tuple[int, dict[str, str]]]] = {}
    last = None
    # messages name rows and columns, never a cell's text (railnet.io.cells)
    problems: list[Problem] = []
    for n, raw in enumerate(rows, start=2):  # row 1 is the header
        row = {k.strip(): (v or "").strip() for k, v in raw.items() if k is not None}
        sid = row["service_id"]
        if not sid:
            problems.append(Problem(file, f"row {n}.service_id", "required field is empty"))
            continue
        if sid in groups and last != sid:
            problems.append(Problem(file, f"row {n}.service_id", f"the rows of a service must be together: this "
                                                                  f"service_id is first used in row "
                                                                  f"{groups[sid][0][0]}"))
        groups.setdefault(sid, []).append((n, row))
        last = sid
    services, origins = [], []
    for sid, items in groups.items():
        n0, r0 = items[0]
        for key in ("vehicle", "route"):
            for n, r in items[1:]:
                if r[key] != r0[key]:
                    problems.append(Problem(file, f"row {n}.{key}", f"differs from row {n0}, the first row of its "
                                                                    f"service (a service keeps one {key})"))
        stops = [{k: v for k, v in (("stop", r["stop"]), ("arrival", r["arrival"]), ("departure", r["departure"]),
                                    ("min_dwell_s", r["min_dwell_s"]), ("platform", r.get("platform", "")))
                  if v != ""} for _, r in items]
        data = {"id": sid, "vehicle": r0["vehicle"], "route": r0["route"], "stops": stops}
        try:
            services.append(Service.model_validate(data))
        except ValidationError as exc:
            for p in problems_from_validation(file, exc):
                problems.append(_row_problem(Problem(p.file, p.path, without_value(p.message)), items, n0))
            continue
        origins.append(Origin(file, "", tuple(f"row {n}" for n, _ in items), id_key="service_id"))
    if problems:
        raise InputError(problems)
    return services, origins


def _row_problem(p: Problem, items: list[tuple[int, dict[str, str]]], n0: int) -> Problem:
    """Map a pydantic path ``stops[j].arrival`` / ``vehicle`` onto ``row N.arrival``."""
    path = p.path
    if path.startswith("stops[") and "]" in path:
        j = int(path[6:path.index("]")])
        rest = path[path.index("]") + 1:].lstrip(".")
        return Problem(p.file, f"row {items[j][0]}.{rest}" if rest else f"row {items[j][0]}", p.message)
    if path == "stops":
        return Problem(p.file, f"row {n0}.service_id", f"a service needs at least 2 stops ({p.message})")
    column = "service_id" if path == "id" else path
    return Problem(p.file, f"row {n0}.{column}", p.message)
