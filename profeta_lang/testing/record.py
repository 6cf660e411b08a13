"""What happened in a run, read from the engine's trace: the records a test asserts on.

:class:`TraceLog` is an engine observer (``engine.add_observer``) that keeps
what tests ask about, as plain records with their virtual time and cycle:

* :class:`ActionCall` -- an action a plan called, with its argument values;
* :class:`PlanChoice` -- a plan chosen (its ``file:line``, head, bindings);
* :class:`StageChange` -- a stage entered;
* :class:`Failure` -- a failure reported (the goal that failed, if any);
* belief changes, from which :meth:`TraceLog.kb_at` rebuilds the KB at any time.

It keeps nothing else (not every step and sensor reading), so a long
simulation stays cheap to observe; with ``text=True`` it also keeps the
readable trace (``profeta run --trace``) for golden files.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from typing import Any, Iterator

from ..core import ir
from ..core.kb import Fact, KnowledgeBase
from ..core.terms import Var, format_term, match_args
from ..core.trace import TraceEvent, TraceKind
from ..views.trace import TextTrace, plan_text
from .script import parse_pattern

__all__ = ["ActionCall", "PlanChoice", "StageChange", "Failure", "Beliefs", "TraceLog", "plan_matches"]

_FILE_LINE = re.compile(r".+:\d+\Z")


def _args_text(args: tuple) -> str:
    return ", ".join(format_term(a) for a in args)


@dataclass(frozen=True)
class ActionCall:
    """An action called by a plan step: ``name(args)`` at ``time`` (before it ran), from ``at`` (``file:line``)."""

    name: str
    args: tuple
    time: float
    cycle: int
    at: str | None
    plan: str

    def __str__(self) -> str:
        return f"{self.name}({_args_text(self.args)})"


@dataclass(frozen=True)
class PlanChoice:
    """A plan chosen for ``event`` at ``time``: its head ``plan`` (trigger / context), ``at`` (``file:line``)."""

    plan: str
    at: str | None
    stage: str | None
    event: str
    bindings: dict[str, Any]
    time: float
    cycle: int

    def __str__(self) -> str:
        return f"{self.plan}  [{self.at or '?'}]"


def plan_matches(choice: PlanChoice, selector: str) -> bool:
    """Whether ``choice`` is the plan ``selector`` names: ``file:line`` (a path suffix will do), head or trigger."""
    if _FILE_LINE.match(selector) and choice.at:
        return choice.at == selector or choice.at.replace("\\", "/").endswith("/" + selector)
    return selector == choice.plan or selector == choice.plan.split(" / ", 1)[0]


@dataclass(frozen=True)
class StageChange:
    """The stage changed from ``old`` to ``new`` at ``time``."""

    old: str | None
    new: str | None
    time: float
    cycle: int


@dataclass(frozen=True)
class Failure:
    """A failure reported at ``time``: ``message``, where (``at``), and the goal that failed (or None)."""

    message: str
    at: str | None
    goal: str | None
    time: float
    cycle: int

    def __str__(self) -> str:
        return f"{self.at or '?'}: {self.message}"


class Beliefs:
    """The beliefs at one moment: ``"b(1)" in beliefs``, ``beliefs.query('b("X")')``, ``list(beliefs)``.

    Patterns are written in the language's syntax; ``"X"`` and ``_`` are variables.
    """

    def __init__(self, facts: list[Fact], time: float | None = None):
        self.facts = facts
        self.time = time

    def query(self, pattern: str) -> list[dict[str, Any]]:
        """The bindings of every belief matching ``pattern``, oldest first (``{}`` for a ground match)."""
        name, args = parse_pattern(pattern, what="pattern")
        out = []
        for f in self.facts:
            if f.name == name:
                b = match_args(args, f.args, {})
                if b is not None:
                    out.append(b)
        return out

    def value(self, pattern: str, var: str | None = None) -> Any:
        """The value of ``var`` (default: the only variable) in the first belief matching ``pattern``; None if none."""
        found = self.query(pattern)
        if not found:
            return None
        if var is None:
            _, args = parse_pattern(pattern)
            names = [a.name for a in args if type(a) is Var and a.name != "_"]
            if len(names) != 1:
                raise ValueError(f"say which variable of {pattern} to read: value(pattern, 'X')")
            var = names[0]
        return found[0][var]

    def __contains__(self, pattern: str) -> bool:
        return bool(self.query(pattern))

    def __iter__(self) -> Iterator[str]:
        return iter(str(f) for f in self.facts)

    def __len__(self) -> int:
        return len(self.facts)

    def __repr__(self) -> str:
        at = f" at t={self.time:g}" if self.time is not None else ""
        return f"<beliefs{at}: {', '.join(map(str, self.facts)) or 'none'}>"


def _shown_file(file: str, cwd: str, cache: dict[str, str]) -> str:
    """``file`` relative to ``cwd`` when it is below it (as pytest shows paths), else as it is."""
    shown = cache.get(file)
    if shown is None:
        shown = file
        if os.path.isabs(file):
            rel = os.path.relpath(file, cwd)
            if not rel.startswith(".."):
                shown = rel
        cache[file] = shown
    return shown


def _step_args(step: ir.ActionCall, bindings: dict) -> tuple:
    return tuple(bindings.get(a.name, a) if type(a) is Var else a for a in step.atom.args)


@dataclass
class TraceLog:
    """Engine observer keeping what a test asserts on (see the module's docstring)."""

    text: bool = False
    actions: list[ActionCall] = field(default_factory=list)
    plans: list[PlanChoice] = field(default_factory=list)
    stages: list[StageChange] = field(default_factory=list)
    failures: list[Failure] = field(default_factory=list)
    warnings: list[Failure] = field(default_factory=list)
    changes: list[tuple[float, str, Fact]] = field(default_factory=list)
    """KB changes in order: (time, ``"+"``, ``"~"`` (singleton replaced) or ``"-"``, fact)."""
    lines: list[str] = field(default_factory=list)
    last_time: float = 0.0
    halted_at: float | None = None

    def __post_init__(self) -> None:
        self._text = TextTrace(self.lines.append) if self.text else None
        self._cwd = os.getcwd()  # paths are shown from where the run started
        self._files: dict[str, str] = {}
        # (message, span) of a failure -> the head of the plan whose step failed, for Run.errors
        # (not the diagnostic itself: the one delivered is a copy once a -g plan handles it).
        self.failed_plans: dict[tuple[str, Any], str] = {}

    def where(self, span: ir.Span | None) -> str | None:
        """``file:line`` of ``span``."""
        if span is None:
            return None
        return f"{_shown_file(span.file, self._cwd, self._files)}:{span.line}"

    def __call__(self, ev: TraceEvent) -> None:
        k = ev.kind
        d = ev.data
        self.last_time = ev.time
        if self._text is not None:
            self._text(ev)
        if k is TraceKind.STEP:
            step = d.get("step")
            if isinstance(step, ir.Wait) and step.action is not None:  # an awaited action is called too (R25)
                step = step.action
            if isinstance(step, ir.ActionCall):
                plan = d.get("plan")
                self.actions.append(ActionCall(step.atom.name, _step_args(step, d.get("bindings") or {}), ev.time,
                                               ev.cycle, self.where(ir.step_span(step)), str(plan.trigger) if plan else ""))
        elif k is TraceKind.BELIEF_ADDED:
            self.changes.append((ev.time, "+", d["fact"]))
        elif k is TraceKind.BELIEF_REPLACED:
            self.changes.append((ev.time, "~", d["fact"]))
        elif k is TraceKind.BELIEF_REMOVED:
            self.changes.append((ev.time, "-", d["fact"]))
        elif k is TraceKind.PLAN:
            plan: ir.Plan = d["plan"]
            bindings = {n: v for n, v in (d.get("bindings") or {}).items() if not n.startswith("_")}
            self.plans.append(PlanChoice(plan_text(plan), self.where(plan.span), plan.stage, str(d.get("event")),
                                         bindings, ev.time, ev.cycle))
        elif k is TraceKind.STAGE:
            self.stages.append(StageChange(d.get("old"), d.get("new"), ev.time, ev.cycle))
        elif k is TraceKind.FAILURE or k is TraceKind.WARNING:
            diag = d.get("diagnostic")
            span = getattr(diag, "span", None)
            goal = d.get("goal")
            if d.get("plan") is not None and diag is not None:
                self.failed_plans[(diag.message, diag.span)] = plan_text(d["plan"])
            at = f"{self.where(span)}:{span.column}" if span is not None else None
            rec = Failure(getattr(diag, "message", str(diag)), at,
                          str(ir.Atom(*goal)) if goal else None, ev.time, ev.cycle)
            (self.failures if k is TraceKind.FAILURE else self.warnings).append(rec)
        elif k is TraceKind.HALT:
            self.halted_at = ev.time

    # ------------------------------------------------------------ the KB over time

    def kb_at(self, time: float) -> Beliefs:
        """The beliefs after every change made at or before ``time``."""
        kb = KnowledgeBase()
        for t, op, fact in self.changes:
            if t > time + 1e-9:
                break
            apply_change(kb, op, fact)
        return Beliefs(list(kb), time)


def apply_change(kb: KnowledgeBase, op: str, fact: Fact) -> None:
    """Apply one recorded KB change (``+``, ``~`` or ``-``) to ``kb``."""
    if op == "-":
        kb.remove(fact.name, fact.args)
    else:
        kb.add(fact.name, fact.args, fact.kind)
