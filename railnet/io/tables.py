"""Tables appended in chunks while a run goes, and read back lazily.

A :class:`TableStore` holds a run's tables: in a directory as Parquet (one row group per chunk, written with
``pyarrow.parquet.ParquetWriter``) or CSV (header once, then chunks appended), or in memory up to a byte bound,
beyond which every table spills to Parquet files in a temporary directory removed with the store. Memory held by
a store is one chunk per table (``chunk_rows`` rows) whatever the simulated time. A :class:`TableSource` is a
closed table: ``read()`` gives a DataFrame, ``iter_chunks()`` the chunks in the order they were written.

Parquet files carry the run id in their schema metadata (key ``railnet_run_id``).
"""

from __future__ import annotations

import shutil
import tempfile
import weakref
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

RUN_ID_KEY = b"railnet_run_id"
DEFAULT_CHUNK_ROWS = 65_536
DEFAULT_MEMORY_LIMIT_BYTES = 64 * 2**20
FORMATS = ("parquet", "csv")
_PA_TYPES = {"float64": pa.float64(), "int64": pa.int64(), "bool": pa.bool_(), "str": pa.string()}


def arrow_schema(dtypes: Mapping[str, str], run_id: str | None = None) -> pa.Schema:
    """A schema from ``{column: "float64"|"int64"|"bool"|"str"}``, with the run id as metadata when given."""
    schema = pa.schema([(c, _PA_TYPES[t]) for c, t in dtypes.items()])
    return schema.with_metadata({RUN_ID_KEY: run_id.encode()}) if run_id else schema


def parquet_run_id(path: Path) -> str | None:
    """The run id in a Parquet file's schema metadata (None when absent); reads the footer only."""
    meta = pq.read_schema(path).metadata or {}
    rid = meta.get(RUN_ID_KEY)
    return rid.decode() if rid is not None else None


class TableSource:
    """A finished table: its chunks in write order; ``read()`` loads it whole (sorted by ``sort_by`` if set)."""

    def __init__(self, name: str, schema: pa.Schema, sort_by: Sequence[str] = (), owner: object = None):
        self.name = name
        self.schema = schema
        self.columns = list(schema.names)
        self.sort_by = list(sort_by)
        self._owner = owner  # keeps a temporary directory alive while the source is used

    def iter_chunks(self, columns: Sequence[str] | None = None) -> Iterator[pd.DataFrame]:  # pragma: no cover
        raise NotImplementedError

    def empty(self, columns: Sequence[str] | None = None) -> pd.DataFrame:
        """A frame with the table's columns (or ``columns``) and no rows, without reading anything."""
        return _empty_frame(self.schema, list(columns) if columns is not None else self.columns)

    def read(self, columns: Sequence[str] | None = None) -> pd.DataFrame:
        """The whole table as one DataFrame (columns as written; rows sorted by ``sort_by``, stable)."""
        cols = list(columns) if columns is not None else self.columns
        parts = list(self.iter_chunks(cols))
        df = pd.concat(parts, ignore_index=True) if parts else _empty_frame(self.schema, cols)
        if self.sort_by and set(self.sort_by) <= set(cols) and len(df):
            df = df.sort_values(self.sort_by, kind="stable").reset_index(drop=True)
        return df


class MemoryTable(TableSource):
    def __init__(self, name: str, schema: pa.Schema, chunks: list[pd.DataFrame], sort_by: Sequence[str] = ()):
        super().__init__(name, schema, sort_by)
        self.chunks = chunks

    def iter_chunks(self, columns: Sequence[str] | None = None) -> Iterator[pd.DataFrame]:
        for c in self.chunks:
            yield c if columns is None else c[list(columns)]


class FileTable(TableSource):
    """A table in one Parquet or CSV file."""

    def __init__(self, name: str, schema: pa.Schema, path: Path, fmt: str, sort_by: Sequence[str] = (),
                 owner: object = None):
        super().__init__(name, schema, sort_by, owner)
        self.path = Path(path)
        self.fmt = fmt

    def iter_chunks(self, columns: Sequence[str] | None = None, rows: int = DEFAULT_CHUNK_ROWS
                    ) -> Iterator[pd.DataFrame]:
        cols = list(columns) if columns is not None else None
        if self.fmt == "parquet":
            f = pq.ParquetFile(self.path)
            # one thread: a chunk is small, and reader threads' allocations scatter over the C allocator's
            # per-thread arenas (the peak memory of a run then varies by tens of MB from run to run)
            for batch in f.iter_batches(batch_size=rows, columns=cols, use_threads=False):
                yield batch.to_pandas(use_threads=False)
        else:
            strings = {f.name: str for f in self.schema
                       if pa.types.is_string(f.type) or pa.types.is_large_string(f.type)}
            yield from pd.read_csv(self.path, usecols=cols, dtype=strings, chunksize=rows)


def _empty_frame(schema: pa.Schema, columns: Sequence[str]) -> pd.DataFrame:
    return schema.empty_table().select(list(columns)).to_pandas()


def frame_to_arrow(df: pd.DataFrame, schema: pa.Schema) -> pa.Table:
    """``df`` as an Arrow table of ``schema`` (columns in schema order, no index)."""
    return pa.Table.from_pandas(df[schema.names], schema=schema, preserve_index=False)


class TableWriter:
    """One table being appended: rows collect in a buffer, each ``chunk_rows`` go to the file (or memory)."""

    def __init__(self, store: TableStore, name: str, schema: pa.Schema | None, sort_by: Sequence[str]):
        self.store, self.name, self.schema, self.sort_by = store, name, schema, list(sort_by)
        self._pending: list[dict[str, Any]] = []
        self._pending_rows = 0
        self._chunks: list[pd.DataFrame] = []  # memory mode
        self._file: Any = None  # ParquetWriter or open CSV file
        self.path: Path | None = None
        self.rows = 0
        self.peak_pending_rows = 0

    def append(self, columns: Mapping[str, Any]) -> None:
        """Buffer a few rows (``{column: values}``, equal lengths); written once ``chunk_rows`` are buffered."""
        n = len(next(iter(columns.values()))) if columns else 0
        if n == 0:
            return
        self._pending.append(dict(columns))
        self._pending_rows += n
        self.peak_pending_rows = max(self.peak_pending_rows, self._pending_rows)
        if self._pending_rows >= self.store.chunk_rows:
            self.flush()

    def write_frame(self, df: pd.DataFrame) -> None:
        """Write a DataFrame chunk now (after what is buffered)."""
        self.flush()
        self._emit(df)

    def flush(self) -> None:
        if not self._pending:
            return
        keys = list(self._pending[0])
        df = pd.DataFrame({k: np.concatenate([np.asarray(p[k]) for p in self._pending]) for k in keys})
        self._pending, self._pending_rows = [], 0
        self._emit(df)

    def _emit(self, df: pd.DataFrame) -> None:
        if len(df) == 0:
            return
        if self.schema is None:
            self.schema = pa.Schema.from_pandas(df, preserve_index=False).remove_metadata()
        self.rows += len(df)
        if self.store.directory is None:
            self._chunks.append(df.reset_index(drop=True))
            self.store._held(df.memory_usage(deep=False).sum())
            return
        self._open()
        if self.store.fmt == "parquet":
            self._file.write_table(frame_to_arrow(df, self._file.schema))
        else:
            df[self.schema.names].to_csv(self._file, header=False, index=False, lineterminator="\n")

    def _open(self) -> None:
        if self._file is not None:
            return
        assert self.schema is not None and self.store.directory is not None
        fmt = self.store.fmt
        self.path = self.store.directory / f"{self.name}.{fmt}"
        if fmt == "parquet":
            schema = self.schema
            if self.store.run_id:
                schema = schema.with_metadata({RUN_ID_KEY: self.store.run_id.encode()})
            self._file = pq.ParquetWriter(self.path, schema)
        else:
            self._file = open(self.path, "w", newline="", encoding="utf-8")  # noqa: SIM115 - closed in close()
            self._file.write(",".join(self.schema.names) + "\n")

    def spill(self) -> None:
        """Move the chunks held in memory to this table's file (the store now has a directory)."""
        chunks, self._chunks = self._chunks, []
        for c in chunks:
            self.rows -= len(c)
            self._emit(c)

    def close(self) -> TableSource:
        self.flush()
        if self.schema is None:
            self.schema = pa.schema([])
        if self.store.directory is None:
            return MemoryTable(self.name, self.schema, self._chunks, self.sort_by)
        self._open()
        self._file.close()
        return FileTable(self.name, self.schema, self.path, self.store.fmt, self.sort_by,  # type: ignore[arg-type]
                         owner=self.store._tmp)


class TableStore:
    """The tables of one run: files in ``directory`` (``fmt`` parquet|csv), or memory when ``directory`` is None
    (spilling to a temporary directory of Parquet files beyond ``memory_limit_bytes``)."""

    def __init__(self, directory: Path | None = None, fmt: str = "parquet", run_id: str | None = None,
                 chunk_rows: int = DEFAULT_CHUNK_ROWS, memory_limit_bytes: int = DEFAULT_MEMORY_LIMIT_BYTES):
        if fmt not in FORMATS:
            raise ValueError(f"format must be parquet or csv, got {fmt!r}")
        if chunk_rows < 1:
            raise ValueError(f"chunk_rows must be >= 1, got {chunk_rows}")
        self.directory = Path(directory) if directory is not None else None
        self.fmt, self.run_id, self.chunk_rows = fmt, run_id, int(chunk_rows)
        self.memory_limit_bytes = memory_limit_bytes
        self._memory_bytes = 0
        self._tmp: _TempDir | None = None
        self.writers: dict[str, TableWriter] = {}

    def table(self, name: str, dtypes: Mapping[str, str] | None = None, sort_by: Sequence[str] = ()) -> TableWriter:
        """A new table ``name`` (``dtypes`` as in :func:`arrow_schema`; None: taken from the first chunk)."""
        if name in self.writers:
            raise ValueError(f"table {name!r} already exists")
        w = TableWriter(self, name, arrow_schema(dtypes) if dtypes is not None else None, sort_by)
        self.writers[name] = w
        return w

    def _held(self, nbytes: int) -> None:
        self._memory_bytes += int(nbytes)
        if self._memory_bytes > self.memory_limit_bytes and self.directory is None:
            self._tmp = _TempDir()
            self.directory, self.fmt = self._tmp.path, "parquet"
            for w in self.writers.values():
                w.spill()

    def close(self) -> dict[str, TableSource]:
        """Close every table; the sources stay readable as long as they are referenced."""
        return {name: w.close() for name, w in self.writers.items()}


class _TempDir:
    """A temporary directory removed when no table refers to it any more."""

    def __init__(self) -> None:
        self.path = Path(tempfile.mkdtemp(prefix="railnet-tables-"))
        self._finalizer = weakref.finalize(self, shutil.rmtree, self.path, ignore_errors=True)
