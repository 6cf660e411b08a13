"""Record a run's external input: :class:`Recorder`, an engine observer writing a recording.

A *recording* (JSON lines, see ``docs/trace.md``) holds everything that
reaches the engine from outside, cycle by cycle: the time each cycle began,
the external input applied (R15: initial beliefs and goals, ``assert`` /
``retract`` / ``achieve`` from Python, the REPL or async workers) and what
each sensor returned (R01). Nothing inside the program (plans, KB, stages)
is recorded: replay recomputes all of that.

Input an action sends while it runs (``self.engine.assert_belief(...)``,
inline or from an :class:`~profeta_lang.core.entities.AsyncAction`'s worker) is
not recorded: the replay runs the action again, which sends it again. On a
real clock an AsyncAction's input arrives when the worker is done; in the
replay (virtual time) it runs inline, so that input comes at the next cycle.
"""

from __future__ import annotations

import json
from typing import IO, Any

from ..core.ir import BeliefKind, TriggerKind
from ..core.trace import TraceEvent, TraceKind
from .recording import RECORD_FORMAT, ReplayError

__all__ = ["source_digest", "Recorder"]


# ---------------------------------------------------------------- values


def _encode(value: Any) -> Any:
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, tuple):
        return {"tuple": [_encode(v) for v in value]}
    if isinstance(value, list):
        return [_encode(v) for v in value]
    raise ReplayError(f"cannot record the value {value!r} ({type(value).__name__}): only strings, numbers, "
                      "booleans, None, tuples and lists are recorded", None)


def _kind(engine: Any, value: Any) -> BeliefKind:
    kind = getattr(value, "kind", None)
    if isinstance(kind, BeliefKind):
        return kind
    return getattr(engine, "_kinds", {}).get(value.name, BeliefKind.BELIEF)  # as Engine._ground decides


def _changes(engine: Any, result: Any) -> list[list]:
    """A sensor's result as ``[op, name, args, kind]`` items, as the engine applies it."""
    if isinstance(result, (list, tuple)):
        out: list[list] = []
        for item in result:
            out.extend(_changes(engine, item))
        return out
    change = getattr(result, "belief", None)
    kind = getattr(result, "kind", None)
    if change is not None and kind in (TriggerKind.ADD, TriggerKind.DEL):
        op = "+" if kind is TriggerKind.ADD else "-"
        return [[op, change.name, [_encode(a) for a in change.args], _kind(engine, change).value]]
    if isinstance(kind, BeliefKind):
        return [["+", result.name, [_encode(a) for a in result.args], kind.value]]
    return []  # the engine reports it and applies nothing


# ---------------------------------------------------------------- recording


def source_digest(path: str | None) -> str | None:
    """SHA-1 of a program's root file (kept in a recording's header, so a replay can tell it was edited)."""
    import hashlib

    if not path:
        return None
    try:
        with open(path, "rb") as f:
            return hashlib.sha1(f.read()).hexdigest()
    except OSError:
        return None


class Recorder:
    """Engine observer writing the external input of a run to ``stream`` (JSON lines).

    Args:
        stream: where the recording goes (text, one JSON object per line).
        engine: the engine observed (for belief kinds).
        info: extra header fields (program path, clock kind).
    """

    def __init__(self, stream: IO[str], engine: Any, **info: Any):
        self._out = stream
        self._engine = engine
        self.unrecorded = 0
        self.outcome: str | None = None
        """How the run ended (a RunResult value), written with the end marker when set."""
        self._write({"format": RECORD_FORMAT, **info})

    def _write(self, obj: dict) -> None:
        self._out.write(json.dumps(obj, ensure_ascii=False, separators=(",", ":")) + "\n")

    def __call__(self, ev: TraceEvent) -> None:
        try:
            self._record(ev)
        except ReplayError as exc:  # an argument JSON cannot hold: say so in the file and at the end
            self.unrecorded += 1
            self._write({"c": ev.cycle, "unrecorded": exc.message})

    def _record(self, ev: TraceEvent) -> None:
        k = ev.kind
        if k is TraceKind.CYCLE:
            self._write({"c": ev.cycle, "t": ev.time})
        elif k is TraceKind.INPUT:
            if ev.data.get("source") in ("action", "timer"):
                return  # sent by an action or a timer, which the replay runs again
            op = ev.data["op"]
            atom = ev.data["atom"]
            bk = ev.data.get("belief_kind")
            rec = {"c": ev.cycle, "input": op, "name": atom.name, "args": [_encode(a) for a in atom.args]}
            if isinstance(bk, BeliefKind):
                rec["kind"] = bk.value
            self._write(rec)
        elif k is TraceKind.RECEIVE:  # a message from a peer is input (R23): kept, accepted or not
            self._write({"c": ev.cycle, "input": "message", "message": ev.data["message"].to_json()})
        elif k is TraceKind.SEND:  # kept so that a replay can check that it sends the same
            self._write({"c": ev.cycle, "sent": ev.data["message"].to_json(), "delivered": bool(ev.data.get("delivered"))})
        elif k is TraceKind.OUTPUT:  # a ROS 2 publish, call or goal: kept so that a replay can check it
            self._write({"c": ev.cycle, "out": ev.data["op"], "via": ev.data["via"], "to": ev.data["to"],
                         "name": ev.data["name"], "args": [_encode(a) for a in ev.data["args"]]})
        elif k is TraceKind.SENSOR:
            changes = _changes(self._engine, ev.data["result"])
            if ev.data.get("queued"):
                # An AsyncSensor's reading (real clock): it was applied with the
                # external input, so it is replayed there, in the same order.
                self._write({"c": ev.cycle, "input": "sense", "sensor": ev.data["sensor"], "changes": changes})
            else:
                self._write({"c": ev.cycle, "sensor": ev.data["sensor"], "changes": changes})

    def close(self) -> None:
        """Write the end marker and flush."""
        end = {"end": self._engine.cycle, "t": self._engine.clock.now()}
        if self.outcome is not None:
            end["outcome"] = self.outcome
        self._write(end)
        self._out.flush()
