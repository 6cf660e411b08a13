"""Replay a recording so that the program makes the same decisions: :func:`prepare_replay`, :func:`replay`.

Replaying runs the same program on a :class:`~profeta_lang.core.clock.VirtualClock`
moved to each recorded cycle's time, queues that cycle's recorded input
before the cycle, and applies the recorded sensor readings where the sensors
were polled. The program's sensors are still built and polled, so a
simulated world keeps moving (and printing), but what they return is thrown
away; with ``sensors=False`` they are not built at all (the hardware is not
there: the recording stands in for it). What the agent sends its peers is
checked against what the recording says it sent (:class:`RecordedPeers`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from ..core import ir
from ..core.clock import VirtualClock
from ..core.entities import AsyncSensor, Sensor
from ..core.errors import Severity
from ..core.ir import BeliefKind, TriggerKind
from ..core.messages import Message, Transport
from .recording import Recording, ReplayError

__all__ = ["prepare_replay", "replay", "RecordedOutputs"]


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

    def __init__(self, readings: dict[int, list[tuple]]):
        self._readings = readings

    def sense(self) -> Any:
        items = self._readings.get(self.engine.cycle)
        if not items:
            return None
        out: list = []
        for sign, name, args, kind in items:
            reading = _Reading(name, args, kind)
            out.append(reading if sign == "+" else _Retraction(reading))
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

    # Its lifecycle hooks still run (R20): the simulated world opens and closes as in the recorded run.
    def start(self) -> None:
        self._sensor._engine = self._engine
        self._sensor.start()

    def stop(self) -> None:
        self._sensor.stop()


class _MutedAsync(_Muted, AsyncSensor):
    pass


class RecordedPeers(Transport):
    """The agent's peers in a replay (R23): what it sends is compared with what the recording says it sent.

    Nothing is transmitted; a send the recording does not have (or a
    different one) is reported once per cycle as a divergence.
    """

    def __init__(self, recording: Recording):
        self._sent = recording.sent
        self._engine: Any = None
        self._cursor: dict[int, int] = {}

    def attach(self, engine: Any) -> None:
        self._engine = engine

    def detach(self, engine: Any) -> None:
        self._engine = None

    def peers(self, engine: Any) -> list[str]:
        return []

    def send(self, msg: Message) -> bool:
        engine = self._engine
        cycle = engine.cycle if engine is not None else 0
        expected = self._sent.get(cycle, [])
        i = self._cursor.get(cycle, 0)
        self._cursor[cycle] = i + 1
        if i < len(expected):
            recorded, delivered = expected[i]
            if (recorded.receiver, recorded.performative, recorded.name, recorded.args) == (
                msg.receiver, msg.performative, msg.name, msg.args
            ):
                return delivered
            said = f"the recording sent {recorded.describe()} to {recorded.receiver or 'everyone'}"
        else:
            said = "the recording sent nothing more"
        if engine is not None:
            engine._report(Severity.WARNING, f"replay diverges at cycle {cycle}: {msg.describe()} to "
                           f"{msg.receiver or 'everyone'} is sent, {said}", None)
        return True


class RecordedOutputs:
    """What the agent sends out besides messages in a replay (a ROS 2 publish, call, goal): checked, never sent.

    A bridge that finds it on its engine (``engine.replayed_outputs``) opens
    no node (docs/ros2.md, "Replaying a ROS 2 run"): its actions hand
    :meth:`check` what they would have sent, and the answers that came from
    ROS are the recording's input. A difference is reported once per cycle
    as a divergence, as :class:`RecordedPeers` does for messages.
    """

    def __init__(self, recording: Recording):
        self._outputs = recording.outputs
        self._cursor: dict[int, int] = {}
        self._told: set[int] = set()

    def check(self, engine: Any, via: str, op: str, to: str, name: str, args: tuple) -> None:
        """``name(args)`` would now send ``op`` to ``to``: say so when the recording did otherwise at this cycle."""
        cycle = engine.cycle
        expected = self._outputs.get(cycle, [])
        i = self._cursor.get(cycle, 0)
        self._cursor[cycle] = i + 1
        if i < len(expected) and expected[i] == (via, op, to, name, tuple(args)):
            return
        if cycle in self._told:
            return
        self._told.add(cycle)
        said = (f"the recording has {expected[i][1]} {expected[i][2]} {ir.Atom(expected[i][3], expected[i][4])}"
                if i < len(expected) else "the recording has nothing more")
        engine._report(Severity.WARNING, f"replay diverges at cycle {cycle}: {name}{_show(args)} would {op} "
                       f"{to}; {said}", None)


def _show(args: tuple) -> str:
    return str(ir.Atom("", tuple(args)))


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
    engine.replayed_outputs = RecordedOutputs(recording)  # a ROS 2 bridge opens no node: it checks against this
    engine.add_sensor(RecordedSensors(recording.readings))
    engine.connect(RecordedPeers(recording))  # sends are checked against the recording, never transmitted
    engine.load(dataclasses.replace(program, setup=tuple(setup)))


def _apply_input(engine: Any, item: tuple) -> None:
    op, name, args, kind = item
    if op == "message":
        engine.receive(name)  # (the Message is in the name's place)
        return
    atom = ir.Atom(name, args)
    if op == "add":
        engine.assert_belief(atom, kind=kind)
    elif op == "del":
        engine.retract_belief(atom, kind=kind)
    else:  # "achieve" (the loader lets nothing else through)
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
        for item in recording.inputs.get(c, ()):
            _apply_input(engine, item)
        engine.step(advance_time=False)  # the recording gave the cycle's time
    return engine.halted
