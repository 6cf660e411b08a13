"""What a Python module defines, read from its source with :mod:`ast` and never run.

``profeta check``, ``profeta graph`` and the language server must not run a
program's code, yet plans name the classes a ``.pfa`` file imports. This
module finds the module's file (next to the ``.pfa`` file, or on
``sys.path``) without importing it, reads its classes and their bases
(``Action``, ``Sensor``, ``Belief``... from ``profeta_lang``, or a class of
the same module or of a module it imports), and gives the compiler a
stand-in: a :class:`StaticModule` whose entity classes are empty subclasses
of the real bases, carrying the docstring, the ``__init__`` signature and
where the class is written. ``from x import *`` and re-exports are followed
through modules that have a source file; names it cannot see into (a
function, a value, a compiled module) are :class:`Opaque`.

``profeta_lang`` itself is imported for real: it is this package.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import sys
from pathlib import Path
from typing import Any

from .ros2static import check_bindings

__all__ = ["Opaque", "StaticModule", "StaticResolver", "module_get", "public_names_of", "source_of"]

_TRUSTED = ("profeta_lang",)
_STDLIB = frozenset(getattr(sys, "stdlib_module_names", ())) | frozenset(sys.builtin_module_names)

# Parsed sources, kept across compiles while the file is unchanged (an editor compiles on each change).
_TREES: dict[str, tuple[tuple[int, int], ast.Module]] = {}


def _parsed(path: Path) -> ast.Module:
    st = path.stat()
    mark = (st.st_mtime_ns, st.st_size)
    key = str(path)
    found = _TREES.get(key)
    if found is not None and found[0] == mark:
        return found[1]
    tree = ast.parse(path.read_text(encoding="utf-8", errors="replace"), key)
    _TREES[key] = (mark, tree)
    return tree


class _Later:
    """``import x`` inside a module: read ``x`` only if something needs what is in it."""

    __slots__ = ("name", "directory")

    def __init__(self, name: str, directory: str) -> None:
        self.name = name
        self.directory = directory

    def __repr__(self) -> str:
        return f"<module {self.name!r}, not read>"


class Opaque:
    """A name a module defines whose value is not known without running the module."""

    __slots__ = ("name", "module")

    def __init__(self, name: str, module: str):
        self.name = name
        self.module = module

    def __repr__(self) -> str:
        return f"<{self.module}.{self.name}, not run>"


class StaticModule:
    """A module read without running it: its names, and ``__all__`` when it lists one."""

    def __init__(self, name: str, file: str | None, *, complete: bool = True) -> None:
        self.__name__ = name
        self.__file__ = file
        self.names: dict[str, Any] = {}
        self.all: list[str] | None = None
        self.complete = complete
        """False when the module has no source to read: any name may exist in it."""

    def __repr__(self) -> str:
        return f"<module {self.__name__!r}, read without running it>"


def module_get(module: Any, name: str) -> tuple[bool, Any]:
    """(found, value) of ``module.name`` for a real or a static module."""
    if isinstance(module, StaticModule):
        if name in module.names:
            return True, module.names[name]
        if not module.complete:
            return True, Opaque(name, module.__name__)
        return False, None
    return hasattr(module, name), getattr(module, name, None)


def public_names_of(module: Any) -> list[str]:
    """The names ``from module import *`` brings, for a real or a static module."""
    if isinstance(module, StaticModule):
        if module.all is not None:
            return list(module.all)
        return [n for n in module.names if not n.startswith("_")]
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return list(names)


def source_of(cls: Any) -> tuple[str, int] | None:
    """(file, 1-based line) where a class is written, for stand-ins and imported classes alike."""
    where = getattr(cls, "_pfa_source", None)
    if where is not None:
        return where
    try:
        file = inspect.getsourcefile(cls)
        _, line = inspect.getsourcelines(cls)
    except (OSError, TypeError):
        return None
    return (file, line) if file else None


class StaticResolver:
    """Reads modules for one compile; a class reached twice is the same stand-in both times."""

    def __init__(self) -> None:
        self._modules: dict[str, StaticModule | None] = {}
        self._reading: set[str] = set()
        self.problems: list = []
        """Findings on what the modules read declare (ROS 2 bindings): the compiler reports them."""

    def module(self, name: str, directory: str) -> tuple[Any, tuple[str, str | None] | None]:
        """The module ``name`` as a .pfa file in ``directory`` would import it: (module, None) or (None, problem)."""
        top = name.split(".")[0]
        if top in _TRUSTED:
            try:
                return importlib.import_module(name), None
            except ImportError as exc:
                return None, (f"cannot import Python module `{name}`: {exc}", None)
        if top in _STDLIB:
            # Python's own library defines no entities: not worth reading (nor importing).
            return StaticModule(name, None, complete=False), None
        try:
            found = self._read(name, directory)
        except SyntaxError as exc:
            return None, (f"importing `{name}` failed: Python syntax error in {exc.filename}:{exc.lineno}: {exc.msg}", None)
        except (OSError, ValueError, RecursionError) as exc:  # unreadable, NUL bytes, absurdly nested
            return None, (f"cannot read Python module `{name}`: {exc}", None)
        if found is None:
            return None, (
                f"cannot import Python module `{name}`: no such module",
                "a module next to the .pfa file (or installed) is found; check the spelling",
            )
        return found, None

    # ------------------------------------------------------------ finding

    def _find(self, name: str, directory: str) -> tuple[Path | None, bool]:
        """(source file, found at all): a module with no Python source (built in, compiled) is found without a file."""
        parts = name.split(".")
        for base in [directory, *[p or "." for p in sys.path]]:
            root = Path(base)
            for candidate in (root.joinpath(*parts).with_suffix(".py"), root.joinpath(*parts, "__init__.py")):
                if candidate.is_file():
                    return candidate, True
        try:
            # For a top-level name this only looks (a dotted name would import its parents).
            spec = importlib.util.find_spec(parts[0])
        except (ImportError, ValueError):
            spec = None
        return None, spec is not None

    def _read(self, name: str, directory: str) -> StaticModule | None:
        key = f"{directory}\0{name}"
        if key in self._modules:
            return self._modules[key]
        path, found = self._find(name, directory)
        if not found:
            self._modules[key] = None
            return None
        module = StaticModule(name, str(path) if path else None, complete=path is not None)
        self._modules[key] = module
        if path is None:
            return module
        tree = _parsed(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        self._reading.add(key)
        try:
            self._fill(module, tree, package, directory)
        finally:
            self._reading.discard(key)
        if "RosBridge" in module.names or any(isinstance(n, _Later) and n.name.startswith("profeta_lang")
                                              for n in module.names.values()):
            # A bindings module's literal ROS 2 declarations.
            self.problems.extend(check_bindings(tree, str(path), module.names))
        return module

    # ------------------------------------------------------------ reading

    def _fill(self, module: StaticModule, tree: ast.Module, package: str, directory: str) -> None:
        names = module.names
        for node in tree.body:
            if isinstance(node, ast.ClassDef):
                names[node.name] = self._class(node, module, names)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                names[node.name] = Opaque(node.name, module.__name__)
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    top = alias.name.split(".")[0]
                    target = alias.name if alias.asname else top
                    names[alias.asname or top] = _Later(target, directory)
            elif isinstance(node, ast.ImportFrom):
                self._import_from(node, module, package, directory)
            elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    for n in ast.walk(t):
                        if isinstance(n, ast.Name):
                            names[n.id] = Opaque(n.id, module.__name__)
                if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
                    try:
                        module.all = [str(n) for n in ast.literal_eval(node.value)]
                    except (ValueError, TypeError, SyntaxError):
                        module.all = None

    def _import_from(self, node: ast.ImportFrom, module: StaticModule, package: str, directory: str) -> None:
        if node.level:
            base = package.split(".") if package else []
            base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
            source = ".".join(base + ([node.module] if node.module else []))
        else:
            source = node.module or ""
        key = f"{directory}\0{source}"
        if key in self._reading:
            return  # an import cycle: what it would bring is not known yet
        other, problem = self.module(source, directory) if source else (None, ("", None))
        for alias in node.names:
            if alias.name == "*":
                if problem is None:
                    for n in public_names_of(other):
                        module.names[n] = module_get(other, n)[1]
                else:
                    module.complete = False
                continue
            value: Any = Opaque(alias.name, source)
            if problem is None:
                ok, got = module_get(other, alias.name)
                if ok:
                    value = got
                else:
                    sub, sub_problem = self.module(f"{source}.{alias.name}", directory)
                    value = sub if sub_problem is None else value
            module.names[alias.asname or alias.name] = value

    def _class(self, node: ast.ClassDef, module: StaticModule, names: dict) -> Any:
        bases = [self._base(b, names) for b in node.bases]
        if not bases or any(not isinstance(b, type) for b in bases):
            return Opaque(node.name, module.__name__)
        body: dict[str, Any] = {
            "__module__": module.__name__,
            "__qualname__": node.name,
            "__doc__": ast.get_docstring(node),
            "_pfa_source": (module.__file__, node.lineno),
            "_pfa_static": True,
        }
        for item in node.body:
            if isinstance(item, ast.Assign) and len(item.targets) == 1 and isinstance(item.targets[0], ast.Name):
                if item.targets[0].id in ("name", "period"):
                    try:
                        body[item.targets[0].id] = ast.literal_eval(item.value)
                    except (ValueError, TypeError, SyntaxError):
                        pass
            elif isinstance(item, ast.FunctionDef) and item.name == "__init__":
                body["__signature__"] = _signature(item)
        try:
            return type(node.name, tuple(bases), body)
        except TypeError:  # bases that cannot be combined
            return Opaque(node.name, module.__name__)

    def _base(self, expr: ast.expr, names: dict) -> Any:
        if isinstance(expr, ast.Name):
            return self._now(names.get(expr.id))
        if isinstance(expr, ast.Attribute):
            owner = self._base(expr.value, names)
            if owner is None or isinstance(owner, Opaque):
                return None
            return self._now(module_get(owner, expr.attr)[1])
        return None

    def _now(self, value: Any) -> Any:
        """``value``, with a module not read yet read now."""
        if isinstance(value, _Later):
            found, problem = self.module(value.name, value.directory)
            return found if problem is None else None
        return value


def _signature(fn: ast.FunctionDef) -> inspect.Signature:
    """``__init__``'s parameters without ``self``; defaults are known to exist, not their values."""
    P = inspect.Parameter
    params = []
    args = fn.args
    positional = args.posonlyargs + args.args
    first_default = len(positional) - len(args.defaults)
    for i, a in enumerate(positional[1:], start=1):
        kind = P.POSITIONAL_ONLY if i < len(args.posonlyargs) else P.POSITIONAL_OR_KEYWORD
        params.append(P(a.arg, kind, default=... if i >= first_default else P.empty))
    if args.vararg:
        params.append(P(args.vararg.arg, P.VAR_POSITIONAL))
    for a, d in zip(args.kwonlyargs, args.kw_defaults):
        params.append(P(a.arg, P.KEYWORD_ONLY, default=P.empty if d is None else ...))
    if args.kwarg:
        params.append(P(args.kwarg.arg, P.VAR_KEYWORD))
    return inspect.Signature(params)
