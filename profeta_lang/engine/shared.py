"""What many engines share until one needs its own: empty tables, a set Event, the default belief kinds.

An engine starts with these shared, read-only values instead of making its
own (W2 builds 100,000 engines; each object per engine costs memory and the
cyclic GC's time), and replaces one with its own at its first change.
"""

from __future__ import annotations

from ..core.ir import BeliefKind
from .lazyevent import LazyEvent
from .plans import no_plans

__all__ = ["SET_EVENT", "NO_IDS", "NO_FAULTS", "NO_PLANS", "SharedKinds", "DEFAULT_KINDS"]

NO_IDS: frozenset = frozenset()  # what an engine's id sets hold until their first id

NO_PLANS = no_plans()  # an engine's library until its first plan (shared: copied on write)

# The wake-up, the room and the sensor threads' stop of an engine while nobody waits
# on them: one shared Event, set, that nothing clears or waits on (see Engine.__init__).
SET_EVENT = LazyEvent(True)

NO_FAULTS: dict = {}  # an engine's failing sensors until the first (shared: only read)


class SharedKinds(dict):
    """A belief-kinds table that many engines hold: only read; an engine copies it before its first change."""

    __slots__ = ()


# The kinds every engine starts with; shared until the engine changes its own (_own_kinds).
DEFAULT_KINDS = SharedKinds({"start": BeliefKind.REACTOR, "action_failed": BeliefKind.REACTOR,
                             "ask_failed": BeliefKind.REACTOR, "stopping": BeliefKind.REACTOR})
