"""The parser's shipped LALR tables (pfa/syntax/tables.py) are made from today's grammar and parse alike."""

from __future__ import annotations

from pathlib import Path

from lark import Lark

from profeta_lang.pfa.syntax import lalr, tables
from profeta_lang.pfa.syntax.grammar import grammar_path, lark_options


def _options() -> dict:
    return lark_options(propagate_positions=False)


def test_shipped_tables_are_made_from_this_grammar() -> None:
    grammar = grammar_path().read_text(encoding="utf-8")
    assert tables.load(grammar, _options()) is not None, (
        "profeta_lang/pfa/syntax/parser_tables.pickle is stale: run `python -m profeta_lang.pfa.syntax.tables`"
    )


def test_tables_parse_as_the_grammar_does() -> None:
    grammar = grammar_path().read_text(encoding="utf-8")
    loaded = tables.load(grammar, _options())
    built = Lark(grammar, **_options())
    root = Path(__file__).resolve().parent.parent
    files = sorted((root / "programs").rglob("*.pfa"))[:20]
    assert files
    for path in files:
        text, _, _ = lalr._prepare(path.read_text(encoding="utf-8"))
        assert loaded.parse(text) == built.parse(text), path


def test_stale_or_missing_tables_are_not_used(tmp_path: Path) -> None:
    grammar = grammar_path().read_text(encoding="utf-8")
    written = tables.write(tmp_path / "t.pickle")
    assert tables.load(grammar, _options(), written) is not None
    assert tables.load(grammar + "\n// edited\n", _options(), written) is None
    assert tables.load(grammar, _options(), tmp_path / "missing.pickle") is None


BROKEN = [
    "goal g/1\ng( >> []\n",
    "belief b/1\n+b(1) >> [ x() y() ]\n",
    "def grp(x):\ng() >> []\n",
    "g() / (lambda: 1 >> []\n",
    "stage(\"s\")\n  +start() >> []\n",
    "goal g/0\nachive g()\n",
]


def test_errors_read_the_same_with_built_tables(monkeypatch) -> None:
    from profeta_lang.pfa import compile_text

    def diagnostics() -> list:
        return [(d.message, d.hint, d.span) for text in BROKEN for d in compile_text(text, "t.pfa").diagnostics]

    with_tables = diagnostics()
    assert any(m for m, _, _ in with_tables)
    lalr._lark.cache_clear()
    lalr._literals.cache_clear()
    monkeypatch.setattr(tables, "load", lambda *a, **k: None)
    try:
        built = diagnostics()
    finally:
        lalr._lark.cache_clear()
        lalr._literals.cache_clear()
    assert built == with_tables
