"""The threads an engine runs on a real clock: AsyncAction workers and
AsyncSensor loops (R15), mixed into :class:`~profeta_lang.engine.Engine`.

Everything they produce reaches the engine through its input queue, so the
cycle itself stays single-threaded (one step = one cycle, no threads inside).
"""

from __future__ import annotations

import threading
from typing import Any

from .engine_recovery import code_span, describe
from .errors import Severity

__all__ = ["Workers", "IN_ACTION", "Q_SENSE"]

#: How an AsyncSensor's reading waits in the input queue: (Q_SENSE, sensor, reading, None).
Q_SENSE = "sense"

#: Set while an action runs (inline, or an AsyncAction on its worker): input it
#: sends is the program's own doing, which a replay re-runs, so the trace marks
#: it (source "action") and the recorder leaves it out.
IN_ACTION = threading.local()


class Workers:
    """AsyncAction workers and AsyncSensor threads (a mixin: the engine holds the state)."""

    def _submit_async(self, action: Any, step: tuple) -> None:
        from concurrent.futures import ThreadPoolExecutor

        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=4, thread_name_prefix="profeta-async")
        with self._async_lock:
            self._async_pending += 1

        def work() -> None:
            IN_ACTION.active = True  # this worker runs only actions
            try:
                action.execute()
            except Exception as exc:  # R15: reported; the engine goes on
                self._report(Severity.ERROR, f"async action {action.name} raised {describe(exc)}", step[1].atom.span)
            finally:
                with self._async_lock:
                    self._async_pending -= 1
                self._wake.set()

        self._executor.submit(work)

    def _start_sensor_threads(self) -> None:
        if self.clock.virtual or not self._async_sensors or self._sensor_threads:
            return
        for sensor, _ in self._async_sensors:
            t = threading.Thread(target=self._sensor_loop, args=(sensor,), daemon=True, name=f"profeta-{type(sensor).__name__}")
            self._sensor_threads.append(t)
            t.start()

    def _sensor_loop(self, sensor: Any) -> None:
        period = max(float(sensor.period), 0.0005)
        while not self._stop.wait(period):
            try:
                result = sensor.sense()
            except Exception as exc:
                self._report(Severity.ERROR, f"sensor {type(sensor).__name__} raised {describe(exc)}", code_span(sensor.sense))
                continue
            if result is not None:
                self._inbox.append((Q_SENSE, sensor, result, None))
                self._wake.set()

    def _stop_threads(self) -> None:
        if self._sensor_threads:
            self._stop.set()
            for t in self._sensor_threads:
                t.join(timeout=1.0)
            self._sensor_threads.clear()
            if not self._stopping:  # set only to end the threads: the next run() starts them again
                self._stop.clear()
        if self._executor is not None:
            self._executor.shutdown(wait=True)
            self._executor = None
