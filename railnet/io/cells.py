"""Messages about a table file (timetable CSV, GTFS) name rows and known column names, never a cell's text: a
scenario may point a table at any file the user can read, and its content must not reach a terminal or a log."""

from __future__ import annotations

import csv
import re

_GOT = re.compile(r",?\s*\bgot\b.*$", re.S)


def without_value(message: str) -> str:
    """``message`` without the ``, got <value>`` tail the model's checks add (the value is a cell's text)."""
    return _GOT.sub("", message).rstrip(" ,;:") or "invalid value"


def read_error(exc: BaseException) -> str:
    """Why a table could not be read, without any of its text: a decoding error by byte offset, a CSV syntax
    error by its kind (Python's csv and pandas' parser messages name line numbers and limits only)."""
    if isinstance(exc, UnicodeDecodeError):
        return f"not UTF-8 text (byte {exc.start:,} cannot be decoded)"
    if isinstance(exc, OSError):
        return exc.strerror or type(exc).__name__
    if isinstance(exc, csv.Error):
        return f"malformed CSV ({without_value(str(exc))})"
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    # pandas: "Error tokenizing data. C error: Expected 3 fields in line 5, saw 4"; nothing quoted is kept
    return "malformed CSV (" + re.sub(r"(['\"]).*?\1", "...", text) + ")"
