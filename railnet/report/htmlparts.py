"""Small HTML building blocks of the reports (escaping, number cells, tables, collapsed long tables). Cells handed
to :func:`html_table` are already escaped or formatted."""

from __future__ import annotations

import html
import math
from typing import Any

LONG_TABLE_ROWS = 25  # tables longer than this are collapsed (<details>) and placed after the figures


def esc(x: Any) -> str:
    """HTML-escaped text of ``x`` (quotes too)."""
    return html.escape(str(x), quote=True)


def num(x: Any, fmt: str = ",.1f") -> str:
    """A number formatted with ``fmt``; "-" for None/NaN, yes/no for booleans, other values escaped."""
    if x is None or (isinstance(x, float) and x != x):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int | float):
        return format(x, fmt)
    return esc(x)


def cell_text(x: Any) -> str:
    """A table cell's text: "-" for a missing value, two decimals below 100, whole numbers above, with thousands
    separators."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float):
        return f"{x:,.2f}" if abs(x) < 100 else f"{x:,.0f}"
    return str(x)


def clock(t_s: Any) -> str:
    """HH:MM:SS of a time of day [s] (hours may pass 24); '-' when absent."""
    if not isinstance(t_s, int | float) or t_s != t_s:
        return "-"
    k = int(round(float(t_s)))
    return f"{k // 3600:02d}:{k % 3600 // 60:02d}:{k % 60:02d}"


def html_table(headers: list[str], rows: list[list[str]], cls: str) -> str:
    """A table of already escaped/formatted cells under escaped ``headers``."""
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def collapsed(summary_text: str, inner: str, open_: bool = False) -> str:
    """``inner`` inside a <details> element headed ``summary_text`` (escaped)."""
    return f"<details{' open' if open_ else ''}><summary>{esc(summary_text)}</summary>{inner}</details>"


def note(text: str) -> str:
    return f'<p class="note">{esc(text)}</p>'
