"""Decision variables of timetable optimisation, their bounds, and the headway constraints (pure, no simulation).

A candidate changes each scheduled service (or each pattern leg: every service of the leg alike) by

- ``offset_s``: a shift of the whole service [s] (whole seconds);
- ``dwell_s``: an extra dwell at each intermediate stop [s] (whole seconds; negative shortens it, never below
  the stop's minimum dwell); everything after the stop moves by it;
- ``coasting_pct``: a running-time supplement [%] on every section, spent by coasting (the driver spends what
  the schedule leaves); every later time moves by it (a punctuality cost against the base timetable);
- ``braking_mps2``: the service braking deceleration [m/s2] (``style.braking_deceleration_mps2``).

Headways: for two services on the same track, the follower (later in the base timetable) must enter every
timing point they share (arrival; its origin: departure) at least ``H`` after the leader has left it (departure;
the leader's destination: arrival). Between two timing points both services run to their schedules, so their
time separation, linear between the points, is smallest at one of them. ``repair`` pushes a follower later by
what it lacks (in base order, one pass); a candidate whose repair leaves a bound is rejected.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from railnet.errors import InputError, Problem
from railnet.model.scenario import Run, StopSpec, TimetableProfile
from railnet.model.timetable import DrivingStyle, format_clock

VAR_KINDS = ("offsets", "dwell", "coasting", "braking")
VAR_ALIASES = {"style": ("coasting", "braking"), "offset": ("offsets",), "dwells": ("dwell",)}
DEFAULT_BOUNDS = {"offsets": (-120.0, 120.0), "dwell": (0.0, 60.0), "coasting": (0.0, 5.0), "braking": (0.4, 0.9)}
UNITS = {"offsets": "s", "dwell": "s", "coasting": "%", "braking": "m/s2"}
BRAKING_STEP_MPS2 = 0.05  # styles on a grid: services with the same style share their section plans
COASTING_STEP_PCT = 0.5
DEFAULT_HEADWAY_S = 180.0  # without a block layout: a stated minimum line headway (3 min)
_PATTERN_ID = re.compile(r"^(?P<leg>.+)_\d{4}(\d{2})?$")


@dataclass(frozen=True)
class Service:
    """A scheduled service of the base scenario: its run index and timing points (s from midnight)."""

    index: int
    id: str
    group: str
    track: str
    vehicle: str
    stations: tuple[str, ...]
    arrival_s: tuple[float, ...]  # nan at the origin
    departure_s: tuple[float, ...]  # nan at the destination
    min_dwell_s: tuple[float, ...]  # 0 at origin and destination

    @property
    def n_stops(self) -> int:
        """Intermediate stops."""
        return len(self.stations) - 2


@dataclass(frozen=True)
class Change:
    """What a candidate does to one service (see the module docstring)."""

    offset_s: float = 0.0
    dwell_s: tuple[float, ...] = ()
    coasting_pct: float = 0.0
    braking_mps2: float | None = None


@dataclass(frozen=True)
class Variable:
    kind: str
    group: str
    stop: int = -1  # intermediate stop index for dwell
    lo: float = 0.0
    hi: float = 0.0

    @property
    def name(self) -> str:
        return f"{self.group}.{self.kind}" + (f"[{self.stop}]" if self.stop >= 0 else "")


@dataclass
class TimetableProblem:
    """The optimisation problem: services, variables, headways per track, bounds."""

    services: list[Service]
    variables: list[Variable]
    headway_s: dict[str, float]
    headway_source: dict[str, str]
    bounds: dict[str, tuple[float, float]]
    base_braking_mps2: dict[str, float] = field(default_factory=dict)  # per service id

    def x0(self) -> np.ndarray | None:
        """The base timetable as a point (None when the bounds exclude it)."""
        x = np.array([self.base_value(v) for v in self.variables], dtype=float)
        ok = all(v.lo <= xi <= v.hi for v, xi in zip(self.variables, x, strict=True))
        return x if ok else None

    def base_value(self, v: Variable) -> float:
        if v.kind == "braking":
            return min(self.base_braking_mps2[s.id] for s in self.services if s.group == v.group)
        return 0.0

    def integrality(self) -> np.ndarray:
        return np.array([v.kind in ("offsets", "dwell") for v in self.variables])


def parse_vars(text: str) -> tuple[str, ...]:
    """``offsets,dwell,style`` -> kinds; ``style`` is coasting and braking."""
    out: list[str] = []
    for raw in text.split(","):
        name = raw.strip().lower()
        if not name:
            continue
        kinds = VAR_ALIASES.get(name, (name,))
        for k in kinds:
            if k not in VAR_KINDS:
                raise InputError.single("--vars", "", f"unknown variable {raw.strip()!r}, expected some of "
                                                      f"{', '.join(VAR_KINDS)} or style (coasting and braking)")
            if k not in out:
                out.append(k)
    if not out:
        raise InputError.single("--vars", "", "give at least one of offsets, dwell, coasting, braking, style")
    return tuple(out)


def parse_bounds(items: Sequence[str]) -> dict[str, tuple[float, float]]:
    """``KIND=LO:HI`` items over the defaults; LO <= HI, finite."""
    out = dict(DEFAULT_BOUNDS)
    for item in items:
        for part in item.split(","):
            part = part.strip()
            if not part:
                continue
            m = re.fullmatch(r"([a-z_]+)\s*=\s*([^:]+):(.+)", part)
            if m is None:
                raise InputError.single("--bounds", "", f"expected KIND=LO:HI (e.g. offsets=-120:120), got {part!r}")
            kind = VAR_ALIASES.get(m.group(1), (m.group(1),))[0]
            if kind not in VAR_KINDS:
                raise InputError.single("--bounds", kind, f"unknown variable, expected one of {', '.join(VAR_KINDS)}")
            try:
                lo, hi = float(m.group(2)), float(m.group(3))
            except ValueError:
                raise InputError.single("--bounds", kind, f"LO and HI must be numbers, got {part!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise InputError.single("--bounds", kind, f"LO and HI must be finite, got {part!r}")
            if lo > hi:
                raise InputError.single("--bounds", kind, f"empty bounds: LO {lo:g} > HI {hi:g}")
            if kind == "braking" and not (0 < lo and hi <= 3):
                raise InputError.single("--bounds", kind, f"braking deceleration must be in (0, 3] m/s2, got {part!r}")
            if kind == "coasting" and not (0 <= lo and hi <= 100):
                raise InputError.single("--bounds", kind, f"coasting supplement must be in [0, 100] %, got {part!r}")
            out[kind] = (lo, hi)
    return out


def scheduled_services(runs: Sequence[Run], per: str) -> list[Service]:
    """The scheduled runs as services; ``per``: ``service`` (each its own group) or ``pattern`` (a pattern leg
    ``ID_HHMM`` is group ``ID``; other services their own)."""
    out = []
    for i, r in enumerate(runs):
        p = r.profile
        if not isinstance(p, TimetableProfile) or not p.scheduled:
            continue
        st = [p.origin] + [s.station for s in p.stops] + [p.destination]
        arr = [math.nan] + [_f(s.arrival_s) for s in p.stops] + [_f(p.arrival_s)]
        dep = [float(r.depart_s)] + [_f(s.departure_s) for s in p.stops] + [math.nan]
        for j in range(1, len(st) - 1):  # fill a missing time from the other and the minimum dwell (as the loader)
            if math.isnan(arr[j]) and not math.isnan(dep[j]):
                arr[j] = dep[j] - p.stops[j - 1].dwell_s
            if math.isnan(dep[j]) and not math.isnan(arr[j]):
                dep[j] = arr[j] + p.stops[j - 1].dwell_s
        dwell = [0.0] + [float(s.dwell_s) for s in p.stops] + [0.0]
        m = _PATTERN_ID.match(r.id)
        group = m.group("leg") if per == "pattern" and m else r.id
        out.append(Service(i, r.id, group, r.track, r.vehicle, tuple(st), tuple(arr), tuple(dep), tuple(dwell)))
    return out


def _f(x: float | None) -> float:
    return math.nan if x is None else float(x)


def build_problem(runs: Sequence[Run], kinds: Sequence[str], bounds: dict[str, tuple[float, float]], per: str,
                  headway_s: dict[str, float], headway_source: dict[str, str], base_braking: dict[str, float],
                  only: Sequence[str] | None = None, source: str = "scenario") -> TimetableProblem:
    """Variables for ``kinds`` over the scheduled services (``only``: these service ids or groups)."""
    services = scheduled_services(runs, per)
    if not services:
        raise InputError.single(source, "timetable", "no scheduled service to optimise: give a timetable "
                                                     "(services, patterns, CSV or GTFS) with scheduled times")
    if only:
        known = {s.id for s in services} | {s.group for s in services}
        bad = [x for x in only if x not in known]
        if bad:
            raise InputError.single("--services", "", f"unknown service {bad[0]!r}, expected service ids or "
                                                      f"pattern legs of {source}: {sorted(known)[:12]}")
    groups: dict[str, list[Service]] = {}
    for s in services:
        groups.setdefault(s.group, []).append(s)
    for ss in groups.values():
        if len({s.n_stops for s in ss}) > 1:  # a pattern leg with different stopping patterns: one per service
            for s in ss:
                services[services.index(s)] = replace(s, group=s.id)
    groups = {}
    for s in services:
        groups.setdefault(s.group, []).append(s)
    variables: list[Variable] = []
    for g, ss in groups.items():
        if only and g not in only and not any(s.id in only for s in ss):
            continue
        for k in kinds:
            lo, hi = bounds[k]
            if k == "offsets":
                lo = max(lo, -min(s.departure_s[0] for s in ss))  # no departure before midnight
                if lo > hi:
                    raise InputError.single("--bounds", "offsets", f"every candidate is infeasible: service "
                                                                   f"{ss[0].id} cannot depart before 00:00")
            if k == "dwell":
                variables += [Variable(k, g, j, lo, hi) for j in range(ss[0].n_stops)]
            else:
                variables.append(Variable(k, g, -1, lo, hi))
    if not variables:
        raise InputError.single("--vars", "", "no decision variable: the chosen services have no intermediate stop "
                                              "for dwell; add offsets or style")
    return TimetableProblem(services, variables, headway_s, headway_source, bounds, dict(base_braking))


# -- candidates -----------------------------------------------------------------------------------------------
def decode(prob: TimetableProblem, x: np.ndarray) -> dict[str, Change]:
    """Per service id, its change (offsets and dwells rounded to whole seconds, styles to their grid)."""
    by_group: dict[str, dict] = {}
    for v, xi in zip(prob.variables, np.asarray(x, dtype=float), strict=True):
        if not math.isfinite(xi):
            raise InputError.single("candidate", v.name, f"must be finite, got {xi}")
        d = by_group.setdefault(v.group, {"dwell": {}})
        xi = min(max(xi, v.lo), v.hi)
        if v.kind == "offsets":
            d["offset_s"] = _whole(xi, v.lo, v.hi)
        elif v.kind == "dwell":
            d["dwell"][v.stop] = _whole(xi, v.lo, v.hi)
        elif v.kind == "coasting":
            d["coasting_pct"] = _grid(xi, COASTING_STEP_PCT, v.lo, v.hi)
        elif abs(xi - prob.base_value(v)) > 1e-9:  # the base value itself: the service's own braking
            d["braking_mps2"] = _grid(xi, BRAKING_STEP_MPS2, v.lo, v.hi)
    out = {}
    for s in prob.services:
        d = by_group.get(s.group)
        if d is None:
            continue
        dw = tuple(d["dwell"].get(j, 0.0) for j in range(s.n_stops)) if d["dwell"] else ()
        b = d.get("braking_mps2")
        if b is not None and abs(b - prob.base_braking_mps2.get(s.id, math.nan)) < 1e-9:
            b = None
        out[s.id] = Change(d.get("offset_s", 0.0), dw, d.get("coasting_pct", 0.0), b)
    return out


def _whole(x: float, lo: float, hi: float) -> float:
    """The nearest whole second inside [lo, hi] (x itself when none is)."""
    r = float(round(x))
    if r < lo:
        r = float(math.ceil(lo))
    if r > hi:
        r = float(math.floor(hi))
    return r if lo <= r <= hi else x


def _grid(x: float, step: float, lo: float, hi: float) -> float:
    g = round(round(x / step) * step, 6)
    return float(min(max(g, lo), hi)) if lo <= g <= hi else float(min(max(x, lo), hi))


def service_times(s: Service, c: Change | None) -> tuple[np.ndarray, np.ndarray]:
    """(arrival, departure) [s] at every timing point of ``s`` after ``c`` (nan where none)."""
    arr, dep = np.array(s.arrival_s), np.array(s.departure_s)
    if c is None or (c.offset_s == 0 and not any(c.dwell_s) and c.coasting_pct == 0):
        return arr, dep
    a, d = arr.copy(), dep.copy()
    d[0] = dep[0] + c.offset_s
    for j in range(1, len(arr)):
        run_s = arr[j] - dep[j - 1]
        a[j] = d[j - 1] + (math.ceil(run_s * (1.0 + c.coasting_pct / 100.0) - 1e-9) if c.coasting_pct else run_s)
        if j < len(arr) - 1:
            extra = c.dwell_s[j - 1] if c.dwell_s else 0.0
            d[j] = a[j] + max(s.min_dwell_s[j], dep[j] - arr[j] + extra)
    return a, d


@dataclass(frozen=True)
class Violation:
    track: str
    leader: str
    follower: str
    station: str
    gap_s: float
    need_s: float

    def __str__(self) -> str:
        return (f"{self.follower} enters {self.station!r} {self.gap_s:.0f} s after {self.leader} left it on track "
                f"{self.track}, minimum headway {self.need_s:.0f} s")


def _pairs(prob: TimetableProblem) -> list[tuple[Service, Service, list[tuple[int, int, str]]]]:
    """(leader, follower, [(leader point, follower point, station)]) on each track, in base order."""
    out = []
    by_track: dict[str, list[Service]] = {}
    for s in prob.services:
        by_track.setdefault(s.track, []).append(s)
    for ss in by_track.values():
        for i, a in enumerate(ss):
            for b in ss[i + 1:]:
                common = [(ja, a.stations.index(st), st) for ja, st in enumerate(a.stations) if st in b.stations]
                common = [(ja, b.stations.index(st), st) for ja, _, st in common]
                if not common:
                    continue
                ja, jb, _ = common[0]
                if _enter(b, jb, *_base(b)) < _enter(a, ja, *_base(a)):
                    a_, b_ = b, a
                    common = [(y, x, st) for x, y, st in common]
                else:
                    a_, b_ = a, b
                out.append((a_, b_, common))
    order = {s.id: k for k, s in enumerate(sorted(prob.services, key=lambda s: s.departure_s[0]))}
    out.sort(key=lambda t: (order[t[1].id], order[t[0].id]))
    return out


def _base(s: Service) -> tuple[np.ndarray, np.ndarray]:
    return np.array(s.arrival_s), np.array(s.departure_s)


def _enter(s: Service, j: int, a: np.ndarray, d: np.ndarray) -> float:
    return float(d[j]) if j == 0 else float(a[j])


def _leave(s: Service, j: int, a: np.ndarray, d: np.ndarray) -> float:
    return float(a[j]) if j == len(s.stations) - 1 else float(d[j])


def violations(prob: TimetableProblem, changes: dict[str, Change]) -> list[Violation]:
    """Every headway a timetable breaks (empty: feasible)."""
    times = {s.id: service_times(s, changes.get(s.id)) for s in prob.services}
    out = []
    for a, b, common in _pairs(prob):
        h = prob.headway_s[a.track]
        for ja, jb, st in common:
            gap = _enter(b, jb, *times[b.id]) - _leave(a, ja, *times[a.id])
            if gap < h - 1e-6:
                out.append(Violation(a.track, a.id, b.id, st, gap, h))
    return out


def repair(prob: TimetableProblem, changes: dict[str, Change]) -> dict[str, Change] | None:
    """The candidate with each follower pushed later by what its headways lack (one pass in base order), or
    None when a pushed service leaves its offset bounds (rejected)."""
    out = dict(changes)
    times = {s.id: service_times(s, out.get(s.id)) for s in prob.services}
    pairs = _pairs(prob)
    by_follower: dict[str, list] = {}
    for a, b, common in pairs:
        by_follower.setdefault(b.id, []).append((a, common))
    lo, hi = prob.bounds["offsets"]
    for s in sorted(prob.services, key=lambda s: s.departure_s[0]):
        need = 0.0
        for a, common in by_follower.get(s.id, []):
            h = prob.headway_s[s.track]
            for ja, jb, _ in common:
                need = max(need, _leave(a, ja, *times[a.id]) + h - _enter(s, jb, *times[s.id]))
        if need > 1e-6:
            c = out.get(s.id, Change())
            c = replace(c, offset_s=c.offset_s + math.ceil(need - 1e-6))
            if not lo - 1e-9 <= c.offset_s <= hi + 1e-9:
                return None
            out[s.id] = c
            times[s.id] = service_times(s, c)
    return out


def check_feasible(prob: TimetableProblem, changes: dict[str, Change]) -> list[str]:
    """Every headway and bound a timetable breaks, as messages (empty: feasible)."""
    msgs = [str(v) for v in violations(prob, changes)]
    b = prob.bounds
    for sid, c in changes.items():
        s = next(x for x in prob.services if x.id == sid)
        if not b["offsets"][0] - 1e-9 <= c.offset_s <= b["offsets"][1] + 1e-9:
            msgs.append(f"{sid}: offset {c.offset_s:g} s outside {b['offsets']}")
        a, d = service_times(s, c)
        for j, extra in enumerate(c.dwell_s):
            if not b["dwell"][0] - 1e-9 <= extra <= b["dwell"][1] + 1e-9:
                msgs.append(f"{sid}: dwell change {extra:g} s outside {b['dwell']}")
            if d[j + 1] - a[j + 1] < s.min_dwell_s[j + 1] - 1e-9:
                msgs.append(f"{sid}: dwell at {s.stations[j + 1]!r} below its minimum {s.min_dwell_s[j + 1]:g} s")
        if c.braking_mps2 is not None and not b["braking"][0] - 1e-9 <= c.braking_mps2 <= b["braking"][1] + 1e-9:
            msgs.append(f"{sid}: braking {c.braking_mps2:g} m/s2 outside {b['braking']}")
        if not b["coasting"][0] - 1e-9 <= c.coasting_pct <= b["coasting"][1] + 1e-9 and c.coasting_pct != 0:
            msgs.append(f"{sid}: coasting {c.coasting_pct:g} % outside {b['coasting']}")
        if d[0] < 0:
            msgs.append(f"{sid}: departs before 00:00")
    return msgs


def base_problems(prob: TimetableProblem, source: str) -> list[Problem]:
    """The base timetable's own headway breaches (the optimiser starts from a feasible timetable)."""
    return [Problem(source, "timetable", f"the base timetable breaks a headway: {v}; give a smaller "
                                         f"--min-headway-s or fix the timetable") for v in violations(prob, {})]


# -- applying a candidate to the runs -------------------------------------------------------------------------
def apply_changes(runs: Sequence[Run], services: Sequence[Service], changes: dict[str, Change]) -> list[Run]:
    """The runs with each changed service's scheduled times and style replaced (pure)."""
    by_id = {s.id: s for s in services}
    out = list(runs)
    for sid, c in changes.items():
        s = by_id[sid]
        r = runs[s.index]
        a, d = service_times(s, c)
        p = r.profile
        assert isinstance(p, TimetableProfile)
        stops = [StopSpec(station=st.station, dwell_s=st.dwell_s, arrival_s=float(a[j + 1]),
                          departure_s=float(d[j + 1]), platform=st.platform) for j, st in enumerate(p.stops)]
        prof = p.model_copy(update={"stops": stops, "arrival_s": float(a[-1])})
        style = r.style
        if c.braking_mps2 is not None:
            base = style.model_dump() if style is not None else {}
            base.update(braking_deceleration_mps2=c.braking_mps2, braking_request=None, braking=None)
            style = DrivingStyle(**base)
        out[s.index] = r.model_copy(update={"depart_s": float(d[0]), "profile": prof, "style": style})
    return out


def changes_to_params(changes: dict[str, Change]) -> dict[str, dict]:
    """A JSON-like form of the changes (a sweep case's parameters); unchanged services left out."""
    out = {}
    for sid in sorted(changes):
        c = changes[sid]
        if c == Change() or (c.offset_s == 0 and not any(c.dwell_s) and c.coasting_pct == 0
                             and c.braking_mps2 is None):
            continue
        out[sid] = {"offset_s": c.offset_s, "dwell_s": list(c.dwell_s), "coasting_pct": c.coasting_pct,
                    "braking_mps2": c.braking_mps2}
    return out


def params_to_changes(params: dict[str, dict]) -> dict[str, Change]:
    return {sid: Change(float(d["offset_s"]), tuple(float(x) for x in d["dwell_s"]), float(d["coasting_pct"]),
                        None if d["braking_mps2"] is None else float(d["braking_mps2"])) for sid, d in params.items()}


def describe(c: Change) -> str:
    parts = []
    if c.offset_s:
        parts.append(f"{c.offset_s:+.0f} s")
    if any(c.dwell_s):
        parts.append("dwell " + "/".join(f"{x:+.0f}" for x in c.dwell_s) + " s")
    if c.coasting_pct:
        parts.append(f"coasting +{c.coasting_pct:g} %")
    if c.braking_mps2 is not None:
        parts.append(f"braking {c.braking_mps2:g} m/s2")
    return ", ".join(parts) or "unchanged"


__all__ = ["Change", "TimetableProblem", "Service", "Variable", "apply_changes", "build_problem", "check_feasible",
           "decode", "format_clock", "parse_bounds", "parse_vars", "repair", "scheduled_services", "violations"]
