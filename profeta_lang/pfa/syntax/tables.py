"""The parser's LALR tables, made from the grammar when the grammar changes, not at each start.

Building the LALR(1) automaton of ``profeta.lark`` costs Lark about 0.2 s,
in every process that parses a ``.pfa`` file: a fifth of compiling a
10,000-plan file (W7), and most of ``profeta check`` on a small one. The
automaton depends only on the grammar text, the Lark version and the
parser's options, so it is made once, like any generated parser, and
shipped next to this module (``parser_tables.pickle``, written by
``python -m profeta_lang.pfa.syntax.tables``); loading it takes about 20 ms.

The file starts with a fingerprint of what it was made from. When that
does not match (the grammar was edited, another Lark is installed), the
tables are not used and the parser is built from the grammar as before:
slower, never wrong. ``tests/test_pfa_tables.py`` fails while the shipped
file is stale. Nothing is written at run time: this is not a cache.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lark import Lark

from profeta_lang import larktables

# Absolute, not relative: ``python -m profeta_lang.pfa.tables`` (the name before the layout, :mod:`profeta_lang._moved`)
# runs this file in the package profeta_lang.pfa, where ``.grammar`` would be looked for.
from profeta_lang.pfa.syntax.grammar import grammar_path, lark_options

__all__ = ["TABLES", "fingerprint", "load", "write"]

#: The shipped tables: a fingerprint line, then what ``Lark.save`` writes.
TABLES = Path(__file__).with_name("parser_tables.pickle")

#: What Lark must not store in the file: objects of ours, given again when loading.
_GIVEN_AT_LOAD = ("postlex", "transformer")


def fingerprint(grammar: str, options: dict[str, Any]) -> bytes:
    """What the tables depend on: the grammar's text, Lark's version, the options that shape the parser.

    The post-lexer is given again at load, but its settings shape the tables
    (Lark keeps the terminals it always accepts), so they count too.
    """
    postlex = options.get("postlex")
    extra = ""
    if postlex is not None:
        settings = {k: v for k, v in vars(type(postlex)).items() if not k.startswith("_") and not callable(v)}
        extra = f"{type(postlex).__qualname__} {sorted(settings.items())!r}"
    return larktables.fingerprint(grammar, options, _GIVEN_AT_LOAD, extra)


def load(grammar: str, options: dict[str, Any], path: Path = TABLES) -> Lark | None:
    """The parser from the shipped tables, or None when they are missing or were made from something else.

    ``options`` are the ones :func:`~.grammar.make_lark` would give Lark,
    ``postlex`` and ``transformer`` included (those are not in the file).
    """
    given = {k: options[k] for k in _GIVEN_AT_LOAD if k in options}
    return larktables.load(path, fingerprint(grammar, options), given)


def write(path: Path = TABLES) -> Path:
    """Make the tables from the grammar and write them to ``path`` (what packaging runs after a grammar edit)."""
    grammar = grammar_path().read_text(encoding="utf-8")
    options = lark_options(propagate_positions=False)  # the compiler's (the transformer is given at load)
    return larktables.save(Lark(grammar, **options), path, fingerprint(grammar, options), _GIVEN_AT_LOAD)


if __name__ == "__main__":
    print(f"wrote {write()}")
