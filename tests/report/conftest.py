"""Fixtures of the report tests: the two-train battery run directory (tests/report/netrun.py)."""

from report.netrun import run_dir  # noqa: F401
