"""Messages about a timetable CSV or a GTFS feed never show a cell's text (issue 20 item 3): every cell and every
header of the bundled CSV and GTFS inputs replaced in turn by a secret, the feed validated, the secret absent from
what validate prints (errors name rows and known columns). A file that is not text, or not CSV, leaks nothing
either."""

from __future__ import annotations

import csv
import io
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli import app

DATA = Path(__file__).resolve().parent / "data"
# an id-like secret passes the id checks and travels furthest; the other one fails them at once
SECRETS = ("Sekr3tTok9", "pw:hunter2/$HOME")
FILES = {"services.csv": "outages_csv.yaml", "feed/stops.txt": "gtfs.yaml", "feed/trips.txt": "gtfs.yaml",
         "feed/stop_times.txt": "gtfs.yaml", "feed/calendar.txt": "gtfs.yaml",
         "feed/calendar_dates.txt": "gtfs.yaml"}
CALENDAR_DATES = "service_id,date,exception_type\nWK,20261216,2\n"


def _validate(path: Path) -> tuple[int, str]:
    res = CliRunner().invoke(app, ["validate", str(path)])
    assert res.exception is None or isinstance(res.exception, SystemExit), res.output
    return res.exit_code, res.output


def _copy(tmp: Path) -> Path:
    d = tmp / "data"
    shutil.copytree(DATA, d)
    (d / "feed/calendar_dates.txt").write_text(CALENDAR_DATES, encoding="utf-8")
    return d


def _cells(rel: str) -> list[tuple[int, int]]:
    text = (DATA / rel).read_text(encoding="utf-8") if rel != "feed/calendar_dates.txt" else CALENDAR_DATES
    rows = list(csv.reader(io.StringIO(text)))
    return [(r, c) for r in range(len(rows)) for c in range(len(rows[r]))]


def _plant(d: Path, rel: str, r: int, c: int, secret: str) -> None:
    p = d / rel
    rows = list(csv.reader(io.StringIO(p.read_text(encoding="utf-8"))))
    rows[r][c] = secret
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    p.write_text(buf.getvalue(), encoding="utf-8")


def test_the_sets_are_valid_with_calendar_dates(tmp_path):
    d = _copy(tmp_path)
    for entry in ("outages_csv.yaml", "gtfs.yaml"):
        code, out = _validate(d / entry)
        assert code == 0, out


@pytest.mark.parametrize("rel", sorted(FILES))
def test_no_cell_or_header_is_echoed(tmp_path, rel):
    """Each cell (header included) of one file replaced by each secret in turn: exit 0 or 2, never the secret."""
    leaks, codes = [], set()
    for k, (r, c) in enumerate(_cells(rel)):
        for j, secret in enumerate(SECRETS):
            d = _copy(tmp_path / f"{k}_{j}")
            _plant(d, rel, r, c, secret)
            code, out = _validate(d / FILES[rel])
            codes.add(code)
            if code not in (0, 2) or secret in out or "Traceback" in out:
                leaks.append(f"{rel} row {r + 1} column {c + 1}: exit {code}: {out[-300:]}")
    assert not leaks, leaks
    assert 2 in codes  # the test reaches the checks: most cells matter


def test_a_planted_secret_would_be_caught(tmp_path):
    """The test above can fail: a YAML service id is shown (YAML is the user's own scenario), and the same id
    planted in the CSV is not."""
    d = _copy(tmp_path)
    _plant(d, "services.csv", 4, 0, SECRETS[0])  # row 5: FR2's first row gets FR1's... a third service id
    _plant(d, "services.csv", 5, 0, SECRETS[0])
    _plant(d, "services.csv", 5, 3, "Nowhere")  # its second stop unknown
    code, out = _validate(d / "outages_csv.yaml")
    assert code == 2 and "services.csv: row 6.stop: unknown stop on Direttissima" in out, out
    assert SECRETS[0] not in out and "Nowhere" not in out


@pytest.mark.parametrize(("rel", "content"), [
    ("services.csv", b"Sekr3tTok9,\xff\xfe\n"),
    ("services.csv", b'"Sekr3tTok9\n'),
    ("services.csv", b"service_id,vehicle,route,stop,arrival,departure,min_dwell_s\nFR1,\x00Sekr3tTok9\n"),
    ("feed/stops.txt", b"stop_id,stop_name\n\"Sekr3tTok9\n"),
    ("feed/stops.txt", b"Sekr3tTok9\xff\n"),
    ("feed/trips.txt", b"route_id,service_id,trip_id\na,b\nc,d,e,f,Sekr3tTok9\n"),
    ("feed/calendar.txt", b"Sekr3tTok9\n"),
])
def test_unreadable_tables_leak_nothing(tmp_path, rel, content):
    d = _copy(tmp_path)
    (d / rel).write_bytes(content)
    code, out = _validate(d / FILES[rel])
    assert code == 2 and "Sekr3tTok9" not in out and "Traceback" not in out, out
    assert Path(rel).name in out


def test_gtfs_messages_name_rows(tmp_path):
    """The feed's problems by file, row and column: a duplicate stop_sequence, a bad time, an unknown stop."""
    d = _copy(tmp_path)
    st = d / "feed/stop_times.txt"
    st.write_text(st.read_text().replace("FR1,08:40:00,08:40:00,RMT,3", "FR1,8h40,08:40:00,RMT,3")
                  .replace("FR2,08:50:00,08:50:00,FSMN,2", "FR2,08:50:00,08:50:00,NOPE,2"))
    code, out = _validate(d / "gtfs.yaml")
    assert code == 2
    assert "stop_times.txt: row 4.arrival_time: expected a clock time HH:MM[:SS] or seconds" in out, out
    assert "stop_times.txt: row 6.stop_id: not in stops.txt" in out, out
    assert "8h40" not in out and "NOPE" not in out
    cd = d / "feed/calendar_dates.txt"
    cd.write_text("service_id,date,exception_type\nWK,2026-12-16,2\n")
    code, out = _validate(d / "gtfs.yaml")
    assert code == 2 and "calendar_dates.txt: row 2.date: must be a day of the calendar YYYYMMDD" in out, out
    cd.write_text("service_id,date\nWK,20261216\n")
    code, out = _validate(d / "gtfs.yaml")
    assert code == 2 and "calendar_dates.txt: header: missing column(s) ['exception_type']" in out, out
