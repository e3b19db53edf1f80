"""Mutants of the bundled YAML files and a harness that runs them through ``railnet validate`` / ``railnet run``.

A mutant is one bundled file with one change: a value replaced (wrong type, NaN, inf, 0, negative, 1e30, empty,
hostile string), a key removed or added, a list emptied, reversed or with an entry duplicated, or the file itself
broken (truncated, not UTF-8, 20,000 nested ``[``, a duplicate key). The list is deterministic: every mutant of
every file is enumerated in a fixed order (long homogeneous lists contribute their first, middle and last entries
only) and samples are drawn with a seeded ``random.Random``.

Outcomes (:func:`classify`):
``valid`` exit 0; ``named`` exit 2 with a ``FILE: field: message`` line naming the mutated field (or a field inside
it, or, for a value that breaks an order/pairing rule, its list entry or the entry's neighbour); ``unnamed`` exit 2
without such a line; ``traceback`` any other exit or an exception; ``timeout`` / ``memory`` when the case was
stopped by the harness's limits.
"""

from __future__ import annotations

import ast
import copy
import math
import os
import random
import re
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[2]
BUNDLED_DIRS = ("topologies", "timetables", "railnet/rollingstock")
# inputs no bundled file has (outages:, a timetable CSV, a GTFS feed), as scenarios on the bundled Direttissima:
# ENTRY -> the files it reads beside it (mutated too; validate runs on the entry with its companions in place)
EXTRA = "tests/hardening/data"
EXTRA_SETS = {"outages_csv.yaml": ("services.csv",),
              "gtfs.yaml": ("feed/stops.txt", "feed/trips.txt", "feed/stop_times.txt", "feed/calendar.txt"),
              "station_patterns.yaml": ()}
Loc = tuple[str | int, ...]
_MISSING = object()
FREE_TEXT = {"notes", "description", "note", "source"}  # prose: only wrong types are tried


def bundled_files() -> list[Path]:
    """Every bundled YAML input file, sorted (repository-relative order)."""
    out: list[Path] = []
    for d in BUNDLED_DIRS:
        out += sorted((REPO / d).rglob("*.yaml"))
    return out


def extra_entries() -> list[Path]:
    """The scenarios of :data:`EXTRA_SETS` (valid as they are, like the bundled files)."""
    return [REPO / EXTRA / e for e in EXTRA_SETS]


def format_loc(loc: Loc) -> str:
    out = ""
    for p in loc:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + str(p)
    return out


@dataclass
class Mutant:
    """One mutated copy of a bundled file."""

    source: str          # repository-relative path of the original
    kind: str            # what was done (nan, missing, truncated, ...)
    loc: Loc             # where (empty for whole-file mutations)
    make: Callable[[], bytes] | bytes  # the mutated file, or how to make it (built on first use)
    neighbours: tuple[str, ...] = field(default_factory=tuple)  # also acceptable field paths
    value: str | None = None  # the new value as text (an error about a reference to it names it)
    old: str | None = None    # the replaced text value (an error about a dangling reference to it names it)
    entry: str | None = None  # an EXTRA_SETS file: the scenario to validate (the mutant is one of its files)

    @property
    def content(self) -> bytes:
        if callable(self.make):
            self.make = self.make()
        return self.make

    @property
    def case_id(self) -> str:
        return f"{self.source}:{format_loc(self.loc) or '<file>'}:{self.kind}"

    @property
    def name(self) -> str:
        return Path(self.source).name

    @property
    def table(self) -> bool:
        """A CSV/GTFS file (a companion of an EXTRA_SETS scenario), not YAML."""
        return not self.source.endswith(".yaml")


def _dump(data: Any) -> bytes:
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(data, Dumper=dumper, sort_keys=False, allow_unicode=True, width=10_000).encode("utf-8")


def _lazy(data: Any, loc: Loc, value: Any) -> Callable[[], bytes]:
    return lambda: _dump(_set(data, loc, value))


def _nodes(data: Any, loc: Loc = ()) -> Iterator[tuple[Loc, Any]]:
    yield loc, data
    if isinstance(data, dict):
        for k, v in data.items():
            if k in FREE_TEXT and isinstance(v, list):
                yield (*loc, k), v  # the list itself, not each sentence
                continue
            yield from _nodes(v, (*loc, k))
    elif isinstance(data, list):
        n = len(data)
        idx = range(n) if n <= 3 else sorted({0, n // 2, n - 1})
        for i in idx:
            yield from _nodes(data[i], (*loc, i))


def _set(data: Any, loc: Loc, value: Any) -> Any:
    out = copy.deepcopy(data)
    if not loc:
        return value
    parent = out
    for p in loc[:-1]:
        parent = parent[p]
    if value is _MISSING:
        del parent[loc[-1]]
    else:
        parent[loc[-1]] = value
    return out


def _value_mutations(v: Any, key: str | int | None = None) -> list[tuple[str, Any]]:
    if key in FREE_TEXT:
        return [("as_mapping", {"a": 1})] if isinstance(v, list) else [("as_list", [{"a": 1}])]
    if isinstance(v, bool):
        return [("bool_as_str", "maybe"), ("bool_as_int", 2)]
    if isinstance(v, (int, float)):
        neg = -abs(v) if v != 0 else -1.0
        return [("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf), ("zero", 0), ("negative", neg),
                ("huge", 1e30), ("as_str", "abc"), ("null", None)]
    if isinstance(v, str):
        return [("number", 7.5), ("empty", ""), ("hostile", "../../x/$\\foo{$"), ("as_list", ["x"]), ("null", None)]
    if isinstance(v, dict):
        return [("extra_key", {**v, "unexpected_key": 1}), ("as_scalar", "x"), ("as_list", [v])]
    if isinstance(v, list):
        out: list[tuple[str, Any]] = [("empty", []), ("as_scalar", 5)]
        if len(v) >= 2:
            out.append(("reversed", list(reversed(v))))
            out.append(("duplicated", [*v, copy.deepcopy(v[-1])]))
        return out
    return [("as_scalar", 5)]


def _neighbours(loc: Loc, data: Any) -> tuple[str, ...]:
    """Paths an order/pairing error caused by a change at ``loc`` may rightly name: each enclosing list entry and
    its neighbours in that list, and siblings of the changed key (``to_km`` when ``from_km`` changed)."""
    out: list[str] = []
    for depth in range(len(loc) - 1, -1, -1):
        if isinstance(loc[depth], int):
            i = int(loc[depth])
            head = loc[:depth]
            out += [format_loc((*head, j)) for j in (i, i + 1, i - 1) if j >= 0]
    if len(loc) >= 1:
        parent = data
        try:
            for p in loc[:-1]:
                parent = parent[p]
        except (KeyError, IndexError, TypeError):
            parent = None
        if isinstance(parent, dict):
            out += [format_loc((*loc[:-1], k)) for k in parent if k != loc[-1]]
    return tuple(out)


def file_mutations(path: Path) -> list[Mutant]:
    """Every mutant of one bundled file."""
    rel = str(path.relative_to(REPO))
    raw = path.read_bytes()
    text = raw.decode("utf-8")
    data = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    out: list[Mutant] = []
    for loc, v in _nodes(data):
        if loc:
            for kind, new in _value_mutations(v, loc[-1]):
                shown = repr(str(new)) if isinstance(new, (str, int, float)) and not isinstance(new, bool) else None
                old = repr(v) if isinstance(v, str) and v else None
                out.append(Mutant(rel, kind, loc, _lazy(data, loc, new), _neighbours(loc, data), shown, old))
            if not isinstance(loc[-1], int):
                out.append(Mutant(rel, "missing", loc, _lazy(data, loc, _MISSING), _neighbours(loc, data)))
        if isinstance(v, dict) and not loc:
            out.append(Mutant(rel, "extra_key", ("unexpected_key",), _lazy(data, ("unexpected_key",), 1)))
    # broken files
    # cut after the first flow bracket past 3/5 of the file: an unclosed [ or { is broken YAML whatever came
    # before it (a cut between two complete entries may leave a valid, shorter file)
    cut = len(raw) * 3 // 5
    opener = min((i for i in (raw.find(b"[", cut), raw.find(b"{", cut)) if i >= 0), default=-1)
    out.append(Mutant(rel, "truncated", (), raw[:opener + 1] if opener >= 0 else raw[:cut]))
    out.append(Mutant(rel, "not_utf8", (), raw.replace(b"\n", b"\n# \xff\xfe caf\xe9\n", 1)))
    out.append(Mutant(rel, "deep_nesting", (), b"x: " + b"[" * 20_000 + b"\n"))
    first = next(k for k in data)
    out.append(Mutant(rel, "duplicate_key", (first,), raw + f"\n{first}: {yaml.safe_dump(data[first]).strip()}\n"
                      .encode().replace(b"\n...", b"")))
    out.append(Mutant(rel, "empty_file", (), b""))
    out.append(Mutant(rel, "not_a_mapping", (), b"- just\n- a list\n"))
    return out


def table_mutations(path: Path, entry: str) -> list[Mutant]:
    """Mutants of a CSV (timetable CSV, GTFS) file: each cell of its first, middle and last row replaced (empty,
    NaN, inf, negative, huge, text, hostile), a column removed or added, and the file broken."""
    import csv
    import io

    rel = str(path.relative_to(REPO))
    raw = path.read_bytes()
    rows = list(csv.reader(io.StringIO(raw.decode("utf-8"))))
    header, body = rows[0], rows[1:]

    def dump(table: list[list[str]]) -> bytes:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(table)
        return buf.getvalue().encode("utf-8")

    out: list[Mutant] = []
    n = len(body)
    for r in sorted({0, n // 2, n - 1}):
        for c, col in enumerate(header):
            for kind, new in (("empty", ""), ("nan", "nan"), ("inf", "inf"), ("negative", "-1"), ("huge", "1e30"),
                              ("as_str", "abc"), ("hostile", "../../x/$\\foo{$")):
                table = [list(x) for x in rows]
                table[r + 1][c] = new
                out.append(Mutant(rel, kind, (f"row {r + 2}", col), dump(table), value=repr(new) if new else None,
                                  old=repr(body[r][c]) if body[r][c] else None, entry=entry))
    for c, col in enumerate(header):
        out.append(Mutant(rel, "missing", (col,), dump([x[:c] + x[c + 1:] for x in rows]), entry=entry))
    out.append(Mutant(rel, "extra_key", ("unexpected_column",), dump([rows[0] + ["unexpected_column"]]
                                                                     + [x + ["1"] for x in body]), entry=entry))
    out.append(Mutant(rel, "header_only", (), dump(rows[:1]), entry=entry))
    out.append(Mutant(rel, "truncated", (), raw[: len(raw) * 3 // 5], entry=entry))
    out.append(Mutant(rel, "not_utf8", (), raw.replace(b"\n", b"\ncaf\xe9,\xff\xfe\n", 1), entry=entry))
    out.append(Mutant(rel, "empty_file", (), b"", entry=entry))
    return out


def all_mutants() -> list[Mutant]:
    """The full sweep, in a fixed order."""
    out: list[Mutant] = []
    for p in bundled_files():
        out += file_mutations(p)
    for entry, companions in EXTRA_SETS.items():
        for m in file_mutations(REPO / EXTRA / entry):
            m.entry = entry
            out.append(m)
        for c in companions:
            out += table_mutations(REPO / EXTRA / c, entry)
    return out


# Why an accepted (valid) mutant is legitimate: (pattern on its case id "SOURCE:FIELD:KIND", reason). Every mutant
# the sweep accepts must match one; a new accepted mutant without a reason fails the suite (a new hole, or a rule
# to add here with its reason). Derived from a 1,600-mutant seeded sample of the full set (223 accepted).
ACCEPTED: list[tuple[str, str]] = [
    (r":(missing|null)$", "an optional field: without it the default documented in docs/formats.md applies (a "
     "power map without an unused system, a dwell of the default, paralleling posts on every track)"),
    (r"^[^:]+:(name|description):(empty|hostile|number)$", "the file's title: shown as text only, never part of a "
     "path, an id or a file name"),
    (r"(\.id|\.name|supply_systems\[\d+\]):number$", "ids and names are text: 7.5 reads as the id '7.5', a safe "
     "id; references to it are by that text"),
    (r"(\.km|_km|_at_s|depart_s|from_s|dwell_s|permille|offset_m|\]\[1\]|stops\.\d+):zero$", "0 lies in the "
     "field's range: km 0 is the line's origin, a level gradient, a departure, dwell or trigger of 0 s, an "
     "effort of 0 kN at a curve point, a stopping point at km 0"),
    (r"(resistance_ohm|earth_ohm|auxiliary_power_kw|rotating_mass_percent|supplement_percent|overlap_m|"
     r"_n|_n_per_mps2?|_specific|_per_kn|mueller|_per_mj):zero$", "0 is a documented value: a solid (0 ohm) bond or "
     "feeder, no auxiliaries, no rotating-mass allowance, no supplement, no overlap, a zero resistance term"),
    (r"\[0\]\[0\]:zero$", "the table starts at 0 (km 0, 0 km/h) already: the mutant is the file itself"),
    (r"(gradients\[\d+\]\[1\]|gradient_permille):negative$", "a falling gradient"),
    (r":reversed$", "the entries form a set, each named by its id: their order does not matter (runs and services "
     "are ordered by departure, substations and sections by km, tracks by id)"),
    (r"(arrival|departure|enter|from|until):number$", "a clock time may be given in seconds: 7.5 is 7.5 s after "
     "midnight"),
    (r"patterns\[\d+\]\.every:number$", "a duration may be given in seconds: every 7.5 s is a (dense) pattern; "
     "its size is bounded by the scenario's budget checks"),
    (r"(arrival|departure):empty$", "an empty time is no time: the stop's other time and its dwell apply"),
    (r"(storage|stations|sections|speed_limits|curves):empty$", "an empty list of an optional part is its "
     "default: no storage devices, no line limit (the vehicle's top speed), a straight line, a line described by "
     "km without stations, one signalling system over the whole track"),
    (r"ratings\.(substations|breakers|conductor_types|conductors):empty$", "supply ratings are optional parts: no "
     "rated substations, no breaker settings, no conductor ratings (those checks are then not made, docs/supply.md)"),
    (r"ratings\..*(_loss_kw|groups_out|fault_resistance_ohm):zero$", "0 is the documented default: no losses "
     "stated, every group in service, a bolted fault"),
    (r"return\.id:empty$", "an empty id is no id: the return services take the default id"),
    (r"station_patterns\.yaml:timetable\.patterns\[\d+\]\.stops\[\d+\]\.stop:", "a stop on a platform is "
     "identified by its platform (the scenario's station); its stop text is a label the station scenario does not "
     "check against the station's name (noted for the stations module)"),
    (r"feed/stop_times\.txt:row \d+\.arrival_time:empty$", "GTFS allows an empty arrival_time where the "
     "departure_time is given: the departure stands for both"),
    (r"signalling\.constraints\[\d+\]\.until_s:huge$", "a constraint that ends after the run holds for the whole "
     "run"),
    (r"feed/stops\.txt:row \d+\.(stop_lat|stop_lon):", "GTFS coordinates are not read: stops map to stations by "
     "id or name"),
    (r"feed/stops\.txt:row \d+\.stop_name:", "the scenario maps this stop by its stop_id (timetable.gtfs.stops), "
     "so its name is not read"),
    (r"feed/calendar\.txt:row \d+\.(monday|wednesday|thursday|friday|saturday|sunday):", "only the flag of the "
     "service date's weekday (Tuesday 2026-12-15) is read"),
    (r"feed/calendar\.txt:row 3\.", "row 3 is the weekend service WE, which does not run on a Tuesday whatever its "
     "dates"),
    (r"feed/(trips|stop_times)\.txt:row \d+\.(service_id|trip_id):", "the row no longer belongs to a trip that "
     "runs on the date (a service no calendar runs, a trip_id not in trips.txt): it is not read, like the feed's "
     "other dates, and the other trip still runs"),
    (r"feed/trips\.txt:row \d+\.route_id:", "route_id selects a vehicle or track only where timetable.gtfs maps "
     "routes; this scenario maps direction_id and names one vehicle"),
    (r"feed/(stop_times|calendar|stops|trips)\.txt:unexpected_column:extra_key$", "GTFS allows extra columns; "
     "they are not read"),
    (r"feed/stop_times\.txt:row \d+\.departure_time:empty$", "an empty departure_time where the arrival_time is "
     "given: the arrival stands for both (as an empty arrival_time)"),
    (r"feed/stop_times\.txt:row (4|6)\.stop_sequence:huge$", "stop_sequence need only increase along a trip: 1e30 "
     "at a trip's last stop keeps its order (an integer, not NaN or infinity)"),
    (r"gtfs\.yaml:timetable\.gtfs\.tracks:extra_key$", "a track for a direction_id or route_id that no trip of the "
     "date has is not used"),
    (r"outages:duplicated$", "the same substation out over the same interval twice is one outage (a substation is "
     "out while any of its intervals covers the time)"),
    (r"outages:empty$", "no outages: the default"),
    (r"outages\[\d+\]\.(from_s|to_s):number$", "a clock time may be given in seconds"),
    (r"outages\[\d+\]\.to_s:empty$", "an empty time is no time: the outage lasts to the end of the run"),
    (r"services\.csv:row \d+\.min_dwell_s:empty$", "an empty min_dwell_s is the default minimum dwell "
     "(docs/formats.md, the CSV form)"),
    # from the sweep of the files added since (issue 20): the dense and eco peaks, the station hour, the station
    # patterns, every topology
    (r"(gradients|paralleling_posts|signalling\.tracks|track_graph\.signals|track_graph\.platforms):empty$",
     "an optional part left out of a topology read alone: a level line, no paralleling posts, no signalled "
     "tracks (a scenario with signalling enabled on it and more than one run is warned that no block spaces "
     "its trains; constraints on it are an error), a station area without signals or platforms (a station "
     "scenario naming one is an error at its itinerary or stop)"),
    (r"profile\.stops:empty$", "a run without intermediate stops: non-stop from origin to destination"),
    (r"station_services\[\d+\]\.stops:empty$", "a station service that passes through without stopping (the "
     "default of station_services[].stops)"),
    (r"station_patterns\.yaml:timetable\.(services|patterns):empty$", "the timetable's other part remains (a "
     "station timetable of patterns only, or of services only)"),
    (r"station_patterns\.yaml:timetable\.services\[\d+\]\.stops\[\d+\]\.stop:", "as for the patterns' stops: a "
     "stop on a platform is identified by its platform; its stop text is a label"),
    (r"(firenze_station_hour|station_patterns)\.yaml:station:number$", "the station's label in the outputs (stop "
     "names '7.5 3' for platform 3): any safe name"),
    (r"interlocking\.(approach_m|departure_lead_s|terminal_hold_s|route_setting_s):zero$", "0 lies in the "
     "field's documented range: no approach locking, routes set at the departure time, no terminal hold, "
     "routes set at once"),
    (r"patterns\[\d+\]\.stops\[0\]\.departure:zero$", "a pattern's first stop departs at offset 0 (the "
     "pattern's times are offsets from each departure)"),
    (r"track_graph\.platforms\[\d+\]\.from_m:zero$", "a platform starting at the start of its section (0 m lies "
     "in 0 .. the section's length)"),
    (r"track_graph\.sections\[\d+\]\.electrical_section:number$", "an electrical section's label: the section "
     "becomes a contact-line section of its own, insulated from its neighbours; one left without a feed is an "
     "error (railnet.stations.power), the mutated one is fed from the line at its boundary"),
    (r"patterns\[\d+\]\.return\.offset:number$", "the return services depart 7.5 s after the outbound "
     "repetitions: a shift in the field's range"),
    (r"units\[\d+\]\.name:(empty|hostile)$", "a unit's name is a label shown as text only (the units give the "
     "adhesive fraction; their masses and lengths must add up to the train's)"),
    (r"units:empty$", "a vehicle without units: its adhesive fraction is motored_mass_fraction or 1 (the "
     "default)"),
    (r"signalling\.constraints:empty$", "no red signals, restrictions or emergency stops: the default"),
    (r"signalling\.driver\.reaction_s:zero$", "0 lies in the field's range 0 .. 60 s: a driver (or ATO) reacting "
     "at once"),
    (r"timetable\.patterns\[\d+\]\.every:number$", "a service every 7.5 s is warned ('closer than any "
     "railway's headway ... check the unit'); the signalling holds such trains at their departure, as the dense "
     "peak's are held"),
]


def accepted_reason(case_id: str) -> str | None:
    """The listed reason why the accepted mutant ``case_id`` is legitimate (None: none listed)."""
    return next((why for pattern, why in ACCEPTED if re.search(pattern, case_id)), None)


def sample(mutants: list[Mutant], n: int, seed: int = 12, per_file: int = 2) -> list[Mutant]:
    """A seeded sample: every whole-file mutation of one file, ``per_file`` mutants of every mutated file (so that
    each bundled file is in it), the rest drawn from all."""
    rng = random.Random(seed)
    broken = [m for m in mutants if not m.loc or m.kind == "duplicate_key"]
    keep = [m for m in broken if m.source in {broken[0].source}]
    taken = {id(m) for m in keep}
    for src in dict.fromkeys(m.source for m in mutants):
        pool = [m for m in mutants if m.source == src and id(m) not in taken]
        for m in rng.sample(pool, min(per_file, len(pool))):
            keep.append(m)
            taken.add(id(m))
    rest = [m for m in mutants if id(m) not in taken]
    return keep + rng.sample(rest, max(0, min(n - len(keep), len(rest))))


def shard(mutants: list[Mutant], spec: str) -> list[Mutant]:
    """Shard ``K/N`` (1-based) of the mutants: every N-th from the K-th, so each shard spans every file."""
    k, n = (int(x) for x in spec.split("/"))
    if not 1 <= k <= n:
        raise ValueError(f"shard must be K/N with 1 <= K <= N, got {spec!r}")
    return mutants[k - 1::n]


# --------------------------------------------------------------------------------------------------------------
# running a mutant
# --------------------------------------------------------------------------------------------------------------

_LINE = re.compile(r"^(?P<file>[^\n]*?\.(?:yaml|csv|txt)): (?P<path>[^:\n]*): (?P<msg>.*)$", re.M)


def write(m: Mutant, directory: Path) -> Path:
    """Write the mutant under its original name (so that its references resolve to the bundled files); for an
    EXTRA_SETS file, with the rest of its set around it. Returns the file to validate."""
    if m.entry is None:
        p = directory / m.name
        p.write_bytes(m.content)
        return p
    import shutil

    shutil.copytree(REPO / EXTRA, directory, dirs_exist_ok=True)
    (directory / Path(m.source).relative_to(EXTRA)).write_bytes(m.content)
    return directory / m.entry


def _related(path: str, want: str) -> bool:
    return path == want or path.startswith(want + ".") or path.startswith(want + "[")


def classify(m: Mutant, exit_code: int | None, output: str, crashed: bool = False) -> str:
    """Outcome of one case (see the module docstring)."""
    if crashed or "Traceback" in output or exit_code not in (0, 2):
        return "traceback"
    if exit_code == 0:
        return "valid"
    if m.table:  # a CSV/GTFS file: a line naming it, or the timetable of the scenario that reads it
        for g in _LINE.finditer(output):
            if g.group("file").endswith(m.name) or (g.group("file").endswith(str(m.entry))
                                                    and g.group("path").startswith("timetable")):
                return "named"
            # an error in the feed's other file about the changed cell ("unknown stop 'abc'")
            shown = [ast.literal_eval(x) for x in (m.value, m.old) if x]  # a trip/stop id is shown unquoted
            if any(x in g.group("msg") or x in g.group("path") for x in shown):
                return "named"
            # the feed's other file about what the changed file no longer gives ("stop_id FSMN: not in stops.txt")
            if any(g.group("file").endswith(c) for c in EXTRA_SETS[str(m.entry)]) and m.name in g.group("msg"):
                return "named"
        if not m.loc and re.search(rf"{re.escape(m.name)}: ", output):
            return "named"
        return "unnamed"
    want = format_loc(m.loc)
    for g in _LINE.finditer(output):
        if m.entry is not None and any(g.group("file").endswith(c) for c in EXTRA_SETS[m.entry]) and (
                want in g.group("msg") or format_loc(m.loc[:-1]) in g.group("msg")):
            return "named"  # a companion file's error naming the scenario field ("in timetable.gtfs.tracks")
        if not g.group("file").endswith(m.name):
            continue
        path = g.group("path")
        if not m.loc or (m.kind == "duplicate_key" and path == want):
            return "named"
        if _related(path, want) or any(_related(path, n) or path == n for n in m.neighbours):
            return "named"
        # a missing or emptied entry is reported at its container ("runs: required ..."); a rule between fields
        # ("give exactly one of max_force_kn or max_deceleration_mps2") at their parent, naming the field
        if m.kind in ("missing", "empty") and _related(want, path) and path:
            return "named"
        parent = format_loc(m.loc[:-1])
        if path == parent and isinstance(m.loc[-1], str) and m.loc[-1] in g.group("msg"):
            return "named"
        # a renamed id breaks the references to it: "unknown track '1', expected one of ['7.5', '2']"
        if m.kind in ("number", "hostile", "empty") and m.value and m.value in g.group("msg"):
            return "named"
        # ... or the references to the old one: "unknown section 'P1' in port 'P1:end'" (section P1 renamed)
        if m.kind in ("number", "hostile", "empty", "null", "as_list") and m.old and m.old in g.group("msg"):
            return "named"
        # a removed or emptied entry named by what now lacks it: "unknown vehicle 'e464'" (vehicles.e464
        # removed), "give at least one run, or a timetable" (timetable removed), "has no feed: no feeder"
        # (feeders emptied)
        if m.kind in ("missing", "empty") and isinstance(m.loc[-1], str) and re.search(
                rf"\b{re.escape(m.loc[-1].rstrip('s') if len(m.loc[-1]) > 3 else m.loc[-1])}", g.group("msg")):
            return "named"
    if not m.loc and re.search(rf"{re.escape(m.name)}: ", output):
        return "named"
    return "unnamed"


def validate_in_process(path: Path) -> tuple[int | None, str, bool]:
    """``railnet validate PATH`` through typer's CliRunner: (exit code, stdout+stderr, raised)."""
    from typer.testing import CliRunner

    from cli import app

    res = CliRunner().invoke(app, ["validate", str(path)])
    crashed = res.exception is not None and not isinstance(res.exception, SystemExit)
    out = res.output
    if crashed:
        import traceback

        out += "Traceback\n" + "".join(traceback.format_exception(res.exception))
    return res.exit_code, out, crashed


class _Timeout(BaseException):
    """Raised in a sweep child when a case overruns (a BaseException: CliRunner must not swallow it)."""


def _on_alarm(signum: int, frame: Any) -> None:
    raise _Timeout


def _child(batch: list[tuple[int, Mutant]], directory: Path, w: int, timeout_s: float, mem_bytes: int) -> None:
    """Run a batch of cases in a forked child with an address-space limit; one "index outcome" line per case."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
    signal.signal(signal.SIGALRM, _on_alarm)
    for k, m in batch:
        d = directory / str(k)
        d.mkdir(parents=True, exist_ok=True)
        outcome = "traceback"
        try:
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
            ec, out, crashed = validate_in_process(write(m, d))
            signal.setitimer(signal.ITIMER_REAL, 0)
            outcome = "memory" if crashed and "MemoryError" in out else classify(m, ec, out, crashed)
        except _Timeout:
            outcome = "timeout"
        except MemoryError:
            outcome = "memory"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        os.write(w, f"{k} {outcome}\n".encode())


def sweep(mutants: list[Mutant], directory: Path, timeout_s: float = 30.0, mem_bytes: int = 2 << 30,
          batch: int = 50) -> dict[str, list[str]]:
    """Outcome -> case ids. Cases run in forked children (``batch`` cases each), limited in address space and,
    per case, in time; a child that dies or stops answering costs only its current case."""
    import select

    import cli  # noqa: F401  (imported once here, not in every child)
    import railnet.io.loader  # noqa: F401
    import railnet.scenario  # noqa: F401
    import railnet.signalling.frame  # noqa: F401
    import railnet.stations.load  # noqa: F401  (station scenarios)

    res: dict[str, list[str]] = {}
    pending = list(enumerate(mutants))
    while pending:
        todo, pending = pending[:batch], pending[batch:]
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # child
            os.close(r)
            try:
                _child(todo, directory, w, timeout_s, mem_bytes)
            finally:
                os._exit(0)
        os.close(w)
        done: set[int] = set()
        buf = b""
        killed = False
        while True:
            ready, _, _ = select.select([r], [], [], timeout_s + 10.0)
            if not ready:  # no answer: the current case hangs outside Python's reach
                os.kill(pid, signal.SIGKILL)
                killed = True
                break
            chunk = os.read(r, 4096)
            if not chunk:
                break
            buf += chunk
            *lines, buf = buf.split(b"\n")
            for line in lines:
                k, outcome = line.decode().split()
                done.add(int(k))
                res.setdefault(outcome, []).append(mutants[int(k)].case_id)
        os.close(r)
        _, status = os.waitpid(pid, 0)
        rest = [(k, m) for k, m in todo if k not in done]
        if rest:  # the first unanswered case ended the child
            k, m = rest[0]
            outcome = "timeout" if killed else ("memory" if os.WIFSIGNALED(status) else "traceback")
            res.setdefault(outcome, []).append(m.case_id)
            pending = rest[1:] + pending
    return res


def validate_forked(m: Mutant, directory: Path, timeout_s: float = 30.0, mem_bytes: int = 2 << 30) -> str:
    """Outcome of one mutant in a forked child limited in address space and time."""
    out = sweep([m], directory, timeout_s=timeout_s, mem_bytes=mem_bytes)
    return next(iter(out))


def run_subprocess(scenario: Path, out_dir: Path, until_s: float = 60.0, timeout_s: float = 120.0,
                   mem_bytes: int = 3 << 30) -> tuple[int | None, str]:
    """``railnet run SCENARIO --out OUT --until UNTIL --no-plot`` in a subprocess limited in memory and time;
    exit code None when it had to be killed."""
    def limits() -> None:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))

    cmd = [sys.executable, "-c", "import sys; from cli import main; sys.argv[0] = 'railnet'; main()",
           "run", str(scenario), "--out", str(out_dir), "--until", str(until_s), "--no-plot", "--format", "csv"]
    try:
        proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=timeout_s, preexec_fn=limits,
                              env={**os.environ, "PYTHONPATH": str(REPO)})
    except subprocess.TimeoutExpired as exc:
        return None, f"timeout after {timeout_s} s: {exc.stderr or ''}"
    return proc.returncode, proc.stdout + proc.stderr


if __name__ == "__main__":  # python tests/hardening/mutation.py [OUT.json]: the full sweep's outcome counts
    # (SWEEP_TIMEOUT: seconds per case, default 30; MUTATION_SHARD=K/N: one shard of it)
    import json
    import tempfile

    sys.path.insert(0, str(REPO))
    ms = all_mutants()
    if os.environ.get("MUTATION_SHARD"):
        ms = shard(ms, os.environ["MUTATION_SHARD"])
    with tempfile.TemporaryDirectory() as tmp:
        result = sweep(ms, Path(tmp), timeout_s=float(os.environ.get("SWEEP_TIMEOUT", "30")))
    print(json.dumps({k: len(v) for k, v in sorted(result.items())}, indent=1))
    if len(sys.argv) > 1:
        Path(sys.argv[1]).write_text(json.dumps(result, indent=1))
