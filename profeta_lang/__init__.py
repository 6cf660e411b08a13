"""profeta_lang: BDI programming of autonomous robots, after the PROFETA paper.

``from profeta_lang import *`` gives the paper's Python API: the classes to
subclass (``Belief``, ``SingletonBelief``, ``Reactor``, ``Goal``, ``Action``,
``AsyncAction``, ``Sensor``, ``AsyncSensor``), ``PROFETA``, ``stage``,
``set_stage``, the reactor ``start`` and the built-in actions.
"""

from .builtins import (
    action_failed,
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
    source,
    set_stage,
    show,
    show_line,
    start,
    wait_seconds,
)
from .clock import RealClock, VirtualClock
from .dsl import PROFETA, PlanCollector, defining, stage
from .engine import Engine, RunResult
from .entities import (
    Action,
    AsyncAction,
    AsyncSensor,
    Belief,
    Goal,
    Reactor,
    Sensor,
    SingletonBelief,
)

__version__ = "0.1.0"

__all__ = [
    "Belief",
    "SingletonBelief",
    "Reactor",
    "Goal",
    "Action",
    "AsyncAction",
    "Sensor",
    "AsyncSensor",
    "PROFETA",
    "Engine",
    "RunResult",
    "RealClock",
    "VirtualClock",
    "stage",
    "set_stage",
    "defining",
    "PlanCollector",
    "start",
    "show",
    "show_line",
    "halt",
    "fail",
    "nop",
    "wait_seconds",
    "after",
    "every",
    "cancel_timer",
    "action_failed",
    "sensor_failing",
    "send",
    "broadcast",
    "peer",
    "source",
]
