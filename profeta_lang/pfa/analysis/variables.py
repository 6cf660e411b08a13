"""The check of a plan's variables: each used after something binds it (R14), none bound and never used.

Also the names a guard or statement reads that nothing defines. In a
context (R26): a ``not`` binds nothing, and a variable that only its own
conjunction would bind, used there once, is unbound in it (a join inside it,
``not (edge("X", "Y") & blocked("Y"))``, is fine); an ``|`` binds what each
of its alternatives binds. :func:`check_conditions` is also what the checks
of rule bodies use (:mod:`.rulecheck`).
"""

from __future__ import annotations

import builtins as _builtins
import re

from ...core import ir
from ...core.ir import Span
from ...core.report import source_line
from ...core.terms import Var, is_var_name
from ...engine.pyexec import _dedent
from ..syntax.frozen import maker
from .findings import err as _err
from .findings import warn as _warn
from .snippets import snippet_names

__all__ = ["check_variables", "check_conditions", "Vars", "atom_vars", "py_names", "warn_unused"]

_new_span = maker(Span)  # a span per name a snippet reads: without the frozen dataclass's __init__ (.frozen)


class Vars:
    """What the walk over a plan (or a rule) knows of its variables so far."""

    __slots__ = ("bound", "uses", "first", "errored", "partial", "asked")

    def __init__(self) -> None:
        self.errored: set[str] = set()
        self.bound: set[str] = set()
        self.uses: dict[str, int] = {}
        self.first: dict[str, Span | None] = {}
        self.partial: dict[str, Span | None] = {}  # bound by some alternatives of an `|` only: the `|`'s place
        self.asked: set[str] = set()  # left open in an ask (R23): for the hint when a later step uses them

    def see(self, name: str, span: Span | None) -> None:
        uses = self.uses
        if name in uses:
            uses[name] += 1
        else:  # the first use: where "bound here but never used" points
            uses[name] = 1
            self.first[name] = span


def atom_vars(atom: ir.Atom, arg_spans: dict) -> list[tuple[str, Span | None]]:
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


def py_names(source: str, mode: str, span: Span | None = None, offset: int = 0) -> tuple[list, list[str]]:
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
        a for atom in [plan.trigger.atom] + [c.atom for c in _leaves(plan.context) if hasattr(c, "atom")]
        for a in atom.args if type(a) is str and _LOWER_VAR.match(a)
    }


def check_variables(plan: ir.Plan, arg_spans: dict, out: list) -> None:
    v = Vars()
    see, bind = v.see, v.bound.add
    ns = plan.namespace
    _unknown_seen: set[str] = set()
    # Trigger and belief queries bind; guards, statements and steps use.
    for name, span in atom_vars(plan.trigger.atom, arg_spans):
        if name != "_":
            see(name, span)
            bind(name)
    for item in plan.context:
        kind = type(item)
        if kind is ir.BeliefQuery:
            for name, span in atom_vars(item.atom, arg_spans):
                if name != "_":
                    see(name, span)
                    bind(name)
        elif kind is ir.Guard:
            loads, _ = py_names(item.source, "eval", item.span)
            _python_uses(v, ns, loads, set(), "guard", _unknown_seen, out, _GUARD_HINT)
        else:
            check_conditions(v, (item,), ns, arg_spans, _unknown_seen, out)
    for step in plan.body:
        if isinstance(step, ir.Statement):
            loads, stores = py_names(step.source, "exec", step.span, 1)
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
        if isinstance(step, ir.Wait):
            _wait_vars(v, step, arg_spans, out, plan)
            continue
        atom = getattr(step, "atom", None)
        if atom is None:
            continue
        opened = _ask_opens(step)
        for i, (name, span) in enumerate(atom_vars(atom, arg_spans)):
            if opened is not None and _arg_index(atom, i) >= opened and name not in v.bound:
                if name != "_":  # left open: the ask's wildcard (R23), bound by nothing after it
                    v.see(name, span)
                    v.asked.add(name)
                continue
            _use(v, name, span, out, atom.name, plan, opened is None and _sends(step))
    warn_unused(v, out)


def _sends(step) -> bool:
    """True for a step that runs ``send`` or ``broadcast`` (an action that may leave an ask's arguments open)."""
    return type(step) is ir.ActionCall and getattr(step.impl, "_profeta_open_args", False)


def _ask_opens(step) -> int | None:
    """For a ``send``/``broadcast`` of the constant performative ``"ask"``: the index of its first content argument.

    An ask's content arguments may be left open (an unbound variable or
    ``"_"`` matches anything in the receiver's KB, R23); the recipient, the
    performative and the name may not. None for every other step.
    """
    if not _sends(step):
        return None
    args = step.atom.args
    at = 1 if step.atom.name == "send" else 0  # where the performative is
    if len(args) > at + 1 and type(args[at]) is str and args[at] == "ask":
        return at + 2
    return None


def _arg_index(atom: ir.Atom, nth_var: int) -> int:
    """The position among ``atom``'s arguments of its ``nth_var``-th variable."""
    seen = -1
    for i, a in enumerate(atom.args):
        if type(a) is Var:
            seen += 1
            if seen == nth_var:
                return i
    return -1


def _wait_vars(v: Vars, step: ir.Wait, arg_spans: dict, out: list, plan: ir.Plan) -> None:
    """A ``wait`` step (R24, R25): its event pattern binds what is still unbound; an action's arguments and the timeout are uses."""
    if step.event is not None:
        for name, span in atom_vars(step.event.atom, arg_spans):
            if name != "_":
                v.see(name, span)
                v.bound.add(name)
    elif step.action is not None:
        atom = step.action.atom
        for name, span in atom_vars(atom, arg_spans):
            _use(v, name, span, out, atom.name, plan)
    if type(step.timeout) is Var:
        span = arg_spans.get(id(step), (None,))[0] or step.span
        _use(v, step.timeout.name, span, out, "wait", plan)


def warn_unused(v: Vars, out: list) -> None:
    """A warning for each variable bound once and never used."""
    for name, count in v.uses.items():
        if count == 1 and name in v.bound and name not in v.errored and _written_here(v.first.get(name), name):
            _warn(
                out,
                f'variable "{name}" is bound here but never used',
                v.first.get(name),
                'write "_" when any value will do',
                "unused",
            )


_GUARD_HINT = 'bind "{name}" in the trigger or in a belief earlier in the context'


def check_conditions(v: Vars, items: tuple, ns: dict, arg_spans: dict, unknown_seen: set, out: list,
                     guard_hint: str = _GUARD_HINT) -> None:
    """Walk a conjunction of conditions in order: queries bind, guards use, ``not`` and ``|`` as R26 says."""
    bound = v.bound
    for item in items:
        kind = type(item)
        if kind is ir.BeliefQuery or kind is ir.RuleQuery:
            for name, span in atom_vars(item.atom, arg_spans):
                if name != "_":
                    v.see(name, span)
                    bound.add(name)
                    v.partial.pop(name, None)
        elif kind is ir.Guard:
            loads, _ = py_names(item.source, "eval", item.span)
            _python_uses(v, ns, loads, set(), "guard", unknown_seen, out, guard_hint)
        elif kind is ir.Not:
            before = set(bound)
            _unbound_in_not(v, item, before, arg_spans, out)
            check_conditions(v, item.items, ns, arg_spans, unknown_seen, out, guard_hint)
            bound.intersection_update(before | v.errored)  # `not` binds nothing (R26)
        elif kind is ir.Or:
            before = set(bound)
            each = []
            for alternative in item.alternatives:
                bound.clear()
                bound.update(before)
                check_conditions(v, alternative, ns, arg_spans, unknown_seen, out, guard_hint)
                each.append(bound - before)
            common = set.intersection(*each) if each else set()
            bound.clear()
            bound.update(before | common)
            for name in set().union(*each) - common:
                v.partial.setdefault(name, item.span)


def _unbound_in_not(v: Vars, item: ir.Not, before: set, arg_spans: dict, out: list) -> None:
    """A variable in a ``not`` that nothing before it binds, written there once: ``not`` of an unbound variable (R26)."""
    seen: dict[str, list] = {}
    for leaf in _leaves(item.items):
        if type(leaf) is ir.Guard:
            for name, where in py_names(leaf.source, "eval", leaf.span)[0]:
                if is_var_name(name):
                    seen.setdefault(name, []).append(None)
            continue
        for name, span in atom_vars(leaf.atom, arg_spans):
            if name != "_":
                seen.setdefault(name, []).append(span)
    for name, spans in seen.items():
        if len(spans) != 1 or spans[0] is None or name in before:
            continue
        partial = v.partial.get(name)
        _err(
            out,
            f'variable "{name}" is unbound in this `not`: nothing before it binds it, and `not` binds nothing',
            spans[0],
            (f'only some alternatives of the `|` at {partial} bind "{name}"; ' if partial else "")
            + f'bind "{name}" before the `not` (in the trigger or an earlier condition), or write "_" for any value',
            "unbound",
        )
        v.errored.add(name)


def _leaves(items: tuple):
    """The queries and guards of a conjunction, inside ``not`` and ``|`` too."""
    for item in items:
        kind = type(item)
        if kind is ir.Not:
            yield from _leaves(item.items)
        elif kind is ir.Or:
            for alternative in item.alternatives:
                yield from _leaves(alternative)
        else:
            yield item



def _python_uses(v: Vars, ns: dict, loads: list, stores: set, what: str, unknown_seen: set, out: list,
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
                _partial_hint(v, name) or bind_hint.format(name=name),
                "unbound",
            )
            v.bound.add(name)
            v.errored.add(name)

def _partial_hint(v: Vars, name: str) -> str | None:
    """The hint for a variable only some alternatives of an ``|`` bind (R26), else None."""
    where = v.partial.get(name)
    if where is None and name not in v.partial:
        return None
    at = f" at {where}" if where is not None else ""
    return f'only some alternatives of the `|`{at} bind "{name}": bind it in each of them, or after the `|`'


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


def _use(v: Vars, name: str, span: Span | None, out: list, where: str, plan: ir.Plan | None = None,
         sends: bool = False) -> None:
    """A use of variable ``name`` in a step; ``sends``: the step is a send that is not an ask."""
    only_ask = "; only an ask may leave arguments open (R23)" if sends else ""
    if name == "_":
        _err(
            out,
            f'`"_"` cannot be an argument of `{where}` in a body: a step needs values (R14){only_ask}',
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
        elif name in v.asked:
            hint = (f'the ask before this step leaves "{name}" open and binds nothing: its answer comes later, '
                    "as a tell (a `+b(...)` plan takes it) or an untell (R23)")
        else:
            hint = (
                f'bind "{name}" in the trigger or the context, or assign it in a Python statement; '
                "a constant string starts with a lowercase letter"
            )
        _err(out, f'variable "{name}" is used here, but nothing before it binds it{only_ask}', span,
             _partial_hint(v, name) or hint, "unbound")
        v.bound.add(name)
        v.errored.add(name)

