"""``railnet schema`` and docs/formats.md: generated from the input models and kept in sync."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli import app
from railnet.commands.schema import KINDS, formats_markdown, model_of

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()


def test_formats_doc_is_in_sync_with_the_models():
    doc = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    assert doc == formats_markdown(), "docs/formats.md is stale: run python scripts/make_formats_doc.py"


@pytest.mark.parametrize("kind", KINDS)
def test_schema_command_prints_the_models_json_schema(kind):
    r = runner.invoke(app, ["schema", kind])
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    model = model_of(kind)
    assert set(s["properties"]) == {f.alias or n for n, f in model.model_fields.items()}
    assert set(s.get("required", [])) == {f.alias or n for n, f in model.model_fields.items() if f.is_required()}
    doc = formats_markdown()
    for field in s["properties"]:  # every field of the file is documented
        assert f"| `{field}` |" in doc


def test_unknown_kind_is_exit_2():
    r = runner.invoke(app, ["schema", "timetable"])
    assert r.exit_code == 2 and "scenario, topology" in r.stderr
