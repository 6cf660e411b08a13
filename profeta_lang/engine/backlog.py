"""Messages held back while the event queue is full (R38): a flood waits in bounded room, per sender.

A cycle takes one event (R01), but it applies all the input queued before
it (R15). A peer's message that raises an event used to enter EQ at once,
so a flood of a million messages made an event queue of a million, and the
agent's own timer and sensor events waited behind all of them (issue 30:
a 0.1 s heartbeat first fired after 9.6 s, 282 MB). Now a message is
applied only while EQ holds fewer than :data:`MESSAGE_ROOM` events; past
that, it is held here, in its sender's queue, with every later message of
the same sender (its order is kept), and the cycle goes on with the rest of
its input. At the start of each later input step the held messages are
applied, one sender after another in turn, while there is room. So the
agent's own events wait behind at most :data:`MESSAGE_ROOM` of its peers',
a peer that sends one message is not kept behind another's flood, and the
messages held count against the input queue's limit (``input_limit``,
R15): a producer on another thread waits, a transport that must not wait
(Zenoh) drops, with its warning naming the sender.

Held messages are said, per sender, in warnings: the first at once, then
one summing up at most every :data:`SAY_EVERY` seconds of the engine's
clock (a virtual clock keeps them deterministic).

The backlog is made at the first message held (most engines never hold
one); while it holds any, a marker (:data:`~.queues.Q_HELD`) waits in the
input queue, so that the next cycle has input to apply and the engine is
not idle.
"""

from __future__ import annotations

from collections import deque
from typing import Any

from ..core.errors import Severity
from .queues import Q_HELD

__all__ = ["MESSAGE_ROOM", "SAY_EVERY", "Backlog", "hold_or_apply", "release", "held_count"]

#: How many events may wait in EQ before a peer's message is held back.
MESSAGE_ROOM = 1_000
#: Seconds (of the engine's clock) between two warnings about the same sender's held messages.
SAY_EVERY = 5.0
#: Senders whose warnings are tracked at once (the least recent is forgotten first).
MAX_SAID = 10_000

_MARK = (Q_HELD, None, None, None, None)


class Backlog:
    """One engine's held messages: its senders' queues in turn, how many, and what was said of them."""

    __slots__ = ("held", "count", "marked", "said")

    def __init__(self) -> None:
        self.held: dict[str, deque] = {}  # sender -> its messages held, oldest first (dict order: whose turn)
        self.count = 0
        self.marked = False  # the marker waits in the input queue
        self.said: dict[str, list] = {}  # sender -> [held since the last warning, the time of that warning]


def held_count(engine: Any) -> int:
    """How many messages ``engine`` holds back (they count against its input queue's limit)."""
    backlog = engine._backlog
    return backlog.count if backlog is not None else 0


def hold_or_apply(engine: Any, msg: Any) -> None:
    """A message off the input queue: applied when EQ has room and its sender has nothing held, else held."""
    backlog = engine._backlog
    sender = msg.sender
    if len(engine._eq) < MESSAGE_ROOM and (backlog is None or sender not in backlog.held):
        engine._apply_message(msg)
        return
    if backlog is None:
        backlog = engine._backlog = Backlog()
    queue = backlog.held.get(sender)
    if queue is None:
        queue = backlog.held[sender] = deque()
    queue.append(msg)
    backlog.count += 1
    if not backlog.marked:
        backlog.marked = True
        engine._inbox.append(_MARK)
    _note(engine, backlog, sender)


def release(engine: Any) -> None:
    """The marker came round: apply held messages, a sender at a time in turn, while EQ has room."""
    backlog = engine._backlog
    backlog.marked = False
    held = backlog.held
    eq = engine._eq
    while held and len(eq) < MESSAGE_ROOM:
        sender = next(iter(held))
        queue = held.pop(sender)
        msg = queue.popleft()
        backlog.count -= 1
        if queue:
            held[sender] = queue  # to the back of the turn
        engine._apply_message(msg)
        if engine._halted:
            break
    if held:
        backlog.marked = True
        engine._inbox.append(_MARK)


def _note(engine: Any, backlog: Backlog, sender: str) -> None:
    """Count a message held from ``sender``; say so at the first, then sum up every SAY_EVERY seconds."""
    now = engine.clock.now()
    said = backlog.said.get(sender)
    if said is None:
        if len(backlog.said) >= MAX_SAID:
            del backlog.said[next(iter(backlog.said))]
        backlog.said[sender] = [0, now]
        _say(engine, f"holding back messages from {sender}: {len(engine._eq):,} events wait already (a cycle "
                     "takes one); they are taken in the order sent as the agent catches up, after its own events")
        return
    said[0] += 1
    if now - said[1] >= SAY_EVERY:
        count, since = said[0], said[1]
        said[0], said[1] = 0, now
        _say(engine, f"held back {count:,} more message{'s' if count != 1 else ''} from {sender} in "
                     f"{now - since:.1f} s ({backlog.count:,} held now): the agent takes them slower than they come")


def _say(engine: Any, text: str) -> None:
    engine._report(Severity.WARNING, text, None)
