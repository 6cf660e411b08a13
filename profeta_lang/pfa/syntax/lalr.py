"""The compiler's Lark parser: one LALR parser of the grammar, which applies the tree-to-syntax transformer as it parses.

It reads text made ready by :func:`_prepare` (guards and conditions masked,
:mod:`.scanner`) and calls the one transformer :data:`_TRANSFORMER`, which
holds the path and the masked texts of the file being parsed: a parse holds
:data:`_PARSE_LOCK`.
"""

from __future__ import annotations

import bisect
import re
import threading
from functools import lru_cache

from lark import Lark

from .grammar import grammar_path, lark_options
from .scanner import Problem, mask, scan
from .transformer import _ToSyntax

_TRANSFORMER = _ToSyntax("<string>")

_PARSE_LOCK = threading.Lock()


@lru_cache(maxsize=1)
def _lark() -> Lark:
    """The parser, with the tree-to-syntax transformer applied while parsing (no tree is built).

    Its tables come from the file shipped with the package when that was made
    from this grammar (:mod:`.tables`); else Lark builds them (0.2 s).
    """
    # Imported here, not at the top: ``python -m profeta_lang.pfa.syntax.tables`` imports this
    # package first, and runpy warns when the module it runs as __main__ was imported already.
    from .tables import load

    grammar = grammar_path().read_text(encoding="utf-8")
    options = lark_options(propagate_positions=False, transformer=_TRANSFORMER)
    return load(grammar, options) or Lark(grammar, **options)


@lru_cache(maxsize=1)
def _literals() -> dict[str, str]:
    out = {}
    for t in _lark().terminals:
        if t.pattern.type == "str":
            out[t.name] = t.pattern.value
    return out


def _prepare(text: str) -> tuple[str, dict[tuple[int, int], str], list[Problem]]:
    """``text`` with its guards and conditions masked for Lark, their texts by (line, column), the scan's problems."""
    found = scan(text)
    originals: dict[tuple[int, int], str] = {}
    if found.guards or found.conditions:
        starts = [0] + [m.end() for m in re.finditer("\n", text)]
        for extents in (found.guards, found.conditions):
            for start, end in extents.items():
                k = bisect.bisect_right(starts, start) - 1
                originals[(k + 1, start - starts[k] + 1)] = text[start:end]
    return mask(text, found), originals, found.problems
