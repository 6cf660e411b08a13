"""The .asl parser's shipped LALR tables (asl/grammar.py, profeta_lang/larktables.py) are made from today's grammar
and parse alike."""

from __future__ import annotations

from pathlib import Path

from lark import Lark

from profeta_lang import larktables
from profeta_lang.asl import grammar, parse_text, tables

ROOT = Path(__file__).resolve().parent.parent


def _files() -> list[Path]:
    files = sorted((ROOT / "tests").rglob("*.asl")) + sorted((ROOT / "bench" / "peers").rglob("*.asl"))
    assert files
    return files


def test_shipped_tables_are_made_from_this_grammar() -> None:
    for grammar_file, tables_file, options in grammar.SHIPPED:
        text = grammar_file.read_text(encoding="utf-8")
        assert larktables.load(tables_file, larktables.fingerprint(text, options)) is not None, (
            f"profeta_lang/asl/{tables_file.name} is stale: run `python -m profeta_lang.asl.tables`"
        )
    grammar.asl_parser.cache_clear()
    try:
        assert grammar.asl_parser().options.propagate_positions  # the tables keep the parser's options
    finally:
        grammar.asl_parser.cache_clear()


def test_tables_parse_as_the_grammar_does() -> None:
    text = grammar.GRAMMAR.read_text(encoding="utf-8")
    loaded = larktables.load(grammar.TABLES, larktables.fingerprint(text, grammar.OPTIONS))
    built = Lark(text, **grammar.OPTIONS)
    for path in _files():
        source = path.read_text(encoding="utf-8")
        try:
            expected = built.parse(source)
        except Exception as exc:  # noqa: BLE001 - a broken test file: both must refuse it alike
            expected = (type(exc).__name__, str(exc))
            try:
                loaded.parse(source)
                raise AssertionError(f"{path}: the tables parsed what the grammar refuses")
            except Exception as again:  # noqa: BLE001
                assert (type(again).__name__, str(again)) == expected, path
            continue
        assert loaded.parse(source) == expected, path
        [first] = [t for t in expected.iter_subtrees_topdown()][:1]
        assert first.meta.line == loaded.parse(source).meta.line  # positions kept


def test_the_mas2j_tables_parse_as_its_grammar_does() -> None:
    text = grammar.MAS2J.read_text(encoding="utf-8")
    loaded = larktables.load(grammar.MAS2J_TABLES, larktables.fingerprint(text, grammar.MAS2J_OPTIONS))
    built = Lark(text, **grammar.MAS2J_OPTIONS)
    files = sorted((ROOT / "tests").rglob("*.mas2j")) + sorted((ROOT / "bench" / "peers").rglob("*.mas2j"))
    assert files
    for path in files:
        source = path.read_text(encoding="utf-8")
        assert loaded.parse(source) == built.parse(source), path


def test_stale_or_missing_tables_are_not_used(tmp_path: Path) -> None:
    text = grammar.GRAMMAR.read_text(encoding="utf-8")
    written = tables.write(tmp_path / "t.pickle")
    made_from = larktables.fingerprint(text, grammar.OPTIONS)
    assert larktables.load(written, made_from) is not None
    assert larktables.load(written, larktables.fingerprint(text + "\n// edited\n", grammar.OPTIONS)) is None
    assert larktables.load(tmp_path / "missing.pickle", made_from) is None


BROKEN = [
    "+!g <- .print(x\n",
    "b(1)\n+!g <- true.\n",
    "+!g : a & <- true.\n",
    "!start.\n+!start <- if (x { .print(1) }.\n",
]


def test_errors_read_the_same_with_built_tables(monkeypatch) -> None:
    def diagnostics() -> list:
        return [(d.message, d.hint, d.span) for text in BROKEN for d in parse_text(text, "t.asl").diagnostics]

    grammar.asl_parser.cache_clear()
    grammar.parse_tree.cache_clear()
    with_tables = diagnostics()
    assert len(with_tables) >= len(BROKEN)
    monkeypatch.setattr(larktables, "load", lambda *a, **k: None)
    grammar.asl_parser.cache_clear()
    grammar.parse_tree.cache_clear()
    try:
        built = diagnostics()
    finally:
        grammar.asl_parser.cache_clear()
        grammar.parse_tree.cache_clear()
    assert built == with_tables
