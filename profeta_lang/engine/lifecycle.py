"""Starting and stopping an engine (R16, R20, R21): lifecycle hooks, halt, stop, interrupt, shutdown."""

from __future__ import annotations

from typing import Any, Self

from ..core.entities import Action, Lifecycle
from ..core.faults import interruptible
from .plans import CompiledPlan
from .shared import NO_IDS
from .steps import Op
from .stopping import DEFAULT_STOP_TIME_LIMIT, run_stop_plans, stop_reason

__all__ = ["Hooks"]

# What _started holds first once the engine is started (R20): a mark, not the engine
# itself, which would make each engine a reference cycle for the GC to find.
_MARK = object()
_STARTED = (_MARK,)
_OP_ACTION, _OP_WAIT = Op.ACTION, Op.WAIT


class Hooks:
    """R16, R20, R21 and R37 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    #: Real seconds the stop plans (R37) may run in all; ``option stop_time_limit`` sets it (0 or None: no limit).
    stop_time_limit: float | None = DEFAULT_STOP_TIME_LIMIT
    #: Set by ``profeta run`` (launch/signals.py): ``alarm(seconds)`` interrupts blocking user code of the
    #: stop plans after ``seconds``, ``alarm(None)`` disarms it.
    stop_alarm: Any = None
    _stop_plans_ran = False  # R37: the stop plans run (or ran) for this shutdown
    _last_outcome: Any = None  # what the last run() returned: the default reason of stopping(Why)

    def start(self) -> None:
        """Call the ``start()`` hook of every sensor and action class that has one (R20).

        Done once, by the first :meth:`step` or :meth:`run`; calling it again
        does nothing until :meth:`shutdown`. Sensors added later are started
        when they are added.
        """
        if self._started:
            return
        self._started = _STARTED  # the engine is started even when nothing has a hook
        if self._sensors or self._async_sensors or not self._library.shared:
            # (A shared library's plans call no action: shared_library. Then, with no
            # sensor, nothing can have a hook, and thousands of agents skip the look.)
            owners: list[Any] = [*self._sensors, *(s for s, _ in self._async_sensors)]
            owners.extend(self._action_instances())
            self._start_hooks(owners)
        if self._transport is not None:
            self._presence()  # R23: peers that joined before this agent started

    def _action_instances(self, plans: list[CompiledPlan] | None = None) -> list[Any]:
        """One instance of each action class the plans call (its hooks run once per engine)."""
        seen: dict[type, Any] = {}
        for plan in self._library.compiled() if plans is None else plans:
            for step in plan.steps:
                if step[0] == _OP_ACTION or (step[0] == _OP_WAIT and step[4] is not None):  # (an awaited action, R25)
                    seen.setdefault(type(step[4]), step[4])
        return list(seen.values())

    def _start_hooks(self, owners: list[Any]) -> None:
        """Start the hooks of ``owners`` not started yet; an action class counts once (R20)."""
        self._running_hooks = True
        try:
            for owner in owners:
                key = id(type(owner)) if isinstance(owner, Action) else id(owner)
                if key in self._hooked or not (_has_hook(owner, "start") or _has_hook(owner, "stop")):
                    continue
                if type(self._hooked) is frozenset:
                    self._hooked = set()
                self._hooked.add(key)
                if type(self._started) is tuple:  # the shared _STARTED: a list of its own now
                    self._started = list(self._started)
                self._started.append(owner)
                owner._engine = self
                if _has_hook(owner, "start"):
                    self._call_hook(owner, "start")
        finally:
            self._running_hooks = False

    def shutdown(self, reason: str | None = None) -> None:
        """Run the stop plans, stop the threads and call every ``stop()`` hook, in reverse order of starting (R20, R21, R37).

        ``profeta run`` and the REPL call it when they end, a halted engine
        calls it itself, and ``with Engine(...) as engine:`` calls it on
        leaving the block. First the plans for ``+stopping(Why)`` run (R37;
        ``reason`` is ``Why``, by default what the last :meth:`run` ended
        with, see :data:`~profeta_lang.engine.stopping.STOP_REASONS`), while
        every sensor and hook is still up. Each hook may take
        ``hook_timeout`` seconds at most. Idempotent; a later :meth:`run`
        starts everything again.
        """
        if self._started and not self._stop_plans_ran:
            try:
                run_stop_plans(self, reason or ("halt" if self._halted else stop_reason(self._last_outcome)))
            finally:
                self._stop_plans_ran = False
        self._stop_threads()
        if self._waiting is not None:  # R25: an awaited action is cancelled when its program ends
            for w in list(self._waiting.values()):
                self._drop_waiting(w, "shutdown")
        self.disconnect()  # peers see -peer(name)
        started, self._started = self._started, ()
        self._hooked = NO_IDS
        self._timers = ()
        for owner in reversed(started):
            if owner is not _MARK and _has_hook(owner, "stop"):
                self._call_hook(owner, "stop")

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.shutdown()

    def halt(self, status: int = 0) -> None:
        """Stop at once, abandoning the rest of IS (the built-in ``halt()``, R16).

        Called from a plan step, the step's intention loop ends right after it;
        from another thread, the engine stops before its next step.
        ``status`` is kept as :attr:`exit_status`: ``profeta run`` exits with it.
        """
        self.exit_status = int(status)
        self._halted = True
        self._wake.set()

    @property
    def halted(self) -> bool:
        """True once ``halt()`` ran."""
        return self._halted

    def stop(self) -> None:
        """Make :meth:`run` return (callable from any thread, and from a signal handler).

        The engine stops between two steps, even in the middle of a cycle
        whose intentions loop (R21): what is left of IS stays, so a later
        :meth:`run` or :meth:`step` goes on with it.
        """
        self._stopping = True
        self._stop.set()
        self._wake.set()
        self._room.set()

    def interrupt(self, frame: Any = None) -> None:
        """Stop at once, also out of user code that blocks (for signal handlers; R21).

        Call it from a signal handler on the engine's thread with the
        handler's ``frame``: the engine is stopped (:meth:`stop`), and when
        the signal came while user code ran (an action sleeping, a blocked
        ``sense()``, a loop in a statement) ``KeyboardInterrupt`` is raised
        there, which ends that code and makes :meth:`run` return
        ``INTERRUPTED``. In the engine's own bookkeeping nothing is raised
        (its state stays whole); it stops at the next step.
        """
        # Not stop(): setting an Event takes its lock, which this very thread may hold at the
        # moment the signal came (inside the idle wait), and the handler would wait for
        # itself forever. The flags are plain; the Events are set only where that cannot block.
        self._stopping = True
        for event in (self._stop, self._wake, self._room):
            event.set_from_handler()
        if frame is not None and interruptible(frame):
            raise KeyboardInterrupt


def _has_hook(owner: Any, hook: str) -> bool:
    """True when ``owner``'s class overrides the lifecycle hook ``hook`` (R20)."""
    fn = getattr(type(owner), hook, None)
    return fn is not None and fn is not getattr(Lifecycle, hook)
