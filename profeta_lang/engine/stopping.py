"""The stop plans (R37): the plans for the built-in reactor ``stopping(Why)`` run when the engine shuts down.

:meth:`Engine.shutdown <profeta_lang.engine.Engine.shutdown>` calls
:func:`run_stop_plans` first, before the sensor threads stop and before any
``stop()`` hook (R20) runs, so that what the plans use is still there: a
ROS 2 node still open, a serial port, a peer. They run in cycles of their
own, which take only the events the stop plans raise themselves (no sensor
is polled, no external input applied, no timer fired: the program is
stopping, and a ``+pose`` plan that drives again must not run now), until
nothing is left or the engine's :attr:`stop_time_limit` real seconds
have passed.
"""

from __future__ import annotations

import time
from collections import deque
from typing import Any

from ..core.errors import Severity
from ..core.ir import BeliefKind, TriggerKind
from ..core.trace import TraceKind
from .queues import Q_ADD, Q_REACTOR
from .running import RUNNING

__all__ = ["STOP_REASONS", "DEFAULT_STOP_TIME_LIMIT", "has_stop_plans", "run_stop_plans", "stop_reason"]

#: Real seconds the stop plans may run in all (``option stop_time_limit``; the hooks' 2 s by default).
DEFAULT_STOP_TIME_LIMIT = 2.0

#: Why an engine stops, the argument of ``stopping(Why)``, with what each means.
STOP_REASONS = {
    "halt": "halt() ran",
    "interrupt": "Ctrl-C (SIGINT)",
    "terminate": "SIGTERM",
    "limit": "a limit: --timeout, --max-cycles, --until, the program's wall_timeout or max_cycles",
    "idle": "nothing was left to do (--until-idle)",
    "error": "the engine stopped on an unexpected exception",
    "end": "anything else: Engine.shutdown(), the end of the REPL, leaving `with Engine(...)`",
}

_ADD = TriggerKind.ADD
_REACTOR = BeliefKind.REACTOR


def stop_reason(outcome: Any) -> str:
    """The reason word for the :class:`~profeta_lang.engine.RunResult` a run ended with (None: ``"end"``)."""
    value = getattr(outcome, "value", None)
    return {"halted": "halt", "interrupted": "interrupt", "terminated": "terminate", "cycle_limit": "limit",
            "time_limit": "limit", "idle": "idle"}.get(value, "end")


def has_stop_plans(engine: Any) -> bool:
    """True when a plan for ``+stopping(Why)`` is in the engine's library (any stage)."""
    return "stopping" in engine._library.triggers[Q_ADD]


def run_stop_plans(engine: Any, reason: str) -> bool:
    """Raise ``stopping(reason)`` and run the plans it selects to their end, within the time limit (R37).

    Runs once per start of the engine (a second shutdown does nothing) and
    only for an engine that started. What IS and EQ held is set aside and
    put back afterwards (a later ``run()`` finds them as ``stop()`` left
    them, R21). ``halt()`` in a stop plan, a signal, or the limit ends the
    stop plans there. Returns True when the plans ran to their end.
    """
    if not engine._started or engine._stop_plans_ran or not has_stop_plans(engine):
        return True
    engine._stop_plans_ran = True
    limit = engine.stop_time_limit
    saved = (engine._eq, engine._is, engine._pending_add, engine._halted, engine._stopping, engine._wall_end,
             engine.exit_status)
    engine._eq, engine._is, engine._pending_add = deque(), [], {}
    engine._halted = engine._stopping = False
    end = None if not limit else time.monotonic() + float(limit)
    engine._wall_end = end  # read between chunks of steps (R21): a stop plan that loops is cut short
    finished = False
    alarm = engine.stop_alarm  # profeta run's: interrupts a stop plan's action that blocks past the limit
    if alarm is not None and end is not None:
        alarm(float(limit))
    outer = getattr(RUNNING, "engine", None)  # (what now() reads, whose name a system's output carries)
    RUNNING.engine = engine
    try:
        args = (reason,)
        engine._assert("stopping", args, _REACTOR, (Q_ADD, "stopping", args, Q_REACTOR, None))
        while engine._eq or engine._is:
            if engine._halted or engine._stopping or (end is not None and time.monotonic() >= end):
                break
            engine.cycle += 1
            if engine._observers:
                engine._emit(TraceKind.CYCLE)
            if engine._eq:
                engine._take_event()
            if engine._is and engine._run_steps(256) and engine._is:
                engine._run_intentions()
        else:
            finished = True
        if not finished and not engine._halted and not engine._stopping:
            _said_over(engine, limit)
    except KeyboardInterrupt:  # a signal, or the limit's alarm, while a stop plan's action blocked
        if not engine._halted and end is not None and time.monotonic() >= end - 0.05:
            _said_over(engine, limit)
    finally:
        RUNNING.engine = outer
        if alarm is not None and end is not None:
            alarm(None)
        (engine._eq, engine._is, engine._pending_add, engine._halted, engine._stopping, engine._wall_end,
         engine.exit_status) = saved  # a halt(N) in a stop plan ends them, it does not change the status
    return finished


def _said_over(engine: Any, limit: float) -> None:
    head = engine._is[-1].plan.plan if engine._is else None
    engine._report(Severity.WARNING, f"the stop plans ran past the stop time limit ({limit:g} s); the rest of them "
                   f"is dropped", head.span if head is not None else None,
                   hint="keep a stop plan short (publish, cancel, show); `option stop_time_limit` sets the limit")
