"""The PROFETA Execution Machine (PEM): Algorithm 1 of the paper, rules R01-R16.

One :meth:`Engine.step` is one cycle, made of named steps, each citing the
rule it implements (SEMANTICS.md):

1. :meth:`_apply_external_input` -- R15
2. :meth:`_poll_sensors` -- R01 (1)
3. :meth:`_take_event` -- R01 (2), R02, R03, R06
4. :meth:`_run_intentions` -- R01 (3), R07-R14

:meth:`Engine.run` loops over cycles and idles without spinning (R16).
The engine knows nothing about terminals or files: it reports diagnostics
to a reporter and trace events to observers.

Two parts live beside it, mixed into :class:`Engine`: what happens to the
intention stack on failure, goal drop and retraction (``engine_recovery``,
R09-R12) and the threads of a real-clock run (``engine_workers``, R15).
"""

from __future__ import annotations

import copy
import threading
import time
from collections import deque
from enum import Enum
from typing import Any, Callable

from . import ir
from .clock import Clock, RealClock
from .engine_recovery import Recovery, code_span, describe, step_label
from .engine_workers import IN_ACTION, Q_SENSE, Workers
from .entities import Belief
from .errors import Diagnostic, PlanFailure, Severity
from .ir import BeliefKind, TriggerKind
from .kb import AddResult, Fact, KnowledgeBase
from .report import StderrReporter
from .runtime import CompiledPlan, Event, Intention, Op, PlanLibrary, Unground
from .terms import freeze_args
from .trace import TraceEvent, TraceKind

__all__ = ["Engine", "RunResult"]

_ADD, _DEL, _ACHIEVE, _FAIL = TriggerKind.ADD, TriggerKind.DEL, TriggerKind.ACHIEVE, TriggerKind.FAIL
_START = "start"
_REACTOR = BeliefKind.REACTOR
# How EQ and the input queue hold an event: a plain tuple (sign, name, args,
# belief kind's value or None) made of strings and ground values, which the
# cyclic GC stops tracking after a pass or two (an object per event would be
# looked at by every collection while it waits: W3 queues 100,000 of them).
# The signs are the TriggerKind values; compared by identity with these.
# :class:`~profeta_lang.runtime.Event` is the public view of one.
_Q_ADD, _Q_DEL, _Q_ACHIEVE = _ADD._value_, _DEL._value_, _ACHIEVE._value_
_Q_SENSE = Q_SENSE  # an AsyncSensor's reading in the input queue (engine_workers)
_Q_REACTOR = _REACTOR._value_
_KIND_OF = {k._value_: k for k in TriggerKind}
_BELIEF_KIND_OF = {k._value_: k for k in BeliefKind}
_ADDED, _REPLACED = AddResult.ADDED, AddResult.REPLACED
# Opcodes as module constants: the step dispatch reads them on every step.
_OP_ACTION, _OP_ADD, _OP_DEL, _OP_ACHIEVE = Op.ACTION, Op.ADD, Op.DEL, Op.ACHIEVE
_OP_DROP, _OP_SET_STAGE, _OP_STATEMENT = Op.DROP, Op.SET_STAGE, Op.STATEMENT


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
    """Ctrl-C."""


class Engine(Recovery, Workers):
    """One PROFETA agent: KB, plan library, sensors, event queue, intentions, stage.

    Several engines can live in one process; nothing is shared between them.

    Args:
        clock: where time comes from; :class:`~profeta_lang.clock.RealClock` by default.
        poll_period: seconds between sensor polls while idle (R16).
        reporter: receives every :class:`~profeta_lang.errors.Diagnostic`
            (failures, warnings); by default they are printed on stderr.
    """

    def __init__(
        self,
        clock: Clock | None = None,
        *,
        poll_period: float = 0.01,
        reporter: Callable[[Diagnostic], None] | None = None,
    ):
        self.clock: Clock = clock or RealClock()
        self.poll_period = poll_period
        self.reporter = reporter if reporter is not None else StderrReporter()
        self.kb = KnowledgeBase()
        self._library = PlanLibrary()
        self._cached_candidates = self._library.cached
        self._sensors: list[Any] = []
        self._async_sensors: list[list] = []  # [sensor, next_due]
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
        self._from_actions: set[int] = set()  # id() of queued input an action sent (see engine_workers.IN_ACTION)
        self._wake = threading.Event()
        self._stop = threading.Event()  # for the sensor threads' waits
        self._stopping = False  # the same, read by the cycle loop (a plain flag is cheaper)
        self._halted = False
        self._observers: list[Callable[[TraceEvent], None]] = []
        self._kinds: dict[str, BeliefKind] = {_START: BeliefKind.REACTOR}
        self._async_lock = threading.Lock()
        self._async_pending = 0
        self._executor: Any = None
        self._sensor_threads: list[threading.Thread] = []
        self.stage: str | None = None
        self.cycle = 0
        self.failures = 0
        self.warnings = 0
        self.exit_status = 0
        self.program_options: dict[str, Any] = {}

    # ================================================================ set-up

    def load(self, program: ir.Program) -> None:
        """Add a whole program: its plans, then its sensors, beliefs and goals (in order)."""
        for decl in program.declarations:
            kind = _DECL_TO_BELIEF.get(decl.kind)
            if kind is not None:
                self._kinds[decl.name] = kind
        for plan in program.plans:
            self.add_plan(plan)
        for item in program.setup:
            if isinstance(item, ir.SensorSpec):
                self.add_sensor(item.factory(*item.args))
            elif isinstance(item, ir.InitialBelief):
                self.assert_belief(item.atom, kind=item.kind)
            elif isinstance(item, ir.InitialGoal):
                self.achieve(item.atom)
        self.program_options.update(program.options)

    def add_plan(self, plan: ir.Plan) -> None:
        """Append one plan, in program order."""
        t = plan.trigger
        if t.belief_kind is not None:
            self._kinds.setdefault(t.atom.name, t.belief_kind)
        for step in plan.body:
            if isinstance(step, (ir.AddBelief, ir.DelBelief)):
                self._kinds.setdefault(step.atom.name, step.kind)
        self._library.add(plan)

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
            self._async_sensors.append([sensor, self.clock.now() + float(sensor.period)])
        else:
            self._sensors.append(sensor)

    @property
    def sensors(self) -> tuple:
        """Every sensor, synchronous first."""
        return tuple(self._sensors) + tuple(s for s, _ in self._async_sensors)

    def add_observer(self, fn: Callable[[TraceEvent], None]) -> None:
        """Call ``fn`` with every :class:`~profeta_lang.trace.TraceEvent`."""
        self._observers.append(fn)

    def remove_observer(self, fn: Callable[[TraceEvent], None]) -> None:
        """Stop calling ``fn``."""
        self._observers.remove(fn)

    # ================================================================ external input (R15)

    def assert_belief(self, belief: Any, *, kind: BeliefKind | None = None) -> None:
        """Assert a belief from outside (thread-safe); applied at the start of the next cycle."""
        # The input is queued as the +b it will raise (if the belief is new):
        # one tuple, not a request and then an event.
        if kind is None and isinstance(belief, Belief):  # _ground's answer for a DSL belief, at once
            item = (_Q_ADD, belief.name, belief.args, belief.kind._value_)
        else:
            name, args, bkind = self._ground(belief, kind)
            item = (_Q_ADD, name, args, bkind._value_)
        # _queue_input, inlined: this is every feeder's path.
        if self._observers and getattr(IN_ACTION, "active", False):
            self._from_actions.add(id(item))
        self._inbox.append(item)
        if not self._wake.is_set():
            self._wake.set()

    add_belief = assert_belief

    def retract_belief(self, belief: Any, *, kind: BeliefKind | None = None) -> None:
        """Retract a belief from outside (thread-safe); applied at the start of the next cycle."""
        name, args, bkind = self._ground(belief, kind)
        self._queue_input((_Q_DEL, name, args, bkind._value_))

    def achieve(self, goal: Any) -> None:
        """Ask for a goal from outside (thread-safe); it enters EQ at the next cycle."""
        name, args = _name_args(goal)
        self._queue_input((_Q_ACHIEVE, name, args, None))

    def _queue_input(self, item: tuple) -> None:
        """Queue external input and wake an idle :meth:`run` (R15).

        Input an action sends while it runs is noted as such (observed runs
        only: a trace or a recording is the only reader). Setting an Event
        takes a lock: skipped when it is set already.
        """
        if self._observers and getattr(IN_ACTION, "active", False):
            self._from_actions.add(id(item))  # before it is queued: the engine may take it at once
        self._inbox.append(item)
        if not self._wake.is_set():
            self._wake.set()

    def stop(self) -> None:
        """Make :meth:`run` return after the current cycle (callable from any thread)."""
        self._stopping = True
        self._stop.set()
        self._wake.set()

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

    def step(self) -> None:
        """Run exactly one cycle of Algorithm 1 (R01)."""
        if self._halted:
            return
        self.cycle += 1
        if self._observers:
            self._emit(TraceKind.CYCLE)
        # Each step only when it has something to do. _run_cycles repeats these
        # lines inline (a call per cycle is measurable): keep the two alike.
        if self._inbox:
            self._apply_external_input()
        if self._sensors or self._async_sensors:
            self._poll_sensors()
        if self._eq:
            self._take_event()
        if self._is:
            self._run_intentions()

    def _apply_external_input(self) -> None:
        """R15: queued external input takes effect in arrival order, before sensor polling.

        The wake-up Event is not cleared here but just before an idle wait
        (:meth:`_idle_wait`), the one place where it is read.
        """
        inbox = self._inbox
        while inbox:
            item = inbox.popleft()  # a queued event (assert, retract, achieve) or a sensor's reading
            sign = item[0]
            if sign is _Q_SENSE:  # an AsyncSensor's reading, from its own thread
                self._sensor_result(item[1], item[2], queued=True)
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

    def _poll_sensors(self) -> None:
        """R01 (1): poll every synchronous sensor once, in order; async ones when due (virtual time)."""
        for sensor in self._sensors:
            self._apply_sensor(sensor)
        if self._async_sensors and not self._sensor_threads:
            now = self.clock.now()
            for entry in self._async_sensors:
                sensor, due = entry
                if now >= due:
                    period = max(float(sensor.period), 1e-9)
                    while entry[1] <= now:
                        entry[1] += period
                    self._apply_sensor(sensor)

    def _apply_sensor(self, sensor: Any) -> None:
        try:
            result = sensor.sense()
        except Exception as exc:  # R15: reported, the engine goes on
            self._report(Severity.ERROR, f"sensor {type(sensor).__name__} raised {describe(exc)}", code_span(sensor.sense))
            return
        if result is not None:
            self._sensor_result(sensor, result)

    def _sensor_result(self, sensor: Any, result: Any, queued: bool = False) -> None:
        """Apply a sensor's reading; ``queued``: it came through the input queue (an AsyncSensor's thread)."""
        if self._observers:
            self._emit(TraceKind.SENSOR, sensor=type(sensor).__name__, result=result, queued=queued)
        self._apply_change(result, sensor)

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
        self._report(
            Severity.ERROR,
            f"sensor {type(source).__name__} returned {result!r}; expected None, a belief, +b, -b or a list",
            code_span(source.sense),
        )

    def _take_event(self) -> None:
        """R01 (2): take at most one event; the first applicable plan becomes an intention (R02).

        A reactor's belief is removed silently right after selection (R06).
        """
        eq = self._eq
        while eq:
            item = eq.popleft()
            sign, name, args, bkind = item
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
            # _select, with the candidate cache read inline.
            plans = self._cached_candidates((sign, name, len(args), self.stage))
            if plans is None:
                plans = self._library.candidates(_KIND_OF[sign], name, len(args), self.stage)
            if not plans and not observed and sign is not _Q_ACHIEVE and bkind is not _Q_REACTOR:
                return  # no plan, nothing to report or remove: the commonest event of all (every -b, say)
            goal = (name, args) if sign is _Q_ACHIEVE else None
            chosen = self._choose(plans, name, args, item, goal)
            if sign is _Q_ADD and bkind is _Q_REACTOR:
                if self.kb.remove(name, args) and observed:
                    self._emit(TraceKind.BELIEF_REMOVED, fact=Fact(name, args, BeliefKind.REACTOR), silent=True)
            if chosen is not None:
                self._is.append(chosen)
            elif goal is not None:
                self._report(Severity.WARNING, f"no applicable plan for goal {ir.Atom(name, args)}", None)
            return

    def _run_intentions(self) -> None:
        """R01 (3): run the intention at the head of IS until IS is empty (R07-R14)."""
        stack = self._is
        while stack and self._run_steps(256):
            pass

    def _run_steps(self, budget: int) -> bool:
        """Run up to ``budget`` steps of IS; False when ``halt()`` ended the cycle.

        The loop is cut into short calls because CPython (3.11) specialises
        a function's bytecode on entry: one call that ran a whole million-step
        recursion would run it unspecialised.
        """
        stack = self._is
        observed = self._observers
        while stack and budget:
            budget -= 1
            current = stack[-1]
            plan = current.plan
            pc = current.pc
            if pc >= plan.length:  # R07: an empty body is popped with nothing run
                stack.pop()
                continue
            step = plan.steps[pc]
            current.pc = pc + 1
            if pc + 1 == plan.length:  # R07: popped BEFORE its last step runs
                stack.pop()
            if observed:
                self._emit(TraceKind.STEP, step=step[1], plan=plan.plan, bindings=dict(current.bindings))
            try:
                op = step[0]
                if op == _OP_STATEMENT:  # R13; the commonest steps inline, the others in _run_step
                    current.bindings = step[2](current.bindings)
                elif op == _OP_ACHIEVE:  # R10; _select with the cache read inline
                    args = step[2] if step[3] is None else step[3](current.bindings)
                    plans = self._cached_candidates((_Q_ACHIEVE, step[4], len(args), self.stage))
                    if plans is None:
                        plans = self._library.candidates(_ACHIEVE, step[4], len(args), self.stage)
                    chosen = self._choose(plans, step[4], args, None, (step[4], args))
                    if chosen is None:
                        self._no_plan_for_goal(step, current, args)
                    else:
                        stack.append(chosen)
                elif op == _OP_ADD:  # R04
                    self._assert(step[4], step[2] if step[3] is None else step[3](current.bindings), step[5])
                elif op == _OP_DEL:  # R05, R09
                    args = step[2] if step[3] is None else step[3](current.bindings)
                    if self._retract(step[4], args) and stack:
                        self._cancel_intentions(step[4], args, current)
                else:
                    self._run_step(step, current)
            except Unground as exc:
                msg = (
                    f"argument {exc.position + 1} of {step[1]} is "
                    + ("`_`" if exc.var == "_" else f'the unbound variable "{exc.var}"')
                    + " (body arguments must be ground, R14)"
                )
                self._fail(current, step, msg)
            except PlanFailure as exc:
                self._fail(current, step, str(exc) or "fail() called")
            except Exception as exc:
                self._fail(current, step, f"{step_label(step)} raised {describe(exc)}")
            if self._halted:  # R16: halt() abandons the rest of IS at once
                stack.clear()
                if observed:
                    self._emit(TraceKind.HALT)
                return False
        return True

    def _run_step(self, step: tuple, current: Intention) -> None:
        """The steps :meth:`_run_steps` does not run inline: actions, goal drops, stage changes."""
        op = step[0]
        args = step[2] if step[3] is None else step[3](current.bindings)  # R14
        if op == _OP_ACTION:
            self._run_action(step, args)
        elif op == _OP_DROP:  # R11
            self._drop_goal(step[4], args)
        elif op == _OP_SET_STAGE:  # R08
            self.set_stage(args[0])

    def _run_action(self, step: tuple, args: tuple) -> None:
        action = step[4]
        if step[5] and not self.clock.virtual:
            # AsyncAction: its own copy runs on a worker; the plan goes on at once.
            action = copy.copy(action)
            action._args = args
            action._engine = self
            self._submit_async(action, step)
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

    # ================================================================ KB updates (R04-R06, R08)

    def _assert(self, name: str, args: tuple, kind: BeliefKind, queued: tuple | None = None) -> None:
        """R04: add ``b`` and enqueue ``+b``; a present singleton is replaced with no event.

        ``queued``: the ``+b`` to enqueue, made already (external input is queued as one).
        """
        result = self.kb.add(name, args, kind)
        if result is _ADDED:
            if queued is None:
                queued = (_Q_ADD, name, args, kind._value_)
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
        self._eq.append((_Q_DEL, name, args, kind._value_))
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
            except Exception as exc:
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
        """True when EQ, IS and the external input queue are empty and no async work is pending."""
        return not self._eq and not self._is and not self._inbox and self._async_pending == 0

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
            wall_timeout: stop after this many real seconds.
            stop_when_idle: return IDLE when nothing is left to do and no
                sensor could ever change that.
        """
        if self._stopping:
            self._stopping = False
            self._stop.clear()
        start_cycle = self.cycle
        wall_end = None if wall_timeout is None else time.monotonic() + wall_timeout
        if self._async_sensors:
            self._start_sensor_threads()
        try:
            while True:  # in short calls, for the reason given in _run_steps
                outcome = self._run_cycles(256, start_cycle, max_cycles, until, wall_end, stop_when_idle)
                if outcome is not None:
                    return outcome
        except KeyboardInterrupt:
            return RunResult.INTERRUPTED
        finally:
            if self._sensor_threads or self._executor is not None:
                self._stop_threads()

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
        limited = max_cycles is not None or until is not None or wall_end is not None
        while budget:
            budget -= 1
            if self._halted:
                return RunResult.HALTED
            if self._stopping:
                return RunResult.STOPPED
            if limited:
                if max_cycles is not None and self.cycle - start_cycle >= max_cycles:
                    return RunResult.CYCLE_LIMIT
                if (until is not None and clock.now() >= until) or (wall_end is not None and time.monotonic() >= wall_end):
                    return RunResult.TIME_LIMIT
            # The cycle's start matters only to an idle wait that sleeps out a polling period.
            started = clock.now() if (self._sensors or max_cycles is not None) else 0.0
            # One cycle: step(), inlined (keep the two alike).
            self.cycle += 1
            if self._observers:
                self._emit(TraceKind.CYCLE)
            if self._inbox:
                self._apply_external_input()
            if self._sensors or self._async_sensors:
                self._poll_sensors()
            if self._eq:
                self._take_event()
            if self._is:
                while self._is and self._run_steps(256):
                    pass
            if self._halted:
                return RunResult.HALTED
            if self._eq or self._inbox:
                continue  # R16: while EQ holds events, cycles follow at once
            if stop_when_idle and not (self._sensors or self._async_sensors) and self.idle():
                return RunResult.IDLE
            self._idle_wait(started, until, wall_end, max_cycles is not None, stop_when_idle)
        return None

    def _idle_wait(self, started: float, until: float | None, wall_end: float | None, bounded: bool, stop_when_idle: bool) -> None:
        """Wait without spinning: the rest of the polling period, or until input arrives.

        With a cycle limit (``bounded``) an idle cycle lasts at most one
        polling period, so that the limit is reached even with no input.
        The wake-up Event is cleared here, and what may have set it since the
        last look is looked at again, so that no wake-up is lost.
        """
        wake = self._wake
        if wake.is_set():
            wake.clear()
            if self._inbox or self._halted or self._stopping:
                return
            if stop_when_idle and self._async_pending == 0 and not (self._sensors or self._async_sensors):
                return  # async work ended since run() looked: it returns IDLE now
        clock = self.clock
        timeout: float | None = None
        if self._sensors or bounded:
            timeout = max(0.0, self.poll_period - (clock.now() - started))
        elif self._async_sensors and not self._sensor_threads:
            timeout = max(0.0, min(due for _, due in self._async_sensors) - clock.now())
        if until is not None:
            left = until - clock.now()
            timeout = left if timeout is None else min(timeout, left)
        if clock.virtual:
            if timeout is not None:
                clock.wait(wake, timeout)
                return
            # Nothing timed: only another thread can bring work; wait in real time.
            real = None if wall_end is None else max(0.0, wall_end - time.monotonic())
            wake.wait(real)
            return
        if wall_end is not None:
            left = max(0.0, wall_end - time.monotonic())
            timeout = left if timeout is None else min(timeout, left)
        clock.wait(wake, timeout)


    # ================================================================ reporting

    def _report(self, severity: Severity, message: str, span: ir.Span | None, **extra: Any) -> None:
        diag = Diagnostic(severity, message, span)
        if severity is Severity.ERROR:
            self.failures += 1
        else:
            self.warnings += 1
        if self._observers:
            kind = TraceKind.FAILURE if severity is Severity.ERROR else TraceKind.WARNING
            self._emit(kind, diagnostic=diag, **extra)
        try:
            self.reporter(diag)
        except Exception:  # a broken reporter must not take the engine down
            pass

    def _emit(self, kind: TraceKind, **data: Any) -> None:
        event = TraceEvent(kind, self.cycle, self.clock.now(), data)
        for fn in tuple(self._observers):
            try:
                fn(event)
            except Exception:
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


def _view(item: tuple) -> Event:
    """The public :class:`Event` for a queued event tuple."""
    return Event(_KIND_OF[item[0]], item[1], item[2], _BELIEF_KIND_OF.get(item[3]))


_DECL_TO_BELIEF = {
    ir.DeclKind.BELIEF: BeliefKind.BELIEF,
    ir.DeclKind.SINGLETON: BeliefKind.SINGLETON,
    ir.DeclKind.REACTOR: BeliefKind.REACTOR,
}


def _is_async_sensor(sensor: Any) -> bool:
    from .entities import AsyncSensor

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
