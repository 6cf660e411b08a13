"""The PROFETA Execution Machine (PEM): the engine that runs a program's plans, Algorithm 1 of the paper.

:class:`Engine` is one agent: knowledge base, plan library, sensors, event
queue, intentions and stage; one :meth:`Engine.step` is one cycle
(docs/semantics.md, R01 on). The parts: plans compiled to Python, embedded
Python (guards and statements), the built-in actions, recovery from failure,
the worker threads of a real-clock run, messages between agents. May import:
:mod:`profeta_lang.core` only; no front end, no bridge, no middleware and no
terminal library (the import contracts in ``pyproject.toml``).
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # (for editors and type checkers; at run time, __getattr__ below)
    from .machine import Engine, RunResult

__all__ = ["Engine", "RunResult"]


def __getattr__(name: str):
    """``Engine`` and ``RunResult``, imported at their first use: ``profeta_lang.engine.asl`` (Jason's
    engine, a subpackage) runs without loading this one's machine."""
    if name in __all__:
        from . import machine

        return getattr(machine, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
