"""Pass 1, *load*: parse each file of the include tree, run its imports, read its declarations, constants, options, plan groups and rule names."""

from __future__ import annotations

import builtins as _py_builtins
import difflib
import importlib
import os
import sys
from pathlib import Path
from typing import Any

from ...core.errors import LoadTimeLimit
from ...core.ir import Span
from ...core.report import register_source
from ...engine.running import now
from ..analysis.pystatic import module_get, public_names_of
from ..syntax import tree as S
from ..syntax.parser import parse
from ..syntax.source import read_source
from .model import (
    KIND_OF_DECL,
    KNOWN_OPTIONS,
    BodyList,
    PlanError,
    Thunk,
    Unit,
    stdlib_dir,
)
from .pymodules import import_module


class Loader:
    """Part of :class:`~.compiler.Compiler`: pass 1, so that every name is known before any plan is compiled."""

    def load(self, path: str, text: str | None = None, included_from: Span | None = None) -> Unit | None:
        key = path if path.startswith("<") else str(Path(path).resolve())
        if key in self.units:
            if key in self.loading:
                self._include_cycle(key, included_from)
            return self.units[key]
        if text is None:
            text = self.overrides.get(key)
        text, problems = read_source(path, text, included_from)  # BOM stripped; a bad byte is reported where it is
        self.diagnostics.extend(problems)
        if text is None:
            return None
        register_source(path, text if text.endswith("\n") else text + "\n")
        tree, diags = parse(text, path)
        self.diagnostics.extend(diags)
        # `now()`: the engine's time, for guards and statements, with no import (an import of another `now` wins)
        namespace: dict = {"__builtins__": _py_builtins, "__name__": f"pfa:{Path(path).stem}", "__file__": path,
                           "now": now}
        unit = Unit(path, tree, namespace)
        self.units[key] = unit
        self.order.append(unit)
        if tree is None:
            return unit
        directory = str(Path(path).resolve().parent)
        self.loading.append(key)
        try:
            for st in tree.statements:
                if type(st) is S.Plan:  # nearly every line, and nothing for pass 1: plans are compiled by emit
                    continue
                try:
                    self._load_statement(st, unit, directory)
                except PlanError:
                    pass
        finally:
            self.loading.pop()
        return unit

    def _include_cycle(self, key: str, span: Span | None) -> None:
        chain = self.loading[self.loading.index(key):] + [key]
        names = " -> ".join(Path(k).name for k in chain)
        self.warning(
            f"include cycle: {names}; this include adds nothing",
            span,
            "a file is included once; remove the include that leads back",
            "include-cycle",
        )

    def _load_statement(self, st: Any, unit: Unit, directory: str) -> None:
        if isinstance(st, S.ImportModule):
            module = self._import(st.module, st.span, directory)
            if module is None:
                return
            if st.alias:
                unit.namespace[st.alias] = module
            else:
                top = st.module.split(".")[0]
                if self.run_imports:
                    unit.namespace[top] = sys.modules.get(top, module)
                else:
                    unit.namespace[top] = self.static.module(top, directory)[0] or module
            for name in public_names_of(module):
                self._add_python_entity(name, module_get(module, name)[1], st.span)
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
            names = [(n, None) for n in public_names_of(module)] if st.star else list(st.names)
            for name, alias in names:
                found, value = module_get(module, name)
                if not found:
                    value = self._submodule(f"{st.module}.{name}", directory)
                    if value is None:
                        self.error(f"module `{st.module}` has no name `{name}`", st.span, None, "import")
                        continue
                unit.namespace[alias or name] = value
                self._add_python_entity(alias or name, value, st.span)
        elif isinstance(st, S.Include):
            target = self._resolve_include(st.target.value, unit.path)
            if target is None and self._include_candidates(st.target.value, unit.path, any_file=True):
                # Never read it: its lines would be echoed in syntax errors.
                self.error(
                    f"`include` takes .pfa files; `{st.target.value}` is not one, so it is not read",
                    st.target.span,
                    "a Python module is brought in with `import` or `from ... import`",
                    "include",
                )
                return
            if target is None:
                self.error(
                    f"cannot find the file to include: `{st.target.value}`",
                    st.target.span,
                    "a bare name (`include \"nav\"`) is looked up in the standard library; "
                    "a path is relative to this file",
                    "include",
                )
                return
            self.load(_named_as(target, unit.path), included_from=st.target.span)
        elif isinstance(st, S.Ros2):
            self._ros2_load(st, unit)
        elif isinstance(st, S.RuleLine):
            self.rule_lines.append((st, unit))  # its name is declared once every declaration is known (rules.py)
        elif isinstance(st, S.Decl):
            for item in st.items:
                self._declare(item, KIND_OF_DECL[st.kind])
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
            if st.name in ("ask_timeout", "stop_time_limit") and not _seconds_or_none(value):
                self.error(f"`option {st.name}` is a number of seconds (0 or None: no limit), not {value!r}", st.span)
                return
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
        """The module (real when imports run, else a :class:`~..analysis.pystatic.StaticModule`), or None."""
        if self.run_imports:
            try:
                found, problem = import_module(module, directory)
            except LoadTimeLimit as exc:  # loading's time ran out inside the module: said at this import
                if exc.span is None:
                    exc.span, exc.module = span, module
                raise
        else:
            found, problem = self.static.module(module, directory)
        if problem is not None:
            where = problem[2] if len(problem) > 2 else span
            hint = problem[1]
            if where is not span and span is not None:
                hint = (hint + "; " if hint else "") + f"the module is imported at {span}"
            self.error(problem[0], where, hint, "import")
        return found

    def _submodule(self, name: str, directory: str) -> Any:
        if not self.run_imports:
            return self.static.module(name, directory)[0]
        try:
            return importlib.import_module(name)
        except (KeyboardInterrupt, LoadTimeLimit):
            raise
        except BaseException:  # noqa: BLE001 - sys.exit() too: the import line reports the module
            return None

    def _resolve_include(self, target: str, from_path: str) -> Path | None:
        """The ``.pfa`` file ``include "target"`` names, or None (only ``.pfa`` files are ever included)."""
        found = self._include_candidates(target, from_path)
        return found[0] if found else None

    @staticmethod
    def _include_candidates(target: str, from_path: str, *, any_file: bool = False) -> list[Path]:
        base = Path(from_path).resolve().parent
        if "/" in target or target.endswith(".pfa"):
            candidates = [base / target, base / (target + ".pfa")]
        else:
            candidates = [base / (target + ".pfa"), stdlib_dir() / (target + ".pfa")]
            if any_file:
                candidates.append(base / target)
        return [c for c in candidates if c.is_file() and (any_file or c.suffix == ".pfa")]

    # ------------------------------------------------------------ pass 2: emit

    def finish_load(self) -> None:
        """Make every entity class visible to the Python of every file (guards, conditions).

        Also report what reading the modules found (ROS 2 declarations, :mod:`..analysis.ros2static`).
        The names of ``rule`` lines are declared first (:mod:`.rules`).
        """
        self._declare_rule_names()
        self.diagnostics.extend(self.static.problems)
        self.static.problems.clear()
        for unit in self.order:
            for name, ent in self.entities.items():
                if unit.namespace.setdefault(name, ent.cls) is now:  # a declared `now` wins over the built-in
                    unit.namespace[name] = ent.cls


def _named_as(target: Path, includer: str) -> str:
    """How diagnostics name an included file: relative to the working folder when its includer's path is relative.

    ``profeta check inc/main.pfa`` then reports ``inc/lib.pfa:3:8``, not the
    absolute path the include resolved to; a file of the standard library
    keeps its absolute path.
    """
    if includer.startswith("<") or Path(includer).is_absolute():
        return str(target)
    try:
        shown = os.path.relpath(target)
    except ValueError:  # (another drive, on Windows)
        return str(target)
    if Path(target).is_relative_to(stdlib_dir().resolve()):
        return str(target)
    return shown


def _seconds_or_none(value: object) -> bool:
    """True for None or a finite, non-negative number (not a bool): what a time option may be."""
    if value is None:
        return True
    return type(value) in (int, float) and 0 <= value < float("inf")
