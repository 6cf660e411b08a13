"""The ``.asl`` front end: Jason 3.3's AgentSpeak read into the Jason agent's program model.

* :func:`parse_file` and :func:`parse_text`: a file (its includes followed)
  or a text to a :class:`ParseResult`, an
  :class:`~profeta_lang.engine.asl.program.AslProgram` and diagnostics
  (``file:line:col``, never a traceback);
* :func:`parse_term` and :func:`parse_plan`: one term, one plan (what
  ``.add_plan("+!g <- a")`` and messages with terms in strings need); a
  mistake raises :class:`~profeta_lang.core.errors.ProfetaSyntaxError`;
* :func:`parse_mas2j`: a Jason project file to a :class:`MasProject`.

The grammar is ``grammar.lark`` (:mod:`.grammar`); :mod:`.build` makes the
nodes, :mod:`.diagnose` words the syntax errors, :mod:`.load` follows
includes, :mod:`.project` reads
``.mas2j`` files.
"""

from __future__ import annotations

from typing import Any, Iterable

from lark.exceptions import UnexpectedInput

from ..core.errors import ProfetaSyntaxError
from ..core.report import register_source
from ..engine.asl.program import AslProgram, Plan
from .build import Builder
from .diagnose import syntax_diagnostic
from .errors import BuildError
from .grammar import asl_parser
from .load import Loader, ParseResult
from .project import AgentSpec, EnvironmentSpec, MasProject, MasResult, parse_mas2j

__all__ = [
    "parse_file", "parse_text", "parse_term", "parse_plan", "parse_mas2j",
    "ParseResult", "MasProject", "MasResult", "AgentSpec", "EnvironmentSpec",
    "load_system", "Environment",
]


def parse_file(path: str, source_path: Iterable[str] = ()) -> ParseResult:
    """The program in the file ``path``; an include is looked for beside its includer, then in ``source_path``."""
    loader = Loader(source_path)
    program = AslProgram(path=str(path))
    loader.load_file(str(path), program)
    return loader.result(program)


def parse_text(text: str, path: str = "<string>", source_path: Iterable[str] = ()) -> ParseResult:
    """The program in ``text``, named ``path`` in spans (includes are looked for beside it, then in ``source_path``)."""
    loader = Loader(source_path)
    program = AslProgram(path=path)
    loader.load_text(text, path, program)
    return loader.result(program)


def _parse_one(text: str, start: str, path: str) -> Any:
    register_source(path, text)
    try:
        tree = asl_parser().parse(text, start=start)
    except UnexpectedInput as exc:
        d = syntax_diagnostic(exc, text, path, start)
        raise ProfetaSyntaxError(d.message, d.span, d.hint, d.code) from None
    builder = Builder(path, text)
    try:
        return builder.component(tree)
    except BuildError as exc:
        raise ProfetaSyntaxError(exc.message, exc.span, exc.hint, "asl") from None


def parse_term(text: str, path: str = "<term>") -> Any:
    """The term ``text`` holds (``p(X)[a]``, ``[1, 2 | T]``, ``X > 3 & q``, ``{ +!g <- a }``); its variables are new."""
    return _parse_one(text, "term_only", path)


def parse_plan(text: str, path: str = "<plan>") -> Plan:
    """The plan ``text`` holds, its final ``.`` optional (``.add_plan("+!g : c <- a")``)."""
    kind, plan = _parse_one(text, "plan_only", path)
    return plan


from ..engine.asl.environment import Environment  # noqa: E402  (after the parsers: .system imports them)
from .system import load_system  # noqa: E402
