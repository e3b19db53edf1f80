"""Results of a simulation: summary, long-format tables read lazily, and writing them per the DESIGN contract.

Tables are held as :class:`railnet.io.tables.TableSource` (a file streamed during the run, or chunks in memory)
and loaded on first access: ``Results.trains`` is a DataFrame sorted by (train_id, t_s), as the public API
promises; ``Results.iter_chunks("trains")`` walks a big table chunk by chunk in the order it was written (time).
The set of tables is open: ``set_table("stops", df)`` adds one, written as ``stops.parquet|csv``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa

from railnet.engine.recorder import STORAGE_DTYPES, SUBSTATION_DTYPES
from railnet.io.rundir import RunFiles, RunStaging, check_run_dir
from railnet.io.tables import FileTable, MemoryTable, TableSource, arrow_schema
from railnet.io.writers import write_table

SUBSTATION_COLUMNS = list(SUBSTATION_DTYPES)
STORAGE_COLUMNS = list(STORAGE_DTYPES)
EVENT_COLUMNS = ["t_s", "train_id", "event", "position_m", "speed_mps", "detail"]
EVENT_DTYPES = {"t_s": "float64", "train_id": "str", "event": "str", "position_m": "float64",
                "speed_mps": "float64", "detail": "str"}
TABLES = ("trains", "substations", "storage", "events")  # written in this order, then any added ones
Drawer = Callable[["Results", Path], list[Path]]  # writes a run's figures into a directory (railnet.report.run_figures)

__all__ = ["EVENT_COLUMNS", "STORAGE_COLUMNS", "SUBSTATION_COLUMNS", "Results", "RunFiles", "check_run_dir"]


def _source(name: str, value: TableSource | pd.DataFrame) -> TableSource:
    if isinstance(value, TableSource):
        return value
    df = value.reset_index(drop=True)
    schema = pa.Schema.from_pandas(df, preserve_index=False).remove_metadata() if len(df.columns) else pa.schema([])
    return MemoryTable(name, schema, [df] if len(df) else [])


class Results:
    """What ``railnet.simulate`` returns: ``summary`` (dict, as summary.json), ``energy`` (per-train ledger) and
    the long-format tables ``trains``, ``substations``, ``storage``, ``events`` (plus any added ones)."""

    def __init__(self, summary: dict[str, Any], tables: Mapping[str, TableSource | pd.DataFrame] | None = None,
                 energy: pd.DataFrame | None = None, **frames: TableSource | pd.DataFrame):
        self.summary = summary
        self.energy = energy if energy is not None else pd.DataFrame()
        self.station: Any = None  # a station run's component (railnet.stations.load.StationParts), for its figures
        self._sources: dict[str, TableSource] = {}
        self._cache: dict[str, pd.DataFrame] = {}
        defaults = {"trains": pd.DataFrame(),
                    "substations": MemoryTable("substations", arrow_schema(SUBSTATION_DTYPES), []),
                    "storage": MemoryTable("storage", arrow_schema(STORAGE_DTYPES), []),
                    "events": MemoryTable("events", arrow_schema(EVENT_DTYPES), [])}
        for name, value in {**defaults, **dict(tables or {}), **frames}.items():
            self.set_table(name, value)

    # -- tables ------------------------------------------------------------------------------------
    @property
    def table_names(self) -> list[str]:
        return list(self._sources)

    def set_table(self, name: str, value: TableSource | pd.DataFrame) -> None:
        """Add or replace table ``name`` (a DataFrame or a streamed source)."""
        if not name.isidentifier() or name in ("summary", "energy"):
            raise ValueError(f"table name must be an identifier other than summary/energy, got {name!r}")
        self._sources[name] = _source(name, value)
        self._cache.pop(name, None)

    def source(self, name: str) -> TableSource:
        return self._sources[name]

    def table(self, name: str) -> pd.DataFrame:
        """Table ``name`` as one DataFrame, loaded on first access and kept."""
        if name not in self._cache:
            self._cache[name] = self._sources[name].read()
        return self._cache[name]

    def iter_chunks(self, name: str, columns: Sequence[str] | None = None) -> Iterator[pd.DataFrame]:
        """Table ``name`` chunk by chunk in write order (time order for the engine's tables), without loading it."""
        return self._sources[name].iter_chunks(columns)

    def __getattr__(self, name: str) -> pd.DataFrame:
        sources = self.__dict__.get("_sources", {})
        if name in sources:
            return self.table(name)
        raise AttributeError(name)

    trains = property(lambda self: self.table("trains"), lambda self, v: self.set_table("trains", v))
    substations = property(lambda self: self.table("substations"), lambda self, v: self.set_table("substations", v))
    storage = property(lambda self: self.table("storage"), lambda self, v: self.set_table("storage", v))
    events = property(lambda self: self.table("events"), lambda self, v: self.set_table("events", v))

    @property
    def stops(self) -> pd.DataFrame:
        """Scheduled against actual times per stop of timetabled runs (empty, with its columns, otherwise)."""
        if "stops" in self._sources:
            return self.table("stops")
        from railnet.engine.stops import STOP_COLUMNS

        return pd.DataFrame(columns=list(STOP_COLUMNS))

    def trains_subset(self, columns: Sequence[str], train_ids: Sequence[str] | None = None) -> pd.DataFrame:
        """Some columns of ``trains`` (optionally some trains), read chunk by chunk, sorted by (train_id, t_s)."""
        if "trains" in self._cache:
            df = self._cache["trains"]
            return df[df["train_id"].isin(train_ids)][list(columns)] if train_ids is not None else df[list(columns)]
        cols = list(dict.fromkeys(["train_id", "t_s", *columns]))
        keep = set(train_ids) if train_ids is not None else None
        parts = [c if keep is None else c[c["train_id"].isin(keep)] for c in self.iter_chunks("trains", cols)]
        parts = [p for p in parts if len(p)]
        if not parts:
            return self._sources["trains"].empty(list(columns))
        df = pd.concat(parts, ignore_index=True).sort_values(["train_id", "t_s"], kind="stable")
        return df.reset_index(drop=True)[list(columns)]

    # -- writing -----------------------------------------------------------------------------------
    def write(self, out_dir: str | Path, format: str = "parquet", plot: Drawer | None = None,  # noqa: A002
              staging: RunStaging | None = None) -> list[Path]:
        """Write every output file of the run into ``out_dir`` as one set (see :mod:`railnet.io.rundir`); with
        ``plot`` (a drawer: :func:`railnet.report.run_figures.draw`) the run's figures too.

        Files go to a staging directory inside ``out_dir`` first; the old run's summary.json is removed, the new
        files moved in and summary.json moved last. Tables already streamed into ``staging`` (by
        ``simulate(..., tables=staging.store(format))``) are not copied. Returns the paths written.
        """
        if format not in ("parquet", "csv"):
            raise ValueError(f"unknown format {format!r}, expected parquet or csv")
        if plot is not None and plot is not False and not callable(plot):
            raise TypeError("plot: a figure drawer such as railnet.report.run_figures.draw, or None")
        own = staging is None
        st = staging if staging is not None else RunStaging(Path(out_dir))
        try:
            if own:
                st.open()
            names = []
            for name in self.table_names:
                names.append(self._stage_table(st, name, format).name)
            names.append(write_table(st.path / "energy", self.energy, "csv").name)
            from railnet.analysis.energy import write_energy_by_substation

            per_sub = write_energy_by_substation(st.path, self.summary)  # flat per-substation energy table
            if per_sub is not None:
                names.append(per_sub.name)
            if plot:
                names += [p.name for p in plot(self, st.path)]
            self.summary["run_id"] = st.run_id
            written = st.commit(names, self.summary)
        finally:
            if own:
                st.close()
        for name in self.table_names:  # the streamed tables now live in out_dir
            src = self._sources[name]
            if isinstance(src, FileTable) and src.path.parent == st.path:
                src.path = st.target / src.path.name
        return written

    def has_rows(self, name: str) -> bool:
        """Whether table ``name`` has a row (reads at most its first chunk's first column)."""
        return any(len(c) for c in self.iter_chunks(name, self._sources[name].columns[:1]))

    def _stage_table(self, st: RunStaging, name: str, fmt: str) -> Path:
        src = self._sources[name]
        if isinstance(src, FileTable) and src.path.parent == st.path and src.fmt == fmt:
            return src.path
        store = st.store(fmt)
        w = store.table(name, None, src.sort_by)
        w.schema = src.schema.remove_metadata()
        for chunk in src.iter_chunks():
            w.write_frame(chunk)
        out = w.close()
        assert isinstance(out, FileTable)
        return out.path


def read_results(run_dir: str | Path) -> Results:
    """The results of a complete run directory (checked with :func:`check_run_dir`), tables read lazily."""
    import json

    rf = check_run_dir(Path(run_dir))
    tables: dict[str, TableSource] = {}
    for name, p in rf.tables.items():
        fmt = p.suffix.lstrip(".")
        if fmt == "parquet":
            import pyarrow.parquet as pq

            schema = pq.read_schema(p).remove_metadata()
        else:
            schema = pa.schema([(c, pa.string()) for c in pd.read_csv(p, nrows=0).columns])
            schema = _csv_schema(p, schema)
        tables[name] = FileTable(name, schema, p, fmt, ("train_id", "t_s") if name == "trains" else ())
    energy = pd.read_csv(rf.files["energy.csv"]) if "energy.csv" in rf.files else None
    return Results(json.loads(rf.files["summary.json"].read_text()), tables, energy)


def _csv_schema(path: Path, names: pa.Schema) -> pa.Schema:
    """Column types of a CSV table from its first rows (id-like columns kept as strings)."""
    head = pd.read_csv(path, nrows=100, dtype={c: str for c in ("train_id", "track", "id", "event", "detail",
                                                                  "service_id", "stop")})
    return pa.Schema.from_pandas(head, preserve_index=False).remove_metadata() if len(head) else names


def _by_key(keys: pd.Series, *columns: pd.Series) -> Iterator[tuple[str, list[np.ndarray]]]:
    """Rows of a chunk split by key (first appearance order), each part's columns as float arrays in row order."""
    codes, uniques = pd.factorize(keys, sort=False)
    order = np.argsort(codes.astype(np.int16 if len(uniques) < 2**15 else np.int64), kind="stable")  # radix
    cs = codes[order]
    cuts = np.flatnonzero(cs[1:] != cs[:-1]) + 1
    starts, ends = np.concatenate(([0], cuts)), np.concatenate((cuts, [len(cs)]))
    cols = [c.to_numpy(dtype=float)[order] for c in columns]
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        yield str(uniques[cs[a]]), [c[a:b] for c in cols]


def _chunks(res: Results, name: str, columns: Sequence[str]) -> Iterator[pd.DataFrame]:
    """A table's chunks with at least ``columns``: chunks held in memory as they are (selecting columns would
    copy them), files reading only those columns."""
    src = res.source(name)
    return src.iter_chunks(None if isinstance(src, MemoryTable) else columns)


SERIES_BUDGET_BYTES = 8 * 2**20  # substation series gathered at once (time, power, current: 24 B a row)


def _substation_figures(res: Results, dt_s: float, sub_cols: list[str], series_rows: int) -> dict[str, Any]:
    """Each substation's figures from its whole series, gathering as many substations per pass over the table as
    fit in :data:`SERIES_BUDGET_BYTES` with at most ``series_rows`` rows each (one pass for a few hours, a few
    for a day), in the order the substations first appear; ``series_rows`` 0: all in one pass."""
    from railnet.analysis.supply_quality import substation_series_figures

    per_pass = max(1, SERIES_BUDGET_BYTES // (24 * series_rows)) if series_rows > 0 else 1 << 30
    subs: dict[str, Any] = {}
    more = True
    while more:
        more = False
        series: dict[str, list] = {}  # this pass's substations: [rows so far, (t_s, power_w, current_a) x rows]
        for chunk in _chunks(res, "substations", sub_cols):
            if not len(chunk):
                continue
            for sid, part in _by_key(chunk["id"], chunk["t_s"], chunk["power_w"], chunk["current_a"]):
                if sid in subs:
                    continue
                if sid not in series:
                    if len(series) == per_pass:
                        more = True  # a later pass
                        continue
                    series[sid] = [0, np.empty((3, series_rows))]
                k, a = series[sid]
                m = len(part[0])
                if k + m > a.shape[1]:  # no bound given, or more rows than it: grow
                    a = series[sid][1] = np.concatenate([a[:, :k], np.empty((3, max(m, k)))], axis=1)
                for r in range(3):
                    a[r, k:k + m] = part[r]
                series[sid][0] = k + m
        for sid in list(series):
            k, a = series.pop(sid)
            t, p, i = a[0, :k], a[1, :k], a[2, :k]
            t0, t1 = float(np.nanmin(t)), float(np.nanmax(t))
            subs[sid] = substation_series_figures(t, p, i, t0, int(round((t1 - t0) / dt_s)) + 1, dt_s)
    return subs


def stream_supply_quality(res: Results, dt_s: float, series_rows: int = 0) -> dict[str, Any]:
    """``railnet.analysis.supply_quality.supply_quality`` of a run, reading its tables chunk by chunk.

    Each train's figures are computed once the train has left the network (its rows are contiguous in time),
    the zone mean is the traction-sample-weighted mean of the trains' means (the same samples), and the
    substations' series are gathered a bounded number at a time (``series_rows``: an upper bound of the rows of
    one substation, e.g. the run's steps; 0: all at once): memory follows the trains on the line, not the
    simulated time. The chunks are split by train / substation with one sort each (no per-group pandas frames),
    and the figures are those of the whole-table functions, computed on the same arrays.
    """
    from railnet.analysis.supply_quality import supply_quality, train_series_figures

    cols = ["train_id", "t_s", "power_pantograph_w", "pantograph_voltage_v", "pantograph_current_a"]
    sub_cols = ["t_s", "id", "power_w", "current_a"]
    if not set(cols) <= set(res.source("trains").columns):
        return supply_quality(res.trains, res.substations, dt_s)
    figs: dict[str, dict[str, float | None]] = {}
    pending: dict[str, list[list[np.ndarray]]] = {}  # per train on the line: (t, v, i, p) parts in time order

    def finish(tid: str) -> None:
        t, v, i, p = (np.concatenate(a) for a in zip(*pending.pop(tid), strict=True))
        figs[tid] = train_series_figures(t, v, i, p, dt_s)

    for chunk in _chunks(res, "trains", cols):
        if not len(chunk):
            continue
        here = set()
        for tid, part in _by_key(chunk["train_id"], chunk["t_s"], chunk["pantograph_voltage_v"],
                                 chunk["pantograph_current_a"], chunk["power_pantograph_w"]):
            pending.setdefault(tid, []).append(part)
            here.add(tid)
        for tid in [t for t in pending if t not in here]:
            finish(tid)
    for tid in list(pending):
        finish(tid)
    subs = _substation_figures(res, dt_s, sub_cols, series_rows)
    out = supply_quality(res.source("trains").empty(cols), pd.DataFrame(columns=sub_cols), dt_s)
    n = {t: int(round(f["traction_s"] / dt_s)) for t, f in figs.items()}  # type: ignore[operator]
    n_all = sum(n.values())
    u = sum(float(f["u_mean_useful_v"]) * n[t] for t, f in figs.items() if n[t] and f["u_mean_useful_v"] is not None)
    out["zone"].update({"u_mean_useful_v": float(u / n_all) if n_all and np.isfinite(u) else None,
                        "traction_samples": n_all, "traction_s": float(n_all * dt_s)})
    out["trains"] = dict(sorted(figs.items()))
    out["substations"] = subs
    return out


__all__ += ["read_results", "stream_supply_quality"]
