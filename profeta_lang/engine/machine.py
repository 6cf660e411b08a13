"""The PROFETA Execution Machine (PEM): :class:`Engine`, one agent, and its cycle (Algorithm 1 of the paper).

One :meth:`Engine.step` is one cycle, :meth:`Engine._cycle`, whose steps
each cite the rule they implement (docs/semantics.md)::

    timers due          _fire_timers              R17      (timers.py)
    external input      _apply_external_input     R15      (inputs.py)
    poll the sensors    _poll_sensors             R01 (1)  (sensing.py)
    take one event      _take_event               R01 (2), R02, R03, R06  (selection.py)
    run the intentions  _run_steps, _run_intentions  R01 (3), R07-R14, R18  (intentions.py)
    resume the ready    _resume_ready             R24      (waits.py)

:meth:`Engine.run` loops over cycles and idles without spinning (R16,
loop.py). The other parts, each a mixin of :class:`Engine` in a module of
its own: loading a program (program.py), KB changes and their events (R04,
R05, R08: beliefs.py), the intention stack on failure (R09-R12:
recovery.py), intentions that wait and awaited actions (R24, R25: waits.py), starting and stopping (R16, R20, R21: lifecycle.py), the
threads of a real-clock run (R15: workers.py), messages between agents
(R23: messages.py), and reports and traces (reporting.py). Plans run as
Python code generated for each of them when it is loaded (codegen/,
docs/compile.md). The engine knows nothing about terminals or files: it
reports diagnostics to a reporter and trace events to observers.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any, Callable

from ..core.clock import Clock, RealClock
from ..core.errors import Diagnostic
from ..core.ir import BeliefKind
from ..core.kb import KnowledgeBase
from ..core.report import StderrReporter
from ..core.terms import freeze_args
from ..core.trace import TraceEvent, TraceKind
from .asks import DEFAULT_ASK_TIMEOUT, PendingAsk
from .beliefs import Beliefs
from .inputs import Inputs
from .intentions import Intentions
from .lifecycle import Hooks
from .loop import RunLoop, RunResult
from .messages import NO_ENTRIES, NOTHING_ACCEPTED, Messaging
from .program import Loading
from .queues import Q_ADD, Event, Intention, event_view
from .recovery import Recovery
from .reporting import Reporting
from .running import RUNNING
from .selection import Selection
from .sensing import Sensing
from .shared import DEFAULT_KINDS, NO_FAULTS, NO_IDS, NO_PLANS, SET_EVENT
from .timers import Timers
from .waits import Waits
from .workers import Workers

__all__ = ["Engine", "RunResult"]


class Engine(Loading, Inputs, Timers, Sensing, Selection, Beliefs, Intentions, Waits, Recovery, Hooks, RunLoop,
             Reporting, Workers, Messaging):
    """One PROFETA agent: KB, plan library, sensors, event queue, intentions, stage.

    Several engines can live in one process; nothing is shared between them.

    Args:
        clock: where time comes from; :class:`~profeta_lang.core.clock.RealClock` by default.
        poll_period: seconds between sensor polls while idle (R16).
        reporter: receives every :class:`~profeta_lang.core.errors.Diagnostic`
            (failures, warnings); by default they are printed on stderr.
        cycle_step_limit: the watchdog's step budget: a cycle whose
            intentions run more steps than this is cut short (R18).
        cycle_time_limit: the watchdog's time budget, in real seconds, for
            the intentions of one cycle (R18).
        input_limit: how many external inputs may wait at once; past it, a
            producer on another thread waits for room while the engine runs
            (R15). None: no limit.
        hook_timeout: how long a lifecycle hook (``start()``/``stop()`` of an
            action or sensor) may take before the engine goes on (R20).
        name: the agent's name, how its peers send to it (R23).
    """

    # The attributes an engine reads as it runs are slots: CPython 3.11 keeps attribute
    # access fast for at most 30 attributes held in an instance dict, and the engine has
    # more (W3: 13% more instructions per event without slots). Instances still have a
    # __dict__ (the mixins have none of their own slots), so callers may add attributes of theirs.
    __slots__ = (
        "_async_pending", "_async_sensors", "_cached_candidates", "_eq", "_executor",
        "_from_actions", "_halted", "_inbox", "_is", "_kinds", "_library", "_long_cycle",
        "_observers", "_pending_add", "_reports_held", "_room",
        "_room_wanted", "_runner", "_sensor_faults", "_sensor_threads", "_sensors",
        "_started", "_stopping", "_timers", "_wake", "_wall_end", "clock", "cycle",
        "cycle_step_limit", "cycle_time_limit", "hook_timeout", "input_limit", "kb",
        "poll_period", "program_options", "reporter", "stage", "name", "_transport",
        "_waiting", "_awaited_events", "_ready",
    )

    # Attributes most engines never change, nor read while they run: class-level
    # defaults, not set by __init__ (W2 builds thousands of engines); an engine that
    # changes one holds its own value in its __dict__. Each default is immutable or
    # shared read-only (copied before a change, as the comments in __init__ say).
    failures = 0  #: how many errors were reported
    warnings = 0  #: how many warnings were reported
    exit_status = 0  #: the status of halt(N) (profeta run exits with it)
    output_prefix = ""  # what show/show_line write first (an agent's name in a system)
    # Shared and empty until the first accept, message or ask (messages.py makes them its own).
    _acceptance = NOTHING_ACCEPTED
    _asked: dict[str, PendingAsk] = NO_ENTRIES  # ids of this agent's asks waiting for an answer
    #: Seconds an ask to one agent waits for its answer before ``ask_failed(To, Name, "timeout")`` (R35);
    #: None or 0: no limit. ``option ask_timeout`` sets it when the program is loaded.
    ask_timeout: float | None = DEFAULT_ASK_TIMEOUT
    _msg_seq = 0
    _async_lock: Any = None  # guards _async_pending; made with the first AsyncAction's pool
    _in_flight: dict | None = None  # AsyncActions running while observed: token -> (name, since, awaited), under _async_lock
    _timer_seq = 0  # R17: the timers' order of making, for equal due times
    # The stop of the sensor threads: the shared SET_EVENT until a run starts threads
    # (_start_sensor_threads makes each run's own when it finds it set; nothing clears it).
    _stop: Any = SET_EVENT
    _hooked: set[int] | frozenset = NO_IDS  # R20: the id()s of what was started (a set of its own from the first)
    _running_hooks = False  # R20: lifecycle hooks are running (plans and sensors they add wait for them)
    _backlog: Any = None  # R38: the messages held back while EQ is full (backlog.py), made at the first
    _report_cycle = -1  # the cycle whose reports _deliver counts (R18)
    _dozes = True  # a System may leave it out of its rounds while it has nothing to do (agents/dozing.py)
    _reports_in_cycle = 0

    def __init__(
        self,
        clock: Clock | None = None,
        *,
        poll_period: float = 0.01,
        reporter: Callable[[Diagnostic], None] | None = None,
        cycle_step_limit: int | None = None,
        cycle_time_limit: float | None = None,
        input_limit: int | None = 100_000,
        hook_timeout: float = 2.0,
        name: str = "agent",
    ):
        self.name = str(name)
        self._transport: Any = None  # how messages reach peers (R23)
        self.clock: Clock = clock or RealClock()
        self.poll_period = poll_period
        self.reporter = reporter if reporter is not None else StderrReporter()
        self.cycle_step_limit = cycle_step_limit
        self.cycle_time_limit = cycle_time_limit
        self.input_limit = input_limit
        self.hook_timeout = hook_timeout
        self.kb = KnowledgeBase()
        # No plans yet: the shared empty library, copied by the first add_plan
        # (load() of a program with plans replaces it with that program's).
        self._library = NO_PLANS
        self._cached_candidates = NO_PLANS.cached
        # Lists that most engines never fill start as the shared empty tuple and
        # become lists of their own at the first item (_own_list): fewer objects
        # per engine for memory and for the cyclic GC, which looks at every one.
        self._sensors: list[Any] | tuple = ()
        self._async_sensors: list[list] | tuple = ()  # [sensor, next_due]
        self._eq: deque[tuple] = deque()  # queued events, as described at Q_ADD
        # R05: belief name -> {its frozen args: the +b queued for it}. Keyed
        # by name first so that no key tuple is made per event. A queued +b
        # is live while it is registered here; a -b that cancels it just
        # removes it (the queue is not searched). Two +b of one belief can
        # wait at once only when a singleton was replaced and asserted again
        # (R04): then the entry is a list of them, oldest first.
        self._pending_add: dict[str, dict[Any, tuple | list]] = {}
        self._is: list[Intention] = []
        self._inbox: deque[tuple] = deque()
        # id() of queued input an action sent (see workers.IN_ACTION); the
        # shared empty frozenset until the first (an empty set is 216 bytes).
        self._from_actions: set[int] | frozenset = NO_IDS
        # Events with their lock made on the first wait (most engines never wait: lazyevent).
        # The wake-up starts set: the first input would set it (each set of a LazyEvent
        # takes a lock), and the idle wait clears it and looks again before it waits.
        # Set, it is the shared SET_EVENT until that first idle wait, which makes the engine's
        # own instead of clearing it (an engine run until idle, W2, never makes one).
        self._wake: Any = SET_EVENT
        # Set when the engine has emptied a full input queue (R15): the shared SET_EVENT until a
        # producer waits for room (_wait_for_room makes the engine's own, which it clears).
        self._room: Any = SET_EVENT
        self._runner: int | None = None  # the thread in run(), while one is
        self._stopping = False  # stop() was asked: read by the cycle loop (a plain flag is cheaper than _stop)
        self._halted = False
        self._observers: tuple[Callable[[TraceEvent], None], ...] = ()  # replaced, never changed (add_observer)
        self._kinds: dict[str, BeliefKind] = DEFAULT_KINDS  # shared until its first change (_own_kinds)
        self._async_pending = 0
        self._executor: Any = None
        self._sensor_threads: list[threading.Thread] | tuple = ()
        self._sensor_faults: dict[int, list] = NO_FAULTS  # id(sensor) -> [failures, last report time, unreported], R22
        self._timers: list[list] | tuple = ()  # heap of [due, seq, name, args, period or None, live], R17
        # Once started: _STARTED, then the actions and sensors whose start() ran, in order
        # (R20); a tuple until the first of those (most engines have none: no list of their own).
        self._started: list[Any] | tuple = ()
        self._wall_end: float | None = None  # the wall-clock end of the current run(), read between steps
        self._room_wanted = False  # a producer waits for room in the input queue (R15)
        self._reports_held = 0
        self._long_cycle: list | None = None  # when the running cycle's intentions began, the plans seen (R18; set by _look_up)
        # R24: the intentions that wait (seq -> Waiter), the event waiters by name, the ones whose wait
        # ended: None while there are none (most engines never wait; `is None` is the cheapest test).
        self._waiting: dict | None = None
        self._awaited_events: dict | None = None
        self._ready: Any = None
        self.stage: str | None = None
        self.cycle = 0
        self.program_options: dict[str, Any] = {}

    def step(self, *, advance_time: bool = True) -> None:
        """Run exactly one cycle of Algorithm 1 (R01), then wait as :meth:`run` would after it.

        On a virtual clock time then moves as in ``run(max_cycles=...)``: a
        cycle that leaves nothing queued lasts one polling period (R16), so
        stepping a simulated robot moves it. ``advance_time=False`` leaves the
        clock alone (a replay sets each cycle's time itself).
        """
        if self._halted:
            return
        outer = getattr(RUNNING, "engine", None)  # what now() reads meanwhile (engine/running.py)
        RUNNING.engine = self
        try:
            if not self._started:
                self.start()
            started = self.clock.now()
            self._cycle()
        finally:
            RUNNING.engine = outer
        if advance_time and self.clock.virtual and not (self._halted or self._eq or self._inbox):
            self._idle_wait(started, None, None, True, False)

    def _cycle(self) -> None:
        """One cycle: its steps, each only when it has something to do (R01, R15, R17).

        This is the one definition of the cycle: :meth:`step` runs it, and :meth:`run` in a loop.
        """
        self.cycle += 1
        if self._observers:
            self._emit(TraceKind.CYCLE)
        if self._timers:  # R17
            self._fire_timers()
        if self._inbox:  # R15
            self._apply_external_input()
        if self._sensors or self._async_sensors:  # R01 (1)
            self._poll_sensors()
        if self._eq:  # R01 (2)
            self._take_event()
        if self._is and self._run_steps(256) and self._is:  # R01 (3): most cycles end in the first chunk of steps
            self._run_intentions()
        if self._ready is not None:  # R24: the intentions whose wait ended, after the cycle's own
            self._resume_ready()
        if self._reports_held:  # reports held back in a flood are summed up (see _deliver)
            self._sum_up_held()

    # ================================================================ inspection

    def intentions(self) -> list[Intention]:
        """The intention stack, bottom first (for REPLs and tests)."""
        return list(self._is)

    def events(self) -> list[Event]:
        """The queued events, oldest first (cancelled ones left out)."""
        return [event_view(item) for item in self._eq if self._live(item)]

    def _live(self, item: tuple) -> bool:
        """False for a queued ``+b`` that a ``-b`` cancelled (R05)."""
        if item[0] is not Q_ADD:
            return True
        entry = self._pending_add.get(item[1], {}).get(freeze_args(item[2]))
        return entry is item or (type(entry) is list and any(e is item for e in entry))

    def __repr__(self) -> str:
        return f"<Engine stage={self.stage!r} cycle={self.cycle} plans={len(self._library)} beliefs={len(self.kb)}>"
