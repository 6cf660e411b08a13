"""A Lark grammar's LALR tables, made when the grammar changes and shipped with the package, not built at each start.

Building the LALR(1) automaton costs Lark a fifth to a third of a second, in
every process that parses: the ``.pfa`` front end (``pfa/syntax/tables.py``)
and the ``.asl`` one (``asl/grammar.py``) each ship their tables, made by
``python -m profeta_lang.pfa.syntax.tables`` and ``python -m
profeta_lang.asl.grammar``. Loading them takes some 25 ms and, for ``.asl``,
8 MB less memory at the peak than building them.

A tables file starts with a fingerprint of what it was made from (a length
and two checksums of the grammar's text, Lark's version and the options that
shape the parser). When that
does not match, the tables are not used and the caller builds the parser from
the grammar: slower, never wrong. Each front end has a test that fails while
its shipped file is stale. Nothing is written at run time: this is not a cache.
"""

from __future__ import annotations

import io
import zlib
from pathlib import Path
from typing import Any, Iterable

import lark
from lark import Lark

__all__ = ["fingerprint", "load", "save"]


def fingerprint(grammar: str, options: dict[str, Any], given: Iterable[str] = (), extra: str = "") -> bytes:
    """What the tables depend on: the grammar's text, Lark's version, the options that shape the parser.

    ``given``: options given again at load (objects of ours, not in the file); ``extra``: what else
    shapes the tables (for example a post-lexer's settings).
    """
    left_out = set(given)
    shaping = sorted((k, repr(v)) for k, v in options.items() if k not in left_out)
    # Two 32-bit checksums and the length, not a cryptographic digest: this tells a stale file from a
    # current one (the tables ship with the package, nobody forges them), and hashlib would map OpenSSL
    # in every process that parses (_deferred.py).
    text = "\0".join((grammar, lark.__version__, repr(shaping), extra)).encode("utf-8")
    return f"{len(text)}-{zlib.crc32(text):08x}-{zlib.adler32(text):08x}".encode("ascii")


def load(path: Path, expected: bytes, given: dict[str, Any] | None = None) -> Lark | None:
    """The parser in ``path``, or None when the file is missing or was made from something else than ``expected``."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    head, _, body = data.partition(b"\n")
    if head != expected:
        return None
    # Lark's public Lark.load takes no options; _load is what its own cache=True uses.
    return Lark.__new__(Lark)._load(io.BytesIO(body), **(given or {}))


def save(parser: Lark, path: Path, made_from: bytes, given: Iterable[str] = ()) -> Path:
    """Write ``parser``'s tables to ``path`` under the fingerprint ``made_from`` (``given`` left out of the file)."""
    out = io.BytesIO()
    parser.save(out, set(given))
    path.write_bytes(made_from + b"\n" + out.getvalue())
    return path
