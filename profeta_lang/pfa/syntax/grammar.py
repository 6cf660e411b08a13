"""The ``.pfa`` grammar and how Lark reads it: LALR(1), a contextual lexer, the indenter.

The grammar is ``grammar/profeta.lark`` (shipped in the wheel as
``profeta_lang/_data/grammar/profeta.lark``). The compiler's parser and the
parser's shipped tables (:mod:`.tables`) are made with :func:`lark_options`;
the language server's completion makes a plain parser with :func:`make_lark`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lark import Lark
from lark.indenter import Indenter

__all__ = ["grammar_path", "lark_options", "make_lark"]


def grammar_path() -> Path:
    """Where ``profeta.lark`` is: inside the installed package, else in the checkout."""
    here = Path(__file__).resolve().parents[2]  # profeta_lang/
    installed = here / "_data" / "grammar" / "profeta.lark"
    if installed.is_file():
        return installed
    return here.parent / "grammar" / "profeta.lark"


class _PfaIndenter(Indenter):
    NL_type = "_NL"
    OPEN_PAREN_types = ["LPAR", "LSQB"]
    CLOSE_PAREN_types = ["RPAR", "RSQB"]
    INDENT_type = "_INDENT"
    DEDENT_type = "_DEDENT"
    tab_len = 8


def lark_options(**options: Any) -> dict[str, Any]:
    """Lark's options for the .pfa grammar (LALR, contextual lexer, the indenter), ``options`` added."""
    return dict(parser="lalr", lexer="contextual", postlex=_PfaIndenter(), maybe_placeholders=False, **options)


def make_lark(**options: Any) -> Lark:
    """A Lark LALR parser of the .pfa grammar with its indenter; ``options`` add to Lark's.

    The compiler's parser (:mod:`.lalr`) adds the tree-to-syntax transformer;
    the language server's completion uses a plain one, to ask what comes next.
    """
    return Lark(grammar_path().read_text(encoding="utf-8"), **lark_options(**options))
