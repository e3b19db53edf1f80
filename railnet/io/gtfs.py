"""GTFS import: the trips of one service date as timetable services on a topology.

Reads stops.txt, trips.txt, stop_times.txt and calendar.txt and/or calendar_dates.txt of a feed directory.
A trip runs on the date when calendar.txt has it on that weekday within its date range, unless
calendar_dates.txt removes it (exception_type 2), or when calendar_dates.txt adds it (exception_type 1).
GTFS stops map onto topology stations through the scenario's explicit mapping (by stop_id or stop_name),
else by stop_name; an unmatched stop is an error listing the nearest station names of the topology.

Messages name a feed file's rows (``row N``, the header being row 1) and known columns, never a cell's text
(railnet.io.cells).
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import pandas as pd

from railnet.errors import InputError, Problem
from railnet.io.cells import read_error, without_value
from railnet.model.timetable import GtfsImport, Origin, Service, TimetableStop, nearest_names, parse_clock

MAX_GTFS_FILE_BYTES = 200 * 1024 * 1024  # per feed file (stop_times.txt of a national feed is tens of MB)
WEEKDAYS = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")
NEEDED = {"stops.txt": ("stop_id", "stop_name"), "trips.txt": ("route_id", "service_id", "trip_id"),
          "stop_times.txt": ("trip_id", "arrival_time", "departure_time", "stop_id", "stop_sequence"),
          "calendar_dates.txt": ("service_id", "date", "exception_type")}


def _read(folder: Path, name: str, required: bool = True) -> pd.DataFrame | None:
    path = folder / name
    if not path.exists():
        if required:
            raise InputError.single(str(path), "", "file not found (a GTFS feed needs stops.txt, trips.txt, "
                                                   "stop_times.txt and calendar.txt or calendar_dates.txt)")
        return None
    size = path.stat().st_size
    if size > MAX_GTFS_FILE_BYTES:
        raise InputError.single(str(path), "", f"file too large: {size:,} bytes, at most {MAX_GTFS_FILE_BYTES:,}")
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True, encoding="utf-8-sig")
    except pd.errors.EmptyDataError:
        raise InputError.single(str(path), "", "empty file: expected a header and rows") from None
    except (OSError, UnicodeDecodeError, pd.errors.ParserError) as exc:
        raise InputError.single(str(path), "", f"cannot read CSV: {read_error(exc)}") from None
    df.columns = [c.strip() for c in df.columns]
    missing = [c for c in NEEDED.get(name, ()) if c not in df.columns]
    if missing:
        raise InputError.single(str(path), "header", f"missing column(s) {missing}")
    return df


def _is_date(text: str) -> bool:
    """True for a GTFS date YYYYMMDD that is a day of the calendar."""
    try:
        return len(text) == 8 and text.isdigit() and dt.datetime.strptime(text, "%Y%m%d") is not None
    except ValueError:
        return False


def active_service_ids(calendar: pd.DataFrame | None, dates: pd.DataFrame | None, date: str, file: str
                       ) -> set[str]:
    """GTFS service_ids running on ``date`` (YYYYMMDD)."""
    if calendar is None and dates is None:
        raise InputError.single(file, "", "the feed has neither calendar.txt nor calendar_dates.txt")
    active: set[str] = set()
    if calendar is not None:
        day = WEEKDAYS[dt.datetime.strptime(date, "%Y%m%d").weekday()]
        missing = [c for c in ("service_id", "start_date", "end_date", day) if c not in calendar.columns]
        if missing:
            raise InputError.single(file.replace("stop_times", "calendar"), "header", f"missing column(s) {missing}")
        cal_file = file.replace("stop_times", "calendar")
        for n, flag in enumerate(calendar[day], start=2):
            if flag.strip() not in ("0", "1"):
                raise InputError.single(cal_file, f"row {n}.{day}", "must be 0 or 1")
        for col in ("start_date", "end_date"):
            for n, text in enumerate(calendar[col], start=2):
                if not _is_date(text):
                    raise InputError.single(cal_file, f"row {n}.{col}", "must be a day of the calendar YYYYMMDD")
        on = (calendar["start_date"] <= date) & (date <= calendar["end_date"]) & (calendar[day] == "1")
        active |= set(calendar.loc[on, "service_id"])
    if dates is not None and len(dates):
        dates_file = file.replace("stop_times", "calendar_dates")
        for n, (text, kind) in enumerate(zip(dates["date"], dates["exception_type"], strict=True), start=2):
            if not _is_date(text):
                raise InputError.single(dates_file, f"row {n}.date", "must be a day of the calendar YYYYMMDD")
            if kind.strip() not in ("1", "2"):
                raise InputError.single(dates_file, f"row {n}.exception_type", "must be 1 (added) or 2 (removed)")
        rows = dates[dates["date"] == date]
        active |= set(rows.loc[rows["exception_type"] == "1", "service_id"])
        active -= set(rows.loc[rows["exception_type"] == "2", "service_id"])
    return active


def read_gtfs(cfg: GtfsImport, folder: Path, station_names: list[str], scenario_file: str,
              max_trips: int | None = None) -> tuple[list[Service], list[Origin]]:
    """Services of the feed's trips on ``cfg.date``, mapped onto ``station_names``; InputError on problems,
    and (before stop_times.txt is read) when more than ``max_trips`` trips run on the date."""
    stops = _read(folder, "stops.txt")
    trips = _read(folder, "trips.txt")
    assert stops is not None and trips is not None
    st_file, tr_file, stp_file = (str(folder / n) for n in ("stop_times.txt", "trips.txt", "stops.txt"))
    if not (folder / "stop_times.txt").exists():
        _read(folder, "stop_times.txt")  # names the missing file before anything else
    active = active_service_ids(_read(folder, "calendar.txt", False), _read(folder, "calendar_dates.txt", False),
                                cfg.date, st_file)
    for n, tid in enumerate(trips["trip_id"], start=2):  # row 1 is the header
        if not tid.strip():
            raise InputError.single(str(folder / "trips.txt"), f"row {n}.trip_id", "required field is empty")
    dup = trips["trip_id"].duplicated()
    if dup.any():
        n = int(np.flatnonzero(dup.to_numpy())[0])
        first = int(np.flatnonzero((trips["trip_id"] == trips["trip_id"].iloc[n]).to_numpy())[0])
        raise InputError.single(str(folder / "trips.txt"), f"row {n + 2}.trip_id",
                                f"trip_id given twice (first in row {first + 2})")
    trip_row = {tid: n for n, tid in enumerate(trips["trip_id"], start=2)}
    trips = trips[trips["service_id"].isin(active)]
    if trips.empty:
        raise InputError.single(scenario_file, "timetable.gtfs.date", f"no trip of the feed runs on {cfg.date}")
    if max_trips is not None and len(trips) > max_trips:
        raise InputError.single(scenario_file, "timetable.gtfs", f"{len(trips):,} trips of the feed run on "
                                f"{cfg.date}, more than the {max(max_trips, 0):,} runs left within the bound of "
                                "runs per scenario (docs/input_rules.md)")
    times = _read(folder, "stop_times.txt")
    assert times is not None
    problems: list[Problem] = []
    names = dict(zip(stops["stop_id"], stops["stop_name"], strict=True))
    stop_row = {sid: n for n, sid in reversed(list(enumerate(stops["stop_id"], start=2)))}
    used = times[times["trip_id"].isin(set(trips["trip_id"]))]
    used = used.assign(row=np.asarray(used.index, dtype=np.int64) + 2)  # row 1 is the header
    station_of: dict[str, str] = {}
    for sid, n in zip(used["stop_id"], used["row"], strict=True):
        if sid in station_of:
            continue
        name = names.get(sid)
        if name is None:
            problems.append(Problem(st_file, f"row {n}.stop_id", "not in stops.txt"))
            station_of[sid] = sid
            continue
        target = cfg.stops.get(sid) or cfg.stops.get(name) or name
        if target not in station_names:
            problems.append(Problem(stp_file, f"row {stop_row[sid]}.stop_name",
                                    "no station of this name on the topology"
                                    f"{nearest_names(target, station_names)}; map the stop under "
                                    "timetable.gtfs.stops"))  # the topology's names, never the feed's
        station_of[sid] = target
    used = used.assign(seq=pd.to_numeric(used["stop_sequence"], errors="coerce"))
    by_trip: dict[str, list[dict[str, object]]] = {}  # one pass in plain Python, not pandas per trip
    for r in used.to_dict("records"):
        by_trip.setdefault(str(r["trip_id"]), []).append(r)
    services: list[tuple[float, Service, Origin]] = []
    for trip in trips.to_dict("records"):
        tid = trip["trip_id"]
        at = f"row {trip_row[tid]}"
        direction = str(trip.get("direction_id", ""))
        track = cfg.tracks.get(direction) or cfg.tracks.get(trip["route_id"])
        if track is None:
            problems.append(Problem(tr_file, f"{at}.direction_id",
                                    "no track for this trip's direction_id or route_id in timetable.gtfs.tracks "
                                    f"(keys: {sorted(cfg.tracks)})"))
        vehicle = cfg.vehicles.get(trip["route_id"]) or cfg.vehicle
        if vehicle is None:
            problems.append(Problem(tr_file, f"{at}.route_id", "no vehicle for this trip's route_id in "
                                    f"timetable.gtfs.vehicles (keys: {sorted(cfg.vehicles)})"))
        rows = sorted(by_trip.get(tid, []), key=lambda r: r["seq"] if r["seq"] == r["seq"] else -np.inf)
        seq = np.array([r["seq"] for r in rows], dtype=float)
        bad = ~np.isfinite(seq) | (seq != np.round(seq)) | (seq < 0)
        if bad.any():
            problems.append(Problem(st_file, f"row {rows[int(np.flatnonzero(bad)[0])]['row']}.stop_sequence",
                                    "must be a non-negative integer"))
            continue
        if len(set(seq)) != len(seq):
            k = next(k for k in range(1, len(seq)) if seq[k] == seq[k - 1])
            problems.append(Problem(st_file, f"row {rows[k]['row']}.stop_sequence",
                                    f"each stop_sequence once per trip (row {rows[k - 1]['row']} has it too)"))
            continue
        if len(rows) < 2:
            problems.append(Problem(tr_file, f"{at}.trip_id", f"a trip needs at least 2 stop times in stop_times.txt, "
                                                              f"got {len(rows)}"))
            continue
        tstops, paths = [], []
        for k, r in enumerate(rows):
            where = f"row {r['row']}"
            key = "arrival_time"
            try:
                arr = parse_clock(r[key]) if r[key] else None
                key = "departure_time"
                dep = parse_clock(r[key]) if r[key] else None
            except ValueError as exc:
                problems.append(Problem(st_file, f"{where}.{key}", without_value(str(exc))))
                continue
            if k == 0:
                arr, dep = None, dep if dep is not None else arr
            elif k == len(rows) - 1:
                arr, dep = arr if arr is not None else dep, None
            tstops.append(TimetableStop(stop=station_of.get(r["stop_id"], r["stop_id"]), arrival=arr, departure=dep,
                                        min_dwell_s=cfg.min_dwell_s))
            paths.append(where)
        if track is None or vehicle is None or len(tstops) != len(rows):
            continue
        svc = Service(id=tid, vehicle=vehicle, route=track, stops=tstops, style=cfg.style)
        services.append((tstops[0].departure or 0.0, svc, Origin(st_file, "", tuple(paths), id_key="trip_id")))
    if problems:
        raise InputError(problems)
    services.sort(key=lambda x: (x[0], x[1].id))
    return [s for _, s, _ in services], [o for _, _, o in services]
