"""Changing the KB (R04, R05, R08): assert with its +b event, retract with its -b (or the +b cancelled), a new stage."""

from __future__ import annotations

from typing import Any

from ..core.ir import BeliefKind
from ..core.kb import AddResult, Fact
from ..core.terms import freeze_args
from ..core.trace import TraceKind
from .queues import Q_ADD, Q_DEL, event_view

__all__ = ["Beliefs"]

_START = "start"
_ADDED, _REPLACED = AddResult.ADDED, AddResult.REPLACED


class Beliefs:
    """R04, R05 and R08 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def _assert(self, name: str, args: tuple, kind: BeliefKind, queued: tuple | None = None) -> None:
        """R04: add ``b`` and enqueue ``+b``; a present singleton is replaced with no event.

        ``queued``: the ``+b`` to enqueue, made already (external input is queued as one).
        """
        result = self.kb.add(name, args, kind)
        if result is _ADDED:
            if queued is None:
                queued = (Q_ADD, name, args, kind._value_, None)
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
                    self._emit(TraceKind.EVENT_CANCELLED, event=event_view(pending))
                return True
        self._eq.append((Q_DEL, name, args, kind._value_, None))
        return True

    def set_stage(self, stage: Any) -> None:
        """R08: enter ``stage`` and assert the reactor ``start()``."""
        old, self.stage = self.stage, stage
        if self._observers:
            self._emit(TraceKind.STAGE, old=old, new=stage)
        self._assert(_START, (), BeliefKind.REACTOR)
