"""The ``.asl`` grammar (``grammar.lark`` beside this module) and its one Lark parser.

LALR(1) with Lark's contextual lexer; the tree keeps positions
(``propagate_positions``) because every node of the program gets a span.
Three start symbols: ``start`` (a file), ``term_only`` (:func:`~profeta_lang.asl.parse_term`)
and ``plan_only`` (:func:`~profeta_lang.asl.parse_plan`). Building the
tables costs about a third of a second, once per process, on first use.

A file's tree is kept (:func:`parse_tree`, by its text): the file that every
agent of a project includes is read once. Trees are never changed by the
builder, which makes new nodes (and new variables) from one each time.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Tree

__all__ = ["GRAMMAR", "asl_parser", "parse_tree"]

GRAMMAR = Path(__file__).with_name("grammar.lark")


@lru_cache(maxsize=1)
def asl_parser() -> Lark:
    """The parser of ``grammar.lark`` (made on first use, then shared)."""
    return Lark(
        GRAMMAR.read_text(encoding="utf-8"),
        parser="lalr",
        lexer="contextual",
        start=["start", "term_only", "plan_only"],
        propagate_positions=True,
        maybe_placeholders=False,
    )


@lru_cache(maxsize=128)
def parse_tree(text: str, start: str = "start") -> Tree:
    """The tree of ``text`` from ``start`` (raises Lark's ``UnexpectedInput``, which is not kept)."""
    return asl_parser().parse(text, start=start)
