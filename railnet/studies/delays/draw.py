"""Seeded draws of a delay model (railnet.model.delays) and their application to a scenario before the engine is
built: departures shifted, dwells extended, per-service driver parameters, disturbances added as outages and
temporary speed restrictions. Pure: one (seed, run) gives one perturbation, whatever the machine.

Random streams: run ``k`` of seed ``S`` draws from ``numpy.random.SeedSequence([S, k])``, spawned into one
stream per component (entry, dwell, driver, disturbances), and every component draws its full arrays whatever
the probabilities; so the same (S, k) gives the same delays to the same services for every candidate of an
optimiser (common random numbers) and changing one component's parameters leaves the others' draws alone.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from railnet.errors import InputError, Problem
from railnet.model.delays import (
    DEFAULT_DELAYS,
    MAX_EMPIRICAL_ROWS,
    DelayDistribution,
    DelayModel,
    SpeedRestrictionDisturbance,
    SubstationOutDisturbance,
    lognormal_mu,
)

DRAW_COLUMNS = ["run", "seed", "service_id", "kind", "stop", "value", "unit"]


@dataclass(frozen=True)
class Perturbation:
    """The draws of one run: per service (by run index) its entry delay [s], its dwell extensions [s] per
    intermediate stop, its braking deceleration [m/s2] and coasting supplement [%] (NaN: unchanged), and which
    disturbances happen."""

    seed: int
    run: int
    entry_s: np.ndarray
    dwell_s: list[np.ndarray]
    braking_mps2: np.ndarray
    supplement_pct: np.ndarray
    disturbances: tuple[bool, ...] = ()
    ids: tuple[str, ...] = field(default=())
    stops: tuple[tuple[str, ...], ...] = field(default=())

    def injected_s(self) -> np.ndarray:
        """Delay put into each service [s]: its entry delay plus its dwell extensions."""
        return self.entry_s + np.array([float(d.sum()) for d in self.dwell_s])

    def rows(self, model: DelayModel) -> list[dict[str, Any]]:
        """The draws as table rows (:data:`DRAW_COLUMNS`), only what differs from the timetable."""
        out: list[dict[str, Any]] = []
        base = {"run": self.run, "seed": self.seed}
        for i, sid in enumerate(self.ids):
            if self.entry_s[i] > 0:
                out.append({**base, "service_id": sid, "kind": "entry", "stop": "", "value": float(self.entry_s[i]),
                            "unit": "s"})
            for stop, x in zip(self.stops[i], self.dwell_s[i], strict=True):
                if x > 0:
                    out.append({**base, "service_id": sid, "kind": "dwell", "stop": stop, "value": float(x),
                                "unit": "s"})
            if np.isfinite(self.braking_mps2[i]):
                out.append({**base, "service_id": sid, "kind": "braking_deceleration", "stop": "",
                            "value": float(self.braking_mps2[i]), "unit": "m/s2"})
            if np.isfinite(self.supplement_pct[i]):
                out.append({**base, "service_id": sid, "kind": "coasting_supplement", "stop": "",
                            "value": float(self.supplement_pct[i]), "unit": "%"})
        for k, (on, d) in enumerate(zip(self.disturbances, model.disturbances, strict=True)):
            if on:
                what = (d.substation if isinstance(d, SubstationOutDisturbance)
                        else f"track {d.track} km {d.from_km:g}-{d.to_km:g} at {d.speed_kmh:g} km/h")
                out.append({**base, "service_id": "", "kind": f"disturbance[{k}] {d.kind}", "stop": what,
                            "value": float(d.from_s), "unit": "s (start)"})
        return out


def read_empirical(dist: DelayDistribution, base: Path, where: str) -> np.ndarray:
    """The observed delays [s] of an empirical distribution's CSV (path relative to ``base``): InputError naming
    the file and the row for a missing column, a non-numeric, negative or non-finite value, or no rows."""
    path = Path(dist.csv or "")
    if not path.is_absolute():
        path = base / path
    if not path.is_file():
        raise InputError.single(where, "csv", f"CSV of observed delays {dist.csv!r} not found (relative to {base})")
    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            cols = reader.fieldnames or []
            if dist.column not in cols:
                raise InputError.single(str(path), dist.column, f"no column {dist.column!r}, the CSV has {cols}")
            vals = []
            for k, row in enumerate(reader, start=2):  # line 1 is the header
                text = (row.get(dist.column) or "").strip()
                try:
                    x = float(text)
                except ValueError:
                    raise InputError.single(str(path), f"line {k}.{dist.column}",
                                            f"expected a delay in seconds, got {text!r}") from None
                if not math.isfinite(x) or x < 0:
                    raise InputError.single(str(path), f"line {k}.{dist.column}",
                                            f"a delay must be finite and >= 0 s, got {text!r}")
                vals.append(x)
                if len(vals) > MAX_EMPIRICAL_ROWS:
                    raise InputError.single(str(path), dist.column, f"more than {MAX_EMPIRICAL_ROWS:,} rows")
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError.single(str(path), "", f"cannot read the CSV of observed delays: {exc}") from None
    if not vals:
        raise InputError.single(str(path), dist.column, "no rows: an empirical distribution needs observed delays")
    return np.asarray(vals, dtype=float)


def sample(dist: DelayDistribution, rng: np.random.Generator, n: int, observed: np.ndarray | None) -> np.ndarray:
    """``n`` delays [s]: 0 unless delayed (probability), else a value of the distribution, at most ``max_s``.
    Always draws the uniforms and the values (common random numbers)."""
    hit = rng.random(n) < dist.probability
    if dist.distribution == "exponential":
        mag = rng.exponential(dist.mean_s, n)
    elif dist.distribution == "lognormal":
        mag = rng.lognormal(lognormal_mu(dist.mean_s, dist.sigma), dist.sigma, n)
    elif dist.distribution == "empirical":
        assert observed is not None
        mag = observed[rng.integers(0, len(observed), n)]
    else:
        mag = np.zeros(n)
    if dist.max_s is not None:
        mag = np.minimum(mag, dist.max_s)
    return np.where(hit & (dist.distribution != "none"), mag, 0.0)


@dataclass(frozen=True)
class Sampler:
    """A delay model ready to draw for one scenario: the empirical observations read and the disturbances checked
    against the line."""

    model: DelayModel
    observed: dict[str, np.ndarray]
    files: tuple[str, ...] = ()

    def draw(self, scn: Any, seed: int, run: int) -> Perturbation:
        """The perturbation of run ``run`` of ``seed`` for the scenario's runs (in their order)."""
        runs = scn.spec.runs
        n = len(runs)
        ss = np.random.SeedSequence([int(seed), int(run)])
        g_entry, g_dwell, g_driver, g_dist = (np.random.default_rng(s) for s in ss.spawn(4))
        m = self.model
        entry = sample(m.entry, g_entry, n, self.observed.get("entry"))
        stops = [_stop_names(r) for r in runs]
        flat = sample(m.dwell, g_dwell, sum(len(s) for s in stops), self.observed.get("dwell"))
        cuts = np.cumsum([0, *(len(s) for s in stops)])
        dwell = [flat[cuts[i]:cuts[i + 1]] for i in range(n)]
        u_brake, u_coast = g_driver.random(n), g_driver.random(n)
        drv = m.driver
        brake = np.full(n, np.nan)
        coast = np.full(n, np.nan)
        if drv is not None and drv.braking_deceleration_mps2 is not None:
            lo, hi = drv.braking_deceleration_mps2
            brake = lo + (hi - lo) * u_brake
        if drv is not None and drv.coasting_supplement_percent is not None:
            lo, hi = drv.coasting_supplement_percent
            coast = lo + (hi - lo) * u_coast
        u_dist = g_dist.random(len(m.disturbances))
        happen = tuple(bool(u < d.probability) for u, d in zip(u_dist, m.disturbances, strict=True))
        return Perturbation(int(seed), int(run), entry, dwell, brake, coast, happen,
                            tuple(r.id for r in runs), tuple(stops))


def _stop_names(run: Any) -> tuple[str, ...]:
    return tuple(s.station for s in getattr(run.profile, "stops", []))


def sampler(scn: Any, model: DelayModel | None = None) -> Sampler:
    """A :class:`Sampler` of ``model`` (default: the scenario's ``delays:`` block, else :data:`DEFAULT_DELAYS`)
    for scenario ``scn`` (railnet.scenario.Scenario); InputError for a disturbance the line does not have, a
    speed restriction without signalling, an unreadable empirical CSV, or a station scenario."""
    if getattr(scn, "station", None) is not None:
        raise InputError.single(scn.source, "", "the delays study runs line scenarios (runs or a timetable); "
                                                "station scenarios are not supported")
    m = model if model is not None else (scn.spec.delays or DEFAULT_DELAYS)
    base = Path(scn.source).resolve().parent
    observed, files = {}, []
    for name, d in m.empirical():
        observed[name] = read_empirical(d, base, f"{scn.source}: delays.{name}")
        files.append(str((base / d.csv) if not Path(d.csv or "").is_absolute() else Path(d.csv or "")))
    problems = disturbance_problems(scn, m)
    if problems:
        raise InputError(problems)
    return Sampler(m, observed, tuple(files))


def disturbance_problems(scn: Any, m: DelayModel) -> list[Problem]:
    """Disturbances the scenario cannot have: unknown substation or track, a restriction off the track's
    chainage, a speed restriction without signalling enabled."""
    out = []
    el = scn.topology.line.electrical
    subs = [] if el is None else [s.id for s in el.substations]
    for k, d in enumerate(m.disturbances):
        where = f"delays.disturbances[{k}]"
        if isinstance(d, SubstationOutDisturbance):
            if d.substation not in subs:
                out.append(Problem(scn.source, f"{where}.substation",
                                   f"unknown substation {d.substation!r}, expected one of {subs}"))
        elif isinstance(d, SpeedRestrictionDisturbance):
            if d.track not in scn.topology.track_ids:
                out.append(Problem(scn.source, f"{where}.track",
                                   f"unknown track {d.track!r}, expected one of {scn.topology.track_ids}"))
            length = scn.topology.line.length_km
            for key in ("from_km", "to_km"):
                if getattr(d, key) > length + 1e-9:
                    out.append(Problem(scn.source, f"{where}.{key}",
                                       f"must lie within the line (0..{length:g} km), got {getattr(d, key):g}"))
            sig = scn.spec.signalling
            line_sig = scn.topology.line.signalling
            if sig is None or not sig.enabled or not (line_sig and line_sig.tracks):
                out.append(Problem(scn.source, where, "a speed restriction needs the scenario's signalling "
                                                      "enabled (signalling: {enabled: true}) on a signalled line"))
    return out


def apply(scn: Any, p: Perturbation, model: DelayModel) -> Any:
    """The scenario with perturbation ``p`` applied (a new Scenario; ``scn`` is unchanged).

    - entry delay: the run departs that much later (its scheduled times stay, so it runs late against them);
    - dwell extension at a stop: the stop's minimum dwell becomes its scheduled dwell (departure - arrival; the
      minimum dwell where the stop has no times) plus the extension, so the train stands that much longer than
      planned and leaves late unless it arrived early;
    - driver: the service brakes with the drawn deceleration (replacing its braking style) and coasts with the
      drawn supplement;
    - disturbances that happen are added to the scenario's outages and signalling constraints.
    A perturbation that changes nothing returns ``scn`` itself (so a zero-delay run is the deterministic one)."""
    from railnet.model.outage import Outage
    from railnet.model.signalling import SpeedRestrictionSpec
    from railnet.model.timetable import DrivingStyle

    spec = scn.spec
    runs = list(spec.runs)
    changed = False
    for i, r in enumerate(runs):
        upd: dict[str, Any] = {}
        if p.entry_s[i] > 0:
            upd["depart_s"] = float(r.depart_s + p.entry_s[i])
        ext = p.dwell_s[i]
        if len(ext) and np.any(ext > 0):
            stops = list(r.profile.stops)
            for j, x in enumerate(ext):
                if x > 0:
                    st = stops[j]
                    planned = (st.departure_s - st.arrival_s if st.arrival_s is not None and st.departure_s
                               is not None else st.dwell_s)
                    stops[j] = st.model_copy(update={"dwell_s": float(max(planned, st.dwell_s) + x)})
            upd["profile"] = r.profile.model_copy(update={"stops": stops})
        sty: dict[str, Any] = {}
        if np.isfinite(p.braking_mps2[i]):
            sty.update(braking_deceleration_mps2=float(p.braking_mps2[i]), braking_request=None, braking=None)
        if np.isfinite(p.supplement_pct[i]):
            sty["supplement_percent"] = float(p.supplement_pct[i])
        if sty:
            upd["style"] = (r.style or DrivingStyle()).model_copy(update=sty)
        if upd:
            runs[i] = r.model_copy(update=upd)
            changed = True
    outages = list(spec.outages)
    sig = spec.signalling
    cons = list(sig.constraints) if sig is not None else []
    for on, d in zip(p.disturbances, model.disturbances, strict=True):
        if not on:
            continue
        changed = True
        if isinstance(d, SubstationOutDisturbance):
            outages.append(Outage(substation=d.substation, from_s=d.from_s, to_s=d.to_s))
        else:
            cons.append(SpeedRestrictionSpec(kind="speed_restriction", track=d.track, from_km=d.from_km,
                                             to_km=d.to_km, speed_kmh=d.speed_kmh, direction=d.direction,
                                             from_s=d.from_s, until_s=d.until_s))
    if not changed:
        return scn
    upd_spec: dict[str, Any] = {"runs": runs, "outages": outages}
    if sig is not None:
        upd_spec["signalling"] = sig.model_copy(update={"constraints": cons})
    return replace(scn, spec=spec.model_copy(update=upd_spec))
