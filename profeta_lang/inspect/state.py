"""JSON-able views of one engine, what the inspector's page shows: plans, queue, intentions, timers, sensors, decisions.

Every function here reads a live engine, so it runs on the engine's own
thread (the :class:`~profeta_lang.inspect.watch.Watch` calls them at the end
of a cycle, or a paused inspector's caller while no run thread runs); what
they return is plain dicts, lists, strings and numbers, never a reference
into the engine, so the server's thread may read it at any time.

They read some of the engine's private state (the event queue with each
event's sender, the waiting intentions, the sensors' failure counts): the
inspector is a debugger, and the engine keeps no public copy of these (that
would cost every run, R15's "pays nothing").
"""

from __future__ import annotations

from typing import Any

from ..core import ir
from ..core.faults import describe
from ..core.ir import TriggerKind
from ..core.terms import format_term, match_args
from ..engine.queues import event_view
from ..views.trace import plan_text, step_text

__all__ = ["PlanIndex", "belief_key", "belief_entry", "belief_item", "event_items", "intention_items",
           "timer_items", "sensor_items", "action_items", "flying", "explain", "MAX_EVENTS"]

#: The most queued events a frame keeps (a flood of events would otherwise cost every cycle a copy of it).
MAX_EVENTS = 200

_SIGN = {TriggerKind.ADD: "+", TriggerKind.DEL: "-", TriggerKind.ACHIEVE: "", TriggerKind.FAIL: "-"}


def _span(span: ir.Span | None) -> tuple[str | None, int | None]:
    return (span.file, span.line) if span is not None else (None, None)


class PlanIndex:
    """The engine's plans by id (their place in program order) and by trigger, with their texts made once.

    A plan's id is its compiled plan's ``order``, which the page uses to name
    it (breakpoints, candidates, intention frames). The index follows plans
    added later (the REPL's way): :meth:`refresh` when the library grew.
    """

    def __init__(self, engine: Any):
        self._engine = engine
        self._size = -1
        self.by_id: dict[int, Any] = {}  # id -> CompiledPlan
        self.by_ir: dict[int, int] = {}  # id(ir.Plan) -> id (the ir.Plan is kept alive by the library)
        self.by_trigger: dict[tuple, list] = {}  # (TriggerKind, name, arity) -> [CompiledPlan] in program order
        self.info: dict[int, dict] = {}  # id -> {"text", "file", "line"}
        self.refresh()

    def refresh(self) -> None:
        """Index the library again when it changed size (a plan was added)."""
        library = self._engine._library
        if len(library) == self._size:
            return
        self._size = len(library)
        self.by_id.clear()
        self.by_ir.clear()
        self.by_trigger.clear()
        for c in library.compiled():
            self.by_id[c.order] = c
            self.by_ir[id(c.plan)] = c.order
            t = c.plan.trigger
            self.by_trigger.setdefault((t.kind, t.atom.name, t.atom.arity), []).append(c)
            if c.order not in self.info:
                file, line = _span(c.plan.span)
                self.info[c.order] = {"text": plan_text(c.plan), "file": file, "line": line}

    def id_of(self, plan: ir.Plan) -> int | None:
        """The id of an IR plan (as a PLAN trace event names it), or None."""
        pid = self.by_ir.get(id(plan))
        if pid is None:
            self.refresh()
            pid = self.by_ir.get(id(plan))
        return pid

    def describe(self, c: Any) -> dict:
        """``{"id", "text", "file", "line", "stage", "trigger"}`` of a compiled plan, for ``static()``."""
        p = c.plan
        file, line = _span(p.span)
        body = ", ".join(step_text(s) for s in p.body)
        t = p.trigger
        return {"id": c.order, "text": f"{plan_text(p)} >> [{body}]", "file": file, "line": line, "stage": p.stage,
                "trigger": f"{_SIGN[t.kind]}{t.atom.name}/{t.atom.arity}"}


# ---------------------------------------------------------------- beliefs


def belief_key(name: str, args: tuple, kind: ir.BeliefKind) -> Any:
    """A belief's key in the inspector's mirror (see :mod:`.timeline`)."""
    if kind is ir.BeliefKind.SINGLETON:
        return name
    try:
        hash(args)
        return (name, args)
    except TypeError:
        from ..core.terms import freeze_args

        return (name, freeze_args(args))


def belief_entry(name: str, args: tuple, kind: ir.BeliefKind, sender: str | None = None) -> tuple:
    """A belief as the mirror holds it: ``(name, args, kind value, sender)``; its text is made when read."""
    return (name, args, kind.value, sender)


def belief_text(entry: tuple) -> str:
    """``pose(3.0, 4.0, 90)``."""
    return str(ir.Atom(entry[0], entry[1]))


def belief_item(entry: tuple, changed: str | None) -> dict:
    """One belief as the page shows it."""
    return {"name": entry[0], "text": belief_text(entry), "kind": entry[2], "sender": entry[3], "changed": changed}


# ---------------------------------------------------------------- the queue, the intentions


def event_items(engine: Any, limit: int = MAX_EVENTS) -> list[dict]:
    """The live queued events, oldest first (at most ``limit``), each with the peer that raised it (R23)."""
    out = []
    for item in engine._eq:
        if not engine._live(item):
            continue
        out.append({"text": str(event_view(item)), "sender": item[4]})
        if len(out) >= limit:
            break
    return out


def _bindings(bindings: dict) -> dict[str, str]:
    return {k: format_term(v) for k, v in bindings.items() if not k.startswith("_")}


def _frame(intention: Any, plans: PlanIndex) -> dict:
    c = intention.plan
    info = plans.info.get(c.order)
    if info is None:
        plans.refresh()
        info = plans.info.get(c.order) or {"text": plan_text(c.plan), "file": None, "line": None}
    body = c.plan.body
    pc = intention.pc
    here = step_text(body[pc], intention.bindings) if 0 <= pc < len(body) else ""
    return {"plan": c.order, "text": info["text"], "file": info["file"], "line": info["line"], "step": pc,
            "step_text": here, "bindings": _bindings(intention.bindings)}


def intention_items(engine: Any, plans: PlanIndex) -> list[dict]:
    """IS as one intention (id 0, bottom first), then each intention that waits (id: its wait's number, R24)."""
    out = []
    if engine._is:
        out.append({"id": 0, "frames": [_frame(i, plans) for i in engine._is], "waiting": None})
    if engine._waiting:
        from ..engine.waits import WaitingIntention

        for seq, w in engine._waiting.items():
            view = WaitingIntention(w)
            out.append({"id": int(seq), "frames": [_frame(i, plans) for i in view.intentions],
                        "waiting": {"for": view.waiting_for, "until": view.until}})
    return out


# ---------------------------------------------------------------- timers, sensors, actions


def timer_items(engine: Any) -> list[dict]:
    """The timers waiting, soonest first (R17)."""
    return [{"name": str(ir.Atom(name, args)) if args else name, "due": due, "every": period}
            for due, name, args, period in engine.timers()]


def sensor_items(engine: Any, last: dict[str, str]) -> list[dict]:
    """Each sensor: its last reading (``last``: sensor name -> text), whether it fails and how often (R22)."""
    faults = engine._sensor_faults
    out = []
    for sensor in engine.sensors:
        name = type(sensor).__name__
        fault = faults.get(id(sensor)) if faults else None
        out.append({"name": name, "last": last.get(name), "failing": fault is not None,
                    "failures": int(fault[0]) if fault is not None else 0})
    return out


def action_items(engine: Any) -> list[dict]:
    """The awaited actions in flight (R25): what an intention waits for with ``wait(action(...))``."""
    if not engine._waiting:
        return []
    return [{"name": getattr(w.action, "name", type(w.action).__name__), "since": w.since, "awaited": True}
            for w in engine._waiting.values() if w.action is not None]


def flying(engine: Any) -> list[dict]:
    """The AsyncActions running on the engine's workers that no intention awaits (R19), as they are now.

    The engine keeps them while it is observed, under its ``_async_lock``: safe
    to read from any thread (the workers change them as actions end, between cycles too).
    """
    if not engine._in_flight or engine._async_lock is None:
        return []
    with engine._async_lock:
        running = list(engine._in_flight.values())
    # (an awaited action runs on a worker too: action_items lists it, as awaited)
    return [{"name": name, "since": since, "awaited": False} for name, since, awaited in running if not awaited]


# ---------------------------------------------------------------- the decision


def explain(engine: Any, event: Any, plans: PlanIndex, chosen: int | None) -> dict:
    """Why each plan with the event's trigger did or did not apply: the decision the page shows.

    Every plan with the trigger (sign, name, arity), in any stage, in program
    order, gets a verdict: ``other stage``, ``no match`` (the trigger's
    arguments), ``context false``, ``guard raised: ...``, ``chosen`` (the
    plan the engine chose) or ``applies`` (it would have, but an earlier one
    was chosen). Explaining evaluates the candidates' contexts a second time
    (the engine evaluated them to choose): a guard with side effects sees a
    second call. It runs only while an inspector is attached, on the engine's
    thread, right when the engine has chosen (the PLAN or NO_PLAN trace
    event), so the KB is the one the choice saw (``source(Sender)`` of a
    message included, R23).
    """
    plans.refresh()
    kind, name, args = event.kind, event.name, event.args
    stage = engine.stage
    kb = engine.kb
    out = []
    for c in plans.by_trigger.get((kind, name, len(args)), ()):
        info = plans.info[c.order]
        if c.order == chosen:
            verdict = "chosen"
        elif c.plan.stage is not None and c.plan.stage != stage:
            verdict = "other stage"
        else:
            try:
                matched = match_args(c.trigger_args, args, {})
            except Exception:  # noqa: BLE001 - a pattern the plain matcher does not know: let applies say
                matched = {}
            if matched is None:
                verdict = "no match"
            else:
                try:
                    verdict = "context false" if c.applies(kb, args) is None else "applies"
                except KeyboardInterrupt:
                    raise
                except BaseException as exc:  # noqa: BLE001 - a guard's fault, as the engine takes it (R03)
                    verdict = f"guard raised: {describe(exc)}"
        out.append({"plan": c.order, "text": info["text"], "file": info["file"], "line": info["line"],
                    "verdict": verdict})
    return {"event": str(event), "candidates": out}
