"""No import circles in rotor_core or the dashboard: every import counts, at module level or inside a function
(a lazy import is still a dependency; only imports a type checker alone follows, under ``if TYPE_CHECKING:``, are
left out). A circle is a strongly connected set of modules in that graph; a package importing its own
submodules is no circle, but a submodule importing the package above it back is.

Catches what 0.5 had (params <-> model <-> elements, integrate <-> kernel, the study layer through the report,
params importing the package for its version) coming back, in any new module."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = {"rotor_core": ROOT / "rotor_core", "rotor_dashboard": ROOT / "app"}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            parts = [pkg, *path.relative_to(folder).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    tree = ast.parse(path.read_text())
    typing_only = {
        id(n)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for stmt in node.body
        for n in ast.walk(stmt)
    }
    here = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name in known}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:
                if f"{mod}.{a.name}" in known:
                    found.add(f"{mod}.{a.name}")
                elif mod in known:
                    found.add(mod)
    return found - {name}


def _circles() -> list[list[str]]:
    mods = _modules()
    names = sorted(mods)
    index = {n: i for i, n in enumerate(names)}
    edges = [(index[n], index[d]) for n in names for d in _imports(n, mods[n], set(mods))]
    rows, cols = zip(*edges)
    graph = csr_matrix((np.ones(len(edges)), (rows, cols)), shape=(len(names), len(names)))
    count, label = connected_components(graph, directed=True, connection="strong")
    groups = [[names[i] for i in np.flatnonzero(label == c)] for c in range(count)]
    return [g for g in groups if len(g) > 1]


def test_the_scan_sees_a_circle(tmp_path, monkeypatch):
    """The scan itself: two modules importing each other (one lazily) are found."""
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (tmp_path / "pkg" / "a.py").write_text("from .b import f\n")
    (tmp_path / "pkg" / "b.py").write_text("def f():\n    from . import a\n")
    (tmp_path / "pkg" / "c.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import x\n"
    )
    monkeypatch.setitem(globals(), "PACKAGES", {"pkg": tmp_path / "pkg"})
    assert _circles() == [["pkg.a", "pkg.b"]]


def test_no_import_circle():
    assert _circles() == []
