"""railnet's import graph, as an import-graph tool sees it: every import statement of railnet/**/*.py, at module
level, inside functions and under TYPE_CHECKING. No circles; model/ a leaf; stations/ a component the engine
runs (no import of the engine); the engine and the results return numbers and tables and never draw (no import
of report/)."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[1]
MODEL_MAY_IMPORT = ("railnet.errors", "railnet.units", "railnet.paths")


def modules(root: Path) -> dict[str, Path]:
    """Dotted name -> file of every module and package of railnet under ``root``."""
    out = {}
    for p in sorted((root / "railnet").rglob("*.py")):
        parts = list(p.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def import_graph(root: Path = ROOT) -> nx.DiGraph:
    """Edge a -> b where module a imports railnet module b (``from p import x``: p.x when that is a module, else
    p; relative imports resolved; a name below a module resolves to the module)."""
    mods = modules(root)
    g = nx.DiGraph()
    for name, path in mods.items():
        g.add_node(name)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in mods else mod for a in node.names]
            else:
                continue
            for t in targets:
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                if t and t != name:
                    g.add_edge(name, t, line=node.lineno)
    return g


def _where(g: nx.DiGraph, a: str, b: str) -> str:
    return f"{a} -> {b} ({modules(ROOT)[a].relative_to(ROOT)}:{g.edges[a, b]['line']})"


def test_the_graph_sees_imports_in_functions_and_type_checking_blocks(tmp_path):
    pkg = tmp_path / "railnet"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from railnet.b import X\n")
    (pkg / "b.py").write_text("def f():\n    from railnet import a\n    from .sub import c\n")
    (pkg / "sub" / "c.py").write_text("from ..a import thing\nimport railnet.b.X\n")
    g = import_graph(tmp_path)
    assert set(g.edges) == {("railnet.a", "railnet.b"), ("railnet.b", "railnet.a"), ("railnet.b", "railnet.sub.c"),
                            ("railnet.sub.c", "railnet.a"), ("railnet.sub.c", "railnet.b")}
    assert sorted(map(sorted, (c for c in nx.strongly_connected_components(g) if len(c) > 1))) == [
        ["railnet.a", "railnet.b", "railnet.sub.c"]]


def test_no_import_circles():
    g = import_graph()
    circles = [sorted(c) for c in nx.strongly_connected_components(g) if len(c) > 1]
    detail = [_where(g, a, b) for c in circles for a, b in g.subgraph(c).edges]
    assert circles == [], f"import circles {circles}:\n" + "\n".join(detail)


def test_model_is_a_leaf():
    g = import_graph()
    bad = [_where(g, m, t) for m in g if m.startswith("railnet.model") for t in g.successors(m)
           if not (t.startswith("railnet.model") or t in MODEL_MAY_IMPORT)]
    assert bad == [], "railnet.model imports outside errors, units, paths and itself:\n" + "\n".join(bad)


def test_stations_do_not_import_the_engine():
    g = import_graph()
    bad = [_where(g, m, t) for m in g if m.startswith("railnet.stations") for t in g.successors(m)
           if t.startswith("railnet.engine")]
    assert bad == [], "railnet.stations imports the engine:\n" + "\n".join(bad)


def test_the_engine_and_the_results_never_draw():
    g = import_graph()
    bad = [_where(g, m, t) for m in g if m.startswith("railnet.engine") or m == "railnet.results"
           for t in g.successors(m) if t.startswith("railnet.report")]
    assert bad == [], "the engine or railnet.results imports report/:\n" + "\n".join(bad)
