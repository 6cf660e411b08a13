"""Sensors (R01 step 1, R22): polled each cycle, their readings applied, their failures counted."""

from __future__ import annotations

from typing import Any

from ..core.errors import Severity
from ..core.faults import describe, safe_repr, user_frame
from ..core.ir import BeliefKind, TriggerKind
from ..core.trace import TraceKind
from .recovery import code_span
from .shared import NO_FAULTS
from .workers import MIN_PERIOD

__all__ = ["Sensing"]

_ADD, _DEL = TriggerKind.ADD, TriggerKind.DEL


class Sensing:
    """R01 (1) and R22 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def _poll_sensors(self) -> None:
        """R01 (1): poll every synchronous sensor once, in order; async ones when due (virtual time)."""
        for sensor in self._sensors:
            self._apply_sensor(sensor)
        if self._async_sensors and not self._sensor_threads:
            now = self.clock.now()
            for entry in self._async_sensors:
                sensor, due = entry
                if now >= due:
                    period = max(float(sensor.period), MIN_PERIOD)
                    entry[1] = self.clock.plus(due, period * (int((now - due) / period) + 1))  # the next due time after now
                    self._apply_sensor(sensor)

    def _apply_sensor(self, sensor: Any) -> None:
        try:
            result = sensor.sense()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - R22: reported at a bounded rate, the engine goes on
            self._sensor_failed(sensor, f"raised {describe(exc)}", exc)
            return
        if self._sensor_faults and id(sensor) in self._sensor_faults:
            self._sensor_recovered(sensor)
        if result is not None:
            self._sensor_result(sensor, result)

    def _sensor_result(self, sensor: Any, result: Any, queued: bool = False) -> None:
        """Apply a sensor's reading; ``queued``: it came through the input queue (an AsyncSensor's thread)."""
        if self._observers:
            self._emit(TraceKind.SENSOR, sensor=type(sensor).__name__, result=result, queued=queued)
        try:
            self._apply_change(result, sensor)
        except (TypeError, ValueError) as exc:  # a reading shaped like a belief that is not one (R22)
            self._sensor_failed(sensor, f"returned {safe_repr(result)}, which cannot be applied: {describe(exc)}", None)

    def _apply_change(self, result: Any, source: Any) -> None:
        """Apply what a sensor returned: a belief, ``+b``, ``-b``, or a list of those."""
        if isinstance(result, (list, tuple)):
            for item in result:
                self._apply_change(item, source)
            return
        change = getattr(result, "belief", None)
        if change is not None and getattr(result, "kind", None) in (_ADD, _DEL):
            name, args, kind = self._ground(change, None)
            if result.kind is _ADD:
                self._assert(name, args, kind)
            else:
                self._retract(name, args)
            return
        if isinstance(getattr(result, "kind", None), BeliefKind):
            name, args, kind = self._ground(result, None)
            self._assert(name, args, kind)
            return
        self._sensor_failed(source, f"returned {safe_repr(result)}; expected None, a belief, +b, -b or a list", None)

    _FAULT_REPORT_EVERY = 5.0  # seconds of the engine clock between two reports of a failing sensor

    def _sensor_failed(self, sensor: Any, what: str, exc: BaseException | None) -> None:
        """R22: a sensor failed. The first failure is reported and asserts ``sensor_failing(Name)``;
        repeats are counted and reported at most every 5 s of the engine clock."""
        name = type(sensor).__name__
        now = self.clock.now()
        fault = self._sensor_faults.get(id(sensor))
        if fault is None:
            if self._sensor_faults is NO_FAULTS:  # the engine's own dict from the first failure
                self._sensor_faults = {}
            self._sensor_faults[id(sensor)] = [1, now, 0]
            span = (user_frame(exc) if exc is not None else None) or code_span(getattr(sensor, "sense", None))
            self._report(Severity.ERROR, f"sensor {name} {what}", span, exc=exc,
                         hint="it is polled again; until it works, the belief sensor_failing"
                              f"(\"{name}\") holds and repeated failures are only counted")
            self._assert("sensor_failing", (name,), BeliefKind.BELIEF)
            return
        fault[0] += 1
        fault[2] += 1
        if now - fault[1] >= self._FAULT_REPORT_EVERY:
            self._report(Severity.ERROR, f"sensor {name} is still failing: {fault[2]} more time"
                         f"{'s' if fault[2] != 1 else ''} since t={fault[1]:.3f} (last: {what})", None)
            fault[1] = now
            fault[2] = 0

    def _sensor_recovered(self, sensor: Any) -> None:
        """R22: a failing sensor answered again: said once, and ``sensor_failing(Name)`` is retracted."""
        fault = self._sensor_faults.pop(id(sensor), None)
        if fault is None:
            return
        name = type(sensor).__name__
        self._report(Severity.WARNING, f"sensor {name} works again after {fault[0]} failure{'s' if fault[0] != 1 else ''}", None)
        self._retract("sensor_failing", (name,))
