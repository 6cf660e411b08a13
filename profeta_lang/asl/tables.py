"""Writes the shipped LALR tables of the ``.asl`` and ``.mas2j`` grammars: ``python -m profeta_lang.asl.tables``
after an edit of ``grammar.lark`` or ``mas2j.lark`` (``tests/test_asl_tables.py`` fails while they are stale;
:mod:`profeta_lang.larktables`)."""

from __future__ import annotations

from pathlib import Path

from lark import Lark

from profeta_lang import larktables
from profeta_lang.asl.grammar import GRAMMAR, OPTIONS, SHIPPED, TABLES

__all__ = ["write", "write_all"]


def write(path: Path = TABLES, grammar_file: Path = GRAMMAR, options: dict = OPTIONS) -> Path:
    """Build the parser of ``grammar_file`` and write its tables to ``path``."""
    grammar = grammar_file.read_text(encoding="utf-8")
    return larktables.save(Lark(grammar, **options), path, larktables.fingerprint(grammar, options))


def write_all() -> list[Path]:
    """The tables of both grammars, written where the parsers look for them."""
    return [write(tables, grammar, options) for grammar, tables, options in SHIPPED]


if __name__ == "__main__":
    for written in write_all():
        print(f"wrote {written}")
