"""Checks on a compiled program: mistakes that parse and compile but are surely wrong.

Each check reads only the IR (plus argument positions the compiler kept)
and runs in time linear in the program:

* ``set_stage`` to a stage that does not exist; a stage nothing enters;
* a plan that can never be chosen (an earlier plan in its scope has the same
  trigger and no context, R02);
* a variable used before anything binds it (R14), and one bound and never used;
* a ``+`` trigger on a singleton that plans replace (it fires only once, R04);
* a program with no input at all (no sensor, initial belief or goal): it
  would run silently for ever;
* ``wait_seconds(N)`` longer than the polling period in a program with
  sensors: it blocks every sensor for N seconds (issue 10).
"""

from __future__ import annotations

import builtins as _builtins
import difflib
import re
from typing import Any

from ...core import ir
from ...core.errors import Diagnostic, Severity
from ...core.ir import BeliefKind, Span, TriggerKind
from ...core.report import source_line
from ...core.terms import Var, is_var_name
from ...engine.pyexec import _dedent
from ..syntax.frozen import maker
from .snippets import snippet_names

__all__ = ["check"]

_new_span = maker(Span)  # a span per name a snippet reads: without the frozen dataclass's __init__ (.frozen)


def check(program: ir.Program, compiled: Any) -> list[Diagnostic]:
    """Every finding on ``program``; ``compiled`` is the :class:`~..compile.model.Compiled` it came from."""
    out: list[Diagnostic] = []
    plans = compiled.plans if compiled is not None else program.plans
    stages = dict(compiled.stages) if compiled is not None else {s: None for s in program.stages}
    arg_spans = compiled.arg_spans if compiled is not None else {}
    _check_stages(plans, stages, out)
    sites = compiled.plan_sites if compiled is not None else {}
    _check_shadowed(plans, out, sites)
    for plan in plans:
        found: list[Diagnostic] = []
        _check_variables(plan, arg_spans, found)
        site = sites.get(id(plan))
        if site:
            found = [_at_site(d, site) for d in found]
        out.extend(found)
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


def _at_site(d: Diagnostic, site: str) -> Diagnostic:
    note = f"in the plan group instantiated by {site}"
    return Diagnostic(d.severity, d.message, d.span, f"{d.hint} ({note})" if d.hint else note, d.code)


def _err(out: list, msg: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
    out.append(Diagnostic(Severity.ERROR, msg, span, hint, code))


def _warn(out: list, msg: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
    out.append(Diagnostic(Severity.WARNING, msg, span, hint, code))


# ---------------------------------------------------------------- stages


def _check_stages(plans: tuple, stages: dict, out: list) -> None:
    entered: set = set()
    for plan in plans:
        for step in plan.body:
            if isinstance(step, ir.SetStage):
                target = step.stage
                if type(target) is Var:
                    entered.add(None)  # a computed stage: any stage may be entered
                    continue
                entered.add(target)
                if target not in stages:
                    close = difflib.get_close_matches(str(target), [str(s) for s in stages], n=1)
                    hint = f'did you mean "{close[0]}"?' if close else (
                        f'add `stage("{target}")` before the plans of that stage' if isinstance(target, str) else None
                    )
                    _err(out, f"there is no stage {ir.format_term(target)}", step.span, hint, "stage")
    if None in entered:
        return
    for name, span in stages.items():
        if name not in entered:
            _warn(
                out,
                f'no `set_stage("{name}")` enters stage "{name}": its plans can never run',
                span,
                None,
                "stage",
            )


# ---------------------------------------------------------------- shadowed plans


def _generality(atom: ir.Atom) -> str:
    """``general`` when every argument is a distinct variable, ``ground`` when none is, else ``mixed``."""
    names = []
    for a in atom.args:
        if type(a) is Var:
            names.append(a.name)
        else:
            return "ground" if all(type(b) is not Var for b in atom.args) else "mixed"
    named = [n for n in names if n != "_"]
    return "general" if len(named) == len(set(named)) else "mixed"


def _check_shadowed(plans: tuple, out: list, sites: dict | None = None) -> None:
    general: dict[tuple, ir.Plan] = {}
    exact: dict[tuple, ir.Plan] = {}
    for plan in plans:
        t = plan.trigger
        key = (t.kind, t.atom.name, t.atom.arity)
        try:
            exact_key = (key, tuple([_norm(a) for a in t.atom.args]))
            hash(exact_key)
        except TypeError:
            exact_key = None
        shadow = None
        for scope in (plan.stage, None) if plan.stage is not None else (None,):
            shadow = general.get((key, scope))
            if shadow is None and exact_key is not None:
                shadow = exact.get((exact_key, scope))
            if shadow is not None:
                break
        if shadow is not None:
            where = "the global plan" if shadow.stage is None and plan.stage is not None else "the plan"
            line = shadow.span.line if shadow.span else "?"
            shadow_site = (sites or {}).get(id(shadow))
            if shadow_site:
                line = f"{line} (from {shadow_site})"
            found: list[Diagnostic] = []
            _warn(
                found,
                f"this plan can never be chosen: {where} at line {line} has the same trigger and no context",
                plan.span,
                "the first applicable plan wins (R02): put the more specific plan first, or give the earlier one a context",
                "unreachable",
            )
            site = (sites or {}).get(id(plan))
            out.extend(_at_site(d, site) if site else d for d in found)
            continue
        if plan.context:
            continue
        if _generality(t.atom) == "general":
            general.setdefault((key, plan.stage), plan)
        if exact_key is not None:
            exact.setdefault((exact_key, plan.stage), plan)


def _norm(a: Any) -> Any:
    if type(a) is Var:
        return ("<var>",) if a.name == "_" else ("<var>", a.name)
    return (type(a).__name__, a)


# ---------------------------------------------------------------- variables


class _Vars:
    __slots__ = ("bound", "uses", "first", "errored")

    def __init__(self) -> None:
        self.errored: set[str] = set()
        self.bound: set[str] = set()
        self.uses: dict[str, int] = {}
        self.first: dict[str, Span | None] = {}

    def see(self, name: str, span: Span | None) -> None:
        uses = self.uses
        if name in uses:
            uses[name] += 1
        else:  # the first use: where "bound here but never used" points
            uses[name] = 1
            self.first[name] = span


def _atom_vars(atom: ir.Atom, arg_spans: dict) -> list[tuple[str, Span | None]]:
    """``(name, span)`` of each variable among the atom's arguments, in order."""
    out = []
    spans = None
    for i, a in enumerate(atom.args):
        if type(a) is Var:
            if spans is None:
                spans = arg_spans.get(id(atom), ())
            span = spans[i] if i < len(spans) and spans[i] is not None else atom.span
            out.append((a.name, span))
    return out


def _py_names(source: str, mode: str, span: Span | None = None, offset: int = 0) -> tuple[list, list[str]]:
    """([(name, span)] read, [names] assigned) in a Python snippet.

    ``span`` is where the snippet's first character is in the file and
    ``offset`` how many characters come before it there (a quote).
    """
    text = source.strip() if mode == "eval" else _dedent(source)
    try:
        names, inner = snippet_names(text, mode)
    except (SyntaxError, RecursionError):  # the compiler has reported it
        return [], []
    lead = len(source) - len(source.lstrip()) if mode == "exec" and "\n" not in source.strip() else 0
    loads, stores = [], []
    for name, stored, lineno, col_offset in names:
        if stored:
            stores.append(name)
        else:
            where = span
            if span is not None and lineno == 1:
                col = span.column + offset + lead + col_offset
                where = _new_span(span.file, span.line, col, span.line, col + len(name))
            loads.append((name, where))
    if inner:
        loads = [(name, where) for name, where in loads if name not in inner]
        stores = [name for name in stores if name not in inner]
    return loads, stores


def _lower_constants(plan: ir.Plan) -> set[str]:
    """Lowercase one-letter strings in the plan's patterns: "x" where "X" was meant, for hints."""
    return {
        a for atom in [plan.trigger.atom] + [c.atom for c in plan.context if isinstance(c, ir.BeliefQuery)]
        for a in atom.args if type(a) is str and _LOWER_VAR.match(a)
    }


def _check_variables(plan: ir.Plan, arg_spans: dict, out: list) -> None:
    v = _Vars()
    see, bind = v.see, v.bound.add
    ns = plan.namespace
    _unknown_seen: set[str] = set()
    # Trigger and belief queries bind; guards, statements and steps use.
    for name, span in _atom_vars(plan.trigger.atom, arg_spans):
        if name != "_":
            see(name, span)
            bind(name)
    for item in plan.context:
        if type(item) is ir.BeliefQuery:
            for name, span in _atom_vars(item.atom, arg_spans):
                if name != "_":
                    see(name, span)
                    bind(name)
        else:
            loads, _ = _py_names(item.source, "eval", item.span)
            _python_uses(v, ns, loads, set(), "guard", _unknown_seen, out,
                         'bind "{name}" in the trigger or in a belief earlier in the context')
    for step in plan.body:
        if isinstance(step, ir.Statement):
            loads, stores = _py_names(step.source, "exec", step.span, 1)
            _python_uses(v, ns, loads, set(stores), "statement", _unknown_seen, out,
                         'bind "{name}" in the trigger or the context, or assign it in an earlier statement')
            for name in stores:
                if is_var_name(name):
                    v.see(name, step.span)
                    v.bound.add(name)
            continue
        if isinstance(step, ir.SetStage):
            if type(step.stage) is Var:
                _use(v, step.stage.name, step.span, out, "set_stage")
            continue
        atom = getattr(step, "atom", None)
        if atom is None:
            continue
        for name, span in _atom_vars(atom, arg_spans):
            _use(v, name, span, out, atom.name, plan)
    for name, count in v.uses.items():
        if count == 1 and name in v.bound and name not in v.errored and _written_here(v.first.get(name), name):
            _warn(
                out,
                f'variable "{name}" is bound here but never used',
                v.first.get(name),
                'write "_" when any value will do',
                "unused",
            )



def _python_uses(v: "_Vars", ns: dict, loads: list, stores: set, what: str, unknown_seen: set, out: list,
                 bind_hint: str) -> None:
    """Check the names a guard or statement reads: module names must exist, variables be bound."""
    for name, where in loads:
        var = is_var_name(name)
        if var and name not in v.bound and name not in stores and name not in ns and hasattr(_builtins, name):
            continue  # `Exception`, `ValueError`: Python's own names, as the runtime sees them
        if (
            not var
            and name not in ns
            and name not in stores
            and not hasattr(_builtins, name)
            and name not in unknown_seen
        ):
            unknown_seen.add(name)
            _warn(
                out,
                f"`{name}` is not defined for this {what}",
                where,
                f"import it (`import {name}` or `from module import {name}`), or define it: `const {name} = ...`",
                "python-name",
            )
            continue
        if not var or name in ns:
            continue
        v.see(name, where)
        if name not in v.bound and name not in stores:
            _err(
                out,
                f'variable "{name}" is used in this {what}, but nothing before it binds it',
                where,
                bind_hint.format(name=name),
                "unbound",
            )
            v.bound.add(name)
            v.errored.add(name)

_LOWER_VAR = re.compile(r"[a-z]\d?\Z")


def _written_here(span: Span | None, name: str) -> bool:
    """True unless the variable reached this spot through a plan-group parameter.

    In ``moving_to(target)`` instantiated with ``"D"`` the group's author
    cannot write ``"_"``: an unused-variable warning there would only be noise.
    """
    if span is None:
        return True
    text = source_line(span.file, span.line)
    if text is None:
        return True
    return text[span.column - 1 :].lstrip().startswith(('"', "'"))


def _use(v: _Vars, name: str, span: Span | None, out: list, where: str, plan: ir.Plan | None = None) -> None:
    if name == "_":
        _err(
            out,
            f'`"_"` cannot be an argument of `{where}` in a body: a step needs values (R14)',
            span,
            "use a variable bound in the trigger or the context",
            "unbound",
        )
        return
    v.see(name, span)
    if name not in v.bound:
        if plan is not None and name.lower() in _lower_constants(plan):  # (made only for a mistake)
            hint = (
                f'the trigger or context has "{name.lower()}", a constant; variables start with an '
                f'uppercase letter: write "{name}" there'
            )
        else:
            hint = (
                f'bind "{name}" in the trigger or the context, or assign it in a Python statement; '
                "a constant string starts with a lowercase letter"
            )
        _err(out, f'variable "{name}" is used here, but nothing before it binds it', span, hint, "unbound")
        v.bound.add(name)
        v.errored.add(name)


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
