"""Compile ``.pfa`` files to the Plan IR (the same IR the Python DSL builds).

Two passes over the include tree:

1. *load*: parse each file, run its imports, read its declarations,
   constants, options and plan groups (``def``), so that every name is
   known before any plan is compiled (a plan may use a name declared
   further down);
2. *emit*: walk the lines in program order, compiling plans, expanding
   group instances in the stage where they appear, and collecting the
   set-up lines (sensors, initial beliefs and goals).

Every mistake becomes a :class:`~profeta_lang.errors.Diagnostic`; a plan
with an error is left out and compiling goes on, so one run reports them
all. Nothing here raises for a user mistake.
"""

from __future__ import annotations

import builtins as _py_builtins
import difflib
import importlib
import inspect
import sys
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import builtins as pb
from .. import ir
from ..entities import (
    Action,
    AsyncAction,
    AsyncSensor,
    Belief,
    Goal,
    Reactor,
    Sensor,
    SingletonBelief,
    make_belief_class,
    make_goal_class,
)
from ..errors import Diagnostic, ProfetaError, Severity
from ..ir import BeliefKind, DeclKind, Span, TriggerKind
from ..pyexec import guard_from_source, statement_from_source
from ..report import register_source
from ..terms import Var, is_var_name, to_term
from . import syntax as S
from .parser import parse
from .source import read_source

__all__ = ["Entity", "Compiled", "compile_file", "compile_text", "stdlib_dir", "KNOWN_OPTIONS"]

#: Program options a runner honours, with what they mean.
KNOWN_OPTIONS = {
    "virtual_time": "run on a virtual clock by default (simulated worlds)",
    "poll_period": "seconds between sensor polls while idle",
    "max_cycles": "default cycle limit for `profeta run`",
    "wall_timeout": "default wall-time limit in seconds for `profeta run`",
}

_BASES = {Action, AsyncAction, Sensor, AsyncSensor, Belief, SingletonBelief, Reactor, Goal}
_KIND_OF_DECL = {
    "belief": DeclKind.BELIEF,
    "singleton": DeclKind.SINGLETON,
    "reactor": DeclKind.REACTOR,
    "goal": DeclKind.GOAL,
    "action": DeclKind.ACTION,
}
_BELIEF_KINDS = {
    DeclKind.BELIEF: BeliefKind.BELIEF,
    DeclKind.SINGLETON: BeliefKind.SINGLETON,
    DeclKind.REACTOR: BeliefKind.REACTOR,
}
_KIND_WORDS = {
    DeclKind.BELIEF: "a belief",
    DeclKind.SINGLETON: "a singleton belief",
    DeclKind.REACTOR: "a reactor",
    DeclKind.GOAL: "a goal",
    DeclKind.ACTION: "an action",
    DeclKind.SENSOR: "a sensor",
}
_LITERAL_NAMES = {"True": True, "False": False, "None": None}
MAX_EXPANSION_DEPTH = 50


def stdlib_dir() -> Path:
    """Where the standard ``.pfa`` library is: inside the installed package, else in the checkout."""
    here = Path(__file__).resolve().parent.parent
    installed = here / "_data" / "stdlib"
    if installed.is_dir():
        return installed
    return here.parent / "stdlib"


def _forget_other_copy(top: str, directory: str) -> None:
    """Drop ``top`` (and its submodules) from ``sys.modules`` when it was loaded from
    elsewhere but ``directory`` has a module of that name: the file's own wins.

    Two programs in different folders may each have their own ``actions.py``;
    without this, the second program to load (in one test run, or one REPL
    session) would get the first one's.
    """
    loaded = sys.modules.get(top)
    if loaded is None:
        return
    here = Path(directory)
    local = next((p for p in (here / f"{top}.py", here / top / "__init__.py") if p.is_file()), None)
    if local is None:
        return
    file = getattr(loaded, "__file__", None)
    try:
        if file is not None and Path(file).resolve() == local.resolve():
            return
    except OSError:
        return
    for name in [n for n in sys.modules if n == top or n.startswith(top + ".")]:
        del sys.modules[name]


def kind_of_class(cls: Any) -> DeclKind | None:
    """What a Python class stands for in plans, or None when it is not an entity class."""
    if not isinstance(cls, type) or cls in _BASES:
        return None
    if issubclass(cls, Action):
        return DeclKind.ACTION
    if issubclass(cls, Sensor):
        return DeclKind.SENSOR
    if issubclass(cls, Reactor):
        return DeclKind.REACTOR
    if issubclass(cls, SingletonBelief):
        return DeclKind.SINGLETON
    if issubclass(cls, Belief):
        return DeclKind.BELIEF
    if issubclass(cls, Goal):
        return DeclKind.GOAL
    return None


def atom_name_of(cls: type) -> str:
    """The name a class's instances carry in atoms (``name`` for beliefs and goals)."""
    if issubclass(cls, (Belief, Goal)):
        return cls.name
    return cls.__name__


@dataclass(slots=True)
class Entity:
    """A name plans can use: its kind, arity (None: any), class and where it was declared."""

    name: str
    kind: DeclKind
    arity: int | None
    cls: Any
    span: Span | None
    origin: str
    """``builtin``, ``python`` (imported) or ``pfa`` (declared in a file)."""

    @property
    def belief_kind(self) -> BeliefKind | None:
        return _BELIEF_KINDS.get(self.kind)

    @property
    def is_belief(self) -> bool:
        return self.kind in _BELIEF_KINDS


@dataclass(slots=True)
class BodyList:
    """A list given to a plan group: its items stay syntax until the group uses them."""

    items: tuple
    env: dict
    unit: "Unit"
    span: Span | None

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        return f"BodyList({len(self.items)} items)"


@dataclass(slots=True)
class Thunk:
    """A call (or ``+b``/``-b``) given to a group, compiled where it is used."""

    node: Any
    env: dict
    unit: "Unit"


@dataclass(slots=True)
class Unit:
    """One loaded file: its syntax, its Python namespace and its constants."""

    path: str
    tree: S.File | None
    namespace: dict
    consts: dict = field(default_factory=dict)


@dataclass(slots=True)
class Compiled:
    """What compiling a program gives: the IR (None when it has errors) and every finding."""

    program: ir.Program | None
    diagnostics: list[Diagnostic]
    stages: dict[str, Span | None] = field(default_factory=dict)
    """Every ``stage(...)`` line, by name."""
    arg_spans: dict[int, tuple] = field(default_factory=dict)
    """id(atom) -> the span of each argument, for the checker."""
    entities: dict[str, Entity] = field(default_factory=dict)
    plans: tuple[ir.Plan, ...] = ()
    """The plans compiled, even when other lines have errors."""
    plan_sites: dict[int, str] = field(default_factory=dict)
    """id(plan) -> where its plan group was instantiated."""
    constants: dict[str, Any] = field(default_factory=dict)
    """The root file's ``const`` values, by name (for a REPL typing terms)."""

    @property
    def ok(self) -> bool:
        return not any(d.severity is Severity.ERROR for d in self.diagnostics)


class _PlanError(Exception):
    """Internal: abandon the current line (the diagnostic is already recorded)."""


class Compiler:
    """Compiles one program (a root file and what it includes)."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []
        self.entities: dict[str, Entity] = {}
        self.groups: dict[str, tuple[S.Def, Unit]] = {}
        self.units: dict[str, Unit] = {}
        self.order: list[Unit] = []
        self.plans: list[ir.Plan] = []
        self.setup: list[Any] = []
        self.options: dict[str, Any] = {}
        self.stages: dict[str, Span | None] = {}
        self.arg_spans: dict[int, tuple] = {}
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
        return _with_site(hint, self.sites[-1])

    def fail(self, message: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
        self.error(message, span, hint, code)
        raise _PlanError

    # ------------------------------------------------------------ entities

    def _install_builtins(self) -> None:
        for name, cls in pb.BUILTIN_ACTIONS.items():
            self.entities[name] = Entity(name, DeclKind.ACTION, None, cls, None, "builtin")
        for name, (cls, arity) in pb.BUILTIN_BELIEFS.items():
            kind = DeclKind.REACTOR if issubclass(cls, Reactor) else DeclKind.BELIEF
            self.entities[name] = Entity(name, kind, arity, cls, None, "builtin")

    def _add_python_entity(self, name: str, cls: type, span: Span | None) -> None:
        kind = kind_of_class(cls)
        if kind is None:
            return
        old = self.entities.get(name)
        if old is None:
            self.entities[name] = Entity(name, kind, None, cls, span, "python")
            return
        if old.cls is cls:
            return
        if old.origin == "pfa" and old.kind == kind and getattr(old.cls, "_pfa_made", False):
            # A declaration in a .pfa file adopts the Python class of the same name.
            old.cls = cls
            return
        if old.origin == "builtin":
            return  # a module re-exporting something else under a built-in name: keep the built-in
        where = f" (declared at {old.span})" if old.span else ""
        self.error(
            f"`{name}` is defined twice: as {_KIND_WORDS[old.kind]}{where} and by this import",
            span,
            "rename one of them, or import only the names you need: `from module import a, b`",
        )

    def _declare(self, item: S.DeclItem, kind: DeclKind) -> None:
        name = item.name
        if item.arity is None:
            self.error(
                f"the declaration of `{name}` needs its number of arguments",
                item.span,
                f"write `{name}/N`, for example `{name}/0` or `{name}/2`",
                "decl-arity",
            )
            return
        if item.arity < 0:
            self.error(f"the arity of `{name}` must be a whole number", item.span, f"write `{name}/N`", "decl-arity")
            return
        old = self.entities.get(name)
        if old is not None:
            if old.origin == "builtin":
                self.error(f"`{name}` is a built-in {old.kind.value}; it cannot be declared again", item.span)
                return
            if old.kind != kind:
                where = f" at {old.span}" if old.span else ""
                self.error(
                    f"`{name}` is already {_KIND_WORDS[old.kind]}{where}; here it is declared as {_KIND_WORDS[kind]}",
                    item.span,
                    None,
                    "decl-conflict",
                )
                return
            if old.arity is not None and old.arity != item.arity:
                self.error(
                    f"`{name}` was declared with {old.arity} argument{'s' if old.arity != 1 else ''}"
                    f"{' at ' + str(old.span) if old.span else ''}; here with {item.arity}",
                    item.span,
                    None,
                    "decl-conflict",
                )
                return
            old.arity = item.arity
            if old.origin != "python":
                old.span = old.span or item.span
            return
        if kind == DeclKind.ACTION:
            self.error(
                f"action `{name}` has no implementation",
                item.span,
                "actions are Python classes: import the module that defines it before declaring its arity",
                "undeclared",
            )
            return
        if kind == DeclKind.GOAL:
            cls = make_goal_class(name)
        else:
            cls = make_belief_class(name, _BELIEF_KINDS[kind])
        cls._pfa_made = True
        self.entities[name] = Entity(name, kind, item.arity, cls, item.span, "pfa")

    def _unknown(self, name: str, span: Span | None, role: str, arity: int | None = None) -> None:
        close = difflib.get_close_matches(name, list(self.entities), n=1, cutoff=0.75)
        n = "N" if arity is None else str(arity)
        if close:
            hint = f"did you mean `{close[0]}`?"
        elif role in ("trigger +", "trigger -", "context", "believe", "body +", "body -"):
            hint = f"declare it: `belief {name}/{n}` (or `singleton`, `reactor`)"
        elif role == "trigger":
            hint = f"declare it: `goal {name}/{n}`"
        elif role == "sensor":
            hint = "sensors are Python classes: import the module that defines it"
        else:
            hint = f"import the Python module that defines the action, or declare a goal: `goal {name}/{n}`"
        self.error(f"unknown name `{name}`: not a declared belief or goal, nor an imported action", span, hint, "undeclared")

    def entity_for(self, call: S.Call, env: dict, role: str) -> Entity:
        """The entity ``call`` names (a group parameter may hold one)."""
        name = call.name
        if name in env:
            value = env[name]
            kind = kind_of_class(value)
            if kind is None:
                self.fail(
                    f"parameter `{name}` holds {_describe_value(value)}, which cannot be called",
                    call.name_span,
                    "pass the name of an action, belief or goal for this parameter",
                )
            ent = self._entity_by_class(value)
            return ent
        ent = self.entities.get(name)
        if ent is None:
            if name in self.groups:
                self.fail(
                    f"`{name}` is a plan group; it can only be instantiated on a line of its own",
                    call.name_span,
                )
            self._unknown(name, call.name_span, role, len(call.args))
            raise _PlanError
        return ent

    def _entity_by_class(self, cls: type) -> Entity:
        for ent in self.entities.values():
            if ent.cls is cls:
                return ent
        kind = kind_of_class(cls)
        assert kind is not None
        return Entity(atom_name_of(cls), kind, None, cls, None, "python")

    def _check_arity(self, ent: Entity, n: int, span: Span | None) -> None:
        if ent.arity is not None:
            if n != ent.arity:
                plural = "s" if ent.arity != 1 else ""
                self.fail(
                    f"`{ent.name}` takes {ent.arity} argument{plural}, but {n} {'is' if n == 1 else 'are'} given here",
                    span,
                    f"see its declaration at {ent.span}" if ent.span else None,
                    "arity",
                )
            return
        seen = self.used_arity.get(ent.name)
        if seen is None:
            self.used_arity[ent.name] = (n, span)
        elif seen[0] != n and ent.origin != "builtin":  # built-ins (show_line...) take any number
            self.warning(
                f"`{ent.name}` is used with {n} argument{'s' if n != 1 else ''} here, but with {seen[0]} at "
                f"{seen[1]}",
                span,
                f"declare its arity (`{ent.kind.value} {ent.name}/N`) to make this an error",
                "arity",
            )

    # ------------------------------------------------------------ values

    def value_of(self, node: Any, env: dict, unit: Unit, *, group_arg: bool = False) -> Any:
        """The Python value of an argument node (the DSL's meaning)."""
        if isinstance(node, (S.Str, S.Num)):
            return node.value
        if isinstance(node, S.Name):
            return self._lookup(node, env, unit)
        if isinstance(node, S.TupleV):
            return tuple(self.value_of(i, env, unit) for i in node.items)
        if isinstance(node, S.ListV):
            if group_arg:
                return BodyList(node.items, env, unit, node.span)
            return [self.value_of(i, env, unit) for i in node.items]
        if isinstance(node, (S.Call, S.Signed)):
            if group_arg:
                return Thunk(node, env, unit)
            what = f"`{node.name}(...)`" if isinstance(node, S.Call) else f"`{node.sign}{node.call.name}(...)`"
            self.fail(
                f"{what} cannot be an argument here",
                node.span,
                "arguments are values: strings, numbers, variables in quotes (\"X\") or constants",
            )
        self.fail(f"not a value: {node!r}", getattr(node, "span", None))

    def _lookup(self, node: S.Name, env: dict, unit: Unit) -> Any:
        name = node.id
        if name in env:
            return env[name]
        if name in unit.consts:
            return unit.consts[name]
        if name in _LITERAL_NAMES:
            return _LITERAL_NAMES[name]
        if name in unit.namespace and name != "__builtins__":
            return unit.namespace[name]
        ent = self.entities.get(name)
        if ent is not None:
            return ent.cls
        if is_var_name(name):
            hint = f'a variable is written in double quotes: "{name}"'
        elif name[:1].islower():
            hint = f'a string constant is written in quotes: "{name}"; or define it: `const {name} = ...`'
        else:
            hint = None
        self.fail(f"unknown name `{name}`", node.span, hint, "undeclared")

    def term_of(self, node: Any, env: dict, unit: Unit) -> Any:
        value = self.value_of(node, env, unit)
        if isinstance(value, BodyList):
            value = [self.value_of(i, value.env, value.unit) for i in value.items]
        if isinstance(value, Thunk):
            self.fail("a call cannot be an argument", node.span)
        return to_term(value)

    def atom_of(self, call: S.Call, ent: Entity, env: dict, unit: Unit) -> ir.Atom:
        args = tuple(self.term_of(a, env, unit) for a in call.args)
        self._check_arity(ent, len(args), call.name_span)
        atom = ir.Atom(atom_name_of(ent.cls), args, call.span)
        self.arg_spans[id(atom)] = tuple(getattr(a, "span", None) for a in call.args)
        return atom

    # ------------------------------------------------------------ pass 1: load

    def load(self, path: str, text: str | None = None, included_from: Span | None = None) -> Unit | None:
        key = path if text is not None else str(Path(path).resolve())
        if key in self.units:
            return self.units[key]
        text, problems = read_source(path, text, included_from)  # BOM stripped; a bad byte is reported where it is
        self.diagnostics.extend(problems)
        if text is None:
            return None
        register_source(path, text if text.endswith("\n") else text + "\n")
        tree, diags = parse(text, path)
        self.diagnostics.extend(diags)
        namespace: dict = {"__builtins__": _py_builtins, "__name__": f"pfa:{Path(path).stem}", "__file__": path}
        unit = Unit(path, tree, namespace)
        self.units[key] = unit
        self.order.append(unit)
        if tree is None:
            return unit
        directory = str(Path(path).resolve().parent)
        for st in tree.statements:
            try:
                self._load_statement(st, unit, directory)
            except _PlanError:
                pass
        return unit

    def _load_statement(self, st: Any, unit: Unit, directory: str) -> None:
        if isinstance(st, S.ImportModule):
            module = self._import(st.module, st.span, directory)
            if module is None:
                return
            if st.alias:
                unit.namespace[st.alias] = module
            else:
                top = st.module.split(".")[0]
                unit.namespace[top] = sys.modules.get(top, module)
            for name in _public_names(module):
                self._add_python_entity(name, getattr(module, name, None), st.span)
        elif isinstance(st, S.ImportFrom):
            if st.module.split(".")[0] == "profeta" and st.module != "profeta_lang":
                self.warning(
                    f"`from {st.module} import ...` is not needed in a .pfa file; this line is ignored",
                    st.span,
                    "the built-ins (Belief, show_line, halt, ...) are always available",
                )
                return
            module = self._import(st.module, st.span, directory)
            if module is None:
                return
            names = [(n, None) for n in _public_names(module)] if st.star else list(st.names)
            for name, alias in names:
                if not hasattr(module, name):
                    try:
                        value = importlib.import_module(f"{st.module}.{name}")
                    except Exception:
                        self.error(f"module `{st.module}` has no name `{name}`", st.span, None, "import")
                        continue
                else:
                    value = getattr(module, name)
                unit.namespace[alias or name] = value
                self._add_python_entity(alias or name, value, st.span)
        elif isinstance(st, S.Include):
            target = self._resolve_include(st.target.value, unit.path)
            if target is None:
                self.error(
                    f"cannot find the file to include: `{st.target.value}`",
                    st.target.span,
                    "a bare name (`include \"nav\"`) is looked up in the standard library; "
                    "a path is relative to this file",
                    "include",
                )
                return
            self.load(str(target), included_from=st.target.span)
        elif isinstance(st, S.Decl):
            for item in st.items:
                self._declare(item, _KIND_OF_DECL[st.kind])
        elif isinstance(st, S.Const):
            if st.name in unit.consts:
                self.error(f"constant `{st.name}` is defined twice", st.span)
                return
            value = self.value_of(st.value, {}, unit)
            if isinstance(value, Thunk) or isinstance(value, BodyList):
                self.fail("a constant is a value", st.span)
            unit.consts[st.name] = value
            unit.namespace[st.name] = value
        elif isinstance(st, S.Option):
            value = self.value_of(st.value, {}, unit)
            if st.name not in KNOWN_OPTIONS:
                close = difflib.get_close_matches(st.name, list(KNOWN_OPTIONS), n=1)
                self.warning(
                    f"unknown option `{st.name}`",
                    st.span,
                    f"did you mean `{close[0]}`?" if close else "known options: " + ", ".join(KNOWN_OPTIONS),
                )
            self.options[st.name] = value
        elif isinstance(st, S.Def):
            if st.name in self.groups:
                other = self.groups[st.name][0]
                self.error(f"plan group `{st.name}` is defined twice (first at {other.span})", st.span)
                return
            if len(set(st.params)) != len(st.params):
                self.error(f"plan group `{st.name}` has two parameters with the same name", st.span)
            self.groups[st.name] = (st, unit)

    def _import(self, module: str, span: Span | None, directory: str) -> Any:
        # The .pfa file's own folder first, so that its modules win over
        # installed ones and over another program's folder added before.
        if not sys.path or sys.path[0] != directory:
            if directory in sys.path:
                sys.path.remove(directory)
            sys.path.insert(0, directory)
        _forget_other_copy(module.split(".")[0], directory)
        try:
            return importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name and module.startswith(exc.name):
                self.error(
                    f"cannot import Python module `{module}`: no such module",
                    span,
                    "a module next to the .pfa file (or installed) is found; check the spelling",
                    "import",
                )
            else:
                self.error(f"importing `{module}` failed: {exc}", span, None, "import")
        except SyntaxError as exc:
            self.error(
                f"importing `{module}` failed: Python syntax error in {exc.filename}:{exc.lineno}: {exc.msg}",
                span,
                None,
                "import",
            )
        except Exception as exc:  # the user's module raised while importing
            frames = traceback.extract_tb(exc.__traceback__)
            where = f" at {frames[-1].filename}:{frames[-1].lineno}" if frames else ""
            self.error(
                f"importing `{module}` failed: {type(exc).__name__}: {exc}{where}",
                span,
                None,
                "import",
            )
        return None

    def _resolve_include(self, target: str, from_path: str) -> Path | None:
        base = Path(from_path).resolve().parent
        candidates = []
        if "/" in target or target.endswith(".pfa"):
            candidates.append(base / target)
            candidates.append(base / (target + ".pfa"))
        else:
            candidates.append(base / (target + ".pfa"))
            candidates.append(stdlib_dir() / (target + ".pfa"))
        for c in candidates:
            if c.is_file():
                return c
        return None

    # ------------------------------------------------------------ pass 2: emit

    def finish_load(self) -> None:
        """Make every entity class visible to the Python of every file (guards, conditions)."""
        for unit in self.order:
            for name, ent in self.entities.items():
                unit.namespace.setdefault(name, ent.cls)

    def emit(self, unit: Unit) -> None:
        if unit.tree is None:
            return
        root = {key for key, u in self.units.items() if u is unit}
        root.add(str(Path(unit.path).resolve()))
        self._emit_lines(unit.tree.statements, unit, {}, None, 0, toplevel=True, emitted=root)

    def _emit_lines(
        self, lines: tuple, unit: Unit, env: dict, stage: str | None, depth: int, *, toplevel: bool, emitted: set
    ) -> str | None:
        for st in lines:
            try:
                if isinstance(st, S.Plan):
                    plan = self.compile_plan(st, unit, env, stage)
                    if plan is not None:
                        self.plans.append(plan)
                elif isinstance(st, S.Stage):
                    if not toplevel:
                        self.fail("`stage(...)` cannot be inside a `def` or `if` block", st.span)
                    stage = st.name.value
                    self.stages.setdefault(stage, st.span)
                elif isinstance(st, S.Instance):
                    self._instantiate(st.call, unit, env, stage, depth)
                elif isinstance(st, S.If):
                    stage = self._emit_if(st, unit, env, stage, depth, toplevel, emitted)
                elif isinstance(st, S.Include):
                    target = self._resolve_include(st.target.value, unit.path)
                    if target is not None:
                        key = str(target.resolve())
                        sub = self.units.get(key)
                        if sub is not None and key not in emitted:
                            emitted.add(key)
                            self._emit_lines(
                                sub.tree.statements if sub.tree else (), sub, {}, None, 0, toplevel=True, emitted=emitted
                            )
                elif isinstance(st, (S.SensorLine, S.Believe, S.AchieveLine, S.ProfetaCall)):
                    if not toplevel:
                        self.fail("set-up lines (sensor, believe, achieve) cannot be inside a `def` or `if`", st.span)
                    self._setup(st, unit)
                elif isinstance(st, S.Pass):
                    pass
                elif isinstance(st, (S.Decl, S.ImportModule, S.ImportFrom, S.Const, S.Option, S.Def)):
                    if not toplevel:
                        self.fail(f"a `{_keyword(st)}` line cannot be inside a `def` or `if` block", st.span)
            except _PlanError:
                continue
        return stage

    def _emit_if(self, st: S.If, unit: Unit, env: dict, stage: str | None, depth: int, toplevel: bool, emitted: set):
        for cond, span, body in st.branches:
            if cond is None:
                return self._emit_lines(body, unit, env, stage, depth, toplevel=False, emitted=emitted)
            scope = dict(unit.namespace)
            scope.update(unit.consts)
            scope.update({k: _py_value(v) for k, v in env.items()})
            try:
                code = compile(cond, unit.path, "eval")
            except SyntaxError as exc:
                col = span.column + max(0, (exc.offset or 1) - 1) if span else 1
                self.fail(f"Python syntax error in condition: {exc.msg}", Span(unit.path, span.line, col) if span else None)
            try:
                value = eval(code, scope)
            except Exception as exc:
                self.fail(f"this condition raised {type(exc).__name__}: {exc}", span)
            if value:
                return self._emit_lines(body, unit, env, stage, depth, toplevel=False, emitted=emitted)
        return stage

    def _instantiate(self, call: S.Call, unit: Unit, env: dict, stage: str | None, depth: int) -> None:
        group = self.groups.get(call.name)
        if group is None:
            ent = self.entities.get(call.name)
            if ent is not None and ent.kind == DeclKind.GOAL:
                self.fail(
                    f"`{call.name}(...)` on its own line does nothing",
                    call.span,
                    f"a goal plan is `{call.name}(...) >> [ ... ]`; to pursue the goal at start write "
                    f"`achieve {call.name}(...)`",
                )
            if ent is not None:
                self.fail(
                    f"`{call.name}(...)` on its own line does nothing",
                    call.span,
                    "a plan is `trigger >> [ ... ]`; a line holding only a call must instantiate a plan group (`def`)",
                )
            close = difflib.get_close_matches(call.name, list(self.groups), n=1)
            self.fail(
                f"unknown plan group `{call.name}`",
                call.name_span,
                f"did you mean `{close[0]}`?" if close else "define it first: `def name(params):` with its plans indented",
                "undeclared",
            )
        definition, def_unit = group
        if depth > MAX_EXPANSION_DEPTH:
            self.fail(f"plan group `{call.name}` instantiates itself without end", call.span)
        if len(call.args) != len(definition.params):
            n = len(definition.params)
            self.fail(
                f"plan group `{call.name}` takes {n} argument{'s' if n != 1 else ''}, but {len(call.args)} "
                f"{'is' if len(call.args) == 1 else 'are'} given",
                call.name_span,
                f"its parameters: ({', '.join(definition.params)}), defined at {definition.span}",
                "arity",
            )
        values = {p: self.value_of(a, env, unit, group_arg=True) for p, a in zip(definition.params, call.args)}
        self.sites.append(f"`{call.name}(...)` at {call.span}")
        try:
            self._emit_lines(definition.body, def_unit, values, stage, depth + 1, toplevel=False, emitted=set())
        finally:
            self.sites.pop()

    # ------------------------------------------------------------ plans

    def compile_plan(self, node: S.Plan, unit: Unit, env: dict, stage: str | None) -> ir.Plan | None:
        before = len(self.diagnostics)
        namespace = unit.namespace
        if env:
            namespace = dict(unit.namespace)
            namespace.update({k: _py_value(v) for k, v in env.items()})
        try:
            trigger = self._trigger(node, unit, env)
        except _PlanError:
            trigger = None
        context = []
        for item in node.context:
            try:
                context.append(self._context_item(item, unit, env, namespace))
            except _PlanError:
                pass
        body = []
        for item, ienv, iunit in self._body_items(node.body, unit, env):
            try:
                body.append(self._step(item, iunit, ienv))
            except _PlanError:
                pass
        if trigger is None or any(d.severity is Severity.ERROR for d in self.diagnostics[before:]):
            return None
        plan = ir.Plan(trigger, tuple(context), tuple(body), stage, node.span, namespace)
        if self.sites:
            self.plan_sites[id(plan)] = self.sites[-1]
        return plan

    def _trigger(self, node: S.Plan, unit: Unit, env: dict) -> ir.Trigger:
        head = node.head
        sign = node.sign
        role = f"trigger {sign}".strip()
        ent = self.entity_for(head, env, role)
        if ent.kind == DeclKind.GOAL:
            atom = self.atom_of(head, ent, env, unit)
            if sign == "+":
                self.fail(
                    f"`+{head.name}(...)`: `{head.name}` is a goal, and goals are not asserted",
                    head.name_span,
                    f"a goal plan is written `{head.name}(...) >> [ ... ]`, a failure plan `-{head.name}(...) >> [ ... ]`",
                    "kind",
                )
            return ir.Trigger(TriggerKind.FAIL if sign == "-" else TriggerKind.ACHIEVE, atom, None)
        if ent.is_belief:
            atom = self.atom_of(head, ent, env, unit)
            if sign == "":
                self.fail(
                    f"`{head.name}` is {_KIND_WORDS[ent.kind]}: a plan on it starts with `+` or `-`",
                    head.name_span,
                    f"write `+{head.name}(...)` to react when it is asserted; goal plans need a goal "
                    f"(`goal {head.name}/N`)",
                    "kind",
                )
            return ir.Trigger(TriggerKind.ADD if sign == "+" else TriggerKind.DEL, atom, ent.belief_kind)
        self.fail(
            f"`{head.name}` is {_KIND_WORDS[ent.kind]}; a plan is triggered by a belief event or a goal",
            head.name_span,
            None,
            "kind",
        )

    def _context_item(self, item: Any, unit: Unit, env: dict, namespace: dict) -> ir.ContextItem:
        if isinstance(item, S.GuardText):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    guard = guard_from_source(item.expr, namespace, item.expr_span)
                except ProfetaError as exc:
                    self.fail(exc.message, exc.span or item.span, exc.hint, "python")
            self._python_warnings(caught, item.expr_span, "guard")
            return guard
        ent = self.entity_for(item, env, "context")
        if not ent.is_belief:
            self.fail(
                f"`{item.name}` is {_KIND_WORDS[ent.kind]}; a context holds beliefs and `(lambda: ...)` guards",
                item.name_span,
                None,
                "kind",
            )
        return ir.BeliefQuery(self.atom_of(item, ent, env, unit))

    def _body_items(self, body: Any, unit: Unit, env: dict):
        if isinstance(body, S.Name):
            name = body.id
            value = env.get(name, unit.consts.get(name))
            if isinstance(value, BodyList):
                return [(i, value.env, value.unit) for i in value.items]
            if isinstance(value, list):
                self.error(
                    f"`{name}` holds a list of values, not of plan steps",
                    body.span,
                    None,
                )
                return []
            if name not in env and name not in unit.consts:
                self.error(
                    f"unknown name `{name}` after `>>`",
                    body.span,
                    "a body is a list in brackets: `>> [ ... ]` (or a group parameter holding one)",
                    "undeclared",
                )
                return []
            self.error(f"`{name}` does not hold a plan body (a list)", body.span)
            return []
        return [(i, env, unit) for i in body]

    def _step(self, item: Any, unit: Unit, env: dict) -> ir.Step:
        if isinstance(item, S.Str):
            return self._statement(item.value, item.raw, item.span)
        if isinstance(item, S.Name):
            if item.id in env:
                value = env[item.id]
                if isinstance(value, Thunk):
                    return self._step(value.node, value.unit, value.env)
                if isinstance(value, str):
                    return self._statement(value, None, item.span)
                self.fail(
                    f"parameter `{item.id}` holds {_describe_value(value)}, not a plan step",
                    item.span,
                    "a list of steps is used as a whole body: `>> " + item.id + "`" if isinstance(value, BodyList) else None,
                )
            ent = self.entities.get(item.id)
            if ent is not None:
                self.fail(
                    f"`{item.id}` must be called: write `{item.id}()`",
                    item.span,
                    "beliefs, goals and actions in a body are always written with brackets",
                    "syntax",
                )
            close = difflib.get_close_matches(item.id, list(self.entities), n=1, cutoff=0.6)
            self.fail(
                f"unknown name `{item.id}` in the body",
                item.span,
                (f"did you mean `{close[0]}()`?" if close else "an action is called with brackets: `name()`"),
                "undeclared",
            )
        if isinstance(item, S.Signed):
            call = item.call
            ent = self.entity_for(call, env, "body " + item.sign)
            atom = self.atom_of(call, ent, env, unit)
            if ent.is_belief:
                if item.sign == "+":
                    return ir.AddBelief(atom, ent.belief_kind)
                return ir.DelBelief(atom, ent.belief_kind)
            if ent.kind == DeclKind.GOAL:
                if item.sign == "-":
                    return ir.DropGoal(atom)
                self.fail(
                    f"`+{call.name}(...)`: `{call.name}` is a goal; a goal is pursued by naming it",
                    item.span,
                    f"write `{call.name}(...)` to achieve it",
                    "kind",
                )
            self.fail(
                f"`{item.sign}{call.name}(...)`: `{call.name}` is {_KIND_WORDS[ent.kind]}, not a belief",
                item.span,
                f"call an action without a sign: `{call.name}(...)`" if ent.kind == DeclKind.ACTION else None,
                "kind",
            )
        if isinstance(item, S.Call):
            if item.name == "set_stage" and item.name not in env:
                if len(item.args) != 1:
                    self.fail("`set_stage` takes one argument, the stage's name", item.name_span, None, "arity")
                value = self.value_of(item.args[0], env, unit)
                return pb.set_stage(value, span=item.span)
            ent = self.entity_for(item, env, "body")
            atom = self.atom_of(item, ent, env, unit)
            if ent.kind == DeclKind.ACTION:
                return ir.ActionCall(atom, ent.cls)
            if ent.kind == DeclKind.GOAL:
                return ir.Achieve(atom)
            if ent.is_belief:
                self.fail(
                    f"`{item.name}` is {_KIND_WORDS[ent.kind]}: in a body, write `+{item.name}(...)` to assert it "
                    f"or `-{item.name}(...)` to retract it",
                    item.name_span,
                    None,
                    "kind",
                )
            self.fail(f"`{item.name}` is a sensor; sensors are added with `sensor {item.name}(...)`", item.name_span)
        what = getattr(item, "raw", None) or type(item).__name__
        self.fail(f"`{what}` is not a plan step", getattr(item, "span", None), None)

    def _statement(self, source: str, raw: str | None, span: Span | None) -> ir.Statement:
        mapped = span
        if span is not None and raw is not None and raw[:1] in "\"'" and "\n" not in source:
            quote = 3 if raw[:3] in ('"""', "'''") else 1
            lead = len(source) - len(source.lstrip(" \t"))
            mapped = Span(span.file, span.line, span.column + quote + lead, span.end_line, span.end_column)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                stmt = statement_from_source(source, mapped)
            except ProfetaError as exc:
                self.fail(exc.message, exc.span or span, exc.hint, "python")
        self._python_warnings(caught, mapped, "statement")
        # Keep the span of the whole string for diagnostics and traces.
        return ir.Statement(stmt.source, stmt.code, span)

    def _python_warnings(self, caught: list, span: Span | None, what: str) -> None:
        """Python's own warnings about a snippet (``is`` with a literal, a bad escape) as diagnostics."""
        seen = set()
        for w in caught:
            text = str(w.message)
            if text in seen:
                continue
            seen.add(text)
            self.warning(f"Python warns about this {what}: {text}", span, None, "python")

    # ------------------------------------------------------------ set-up

    def _setup(self, st: Any, unit: Unit) -> None:
        if isinstance(st, S.ProfetaCall):
            method = st.method
            if method in ("start", "run"):
                self.warning(
                    f"`PROFETA.{method}()` is not needed in a .pfa file; this line is ignored",
                    st.span,
                    "`profeta run FILE.pfa` starts and runs the program",
                )
                return
            if method in ("assert_belief", "add_belief", "achieve", "add_sensor"):
                if len(st.args) != 1 or not isinstance(st.args[0], S.Call):
                    self.fail(f"`PROFETA.{method}` takes one belief, goal or sensor: `PROFETA.{method}(name(...))`", st.span)
                call = st.args[0]
                if method == "achieve":
                    return self._setup(S.AchieveLine(call, call.span), unit)
                if method == "add_sensor":
                    return self._setup(S.SensorLine(call, call.span), unit)
                return self._setup(S.Believe(call, call.span), unit)
            self.fail(
                f"`PROFETA.{method}` is not available in a .pfa file",
                st.span,
                "use `believe b(...)`, `achieve g(...)` or `sensor S(...)`",
            )
        if isinstance(st, S.SensorLine):
            call = st.call
            cls = unit.namespace.get(call.name)
            ent = self.entities.get(call.name)
            if kind_of_class(cls) != DeclKind.SENSOR:
                cls = ent.cls if ent is not None and ent.kind == DeclKind.SENSOR else None
            if cls is None:
                if ent is not None:
                    self.fail(f"`{call.name}` is {_KIND_WORDS[ent.kind]}, not a sensor", call.name_span, None, "kind")
                close = difflib.get_close_matches(
                    call.name, [n for n, e in self.entities.items() if e.kind == DeclKind.SENSOR], n=1
                )
                self.fail(
                    f"unknown sensor `{call.name}`",
                    call.name_span,
                    f"did you mean `{close[0]}`?" if close else "sensors are Python classes: import the module that defines it",
                    "undeclared",
                )
            args = tuple(self.value_of(a, {}, unit) for a in call.args)
            try:
                inspect.signature(cls).bind(*args)
            except TypeError as exc:
                self.fail(f"`{call.name}(...)`: {exc}", call.name_span, "see the sensor's __init__ in its Python module", "arity")
            except ValueError:
                pass  # no signature to check
            self.setup.append(ir.SensorSpec(cls.__name__, cls, args, call.span))
            return
        if isinstance(st, S.Believe):
            call = st.call
            ent = self.entity_for(call, {}, "believe")
            if not ent.is_belief:
                self.fail(
                    f"`{call.name}` is {_KIND_WORDS[ent.kind]}; `believe` takes a belief",
                    call.name_span,
                    f"to pursue a goal at start write `achieve {call.name}(...)`" if ent.kind == DeclKind.GOAL else None,
                    "kind",
                )
            atom = self.atom_of(call, ent, {}, unit)
            self._require_ground(atom, call, "an initial belief")
            self.setup.append(ir.InitialBelief(atom, ent.belief_kind))
            return
        if isinstance(st, S.AchieveLine):
            call = st.call
            ent = self.entity_for(call, {}, "trigger")
            if ent.kind != DeclKind.GOAL:
                self.fail(
                    f"`{call.name}` is {_KIND_WORDS[ent.kind]}; `achieve` takes a goal",
                    call.name_span,
                    f"for an initial belief write `believe {call.name}(...)`" if ent.is_belief else None,
                    "kind",
                )
            atom = self.atom_of(call, ent, {}, unit)
            self._require_ground(atom, call, "an initial goal")
            self.setup.append(ir.InitialGoal(atom))

    def _require_ground(self, atom: ir.Atom, call: S.Call, what: str) -> None:
        for arg, node in zip(atom.args, call.args):
            if type(arg) is Var:
                self.fail(
                    f"{what} takes constants only; \"{arg.name}\" is a variable",
                    getattr(node, "span", call.span),
                    None,
                    "ground",
                )

    # ------------------------------------------------------------ result

    def declarations(self) -> tuple[ir.Declaration, ...]:
        out = []
        for ent in self.entities.values():
            if ent.origin == "builtin":
                continue
            out.append(ir.Declaration(atom_name_of(ent.cls), ent.kind, ent.arity, ent.cls, ent.span))
        return tuple(out)


# ---------------------------------------------------------------- helpers


def _with_site(hint: str | None, site: str) -> str:
    note = f"in the plan group instantiated by {site}"
    return f"{hint} ({note})" if hint else note


def _public_names(module: Any) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return list(names)


def _describe_value(value: Any) -> str:
    if isinstance(value, BodyList):
        return "a list"
    if isinstance(value, Thunk):
        return "a plan step"
    if isinstance(value, str):
        return f'the string "{value}"'
    return repr(value)


def _py_value(value: Any) -> Any:
    """The value a group parameter has for the Python inside the group (guards, `if`)."""
    if isinstance(value, BodyList):
        return [_py_value(v) for v in value.items if not isinstance(v, (S.Call, S.Signed))]
    if isinstance(value, Thunk):
        return value
    if isinstance(value, (S.Str, S.Num)):
        return value.value
    return value


def _keyword(st: Any) -> str:
    return {
        S.Decl: "declaration",
        S.ImportModule: "import",
        S.ImportFrom: "from ... import",
        S.Const: "const",
        S.Option: "option",
        S.Def: "def",
    }.get(type(st), "set-up")


def compile_file(path: str, text: str | None = None) -> Compiled:
    """Compile the program whose root file is ``path`` (``text`` replaces its content when given).

    Never raises for a user mistake: look at ``Compiled.diagnostics``.
    """
    from .check import check

    comp = Compiler()
    root = comp.load(path, text)
    comp.finish_load()
    if root is not None:
        comp.emit(root)
    program = ir.Program(
        plans=tuple(comp.plans),
        declarations=comp.declarations(),
        setup=tuple(comp.setup),
        options=dict(comp.options),
    )
    result = Compiled(
        None, comp.diagnostics, comp.stages, comp.arg_spans, comp.entities, tuple(comp.plans), comp.plan_sites,
        dict(root.consts) if root is not None else {},
    )
    if not any(d.severity is Severity.ERROR for d in comp.diagnostics if d.code == "syntax"):
        result.diagnostics.extend(check(program, result))
    if any(d.code == "import" for d in result.diagnostics):
        # A module that failed to import would have defined names: do not bury
        # the real error under "unknown name" for each of them.
        result.diagnostics[:] = [d for d in result.diagnostics if d.code != "undeclared"]
    result.diagnostics.sort(key=_order)
    if result.ok:
        result.program = program
    return result


def _order(d: Diagnostic) -> tuple:
    s = d.span
    return (s.file, s.line, s.column) if s else ("", 0, 0)


def compile_text(text: str, path: str = "<string>") -> Compiled:
    """Compile ``text`` as if it were the file ``path``."""
    return compile_file(path, text)
