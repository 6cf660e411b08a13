"""``profeta lsp``: a language server for ``.pfa`` and ``.asl`` files (an optional extra: ``pip install "profeta_lang[lsp]"``).

A thin layer over the compiler (:mod:`profeta_lang.pfa`): diagnostics as
``profeta check`` gives them, hover, go to definition, references, rename,
completion, semantic tokens, the outline and formatting. It never runs a
program's plans, and reads the Python modules a program imports without
running them unless the ``importModules`` setting is on. For Jason's
``.asl`` files the ``asl_*`` modules read the ``.asl`` front end
(:mod:`profeta_lang.asl`) and a token scan of the text. See docs/editors.md.
May import: :mod:`profeta_lang.pfa`, :mod:`profeta_lang.asl` and what is below them, pygls and lsprotocol.
"""

from __future__ import annotations

__all__ = ["available", "main"]


def available() -> bool:
    """True when the server's dependencies (pygls, lsprotocol) are installed."""
    from importlib.util import find_spec

    return all(find_spec(name) is not None for name in ("pygls", "lsprotocol"))


def main() -> int:
    """Serve on stdio; exit status 3 with a plain message when the extra is not installed."""
    import sys

    if not available():
        sys.stderr.write('profeta lsp: the language server needs its extra: pip install "profeta_lang[lsp]"\n')
        return 3
    # deferred: the server imports pygls and lsprotocol, the lsp extra's packages (checked just above)
    from .server import serve

    serve()
    return 0
