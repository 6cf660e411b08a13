"""The names modules had before the package was laid out in layers (docs/architecture.md); they still import.

``from profeta_lang.clock import VirtualClock`` or ``import profeta_lang.tracefmt``
keep working: each old name is the very module at its new place (one module
object under two names, so ``isinstance`` and monkeypatching see the same
thing). A module that was split in parts is a read-only view of them: its
names are looked up in each part in turn. Nothing inside the package uses the
old names. :data:`MOVED` is also the record of what went where.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import sys
from types import ModuleType
from typing import Any

__all__ = ["MOVED", "install"]

#: Old module name -> the module that holds it now (a tuple: the parts it was split in).
MOVED: dict[str, str | tuple[str, ...]] = {
    f"profeta_lang.{old}": f"profeta_lang.{new}" if isinstance(new, str) else tuple(f"profeta_lang.{n}" for n in new)
    for old, new in {
        "terms": "core.terms",
        "ir": "core.ir",
        "kb": "core.kb",
        "clock": "core.clock",
        "trace": "core.trace",
        "errors": "core.errors",
        "faults": "core.faults",
        "report": "core.report",
        "entities": "core.entities",
        "messaging": "core.messages",
        "gcpause": "core.gcpause",
        "engine_messages": "engine.messages",
        "engine_recovery": "engine.recovery",
        "engine_workers": "engine.workers",
        "runtime": ("engine.plans", "engine.queues", "engine.steps"),
        "codegen": "engine.codegen",
        "pyexec": "engine.pyexec",
        "builtins": "engine.builtins",
        "lazyevent": "engine.lazyevent",
        "dsl": "python.dsl",
        "system": "agents.system",
        "zenoh_transport": "agents.zenoh",
        "signals": "launch.signals",
        "tracefmt": "views.trace",
        "graph": "views.graph",
        "pfa.scanner": "pfa.syntax.scanner",
        "pfa.parser": "pfa.syntax.parser",
        "pfa.fastpath": "pfa.syntax.fastpath",
        "pfa.tables": "pfa.syntax.tables",
        "pfa.messages": "pfa.syntax.messages",
        "pfa.frozen": "pfa.syntax.frozen",
        "pfa.source": "pfa.syntax.source",
        "pfa.line": "pfa.syntax.line",
        "pfa.fmt": "pfa.syntax.fmt",
        "pfa.compiler": "pfa.compile.compiler",
        "pfa.load": "pfa.compile.load",
        "pfa.expand": "pfa.compile.expand",
        "pfa.declare": "pfa.compile.declare",
        "pfa.plans": "pfa.compile.plans",
        "pfa.setup": "pfa.compile.setup",
        "pfa.conditions": "pfa.compile.conditions",
        "pfa.model": "pfa.compile.model",
        "pfa.pymodules": "pfa.compile.pymodules",
        "pfa.ros2lines": "pfa.compile.ros2lines",
        "pfa.fragment": "pfa.compile.fragment",
        "pfa.check": "pfa.analysis.check",
        "pfa.index": "pfa.analysis.index",
        "pfa.pystatic": "pfa.analysis.pystatic",
        "pfa.ros2static": "pfa.analysis.ros2static",
        "pfa.snippets": "pfa.analysis.snippets",
        "pfa.silence": "pfa.analysis.silence",
    }.items()
}


class _Alias:
    """Loads an old name as the module at its new place (imported there first, under its own name).

    The loaders and the finder here are plain classes with the methods the import system calls:
    importlib.abc would import importlib.resources and pathlib in every process, for a base class.
    """

    def __init__(self, target: str) -> None:
        self.target = target
        self._spec: Any = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        module = importlib.import_module(self.target)
        self._spec = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        # The import system has just set the module's __spec__ to the old name's; the module keeps its own.
        module.__spec__ = self._spec

    def get_code(self, fullname: str) -> Any:
        """The new module's code, for ``python -m <old name>`` (runpy runs it as ``__main__``)."""
        spec = importlib.util.find_spec(self.target)
        loader: Any = spec.loader if spec is not None else None
        if not hasattr(loader, "get_code") and spec is not None and spec.origin:
            loader = importlib.machinery.SourceFileLoader(self.target, spec.origin)  # (an import hook's loader)
        return loader.get_code(self.target) if loader is not None else None


class _Parts:
    """Loads an old name of a module that was split: a module whose names are the parts' (looked up in order)."""

    def __init__(self, parts: tuple[str, ...]) -> None:
        self.parts = parts

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return None  # a plain new module

    def exec_module(self, module: ModuleType) -> None:
        parts = [importlib.import_module(name) for name in self.parts]
        names = sorted({n for part in parts for n in getattr(part, "__all__", ())})

        def __getattr__(name: str) -> Any:
            for part in parts:
                if hasattr(part, name):
                    return getattr(part, name)
            raise AttributeError(f"module {module.__name__!r} has no attribute {name!r} (it was split into "
                                 f"{', '.join(self.parts)})")

        module.__getattr__ = __getattr__  # type: ignore[method-assign]
        module.__all__ = names
        module.__doc__ = f"The old name of a module that was split into {', '.join(self.parts)}."


class _Finder:
    """Last on ``sys.meta_path``: asked only for names no file of the package has."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        new = MOVED.get(fullname)
        if new is None:
            return None
        if not isinstance(new, str):
            return importlib.machinery.ModuleSpec(fullname, _Parts(new))
        origin = importlib.util.find_spec(new)
        return importlib.machinery.ModuleSpec(fullname, _Alias(new), origin=origin.origin if origin else None)


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once; ``profeta_lang/__init__.py`` calls it)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())


def attribute(package: str, name: str) -> ModuleType:
    """``profeta_lang.<name>`` read as an attribute, for a moved module not imported yet (a package ``__getattr__``)."""
    new = MOVED.get(f"{package}.{name}")
    if new is None:
        raise AttributeError(f"module {package!r} has no attribute {name!r}")
    return importlib.import_module(f"{package}.{name}")
