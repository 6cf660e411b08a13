"""The ``.pfa`` plan language: parse, compile to the Plan IR, check, format.

>>> from profeta_lang.pfa import load_program
>>> program = load_program("forklift.pfa")      # doctest: +SKIP
>>> engine.load(program)                         # doctest: +SKIP

See ``docs/language.md`` for the language. Inside, three layers:
:mod:`.syntax` (text to a syntax tree), :mod:`.analysis` (checks and readings
that run no code) and :mod:`.compile` (the tree to the Plan IR). May import:
:mod:`profeta_lang.core`, :mod:`profeta_lang.engine` (built-in actions,
embedded Python), the bridges whose ``.pfa`` lines it compiles
(:mod:`profeta_lang.ros2`), and Lark.
"""

from __future__ import annotations

import os

from .._moved import attribute as _moved_attribute
from ..core.errors import ProfetaSyntaxError, SemanticError, Severity
from ..core.ir import Program
from .compile.compiler import Compiled, compile_file, compile_text, stdlib_dir
from .syntax.grammar import grammar_path
from .syntax.parser import parse

__all__ = ["Compiled", "compile_file", "compile_text", "load_program", "parse", "grammar_path", "stdlib_dir"]


def load_program(path: str | os.PathLike[str], text: str | None = None) -> Program:
    """Compile ``path`` (a str or a :class:`pathlib.Path`) and return its program; raise the first error (syntax or semantic)."""
    result = compile_file(path, text)
    if result.program is None:
        first = next(d for d in result.diagnostics if d.severity is Severity.ERROR)
        cls = ProfetaSyntaxError if first.code in ("syntax", "python") else SemanticError
        raise cls(first.message, first.span, first.hint, first.code)
    return result.program


def __getattr__(name: str):
    """``profeta_lang.pfa.parser`` and the other old names of moved modules, read as attributes."""
    return _moved_attribute(__name__, name)
