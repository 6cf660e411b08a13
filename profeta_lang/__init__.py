"""profeta_lang: BDI programming of autonomous robots, after the PROFETA paper.

``from profeta_lang import *`` gives the paper's Python API: the classes to
subclass (``Belief``, ``SingletonBelief``, ``Reactor``, ``Goal``, ``Action``,
``AsyncAction``, ``Sensor``, ``AsyncSensor``, and ``Rule`` for rules),
``PROFETA``, ``stage``, ``rule``, ``set_stage``, the reactor ``start`` and
the built-in actions.
"""

from ._deferred import defer as _defer

_defer()  # before Lark is imported: its hashlib maps OpenSSL (_deferred.py)

from typing import TYPE_CHECKING

from ._moved import attribute as _moved_attribute
from ._moved import install as _install_moved

if TYPE_CHECKING:  # what editors and type checkers read; at run time each name comes at its first use (_API)
    from .core.clock import RealClock, VirtualClock
    from .core.entities import Action, AsyncAction, AsyncSensor, Belief, Goal, Reactor, Rule, Sensor, SingletonBelief
    from .engine.builtins import (
        action_failed,
        after,
        ask_failed,
        broadcast,
        cancel_timer,
        every,
        fail,
        halt,
        nop,
        peer,
        send,
        sensor_failing,
        set_stage,
        show,
        show_line,
        source,
        start,
        stopping,
        wait,
        wait_seconds,
    )
    from .engine.machine import Engine, RunResult
    from .python.dsl import PROFETA, PlanCollector, defining, rule, stage

__version__ = "0.1.0"

_install_moved()  # the modules' names before the layout in layers still import (_moved.py)

#: Where each public name lives. They are imported at their first use, not here: a process that runs a
#: ``.asl`` program, or a command that only checks a file, never loads the PROFETA engine or the Python
#: DSL (some 2 MB of a process's memory). ``from profeta_lang import *`` reads each through __getattr__.
_API = {
    **dict.fromkeys(("RealClock", "VirtualClock"), "core.clock"),
    **dict.fromkeys(("Action", "AsyncAction", "AsyncSensor", "Belief", "Goal", "Reactor", "Rule", "Sensor",
                     "SingletonBelief"), "core.entities"),
    **dict.fromkeys(("action_failed", "ask_failed", "stopping", "after", "broadcast", "cancel_timer", "every",
                     "fail", "halt", "nop", "peer", "send", "sensor_failing", "set_stage", "show", "show_line",
                     "source", "start", "wait", "wait_seconds"), "engine.builtins"),
    **dict.fromkeys(("Engine", "RunResult"), "engine.machine"),
    **dict.fromkeys(("PROFETA", "PlanCollector", "defining", "rule", "stage"), "python.dsl"),
}


def __getattr__(name: str):
    """A public name (imported from its module at its first use), or an old module's name (``profeta_lang.clock``)."""
    where = _API.get(name)
    if where is not None:
        from importlib import import_module

        value = getattr(import_module(f"{__name__}.{where}"), name)
        globals()[name] = value  # (looked up here once)
        return value
    return _moved_attribute(__name__, name)


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})


__all__ = list(_API)  # (the table above is the one list of the public names)
