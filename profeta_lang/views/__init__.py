"""What a run and a program look like to a person or a tool: trace events as text or JSON lines, the stage diagram.

Renderers only read: they are engine observers (:mod:`.trace`) or functions
of a program's IR (:mod:`.graph`), and write plain text; colours and tables
belong to the CLI and the REPL. May import: :mod:`profeta_lang.core` only.
"""
