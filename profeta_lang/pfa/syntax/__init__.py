"""Reading ``.pfa`` text: the scanner, the parser (Lark, with a fast path and shipped tables), the syntax tree.

Also the formatter (``profeta fmt``), which writes a tree's text back, and
the reading of one atom typed alone (a REPL line). Nothing here knows what a
name means. May import: :mod:`profeta_lang.core` and Lark.
"""
