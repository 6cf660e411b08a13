"""pfa/snippets.py walks a snippet's syntax tree in ast.walk's order (the checker reports the first use it meets)."""

from __future__ import annotations

import ast
from pathlib import Path

from profeta_lang.pfa.analysis.snippets import _walk, snippet_names


def test_walk_visits_what_ast_walk_visits_in_the_same_order() -> None:
    root = Path(__file__).resolve().parent.parent / "profeta_lang"
    for path in sorted(root.rglob("*.py"))[:40]:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        assert [id(n) for n in _walk(tree)] == [id(n) for n in ast.walk(tree)], path


def test_snippet_names_in_walk_order() -> None:
    text = "Y = [x + X for x in Z] if W else (lambda q: q)(V)"
    names, inner = snippet_names(text, "exec")
    expected = [(n.id, n.lineno, n.col_offset) for n in ast.walk(ast.parse(text)) if isinstance(n, ast.Name)]
    assert [(n[0], n[2], n[3]) for n in names] == expected
    assert ("Y", True, 1, 0) in names and {"x", "q"} <= inner
