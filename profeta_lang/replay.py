"""Record a run's external inputs; replay them so the program makes the same decisions.

A *recording* (JSON lines, see ``docs/trace.md``) holds everything that
reaches the engine from outside, cycle by cycle: the time each cycle began,
the external input applied (R15: initial beliefs and goals, ``assert`` /
``retract`` / ``achieve`` from Python, the REPL or async workers) and what
each sensor returned (R01). Nothing inside the program (plans, KB, stages)
is recorded: replay recomputes all of that.

Replaying runs the same program on a :class:`~profeta_lang.clock.VirtualClock`
moved to each recorded cycle's time, queues that cycle's recorded input
before the cycle, and applies the recorded sensor readings where the sensors
were polled. The program's sensors are still built and polled, so a
simulated world keeps moving (and printing), but what they return is thrown
away; with ``sensors=False`` they are not built at all (the hardware is not
there: the recording stands in for it).

Input an action sends while it runs (``self.engine.assert_belief(...)``,
inline or from an :class:`~profeta_lang.entities.AsyncAction`'s worker) is
not recorded: the replay runs the action again, which sends it again. On a
real clock an AsyncAction's input arrives when the worker is done; in the
replay (virtual time) it runs inline, so that input comes at the next cycle.
"""

from __future__ import annotations

import dataclasses
import json
from typing import IO, Any

from . import ir
from .clock import VirtualClock
from .entities import AsyncSensor, Sensor
from .errors import ProfetaError
from .ir import BeliefKind, TriggerKind
from .trace import TraceEvent, TraceKind

__all__ = ["RECORD_FORMAT", "source_digest", "Recorder", "Recording", "ReplayError", "load_recording", "prepare_replay", "replay"]

#: The ``format`` of a recording's header line.
RECORD_FORMAT = "profeta-record/1"


class ReplayError(ProfetaError):
    """A recording that cannot be read or replayed."""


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


def _decode(value: Any) -> Any:
    if isinstance(value, dict) and "tuple" in value:
        return tuple(_decode(v) for v in value["tuple"])
    if isinstance(value, list):
        return [_decode(v) for v in value]
    return value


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
            if ev.data.get("source") == "action":
                return  # sent by an action, which the replay runs again
            op = ev.data["op"]
            atom = ev.data["atom"]
            bk = ev.data.get("belief_kind")
            rec = {"c": ev.cycle, "input": op, "name": atom.name, "args": [_encode(a) for a in atom.args]}
            if isinstance(bk, BeliefKind):
                rec["kind"] = bk.value
            self._write(rec)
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


# ---------------------------------------------------------------- loading


@dataclasses.dataclass
class Recording:
    """A recording read back: header, cycle times, inputs and sensor readings by cycle."""

    header: dict
    times: dict[int, float]
    inputs: dict[int, list[dict]]
    readings: dict[int, list[list]]
    last_cycle: int
    unrecorded: int = 0
    outcome: str | None = None
    """How the recorded run ended (``halted``, ``cycle_limit``, ``time_limit``, ...), when known."""


def load_recording(path: str) -> Recording:
    """Read a recording; :class:`ReplayError` (with ``file:line``) when it is not one."""
    times: dict[int, float] = {}
    inputs: dict[int, list[dict]] = {}
    readings: dict[int, list[list]] = {}
    header: dict | None = None
    last = 0
    unrecorded = 0
    outcome = None
    try:
        if path.endswith(".gz"):
            import gzip

            f = gzip.open(path, "rt", encoding="utf-8")
        else:
            f = open(path, encoding="utf-8")
    except OSError as exc:
        raise ReplayError(f"cannot read the recording {path}: {exc.strerror or exc}", None) from None
    with f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                obj = json.loads(line)
            except json.JSONDecodeError as exc:
                raise ReplayError(f"{path}:{n}: not a recording line ({exc.msg})", None) from None
            if header is None:
                if not isinstance(obj, dict) or obj.get("format") != RECORD_FORMAT:
                    raise ReplayError(f"{path}:{n}: not a recording (expected format {RECORD_FORMAT!r})", None)
                header = obj
                continue
            if "end" in obj:
                last = max(last, int(obj["end"]))
                outcome = obj.get("outcome", outcome)
                continue
            c = int(obj["c"])
            last = max(last, c)
            if "t" in obj:
                times[c] = float(obj["t"])
            elif "input" in obj:
                inputs.setdefault(c, []).append(obj)
            elif "sensor" in obj:
                readings.setdefault(c, []).extend(obj["changes"])
            elif "unrecorded" in obj:
                unrecorded += 1
    if header is None:
        raise ReplayError(f"{path}: empty recording", None)
    return Recording(header, times, inputs, readings, last, unrecorded, outcome)


# ---------------------------------------------------------------- replaying


class _Reading:
    """A recorded belief, shaped like what a sensor returns (name, args, kind)."""

    __slots__ = ("name", "args", "kind")

    def __init__(self, name: str, args: tuple, kind: BeliefKind):
        self.name = name
        self.args = args
        self.kind = kind


class _Retraction:
    __slots__ = ("belief", "kind")

    def __init__(self, belief: _Reading):
        self.belief = belief
        self.kind = TriggerKind.DEL


class RecordedSensors(Sensor):
    """Stands in for every sensor of the program: returns the readings recorded for this cycle."""

    def __init__(self, readings: dict[int, list[list]]):
        self._readings = readings

    def sense(self) -> Any:
        items = self._readings.get(self.engine.cycle)
        if not items:
            return None
        out: list = []
        for op, name, args, kind in items:
            reading = _Reading(name, tuple(_decode(a) for a in args), BeliefKind(kind))
            out.append(reading if op == "+" else _Retraction(reading))
        return out


class _Muted(Sensor):
    """One of the program's sensors, still polled (a simulated world moves on) but unheard."""

    def __init__(self, sensor: Any):
        self._sensor = sensor
        self.period = getattr(sensor, "period", None)

    def sense(self) -> Any:
        self._sensor._engine = self._engine
        self._sensor.sense()
        return None


class _MutedAsync(_Muted, AsyncSensor):
    pass


def _muted_factory(spec: ir.SensorSpec):
    def build(*args: Any) -> Any:
        sensor = spec.factory(*args)
        return _MutedAsync(sensor) if isinstance(sensor, AsyncSensor) else _Muted(sensor)

    return build


def prepare_replay(engine: Any, program: ir.Program, recording: Recording, *, sensors: bool = True) -> None:
    """Load ``program`` into ``engine`` for replaying ``recording``.

    The program's initial beliefs and goals are left out (they are in the
    recording, as cycle 1's input); its sensors are muted (``sensors``) or
    left out.
    """
    if not getattr(engine.clock, "virtual", False) or not hasattr(engine.clock, "advance_to"):
        raise ReplayError("replay needs the engine on a VirtualClock", None)
    setup = []
    for item in program.setup:
        if isinstance(item, ir.SensorSpec):
            if sensors:
                setup.append(dataclasses.replace(item, factory=_muted_factory(item)))
        elif not isinstance(item, (ir.InitialBelief, ir.InitialGoal)):
            setup.append(item)
    engine.add_sensor(RecordedSensors(recording.readings))
    engine.load(dataclasses.replace(program, setup=tuple(setup)))


def _apply_input(engine: Any, rec: dict) -> None:
    op = rec["input"]
    if op == "sense":  # an AsyncSensor's reading, queued among the inputs as it was
        for sign, name, args, kind in rec["changes"]:
            atom = ir.Atom(name, tuple(_decode(a) for a in args))
            if sign == "+":
                engine.assert_belief(atom, kind=BeliefKind(kind))
            else:
                engine.retract_belief(atom, kind=BeliefKind(kind))
        return
    atom = ir.Atom(rec["name"], tuple(_decode(a) for a in rec["args"]))
    kind = BeliefKind(rec["kind"]) if rec.get("kind") else None
    if op == "add":
        engine.assert_belief(atom, kind=kind)
    elif op == "del":
        engine.retract_belief(atom, kind=kind)
    elif op == "achieve":
        engine.achieve(atom)


def replay(engine: Any, recording: Recording) -> bool:
    """Run the recorded cycles on ``engine`` (prepared by :func:`prepare_replay`).

    Returns True when the program halted, False when the recording ran out.
    """
    clock: VirtualClock = engine.clock
    start = engine.cycle
    for c in range(start + 1, recording.last_cycle + 1):
        if engine.halted:
            return True
        t = recording.times.get(c)
        if t is not None:
            clock.advance_to(t)
        for rec in recording.inputs.get(c, ()):
            _apply_input(engine, rec)
        engine.step()
    return engine.halted
