"""The hand-written floor: W3's work as the leanest loop of R01's shape, outside the engine.

A reference row, not a competitor: what a cycle costs when nothing is
general. Each event goes through the shape R01 gives a cycle (an input queue
applied to a belief base, which queues the event; one event taken; the first
plan of its trigger chosen; its body run to the end), with every piece as
cheap as Python allows: a deque, a dict of sets, a dict from trigger to plan
functions, no sensors, no observers, no diagnostics. The engine's distance to
it is what specialising the event path could still win (issue: speed, round
three).
"""

from __future__ import annotations

from collections import deque

from .common import clocked


def _machine() -> tuple:
    beliefs: dict[tuple, set] = {}
    events: deque = deque()
    inputs: deque = deque()

    def add(name: str, args: tuple) -> None:
        held = beliefs.setdefault((name, len(args)), set())
        if args not in held:
            held.add(args)
            events.append(("+", name, args))

    def remove(name: str, args: tuple) -> None:
        held = beliefs.get((name, len(args)))
        if held is not None and args in held:
            held.discard(args)
            events.append(("-", name, args))

    def plan_e(args: tuple) -> None:  # +e(N) >> [-e(N)]
        remove("e", args)

    plans = {("+", "e", 1): plan_e}

    def cycle() -> bool:
        """One cycle: inputs applied, at most one event, its plan's body run; False when there was nothing."""
        while inputs:
            add(*inputs.popleft())
        if not events:
            return False
        sign, name, args = events.popleft()
        plan = plans.get((sign, name, len(args)))
        if plan is not None:
            plan(args)
        return True

    return beliefs, inputs, cycle


def ours(n: int, queued: int) -> dict:
    """W3 on the floor: ``n`` events fed one at a time (``queued`` = 0) or all first (1)."""
    beliefs, inputs, cycle = _machine()

    def one_at_a_time() -> None:
        for i in range(n):
            inputs.append(("e", (i,)))
            while cycle():
                pass

    def all_first() -> None:
        for i in range(n):
            inputs.append(("e", (i,)))
        while cycle():
            pass

    seconds, _ = clocked(all_first if queued else one_at_a_time)
    if any(beliefs.values()):
        raise AssertionError("the floor left beliefs")
    return {"seconds": seconds, "events_per_s": n / seconds}
