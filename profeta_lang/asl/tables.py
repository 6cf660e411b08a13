"""Writes the shipped LALR tables of the ``.asl`` grammar: ``python -m profeta_lang.asl.tables`` after an edit of
``grammar.lark`` (``tests/test_asl_tables.py`` fails while they are stale; :mod:`profeta_lang.larktables`)."""

from __future__ import annotations

from pathlib import Path

from lark import Lark

from profeta_lang import larktables
from profeta_lang.asl.grammar import GRAMMAR, OPTIONS, TABLES

__all__ = ["write"]


def write(path: Path = TABLES) -> Path:
    """Build the parser from the grammar and write its tables to ``path``."""
    grammar = GRAMMAR.read_text(encoding="utf-8")
    return larktables.save(Lark(grammar, **OPTIONS), path, larktables.fingerprint(grammar, OPTIONS))


if __name__ == "__main__":
    print(f"wrote {write()}")
