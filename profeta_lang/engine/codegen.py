"""Plans compiled to Python source at load (docs/compile.md).

For each :class:`ir.Plan` this module writes one small Python module:

* ``applies(kb, args) -> bindings | None``: the trigger's match (R02) and the
  context (R03) as nested loops over the KB's buckets, the variables held in
  Python locals and the guards called with them as arguments;
* ``run(eng, cur) -> steps run``: the body as straight-line code, one block
  per step, resumable at any step (``cur.pc``): it returns when the body
  ends, when a step pushed an intention (a goal, R10; ``-goal``, R11), when
  ``halt()`` ran (R16), or after a failure (R12). The engine's intention loop
  calls it and looks up between calls (R18, R21).

What a step does beyond its own work stays in one place, the engine:
asserting and retracting (``Engine._assert`` / ``_retract``, R04, R05, R09),
plan selection (``Engine._choose``, R02, R03), failures (``_step_failed``,
R12), actions that are asynchronous or observed (``_run_action``). The
generated code only saves the interpretation: the opcode dispatch, the
argument recipes, the closure chain of the context; and it writes out the
common case of a few of those paths (docs/compile.md, "Inline forms"):
pure guards and statements as Python expressions over its locals, a
singleton's replacement, a plain belief's retraction, the goal dispatch of
an unobserved engine, and a
plan's tail call to itself as a loop of its ``run`` ("Tail calls"). Each
falls back to the engine's general path in every other case.

Every runtime value a plan needs (names, constants, guard functions,
statement runners) is passed to the module's ``make(C)`` as a tuple, so the
source depends on the plan's shape only: plans of one shape share one code
object (:data:`_CODE`, keyed by the source without comments), and
``profeta compile --show`` prints the source with ``# file:line`` comments
and the constants written out.
"""

from __future__ import annotations

import ast
import builtins
import copy
import os
import types
from typing import Any

from ..core import ir
from ..core.errors import PlanFailure
from ..core.ir import TriggerKind
from ..core.kb import bucket_key, canonical
from ..core.terms import Var, format_term, match_args
from ..core.trace import TraceKind
from .pyexec import guard_fast_form, pure_expression, statement_parts
from .queues import Intention
from .steps import arg_recipe, open_arg_recipe

__all__ = ["PlanSource", "plan_source", "build", "compile_program", "cache_info", "GENERATED_FILE"]

#: The file name of generated code in tracebacks: inside the package (so
#: reports skip its frames, faults.user_frame) and engine bookkeeping (so a
#: signal never raises in it, faults.interruptible).
GENERATED_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "<compiled plans>")

# Names every generated module reads as globals.
_GLOBALS: dict[str, Any] = {
    "__builtins__": builtins,
    "STEP": TraceKind.STEP,
    "ACHIEVE_SIGN": TriggerKind.ACHIEVE._value_,
    "ACHIEVE": TriggerKind.ACHIEVE,
    "DEL_SIGN": TriggerKind.DEL._value_,
    "BELIEF": ir.BeliefKind.BELIEF,
    "MATCH": match_args,
    "NEW": object.__new__,
    "PlanFailure": PlanFailure,
}



_GLOBALS["INTENTION"] = Intention

# The source of a plan's module, comments left out -> its compiled ``make``.
_CODE: dict[str, types.CodeType] = {}
_CODE_MAX = 50_000
_stats = {"hits": 0, "misses": 0}


class PlanSource:
    """A plan's generated module: its text and the constants ``make(C)`` is given."""

    __slots__ = ("lines", "consts", "names", "labels", "comments")

    def __init__(self, comments: bool = True) -> None:
        self.comments = comments  # False: only the code (what build() compiles; faster to write)
        self.lines: list[str] = []
        self.consts: list[Any] = []
        self.names: dict[int, str] = {}  # id(value) -> the name it got, for values used twice
        self.labels: list[str | None] = []  # what each constant is, in words, for --show

    def comment(self, text: Any) -> None:
        """Write a comment line; ``text()`` makes it (only when comments are written)."""
        if self.comments:
            self.lines.append(_one_line(text()))

    def const(self, value: Any, label: Any = None) -> str:
        """The name ``value`` is passed under (``c0``, ``c1``...); ``label()`` says what it is, for --show."""
        key = id(value)
        name = self.names.get(key)
        if name is None:
            name = self.names[key] = f"c{len(self.consts)}"
            self.consts.append(value)
            self.labels.append(label if self.comments else None)
        return name

    def code(self) -> str:
        """The source without comments: what is compiled, and the cache key."""
        if not self.comments:
            return "\n".join(self.lines) + "\n"
        return "\n".join(line for line in self.lines if not line.lstrip().startswith("#")) + "\n"

    def text(self) -> str:
        """The source with its comments and the constants written out (``profeta compile --show``)."""
        out = []
        for line in self.lines:
            out.append(line)
            if line.startswith("    (c0") or line == "    () = C":
                for i, value in enumerate(self.consts):
                    label = self.labels[i]
                    out.append(_one_line(f"    #   c{i} = {label() if label is not None else _show(value)}"))
        return "\n".join(out) + "\n"


def _one_line(comment: str) -> str:
    """A comment kept on its line (a statement's text may hold newlines)."""
    return comment.replace("\r", "\\r").replace("\n", "\\n")


def _indent(text: str, ind: str) -> str:
    """``text`` (lines) with each line indented by ``ind``."""
    return "".join(ind + line + "\n" for line in text.splitlines())


def _show(value: Any) -> str:
    if isinstance(value, (ir.Guard,)):
        return f"guard {value.source}"
    if isinstance(value, (str, int, float, bool, type(None))):
        return repr(value)
    if isinstance(value, tuple) and all(isinstance(v, (str, int, float, bool, type(None))) for v in value):
        return repr(value)
    if isinstance(value, ir.Plan):
        return "the plan"
    if isinstance(value, (ir.ActionCall, ir.AddBelief, ir.DelBelief, ir.Achieve, ir.DropGoal, ir.SetStage, ir.Statement)):
        return f"step {value}"
    if isinstance(value, ir.BeliefKind):
        return f"BeliefKind.{value.name}"
    if isinstance(value, tuple):
        return "(" + ", ".join(format_term(v) for v in value) + ("," if len(value) == 1 else "") + ")"
    name = getattr(value, "__qualname__", None) or type(value).__name__
    return f"<{name}>"


def _where(span: ir.Span | None) -> str:
    return str(span) if span is not None else "<no position>"


def _step_span(step: ir.Step) -> ir.Span | None:
    span = getattr(step, "span", None)
    if span is None:
        span = getattr(getattr(step, "atom", None), "span", None)
    return span


def plan_source(plan: ir.Plan, comments: bool = True) -> PlanSource:
    """Write ``plan``'s module (see the module docstring); ``comments=False``: the code alone."""
    src = PlanSource(comments)
    w = src.lines.append
    head = (str(plan).splitlines() or [""])[0] if comments else ""
    src.comment(lambda: f"# {_where(plan.span)}  {head}")
    w("def make(C):")
    unpack_at = len(src.lines)
    w("")  # the constants' unpacking, written once they are known
    bound = _write_applies(src, plan)
    _write_run(src, plan, bound)
    w("    return applies, run")
    names = ", ".join(f"c{i}" for i in range(len(src.consts)))
    src.lines[unpack_at] = f"    ({names},) = C" if src.consts else "    () = C"
    return src


# ---------------------------------------------------------------- applies


def _var_names(args: tuple) -> list[str]:
    """The variables of ``args`` in order of first occurrence, ``_`` left out."""
    names: list[str] = []
    for a in args:
        if type(a) is Var and a.name != "_" and a.name not in names:
            names.append(a.name)
    return names


def _local(name: str) -> str:
    """The Python local a plan variable is held in (prefixed: a variable may be named like a builtin).

    Variables of the DSL and of ``.pfa`` files are identifiers; IR made by
    hand may name one otherwise, which is spelled out character by character.
    """
    local = "v_" + name
    if local.isidentifier():
        return local
    return "v__" + "".join(c if c.isalnum() else f"_{ord(c):x}_" for c in name)


def _dict_of(names: list[str]) -> str:
    return "{" + ", ".join(f"{name!r}: {_local(name)}" for name in names) + "}"


def _write_applies(src: PlanSource, plan: ir.Plan) -> list[str]:
    """Write ``applies``; the variables bound when it succeeds, in binding order."""
    w = src.lines.append
    w("    def applies(kb, args):")
    bound, indent, _loops = _write_context(src, plan, "args", "        ", flat=False)
    w(f"{indent}return {_dict_of(bound)}")
    if plan.context:
        w("        return None")
    return bound


def _write_context(src: PlanSource, plan: ir.Plan, args: str, indent: str, flat: bool,
                   before: str = "", hoisted: dict | None = None) -> tuple[list[str], str, list]:
    """The trigger's match against ``args`` (R02) and the context (R03); ``(bound, indent, loops)``.

    ``bound``: the variables bound, in binding order; ``indent``: where the
    code that runs on the first solution goes. Nested (``flat=False``, for
    ``applies``): each test opens a block, and the code after the last one is
    reached on a solution. Flat (written inside a loop over the candidate
    plans, whose ``continue`` tries the next plan): each test that fails
    ``continue``s the innermost loop; ``loops`` holds the ``(indent of the
    for, indent of its body)`` of each loop over a bucket, for
    :func:`_leave_loops`. ``before``: lines written before each call of a
    guard's own code (:func:`_write_guard`). ``hoisted``: see :func:`_write_query`.
    """
    w = src.lines.append
    targs = plan.trigger.atom.args
    src.comment(lambda: f"{indent}# trigger {plan.trigger} (R02)")
    names = _var_names(targs)
    simple = all(type(a) is Var for a in targs) and len(names) == len(targs)
    if simple:
        for i, name in enumerate(names):
            w(f"{indent}{_local(name)} = {args}[{i}]")
    else:
        w(f"{indent}t = MATCH({src.const(targs)}, {args}, {{}})")
        w(f"{indent}if t is None:")
        w(f"{indent}    {'continue' if flat else 'return None'}")
        for name in names:
            w(f"{indent}{_local(name)} = t[{name!r}]")
    bound = list(names)
    if hoisted is None and any(isinstance(item, ir.BeliefQuery) for item in plan.context):
        w(f"{indent}buckets = kb._buckets")
    loops: list[tuple[str, str]] = []
    for n, item in enumerate(plan.context):
        src.comment(lambda: f"{indent}# context: {item}"
                    + (f"  ({_where(item.span)})" if isinstance(item, ir.Guard) and item.span else ""))
        if isinstance(item, ir.Guard):
            indent = _write_guard(src, item, n, bound, indent, flat, before)
            continue
        indent = _write_query(src, item.atom, n, bound, indent, flat, loops, hoisted)
    return bound, indent, loops


def _leave_loops(w: Any, loops: list) -> None:
    """After a flat context's first solution: out of its loops (``break``), each one's end without a solution ``continue``s the loop around it."""
    for loop_indent, body_indent in reversed(loops):
        w(f"{body_indent}break")
        w(f"{loop_indent}else:")
        w(f"{loop_indent}    continue")


def _test(w: Any, indent: str, cond: str, flat: bool) -> str:
    """A test of the context: nested, a block that runs when ``cond`` holds; flat, a ``continue`` when it does not."""
    if flat:
        negated = cond[:-len(" is not None")] + " is None" if cond.endswith(" is not None") else f"not {cond}" if cond.isidentifier() else f"not ({cond})"
        w(f"{indent}if {negated}:")
        w(f"{indent}    continue")
        return indent
    w(f"{indent}if {cond}:")
    return indent + "    "


def _write_guard(src: PlanSource, guard: ir.Guard, n: int, bound: list[str], indent: str, flat: bool,
                 before: str = "") -> str:
    """Write the guard's test; the indent inside it.

    Written out inline when it is a pure expression of the bound variables
    (:func:`pyexec.pure_expression`); else its fast form is called with the
    bound locals, or its general form (``evaluate(bindings)``) with the bindings.
    ``before``: lines written before that call (the guard's own code).
    """
    w = src.lines.append
    call, fn = _guard_call(src, guard, bound)
    inline = _inline(src, fn, _local) if fn is not None else None
    if inline is None:
        _block(w, indent, before)
        return _test(w, indent, call, flat)
    w(f"{indent}try:")
    # `True if ... else False`: the test then ends in a jump, which CPython specialises (an int comparison, say)
    w(f"{indent}    g{n} = True if {inline} else False")
    w(f"{indent}except Exception:  # again as a call, so that the failure is reported at the guard's own line (R03, R12)")
    _block(w, indent + "    ", before)
    w(f"{indent}    g{n} = {call}")
    return _test(w, indent, f"g{n}", flat)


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
            return f"{src.const(fn, label)}({', '.join(_local(p) for p in params)})", fn
    label = lambda: f"the guard {guard.source} (general form: the bindings laid over the module)"  # noqa: E731
    return f"{src.const(guard.evaluate, label)}({_dict_of(bound)})", None


def _inline(src: PlanSource, fn: Any, local: Any) -> str | None:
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

    ``hoisted``: the bucket ``q{n}`` is looked up before (:func:`_write_tail_self`);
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
            checks.append(("same", i, _local(a.name)))
        elif a.name in first:
            checks.append(("repeat", i, first[a.name]))
        else:
            first[a.name] = i
            new.append((i, a.name))
    if not new and all(type(a) is not Var or a.name != "_" for a in atom.args):
        # Ground under the bindings: one hash probe, no scan.
        parts = [src.const(a) if type(a) is not Var else _local(a.name) for a in atom.args]
        args = "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
        return _test(w, indent, f"kb.contains({src.const(atom.name)}, {args})", flat)
    key = bucket_key(atom.name, len(atom.args))
    if hoisted is None:
        w(f"{indent}q{n} = buckets.get({src.const(key)})")
    else:
        hoisted.setdefault(key, n)
    indent = _test(w, indent, f"q{n} is not None", flat)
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
        w(f"{inner}{_local(name)} = b{n}[{i}]")
        bound.append(name)
    return inner


# ---------------------------------------------------------------- run


class _Bound:
    """What the generated body knows of the bindings at a step."""

    def __init__(self, surely: list[str]):
        self.surely = set(surely)  # bound for certain
        self.maybe = set(surely)  # possibly bound (a statement may bind or unbind)
        self.assigned: list[str] = []  # what the statements written as `b[...] = ...` assign, in order
        self.opaque = False  # True once a statement runs over the module: the bindings' names are not known


def _args_expr(src: PlanSource, step: ir.Step, args: tuple, known: _Bound, recipe: Any) -> str:
    """The step's arguments as an expression of ``b`` (the bindings)."""
    if recipe is None:
        return src.const(args)
    if all(type(a) is not Var or (a.name != "_" and a.name in known.surely) for a in args):
        parts = [src.const(a) if type(a) is not Var else f"b[{a.name!r}]" for a in args]
        return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
    label = lambda: f"the arguments of {step}, substituted (an unbound variable raises there, R14)"  # noqa: E731
    return f"{src.const(recipe, label)}(b)"


def _write_run(src: PlanSource, plan: ir.Plan, bound: list[str]) -> None:
    w = src.lines.append
    body = plan.body
    n = len(body)
    w("    def run(eng, cur):")
    if n == 0:
        src.comment(lambda: "        # an empty body is popped with nothing run (R07)")
        w("        eng._is.pop()")
        w("        return 1")
        return
    loop = _tail_self_call(plan)
    w("        stack = eng._is")
    if loop:
        w("        me = cur.plan")
    else:
        w("        obs = True if eng._observers else False  # tested once: each `if obs` below is then a plain jump")
    w("        b = cur.bindings")
    w("        pc = cur.pc  # where this call starts" + (" (less the steps of the rounds before, below)" if loop else ""))
    if loop:
        w("        same = False  # the look-ups of the last step are made (see _write_tail_self)")
    w("        try:")
    base = "            "
    if loop:
        src.comment(lambda: f"{base}# R07: the last step achieves this plan's own goal; when it chooses this plan again,")
        src.comment(lambda: f"{base}# the new intention runs in this same call, as the next round of this loop")
        w(f"{base}while True:")
        base += "    "
        w(f"{base}obs = True if eng._observers else False  # tested once a round: each `if obs` below is then a plain jump")
    known = _Bound(bound)
    hoist = _hoisted_queries(plan) if loop else {}
    ir_plan = src.const(plan)
    for k, step in enumerate(body):
        last = k == n - 1
        ind = base
        src.comment(lambda: f"{ind}# step {k + 1}: {step}  ({_where(_step_span(step))})")
        if k == 0 and n > 1:
            w(f"{ind}if pc <= 0:" if loop else f"{ind}if pc == 0:")
            ind += "    "
        elif k > 0:
            w(f"{ind}if pc <= {k}:")
            ind += "    "
        w(f"{ind}cur.pc = {k + 1}")
        emit = f"eng._emit(STEP, step={src.const(step)}, plan={ir_plan}, bindings=dict(b))"
        if last and loop:
            pass  # _write_tail_self pops and emits
        else:
            if last:
                w(f"{ind}stack.pop()  # R07: popped before its last step runs")
            w(f"{ind}if obs:")
            w(f"{ind}    {emit}")
        pure = False  # only this plan's written-out code ran (see _write_tail_self)
        if isinstance(step, ir.Statement):
            pure = _write_statement(src, step, plan.namespace, known, ind, "same = False" if loop else "")
        elif isinstance(step, ir.ActionCall):
            open_args = getattr(step.impl, "_profeta_open_args", False)
            recipe = open_arg_recipe(step.atom.args) if open_args else arg_recipe(step.atom.args)
            if open_args and recipe is not None:
                args = f"{src.const(recipe, lambda: f'the arguments of {step}, unbound ones left open')}(b)"
            else:
                args = _args_expr(src, step, step.atom.args, known, recipe)
            template = _ASYNC_ACTION if getattr(step.impl, "_profeta_async", False) else _ACTION
            _block(w, ind, template, args=args, k=k)
        elif isinstance(step, (ir.AddBelief, ir.DelBelief, ir.Achieve, ir.DropGoal)):
            args = _args_expr(src, step, step.atom.args, known, arg_recipe(step.atom.args))
            template = _TEMPLATES[type(step)]  # (a goal step: _ACHIEVE)
            kind = src.const(step.kind) if isinstance(step, ir.AddBelief) else None
            name = src.const(step.atom.name)
            arity = len(step.atom.args)
            goal = f"({name}, a)"
            if isinstance(step, ir.Achieve) and args.isidentifier():  # ground: the goal is a constant too
                goal = src.const((step.atom.name, step.atom.args))
            elif isinstance(step, ir.AddBelief) and step.kind is ir.BeliefKind.SINGLETON:
                template = _SINGLETON_ADD
            ckey = None
            if isinstance(step, ir.Achieve):
                ckey = src.const(canonical((TriggerKind.ACHIEVE._value_, step.atom.name, arity, None)))
            fields = dict(args=args, name=name, arity=arity, k=k, kind=kind, goal=goal, ckey=ckey, stale="")
            if isinstance(step, ir.DelBelief):
                fields["bucket"] = f"kb._buckets.get({src.const(bucket_key(step.atom.name, arity))})"
            if template is _SINGLETON_ADD:
                key = bucket_key(step.atom.name, arity)
                fields["bucket"] = f"kb._buckets[{src.const(key)}]"
                if loop:
                    pure = True
                    fields["stale"] = "same = False"
                    if key in hoist:  # the bucket this round's context looked up
                        fields["bucket"] = f"q{hoist[key]} if same else {fields['bucket']}"
            if loop and last:
                _write_tail_self(src, plan, known, ind, dict(fields, emit=emit))
            else:
                _block(w, ind, template, **fields)
        elif isinstance(step, ir.SetStage):
            stage_args = (step.stage,)
            args = _args_expr(src, step, stage_args, known, arg_recipe(stage_args))
            w(f"{ind}eng.set_stage({args}[0])  # R08")
        else:
            raise TypeError(f"not a plan step: {step!r}")
        if loop and not last and not pure:
            w(f"{ind}same = False")
        if not last:
            w(f"{ind}if eng._halted:  # R16")
            w(f"{ind}    return {k + 1} - pc")
    w("        except KeyboardInterrupt:")
    w("            raise  # Ctrl-C, or interrupt() out of blocking user code (R21)")
    w("        except BaseException as exc:  # noqa: BLE001 - R12, SystemExit included")
    w("            now = cur.pc  # one past the step that raised")
    w("            eng._step_failed(cur, cur.plan.steps[now - 1], exc)")
    w("            return now - pc")
    w("        return cur.pc - pc")


# What each kind of step is compiled to ({k}: the step's index; {args}: its
# arguments as an expression of the bindings ``b``).
_ACTION = """\
a = {args}
if obs:
    eng._run_action(cur.plan.steps[{k}], a)
else:
    act = cur.plan.steps[{k}][4]  # this engine's instance
    act._args = a
    act._engine = eng
    act.execute()
"""
_ASYNC_ACTION = """\
eng._run_action(cur.plan.steps[{k}], {args})  # R19: an AsyncAction
"""
# A singleton's commonest update, unobserved: its instance of the same arity
# replaced by other hashable values. KnowledgeBase.add does the same (a
# REPLACED, in place, no event: R04), and so Engine._assert after it; every
# other case is theirs.
_SINGLETON_ADD = """\
a = {args}
kb = eng.kb
old = kb._singletons.get({name})
if obs or old is None or len(old) != {arity} or old == a:
    eng._assert({name}, a, {kind})  # R04
    {stale}
else:
    bucket = {bucket}
    try:
        bucket[a] = a  # first, so that unhashable values change nothing
    except TypeError:
        eng._assert({name}, a, {kind})  # R04
        {stale}
    else:  # R04: replaced, no event (kb.KnowledgeBase.add)
        del bucket[old]
        kb._singletons[{name}] = a
"""
_TEMPLATES = {
    ir.AddBelief: """\
eng._assert({name}, {args}, {kind})  # R04
""",
    # A retraction's commonest case, unobserved: a plain belief that is present, with no +b of
    # it waiting. Engine._retract does the same (the belief removed as KnowledgeBase.discard
    # removes it, its -b queued: R05), and every other case, an unhashable value included.
    ir.DelBelief: """\
a = {args}
kb = eng.kb
bucket = {bucket}
waiting = eng._pending_add.get({name})
try:
    gone = bucket and not obs and {name} not in kb._singletons and not (waiting and a in waiting) and a in bucket
except TypeError:
    gone = False
if gone:
    del bucket[a]
    kb._size -= 1
    eng._eq.append((DEL_SIGN, {name}, a, kb._kinds.get({name}, BELIEF)._value_, None))  # R05
else:
    gone = eng._retract({name}, a)  # R05
if gone and stack:
    eng._cancel_intentions({name}, a, cur)  # R09
""",
    ir.DropGoal: """\
eng._drop_goal({name}, {args})  # R11
return {k} + 1 - pc
""",
}


# A goal step (R10), in pieces: its candidates (the global stage's list
# found by the tuple it is stored under, kb.canonical) ...
_CANDIDATES = """\
stage = eng.stage
plans = eng._cached_candidates  # read as an attribute, then called: CPython specialises that, not a method call of it
plans = plans({ckey} if stage is None else (ACHIEVE_SIGN, {name}, {arity}, stage))
if plans is None:
    plans = eng._library.candidates(ACHIEVE, {name}, {arity}, stage)
"""
# ... chosen by the engine when an observer is attached (PLAN / NO_PLAN) ...
_OBSERVED = """\
chosen = eng._choose(plans, {name}, a, None, {goal})  # R10
if chosen is not None:
    stack.append(chosen)
    return {k} + 1 - pc
"""
# ... else here (Engine._choose unobserved, inline: the first candidate that
# applies, R02, R03; a guard that raises is reported and the plan skipped),
# in the body of a loop over the candidates ``p``.
_APPLIES = """\
try:
    bound = p.applies  # (as above)
    bound = bound(kb, a)
except KeyboardInterrupt:
    raise
except BaseException as exc:  # noqa: BLE001 - R03, R12: the plan is skipped, reported
    eng._guard_raised(p, exc)
    continue
if bound is not None:
    chosen = NEW(INTENTION)  # Intention(p, bound, None, goal), without a call of __init__
    chosen.plan = p
    chosen.bindings = bound
    chosen.pc = 0
    chosen.trigger = None
    chosen.goal = {goal}
    stack.append(chosen)
    return {k} + 1 - pc
"""
_NO_PLAN = "eng._no_plan_for_goal(cur.plan.steps[{k}], cur, a)\n"
_TEMPLATES[ir.Achieve] = ("a = {args}\n" + _CANDIDATES + "if obs:\n" + _indent(_OBSERVED, "    ")
                          + "else:  # Engine._choose unobserved, inline (below)\n    kb = eng.kb\n    for p in plans:\n"
                          + _indent(_APPLIES, "        ") + _NO_PLAN)


def _write_tail_self(src: PlanSource, plan: ir.Plan, known: _Bound, ind: str, fields: dict) -> None:
    """The last step of a plan that achieves its own goal (:func:`_tail_self_call`), a round of ``run``'s loop.

    The goal step of the templates above, but for the candidate that is this
    very plan: its context is written out here (``applies``' code, flat) and,
    when it holds, its intention is this one again (R07), its bindings laid
    over the old ones in place when their names are known (those of the
    context, then of the body's statements, as a fresh ``applies`` dict has
    them). The body's next round then runs in this call: ``pc`` less the
    body's length, so that each return still says how many steps this call
    ran. It returns where the engine would take over: after about 256 steps
    (the engine looks up between chunks of 256, R18, R21), or when halted
    (R16). Observed, or for any other candidate, it is the templates' goal
    step, which returns to the engine.

    R07 pops the intention before this step runs. Unobserved, nothing but
    this step's own code can see IS meanwhile, so it is popped (``up``: not
    yet) only before code that could: another candidate's ``applies``, a
    guard's own code, a report; when this plan applies again, the intention
    stays where it is, as a pop and a push of it would leave it. (The
    written-out context only compares values and reads the KB.)
    """
    w = src.lines.append
    n = len(plan.body)
    k = fields["k"]
    pop = "if up:\n    stack.pop()  # R07, before anything could see IS\n    up = False\n"
    w(f"{ind}a = {fields['args']}")
    w(f"{ind}if obs:")
    w(f"{ind}    stack.pop()  # R07: popped before its last step runs")
    w(f"{ind}    {fields['emit']}")
    _block(w, ind + "    ", _CANDIDATES + _OBSERVED + _NO_PLAN + "break\n", **fields)
    w(f"{ind}if not same:  # else the candidates and buckets looked up in the round before hold")
    _block(w, ind + "    ", _CANDIDATES, **fields)
    w(f"{ind}    kb = eng.kb")
    hoisted: dict = {}
    at_lookups = len(src.lines)
    w(f"{ind}up = True  # this intention is still on IS: R07's pop is put off (see codegen._write_tail_self)")
    w(f"{ind}for p in plans:")
    i1 = ind + "    "
    w(f"{i1}if p is me:  # this plan again: its context (applies, written out) ...")
    i2 = i1 + "    "
    w(f"{i2}try:")
    at = len(src.lines)
    bound, _inner, loops = _write_context(src, plan, "a", i2 + "    ", flat=True, before=pop, hoisted=hoisted)
    _leave_loops(w, loops)
    if hoisted:
        src.lines[at_lookups:at_lookups] = [f"{ind}    buckets = kb._buckets"] + [
            f"{ind}    q{n} = buckets.get({src.const(key)})" for key, n in hoisted.items()]
    if all(line.lstrip().startswith("#") for line in src.lines[at:]):
        w(f"{i2}    pass")
    w(f"{i2}except KeyboardInterrupt:")
    _block(w, i2 + "    ", pop + "raise\n")
    w(f"{i2}except BaseException as exc:  # noqa: BLE001 - R03, R12: the plan is skipped, reported")
    _block(w, i2 + "    ", pop + "eng._guard_raised(p, exc)\ncontinue\n")
    src.comment(lambda: f"{i2}# ... holds: this intention again, with the new bindings (R07: IS as deep as before)")
    later = [t for t in dict.fromkeys(known.assigned) if t not in bound]
    if not known.opaque and (bound or later):
        w(f"{i2}if len(b) == {len(bound) + len(later)}:  # the bindings of the context, then of the statements")
        for name in bound:
            w(f"{i2}    b[{name!r}] = {_local(name)}")
        for name in later:
            w(f"{i2}    del b[{name!r}]")
        w(f"{i2}else:")
        w(f"{i2}    b = cur.bindings = {_dict_of(bound)}")
    else:
        w(f"{i2}b = cur.bindings = {_dict_of(bound)}")
    w(f"{i2}cur.pc = 0")
    w(f"{i2}cur.trigger = None")
    w(f"{i2}cur.goal = {fields['goal']}")
    w(f"{i2}if not up:")
    w(f"{i2}    stack.append(cur)")
    w(f"{i2}same = up  # up: nothing but this code ran since the look-ups")
    w(f"{i2}if pc < -256 or eng._halted:")
    w(f"{i2}    return {k} + 1 - pc")
    w(f"{i2}pc -= {n}")
    w(f"{i2}break")
    _block(w, i1, pop + _APPLIES, **fields)
    w(f"{ind}else:")
    _block(w, ind + "    ", pop + _NO_PLAN + "break\n", **fields)


def _hoisted_queries(plan: ir.Plan) -> dict:
    """``{bucket key: n}``: the buckets :func:`_write_tail_self` looks up for ``plan``'s context (query ``n``)."""
    hoisted: dict = {}
    _write_context(PlanSource(comments=False), plan, "a", "", flat=True, hoisted=hoisted)
    return hoisted


def _tail_self_call(plan: ir.Plan) -> bool:
    """True when ``plan`` is a goal plan whose last step achieves a goal of its own trigger's name and arity.

    Its ``run`` is then a loop (:func:`_write_tail_self`): a recursion such as W1's
    count runs on in one call, without returning to the engine each round.
    """
    t = plan.trigger
    last = plan.body[-1] if plan.body else None
    return (t.kind is TriggerKind.ACHIEVE and isinstance(last, ir.Achieve)
            and last.atom.name == t.atom.name and len(last.atom.args) == len(t.atom.args))


def _block(w: Any, ind: str, template: str, **fields: Any) -> None:
    """Write ``template`` filled with ``fields``, each line indented by ``ind``."""
    for line in template.format(**fields).splitlines():
        if line.strip():  # (a field left empty)
            w(ind + line)


def _write_statement(src: PlanSource, step: ir.Statement, namespace: dict, known: _Bound, ind: str,
                     stale: str = "") -> bool:
    """Write the statement (R13); True when it is written out as a pure expression (``stale``: written in its fallback)."""
    w = src.lines.append
    run, assigned, stored = statement_parts(step, namespace)
    if assigned is not None:
        target, (fn, params, shadows) = assigned
        if all(p in known.surely for p in params) and not any(s in known.maybe for s in shadows):
            # `Var = <expr>`, its variables bound: the fast form (pyexec._fast_form).
            # The bindings are this intention's own (chosen fresh, copied for traces).
            label = lambda: f"the right-hand side of {step} as a function of {', '.join(params) or 'nothing'}"  # noqa: E731
            call = f"{src.const(fn, label)}({', '.join(f'b[{p!r}]' for p in params)})"
            inline = _inline(src, fn, lambda name: f"b[{name!r}]")
            if inline is None:
                w(f"{ind}b[{target!r}] = {call}  # R13")
            else:  # a pure expression, written out (pyexec.pure_expression)
                w(f"{ind}try:")
                w(f"{ind}    r = {inline}")
                w(f"{ind}except Exception:  # again as a call, so that the failure is reported at the statement's own line (R12)")
                if stale:
                    w(f"{ind}    {stale}")
                w(f"{ind}    r = {call}")
                w(f"{ind}b[{target!r}] = r  # R13")
            known.surely.add(target)
            known.maybe.add(target)
            known.assigned.append(target)
            return inline is not None
        w(f"{ind}b = cur.bindings = {src.const(run, lambda: f'{step} run over the module (R13)')}(b)  # R13")
        known.surely.add(target)  # it assigned or raised
        known.maybe.add(target)
        known.opaque = True
        return False
    w(f"{ind}b = cur.bindings = {src.const(run, lambda: f'{step} run over the module (R13)')}(b)  # R13")
    known.surely.difference_update(stored)
    known.maybe.update(stored)
    known.opaque = True
    return False


# ---------------------------------------------------------------- building


def build(plan: ir.Plan) -> tuple[Any, Any]:
    """``(applies, run)`` for ``plan``: its module generated, compiled (or found in the cache) and made."""
    src = plan_source(plan, comments=False)
    code_text = src.code()
    code = _CODE.get(code_text)
    if code is None:
        code = _compile_module(code_text)
    else:
        _stats["hits"] += 1
    make = types.FunctionType(code, _GLOBALS, "make")
    return make(tuple(src.consts))


def _compile_module(code_text: str) -> types.CodeType:
    """Compile one plan module and keep its ``make`` in the cache."""
    _stats["misses"] += 1
    if len(_CODE) >= _CODE_MAX:
        _CODE.clear()
    module = compile(code_text, GENERATED_FILE, "exec")
    code = _CODE[code_text] = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    return code


def cache_info() -> dict[str, int]:
    """How many plan modules were compiled (misses), found compiled (hits), and are held (size)."""
    return {"hits": _stats["hits"], "misses": _stats["misses"], "size": len(_CODE)}


def compile_program(program: ir.Program) -> tuple[str, str]:
    """``(source, summary)``: every plan's module, in program order, and one line on what was compiled.

    Each module is also compiled (so a plan the generator gets wrong is
    found here, not at run time) and kept in the cache.
    """
    parts = []
    shapes = set()
    for n, plan in enumerate(program.plans, 1):
        src = plan_source(plan)
        code_text = src.code()
        shapes.add(code_text)
        if code_text not in _CODE:
            _compile_module(code_text)
        parts.append(f"# ---- plan {n} of {len(program.plans)}\n" + src.text())
    plans = len(program.plans)
    summary = (f"# {plans} plan{'s' if plans != 1 else ''} compiled to Python, "
               f"{len(shapes)} distinct module{'s' if len(shapes) != 1 else ''}")
    return "\n".join(parts), summary
