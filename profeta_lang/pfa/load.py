"""Pass 1, *load*: parse each file of the include tree, run its imports, read its declarations, constants, options and plan groups."""

from __future__ import annotations

import builtins as _py_builtins
import difflib
import importlib
import sys
from pathlib import Path
from typing import Any

from ..ir import Span
from ..report import register_source
from . import syntax as S
from .model import KIND_OF_DECL, KNOWN_OPTIONS, BodyList, PlanError, Thunk, Unit, stdlib_dir
from .parser import parse
from .pymodules import import_module, public_names


class Loader:
    """Part of :class:`~.compiler.Compiler`: pass 1, so that every name is known before any plan is compiled."""

    def load(self, path: str, text: str | None = None, included_from: Span | None = None) -> Unit | None:
        key = path if text is not None else str(Path(path).resolve())
        if key in self.units:
            return self.units[key]
        if text is None:
            try:
                text = Path(path).read_text(encoding="utf-8")
            except OSError as exc:
                self.error(f"cannot read `{path}`: {exc.strerror or exc}", included_from)
                return None
            except UnicodeDecodeError:
                self.error(f"`{path}` is not UTF-8 text", included_from)
                return None
        if text.startswith("\ufeff"):
            text = text[1:]  # a byte-order mark from an editor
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
            except PlanError:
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
            for name in public_names(module):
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
            names = [(n, None) for n in public_names(module)] if st.star else list(st.names)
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
        found, problem = import_module(module, directory)
        if problem is not None:
            self.error(problem[0], span, problem[1], "import")
        return found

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

