"""Reading ``.pfa`` text: the scanner, the parser (Lark, with a fast path and shipped tables), the syntax tree.

:func:`.parser.parse` uses the one Lark parser of the grammar (:mod:`.lalr`:
:mod:`.grammar`, :mod:`.tables`, :mod:`.transformer`), the fast path for
one-line plans (:mod:`.fastpath`; both build nodes with :mod:`.nodes`) and
the words for syntax errors (:mod:`.diagnose`, :mod:`.messages`). Also the
formatter (``profeta fmt``), which writes a tree's text back, and the
reading of one atom typed alone (a REPL line). Nothing here knows what a
name means. May import: :mod:`profeta_lang.core` and Lark.
"""
