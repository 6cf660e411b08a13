"""The PROFETA Execution Machine (PEM): Algorithm 1 of the paper, rules R01-R16.

One :meth:`Engine.step` is one cycle, made of named steps, each citing the
rule it implements (docs/semantics.md):

1. :meth:`_apply_external_input` -- R15
2. :meth:`_poll_sensors` -- R01 (1)
3. :meth:`_take_event` -- R01 (2), R02, R03, R06
4. :meth:`_run_intentions` -- R01 (3), R07-R14

:meth:`Engine.run` loops over cycles and idles without spinning (R16).
Plans run as Python code generated for each of them when it is loaded
(:mod:`~profeta_lang.engine.codegen`, docs/compile.md): the context matcher that
selection calls, and the body that the intention step runs.
The engine knows nothing about terminals or files: it reports diagnostics
to a reporter and trace events to observers.

Two parts live beside it, mixed into :class:`Engine`: what happens to the
intention stack on failure, goal drop and retraction (``engine_recovery``,
R09-R12) and the threads of a real-clock run (``engine_workers``, R15).
"""

from __future__ import annotations

import copy
import dataclasses
import heapq
import threading
import time
from collections import deque
from enum import Enum
from typing import Any, Callable

from ..core import ir
from ..core.clock import Clock, RealClock
from ..core.entities import Action, Belief, Goal, Lifecycle
from ..core.errors import Diagnostic, PlanFailure, Severity
from ..core.faults import (
    describe,
    format_traceback,
    interruptible,
    safe_repr,
    safe_str,
    user_frame,
)
from ..core.ir import BeliefKind, TriggerKind
from ..core.kb import AddResult, Fact, KnowledgeBase
from ..core.report import StderrReporter
from ..core.terms import freeze_args
from ..core.trace import TraceEvent, TraceKind
from .lazyevent import LazyEvent
from .messages import NO_ENTRIES, NOTHING_ACCEPTED, Q_MSG, Messaging
from .plans import CompiledPlan, belief_kinds, no_plans, shared_library
from .queues import Event, Intention
from .queues import event_view as _view
from .recovery import Recovery, code_span, step_label
from .steps import Op, Unground
from .workers import IN_ACTION, MIN_PERIOD, Q_FAULT, Q_SENSE, Workers

__all__ = ["Engine", "RunResult"]

_ADD, _DEL, _ACHIEVE, _FAIL = TriggerKind.ADD, TriggerKind.DEL, TriggerKind.ACHIEVE, TriggerKind.FAIL
_START = "start"
_REACTOR = BeliefKind.REACTOR
# How EQ and the input queue hold an event: a plain tuple (sign, name, args,
# belief kind's value or None, sender or None) made of strings and ground values, which the
# cyclic GC stops tracking after a pass or two (an object per event would be
# looked at by every collection while it waits: W3 queues 100,000 of them).
# The signs are the TriggerKind values; compared by identity with these. The
# sender is the peer whose message raised the event (engine_messages, R23); every
# event has the fifth item, so that taking one is one unpacking, not a test first.
# :class:`~profeta_lang.engine.queues.Event` is the public view of one.
_Q_ADD, _Q_DEL, _Q_ACHIEVE = _ADD._value_, _DEL._value_, _ACHIEVE._value_
_Q_SENSE = Q_SENSE  # an AsyncSensor's reading in the input queue (engine_workers)
_Q_FAULT = Q_FAULT  # an AsyncSensor thread's failure (or recovery) in the input queue
_Q_MSG = Q_MSG  # a message from a peer (engine_messages)
_Q_REACTOR = _REACTOR._value_
_KIND_OF = {k._value_: k for k in TriggerKind}
_BELIEF_KIND_OF = {k._value_: k for k in BeliefKind}
_ADDED, _REPLACED = AddResult.ADDED, AddResult.REPLACED
_OP_ACTION = Op.ACTION
_BELIEF = BeliefKind.BELIEF
_SOURCE_KEY = ("source", 1)  # the KB's bucket of source(Sender), R23 (see Engine._take_event)
#: The longest real-time idle wait between two looks at the stop flag (see Engine._wait_real).
_WAIT_SLICE = 0.2
_NO_IDS: frozenset = frozenset()  # what an engine's id sets hold until their first id
_NO_PLANS = no_plans()  # an engine's library until its first plan (shared: copied on write)
# The wake-up, the room and the sensor threads' stop of an engine while nobody waits
# on them: one shared Event, set, that nothing clears or waits on (see Engine.__init__).
_SET = LazyEvent(True)
_NO_FAULTS: dict = {}  # an engine's failing sensors until the first (shared: only read)


class _SharedKinds(dict):
    """A belief-kinds table that many engines hold: only read; an engine copies it before its first change."""

    __slots__ = ()


# The kinds every engine starts with; shared until the engine changes its own (_own_kinds).
_DEFAULT_KINDS = _SharedKinds({_START: _REACTOR, "action_failed": _REACTOR})
# What _started holds first once the engine is started (R20): a mark, not the engine
# itself, which would make each engine a reference cycle for the GC to find.
_MARK = object()
_STARTED = (_MARK,)


class RunResult(Enum):
    """Why :meth:`Engine.run` returned."""

    HALTED = "halted"
    """``halt()`` ran."""
    STOPPED = "stopped"
    """``stop()`` was called."""
    CYCLE_LIMIT = "cycle_limit"
    """``max_cycles`` cycles ran."""
    TIME_LIMIT = "time_limit"
    """The engine clock reached ``until``, or ``wall_timeout`` real seconds passed."""
    IDLE = "idle"
    """Nothing left to do (only with ``stop_when_idle``)."""
    INTERRUPTED = "interrupted"
    """Ctrl-C (SIGINT), or :meth:`Engine.interrupt` out of user code."""
    TERMINATED = "terminated"
    """SIGTERM (set by ``profeta run``, which stops on it as on Ctrl-C)."""


# The outcomes as plain module globals: an Enum class's attribute goes through
# EnumType.__getattr__ (CPython 3.11), some 300 ns a read, and every run() of
# a many-agent system (W2) reads two of them.
_HALTED, _STOPPED, _IDLE = RunResult.HALTED, RunResult.STOPPED, RunResult.IDLE
_CYCLE_LIMIT, _TIME_LIMIT, _INTERRUPTED = RunResult.CYCLE_LIMIT, RunResult.TIME_LIMIT, RunResult.INTERRUPTED


class Engine(Recovery, Workers, Messaging):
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
    )

    # Attributes most engines never change, nor read while they run: class-level
    # defaults, not set by __init__ (W2 builds thousands of engines); an engine that
    # changes one holds its own value in its __dict__. Each default is immutable or
    # shared read-only (copied before a change, as the comments in __init__ say).
    failures = 0  #: how many errors were reported
    warnings = 0  #: how many warnings were reported
    exit_status = 0  #: the status of halt(N) (profeta run exits with it)
    output_prefix = ""  # what show/show_line write first (an agent's name in a system)
    # Shared and empty until the first accept, message or ask (engine_messages makes them its own).
    _acceptance = NOTHING_ACCEPTED
    _asked: dict[str, tuple[str, int]] = NO_ENTRIES  # ids of this agent's asks waiting for an answer
    _msg_seq = 0
    _async_lock: Any = None  # guards _async_pending; made with the first AsyncAction's pool
    _timer_seq = 0  # R17: the timers' order of making, for equal due times
    # The stop of the sensor threads: the shared _SET until a run starts threads
    # (_start_sensor_threads makes each run's own when it finds it set; nothing clears it).
    _stop: Any = _SET
    _hooked: set[int] | frozenset = _NO_IDS  # R20: the id()s of what was started (a set of its own from the first)
    _running_hooks = False  # R20: lifecycle hooks are running (plans and sensors they add wait for them)
    _report_cycle = -1  # the cycle whose reports _deliver counts (R18)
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
        self._library = _NO_PLANS
        self._cached_candidates = _NO_PLANS.cached
        # Lists that most engines never fill start as the shared empty tuple and
        # become lists of their own at the first item (_own_list): fewer objects
        # per engine for memory and for the cyclic GC, which looks at every one.
        self._sensors: list[Any] | tuple = ()
        self._async_sensors: list[list] | tuple = ()  # [sensor, next_due]
        self._eq: deque[tuple] = deque()  # queued events, as described at _Q_ADD
        # R05: belief name -> {its frozen args: the +b queued for it}. Keyed
        # by name first so that no key tuple is made per event. A queued +b
        # is live while it is registered here; a -b that cancels it just
        # removes it (the queue is not searched). Two +b of one belief can
        # wait at once only when a singleton was replaced and asserted again
        # (R04): then the entry is a list of them, oldest first.
        self._pending_add: dict[str, dict[Any, tuple | list]] = {}
        self._is: list[Intention] = []
        self._inbox: deque[tuple] = deque()
        # id() of queued input an action sent (see engine_workers.IN_ACTION); the
        # shared empty frozenset until the first (an empty set is 216 bytes).
        self._from_actions: set[int] | frozenset = _NO_IDS
        # Events with their lock made on the first wait (most engines never wait: lazyevent).
        # The wake-up starts set: the first input would set it (each set of a LazyEvent
        # takes a lock), and the idle wait clears it and looks again before it waits.
        # Set, it is the shared _SET until that first idle wait, which makes the engine's
        # own instead of clearing it (an engine run until idle, W2, never makes one).
        self._wake: Any = _SET
        # Set when the engine has emptied a full input queue (R15): the shared _SET until a
        # producer waits for room (_wait_for_room makes the engine's own, which it clears).
        self._room: Any = _SET
        self._runner: int | None = None  # the thread in run(), while one is
        self._stopping = False  # stop() was asked: read by the cycle loop (a plain flag is cheaper than _stop)
        self._halted = False
        self._observers: list[Callable[[TraceEvent], None]] | tuple = ()
        self._kinds: dict[str, BeliefKind] = _DEFAULT_KINDS  # shared until its first change (_own_kinds)
        self._async_pending = 0
        self._executor: Any = None
        self._sensor_threads: list[threading.Thread] | tuple = ()
        self._sensor_faults: dict[int, list] = _NO_FAULTS  # id(sensor) -> [failures, last report time, unreported], R22
        self._timers: list[list] | tuple = ()  # heap of [due, seq, name, args, period or None, live], R17
        # Once started: _STARTED, then the actions and sensors whose start() ran, in order
        # (R20); a tuple until the first of those (most engines have none: no list of their own).
        self._started: list[Any] | tuple = ()
        self._wall_end: float | None = None  # the wall-clock end of the current run(), read between steps
        self._room_wanted = False  # a producer waits for room in the input queue (R15)
        self._reports_held = 0
        self._long_cycle: list | None = None  # when the running cycle's intentions began, the plans seen (R18; set by _look_up)
        self.stage: str | None = None
        self.cycle = 0
        self.program_options: dict[str, Any] = {}

    # ================================================================ set-up

    def load(self, program: ir.Program) -> None:
        """Add a whole program: its plans, then its sensors, beliefs and goals (in order)."""
        for decl in program.declarations:
            kind = _DECL_TO_BELIEF.get(decl.kind)
            if kind is not None:
                self._own_kinds()[decl.name] = kind
        plans = program.plans
        if self._library is _NO_PLANS:
            # Agents of one program share one plan library (W2: thousands of
            # engines); add_plan copies it before the engine's first plan of its own.
            shared = shared_library(plans)
            if shared is not None:
                # The kinds its plans give, where the engine has none yet (add_plan's setdefault, at once).
                kinds = self._kinds
                if kinds is _DEFAULT_KINDS:  # as every engine of the program (W2): one table for them all
                    if shared.engine_kinds is None:
                        shared.engine_kinds = _SharedKinds({**shared.kinds, **kinds})
                    self._kinds = shared.engine_kinds
                else:
                    self._kinds = {**shared.kinds, **kinds}
                self._library = shared
                self._cached_candidates = shared.cached
                plans = ()  # no action in them: no start hooks to run (R20)
        for plan in plans:
            self.add_plan(plan)
        for item in program.setup:
            if isinstance(item, ir.SensorSpec):
                self.add_sensor(item.factory(*item.args))
            elif isinstance(item, ir.InitialBelief):
                self.assert_belief(item.atom, kind=item.kind)
            elif isinstance(item, ir.InitialGoal):
                self.achieve(item.atom)
            elif isinstance(item, ir.Accept):
                self.accept(item.performative, item.name, item.arity, item.senders)
        if program.options:  # most programs have none (an update with nothing still costs a call)
            self.program_options.update(program.options)

    def add_plan(self, plan: ir.Plan) -> None:
        """Append one plan, in program order."""
        kinds = self._kinds
        for name, kind in belief_kinds(plan):
            if name not in kinds:  # the first kind met for a name is kept (setdefault)
                kinds = self._own_kinds()
                kinds[name] = kind
        if self._library.shared:  # copy on write: the other engines keep their plans
            self._library = self._library.copy()
            self._cached_candidates = self._library.cached
        compiled = self._library.add(plan)
        if self._started and not self._running_hooks:  # a plan added to a started engine (R20)
            self._start_hooks(self._action_instances([compiled]))

    @property
    def plans(self) -> tuple[ir.Plan, ...]:
        """Every plan, in program order."""
        return self._library.plans

    def stages(self) -> list[str]:
        """Every stage that has plans, in order of first appearance."""
        return self._library.stages()

    def add_sensor(self, sensor: Any) -> None:
        """Add a sensor; synchronous ones are polled each cycle in the order added (R01)."""
        sensor._engine = self
        if getattr(sensor, "period", None) is not None and _is_async_sensor(sensor):
            self._own_list("_async_sensors").append([sensor, self.clock.now() + max(float(sensor.period), MIN_PERIOD)])
        else:
            self._own_list("_sensors").append(sensor)
        if self._started and not self._running_hooks:  # added to a started engine: started now (R20)
            self._start_hooks([sensor])

    @property
    def sensors(self) -> tuple:
        """Every sensor, synchronous first."""
        return tuple(self._sensors) + tuple(s for s, _ in self._async_sensors)

    def add_observer(self, fn: Callable[[TraceEvent], None]) -> None:
        """Call ``fn`` with every :class:`~profeta_lang.core.trace.TraceEvent`."""
        self._own_list("_observers").append(fn)

    def remove_observer(self, fn: Callable[[TraceEvent], None]) -> None:
        """Stop calling ``fn``."""
        self._own_list("_observers").remove(fn)

    # ================================================================ external input (R15)

    def assert_belief(self, belief: Any, *, kind: BeliefKind | None = None) -> None:
        """Assert a belief from outside (thread-safe); applied at the start of the next cycle."""
        # The input is queued as the +b it will raise (if the belief is new):
        # one tuple, not a request and then an event.
        if kind is None and isinstance(belief, Belief):  # _ground's answer for a DSL belief, at once
            item = (_Q_ADD, belief.name, belief.args, belief.kind._value_, None)
        else:
            name, args, bkind = self._ground(belief, kind)
            item = (_Q_ADD, name, args, bkind._value_, None)
        # _queue_input, inlined: this is every feeder's path.
        if self._observers and getattr(IN_ACTION, "active", False):
            self._note_from_action(item)
        if self.input_limit is not None and len(self._inbox) >= self.input_limit:
            self._wait_for_room()
        self._inbox.append(item)
        if not self._wake.flag:  # LazyEvent's flag, read with no call: a set() takes a lock
            self._wake.set()

    add_belief = assert_belief

    def retract_belief(self, belief: Any, *, kind: BeliefKind | None = None) -> None:
        """Retract a belief from outside (thread-safe); applied at the start of the next cycle."""
        name, args, bkind = self._ground(belief, kind)
        self._queue_input((_Q_DEL, name, args, bkind._value_, None))

    def achieve(self, goal: Any) -> None:
        """Ask for a goal from outside (thread-safe); it enters EQ at the next cycle."""
        if isinstance(goal, Goal):  # _name_args's answer for a DSL goal, at once (W2: one per agent)
            self._queue_input((_Q_ACHIEVE, goal.name, goal.args, None, None))
        else:
            name, args = _name_args(goal)
            self._queue_input((_Q_ACHIEVE, name, args, None, None))

    def _queue_input(self, item: tuple) -> None:
        """Queue external input and wake an idle :meth:`run` (R15).

        Input an action sends while it runs is noted as such (observed runs
        only: a trace or a recording is the only reader). Setting an Event
        takes a lock: skipped when it is set already.
        """
        if self._observers and getattr(IN_ACTION, "active", False):
            self._note_from_action(item)  # before it is queued: the engine may take it at once
        if self.input_limit is not None and len(self._inbox) >= self.input_limit:
            self._wait_for_room()
        self._inbox.append(item)
        if not self._wake.flag:  # LazyEvent's flag, read with no call: a set() takes a lock
            self._wake.set()

    def _own_kinds(self) -> dict[str, BeliefKind]:
        """The engine's belief-kinds table, made its own first if it is still a shared one."""
        kinds = self._kinds
        if type(kinds) is not dict:
            kinds = self._kinds = dict(kinds)
        return kinds

    def _own_list(self, slot: str) -> list:
        """The list in ``slot``, made the engine's own if it is still the shared empty tuple."""
        value = getattr(self, slot)
        if type(value) is tuple:
            value = []
            setattr(self, slot, value)
        return value

    def _note_from_action(self, item: tuple) -> None:
        ids = self._from_actions
        if type(ids) is frozenset:  # the shared empty one, until the first
            ids = self._from_actions = set()
        ids.add(id(item))

    def _wait_for_room(self) -> None:
        """R15: the input queue is full; a producer on another thread waits until the engine empties it.

        The engine's own thread never waits (nobody else would empty the
        queue), nor does anyone while no :meth:`run` is active or once it is
        stopping: then the input is queued past the limit.
        """
        me = threading.get_ident()
        limit = self.input_limit
        while (
            limit is not None
            and len(self._inbox) >= limit
            and self._runner is not None
            and self._runner != me
            and not self._stopping
            and not self._halted
        ):
            room = self._room
            if room is _SET:  # the shared one, which nobody clears: the engine's own from now on
                room = self._room = LazyEvent()
            room.clear()
            self._room_wanted = True
            self._wake.set()
            room.wait(0.05)  # bounded: a wake-up lost to a race costs 50 ms, not a hang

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

    # ================================================================ lifecycle (R20)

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
                if step[0] == _OP_ACTION:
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

    def shutdown(self) -> None:
        """Stop the threads and call every ``stop()`` hook, in reverse order of starting (R20, R21).

        ``profeta run`` and the REPL call it when they end, a halted engine
        calls it itself, and ``with Engine(...) as engine:`` calls it on
        leaving the block. Each hook may take ``hook_timeout`` seconds at most.
        Idempotent; a later :meth:`run` starts everything again.
        """
        self._stop_threads()
        self.disconnect()  # peers see -peer(name)
        started, self._started = self._started, ()
        self._hooked = _NO_IDS
        self._timers = ()
        for owner in reversed(started):
            if owner is not _MARK and _has_hook(owner, "stop"):
                self._call_hook(owner, "stop")

    def __enter__(self) -> "Engine":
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

    def _ground(self, belief: Any, kind: BeliefKind | None) -> tuple[str, tuple, BeliefKind]:
        name, args = _name_args(belief)
        if kind is None:
            kind = getattr(belief, "kind", None)
            if not isinstance(kind, BeliefKind):
                kind = self._kinds.get(name, BeliefKind.BELIEF)
        return name, args, kind

    # ================================================================ the cycle

    def step(self, *, advance_time: bool = True) -> None:
        """Run exactly one cycle of Algorithm 1 (R01), then wait as :meth:`run` would after it.

        On a virtual clock time then moves as in ``run(max_cycles=...)``: a
        cycle that leaves nothing queued lasts one polling period (R16), so
        stepping a simulated robot moves it. ``advance_time=False`` leaves the
        clock alone (a replay sets each cycle's time itself).
        """
        if self._halted:
            return
        if not self._started:
            self.start()
        started = self.clock.now()
        self._cycle()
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
        if self._reports_held:  # reports held back in a flood are summed up (see _deliver)
            self._sum_up_held()

    def _apply_external_input(self) -> None:
        """R15: queued external input takes effect in arrival order, before sensor polling.

        What is queued while this runs waits for the next cycle (so that busy
        producers cannot keep a cycle from ending). The wake-up Event is not
        cleared here but just before an idle wait (:meth:`_idle_wait`), the
        one place where it is read.
        """
        inbox = self._inbox
        left = len(inbox)
        while left:
            left -= 1
            item = inbox.popleft()  # a queued event (assert, retract, achieve) or a sensor's reading
            sign = item[0]
            if sign is _Q_ADD and not self._observers and not self._from_actions:  # the commonest input (W3)
                self._assert(item[1], item[2], _BELIEF_KIND_OF[item[3]], item)
                continue
            if sign is _Q_SENSE:  # an AsyncSensor's reading, from its own thread
                self._sensor_result(item[1], item[2], queued=True)
                continue
            if sign is _Q_MSG:  # a message from a peer (R23)
                self._apply_message(item[1])
                continue
            if sign is _Q_FAULT:  # an AsyncSensor thread's failure, or its recovery (R22)
                if item[2] is None:
                    self._sensor_recovered(item[1])
                else:
                    self._sensor_failed(item[1], f"raised {describe(item[2])}", item[2])
                continue
            if self._from_actions:
                from_action = id(item) in self._from_actions
                self._from_actions.discard(id(item))
            else:
                from_action = False
            if self._observers:
                source = {"source": "action"} if from_action else {}
                self._emit(TraceKind.INPUT, op=_INPUT_OPS[sign], atom=ir.Atom(item[1], item[2]), belief_kind=_BELIEF_KIND_OF.get(item[3]), **source)
            if sign is _Q_ADD:
                self._assert(item[1], item[2], _BELIEF_KIND_OF[item[3]], item)
            elif sign is _Q_DEL:
                self._retract(item[1], item[2])
            else:  # a goal, as asked
                self._eq.append(item)
        if self._room_wanted:  # a producer waits for room (see _wait_for_room)
            self._room_wanted = False
            self._room.set()

    # ================================================================ timers (R17)

    def add_timer(self, seconds: float, name: str, args: tuple = (), *, every: bool = False) -> None:
        """R17: assert ``name(*args)`` after ``seconds`` on the engine's clock (``every``: each ``seconds``).

        The belief is asserted at the start of the first cycle at or after
        its time, with the kind its name is declared with (a reactor when
        undeclared), as external input is; nothing blocks meanwhile: sensors
        are polled and events handled. On a virtual clock the idle engine
        moves time straight to the next timer. The built-ins ``after``,
        ``every`` and ``cancel_timer`` call this.
        """
        seconds = float(seconds)
        if not seconds >= 0 or seconds == float("inf"):
            raise ValueError(f"a timer needs a finite, non-negative number of seconds, got {seconds!r}")
        if every and seconds < MIN_PERIOD:
            raise ValueError(f"a periodic timer needs a period of at least {MIN_PERIOD} s, got {seconds!r}")
        if not isinstance(name, str) or not name:
            raise ValueError(f"a timer names the belief it asserts, as a string; got {name!r}")
        self._timer_seq += 1
        heapq.heappush(self._own_list("_timers"), [self.clock.now() + seconds, self._timer_seq, name, tuple(args), seconds if every else None])
        self._wake.set()

    def cancel_timers(self, name: str) -> int:
        """R17: cancel every timer that would assert ``name``; how many there were."""
        kept = [t for t in self._timers if t[2] != name]
        cancelled = len(self._timers) - len(kept)
        if cancelled:
            heapq.heapify(kept)
            self._timers = kept
        return cancelled

    def timers(self) -> list[tuple[float, str, tuple, float | None]]:
        """The timers waiting, soonest first: ``(due time, name, args, period or None)``."""
        return [(t[0], t[2], t[3], t[4]) for t in sorted(self._timers)]

    def _fire_timers(self) -> None:
        """R17: the timers due by now assert their beliefs, in order of due time, before other input."""
        timers = self._timers
        now = self.clock.now()
        while timers and timers[0][0] <= now:
            due, _, name, args, period = timers[0]
            if period is None:
                heapq.heappop(timers)
            else:  # a ticker: the next time is counted from the last due time, so it does not drift
                timers[0][0] = due + period * (int((now - due) / period) + 1)
                heapq.heapreplace(timers, timers[0])
            kind = self._kinds.get(name, _REACTOR)
            if self._observers:
                self._emit(TraceKind.INPUT, op="add", atom=ir.Atom(name, args), belief_kind=kind, source="timer")
            self._assert(name, args, kind)

    # ================================================================ sensors (R01, R15, R22)

    def _poll_sensors(self) -> None:
        """R01 (1): poll every synchronous sensor once, in order; async ones when due (virtual time)."""
        for sensor in self._sensors:
            self._apply_sensor(sensor)
        if self._async_sensors and not self._sensor_threads:
            now = self.clock.now()
            for entry in self._async_sensors:
                sensor, due = entry
                if now >= due:
                    period = max(float(sensor.period), MIN_PERIOD)
                    entry[1] = due + period * (int((now - due) / period) + 1)  # the next due time after now
                    self._apply_sensor(sensor)

    def _apply_sensor(self, sensor: Any) -> None:
        try:
            result = sensor.sense()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - R22: reported at a bounded rate, the engine goes on
            self._sensor_failed(sensor, f"raised {describe(exc)}", exc)
            return
        if self._sensor_faults and id(sensor) in self._sensor_faults:
            self._sensor_recovered(sensor)
        if result is not None:
            self._sensor_result(sensor, result)

    def _sensor_result(self, sensor: Any, result: Any, queued: bool = False) -> None:
        """Apply a sensor's reading; ``queued``: it came through the input queue (an AsyncSensor's thread)."""
        if self._observers:
            self._emit(TraceKind.SENSOR, sensor=type(sensor).__name__, result=result, queued=queued)
        try:
            self._apply_change(result, sensor)
        except (TypeError, ValueError) as exc:  # a reading shaped like a belief that is not one (R22)
            self._sensor_failed(sensor, f"returned {safe_repr(result)}, which cannot be applied: {describe(exc)}", None)

    def _apply_change(self, result: Any, source: Any) -> None:
        """Apply what a sensor returned: a belief, ``+b``, ``-b``, or a list of those."""
        if isinstance(result, (list, tuple)):
            for item in result:
                self._apply_change(item, source)
            return
        change = getattr(result, "belief", None)
        if change is not None and getattr(result, "kind", None) in (_ADD, _DEL):
            name, args, kind = self._ground(change, None)
            if result.kind is _ADD:
                self._assert(name, args, kind)
            else:
                self._retract(name, args)
            return
        if isinstance(getattr(result, "kind", None), BeliefKind):
            name, args, kind = self._ground(result, None)
            self._assert(name, args, kind)
            return
        self._sensor_failed(source, f"returned {safe_repr(result)}; expected None, a belief, +b, -b or a list", None)

    _FAULT_REPORT_EVERY = 5.0  # seconds of the engine clock between two reports of a failing sensor

    def _sensor_failed(self, sensor: Any, what: str, exc: BaseException | None) -> None:
        """R22: a sensor failed. The first failure is reported and asserts ``sensor_failing(Name)``;
        repeats are counted and reported at most every 5 s of the engine clock."""
        name = type(sensor).__name__
        now = self.clock.now()
        fault = self._sensor_faults.get(id(sensor))
        if fault is None:
            if self._sensor_faults is _NO_FAULTS:  # the engine's own dict from the first failure
                self._sensor_faults = {}
            self._sensor_faults[id(sensor)] = [1, now, 0]
            span = (user_frame(exc) if exc is not None else None) or code_span(getattr(sensor, "sense", None))
            self._report(Severity.ERROR, f"sensor {name} {what}", span, exc=exc,
                         hint="it is polled again; until it works, the belief sensor_failing"
                              f"(\"{name}\") holds and repeated failures are only counted")
            self._assert("sensor_failing", (name,), BeliefKind.BELIEF)
            return
        fault[0] += 1
        fault[2] += 1
        if now - fault[1] >= self._FAULT_REPORT_EVERY:
            self._report(Severity.ERROR, f"sensor {name} is still failing: {fault[2]} more time"
                         f"{'s' if fault[2] != 1 else ''} since t={fault[1]:.3f} (last: {what})", None)
            fault[1] = now
            fault[2] = 0

    def _sensor_recovered(self, sensor: Any) -> None:
        """R22: a failing sensor answered again: said once, and ``sensor_failing(Name)`` is retracted."""
        fault = self._sensor_faults.pop(id(sensor), None)
        if fault is None:
            return
        name = type(sensor).__name__
        self._report(Severity.WARNING, f"sensor {name} works again after {fault[0]} failure{'s' if fault[0] != 1 else ''}", None)
        self._retract("sensor_failing", (name,))

    def _take_event(self) -> None:
        """R01 (2): take at most one event; the first applicable plan becomes an intention (R02).

        A reactor's belief is removed silently right after selection (R06).
        """
        eq = self._eq
        while eq:
            sign, name, args, bkind, sender = item = eq.popleft()  # sender: see _Q_ADD (R23)
            if sign is _Q_ADD:
                waiting = self._pending_add[name]
                try:  # the key is freeze_args(args), as in _assert
                    key = args
                    other = waiting.pop(key, None)
                except TypeError:
                    key = freeze_args(args)
                    other = waiting.pop(key, None)
                if other is not item and (other is None or not _unregister(waiting, key, other, item)):
                    continue  # cancelled by a -b before it was taken (R05)
            observed = self._observers
            if observed:
                self._emit(TraceKind.EVENT, event=_view(item))
            elif name not in self._library.triggers[sign] and sign is not _Q_ACHIEVE and bkind is not _Q_REACTOR:
                return  # no plan in any stage, nothing to report or remove: the commonest event of all (every -b, say)
            # _select, with the candidate cache read inline.
            plans = self._cached_candidates((sign, name, len(args), self.stage))
            if plans is None:
                plans = self._library.candidates(_KIND_OF[sign], name, len(args), self.stage)
            if not plans and not observed and sign is not _Q_ACHIEVE and bkind is not _Q_REACTOR:
                return  # no plan of this arity in this stage, nothing to report or remove
            goal = (name, args) if sign is _Q_ACHIEVE else None
            if sender is None:
                chosen = self._choose(plans, name, args, item, goal)
            else:  # an event a peer's message raised: source(Sender) holds while plans are chosen (R23)
                # Laid straight into the KB's bucket for source/1 and taken out again, not with
                # kb.add/kb.remove: this runs for every message a plan handles, and the calls were
                # a tenth of W9's round trip. A source(...) the program asserted itself stays.
                kb = self.kb
                bucket = kb._buckets.get(_SOURCE_KEY)
                if bucket is None:
                    bucket = kb._buckets[_SOURCE_KEY] = {}
                key = (sender,)
                if key in bucket:  # asserted by the program: it holds anyway, and stays
                    chosen = self._choose(plans, name, args, item, goal)
                else:
                    bucket[key] = key
                    kb._kinds["source"] = _BELIEF
                    kb._size += 1
                    try:
                        chosen = self._choose(plans, name, args, item, goal)
                    finally:
                        if bucket.pop(key, None) is not None:
                            kb._size -= 1
            if sign is _Q_ADD and bkind is _Q_REACTOR:
                if self.kb.discard(name, args) is not None and observed:
                    self._emit(TraceKind.BELIEF_REMOVED, fact=Fact(name, args, BeliefKind.REACTOR), silent=True)
            if chosen is not None:
                self._is.append(chosen)
            elif goal is not None:
                self._report(Severity.WARNING, f"no applicable plan for goal {ir.Atom(name, args)}", None)
            return

    def _run_intentions(self) -> None:
        """R01 (3): the rest of a cycle's run of IS, after its first chunk of 256 steps, until IS is empty (R07-R14).

        :meth:`_cycle` runs the first chunk itself (one call fewer a cycle:
        few cycles need more), and calls this when intentions are left.
        Every 256 steps the engine looks up from the intentions (R18, R21):
        it leaves the cycle when asked to stop, when the run's wall-clock
        limit has passed, or when the watchdog's budgets are spent.
        """
        stack = self._is
        chunks = 1
        while not self._look_up(chunks) and stack and self._run_steps(256):
            chunks += 1
            if not stack:
                return

    def _look_up(self, chunks: int) -> bool:
        """Between two chunks of steps: True when the cycle must end here (R18, R21)."""
        if self._stopping or self._halted:
            return True
        now = time.monotonic()
        if chunks == 1:
            self._long_cycle = [now, {}]  # when this cycle's running began (near enough), its plans seen
            return False
        began, seen = self._long_cycle
        head = self._is[-1].plan
        seen[head] = seen.get(head, 0) + 1  # a sample of what loops, for the report
        if self._wall_end is not None and now >= self._wall_end:
            return True
        steps = chunks * 256
        over_steps = self.cycle_step_limit is not None and steps >= self.cycle_step_limit
        over_time = self.cycle_time_limit is not None and now - began >= self.cycle_time_limit
        if over_steps or over_time:
            self._watchdog(steps, now - began, seen)
            return True
        return False

    def _watchdog(self, steps: int, seconds: float, seen: dict) -> None:
        """R18: a cycle ran past its budget: its intentions are dropped and the engine goes on."""
        limit = (f"{self.cycle_step_limit:,} steps" if self.cycle_step_limit is not None and steps >= self.cycle_step_limit
                 else f"{self.cycle_time_limit:g} s")
        loop = sorted(seen.items(), key=lambda kv: -kv[1])[:3]
        shape = "; ".join(f"{_plan_head(p.plan)} at {p.plan.span}" if p.plan.span else _plan_head(p.plan) for p, _ in loop)
        depth = len(self._is)
        if self._observers:
            self._emit(TraceKind.INTENTIONS_DROPPED, count=depth, reason="watchdog")
        head = self._is[-1].plan.plan if self._is else None
        self._is.clear()
        self._report(
            Severity.ERROR,
            f"watchdog: cycle {self.cycle} ran {steps:,} steps in {seconds:.2f} s without ending (limit: {limit}); "
            f"what loops: {shape or 'unknown'}; {depth} intention{'s' if depth != 1 else ''} dropped, the engine goes on",
            head.span if head is not None else None,
            hint="a plan that achieves its own goal (or re-fails the same way) never lets the cycle end: "
                 "no sensor is polled meanwhile; wait for an event (a sensor, a timer: after(S, \"name\")) instead",
        )

    def _run_steps(self, budget: int) -> bool:
        """Run about ``budget`` steps of IS; False when ``halt()`` ended the cycle.

        Each call of a plan's generated ``run`` (:mod:`~profeta_lang.engine.codegen`)
        runs the head intention's steps up to the end of its body, or until a
        step pushed an intention (R10, R11), failed (R12) or halted (R16); it
        returns how many steps it ran. The loop is cut into short calls
        because CPython (3.11) specialises a function's bytecode on entry: one
        call that ran a whole million-step recursion would run it
        unspecialised (measured: one loop instead of this one costs W1 3% more
        instructions).
        """
        stack = self._is
        while stack and budget > 0:
            current = stack[-1]
            run = current.plan.run  # an attribute, then a call: CPython specialises that (a slot is no method)
            budget -= run(self, current)
            if self._halted:  # R16: halt() abandons the rest of IS at once
                stack.clear()
                if self._observers:
                    self._emit(TraceKind.HALT)
                return False
        return True

    def _step_failed(self, current: Intention, step: tuple, exc: BaseException) -> None:
        """R12, R14: a step of ``current`` raised ``exc``; the failure, in plain words, fails its goal."""
        if isinstance(exc, Unground):
            msg = (
                f"argument {exc.position + 1} of {step[1]} is "
                + ("`_`" if exc.var == "_" else f'the unbound variable "{exc.var}"')
                + " (body arguments must be ground, R14)"
            )
            self._fail(current, step, msg)
        elif isinstance(exc, PlanFailure):
            self._fail(current, step, safe_str(exc) or "fail() called")
        else:
            self._fail(current, step, f"{step_label(step)} raised {describe(exc)}{_exit_hint(exc)}", exc)

    def _run_action(self, step: tuple, args: tuple) -> None:
        action = step[4]
        if step[5]:  # R19: an AsyncAction; the plan goes on at once
            if not self.clock.virtual:  # its own copy runs on a worker
                action = copy.copy(action)
                action._args = args
                action._engine = self
                self._submit_async(action, step)
                return
            action._args = args  # on a virtual clock it runs here, taking no time; it fails as on a worker
            action._engine = self
            active = getattr(IN_ACTION, "active", False)
            IN_ACTION.active = True
            try:
                action.execute()
            except KeyboardInterrupt:
                raise
            except BaseException as exc:  # noqa: BLE001
                self._async_failed(action, step, exc)
            finally:
                IN_ACTION.active = active
            return
        action._args = args
        action._engine = self
        if self._observers:  # input it sends is marked (see engine_workers.IN_ACTION)
            IN_ACTION.active = True
            try:
                action.execute()
            finally:
                IN_ACTION.active = False
        else:
            action.execute()

    def _async_failed(self, action: Any, step: tuple, exc: BaseException) -> None:
        """R19: an AsyncAction failed; ``action_failed(Name, Args, Error)`` is raised at the next cycle.

        Called on the worker (real clock) or the engine thread (virtual clock):
        on every clock the plan has gone on, and the failure reaches the
        program as a reactor through the input queue (marked as an action's
        input, so a replay, which runs the action again, raises it again).
        """
        error = describe(exc)
        handled = bool(self._library.candidates(_ADD, "action_failed", 3, self.stage))
        diag = self._diagnostic(Severity.ERROR, f"async action {action.name} raised {error}{_exit_hint(exc)}",
                                step[1].atom.span, exc)
        if handled:
            diag = dataclasses.replace(diag, handled=True)
        if self._observers:
            self._emit(TraceKind.FAILURE, diagnostic=diag, goal=None, plan=None)
        self._deliver(diag)
        active = getattr(IN_ACTION, "active", False)
        IN_ACTION.active = True
        try:
            self.assert_belief(ir.Atom("action_failed", (action.name, tuple(action.args), error)), kind=_REACTOR)
        finally:
            IN_ACTION.active = active

    # ================================================================ KB updates (R04-R06, R08)

    def _assert(self, name: str, args: tuple, kind: BeliefKind, queued: tuple | None = None) -> None:
        """R04: add ``b`` and enqueue ``+b``; a present singleton is replaced with no event.

        ``queued``: the ``+b`` to enqueue, made already (external input is queued as one).
        """
        result = self.kb.add(name, args, kind)
        if result is _ADDED:
            if queued is None:
                queued = (_Q_ADD, name, args, kind._value_, None)
            self._eq.append(queued)
            waiting = self._pending_add.get(name)
            if waiting is None:
                waiting = self._pending_add[name] = {}
            try:  # the key is freeze_args(args); args are most often hashable as they are
                key = args
                other = waiting.setdefault(key, queued)
            except TypeError:
                key = freeze_args(args)
                other = waiting.setdefault(key, queued)
            if other is not queued:  # a singleton's earlier +b of these values still waits
                waiting[key] = (other if type(other) is list else [other]) + [queued]
            if self._observers:
                self._emit(TraceKind.BELIEF_ADDED, fact=Fact(name, args, kind))
        elif result is _REPLACED and self._observers:
            self._emit(TraceKind.BELIEF_REPLACED, fact=Fact(name, args, kind))

    def _retract(self, name: str, args: tuple) -> bool:
        """R05: remove a present ``b``; cancel its queued ``+b`` or else enqueue ``-b``.

        Returns whether ``b`` was present (retracting an absent belief does nothing).
        A plan's ``-b`` writes out the commonest case of this itself (codegen,
        docs/compile.md "Inline forms"): a change here is a change there.
        """
        kind = self.kb.discard(name, args)
        if kind is None:
            return False
        if self._observers:
            self._emit(TraceKind.BELIEF_REMOVED, fact=Fact(name, args, kind), silent=False)
        waiting = self._pending_add.get(name)
        if waiting:  # else no +b can be waiting: the common case of a handled +b retracted
            try:
                key = args
                pending = waiting.pop(key, None)
            except TypeError:  # unhashable args: the key is frozen (see _assert)
                key = freeze_args(args)
                pending = waiting.pop(key, None)
            if type(pending) is list:  # the latest is cancelled, the earlier ones still wait
                *earlier, pending = pending
                waiting[key] = earlier[0] if len(earlier) == 1 else earlier
            if pending is not None:  # no longer registered: _take_event skips it
                if self._observers:
                    self._emit(TraceKind.EVENT_CANCELLED, event=_view(pending))
                return True
        self._eq.append((_Q_DEL, name, args, kind._value_, None))
        return True

    def set_stage(self, stage: Any) -> None:
        """R08: enter ``stage`` and assert the reactor ``start()``."""
        old, self.stage = self.stage, stage
        if self._observers:
            self._emit(TraceKind.STAGE, old=old, new=stage)
        self._assert(_START, (), BeliefKind.REACTOR)

    # ================================================================ plans and intentions

    def _select(self, kind: TriggerKind, name: str, args: tuple) -> Intention | None:
        """R02, R03: an intention of the first plan (global + current stage, program order) that applies."""
        return self._choose(self._library.candidates(kind, name, len(args), self.stage), name, args)

    def _choose(
        self, plans: list[CompiledPlan], name: str, args: tuple, trigger: tuple | None = None, goal: tuple | None = None
    ) -> Intention | None:
        """R02, R03: the first of ``plans`` (the candidates, in order) that applies, as an intention.

        ``trigger`` is the queued event that chose it (R09), ``goal`` the goal it achieves (R11, R12).
        """
        kb = self.kb
        for plan in plans:
            try:
                bindings = plan.applies(kb, args)  # trigger (R02), then context (R03)
            except KeyboardInterrupt:
                raise
            except BaseException as exc:  # noqa: BLE001 - a guard's SystemExit too (R03, R12)
                self._guard_raised(plan, exc)
                continue
            if bindings is None:
                continue
            if self._observers:
                self._emit(TraceKind.PLAN, plan=plan.plan, bindings=dict(bindings), event=self._traced(trigger, name, args))
            return Intention(plan, bindings, trigger, goal)
        if self._observers:
            self._emit(TraceKind.NO_PLAN, event=self._traced(trigger, name, args))
        return None

    @staticmethod
    def _traced(trigger: tuple | None, name: str, args: tuple) -> Any:
        """What a PLAN or NO_PLAN trace event names: the event taken, or the goal of a step."""
        return _view(trigger) if trigger is not None else ir.Atom(name, args)

    # ================================================================ run (R16)

    def idle(self) -> bool:
        """True when EQ, IS, the input queue and the timers are empty and no async work is pending."""
        return not self._eq and not self._is and not self._inbox and not self._timers and self._async_pending == 0

    def run(
        self,
        max_cycles: int | None = None,
        until: float | None = None,
        wall_timeout: float | None = None,
        stop_when_idle: bool = False,
    ) -> RunResult:
        """Run cycles until halted, stopped, a limit is reached, or (optionally) idle (R16).

        Args:
            max_cycles: stop after this many cycles (counted from this call).
            until: stop when the engine clock reaches this time.
            wall_timeout: stop after this many real seconds (checked between
                steps too, so a cycle that loops is cut short, R21).
            stop_when_idle: return IDLE when nothing is left to do and no
                sensor or timer could ever change that.

        A :meth:`stop` made before the call makes it return ``STOPPED`` at
        once; every return clears it. A halted engine is shut down (R20).
        """
        start_cycle = self.cycle
        wall_end = None if wall_timeout is None else time.monotonic() + wall_timeout
        self._runner = threading.get_ident()
        self._wall_end = wall_end
        try:
            if not self._started:
                self.start()
            if self._async_sensors:
                self._start_sensor_threads()
            while True:  # in short calls, for the reason given in _run_steps
                outcome = self._run_cycles(256, start_cycle, max_cycles, until, wall_end, stop_when_idle)
                if outcome is not None:
                    break
        except KeyboardInterrupt:
            outcome = _INTERRUPTED
        finally:
            self._runner = None
            self._wall_end = None
            room = self._room
            if room is not _SET and not room.is_set():  # set() takes the Event's lock: W3a runs once per event
                room.set()  # producers waiting for room go on: nobody empties the queue now
            if self._sensor_threads or self._executor is not None:
                self._stop_threads()
            self._stopping = False
        if outcome is _HALTED:
            self.shutdown()
        return outcome

    def _run_cycles(
        self,
        budget: int,
        start_cycle: int,
        max_cycles: int | None,
        until: float | None,
        wall_end: float | None,
        stop_when_idle: bool,
    ) -> RunResult | None:
        """Up to ``budget`` cycles of :meth:`run`; why it must return, or None to go on."""
        clock = self.clock
        bounded = max_cycles is not None
        limited = bounded or until is not None or wall_end is not None
        while budget:
            budget -= 1
            if self._halted:
                return _HALTED
            if self._stopping:
                return _STOPPED
            if limited:
                if max_cycles is not None and self.cycle - start_cycle >= max_cycles:
                    return _CYCLE_LIMIT
                if (until is not None and clock.now() >= until) or (wall_end is not None and time.monotonic() >= wall_end):
                    return _TIME_LIMIT
            # The cycle's start matters only to an idle wait that sleeps out a polling period.
            started = clock.now() if (self._sensors or bounded) else 0.0
            self._cycle()  # run() checked halted and started; it waits below, not step()'s way
            if self._eq or self._inbox or self._stopping:
                continue  # R16: while EQ holds events, cycles follow at once (a halt is seen at the top)
            if self._halted:
                return _HALTED
            if stop_when_idle and not (self._sensors or self._async_sensors) and self.idle():
                return _IDLE
            self._idle_wait(started, until, wall_end, bounded, stop_when_idle)
        return None

    def _idle_wait(self, started: float, until: float | None, wall_end: float | None, bounded: bool, stop_when_idle: bool) -> None:
        """Wait without spinning: the rest of the polling period, until the next timer, or until input arrives.

        With a cycle limit (``bounded``) an idle cycle lasts at most one
        polling period, so that the limit is reached even with no input.
        The wake-up Event is cleared here, and what may have set it since the
        last look is looked at again, so that no wake-up is lost.
        """
        wake = self._wake
        if wake.is_set():
            if wake is _SET:  # the shared one, which nobody clears: the engine's own from now on, unset
                wake = self._wake = LazyEvent()
            else:
                wake.clear()
            if self._inbox or self._halted or self._stopping:
                return
            if stop_when_idle and self.idle() and not (self._sensors or self._async_sensors):
                return  # async work ended since run() looked: it returns IDLE now
        clock = self.clock
        timeout: float | None = None
        if self._sensors or bounded:
            timeout = max(0.0, self.poll_period - (clock.now() - started))
        elif self._async_sensors and not self._sensor_threads:
            timeout = max(0.0, min(due for _, due in self._async_sensors) - clock.now())
        if self._timers:  # R17: wake for the next timer
            left = max(0.0, self._timers[0][0] - clock.now())
            timeout = left if timeout is None else min(timeout, left)
        if until is not None:
            left = until - clock.now()
            timeout = left if timeout is None else min(timeout, left)
        if clock.virtual:
            if timeout is not None:
                clock.wait(wake, timeout)
                return
            # Nothing timed: only another thread can bring work; wait in real time.
            real = None if wall_end is None else max(0.0, wall_end - time.monotonic())
            self._wait_real(wake.wait, real)
            return
        if wall_end is not None:
            left = max(0.0, wall_end - time.monotonic())
            timeout = left if timeout is None else min(timeout, left)
        if type(clock) is RealClock:
            self._wait_real(wake.wait, timeout)
        else:
            clock.wait(wake, timeout)

    def _wait_real(self, wait: Callable[[float], bool], timeout: float | None) -> None:
        """Wait on the wake-up for ``timeout`` real seconds (None: until woken), in slices of 0.2 s.

        A signal handler's :meth:`interrupt` cannot always set the wake-up
        (see there): between slices the stop flag is looked at, so a stop is
        seen within a slice.
        """
        end = None if timeout is None else time.monotonic() + timeout
        while not self._stopping:
            left = _WAIT_SLICE if end is None else min(_WAIT_SLICE, end - time.monotonic())
            if left <= 0 or wait(left):
                return

    # ================================================================ reporting

    _MAX_REPORTS_PER_CYCLE = 100  # past this, one cycle's reports are counted, then summed up (R18)

    def _diagnostic(self, severity: Severity, message: str, span: ir.Span | None, exc: BaseException | None = None,
                    hint: str | None = None) -> Diagnostic:
        """A diagnostic; for a fault in user code, with where it was raised and the whole traceback."""
        if exc is None:
            return Diagnostic(severity, message, span, hint)
        return Diagnostic(severity, message, span, hint, origin=user_frame(exc), traceback=format_traceback(exc))

    def _report(self, severity: Severity, message: str, span: ir.Span | None, *, exc: BaseException | None = None,
                hint: str | None = None, **extra: Any) -> None:
        diag = self._diagnostic(severity, message, span, exc, hint)
        if self._observers:
            kind = TraceKind.FAILURE if severity is Severity.ERROR else TraceKind.WARNING
            self._emit(kind, diagnostic=diag, **extra)
        self._deliver(diag)

    def _deliver(self, diag: Diagnostic) -> None:
        """Count ``diag`` and hand it to the reporter, which may do anything but take the engine down.

        One cycle hands over at most 100 reports; the rest are counted and
        summed up in one line when the next cycle reports (a plan that
        fails the same way in a loop must not flood the log).
        """
        if diag.severity is Severity.ERROR:
            self.failures += 1
        else:
            self.warnings += 1
        if self._report_cycle != self.cycle:
            self._sum_up_held()
            self._report_cycle = self.cycle
            self._reports_in_cycle = 0
        self._reports_in_cycle += 1
        if self._reports_in_cycle > self._MAX_REPORTS_PER_CYCLE:
            self._reports_held += 1
            return
        self._hand_over(diag)

    def _sum_up_held(self) -> None:
        held, self._reports_held = self._reports_held, 0
        if held:
            self._hand_over(Diagnostic(Severity.WARNING, f"{held:,} more report{'s' if held != 1 else ''} of cycle "
                                       f"{self._report_cycle} were not shown (at most {self._MAX_REPORTS_PER_CYCLE} a cycle)"))

    def _hand_over(self, diag: Diagnostic) -> None:
        try:
            self.reporter(diag)
        except KeyboardInterrupt:
            raise
        except BaseException:  # noqa: BLE001 - a broken reporter must not take the engine down
            pass

    def _emit(self, kind: TraceKind, **data: Any) -> None:
        event = TraceEvent(kind, self.cycle, self.clock.now(), data)
        for fn in tuple(self._observers):
            try:
                fn(event)
            except KeyboardInterrupt:
                raise
            except BaseException:  # noqa: BLE001 - an observer must not take the engine down
                pass

    # ================================================================ inspection

    def intentions(self) -> list[Intention]:
        """The intention stack, bottom first (for REPLs and tests)."""
        return list(self._is)

    def events(self) -> list[Event]:
        """The queued events, oldest first (cancelled ones left out)."""
        return [_view(item) for item in self._eq if self._live(item)]

    def _live(self, item: tuple) -> bool:
        """False for a queued ``+b`` that a ``-b`` cancelled (R05)."""
        if item[0] is not _Q_ADD:
            return True
        entry = self._pending_add.get(item[1], {}).get(freeze_args(item[2]))
        return entry is item or (type(entry) is list and any(e is item for e in entry))

    def __repr__(self) -> str:
        return f"<Engine stage={self.stage!r} cycle={self.cycle} plans={len(self._library)} beliefs={len(self.kb)}>"


# ==================================================================== helpers

_INPUT_OPS = {_Q_ADD: "add", _Q_DEL: "del", _Q_ACHIEVE: "achieve"}  # as the trace names external input


def _unregister(waiting: dict, key: Any, entry: tuple | list, item: tuple) -> bool:
    """The rare case of taking a ``+b`` (R05): ``entry`` was registered under its key, not ``item``.

    ``entry`` goes back (less ``item``); True when ``item`` was in it (live),
    False when only another ``+b`` of the belief was (``item`` was cancelled).
    """
    if type(entry) is not list:
        waiting[key] = entry
        return False
    rest = [e for e in entry if e is not item]
    if rest:
        waiting[key] = rest[0] if len(rest) == 1 else rest
    return len(rest) < len(entry)


_DECL_TO_BELIEF = {
    ir.DeclKind.BELIEF: BeliefKind.BELIEF,
    ir.DeclKind.SINGLETON: BeliefKind.SINGLETON,
    ir.DeclKind.REACTOR: BeliefKind.REACTOR,
}


def _has_hook(owner: Any, hook: str) -> bool:
    """True when ``owner``'s class overrides the lifecycle hook ``hook`` (R20)."""
    fn = getattr(type(owner), hook, None)
    return fn is not None and fn is not getattr(Lifecycle, hook)


def _plan_head(plan: ir.Plan) -> str:
    """A plan's trigger as the languages write it: ``+b(X)``, ``g(N)``, ``-g(N)``."""
    t = plan.trigger
    sign = {TriggerKind.ADD: "+", TriggerKind.DEL: "-", TriggerKind.ACHIEVE: "", TriggerKind.FAIL: "-"}[t.kind]
    return f"{sign}{t.atom}"


def _exit_hint(exc: BaseException) -> str:
    """What a report adds when user code tried to end the process (R12)."""
    if isinstance(exc, SystemExit):
        return " (an action or statement cannot end the program: it is a failure; halt(N) ends it)"
    if not isinstance(exc, Exception):
        return " (a BaseException, handled as a failure)"
    return ""


def _is_async_sensor(sensor: Any) -> bool:
    from ..core.entities import AsyncSensor

    return isinstance(sensor, AsyncSensor)


def _name_args(value: Any) -> tuple[str, tuple]:
    """``(name, ground args)`` of a DSL value, an IR atom, a Fact or a ``(name, args)`` pair."""
    if isinstance(value, ir.Atom):
        if not value.ground:
            raise ValueError(f"{value} is not ground: external input takes constants only")
        return value.name, value.args
    name = getattr(value, "name", None)
    args = getattr(value, "args", None)
    if isinstance(name, str) and isinstance(args, tuple):
        return name, args
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[0], str):
        return value[0], tuple(value[1])
    raise TypeError(f"expected a belief or goal, got {value!r}")
