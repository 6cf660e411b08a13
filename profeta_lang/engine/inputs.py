"""External input (R15): beliefs asserted and retracted and goals asked from outside, queued and applied in order."""

from __future__ import annotations

import threading
from typing import Any

from ..core import ir
from ..core.entities import Belief, Goal
from ..core.errors import Severity
from ..core.faults import describe
from ..core.ir import BeliefKind
from ..core.trace import TraceKind
from .lazyevent import LazyEvent
from .backlog import MESSAGE_ROOM, held_count, hold_or_apply, release
from .queues import BELIEF_KIND_OF, Q_ACHIEVE, Q_ADD, Q_DEL, Q_FAULT, Q_HELD, Q_MSG, Q_NOTE, Q_SENSE, Q_WAKE
from .shared import SET_EVENT
from .workers import IN_ACTION

__all__ = ["Inputs"]

_INPUT_OPS = {Q_ADD: "add", Q_DEL: "del", Q_ACHIEVE: "achieve"}  # as the trace names external input


class Inputs:
    """R15 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def assert_belief(self, belief: Any, *, kind: BeliefKind | None = None) -> None:
        """Assert a belief from outside (thread-safe); applied at the start of the next cycle."""
        # The input is queued as the +b it will raise (if the belief is new):
        # one tuple, not a request and then an event.
        if kind is None and isinstance(belief, Belief):  # _ground's answer for a DSL belief, at once
            item = (Q_ADD, belief.name, belief.args, belief.kind._value_, None)
        else:
            name, args, bkind = self._ground(belief, kind)
            item = (Q_ADD, name, args, bkind._value_, None)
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
        self._queue_input((Q_DEL, name, args, bkind._value_, None))

    def achieve(self, goal: Any) -> None:
        """Ask for a goal from outside (thread-safe); it enters EQ at the next cycle."""
        if isinstance(goal, Goal):  # _name_args's answer for a DSL goal, at once (W2: one per agent)
            self._queue_input((Q_ACHIEVE, goal.name, goal.args, None, None))
        else:
            name, args = _name_args(goal)
            self._queue_input((Q_ACHIEVE, name, args, None, None))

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

    def _note_from_action(self, item: tuple) -> None:
        ids = self._from_actions
        if type(ids) is frozenset:  # the shared empty one, until the first
            ids = self._from_actions = set()
        ids.add(id(item))

    def warn(self, text: str) -> None:
        """Say the warning ``text`` now, through the reporter and the trace (from the engine's own thread)."""
        self._report(Severity.WARNING, text, None)

    def warn_later(self, text: str) -> None:
        """Say the warning ``text`` at the start of the next cycle, from the engine's thread (thread-safe).

        For code on other threads, such as a transport's callbacks that drop bad
        traffic: the warning goes through the reporter and the trace as the
        engine's own do. It never waits for room (a full queue takes it anyway:
        a warning must not block the thread that drops a flood).
        """
        self._inbox.append((Q_NOTE, text, None, None, None))
        if not self._wake.flag:
            self._wake.set()

    def input_full(self) -> bool:
        """Whether the input queue is at its limit (``input_limit``, the messages held back included, R38):
        a producer that must not wait drops instead."""
        return self.input_limit is not None and len(self._inbox) + held_count(self) >= self.input_limit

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
            and len(self._inbox) + held_count(self) >= limit
            and self._runner is not None
            and self._runner != me
            and not self._stopping
            and not self._halted
        ):
            room = self._room
            if room is SET_EVENT:  # the shared one, which nobody clears: the engine's own from now on
                room = self._room = LazyEvent()
            room.clear()
            self._room_wanted = True
            self._wake.set()
            room.wait(0.05)  # bounded: a wake-up lost to a race costs 50 ms, not a hang

    def _ground(self, belief: Any, kind: BeliefKind | None) -> tuple[str, tuple, BeliefKind]:
        name, args = _name_args(belief)
        if kind is None:
            kind = getattr(belief, "kind", None)
            if not isinstance(kind, BeliefKind):
                kind = self._kinds.get(name, BeliefKind.BELIEF)
        return name, args, kind

    def _apply_external_input(self, left: int | None = None) -> None:
        """R15: queued external input takes effect in arrival order, before sensor polling.

        What is queued while this runs waits for the next cycle (so that busy
        producers cannot keep a cycle from ending). The wake-up Event is not
        cleared here but just before an idle wait (:meth:`_idle_wait`), the
        one place where it is read. ``left``: how many of the queued items
        are this cycle's, when an event path (codegen.evpath) applied the first ones.
        """
        inbox = self._inbox
        if left is None:
            left = len(inbox)
        while left:
            left -= 1
            item = inbox.popleft()  # a queued event (assert, retract, achieve) or a sensor's reading
            sign = item[0]
            if sign is Q_ADD and not self._observers and not self._from_actions:  # the commonest input (W3)
                self._assert(item[1], item[2], BELIEF_KIND_OF[item[3]], item)
                continue
            if sign is Q_SENSE:  # an AsyncSensor's reading, from its own thread
                self._sensor_result(item[1], item[2], queued=True)
                continue
            if sign is Q_MSG:  # a message from a peer (R23), held back while EQ is full (R38)
                if self._backlog is None and len(self._eq) < MESSAGE_ROOM:
                    self._apply_message(item[1])
                else:
                    hold_or_apply(self, item[1])
                continue
            if sign is Q_HELD:  # messages held back (R38): their turn, while EQ has room
                release(self)
                continue
            if sign is Q_WAKE:  # an awaited AsyncAction ended (R25): the engine's own doing, never recorded
                if self._from_actions:
                    self._from_actions.discard(id(item))
                self._action_ended(item[1], item[2])
                continue
            if sign is Q_NOTE:  # another thread's warning (warn_later)
                self._report(Severity.WARNING, item[1], None)
                continue
            if sign is Q_FAULT:  # an AsyncSensor thread's failure, or its recovery (R22)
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
                self._emit(TraceKind.INPUT, op=_INPUT_OPS[sign], atom=ir.Atom(item[1], item[2]), belief_kind=BELIEF_KIND_OF.get(item[3]), **source)
            if sign is Q_ADD:
                self._assert(item[1], item[2], BELIEF_KIND_OF[item[3]], item)
            elif sign is Q_DEL:
                self._retract(item[1], item[2])
            else:  # a goal, as asked
                self._eq.append(item)
        if self._room_wanted:  # a producer waits for room (see _wait_for_room)
            self._room_wanted = False
            self._room.set()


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
