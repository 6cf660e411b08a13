"""A plan's ``applies(kb, args)``: the trigger's match (R02) and the context (R03) as Python over the KB's buckets.

Written nested (``applies`` itself) or flat, inside the loop over the
candidate plans of a tail call (:mod:`.tailcall`); guards are written out
inline when they are pure expressions of the bound variables. A rule query,
a ``not`` and an ``|`` (R26, R27) are calls of :mod:`..rules` with the
bindings made so far: a loop over the solutions, or a test.
"""

from __future__ import annotations

import ast
import copy
from typing import Any

from ...core import ir
from ...core.kb import bucket_key
from ...core.terms import Var
from ..pyexec import guard_fast_form, pure_expression
from ..rules import surely_binds
from .source import PlanSource, dict_of, local_name, var_names, where, write_block

__all__ = ["write_applies", "write_context", "leave_loops", "write_test", "write_guard", "inline_expression"]


def write_applies(src: PlanSource, plan: ir.Plan) -> list[str]:
    """Write ``applies``; the variables bound when it succeeds, in binding order."""
    w = src.lines.append
    w("    def applies(kb, args):")
    bound, indent, _loops = write_context(src, plan, "args", "        ", flat=False)
    w(f"{indent}return {dict_of(bound)}")
    if plan.context:
        w("        return None")
    return bound


def write_context(src: PlanSource, plan: ir.Plan, args: str, indent: str, flat: bool,
                   before: str = "", hoisted: dict | None = None) -> tuple[list[str], str, list]:
    """The trigger's match against ``args`` (R02) and the context (R03); ``(bound, indent, loops)``.

    ``bound``: the variables bound, in binding order; ``indent``: where the
    code that runs on the first solution goes. Nested (``flat=False``, for
    ``applies``): each test opens a block, and the code after the last one is
    reached on a solution. Flat (written inside a loop over the candidate
    plans, whose ``continue`` tries the next plan): each test that fails
    ``continue``s the innermost loop; ``loops`` holds the ``(indent of the
    for, indent of its body)`` of each loop over a bucket, for
    :func:`leave_loops`. ``before``: lines written before each call of a
    guard's own code (:func:`write_guard`). ``hoisted``: see :func:`_write_query`.
    """
    w = src.lines.append
    targs = plan.trigger.atom.args
    src.comment(lambda: f"{indent}# trigger {plan.trigger} (R02)")
    names = var_names(targs)
    simple = all(type(a) is Var for a in targs) and len(names) == len(targs)
    if simple:
        for i, name in enumerate(names):
            w(f"{indent}{local_name(name)} = {args}[{i}]")
    else:
        w(f"{indent}t = MATCH({src.const(targs)}, {args}, {{}})")
        w(f"{indent}if t is None:")
        w(f"{indent}    {'continue' if flat else 'return None'}")
        for name in names:
            w(f"{indent}{local_name(name)} = t[{name!r}]")
    bound = list(names)
    if hoisted is None and any(isinstance(item, ir.BeliefQuery) for item in plan.context):
        w(f"{indent}buckets = kb._buckets")
    loops: list[tuple[str, str]] = []
    for n, item in enumerate(plan.context):
        src.comment(lambda: f"{indent}# context: {item}"
                    + (f"  ({where(item.span)})" if isinstance(item, ir.Guard) and item.span else ""))
        kind = type(item)
        if kind is ir.Guard:
            indent = write_guard(src, item, n, bound, indent, flat, before)
        elif kind is ir.BeliefQuery:
            indent = _write_query(src, item.atom, n, bound, indent, flat, loops, hoisted)
        else:
            indent = _write_logic(src, item, n, bound, indent, flat, loops)
    return bound, indent, loops


def _write_logic(src: PlanSource, item: ir.ContextItem, n: int, bound: list[str], indent: str, flat: bool,
                 loops: list) -> str:
    """A rule query or an ``|``: a loop over its solutions (added to ``loops``); a ``not``: a test. The indent inside.

    :func:`..rules.solve` and :func:`..rules.holds` are called with the
    bindings made so far; each solution's new bindings become locals.
    """
    w = src.lines.append
    env = dict_of(bound)
    if type(item) is ir.Not:
        inner = item.items[0] if len(item.items) == 1 else None
        if type(inner) is ir.BeliefQuery and all(
                type(a) is not Var or (a.name != "_" and a.name in bound) for a in inner.atom.args):
            # `not b(...)`, ground under the bindings: one hash probe, as a ground belief query is
            parts = [src.const(a) if type(a) is not Var else local_name(a.name) for a in inner.atom.args]
            args = "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
            return write_test(w, indent, f"not kb.contains({src.const(inner.atom.name)}, {args})", flat)
        label = lambda: f"the conditions under {item}, for rules.holds (R26)"  # noqa: E731
        return write_test(w, indent, f"not HOLDS(kb, {src.const(item.items, label)}, {env})", flat)
    new = [name for name in surely_binds((item,)) if name not in bound]
    label = lambda: f"the condition {item}, for rules.solve (R26, R27)"  # noqa: E731
    w(f"{indent}for s{n} in SOLVE(kb, {src.const((item,), label)}, {env}):")
    inner = indent + "    "
    loops.append((indent, inner))
    for name in new:
        w(f"{inner}{local_name(name)} = s{n}[{name!r}]")
        bound.append(name)
    return inner


def leave_loops(w: Any, loops: list) -> None:
    """After a flat context's first solution: out of its loops (``break``), each one's end without a solution ``continue``s the loop around it."""
    for loop_indent, body_indent in reversed(loops):
        w(f"{body_indent}break")
        w(f"{loop_indent}else:")
        w(f"{loop_indent}    continue")


def write_test(w: Any, indent: str, cond: str, flat: bool) -> str:
    """A test of the context: nested, a block that runs when ``cond`` holds; flat, a ``continue`` when it does not."""
    if flat:
        negated = cond[:-len(" is not None")] + " is None" if cond.endswith(" is not None") else f"not {cond}" if cond.isidentifier() else f"not ({cond})"
        w(f"{indent}if {negated}:")
        w(f"{indent}    continue")
        return indent
    w(f"{indent}if {cond}:")
    return indent + "    "


def write_guard(src: PlanSource, guard: ir.Guard, n: int, bound: list[str], indent: str, flat: bool,
                 before: str = "") -> str:
    """Write the guard's test; the indent inside it.

    Written out inline when it is a pure expression of the bound variables
    (:func:`pyexec.pure_expression`); else its fast form is called with the
    bound locals, or its general form (``evaluate(bindings)``) with the bindings.
    ``before``: lines written before that call (the guard's own code).
    """
    w = src.lines.append
    call, fn = _guard_call(src, guard, bound)
    inline = inline_expression(src, fn, local_name) if fn is not None else None
    if inline is None:
        write_block(w, indent, before)
        return write_test(w, indent, call, flat)
    w(f"{indent}try:")
    # `True if ... else False`: the test then ends in a jump, which CPython specialises (an int comparison, say)
    w(f"{indent}    g{n} = True if {inline} else False")
    w(f"{indent}except Exception:  # again as a call, so that the failure is reported at the guard's own line (R03, R12)")
    write_block(w, indent + "    ", before)
    w(f"{indent}    g{n} = {call}")
    return write_test(w, indent, f"g{n}", flat)


def _guard_call(src: PlanSource, guard: ir.Guard, bound: list[str]) -> tuple[str, Any]:
    """The guard as a call over the bound locals, and its fast form's function (None: the general form is called).

    The fast form when it applies, else ``evaluate(bindings)``.
    """
    fast = guard_fast_form(guard.evaluate)
    if fast is not None:
        fn, params, shadows = fast
        # A shadow (a variable-named module constant) bound by the plan must
        # win over the module's value; an unbound parameter is looked up in
        # the module. Both are the general form's job (pyexec._fast_form).
        if all(p in bound for p in params) and not any(s in bound for s in shadows):
            label = lambda: f"the guard {guard.source} as a function of {', '.join(params) or 'nothing'}"  # noqa: E731
            return f"{src.const(fn, label)}({', '.join(local_name(p) for p in params)})", fn
    label = lambda: f"the guard {guard.source} (general form: the bindings laid over the module)"  # noqa: E731
    return f"{src.const(guard.evaluate, label)}({dict_of(bound)})", None


def inline_expression(src: PlanSource, fn: Any, local: Any) -> str | None:
    """A fast form's pure expression as Python text over the generated code's names, or None.

    ``local(name)`` is how a variable is read there; literals become
    constants (``c3``), so plans that differ only in them still share a module.
    """
    expr = pure_expression(fn)
    if expr is None:
        return None

    class Rename(ast.NodeTransformer):
        def visit_Name(self, node: ast.Name) -> ast.Name:
            return ast.Name(id=local(node.id), ctx=ast.Load())

        def visit_Constant(self, node: ast.Constant) -> ast.Name:
            return ast.Name(id=src.const(node.value), ctx=ast.Load())

    try:
        return ast.unparse(Rename().visit(copy.deepcopy(expr)))
    except RecursionError:  # unparse and deepcopy recurse in Python: a very deep expression keeps the call
        return None


def _write_query(src: PlanSource, atom: ir.Atom, n: int, bound: list[str], indent: str, flat: bool, loops: list,
                 hoisted: dict | None = None) -> str:
    """A belief query: a probe when it is ground, else a loop over its bucket (added to ``loops``); the indent inside it.

    ``hoisted``: the bucket ``q{n}`` is looked up before (:func:`write_tail_self`);
    its key is recorded there, ``{key: n}``.
    """
    w = src.lines.append
    checks, new = [], []
    first: dict[str, int] = {}
    for i, a in enumerate(atom.args):
        if type(a) is not Var:
            checks.append(("const", i, src.const(a)))
        elif a.name == "_":
            continue
        elif a.name in bound:
            checks.append(("same", i, local_name(a.name)))
        elif a.name in first:
            checks.append(("repeat", i, first[a.name]))
        else:
            first[a.name] = i
            new.append((i, a.name))
    if not new and all(type(a) is not Var or a.name != "_" for a in atom.args):
        # Ground under the bindings: one hash probe, no scan.
        parts = [src.const(a) if type(a) is not Var else local_name(a.name) for a in atom.args]
        args = "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
        return write_test(w, indent, f"kb.contains({src.const(atom.name)}, {args})", flat)
    key = bucket_key(atom.name, len(atom.args))
    if hoisted is None:
        w(f"{indent}q{n} = buckets.get({src.const(key)})")
    else:
        hoisted.setdefault(key, n)
    indent = write_test(w, indent, f"q{n} is not None", flat)
    w(f"{indent}for b{n} in q{n}:  # its keys: each is its value, but a kb.Frozen key (no .values() view to make)")
    inner = indent + "    "
    loops.append((indent, inner))
    w(f"{inner}if type(b{n}) is not tuple:")
    w(f"{inner}    b{n} = q{n}[b{n}]")
    if checks:
        # Constants first, then variables bound before, then repeats, as
        # terms.match_args compares; a comparison that raises is no match.
        order = [c for c in checks if c[0] == "const"] + [c for c in checks if c[0] == "same"] + [c for c in checks if c[0] == "repeat"]
        tests = []
        for kind, i, what in order:
            if kind == "repeat":
                tests.append(f"b{n}[{what}] == b{n}[{i}]")
            else:
                tests.append(f"{what} == b{n}[{i}]")
        w(f"{inner}try:")
        w(f"{inner}    if not ({' and '.join(tests)}):")
        w(f"{inner}        continue")
        w(f"{inner}except Exception:")
        w(f"{inner}    continue")
    for i, name in new:
        w(f"{inner}{local_name(name)} = b{n}[{i}]")
        bound.append(name)
    return inner

