"""The ``.asl`` grammar (``grammar.lark`` beside this module) and its one Lark parser.

LALR(1) with Lark's contextual lexer; the tree keeps positions
(``propagate_positions``) because every node of the program gets a span.
Three start symbols: ``start`` (a file), ``term_only`` (:func:`~profeta_lang.asl.parse_term`)
and ``plan_only`` (:func:`~profeta_lang.asl.parse_plan`). Building the
LALR tables costs Lark about a third of a second and 8 MB at the peak, so
they are made when the grammar changes and shipped beside it
(``grammar_tables.pickle``, written by ``python -m profeta_lang.asl.tables``;
:mod:`profeta_lang.larktables`), and loaded in some 25 ms. Tables made from
another grammar or Lark are not used: the parser is then built as before.

A file's tree is kept (:func:`parse_tree`, by its text): the file that every
agent of a project includes is read once. Trees are never changed by the
builder, which makes new nodes (and new variables) from one each time.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Tree

from .. import larktables

__all__ = ["GRAMMAR", "TABLES", "OPTIONS", "MAS2J", "SHIPPED", "asl_parser", "parse_tree", "shipped_parser"]

GRAMMAR = Path(__file__).with_name("grammar.lark")

#: The shipped LALR tables of ``grammar.lark`` (a fingerprint line, then what ``Lark.save`` writes).
TABLES = Path(__file__).with_name("grammar_tables.pickle")

#: The parser's options.
OPTIONS = {"parser": "lalr", "lexer": "contextual", "start": ["start", "term_only", "plan_only"],
           "propagate_positions": True, "maybe_placeholders": False}


#: The ``.mas2j`` grammar (asl/project.py), its tables and its parser's options.
MAS2J = Path(__file__).with_name("mas2j.lark")
MAS2J_TABLES = Path(__file__).with_name("mas2j_tables.pickle")
MAS2J_OPTIONS = {"parser": "lalr", "propagate_positions": True, "maybe_placeholders": False}

#: What :mod:`.tables` writes: (grammar, tables, options).
SHIPPED = ((GRAMMAR, TABLES, OPTIONS), (MAS2J, MAS2J_TABLES, MAS2J_OPTIONS))


def shipped_parser(grammar_file: Path, tables: Path, options: dict) -> Lark:
    """The parser of ``grammar_file``: from its shipped ``tables`` when they were made from this grammar and
    this Lark, else built from the grammar."""
    grammar = grammar_file.read_text(encoding="utf-8")
    return larktables.load(tables, larktables.fingerprint(grammar, options)) or Lark(grammar, **options)


@lru_cache(maxsize=1)
def asl_parser() -> Lark:
    """The parser of ``grammar.lark`` (made on first use, then shared)."""
    return shipped_parser(GRAMMAR, TABLES, OPTIONS)


@lru_cache(maxsize=128)
def parse_tree(text: str, start: str = "start") -> Tree:
    """The tree of ``text`` from ``start`` (raises Lark's ``UnexpectedInput``, which is not kept)."""
    return asl_parser().parse(text, start=start)

