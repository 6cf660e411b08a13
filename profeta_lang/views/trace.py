"""Trace renderers: the engine's :class:`~profeta_lang.core.trace.TraceEvent` s as text or JSON lines.

Both are engine observers (``engine.add_observer(TextTrace(stream))``).
:func:`event_record` turns one event into a plain dict of strings and
numbers; :class:`JsonTrace` writes one such dict per line and
:class:`TextTrace` lays the same content out for a person, one line per
event, cycles that did nothing left out. The JSON format is documented in
``docs/trace.md`` and pinned by ``tests/golden/trace``.
"""

from __future__ import annotations

import json
from typing import IO, Any, Callable

from ..core import ir
from ..core.kb import Fact
from ..core.terms import Var, format_term
from ..core.trace import TraceEvent, TraceKind

__all__ = ["TRACE_FORMAT_VERSION", "event_record", "step_text", "plan_text", "where", "TextTrace", "JsonTrace"]

#: Bumped when a field changes meaning or disappears (adding fields does not bump it).
TRACE_FORMAT_VERSION = 1


# ---------------------------------------------------------------- pieces


def where(span: ir.Span | None) -> str | None:
    """``file:line`` of a span, or None."""
    return f"{span.file}:{span.line}" if span is not None else None


def _subst(value: Any, bindings: dict) -> Any:
    if type(value) is Var and value.name in bindings:
        return bindings[value.name]
    return value


def _atom_text(atom: ir.Atom, bindings: dict) -> str:
    return f"{atom.name}({', '.join(format_term(_subst(a, bindings)) for a in atom.args)})"


def step_text(step: Any, bindings: dict | None = None) -> str:
    """A body step as the language writes it, its variables replaced by their values."""
    b = bindings or {}
    if isinstance(step, (ir.AddBelief,)):
        return "+" + _atom_text(step.atom, b)
    if isinstance(step, (ir.DelBelief, ir.DropGoal)):
        return "-" + _atom_text(step.atom, b)
    if isinstance(step, (ir.ActionCall, ir.Achieve)):
        return _atom_text(step.atom, b)
    if isinstance(step, ir.SetStage):
        return f"set_stage({format_term(_subst(step.stage, b))})"
    if isinstance(step, ir.Wait):
        parts = []
        if step.event is not None:
            parts.append(("+" if step.event.kind is ir.TriggerKind.ADD else "-") + _atom_text(step.event.atom, b))
        elif step.action is not None:
            parts.append(_atom_text(step.action.atom, b))
        if step.timeout is not None:
            parts.append(format_term(_subst(step.timeout, b)))
        return f"wait({', '.join(parts)})"
    return str(step)


def plan_text(plan: ir.Plan) -> str:
    """A plan's head: trigger and context (the body is left out)."""
    text = str(plan.trigger)
    if plan.context:
        text += " / " + " & ".join(str(c) for c in plan.context)
    return text


def _bindings(bindings: dict) -> dict[str, str]:
    return {k: format_term(v) for k, v in bindings.items() if not k.startswith("_")}


def _fact_text(fact: Fact) -> str:
    return str(fact)


def _change_texts(result: Any) -> list[str]:
    """What a sensor returned, as ``+b(...)`` / ``-b(...)`` texts."""
    if isinstance(result, (list, tuple)):
        out: list[str] = []
        for item in result:
            out.extend(_change_texts(item))
        return out
    change = getattr(result, "belief", None)
    kind = getattr(result, "kind", None)
    if change is not None and kind in (ir.TriggerKind.ADD, ir.TriggerKind.DEL):
        return [("+" if kind is ir.TriggerKind.ADD else "-") + _value_atom(change)]
    if isinstance(kind, ir.BeliefKind):
        return ["+" + _value_atom(result)]
    return [repr(result)]


def _value_atom(value: Any) -> str:
    name = getattr(value, "name", None)
    args = getattr(value, "args", None)
    if isinstance(name, str) and isinstance(args, tuple):
        return str(ir.Atom(name, args))
    return repr(value)


def _input_text(op: str, atom: Any) -> str:
    prefix = {"add": "+", "del": "-", "achieve": "!"}.get(op, op + " ")
    return prefix + str(atom)


# ---------------------------------------------------------------- records


def event_record(ev: TraceEvent) -> dict[str, Any]:
    """One trace event as a JSON-ready dict: ``cycle``, ``time``, ``kind`` and the kind's fields."""
    rec: dict[str, Any] = {"cycle": ev.cycle, "time": ev.time, "kind": ev.kind.value}
    d = ev.data
    k = ev.kind
    if k is TraceKind.INPUT:
        op = d.get("op")
        rec["op"] = op
        rec["atom"] = str(d.get("atom"))
        bk = d.get("belief_kind")
        if op != "achieve" and isinstance(bk, ir.BeliefKind):
            rec["belief_kind"] = bk.value
        if d.get("source"):
            rec["source"] = d["source"]
    elif k in (TraceKind.SEND, TraceKind.RECEIVE):
        msg = d["message"]
        rec.update({"id": msg.id, "from": msg.sender, "to": msg.receiver, "message": msg.describe()})
        if msg.reply_to:
            rec["reply_to"] = msg.reply_to
        if k is TraceKind.RECEIVE:
            rec["accepted"] = bool(d.get("accepted", True))
        else:
            rec["delivered"] = bool(d.get("delivered", True))
    elif k is TraceKind.OUTPUT:
        args = tuple(d.get("args", ()))
        rec.update({"via": d.get("via"), "op": d.get("op"), "to": d.get("to"), "action": str(ir.Atom(d.get("name", "?"), args))})
    elif k is TraceKind.SENSOR:
        rec["sensor"] = d.get("sensor")
        rec["changes"] = _change_texts(d.get("result"))
        if d.get("queued"):
            rec["queued"] = True
    elif k is TraceKind.EVENT:
        rec["event"] = str(d.get("event"))
    elif k is TraceKind.PLAN:
        plan: ir.Plan = d["plan"]
        rec["plan"] = plan_text(plan)
        rec["at"] = where(plan.span)
        rec["stage"] = plan.stage
        rec["for"] = str(d.get("event"))
        rec["bindings"] = _bindings(d.get("bindings") or {})
    elif k is TraceKind.NO_PLAN:
        rec["event"] = str(d.get("event"))
    elif k is TraceKind.STEP:
        step = d.get("step")
        rec["step"] = step_text(step, d.get("bindings"))
        rec["at"] = where(ir.step_span(step)) if step is not None else None
        plan = d.get("plan")
        rec["plan"] = str(plan.trigger) if plan is not None else None
    elif k in (TraceKind.BELIEF_ADDED, TraceKind.BELIEF_REPLACED, TraceKind.BELIEF_REMOVED):
        fact: Fact = d["fact"]
        rec["belief"] = _fact_text(fact)
        rec["belief_kind"] = fact.kind.value
        if k is TraceKind.BELIEF_REMOVED:
            rec["silent"] = bool(d.get("silent"))
    elif k is TraceKind.EVENT_CANCELLED:
        rec["event"] = str(d.get("event"))
    elif k in (TraceKind.WAIT, TraceKind.RESUME):
        rec["waiting_for"] = d.get("waiting_for")
        plan = d.get("plan")
        rec["plan"] = str(plan.trigger) if plan is not None else None
        if k is TraceKind.WAIT:
            rec["until"] = d.get("until")
        else:
            rec["reason"] = d.get("reason")
            rec["bindings"] = _bindings(d.get("bindings") or {})
    elif k is TraceKind.INTENTIONS_DROPPED:
        rec["count"] = d.get("count")
        rec["reason"] = d.get("reason")
    elif k is TraceKind.STAGE:
        rec["old"] = d.get("old")
        rec["new"] = d.get("new")
    elif k in (TraceKind.FAILURE, TraceKind.WARNING):
        diag = d.get("diagnostic")
        span = getattr(diag, "span", None)
        rec["message"] = getattr(diag, "message", str(diag))
        rec["at"] = str(span) if span is not None else None
        goal = d.get("goal")
        if k is TraceKind.FAILURE:
            rec["goal"] = str(ir.Atom(*goal)) if goal else None
    return rec


# ---------------------------------------------------------------- text

_LABEL = 6
#: Why a waiting intention goes on (R24, R25), as a trace line says it.
_RESUMED = {"event": "the event came", "time": "its time is up", "ended": "the action ended",
            "failed": "the action failed", "timeout": "timed out", "dropped": "its goal was dropped"}


def _line(label: str, text: str) -> str:
    return f"  {label:<{_LABEL}}{text}".rstrip()


def text_lines(rec: dict[str, Any]) -> list[str]:
    """The human-readable line(s) for one record (``cycle`` records give none)."""
    k = rec["kind"]
    if k == "input":
        text = _input_text(rec["op"], rec["atom"])
        source = {"action": " (sent by an action)", "timer": " (a timer)"}.get(rec.get("source") or "", "")
        return [_line("input", text + source)]
    if k == "send":
        to = rec["to"] if rec["to"] is not None else "everyone"
        note = "" if rec.get("delivered", True) else "  (nobody took it)"
        return [_line("send", f"{rec['message']} to {to}  [{rec['id']}]{note}")]
    if k == "receive":
        note = "" if rec.get("accepted", True) else "  (not accepted: dropped)"
        return [_line("recv", f"{rec['message']} from {rec['from']}  [{rec['id']}]{note}")]
    if k == "sensor":
        return [_line("sense", f"{rec['sensor']}: {', '.join(rec['changes'])}")]
    if k == "event":
        return [_line("event", rec["event"])]
    if k == "plan":
        bind = "  " + ", ".join(f"{n}={v}" for n, v in rec["bindings"].items()) if rec["bindings"] else ""
        return [_line("plan", f"{rec['plan']}  [{rec['at'] or '?'}]{bind}")]
    if k == "no_plan":
        return [_line("plan", f"none applies to {rec['event']}")]
    if k == "step":
        return [_line("step", rec["step"])]
    if k == "belief_added":
        return [_line("kb", "+" + rec["belief"])]
    if k == "belief_replaced":
        return [_line("kb", "~" + rec["belief"] + "  (singleton replaced)")]
    if k == "belief_removed":
        return [_line("kb", "-" + rec["belief"] + ("  (reactor consumed)" if rec.get("silent") else ""))]
    if k == "event_cancelled":
        return [_line("event", f"{rec['event']} cancelled (retracted before it was taken)")]
    if k == "wait":
        until = f" (until t={rec['until']:g})" if rec.get("until") is not None else ""
        return [_line("wait", f"{rec['waiting_for']}{until}")]
    if k == "resume":
        why = _RESUMED.get(rec.get("reason") or "", rec.get("reason") or "")
        return [_line("wake", f"{rec['waiting_for']} ({why})")]
    if k == "intentions_dropped":
        n = rec["count"]
        return [_line("drop", f"{n} intention{'s' if n != 1 else ''} ({rec['reason']})")]
    if k == "stage":
        old = rec["old"] if rec["old"] is not None else "(none)"
        return [_line("stage", f"{old} -> {rec['new']}")]
    if k == "failure":
        return [_line("fail", f"{rec['at'] or '?'}: {rec['message']}")]
    if k == "warning":
        return [_line("warn", f"{rec['at'] or '?'}: {rec['message']}")]
    if k == "halt":
        return [_line("halt", "")]
    if k == "output":
        return [_line("out", f"{rec['via']} {rec['op']} {rec['to']} {rec['action']}")]
    return []


class TextTrace:
    """Observer printing each cycle's decisions readably; idle cycles are left out.

    Args:
        write: where lines go (a function taking one line, no newline).
        diagnostics: show failures and warnings as trace lines; pass False
            when the engine's reporter prints them in the same stream anyway
            (with the source line and caret), as ``profeta run`` and the REPL do.
    """

    def __init__(self, write: Callable[[str], None], *, diagnostics: bool = True):
        self._write = write
        self._header: str | None = None
        self._skip = () if diagnostics else (TraceKind.FAILURE, TraceKind.WARNING)
        self._handling: str | None = None  # "failure" / "drop": plans looked up now are -g plans (R11, R12)

    def __call__(self, ev: TraceEvent) -> None:
        k = ev.kind
        if k is TraceKind.CYCLE:
            self._header = f"cycle {ev.cycle}  t={ev.time:.3f}"
            self._handling = None
            return
        handling = self._handling
        if k is TraceKind.FAILURE:
            self._handling = "failure"
        elif k is TraceKind.INTENTIONS_DROPPED and str(ev.data.get("reason", "")).startswith("-"):
            self._handling = "drop"
        elif k is not TraceKind.NO_PLAN and k is not TraceKind.WARNING:
            self._handling = None
        if k in self._skip:
            if self._header is not None:
                self._write(self._header)
                self._header = None
            return
        if k is TraceKind.NO_PLAN and handling is not None:
            what = f"-{ev.data.get('event')}"
            tail = "; the failure goes to the goal below, if any" if handling == "failure" else ""
            lines = [_line("plan", f"none handles {what}{tail}")]
        else:
            lines = text_lines(event_record(ev))
        if not lines:
            return
        if self._header is not None:
            self._write(self._header)
            self._header = None
        for line in lines:
            self._write(line)


class JsonTrace:
    """Observer writing one JSON object per trace event (cycle records included), one per line.

    ``agent``: the engine's name, written first in every record as
    ``"agent"``, for one file that several agents of a system share.
    """

    def __init__(self, stream: IO[str], agent: str | None = None):
        self._stream = stream
        self._agent = agent

    def __call__(self, ev: TraceEvent) -> None:
        record = event_record(ev)
        if self._agent is not None:
            record = {"agent": self._agent, **record}
        self._stream.write(json.dumps(record, ensure_ascii=False) + "\n")

    def close(self) -> None:
        """Flush (the caller owns the stream)."""
        self._stream.flush()
