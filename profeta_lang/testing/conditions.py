"""Conditions over a run's trace, for ``run.eventually(...)``, ``run.never(...)`` and ``run.first(...)``.

A condition finds the first moment in a time window at which it is true:

* things that *happen*: :func:`action` called, :func:`plan` chosen,
  :func:`failure` reported, :func:`halted`;
* things that *hold*: :func:`belief` in the KB, :func:`stage` current, or
  :func:`state` (any predicate of the beliefs and the stage).

Patterns use the language's syntax (``'drive_to("dock")'``, ``'battery("L")'``,
``_`` for anything); a ``where`` function tests the bindings
(``belief('battery("L")', where=lambda L: L < 20)``).
"""

from __future__ import annotations

import inspect
from typing import Any, Callable

from ..core.kb import KnowledgeBase
from ..core.terms import match_args
from .record import Beliefs, TraceLog, apply_change, plan_matches
from .script import parse_pattern

__all__ = ["Condition", "action", "plan", "failure", "halted", "belief", "stage", "state"]

_EPS = 1e-9


class Condition:
    """Base of conditions: :meth:`first` is the first ``(time, what)`` in ``[start, end]``, or None."""

    description = "condition"

    def first(self, log: TraceLog, start: float, end: float | None) -> tuple[float, str] | None:
        raise NotImplementedError

    def __str__(self) -> str:
        return self.description


def _in(t: float, start: float, end: float | None) -> bool:
    return t + _EPS >= start and (end is None or t <= end + _EPS)


def _where_ok(where: Callable[..., bool] | None, bindings: dict) -> bool:
    if where is None:
        return True
    names = list(inspect.signature(where).parameters)
    try:
        return bool(where(**{n: bindings[n] for n in names}))
    except KeyError as exc:
        raise ValueError(f"where= names {exc.args[0]}, which the pattern does not bind") from None


class _Happens(Condition):
    def __init__(self, description: str, records: Callable[[TraceLog], list], test: Callable[[Any], bool]):
        self.description = description
        self._records = records
        self._test = test

    def first(self, log: TraceLog, start: float, end: float | None) -> tuple[float, str] | None:
        for rec in self._records(log):
            if _in(rec.time, start, end) and self._test(rec):
                return rec.time, str(rec)
        return None


def action(pattern: str, *, where: Callable[..., bool] | None = None) -> Condition:
    """An action call matching ``pattern`` (``'dock()'``, ``'drive_to("R")'``, ``'vacuum(_)'``)."""
    name, args = parse_pattern(pattern)

    def test(call: Any) -> bool:
        if call.name != name:
            return False
        b = match_args(args, call.args, {})
        return b is not None and _where_ok(where, b)

    return _Happens(f"action {pattern}", lambda log: log.actions, test)


def plan(selector: str) -> Condition:
    """A plan chosen: ``selector`` is its ``file:line`` (``"cleaner.pfa:30"``), its head or its trigger."""
    return _Happens(f"plan {selector}", lambda log: log.plans, lambda p: plan_matches(p, selector))


def failure(goal: str | None = None) -> Condition:
    """A failure reported (of a goal matching ``goal``, when given: ``'clean("office")'``)."""
    if goal is None:
        return _Happens("a failure", lambda log: log.failures, lambda f: True)
    name, args = parse_pattern(goal)

    def test(f: Any) -> bool:
        if f.goal is None:
            return False
        gname, gargs = parse_pattern(f.goal)
        return gname == name and match_args(args, gargs, {}) is not None

    return _Happens(f"goal {goal} failing", lambda log: log.failures, test)


class _Halted(Condition):
    description = "halt()"

    def first(self, log: TraceLog, start: float, end: float | None) -> tuple[float, str] | None:
        t = log.halted_at
        return (t, "halt()") if t is not None and _in(t, start, end) else None


def halted() -> Condition:
    """``halt()`` ran."""
    return _Halted()


class _Holds(Condition):
    """True at a moment of the KB/stage timeline: checked at the window's start and after each change."""

    def __init__(self, description: str, test: Callable[[Beliefs, str | None], str | None]):
        self.description = description
        self._test = test  # (beliefs, stage) -> what made it true, or None

    def first(self, log: TraceLog, start: float, end: float | None) -> tuple[float, str] | None:
        kb = KnowledgeBase()
        stages = list(log.stages)
        current: str | None = None
        points = sorted({t for t, _, _ in log.changes} | {s.time for s in stages})
        changes = log.changes
        i = j = 0

        def advance(to: float) -> None:
            nonlocal i, j, current
            while i < len(changes) and changes[i][0] <= to + _EPS:
                apply_change(kb, changes[i][1], changes[i][2])
                i += 1
            while j < len(stages) and stages[j].time <= to + _EPS:
                current = stages[j].new
                j += 1

        advance(start)
        what = self._test(Beliefs(list(kb), start), current)
        if what is not None:
            return start, what
        for t in points:
            if t <= start + _EPS:
                continue
            if end is not None and t > end + _EPS:
                break
            advance(t)
            what = self._test(Beliefs(list(kb), t), current)
            if what is not None:
                return t, what
        return None


def belief(pattern: str, *, where: Callable[..., bool] | None = None) -> Condition:
    """A belief matching ``pattern`` is in the KB (and ``where(bindings)`` holds)."""
    name, args = parse_pattern(pattern)

    def test(beliefs: Beliefs, _stage: str | None) -> str | None:
        for f in beliefs.facts:
            if f.name == name:
                b = match_args(args, f.args, {})
                if b is not None and _where_ok(where, b):
                    return f"{f} believed"
        return None

    return _Holds(f"belief {pattern}", test)


def stage(name: str) -> Condition:
    """The current stage is ``name``."""
    return _Holds(f"stage {name}", lambda _b, s: f"in stage {s}" if s == name else None)


def state(predicate: Callable[[Beliefs, str | None], bool], description: str = "state") -> Condition:
    """``predicate(beliefs, stage)`` is true (checked whenever the KB or the stage changed)."""
    return _Holds(description, lambda b, s: description if predicate(b, s) else None)
