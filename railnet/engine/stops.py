"""The ``stops`` table of timetabled runs and their punctuality figures (pure functions of an engine run)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from railnet.model.scenario import Run, TimetableProfile

STOP_COLUMNS = ["service_id", "stop", "platform", "scheduled_arrival_s", "actual_arrival_s", "scheduled_departure_s",
                "actual_departure_s", "delay_s", "departure_delay_s"]
WITHIN_MIN = (1, 3, 5)
#: an arrival this much [s] or more before its scheduled time counts in ``early_arrivals``
EARLY_S = 60.0


def _nan(x: float | None) -> float:
    return np.nan if x is None else float(x)


def stops_table(runs: list[Run], stop_times: list[list[tuple[str, float, float]]], departures_s: list[list[float]]
                ) -> pd.DataFrame:
    """One row per scheduled stop of every scheduled run (origin, intermediate stops, destination).

    ``stop_times[i]`` holds (stop, arrival, end of dwell) for each stop run i reached, in running order;
    ``departures_s[i]`` its actual departures (origin first, then each stop it left). ``delay_s`` is the
    arrival delay (at the origin: the departure delay), negative when early.
    """
    rows: list[dict[str, Any]] = []
    for i, run in enumerate(runs):
        p = run.profile
        if not isinstance(p, TimetableProfile) or not p.scheduled:
            continue
        deps = departures_s[i]
        dep0 = deps[0] if deps else np.nan
        rows.append({"service_id": run.id, "stop": p.origin, "platform": p.origin_platform,
                     "scheduled_arrival_s": np.nan, "actual_arrival_s": np.nan,
                     "scheduled_departure_s": float(run.depart_s), "actual_departure_s": dep0})
        reached = stop_times[i]
        sched = [(s.station, _nan(s.arrival_s), _nan(s.departure_s), s.platform) for s in p.stops]
        sched.append((p.destination, _nan(p.arrival_s), np.nan, p.destination_platform))
        for j, (name, arr, dep, platform) in enumerate(sched):
            a_act = d_act = np.nan
            if j < len(reached):
                assert reached[j][0] == name
                a_act = reached[j][1]
            if j + 1 < len(deps):
                d_act = deps[j + 1]
            rows.append({"service_id": run.id, "stop": name, "platform": platform, "scheduled_arrival_s": arr,
                         "actual_arrival_s": a_act, "scheduled_departure_s": dep, "actual_departure_s": d_act})
    df = pd.DataFrame(rows, columns=STOP_COLUMNS)
    dep_delay = df["actual_departure_s"] - df["scheduled_departure_s"]
    df["departure_delay_s"] = dep_delay
    df["delay_s"] = (df["actual_arrival_s"] - df["scheduled_arrival_s"]).where(df["scheduled_arrival_s"].notna(),
                                                                                dep_delay)
    return df.astype({"delay_s": float, "departure_delay_s": float})


def punctuality(stops: pd.DataFrame) -> dict[str, Any]:
    """Arrival punctuality: shares within 1, 3 and 5 min (early counts as on time), mean and max delay [s], early
    arrivals reported apart (``early_arrivals``: :data:`EARLY_S` or more early; ``mean_earliness_s``: late counted
    as 0), and each service's delay at its terminus (None: it did not get there)."""
    arr = stops[stops["scheduled_arrival_s"].notna()]
    reached = arr[arr["actual_arrival_s"].notna()]
    d = reached["delay_s"].to_numpy(dtype=float)
    out: dict[str, Any] = {"scheduled_arrivals": int(len(arr)), "arrivals": int(len(reached)),
                           "not_reached": int(len(arr) - len(reached))}
    for m in WITHIN_MIN:
        out[f"within_{m}_min"] = float(np.mean(d <= 60.0 * m)) if len(d) else None
    out["mean_delay_s"] = float(d.mean()) if len(d) else None
    out["mean_lateness_s"] = float(np.maximum(d, 0.0).mean()) if len(d) else None
    out["max_delay_s"] = float(d.max()) if len(d) else None
    out["early_arrivals"] = int(np.sum(d <= -EARLY_S))
    out["mean_earliness_s"] = float(np.maximum(-d, 0.0).mean()) if len(d) else None
    term = arr.groupby("service_id", sort=False).tail(1)
    term_d = term["delay_s"].to_numpy(dtype=float)
    out["terminus"] = {"services": int(len(term)), "reached": int(np.isfinite(term_d).sum()),
                       **{f"within_{m}_min": (float(np.mean(term_d[np.isfinite(term_d)] <= 60.0 * m))
                                              if np.isfinite(term_d).any() else None) for m in WITHIN_MIN}}
    out["terminus_delay_s"] = {sid: (None if not np.isfinite(x) else float(x))
                               for sid, x in zip(term["service_id"], term_d, strict=True)}
    return out


def departures(ids: list[str], events: list[Any]) -> list[list[float]]:
    """Actual departures [s] of each run (its ``depart`` events: origin, then each stop), in time order."""
    t: dict[str, list[float]] = {i: [] for i in ids}
    for e in sorted((e for e in events if e.event == "depart"), key=lambda e: e.t_s):
        t[e.train_id].append(float(e.t_s))
    return [t[i] for i in ids]
