"""Standard modules that are imported on the way but seldom used, executed when first used instead.

``hashlib`` is the one: Lark imports it at its top (for its grammar cache,
which this project does not use: the parser tables are shipped,
``larktables.py``), and executing it maps OpenSSL's libcrypto, some 3.8 MB of
every process's memory. After :func:`defer`, ``import hashlib`` anywhere gives
a module at once, which executes the real one when a name of it is first
looked up: a program that hashes still hashes, one that does not never maps
OpenSSL. A module imported before (by the user's own code, say) is left as it is.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from types import ModuleType
from typing import Any

__all__ = ["DEFERRED", "defer"]

#: The modules :func:`defer` executes only at their first use.
DEFERRED = ("hashlib",)


class _Deferred(ModuleType):
    """A module not executed yet: its first missing name imports the real one and takes all of its names.

    Not :class:`importlib.util.LazyLoader`: that one executes its module at any
    attribute look-up, and every later ``import hashlib`` reads ``__spec__``
    (which this one has from the start).
    """

    def __getattr__(self, attr: str) -> Any:  # only for names the module does not have (yet)
        name = self.__name__
        if sys.modules.get(name) is self:
            del sys.modules[name]
        try:
            real = importlib.import_module(name)
        finally:
            sys.modules.setdefault(name, self)
        self.__dict__.update(real.__dict__)
        return getattr(real, attr)


def defer(names: tuple[str, ...] = DEFERRED) -> None:
    """Make each of ``names`` that is not imported yet a module executed at its first use."""
    for name in names:
        if name in sys.modules:
            continue
        spec = importlib.util.find_spec(name)
        if spec is None:
            continue
        module = _Deferred(name)
        module.__spec__ = spec
        sys.modules[name] = module
