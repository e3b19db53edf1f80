"""The numbers the docs quote from runs are what scripts/make_docs_figures.py computes: every marked number has a
group that computes it, and the docs hold the computed value (the cheap groups, about 20 s: two small runs, the
tiny line's optimiser and the README's four thesis runs; the thesis optimiser's, about 70 simulations, slow)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("make_docs_figures", ROOT / "scripts" / "make_docs_figures.py")
assert _spec is not None and _spec.loader is not None
mdf = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mdf)


def test_every_quoted_number_has_a_group():
    quoted = mdf.quoted()
    assert quoted, "no marked numbers in the docs"
    orphans = sorted(k for k in quoted if mdf.group_of(k) is None)
    assert not orphans, orphans


def _check(groups: list[str]) -> None:
    values = mdf.compute(groups)
    quoted = mdf.quoted()
    assert values
    stale = [(k, str(p.relative_to(ROOT)), t, values[k]) for k, places in quoted.items() if k in values
             for p, t in places if t != values[k]]
    assert not stale, f"docs differ from scripts/make_docs_figures.py (run it with --write): {stale}"
    missing = sorted(k for k in quoted if mdf.group_of(k) in groups and k not in values)
    assert not missing, f"quoted but no longer computed: {missing}"


def test_cheap_figures_match_the_docs():
    _check(["netrun", "tiny_saving", "readme_sites"])


@pytest.mark.slow
def test_thesis_optimiser_figures_match_the_docs():
    _check(["thesis_storage"])


def test_write_replaces_only_between_markers(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text("a <!--fig:opt.x-->1.0<!--/fig--> b 1.0\n")
    (tmp_path / "docs" / "d.md").write_text("<!--fig:opt.y-->2<!--/fig--> <!--fig:opt.x-->1.0<!--/fig-->\n")
    changed = mdf.write({"opt.x": "3.5"}, tmp_path)
    assert sorted(p.name for p in changed) == ["README.md", "d.md"]
    assert (tmp_path / "README.md").read_text() == "a <!--fig:opt.x-->3.5<!--/fig--> b 1.0\n"
    assert (tmp_path / "docs" / "d.md").read_text() == "<!--fig:opt.y-->2<!--/fig--> <!--fig:opt.x-->3.5<!--/fig-->\n"
