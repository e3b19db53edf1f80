"""Mutants of the bundled files through ``railnet validate`` (in-process, each in a forked child limited in time
and address space) and, for a few scenarios, a short ``railnet run`` as a subprocess.

Every case must end with exit 0 or with exit 2 and a ``FILE: field: message`` line naming the mutated field; never
a traceback, a hang or unbounded memory. NaN and infinity are always rejected. The CI part is a seeded sample;
the full sweep (about 14,000 mutants of every bundled topology, timetable, station area and vehicle, and of the
CSV/GTFS/outage/station-pattern sets in tests/hardening/data) is marked slow: ``python -m pytest -m slow
tests/hardening``, in shards with ``MUTATION_SHARD=K/N`` (every N-th mutant from the K-th: ``nice -n 19`` and
8 shards take a few minutes each on a shared 2-core machine), or ``python tests/hardening/mutation.py out.json``
for the outcome counts.
"""

from __future__ import annotations

import os
import random
from pathlib import Path

import pytest
from mutation import (
    Mutant,
    accepted_reason,
    all_mutants,
    classify,
    run_subprocess,
    sample,
    shard,
    sweep,
    validate_forked,
    validate_in_process,
    write,
)

TIMEOUT_S = 60.0          # per validate case: far above the ~0.05 s it takes, only a guard against hangs
MEMORY_BYTES = 2 << 30    # address-space limit of each case
CI_SAMPLE = 300
RUN_SAMPLE = 8


@pytest.fixture(scope="module")
def mutants() -> list[Mutant]:
    return all_mutants()


# columns of the timetable CSV and GTFS files that hold numbers or times (NaN there must be refused; elsewhere
# "nan" is just a text, e.g. an unused stop_lat or a service_id that no calendar runs)
NUMERIC_COLUMNS = {"arrival", "departure", "min_dwell_s", "arrival_time", "departure_time", "stop_sequence"}


def _bad(outcomes: dict[str, list[str]], mutants: list[Mutant]) -> list[str]:
    by_id = {m.case_id: m for m in mutants}
    bad = [f"{k}: {c}" for k, cs in outcomes.items() if k not in ("valid", "named") for c in cs]
    for c in outcomes.get("valid", []):
        m = by_id[c]
        if m.kind in ("nan", "inf", "-inf") and m.table and m.loc[-1] not in NUMERIC_COLUMNS:
            continue
        if m.kind in ("nan", "inf", "-inf", "not_utf8", "deep_nesting", "duplicate_key", "truncated", "empty_file"):
            bad.append(f"accepted: {c}")
        elif accepted_reason(c) is None:
            bad.append(f"accepted without a reason listed in mutation.ACCEPTED: {c}")
    return bad


def test_generator_is_deterministic(mutants):
    again = all_mutants()
    assert [m.case_id for m in again] == [m.case_id for m in mutants]
    assert [m.case_id for m in sample(again, 50)] == [m.case_id for m in sample(mutants, 50)]
    kinds = {m.kind for m in mutants}
    assert {"nan", "inf", "zero", "negative", "huge", "as_str", "missing", "extra_key", "truncated", "not_utf8",
            "deep_nesting", "duplicate_key"} <= kinds
    assert {m.source.split("/")[0] for m in mutants} == {"topologies", "timetables", "railnet", "tests"}
    sources = {m.source for m in mutants}
    assert {"topologies/firenze_station.yaml", "timetables/firenze_station_hour.yaml",
            "tests/hardening/data/outages_csv.yaml", "tests/hardening/data/services.csv",
            "tests/hardening/data/feed/stop_times.txt"} <= sources
    assert any(m.loc[:1] == ("outages",) for m in mutants)


def test_validate_sample(mutants, tmp_path):
    """A few hundred mutants: a clean, named error or a valid file; bounded time and memory."""
    picked = sample(mutants, CI_SAMPLE)
    outcomes = sweep(picked, tmp_path, timeout_s=TIMEOUT_S, mem_bytes=MEMORY_BYTES)
    assert not _bad(outcomes, picked), _bad(outcomes, picked)
    assert len(outcomes.get("named", [])) > CI_SAMPLE // 2  # the sample is mostly bad input


def test_every_listed_reason_is_used_and_a_new_acceptance_is_caught():
    """The reasons of mutation.ACCEPTED match the cases they were written for, and nothing else by accident."""
    assert accepted_reason("topologies/direttissima.yaml:gradients[3][1]:negative")
    assert accepted_reason("timetables/direttissima_day.yaml:runs:reversed")
    assert accepted_reason("tests/hardening/data/feed/calendar.txt:row 2.wednesday:huge")
    assert accepted_reason("tests/hardening/data/feed/calendar.txt:row 2.tuesday:huge") is None  # the date's day
    assert accepted_reason("railnet/rollingstock/etr1000.yaml:length_m:huge") is None
    assert accepted_reason("topologies/direttissima.yaml:electrical.substations[0].voltage_v:zero") is None


def test_classifier_catches_what_it_should(tmp_path):
    """The harness itself: an unnamed error, a traceback and a hang are reported as such (tests that can fail)."""
    m = Mutant("topologies/direttissima.yaml", "nan", ("length_km",), b"")
    assert classify(m, 2, "direttissima.yaml: length_km: must be finite\n") == "named"
    assert classify(m, 2, "direttissima.yaml: tracks: something\n") == "unnamed"
    assert classify(m, 1, "Traceback (most recent call last):\n") == "traceback"
    assert classify(m, 0, "valid topology\n") == "valid"
    hang = Mutant("topologies/direttissima.yaml", "x", (), b"name: x\n")
    import mutation

    real = mutation.validate_in_process
    try:
        mutation.validate_in_process = lambda p: __import__("time").sleep(60)  # type: ignore[assignment]
        assert validate_forked(hang, tmp_path, timeout_s=0.5) == "timeout"
        mutation.validate_in_process = lambda p: bytearray(4 << 30)  # type: ignore[assignment]
        assert validate_forked(hang, tmp_path, mem_bytes=1 << 30) == "memory"
    finally:
        mutation.validate_in_process = real


def _run_sample(mutants: list[Mutant]) -> list[Mutant]:
    pool = [m for m in mutants if m.source.startswith(("timetables/single/", "timetables/signalling/")) and m.loc
            and m.kind not in ("missing",)]
    return random.Random(5).sample(pool, RUN_SAMPLE)


def test_short_runs_agree_with_validate(mutants, tmp_path):
    """``run`` (30 simulated seconds, subprocess, 3 GB) accepts exactly what ``validate`` accepts and reports the
    same first problem; no traceback."""
    bad = []
    for k, m in enumerate(_run_sample(mutants)):
        d = tmp_path / str(k)
        d.mkdir()
        p = write(m, d)
        v_code, v_out, crashed = validate_in_process(p)
        r_code, r_out = run_subprocess(p, d / "out", until_s=30.0, timeout_s=300.0)
        if crashed or r_code not in (0, 2) or "Traceback" in r_out:
            bad.append(f"{m.case_id}: run exit {r_code}: {r_out[-400:]}")
        elif (v_code == 0) != (r_code == 0):
            bad.append(f"{m.case_id}: validate exit {v_code}, run exit {r_code}: {v_out[-200:]} | {r_out[-200:]}")
        elif v_code == 2 and v_out.strip().splitlines()[0] not in r_out:
            bad.append(f"{m.case_id}: validate and run differ: {v_out[-200:]} | {r_out[-200:]}")
    assert not bad, bad


def test_the_sample_covers_every_file(mutants):
    """The CI sample holds mutants of every mutated file (the files added since the first round included)."""
    picked = sample(mutants, CI_SAMPLE)
    assert len(picked) == CI_SAMPLE
    assert {m.source for m in picked} == {m.source for m in mutants}
    assert len({m.case_id for m in picked}) == CI_SAMPLE
    assert sorted(m.case_id for k in range(1, 5) for m in shard(mutants, f"{k}/4")) == \
        sorted(m.case_id for m in mutants)


@pytest.mark.slow
def test_full_sweep(mutants, tmp_path):
    """Every mutant, or the shard ``MUTATION_SHARD=K/N`` of them."""
    if os.environ.get("MUTATION_SHARD"):
        mutants = shard(mutants, os.environ["MUTATION_SHARD"])
    outcomes = sweep(mutants, tmp_path, timeout_s=TIMEOUT_S, mem_bytes=MEMORY_BYTES)
    counts = {k: len(v) for k, v in outcomes.items()}
    print(counts)
    assert not _bad(outcomes, mutants), (counts, _bad(outcomes, mutants)[:50])


def test_every_bundled_file_is_valid():
    """The unmutated files pass (the mutants' baseline)."""
    from mutation import bundled_files, extra_entries

    for p in bundled_files() + extra_entries():
        code, out, _ = validate_in_process(Path(p))
        assert code == 0, out
