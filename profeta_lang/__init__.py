"""profeta_lang: BDI programming of autonomous robots, after the PROFETA paper.

``from profeta_lang import *`` gives the paper's Python API: the classes to
subclass (``Belief``, ``SingletonBelief``, ``Reactor``, ``Goal``, ``Action``,
``AsyncAction``, ``Sensor``, ``AsyncSensor``, and ``Rule`` for rules),
``PROFETA``, ``stage``, ``rule``, ``set_stage``, the reactor ``start`` and
the built-in actions.
"""

from ._deferred import defer as _defer

_defer()  # before Lark is imported: its hashlib maps OpenSSL (_deferred.py)

from ._moved import attribute as _moved_attribute
from ._moved import install as _install_moved
from .core.clock import RealClock, VirtualClock
from .core.entities import (
    Action,
    AsyncAction,
    AsyncSensor,
    Belief,
    Goal,
    Reactor,
    Rule,
    Sensor,
    SingletonBelief,
)
from .engine.builtins import (
    action_failed,
    ask_failed,
    stopping,
    after,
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
    wait,
    wait_seconds,
)
from .engine.machine import Engine, RunResult
from .python.dsl import PROFETA, PlanCollector, defining, rule, stage

__version__ = "0.1.0"

_install_moved()  # the modules' names before the layout in layers still import (_moved.py)


def __getattr__(name: str):
    """``profeta_lang.core.clock`` and the other old names, read as attributes before anything imported them."""
    return _moved_attribute(__name__, name)

__all__ = [
    "Belief",
    "SingletonBelief",
    "Reactor",
    "Goal",
    "Action",
    "AsyncAction",
    "Sensor",
    "AsyncSensor",
    "Rule",
    "PROFETA",
    "Engine",
    "RunResult",
    "RealClock",
    "VirtualClock",
    "stage",
    "rule",
    "set_stage",
    "defining",
    "PlanCollector",
    "start",
    "show",
    "show_line",
    "halt",
    "fail",
    "nop",
    "wait",
    "wait_seconds",
    "after",
    "every",
    "cancel_timer",
    "action_failed",
    "ask_failed",
    "stopping",
    "sensor_failing",
    "send",
    "broadcast",
    "peer",
    "source",
]
