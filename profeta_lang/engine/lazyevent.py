"""An Event whose lock and condition are made only when somebody first waits on it.

A :class:`threading.Event` is a Condition over a Lock, with a deque of
waiters: about 1 KB. An engine holds three (the wake-up of an idle
:meth:`~profeta_lang.engine.Engine.run`, the room in a full input queue, the
stop of its sensor threads), and most engines never wait on any of them: an
agent of a 100,000-agent system that runs until idle only sets and clears
flags. :class:`LazyEvent` is a plain flag until the first :meth:`wait`, then
hands everything to a real Event made with the flag's state.
"""

from __future__ import annotations

import threading

__all__ = ["LazyEvent", "set_from_handler"]

# Guards every change of a LazyEvent that has no real Event yet, and the making
# of one, so that a set() on one thread and the first wait() on another cannot
# lose the wake-up. Held for a few instructions, once per change, only until
# the first wait(); one lock for all instances keeps each instance small.
_MAKING = threading.Lock()


class LazyEvent:
    """:class:`threading.Event`'s ``is_set``, ``set``, ``clear`` and ``wait``, made on demand."""

    __slots__ = ("_event", "flag")

    def __init__(self, flag: bool = False) -> None:
        """An unset flag, or a set one with ``flag`` (for an Event whose first use would set it anyway)."""
        self._event: threading.Event | None = None
        #: The flag; once a real Event is made, it follows that Event, so that a producer
        #: can read it with no call and skip a set() that would change nothing (the engine's
        #: input path reads it once per input: W3, W9). It is made True before the Event is
        #: set and False after it is cleared: however two threads race, it is never left
        #: True over a cleared Event, so a producer that reads True and skips its set()
        #: loses no wake-up. False is always safe (a set() then merely runs).
        self.flag = flag

    def is_set(self) -> bool:
        """Whether the flag is set."""
        event = self._event
        return self.flag if event is None else event.is_set()

    def set(self) -> None:
        """Set the flag, waking every thread that waits."""
        self._change(True)

    def clear(self) -> None:
        """Clear the flag."""
        self._change(False)

    def _change(self, flag: bool) -> None:
        event = self._event
        if event is None:
            with _MAKING:
                event = self._event
                if event is None:
                    self.flag = flag
                    return
        if flag:  # the order of the two writes: see __init__
            self.flag = True
            event.set()
        else:
            event.clear()
            self.flag = False

    def set_from_handler(self) -> bool:
        """Set the flag from a signal handler, never blocking; False when it could not be set now.

        A handler runs on the thread it interrupted, which may hold this
        Event's lock at that moment (inside ``wait``, re-taking it after a
        timeout): a plain :meth:`set` would wait for it forever. So the lock
        is only tried; whoever holds it is either setting the flag too or is
        the interrupted thread itself, which looks at its stop flag next
        (the engine waits in short slices while a handler may stop it).
        """
        event = self._event
        if event is None:
            if not _MAKING.acquire(blocking=False):
                return False
            try:
                event = self._event
                if event is None:
                    self.flag = True
                    return True
            finally:
                _MAKING.release()
        self.flag = True  # first, as set() does (see __init__)
        if _try_set(event):
            return True
        self.flag = False  # not set after all (the stopping engine looks at its stop flag meanwhile)
        return False

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the flag is set or ``timeout`` seconds pass; the flag's state at the end."""
        event = self._event
        if event is None:
            with _MAKING:
                event = self._event
                if event is None:
                    event = threading.Event()
                    if self.flag:
                        event.set()
                    self._event = event
        return event.wait(timeout)

    def __repr__(self) -> str:
        return f"<LazyEvent {'set' if self.is_set() else 'unset'}>"


def set_from_handler(event: "threading.Event | LazyEvent") -> bool:
    """Set ``event`` from a signal handler without ever blocking; False when its lock is taken now.

    See :meth:`LazyEvent.set_from_handler`: the interrupted thread may hold
    the lock, and a handler that waited for it would wait for itself.
    """
    if isinstance(event, LazyEvent):
        return event.set_from_handler()
    return _try_set(event)


def _try_set(event: threading.Event) -> bool:
    """A real Event set without blocking, as :func:`set_from_handler` says; False when its lock is taken."""
    lock = getattr(getattr(event, "_cond", None), "_lock", None)  # CPython's Event: a Condition over a Lock
    if lock is None or not lock.acquire(blocking=False):
        return False
    lock.release()
    event.set()  # the lock was free a moment ago, and this thread holds nothing of it
    return True
