"""Faults on purpose, and sensors swapped for scripted ones: a program changed for one test run.

:func:`fail_action` makes an action fail when a plan calls it at or after a
given time; :func:`raise_in_sensor` makes a sensor raise when polled then.
Both exercise a program's ``-goal`` handlers and its reports without
editing the program: :func:`prepare` returns a copy of the compiled program
in which the named actions and sensors are wrapped (and sensors replaced),
which is what :func:`profeta_lang.testing.run_program` loads. Nothing is
added to the engine.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Callable

from ..core import ir
from ..core.errors import PlanFailure
from ..core.terms import format_term
from .script import ScriptError, scripted

__all__ = ["InjectedFault", "Fault", "fail_action", "raise_in_sensor", "prepare"]


class InjectedFault(RuntimeError):
    """What an injected sensor fault raises (unless the test gave its own exception)."""


@dataclass
class Fault:
    """One fault: ``target`` (an action or sensor name) goes wrong at or after ``at``, ``times`` times.

    ``times=None``: every call from ``at`` on. ``error``: the exception to
    raise (an instance or a message); by default an action *fails* (as
    ``fail()`` does: its goal fails, R12) and a sensor raises
    :class:`InjectedFault`. :attr:`fired` lists the times it went off.
    """

    kind: str  # "action" or "sensor"
    target: str
    at: float = 0.0
    times: int | None = 1
    error: BaseException | str | None = None
    fired: list[float] = field(default_factory=list)

    def due(self, now: float) -> bool:
        """Whether the call at ``now`` fails (and count it)."""
        if now + 1e-9 < self.at or (self.times is not None and len(self.fired) >= self.times):
            return False
        self.fired.append(now)
        return True

    def exception(self, now: float, args: tuple = ()) -> BaseException:
        """The exception to raise at ``now`` (for an action called with ``args``)."""
        if isinstance(self.error, BaseException):
            return self.error
        text = self.error or f"fault injected by the test at t={now:.3f}"
        if self.kind == "action":
            # the call as the plan made it, go_to("c8"): which call failed is what a test reads
            return PlanFailure(f"{self.target}({', '.join(format_term(a) for a in args)}) failed: {text}")
        return InjectedFault(text)

    def __str__(self) -> str:
        times = "every call" if self.times is None else f"{self.times} time{'s' if self.times != 1 else ''}"
        return f"{self.kind} {self.target} fails from t={self.at:g} ({times})"


def fail_action(name: str, *, at: float = 0.0, times: int | None = 1, error: BaseException | str | None = None) -> Fault:
    """Make action ``name`` fail when a plan calls it at or after virtual time ``at`` (``times`` calls)."""
    return Fault("action", name, float(at), times, error)


def raise_in_sensor(name: str, *, at: float = 0.0, times: int | None = 1, error: BaseException | str | None = None) -> Fault:
    """Make sensor ``name`` (its class name) raise when polled at or after ``at`` (``times`` polls)."""
    return Fault("sensor", name, float(at), times, error)


# ---------------------------------------------------------------- changing the program


def _faulty_action(impl: type, fault: Fault) -> type:
    """A subclass of action ``impl`` (same name) that fails when ``fault`` is due."""
    def execute(self: Any) -> Any:
        now = self.engine.clock.now()
        if fault.due(now):
            raise fault.exception(now, tuple(self.args))
        return impl.execute(self)

    return type(impl.__name__, (impl,), {"execute": execute, "__module__": impl.__module__, "__doc__": impl.__doc__})


class _FaultySense:
    """A sensor's ``sense`` that raises when its fault is due, else reads as before.

    ``__func__`` is the sensor's own ``sense``, so that a report of the fault
    points at the sensor's code (``code_span``), not at this wrapper.
    """

    def __init__(self, sensor: Any, fault: Fault):
        self._sensor = sensor
        self._sense = sensor.sense
        self._fault = fault
        self.__func__ = getattr(self._sense, "__func__", self._sense)

    def __call__(self) -> Any:
        now = self._sensor.engine.clock.now()
        if self._fault.due(now):
            raise self._fault.exception(now)
        return self._sense()


def _faulty_sensor(factory: Callable[..., Any], fault: Fault) -> Callable[..., Any]:
    def build(*args: Any) -> Any:
        sensor = factory(*args)
        sensor.sense = _FaultySense(sensor, fault)  # this instance only; the engine calls sensor.sense()
        return sensor

    return build


def _step(step: Any, wrapped: dict[str, type]) -> Any:
    if isinstance(step, ir.ActionCall) and step.atom.name in wrapped:
        return dataclasses.replace(step, impl=wrapped[step.atom.name])
    return step


def _sensor_names(program: ir.Program) -> list[str]:
    return [item.name for item in program.setup if isinstance(item, ir.SensorSpec)]


def _action_names(program: ir.Program) -> set[str]:
    return {s.atom.name for p in program.plans for s in p.body if isinstance(s, ir.ActionCall)}


def prepare(program: ir.Program, *, sensors: dict[str, Any] | None = None, faults: tuple | list = ()) -> ir.Program:
    """``program`` with sensors replaced and faults wired in (the original is left as it was).

    ``sensors`` maps a sensor's class name to readings (see
    :func:`~profeta_lang.testing.script.scripted`), a factory of a sensor, or
    None (the sensor is left out). A name the program does not have is a
    :class:`~profeta_lang.testing.script.ScriptError`.
    """
    sensors = dict(sensors or {})
    known = _sensor_names(program)
    actions = _action_names(program)
    for name in sensors:
        if name not in known:
            raise ScriptError(f"the program has no sensor {name} (its sensors: {', '.join(known) or 'none'})")
    for f in faults:
        if not isinstance(f, Fault):
            raise TypeError(f"a fault is made by fail_action(...) or raise_in_sensor(...), not {f!r}")
        if f.kind == "sensor" and f.target not in known and f.target not in sensors:
            raise ScriptError(f"the program has no sensor {f.target} (its sensors: {', '.join(known) or 'none'})")
        if f.kind == "action" and f.target not in actions:
            raise ScriptError(f"no plan of the program calls an action {f.target}")
    setup = []
    for item in program.setup:
        if isinstance(item, ir.SensorSpec):
            if item.name in sensors:
                given = sensors[item.name]
                if given is None:
                    continue
                factory = given if callable(given) else scripted(given, item.name)
                item = dataclasses.replace(item, factory=factory, args=() if not callable(given) else item.args)
            for f in faults:
                if f.kind == "sensor" and f.target == item.name:
                    item = dataclasses.replace(item, factory=_faulty_sensor(item.factory, f))
        setup.append(item)
    wrapped: dict[str, type] = {}
    for f in faults:
        if f.kind == "action":
            impl = next(s.impl for p in program.plans for s in p.body
                        if isinstance(s, ir.ActionCall) and s.atom.name == f.target)
            wrapped[f.target] = _faulty_action(wrapped.get(f.target, impl), f)
    plans = program.plans
    if wrapped:
        plans = tuple(
            dataclasses.replace(p, body=tuple(_step(s, wrapped) for s in p.body))
            if any(isinstance(s, ir.ActionCall) and s.atom.name in wrapped for s in p.body) else p
            for p in program.plans
        )
    return dataclasses.replace(program, plans=plans, setup=tuple(setup))
