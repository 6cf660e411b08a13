"""Plans ready to run: each compiled once into a :class:`CompiledPlan`, and the plan library that selection reads.

The engine never interprets IR nodes on its hot path. Each :class:`ir.Plan`
is compiled once into a :class:`CompiledPlan`, whose matcher and body are
Python code generated for it (:mod:`~profeta_lang.engine.codegen`); its steps
in their compiled form are :mod:`~profeta_lang.engine.steps`'. The
:class:`PlanLibrary` indexes plans by trigger and stage (R02); engines that
load one program's plans share one library (:func:`shared_library`).
"""

from __future__ import annotations

import weakref

from ..core import ir
from ..core.ir import TriggerKind
from ..core.kb import canonical
from .codegen import build
from .steps import Op, compile_step, own_action

__all__ = ["CompiledPlan", "PlanLibrary", "shared_library", "no_plans", "belief_kinds"]


class CompiledPlan:
    """A plan ready to run: its generated ``applies`` and ``run`` (:mod:`~profeta_lang.engine.codegen`) and its steps.

    ``applies(kb, args)`` is the trigger's match and the context (R02, R03);
    ``run(engine, intention)`` runs the body from the intention's ``pc``.
    ``steps`` describe the body, one ``(opcode, IR step, ...)`` tuple per
    step, for reports (``recovery.step_label``) and for this engine's
    action instances (``steps[k][4]``).
    """

    __slots__ = ("plan", "order", "trigger_args", "applies", "run", "steps", "namespace", "length")

    def __init__(self, plan: ir.Plan, order: int):
        self.plan = plan
        self.order = order
        self.namespace = plan.namespace
        self.trigger_args = plan.trigger.atom.args
        shared = _SHARED.get(id(plan))
        if shared is None or shared[0] is not plan:
            shared = _share(plan)
        _, self.applies, self.run, steps = shared
        # Each compiled plan has its own action instances (an engine sets their
        # arguments before execute()); everything else is shared.
        self.steps = tuple(own_action(s) if s[0] == Op.ACTION else s for s in steps)
        self.length = len(self.steps)


# id(ir.Plan) -> (plan, applies, run, steps): what compiling a plan makes
# holds no engine state, so engines loading the same plans (many agents of
# one program) share it instead of making thousands of functions each.
# Bounded: cleared when full. (codegen keeps the compiled code of each plan
# shape, so a plan equal to one compiled before is not compiled again.)
_SHARED: dict[int, tuple] = {}


_SHARED_MAX = 100_000


def _share(plan: ir.Plan) -> tuple:
    if len(_SHARED) >= _SHARED_MAX:
        _SHARED.clear()
    applies, run = build(plan)
    steps = tuple(compile_step(s, plan.namespace) for s in plan.body)
    shared = _SHARED[id(plan)] = (plan, applies, run, steps)
    return shared


class PlanLibrary:
    """Plans indexed by (trigger kind, name, arity) and stage.

    ``candidates`` returns, for an event and the current stage, the global
    plans and that stage's plans merged in program order (R02). The merged
    list is built once per key and stage and cached, so selecting a plan
    never looks at plans with another trigger.

    A library made by :func:`shared_library` is ``shared``: many engines
    hold it, and none may change it; an engine copies it (:meth:`copy`)
    before adding a plan of its own.
    """

    __slots__ = ("_plans", "_index", "_merged", "cached", "triggers", "shared", "source", "kinds", "engine_kinds", "evpaths",
                 "__weakref__")

    def __init__(self) -> None:
        self.shared = False
        self.source: tuple = ()  # a shared library: the plans it was made from
        self.kinds: dict = {}  # a shared library: belief name -> the kind its plans give it first (read only)
        # A shared library: the kinds table of every engine that loads it with the default
        # kinds (its kinds and the engine's defaults, read only; made by Engine.load), or None.
        self.engine_kinds: dict | None = None
        self._plans: list[CompiledPlan] = []
        # (kind, name, arity) -> {stage or None: [CompiledPlan]}
        self._index: dict[tuple, dict[str | None, list[CompiledPlan]]] = {}
        self._merged: dict[tuple, list[CompiledPlan]] = {}
        # cached((kind's value, name, arity, stage)) -> the list candidates() returns,
        # or None when it has not been built yet: one dict probe, for the
        # engine's hot path (the cache is cleared in place, so this stays valid).
        self.cached = self._merged.get
        # A trigger kind's value -> the names some plan (of any stage) reacts to with it: an event
        # whose name is not there has no candidate in any stage, known with no key tuple made
        # (the engine's test for the commonest event, a -b nobody handles: W3).
        self.triggers: dict[str, set[str]] = {kind._value_: set() for kind in TriggerKind}
        # Stage -> the event path made for these plans in it (codegen.evpath, made by the engine at a run):
        # a new table whenever the plans change, which each path's guard compares with the one it is in.
        self.evpaths: dict = {}

    def add(self, plan: ir.Plan) -> CompiledPlan:
        """Compile ``plan`` and append it in program order."""
        if self.shared:
            raise RuntimeError("a shared plan library does not change: copy() it first")
        compiled = CompiledPlan(plan, len(self._plans))
        self._plans.append(compiled)
        t = plan.trigger
        key = (t.kind, t.atom.name, t.atom.arity)
        self._index.setdefault(key, {}).setdefault(plan.stage, []).append(compiled)
        self.triggers[t.kind._value_].add(t.atom.name)
        self._merged.clear()
        self.evpaths = {}
        return compiled

    def copy(self) -> PlanLibrary:
        """A library of its own with the same compiled plans (not shared; for copy on write)."""
        other = PlanLibrary()
        other._plans = list(self._plans)
        other._index = {key: {stage: list(plans) for stage, plans in by_stage.items()} for key, by_stage in self._index.items()}
        other.triggers = {sign: set(names) for sign, names in self.triggers.items()}
        return other

    def clear(self) -> None:
        """Forget every plan."""
        if self.shared:
            raise RuntimeError("a shared plan library does not change: copy() it first")
        self._plans.clear()
        self._index.clear()
        self._merged.clear()
        self.evpaths = {}
        for names in self.triggers.values():
            names.clear()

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
            self._merged[canonical(mkey)] = merged  # the key compiled goal steps look it up with (kb.canonical)
        return merged

    def __len__(self) -> int:
        return len(self._plans)


def belief_kinds(plan: ir.Plan) -> list[tuple[str, ir.BeliefKind]]:
    """The (belief name, kind) pairs ``plan`` gives, in order: its trigger's, then its body's ``+b`` / ``-b``.

    An engine takes the first kind it meets for each name (``setdefault``).
    """
    t = plan.trigger
    out = [(t.atom.name, t.belief_kind)] if t.belief_kind is not None else []
    out.extend((step.atom.name, step.kind) for step in plan.body if isinstance(step, (ir.AddBelief, ir.DelBelief)))
    return out


# id(plans tuple) -> a weak reference to the shared library made from it, while
# some engine holds it (the library keeps the tuple alive, so its id is not
# reused meanwhile). A plain dict of references rather than a
# WeakValueDictionary: its get() is Python code, and every engine of a
# many-agent system asks once (W2). The reference's callback drops the entry.
_LIBRARIES: dict[int, weakref.ref] = {}


def _forget_library(ref: weakref.ref, key: int) -> None:
    if _LIBRARIES.get(key) is ref:  # not a newer library made for a tuple with the same id
        del _LIBRARIES[key]


def shared_library(plans: tuple) -> PlanLibrary | None:
    """One library for every engine that loads this very tuple of plans, or None when it cannot be shared.

    Many agents of one program (W2) then hold one index and one set of
    compiled plans instead of a copy each: fewer objects to allocate and far
    fewer for the cyclic GC to walk. Only plans that call no action can be
    shared: the generated code finds the engine's own action instance in the
    compiled plan's steps (``steps[k][4]``), so plans with actions stay per
    engine. The caller must not change the library (its ``shared`` flag says so).
    """
    ref = _LIBRARIES.get(id(plans))
    if ref is not None:
        library = ref()
        if library is not None and library.source is plans:
            return library
    if type(plans) is not tuple or not plans:
        return None
    if any(isinstance(step, ir.ActionCall) or (isinstance(step, ir.Wait) and step.action is not None)
           for plan in plans for step in plan.body):
        return None  # (an awaited action, R25, has its hooks too)
    library = PlanLibrary()
    kinds: dict[str, ir.BeliefKind] = {}
    for plan in plans:
        for name, kind in belief_kinds(plan):
            kinds.setdefault(name, kind)
        library.add(plan)
    library.kinds = kinds
    library.source = plans
    library.shared = True
    key = id(plans)
    _LIBRARIES[key] = weakref.ref(library, lambda ref, key=key: _forget_library(ref, key))
    return library


def no_plans() -> PlanLibrary:
    """A shared library with no plans: what an engine holds until its first plan (copied on write)."""
    library = PlanLibrary()
    library.shared = True
    return library
