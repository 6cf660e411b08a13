"""Taking an event and choosing its plan (R01 step 2, R02, R03, R06): the first applicable plan becomes an intention."""

from __future__ import annotations

from typing import Any

from ..core import ir
from ..core.errors import Severity
from ..core.ir import BeliefKind, TriggerKind
from ..core.kb import Fact
from ..core.terms import freeze_args
from ..core.trace import TraceKind
from .plans import CompiledPlan
from .queues import KIND_OF, Q_ACHIEVE, Q_ADD, Q_REACTOR, Intention, event_view

__all__ = ["Selection"]

_SOURCE_KEY = ("source", 1)  # the KB's bucket of source(Sender), R23 (see Engine._take_event)
_BELIEF = BeliefKind.BELIEF


class Selection:
    """R01 (2), R02, R03 and R06 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def _take_event(self) -> None:
        """R01 (2): take at most one event; the first applicable plan becomes an intention (R02).

        A reactor's belief is removed silently right after selection (R06).
        """
        eq = self._eq
        while eq:
            sign, name, args, bkind, sender = item = eq.popleft()  # sender: see Q_ADD (R23)
            if sign is Q_ADD:
                waiting = self._pending_add[name]
                try:  # the key is freeze_args(args), as in _assert
                    key = args
                    other = waiting.pop(key, None)
                except TypeError:
                    key = freeze_args(args)
                    other = waiting.pop(key, None)
                if other is not item and (other is None or not _unregister(waiting, key, other, item)):
                    continue  # cancelled by a -b before it was taken (R05)
            if self._awaited_events is not None:  # R24: intentions waiting for this event go on (after this cycle's)
                self._wake_waiters(sign, name, args)
            observed = self._observers
            if observed:
                self._emit(TraceKind.EVENT, event=event_view(item))
            elif name not in self._library.triggers[sign] and sign is not Q_ACHIEVE and bkind is not Q_REACTOR:
                return  # no plan in any stage, nothing to report or remove: the commonest event of all (every -b, say)
            # _select, with the candidate cache read inline.
            plans = self._cached_candidates((sign, name, len(args), self.stage))
            if plans is None:
                plans = self._library.candidates(KIND_OF[sign], name, len(args), self.stage)
            if not plans and not observed and sign is not Q_ACHIEVE and bkind is not Q_REACTOR:
                return  # no plan of this arity in this stage, nothing to report or remove
            goal = (name, args) if sign is Q_ACHIEVE else None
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
            if sign is Q_ADD and bkind is Q_REACTOR:  # _reactor_taken, written out: every signal a peer sends (W9)
                if self.kb.discard(name, args) is not None and observed:
                    self._emit(TraceKind.BELIEF_REMOVED, fact=Fact(name, args, BeliefKind.REACTOR), silent=True)
            if chosen is not None:
                self._is.append(chosen)
            elif goal is not None:
                self._goal_unhandled(name, args)
            return

    def _reactor_taken(self, name: str, args: tuple, observed: tuple = ()) -> None:
        """R06: a reactor's belief is removed silently once its event is taken (and its plan chosen); the event path's.

        ``observed``: the observers when the event was taken (the trace says so only if there were some then).
        """
        if self.kb.discard(name, args) is not None and observed:
            self._emit(TraceKind.BELIEF_REMOVED, fact=Fact(name, args, BeliefKind.REACTOR), silent=True)

    def _goal_unhandled(self, name: str, args: tuple) -> None:
        """R10: a goal taken from EQ that no plan applies to is reported."""
        self._report(Severity.WARNING, f"no applicable plan for goal {ir.Atom(name, args)}", None)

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
        return event_view(trigger) if trigger is not None else ir.Atom(name, args)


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
