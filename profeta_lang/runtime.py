"""Run-time forms of the IR: compiled plans, the plan library, events and intentions.

The engine never interprets IR nodes on its hot path. Each :class:`ir.Plan`
is compiled once into a :class:`CompiledPlan` whose steps are small tuples
``(opcode, ...)`` and whose argument lists are either reused constant tuples
or recipes for substitution.
"""

from __future__ import annotations

import operator
from typing import Any

from . import ir
from .ir import TriggerKind
from .pyexec import fast_arguments, guard_fast_form, statement_runner
from .terms import Var, freeze_args, match_args

__all__ = [
    "Op",
    "CompiledPlan",
    "PlanLibrary",
    "Event",
    "Intention",
    "Unground",
    "substitute",
]


class Op:
    """Opcodes of compiled body steps (plain ints: the dispatch is on the hot path)."""

    ACTION = 0
    ADD = 1
    DEL = 2
    ACHIEVE = 3
    DROP = 4
    SET_STAGE = 5
    STATEMENT = 6


class Unground(Exception):
    """A body argument is an unbound variable or ``_`` (R14)."""

    def __init__(self, var: str, position: int):
        super().__init__(var, position)
        self.var = var
        self.position = position


def _recipe(args: tuple) -> Any:
    """None when ``args`` hold no variable (reuse them as they are), else ``subst(bindings) -> args``.

    The function does what :func:`substitute` does, specialised on where the
    variables are; on a missing binding it lets :func:`substitute` raise.
    """
    if not any(type(a) is Var for a in args):
        return None
    if any(type(a) is Var and a.name == "_" for a in args):
        return lambda bindings: substitute(args, bindings)  # raises Unground (R14)
    if all(type(a) is Var for a in args):
        names = tuple(a.name for a in args)
        if len(names) == 1:
            (only,) = names

            def one(bindings: dict) -> tuple:
                try:
                    return (bindings[only],)
                except KeyError:
                    return substitute(args, bindings)

            return one
        get = operator.itemgetter(*names)

        def each(bindings: dict) -> tuple:
            try:
                return get(bindings)
            except KeyError:
                return substitute(args, bindings)

        return each
    positions = tuple((i, a.name) for i, a in enumerate(args) if type(a) is Var)

    def mixed(bindings: dict) -> tuple:
        out = list(args)
        try:
            for i, name in positions:
                out[i] = bindings[name]
        except KeyError:
            return substitute(args, bindings)
        return tuple(out)

    return mixed


def _open_recipe(args: tuple) -> Any:
    """Like :func:`_recipe`, but an unbound variable (or ``_``) becomes the wildcard ``ANY``, not a failure.

    For the built-ins that send messages: an ``ask`` leaves arguments open
    (the action itself refuses them in the other performatives, R14).
    """
    if not any(type(a) is Var for a in args):
        return None
    from .messaging import ANY

    positions = tuple((i, a.name) for i, a in enumerate(args) if type(a) is Var)

    def open_args(bindings: dict) -> tuple:
        out = list(args)
        for i, name in positions:
            out[i] = bindings.get(name, ANY) if name != "_" else ANY
        return tuple(out)

    return open_args


def substitute(args: tuple, bindings: dict) -> tuple:
    """``args`` with every variable replaced by its binding; raises :class:`Unground` (R14)."""
    out = []
    for i, a in enumerate(args):
        if type(a) is Var:
            try:
                if a.name == "_":
                    raise KeyError
                out.append(bindings[a.name])
            except KeyError:
                raise Unground(a.name, i) from None
        else:
            out.append(a)
    return tuple(out)


class CompiledPlan:
    """A plan ready to run: trigger pattern, context items and opcode steps."""

    __slots__ = (
        "plan",
        "order",
        "trigger_args",
        "trigger_simple",
        "context",
        "solve",
        "applies",
        "steps",
        "namespace",
        "length",
    )

    def __init__(self, plan: ir.Plan, order: int):
        self.plan = plan
        self.order = order
        self.namespace = plan.namespace
        self.trigger_args = plan.trigger.atom.args
        shared = _SHARED.get(id(plan))
        if shared is None or shared[0] is not plan:
            shared = _share(plan, self)
        _, self.trigger_simple, self.context, self.solve, self.applies, steps = shared
        # Each compiled plan has its own action instances (an engine sets their
        # arguments before execute()); everything else is shared.
        self.steps = tuple(_own_action(s) if s[0] == Op.ACTION else s for s in steps)
        self.length = len(self.steps)

    def _compile(self) -> tuple:
        plan = self.plan
        targs = self.trigger_args
        # A trigger whose arguments are distinct named variables binds by zip.
        names = [a.name for a in targs if type(a) is Var]
        self.trigger_simple = len(names) == len(targs) and "_" not in names and len(set(names)) == len(names)
        self.context = tuple(_compile_context(c) for c in plan.context)
        # The context as one function of (kb, bindings), specialised on which
        # variables are bound where: the trigger binds all of its own (R03).
        trigger_vars = {a.name for a in targs if type(a) is Var and a.name != "_"}
        self.solve = compile_context(plan.context, trigger_vars)
        self.applies = _applies(self)
        steps = tuple(_compile_step(s, plan.namespace) for s in plan.body)
        return (plan, self.trigger_simple, self.context, self.solve, self.applies, steps)


# id(ir.Plan) -> (plan, trigger_simple, context, solve, applies, steps): what
# compiling a plan makes holds no engine state, so engines loading the same
# plans (many agents of one program) share it instead of making thousands of
# closures each. Bounded: cleared when full.
_SHARED: dict[int, tuple] = {}
_SHARED_MAX = 100_000


def _share(plan: ir.Plan, compiled: CompiledPlan) -> tuple:
    if len(_SHARED) >= _SHARED_MAX:
        _SHARED.clear()
    shared = _SHARED[id(plan)] = compiled._compile()
    return shared


def _own_action(step: tuple) -> tuple:
    impl = step[1].impl
    return (step[0], step[1], step[2], step[3], impl.__new__(impl), step[5])


def _compile_context(item: ir.ContextItem) -> tuple:
    if isinstance(item, ir.Guard):
        return (True, item)
    atom = item.atom
    var_names = tuple({a.name for a in atom.args if type(a) is Var})
    has_anon = any(type(a) is Var and a.name == "_" for a in atom.args)
    return (False, atom.name, atom.args, len(atom.args), var_names, has_anon)


def _applies(plan: CompiledPlan) -> Any:
    """``applies(kb, args) -> bindings | None``: trigger match (R02) then context (R03).

    Only a guard can raise, and the exception goes to the caller (R12).
    """
    solve = plan.solve
    pattern = plan.trigger_args
    if plan.trigger_simple:
        names = tuple(a.name for a in pattern)
        if solve is _solved:  # no context: the trigger's bindings are the answer
            if not names:
                return lambda kb, args: {}
            if len(names) == 1:
                (only,) = names
                return lambda kb, args: {only: args[0]}
            return lambda kb, args: dict(zip(names, args))
        if not names:
            return lambda kb, args: solve(kb, {})
        return lambda kb, args: solve(kb, dict(zip(names, args)))

    def applies(kb: Any, args: tuple) -> dict | None:
        bindings = match_args(pattern, args, {})
        return None if bindings is None else solve(kb, bindings)

    return applies


def _solved(kb: Any, bindings: dict) -> dict:
    return bindings


def compile_context(items: tuple, bound: set[str]) -> Any:
    """``items`` (R03) as ``solve(kb, bindings) -> bindings | None``.

    Left to right with backtracking over the matching beliefs, oldest first;
    the first complete solution's bindings. ``bound`` names the variables
    that ``bindings`` will hold on entry. ``bindings`` must be a fresh dict:
    it is extended in place (a variable a belief query binds is removed
    again when that query runs out of beliefs, so no guard ever sees a value
    left over from a failed branch).
    """
    shapes = []
    for item in items:
        if isinstance(item, ir.Guard):
            shapes.append(("guard", item.evaluate))
            continue
        atom = item.atom
        checks = []  # (position, constant) compared with ==
        same = []  # (position, variable bound before) compared with ==
        new = []  # (position, variable bound here, first occurrence)
        repeat = []  # (position, variable bound earlier in this same pattern)
        for i, a in enumerate(atom.args):
            if type(a) is not Var:
                checks.append((i, a))
            elif a.name == "_":
                continue
            elif a.name in bound:
                same.append((i, a.name))
            elif any(name == a.name for _, name in new):
                repeat.append((i, a.name))
            else:
                new.append((i, a.name))
        if not new and len(checks) + len(same) == len(atom.args):
            shapes.append(("ground", atom.name, tuple(atom.args)))
        else:
            shapes.append(("scan", atom.name, len(atom.args), tuple(checks), tuple(same), tuple(new), tuple(repeat)))
        bound = bound | {name for _, name in new}
    solve = _solved
    for shape in reversed(shapes):
        solve = _context_step(shape, solve)
    return solve


def _context_step(shape: tuple, then: Any) -> Any:
    if shape[0] == "guard":
        evaluate = shape[1]
        fast = guard_fast_form(evaluate)
        if fast is not None:
            return _fast_guard(fast, evaluate, then)
        parts = getattr(evaluate, "eval_parts", None)
        if parts is None:

            def guard(kb: Any, b: dict) -> dict | None:
                return then(kb, b) if evaluate(b) else None

            return guard
        # pyexec's guards: evaluate(b) is eval(code, make_scope(b)); inlined.
        code, make_scope = parts
        if then is _solved:

            def last_guard(kb: Any, b: dict) -> dict | None:
                return b if eval(code, make_scope(b)) else None

            return last_guard

        def eval_guard(kb: Any, b: dict) -> dict | None:
            return then(kb, b) if eval(code, make_scope(b)) else None

        return eval_guard
    if shape[0] == "ground":
        _, name, pattern = shape

        def ground(kb: Any, b: dict) -> dict | None:
            # Ground under the bindings: one hash probe, no scan.
            args = tuple(b[a.name] if type(a) is Var else a for a in pattern)
            return then(kb, b) if kb.contains(name, args) else None

        return ground
    _, name, arity, checks, same, new, repeat = shape
    filtered = bool(checks or same or repeat)
    key = (name, arity)
    if not filtered and len(new) == 1:
        ((pos, var),) = new

        def scan_one(kb: Any, b: dict) -> dict | None:
            bucket = kb._buckets.get(key)  # KnowledgeBase.candidates, inlined
            if not bucket:
                return None
            for values in bucket.values():
                b[var] = values[pos]
                solution = then(kb, b)
                if solution is not None:
                    return solution
            b.pop(var, None)
            return None

        return scan_one

    def scan(kb: Any, b: dict) -> dict | None:
        for values in kb.candidates(name, arity):
            if filtered:
                try:
                    if not (
                        all(c == values[i] for i, c in checks)
                        and all(b[v] == values[i] for i, v in same)
                        and all(values[j] == values[i] for i, v in repeat for j, w in new if w == v)
                    ):
                        continue
                except Exception:  # a comparison that raises is no match (terms.match_args)
                    continue
            for i, v in new:
                b[v] = values[i]
            solution = then(kb, b)
            if solution is not None:
                return solution
        for _, v in new:
            b.pop(v, None)
        return None

    return scan


def _fast_guard(fast: tuple, evaluate: Any, then: Any) -> Any:
    """A guard step through its fast form (pyexec._fast_form): its variables passed as arguments.

    When one of them is unbound the guard runs in its general form, which
    looks the name up in the namespace (or raises, R12).
    """
    fn, params, shadows = fast
    last = then is _solved
    arguments = fast_arguments(params)
    unshadowed = frozenset(shadows).isdisjoint

    def fast_guard(kb: Any, b: dict) -> dict | None:
        # Constants the plan could also bind are looked at first (one C call).
        if shadows and not unshadowed(b):
            return then(kb, b) if evaluate(b) else None
        try:
            values = arguments(b)
        except KeyError:
            return then(kb, b) if evaluate(b) else None
        if fn(*values):
            return b if last else then(kb, b)
        return None

    return fast_guard


def _compile_step(step: ir.Step, namespace: dict) -> tuple:
    if isinstance(step, ir.ActionCall):
        impl = step.impl
        proto = impl.__new__(impl)
        is_async = getattr(impl, "_profeta_async", False)
        recipe = _open_recipe(step.atom.args) if getattr(impl, "_profeta_open_args", False) else _recipe(step.atom.args)
        return (Op.ACTION, step, step.atom.args, recipe, proto, is_async)
    if isinstance(step, ir.AddBelief):
        return (Op.ADD, step, step.atom.args, _recipe(step.atom.args), step.atom.name, step.kind)
    if isinstance(step, ir.DelBelief):
        return (Op.DEL, step, step.atom.args, _recipe(step.atom.args), step.atom.name, step.kind)
    if isinstance(step, ir.Achieve):
        return (Op.ACHIEVE, step, step.atom.args, _recipe(step.atom.args), step.atom.name)
    if isinstance(step, ir.DropGoal):
        return (Op.DROP, step, step.atom.args, _recipe(step.atom.args), step.atom.name)
    if isinstance(step, ir.SetStage):
        args = (step.stage,)
        return (Op.SET_STAGE, step, args, _recipe(args))
    if isinstance(step, ir.Statement):
        return (Op.STATEMENT, step, statement_runner(step, namespace))
    raise TypeError(f"not a plan step: {step!r}")


class PlanLibrary:
    """Plans indexed by (trigger kind, name, arity) and stage.

    ``candidates`` returns, for an event and the current stage, the global
    plans and that stage's plans merged in program order (R02). The merged
    list is built once per key and stage and cached, so selecting a plan
    never looks at plans with another trigger.
    """

    __slots__ = ("_plans", "_index", "_merged", "cached")

    def __init__(self) -> None:
        self._plans: list[CompiledPlan] = []
        # (kind, name, arity) -> {stage or None: [CompiledPlan]}
        self._index: dict[tuple, dict[str | None, list[CompiledPlan]]] = {}
        self._merged: dict[tuple, list[CompiledPlan]] = {}
        # cached((kind's value, name, arity, stage)) -> the list candidates() returns,
        # or None when it has not been built yet: one dict probe, for the
        # engine's hot path (the cache is cleared in place, so this stays valid).
        self.cached = self._merged.get

    def add(self, plan: ir.Plan) -> CompiledPlan:
        """Compile ``plan`` and append it in program order."""
        compiled = CompiledPlan(plan, len(self._plans))
        self._plans.append(compiled)
        t = plan.trigger
        key = (t.kind, t.atom.name, t.atom.arity)
        self._index.setdefault(key, {}).setdefault(plan.stage, []).append(compiled)
        self._merged.clear()
        return compiled

    def clear(self) -> None:
        """Forget every plan."""
        self._plans.clear()
        self._index.clear()
        self._merged.clear()

    def compiled(self) -> list[CompiledPlan]:
        """The compiled plans in program order."""
        return list(self._plans)

    @property
    def plans(self) -> tuple[ir.Plan, ...]:
        """The IR plans in program order."""
        return tuple(c.plan for c in self._plans)

    def stages(self) -> list[str]:
        """Every stage that has plans, in order of first appearance."""
        seen: dict[str, None] = {}
        for c in self._plans:
            if c.plan.stage is not None:
                seen.setdefault(c.plan.stage, None)
        return list(seen)

    def candidates(self, kind: TriggerKind, name: str, arity: int, stage: str | None) -> list[CompiledPlan]:
        """Global + ``stage`` plans for this trigger, in program order."""
        mkey = (kind._value_, name, arity, stage)
        merged = self._merged.get(mkey)
        if merged is None:
            by_stage = self._index.get((kind, name, arity))
            if not by_stage:
                merged = []
            else:
                merged = list(by_stage.get(None, ()))
                if stage is not None and stage in by_stage:
                    merged = sorted(merged + by_stage[stage], key=lambda c: c.order)
            self._merged[mkey] = merged
        return merged

    def __len__(self) -> int:
        return len(self._plans)


class Event:
    """An event in EQ: ``+b``, ``-b`` or a goal to achieve, with the values as raised (R04).

    This is the view given to observers and inspectors (``Engine.events()``);
    the engine queues events as plain tuples (see ``engine._Q_ADD``).
    """

    __slots__ = ("kind", "name", "args", "belief_kind")

    def __init__(self, kind: TriggerKind, name: str, args: tuple, belief_kind: ir.BeliefKind | None = None):
        self.kind = kind
        self.name = name
        self.args = args
        self.belief_kind = belief_kind

    def key(self) -> tuple:
        """The identity of the belief this event is about."""
        return (self.name, freeze_args(self.args))

    def __str__(self) -> str:
        prefix = {TriggerKind.ADD: "+", TriggerKind.DEL: "-", TriggerKind.ACHIEVE: "", TriggerKind.FAIL: "-"}
        return prefix[self.kind] + str(ir.Atom(self.name, self.args))

    def __repr__(self) -> str:
        return f"Event({self})"


class Intention:
    """An entry of IS: a chosen plan, its bindings, where it is, and why it runs.

    ``goal`` is ``(name, args)`` for a goal plan (the goal it achieves, R11,
    R12) and None otherwise; ``trigger`` is the event that chose it, for R09
    (as the engine queued it: a ``(sign, name, args, belief kind)`` tuple).
    """

    __slots__ = ("plan", "bindings", "pc", "trigger", "goal")

    def __init__(self, plan: CompiledPlan, bindings: dict, trigger: tuple | None, goal: tuple | None):
        self.plan = plan
        self.bindings = bindings
        self.pc = 0
        self.trigger = trigger
        self.goal = goal

    def remaining(self) -> tuple:
        """The IR steps still to run."""
        return self.plan.plan.body[self.pc :]

    def __repr__(self) -> str:
        return f"Intention({self.plan.plan.trigger}, pc={self.pc})"
