"""The threads an engine runs on a real clock: AsyncAction workers and
AsyncSensor loops (R15), and the calls of lifecycle hooks (R20), mixed into
:class:`~profeta_lang.engine.Engine`.

Everything they produce reaches the engine through its input queue, so the
cycle itself stays single-threaded (one step = one cycle, no threads inside).

Every thread here is a daemon and is never waited for longer than a short,
fixed time: user code blocked in ``sleep``, ``sense()`` or a hook must not
keep a robot from stopping (R21). What is still running then is left to
end on its own (or with the process).
"""

from __future__ import annotations

import queue
import threading
import time
from typing import Any, Callable

from ..core.entities import Action
from ..core.errors import ProfetaError, Severity
from ..core.faults import describe
from .lazyevent import LazyEvent
from .queues import Q_FAULT, Q_SENSE
from .recovery import code_span
from .running import RUNNING

__all__ = ["Workers", "IN_ACTION", "MIN_PERIOD", "STOP_WAIT"]

#: The shortest period of an AsyncSensor, on either clock (a period of 0 would spin).
MIN_PERIOD = 0.0005

#: How long stopping waits, in all, for sensor threads to leave ``sense()`` (R21).
STOP_WAIT = 0.3

#: Set while an action runs (inline, or an AsyncAction on its worker) or a
#: lifecycle hook: input it sends is the program's own doing, which a replay
#: re-runs, so the trace marks it (source "action") and the recorder leaves it out.
IN_ACTION = threading.local()

_WORKERS = 4


class _Pool:
    """A few daemon threads running AsyncAction jobs in submission order.

    Not a ThreadPoolExecutor: its threads are joined when the interpreter
    exits, so one action sleeping for a minute would hold the process for a
    minute after Ctrl-C.
    """

    def __init__(self, size: int):
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._size = size
        self._threads: list[threading.Thread] = []
        self._idle = 0
        self._lock = threading.Lock()

    def submit(self, job: Callable[[], None]) -> None:
        with self._lock:
            if self._idle == 0 and len(self._threads) < self._size:
                t = threading.Thread(target=self._work, name=f"profeta-async-{len(self._threads) + 1}", daemon=True)
                self._threads.append(t)
                t.start()
        self._jobs.put(job)

    def _work(self) -> None:
        while True:
            with self._lock:
                self._idle += 1
            job = self._jobs.get()
            with self._lock:
                self._idle -= 1
            if job is None:
                return
            job()

    def close(self) -> None:
        """Let the threads end once their current job is done; waits for none of them."""
        for _ in self._threads:
            self._jobs.put(None)


class Workers:
    """AsyncAction workers, AsyncSensor threads and hook calls (a mixin: the engine holds the state)."""

    def _submit_async(self, action: Any, step: tuple, done: Callable[[BaseException | None], None] | None = None) -> None:
        """Run an AsyncAction on a worker (R19); ``done(exception or None)`` is told how it ended, if given (R25)."""
        if self._executor is None:
            if self._async_lock is None:  # made once, on the engine's thread, before any worker reads it
                self._async_lock = threading.Lock()
            self._executor = _Pool(_WORKERS)
        flight = None
        if self._observers:  # listed while someone observes (the inspector's actions in flight), else nothing kept
            if self._in_flight is None:
                self._in_flight = {}
            flight = object()
            entry = (getattr(action, "name", None) or type(action).__name__, self.clock.now(), done is not None)
        with self._async_lock:
            self._async_pending += 1
            if flight is not None:
                self._in_flight[flight] = entry

        def work() -> None:
            IN_ACTION.active = True  # this worker runs only actions
            RUNNING.engine = self  # what now() reads, whose name a system's output carries
            try:
                action.execute()
            except BaseException as exc:  # noqa: BLE001 - R19: whatever it raised is the action's failure
                if done is None:
                    self._async_failed(action, step, exc)
                else:
                    done(exc)
            else:
                if done is not None:
                    done(None)
            finally:
                with self._async_lock:
                    self._async_pending -= 1
                    if flight is not None:
                        self._in_flight.pop(flight, None)
                self._wake.set()

        self._executor.submit(work)

    def _start_sensor_threads(self) -> None:
        if self.clock.virtual or not self._async_sensors:
            return
        if self._stop.is_set():  # the last run's threads were told to end with it (or none ran): these get their own
            self._stop = LazyEvent()  # a LazyEvent, as Engine.interrupt sets it from a signal handler
        stop = self._stop
        for sensor, _ in self._async_sensors:
            t = threading.Thread(target=self._sensor_loop, args=(sensor, stop), daemon=True, name=f"profeta-{type(sensor).__name__}")
            self._own_list("_sensor_threads").append(t)
            t.start()

    def _sensor_loop(self, sensor: Any, stop: threading.Event) -> None:
        """An AsyncSensor's thread: poll it every period; queue what it reads, or its failure (R15, R22).

        The thread is a producer on another thread like any other
        (``_queue_input``): when the input queue is full (an action holds the
        engine, say) it waits for room, so a fast sensor cannot grow the queue
        without bound, and the engine takes its readings in order.
        """
        period = max(float(sensor.period), MIN_PERIOD)
        failing = False
        RUNNING.engine = self
        while not stop.wait(period):
            try:
                result = sensor.sense()
            except BaseException as exc:  # noqa: BLE001 - R22: reported (at a bounded rate), the thread goes on
                if stop.is_set():
                    return
                failing = True
                self._queue_input((Q_FAULT, sensor, exc, None))
                continue
            if failing:  # it works again: the engine says so and retracts sensor_failing
                failing = False
                self._queue_input((Q_FAULT, sensor, None, None))
            if result is not None and not stop.is_set():
                self._queue_input((Q_SENSE, sensor, result, None))

    def _stop_threads(self) -> None:
        """End the sensor threads and the AsyncAction pool without waiting on user code (R21).

        Sensor threads get :data:`STOP_WAIT` seconds, in all, to leave their
        ``sense()``; AsyncActions still running are not waited for (their
        threads are daemons; input they send later waits for the next run).
        """
        if self._sensor_threads:
            self._stop.set()  # each thread holds the Event of its run: the next run() makes a new one
            deadline = time.monotonic() + STOP_WAIT
            for t in self._sensor_threads:
                t.join(max(0.0, deadline - time.monotonic()))
            self._sensor_threads = ()  # one still inside sense() ends when it returns
        if self._executor is not None:
            self._executor.close()
            self._executor = None

    # ------------------------------------------------------------ lifecycle hooks (R20)

    def _call_hook(self, owner: Any, hook: str) -> None:
        """Call ``owner.<hook>()`` (``start`` or ``stop``), waiting at most ``hook_timeout`` seconds.

        The hook runs on a helper thread while the engine thread waits for it,
        so a hook that hangs (a driver that never answers) delays the engine
        by the time limit and no more; it is reported and left running.
        Input a hook sends is the program's own doing (marked as an action's).
        """
        label = f"{_owner_label(owner)}.{hook}()"
        outcome: list[BaseException] = []

        def call() -> None:
            IN_ACTION.active = True
            RUNNING.engine = self
            try:
                getattr(owner, hook)()
            except BaseException as exc:  # noqa: BLE001 - reported below, on the engine thread
                outcome.append(exc)

        t = threading.Thread(target=call, name=f"profeta-hook-{hook}", daemon=True)
        t.start()
        t.join(self.hook_timeout)
        if t.is_alive():
            self._report(Severity.ERROR, f"{label} did not return within {self.hook_timeout:g} s; "
                         "the engine goes on without waiting for it", _hook_span(owner, hook))
        elif isinstance(outcome[0] if outcome else None, ProfetaError) and outcome[0].span is not None:
            # A mistake of the program's (a ROS 2 line that cannot run here): at its line, not in the hook.
            self._report(Severity.ERROR, f"{label} failed: {outcome[0].message}", outcome[0].span,
                         hint=outcome[0].hint)
        elif outcome:
            self._report(Severity.ERROR, f"{label} raised {describe(outcome[0])}", _hook_span(owner, hook), exc=outcome[0])


def _owner_label(owner: Any) -> str:
    kind = "action" if isinstance(owner, Action) else "sensor"
    return f"{kind} {type(owner).__name__}"


def _hook_span(owner: Any, hook: str) -> Any:
    return code_span(getattr(type(owner), hook, None))
