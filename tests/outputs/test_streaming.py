"""Tables streamed in chunks: the same tables whatever the chunk size, memory bounded, lazy read-back."""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from conftest import mission_run, timetable_run  # noqa: E402

import railnet  # noqa: E402
from railnet.analysis.supply_quality import supply_quality  # noqa: E402
from railnet.io.tables import TableStore, parquet_run_id  # noqa: E402
from railnet.results import read_results, stream_supply_quality  # noqa: E402

NETWORK_LINE = {
    "name": "fed", "length_km": 40.0, "tracks": [{"id": "1"}, {"id": "2", "direction": "decreasing"}],
    "stations": [{"name": "A", "km": 1.0}, {"name": "B", "km": 20.0}, {"name": "C", "km": 39.0}],
    "electrical": {"contact_line_ohm_per_km": 0.05,
                   "substations": [{"id": f"SSE{k}", "km": km, "voltage_v": 3700.0, "resistance_ohm": 0.09}
                                   for k, km in enumerate((0.5, 15.0, 30.0))]},
}


def _runs():
    return [timetable_run("A1", stops=[{"station": "B", "dwell_s": 40}], depart_s=0.0),
            timetable_run("R1", track="2", origin="C", destination="A", depart_s=17.0),
            timetable_run("A2", depart_s=300.0), mission_run("M1", start_km=2.0, target_kmh=160.0, brake_at_km=25.0)]


@pytest.fixture
def network_scenario(files):
    return railnet.load_scenario(files.scenario(_runs(), line=NETWORK_LINE))


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_chunked_files_give_the_in_memory_tables(network_scenario, tmp_path, fmt):
    ref = railnet.simulate(network_scenario)
    store = TableStore(tmp_path / "t", fmt, run_id="abc", chunk_rows=7)  # chunk boundaries inside steps
    (tmp_path / "t").mkdir()
    res = railnet.simulate(network_scenario, tables=store)
    assert (tmp_path / "t" / f"trains.{fmt}").is_file()
    assert len(ref.substations) > 1000 and ref.trains["train_id"].nunique() == 4
    for name in ("trains", "substations", "storage"):
        a, b = ref.table(name), res.table(name)
        pd.testing.assert_frame_equal(a, b, check_dtype=fmt == "parquet", check_exact=fmt == "parquet", rtol=1e-15)
    assert ref.summary["supply_quality"] == res.summary["supply_quality"]
    assert list(ref.trains.columns[:3]) == ["train_id", "track", "t_s"]
    # the public frame is sorted by (train_id, t_s); the file is in time order
    assert ref.trains.equals(ref.trains.sort_values(["train_id", "t_s"], kind="stable").reset_index(drop=True))
    t = np.concatenate([c["t_s"].to_numpy() for c in res.iter_chunks("trains", ["t_s"])])
    assert np.all(np.diff(t) >= 0)
    if fmt == "parquet":
        f = pq.ParquetFile(tmp_path / "t" / "trains.parquet")
        assert f.metadata.num_row_groups > 10 and parquet_run_id(tmp_path / "t" / "trains.parquet") == "abc"


def test_memory_store_spills_to_a_temporary_directory(network_scenario):
    ref = railnet.simulate(network_scenario)
    store = TableStore(chunk_rows=100, memory_limit_bytes=50_000)
    res = railnet.simulate(network_scenario, tables=store)
    assert store.directory is not None and store.directory.is_dir()  # spilled
    spill = store.directory
    pd.testing.assert_frame_equal(ref.trains, res.trains)
    pd.testing.assert_frame_equal(ref.substations, res.substations)
    del res, store
    import gc

    gc.collect()
    assert not spill.exists()  # removed with the last table referring to it


@pytest.mark.parametrize("series_rows", [0, "steps", 1])  # all substations in one pass, a bounded number, one each
def test_streamed_supply_quality_equals_the_whole_table_figures(network_scenario, tmp_path, series_rows):
    (tmp_path / "t").mkdir()
    res = railnet.simulate(network_scenario, tables=TableStore(tmp_path / "t", chunk_rows=50))
    whole = supply_quality(res.trains, res.substations, network_scenario.spec.dt_s)
    rows = res.summary["steps"] if series_rows == "steps" else series_rows
    streamed = stream_supply_quality(res, network_scenario.spec.dt_s, rows)
    assert streamed["trains"] == whole["trains"] and streamed["substations"] == whole["substations"]
    assert list(streamed["substations"]) == list(whole["substations"])
    zs, zw = streamed["zone"], whole["zone"]
    assert zs["traction_samples"] == zw["traction_samples"] > 0
    assert zs["u_mean_useful_v"] == pytest.approx(zw["u_mean_useful_v"], rel=1e-12)
    assert {k: v for k, v in zs.items() if k != "u_mean_useful_v"} == {
        k: v for k, v in zw.items() if k != "u_mean_useful_v"}


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_results_write_and_read_back(network_scenario, tmp_path, fmt):
    res = railnet.simulate(network_scenario)
    res.set_table("extra", pd.DataFrame({"k": [1, 2], "name": ["a", "b"]}))  # an added table is written too
    res.write(tmp_path / "out", fmt, plot=False)
    back = read_results(tmp_path / "out")
    assert back.summary["run_id"] == res.summary["run_id"]
    assert f"extra.{fmt}" in back.summary["files"]
    pd.testing.assert_frame_equal(back.trains, res.trains, check_exact=fmt == "parquet", rtol=1e-15)
    pd.testing.assert_frame_equal(back.table("extra"), res.table("extra"))
    assert back.extra["name"].tolist() == ["a", "b"]
    pd.testing.assert_frame_equal(back.energy, res.energy, check_exact=False, rtol=1e-15)


def test_output_files_follow_the_umask(network_scenario, tmp_path):
    old = os.umask(0o027)
    try:
        res = railnet.simulate(network_scenario)
        written = res.write(tmp_path / "out", "parquet")
    finally:
        os.umask(old)
    assert written
    for p in written:
        assert stat.S_IMODE(p.stat().st_mode) == 0o640, p


def test_memory_held_does_not_follow_the_number_of_steps(files, tmp_path):
    """Rows buffered in memory stay below one chunk per table: a long run holds no more than a short one."""
    scn = railnet.load_scenario(files.scenario([timetable_run("T1", origin="A", destination="C")],
                                               line=NETWORK_LINE))
    seen = []
    for until in (100.0, 700.0):
        d = tmp_path / f"u{until:g}"
        d.mkdir()
        store = TableStore(d, "parquet", chunk_rows=256)
        railnet.simulate(scn, until_s=until, tables=store)
        seen.append((max(w.peak_pending_rows for w in store.writers.values()),
                     sum(w.rows for w in store.writers.values())))
    (p_short, rows_short), (p_long, rows_long) = seen
    assert rows_long > 4 * rows_short
    assert p_short <= 256 + 3 and p_long <= 256 + 3  # one chunk plus one step's rows (3 substations)
