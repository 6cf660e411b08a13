"""Loading a program into an engine: its rules, plans, sensors, start-up beliefs and goals, and observers."""

from __future__ import annotations

from typing import Any, Callable

from ..core import ir
from ..core.entities import AsyncSensor
from ..core.ir import BeliefKind
from ..core.trace import TraceEvent
from .plans import belief_kinds, shared_library
from .rules import check_rule
from .shared import DEFAULT_KINDS, NO_PLANS, SharedKinds
from .workers import MIN_PERIOD

__all__ = ["Loading"]

_DECL_TO_BELIEF = {
    ir.DeclKind.BELIEF: BeliefKind.BELIEF,
    ir.DeclKind.SINGLETON: BeliefKind.SINGLETON,
    ir.DeclKind.REACTOR: BeliefKind.REACTOR,
}


class Loading:
    """Set-up of :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def load(self, program: ir.Program) -> None:
        """Add a whole program: its plans, sensors, beliefs and goals (in order), and its rules."""
        for decl in program.declarations:
            kind = _DECL_TO_BELIEF.get(decl.kind)
            if kind is not None:
                self._own_kinds()[decl.name] = kind
        plans = program.plans
        if self._library is NO_PLANS:
            # Agents of one program share one plan library (W2: thousands of
            # engines); add_plan copies it before the engine's first plan of its own.
            shared = shared_library(plans)
            if shared is not None:
                # The kinds its plans give, where the engine has none yet (add_plan's setdefault, at once).
                kinds = self._kinds
                if kinds is DEFAULT_KINDS:  # as every engine of the program (W2): one table for them all
                    if shared.engine_kinds is None:
                        shared.engine_kinds = SharedKinds({**shared.kinds, **kinds})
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
        if program.rules:  # most programs have none (R27); W2 loads one program into 100,000 engines
            for rule in program.rules:
                self.add_rule(rule)
        if program.options:  # most programs have none (an update with nothing still costs a call)
            self.program_options.update(program.options)
            if "ask_timeout" in program.options:  # R35 (the compiler checked the value)
                self.ask_timeout = program.options["ask_timeout"] or None
            if "stop_time_limit" in program.options:  # R37 (the compiler checked the value)
                self.stop_time_limit = program.options["stop_time_limit"] or None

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

    def add_rule(self, rule: ir.Rule) -> None:
        """Add a rule (R27): a query of its head's name in a context then finds its solutions too, after the beliefs of that name and the rules added before.

        Raises :class:`~profeta_lang.core.errors.SemanticError` for a rule
        that could give a query no value: a constant in its head, or a head
        variable its body never binds.
        """
        check_rule(rule)
        self.kb.add_rule(rule)

    @property
    def rules(self) -> list[ir.Rule]:
        """Every rule, name by name (each name's in the order added)."""
        return self.kb.rules()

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
            clock = self.clock
            self._own_list("_async_sensors").append([sensor, clock.plus(clock.now(), max(float(sensor.period), MIN_PERIOD))])
        else:
            self._own_list("_sensors").append(sensor)
        if self._started and not self._running_hooks:  # added to a started engine: started now (R20)
            self._start_hooks([sensor])
        self._wake.set()  # it has work now (an idle agent of a System is stepped again: agents/dozing.py)

    @property
    def sensors(self) -> tuple:
        """Every sensor, synchronous first."""
        return tuple(self._sensors) + tuple(s for s, _ in self._async_sensors)

    def add_observer(self, fn: Callable[[TraceEvent], None]) -> None:
        """Call ``fn`` with every :class:`~profeta_lang.core.trace.TraceEvent`."""
        # A new tuple each time, never changed in place: _emit walks the one it finds without a copy,
        # and an observer that adds or removes one meanwhile changes the next event's, not this one's.
        self._observers = (*self._observers, fn)
        self._wake.set()  # its cycles are seen now (an idle agent of a System is stepped again: agents/dozing.py)

    def remove_observer(self, fn: Callable[[TraceEvent], None]) -> None:
        """Stop calling ``fn`` (ValueError when it was not observing)."""
        observers = list(self._observers)
        observers.remove(fn)
        self._observers = tuple(observers)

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


def _is_async_sensor(sensor: Any) -> bool:

    return isinstance(sensor, AsyncSensor)
