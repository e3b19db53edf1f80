"""Write docs/formats.md from the input models' JSON Schemas (run from the repository root)."""

from __future__ import annotations

from pathlib import Path

from railnet.commands.schema import formats_markdown

if __name__ == "__main__":
    path = Path(__file__).resolve().parent.parent / "docs" / "formats.md"
    path.write_text(formats_markdown(), encoding="utf-8")
    print(path)
