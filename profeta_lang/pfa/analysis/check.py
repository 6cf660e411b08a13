"""Checks on a compiled program: mistakes that parse and compile but are surely wrong.

Each check reads only the IR (plus argument positions the compiler kept)
and runs in time linear in the program:

* ``set_stage`` to a stage that does not exist; a stage nothing enters;
* a plan that can never be chosen (an earlier plan in its scope has the same
  trigger and no context, R02);
* a variable used before anything binds it (R14), and one bound and never used;
  a ``not`` of an unbound variable, one only some alternatives of an ``|`` bind (R26);
* a rule's head variable that its body never binds (R27);
* a ``+`` trigger on a singleton that plans replace (it fires only once, R04);
* a program with no input at all (no sensor, initial belief or goal): it
  would run silently for ever;
* ``wait_seconds(N)`` longer than the polling period in a program with
  sensors: it blocks every sensor for N seconds (issue 10).

The checks of stages and shadowed plans are in :mod:`.reach`, of variables
in :mod:`.variables`, of rules in :mod:`.rulecheck`; :func:`check` runs them all.
"""

from __future__ import annotations

from typing import Any

from ...core import ir
from ...core.errors import Diagnostic
from ...core.ir import BeliefKind, Span, TriggerKind
from .findings import at_site as _at_site
from .findings import warn as _warn
from .reach import check_shadowed, check_stages
from .rulecheck import check_rules
from .variables import check_variables

__all__ = ["check"]


def check(program: ir.Program, compiled: Any) -> list[Diagnostic]:
    """Every finding on ``program``; ``compiled`` is the :class:`~..compile.model.Compiled` it came from."""
    out: list[Diagnostic] = []
    plans = compiled.plans if compiled is not None else program.plans
    stages = dict(compiled.stages) if compiled is not None else {s: None for s in program.stages}
    arg_spans = compiled.arg_spans if compiled is not None else {}
    check_stages(plans, stages, out)
    sites = compiled.plan_sites if compiled is not None else {}
    check_shadowed(plans, out, sites)
    for plan in plans:
        found: list[Diagnostic] = []
        check_variables(plan, arg_spans, found)
        site = sites.get(id(plan))
        if site:
            found = [_at_site(d, site) for d in found]
        out.extend(found)
    beliefs = frozenset(d.name for d in program.declarations
                        if d.kind in (ir.DeclKind.BELIEF, ir.DeclKind.SINGLETON, ir.DeclKind.REACTOR))
    check_rules(compiled.rules if compiled is not None else program.rules, arg_spans, out, beliefs)
    _check_singletons(plans, program.setup, out)
    _check_goals_have_plans(plans, program.setup, out)
    _check_has_input(program, plans, out)
    _check_blocking_waits(program, plans, sites, out)
    return out


#: The engine's polling period when the program sets none (``Engine(poll_period=...)``).
DEFAULT_POLL_PERIOD = 0.01


def _check_has_input(program: ir.Program, plans: tuple, out: list) -> None:
    """Nothing can ever start: no sensor, no initial belief, no initial goal (``start()`` needs a stage switch).

    Accepted messages and plans on peers joining or leaving are input too (R23).
    """
    # Stop plans (R37) run when a program stops, not while it runs: a file with only those is a library too.
    plans = tuple(p for p in plans if not (p.trigger.atom.name == "stopping" and p.trigger.kind is ir.TriggerKind.ADD))
    if program.setup or not plans:
        return  # no plans: a library of declarations and groups (an empty file: the reader says so)
    if any(p.trigger.atom.name == "peer" and p.trigger.kind in (ir.TriggerKind.ADD, ir.TriggerKind.DEL) for p in plans):
        return
    where = next((p.span for p in plans if p.span is not None), None)
    if where is None:
        return
    _warn(
        out,
        "this program has no input: no sensor, initial belief or goal, so it can never do anything",
        Span(where.file, where.line, where.column),
        "start it with `achieve g()` or `believe b(...)`, add a `sensor`, or `accept` messages from peers; "
        "`+start()` fires only when a plan enters a stage",
        "no-input",
    )


def _check_blocking_waits(program: ir.Program, plans: tuple, sites: dict, out: list) -> None:
    """``wait_seconds(N)`` blocks the engine: with sensors, none is polled for N seconds (issue 10)."""
    if not any(isinstance(s, ir.SensorSpec) for s in program.setup):
        return
    try:
        period = float(program.options.get("poll_period", DEFAULT_POLL_PERIOD))
    except (TypeError, ValueError):
        return
    for plan in plans:
        for step in plan.body:
            if not isinstance(step, ir.ActionCall) or step.atom.name != "wait_seconds" or len(step.atom.args) != 1:
                continue
            seconds = step.atom.args[0]
            if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or seconds <= period:
                continue
            found: list[Diagnostic] = []
            _warn(
                found,
                f"`wait_seconds({seconds})` blocks the engine for {seconds} s: no sensor is polled meanwhile "
                f"(the polling period is {period} s)",
                step.atom.span or plan.span,
                f'use the timer built-in `after({seconds}, "name")`, which asserts the reactor `name()` after '
                f"{seconds} s on the engine clock without blocking (see also `every` and `cancel_timer`)",
                "blocking-wait",
            )
            site = sites.get(id(plan))
            out.extend(_at_site(d, site) if site else d for d in found)


def _check_goals_have_plans(plans: tuple, setup: tuple, out: list) -> None:
    """A goal pursued (in a body or at start) that no plan achieves: R10 would only warn at run time."""
    achievable = {(p.trigger.atom.name, p.trigger.atom.arity) for p in plans if p.trigger.kind is TriggerKind.ACHIEVE}
    reported: set = set()
    pursued = [(s.atom, getattr(s.atom, "span", None)) for p in plans for s in p.body if isinstance(s, ir.Achieve)]
    pursued += [(s.atom, s.atom.span) for s in setup if isinstance(s, ir.InitialGoal)]
    for atom, span in pursued:
        key = (atom.name, atom.arity)
        if key in achievable or key in reported:
            continue
        reported.add(key)
        _warn(
            out,
            f"no plan achieves goal `{atom.name}` with {atom.arity} argument{'s' if atom.arity != 1 else ''}",
            span,
            f"add a plan `{atom.name}(...) >> [ ... ]`",
            "no-plan",
        )



# ---------------------------------------------------------------- singletons


def _check_singletons(plans: tuple, setup: tuple, out: list) -> None:
    replaced: dict[str, int] = {}
    for plan in plans:
        for step in plan.body:
            if isinstance(step, ir.AddBelief) and step.kind is BeliefKind.SINGLETON:
                replaced[step.atom.name] = replaced.get(step.atom.name, 0) + 1
    initial: dict[str, int] = {}
    for item in setup:
        if isinstance(item, ir.InitialBelief) and item.kind is BeliefKind.SINGLETON:
            initial[item.atom.name] = initial.get(item.atom.name, 0) + 1
    for plan in plans:
        t = plan.trigger
        if t.kind is TriggerKind.DEL and t.belief_kind is BeliefKind.REACTOR:
            _warn(
                out,
                f"`-{t.atom.name}(...)` never fires: {t.atom.name} is a reactor, and reactors leave without an event (R06)",
                t.atom.span or plan.span,
                f"react to `+{t.atom.name}(...)` instead",
                "reactor",
            )
        if t.kind is TriggerKind.ADD and t.belief_kind is BeliefKind.SINGLETON:
            name = t.atom.name
            if replaced.get(name, 0) + initial.get(name, 0) >= 2 or (replaced.get(name) and initial.get(name)) or (
                replaced.get(name, 0) >= 1
            ):
                _warn(
                    out,
                    f"`+{name}(...)` fires only when {name} is first asserted: {name} is a singleton, and "
                    f"asserting it again replaces it without an event (R04)",
                    t.atom.span or plan.span,
                    f"make {name} an ordinary belief or a reactor if each assertion should trigger this plan",
                    "singleton",
                )
