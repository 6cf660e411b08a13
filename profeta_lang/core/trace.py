"""Trace events: what the engine tells its observers, cycle by cycle.

The engine builds these only when someone observes (``Engine.add_observer``),
so an unobserved run pays nothing. Renderers (CLI ``--trace``, the REPL,
JSON lines) live elsewhere; this module only defines the data.
"""

from __future__ import annotations

from enum import Enum
from types import MappingProxyType
from typing import Any, NamedTuple

__all__ = ["TraceKind", "TraceEvent"]


class TraceKind(Enum):
    """The kinds of trace event, in the order they tend to happen in a cycle."""

    CYCLE = "cycle"
    """A cycle starts."""
    INPUT = "input"
    """External input applied (R15): ``op`` (add, del, achieve, call), ``atom``, ``belief_kind`` (BeliefKind or None)."""
    RECEIVE = "receive"
    """A message was taken from a peer (R23): ``message`` (messaging.Message), ``accepted``."""
    SEND = "send"
    """A message was sent (R23): ``message`` (messaging.Message), ``delivered`` (False: nobody to take it)."""
    OUTPUT = "output"
    """The agent sent something out that is no message: a ROS 2 publish, service call or goal. ``via``
    (``"ros2"``), ``op`` (``"publish"``, ``"call"``, ``"goal"``), ``to`` (the topic, service or action server),
    ``name`` (the action that sent it) and ``args`` (a tuple). A recording keeps it for a replay to check."""
    SENSOR = "sensor"
    """A sensor returned something: ``sensor``, ``result``, ``queued`` (True for an
    AsyncSensor's reading applied with the external input, R15)."""
    EVENT = "event"
    """The event taken from EQ this cycle: ``event``."""
    PLAN = "plan"
    """A plan was chosen: ``plan`` (ir.Plan), ``bindings``, ``for`` (event or goal)."""
    NO_PLAN = "no_plan"
    """No plan applied to an event or goal: ``event``."""
    STEP = "step"
    """A body step is about to run: ``step`` (ir step), ``args``, ``plan``."""
    BELIEF_ADDED = "belief_added"
    """A belief entered the KB: ``fact``."""
    BELIEF_REPLACED = "belief_replaced"
    """A singleton was replaced in place: ``fact``, ``old``."""
    BELIEF_REMOVED = "belief_removed"
    """A belief left the KB: ``fact``, ``silent`` (reactor consumed)."""
    EVENT_CANCELLED = "event_cancelled"
    """A queued ``+b`` was cancelled by ``-b`` (R05): ``event``."""
    WAIT = "wait"
    """The running intention waits (R24, R25): ``waiting_for`` (text), ``until`` (its limit or None), ``plan``."""
    RESUME = "resume"
    """A waiting intention goes on (R24, R25): ``waiting_for``, ``reason`` (event, time, ended, failed, timeout,
    dropped), ``plan``, ``bindings``."""
    INTENTIONS_DROPPED = "intentions_dropped"
    """Intentions removed from IS (R09, R11, R12): ``count``, ``reason``."""
    STAGE = "stage"
    """The stage changed: ``old``, ``new``."""
    FAILURE = "failure"
    """A failure was reported: ``diagnostic``, ``goal`` (or None)."""
    WARNING = "warning"
    """A warning was reported: ``diagnostic``."""
    HALT = "halt"
    """``halt()`` ran."""


_NO_DATA: Any = MappingProxyType({})  # an event made without data: an empty mapping nobody can fill


class TraceEvent(NamedTuple):
    """One trace event: its kind, the cycle number, the engine-clock time and its data.

    Immutable, and a named tuple rather than a frozen dataclass: an observed engine
    makes one for every decision, and a frozen dataclass takes three times as long to
    build (the inspector's cost on the forklift, bench W13).
    """

    kind: TraceKind
    cycle: int
    time: float
    data: dict[str, Any] = _NO_DATA  # type: ignore[assignment]  # (the engine gives each event a dict of its own)
