"""Compile ``.pfa`` files to the Plan IR (the same IR the Python DSL builds).

Two passes over the include tree:

1. *load*: parse each file, run its imports, read its declarations,
   constants, options and plan groups (``def``), so that every name is
   known before any plan is compiled (a plan may use a name declared
   further down);
2. *emit*: walk the lines in program order, compiling plans and rules,
   expanding group instances in the stage where they appear, and collecting
   the set-up lines (sensors, initial beliefs and goals).

Every mistake becomes a :class:`~profeta_lang.core.errors.Diagnostic`; a plan
with an error is left out and compiling goes on, so one run reports them
all. Nothing here raises for a user mistake.
"""

from __future__ import annotations

import os
from typing import Any

from ...core import ir
from ...core.errors import Diagnostic, Severity
from ...core.gcpause import gc_paused
from ...core.ir import Span
from ..analysis.check import check
from ..analysis.index import Index, build_index, unused_names
from ..analysis.pystatic import StaticResolver
from ..analysis.silence import without_silenced
from ..syntax import tree as S
from .declare import Declarations
from .expand import Expander
from .load import Loader
from .model import (
    KNOWN_OPTIONS,
    Compiled,
    Entity,
    PlanError,
    Unit,
    atom_name_of,
    kind_of_class,
    stdlib_dir,
    with_site,
)
from .contexts import ContextCompiler
from .plans import PlanCompiler
from .ros2lines import Ros2Lines
from .rules import RuleLines
from .setup import SetupLines
from .waits import WaitSteps

__all__ = ["Entity", "Compiled", "compile_file", "compile_text", "stdlib_dir", "KNOWN_OPTIONS", "kind_of_class", "atom_name_of"]


class Compiler(Loader, Expander, Declarations, PlanCompiler, ContextCompiler, RuleLines, WaitSteps,
               SetupLines, Ros2Lines):
    """Compiles one program (a root file and what it includes)."""

    def __init__(self, *, run_imports: bool = True, overrides: dict[str, str] | None = None) -> None:
        self.run_imports = run_imports
        """Import the Python modules a file names (running them), or read them with ``ast`` only."""
        self.static = StaticResolver()
        self.overrides = dict(overrides or {})
        """Resolved path -> text to use instead of the file's (an editor's unsaved buffers)."""
        self.dropped: list[S.Plan] = []
        """Plans left out for an error (what they would have done must not be reported as missing)."""
        self.noted: set = set()
        """The ``if`` conditions already reported as undecided."""
        self.loading: list[str] = []
        """The files being loaded, outermost first (to name an include cycle)."""
        self.diagnostics: list[Diagnostic] = []
        self.entities: dict[str, Entity] = {}
        self.groups: dict[str, tuple[S.Def, Unit]] = {}
        self.units: dict[str, Unit] = {}
        self.order: list[Unit] = []
        self.plans: list[ir.Plan] = []
        self.rules: list[ir.Rule] = []
        self.rule_lines: list[tuple[S.RuleLine, Unit]] = []
        """Every top-level ``rule`` line, in load order (their names are declared at the end of pass 1)."""
        self.rule_names: dict[str, tuple[int, Span | None]] = {}
        """A name rules conclude -> the arity and place of its first rule."""
        self.bad_rules: set[int] = set()
        """id() of the rule lines whose name is refused (reported once)."""
        self.queried_as_rules: set[str] = set()
        """The names a context queries as rules: those of rule lines, and Rule classes' (made at the end of pass 1)."""
        self.setup: list[Any] = []
        self.options: dict[str, Any] = {}
        self.stages: dict[str, Span | None] = {}
        self.arg_spans: dict[int, tuple] = {}
        self.str_terms: dict[str, Any] = {}
        """A string argument's term (a Var for "X"), made once per spelling: terms are immutable values."""
        self.guards: dict[tuple, tuple] = {}
        """(guard text, namespace id, file) -> (its guard, Python's warnings) for guards over a unit's namespace (plans.py)."""
        self.atom_names: dict[Any, str] = {}
        """An entity class's name in atoms (:func:`~.model.atom_name_of`), once per class."""
        self.used_arity: dict[str, tuple[int, Span | None]] = {}
        self.sites: list[str] = []
        """Where the plan group being expanded was instantiated (innermost last)."""
        self.plan_sites: dict[int, str] = {}
        self._install_builtins()

    # ------------------------------------------------------------ reporting

    def error(self, message: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, self._site_hint(hint), code))

    def warning(self, message: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, message, span, self._site_hint(hint), code))

    def _site_hint(self, hint: str | None) -> str | None:
        if not self.sites:
            return hint
        return with_site(hint, self.sites[-1])

    def fail(self, message: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
        self.error(message, span, hint, code)
        raise PlanError


def compile_file(
    path: str | os.PathLike[str], text: str | None = None, *, run_imports: bool = True, overrides: dict[str, str] | None = None
) -> Compiled:
    """Compile the program whose root file is ``path`` (``text`` replaces its content when given).

    ``path`` is a str or a :class:`pathlib.Path`; diagnostics name it as given.

    ``run_imports=False`` reads the Python modules the files name without
    running them (:mod:`..analysis.pystatic`), and decides ``if`` conditions only when
    that needs no code of the program: what ``profeta check`` does. ``overrides``
    maps resolved paths of included files to the text to use instead.
    Never raises for a user mistake: look at ``Compiled.diagnostics``.
    The cyclic garbage collector is paused meanwhile (:mod:`profeta_lang.core.gcpause`).
    """
    with gc_paused():
        # Everything below reads paths as str (spans, the include resolver).
        return _compile(os.fspath(path), text, run_imports, overrides)


def _compile(path: str, text: str | None, run_imports: bool, overrides: dict[str, str] | None) -> Compiled:
    comp = Compiler(run_imports=run_imports, overrides=overrides)
    root = comp.load(path, text)
    comp.finish_load()
    if root is not None:
        comp.emit(root)
    program = ir.Program(
        plans=tuple(comp.plans),
        declarations=comp.declarations(),
        setup=tuple(comp.setup),
        rules=tuple(comp.rules),
        options=dict(comp.options),
    )
    result = Compiled(
        None, comp.diagnostics, comp.stages, comp.arg_spans, comp.entities, tuple(comp.plans), comp.plan_sites,
        dict(root.consts) if root is not None else {},
    )
    result.index = build_index(comp.order, comp.entities, comp.groups, comp._resolve_include)
    result.files = tuple(u.path for u in comp.order)
    result.units = tuple(comp.order)
    result.groups = dict(comp.groups)
    result.rules = tuple(comp.rules)
    if not any(d.severity is Severity.ERROR for d in comp.diagnostics if d.code == "syntax"):
        result.diagnostics.extend(check(program, result))
        # A program with no plans is a library of declarations (ROS 2 bindings, the names agents
        # share): its names are there for the files that include it, not for it to use.
        if root is not None and program.plans:
            result.diagnostics.extend(unused_names(result.index, root.path, comp.entities))
    if comp.dropped:
        result.diagnostics[:] = _without_follow_ups(result.diagnostics, comp.dropped, result.index)
    if any(d.code == "import" for d in result.diagnostics):
        # A module that failed to import would have defined names: do not bury
        # the real error under "unknown name" for each of them.
        result.diagnostics[:] = [d for d in result.diagnostics if d.code != "undeclared"]
    result.diagnostics[:] = without_silenced(result.diagnostics)  # `# profeta: ignore[code]` (silence.py)
    result.diagnostics.sort(key=_order)
    if result.ok:
        result.program = program
    return result


def _without_follow_ups(diagnostics: list[Diagnostic], dropped: list[S.Plan], index: Index) -> list[Diagnostic]:
    """Leave out findings that only follow from plans dropped for an error.

    A goal plan with a mistake is left out of the program; "no plan achieves
    goal `g`" would then repeat the mistake in other words, and so would "no
    `set_stage` enters stage s" when the dropped plan held ``set_stage("s")``.
    """
    goals = {p.head.name for p in dropped if p.sign in ("", "-")}
    stages = set()
    for plan in dropped:
        body = plan.body if isinstance(plan.body, tuple) else ()
        for item in body:
            if isinstance(item, S.Call) and item.name == "set_stage" and item.args and isinstance(item.args[0], S.Str):
                stages.add(item.args[0].value)

    def named(d: Diagnostic, kind: str, same_column: bool) -> set:
        s = d.span
        if s is None:
            return set()
        return {
            r.name for r in index.in_file(s.file)
            if r.kind == kind and r.span.line == s.line and (not same_column or r.span.column == s.column)
        }

    out = []
    for d in diagnostics:
        if d.code == "no-plan" and named(d, "entity", True) & goals:
            continue
        if d.code == "stage" and d.severity is Severity.WARNING and named(d, "stage", False) & stages:
            continue
        out.append(d)
    return out


def _order(d: Diagnostic) -> tuple:
    s = d.span
    return (s.file, s.line, s.column) if s else ("", 0, 0)


def compile_text(text: str, path: str = "<string>", *, run_imports: bool = True) -> Compiled:
    """Compile ``text`` as if it were the file ``path``."""
    return compile_file(path, text, run_imports=run_imports)
