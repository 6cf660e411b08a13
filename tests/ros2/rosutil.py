"""Helpers of the ROS 2 tests: the environment, fixtures, waiting, an engine on a thread, fake servers.

Every test module here imports this one first. Without rclpy the module
skips (except in CI, CI=true, where a missing extra is a failure). Before
any node exists, discovery is limited to this machine, static peers are
empty, RMW_IMPLEMENTATION is unset and the DDS domain is chosen per run, so
that other runs on the machine do not hear these tests. ``.ci/run`` runs
the suite inside a private network namespace (``unshare -n``) where the
machine allows it.

(Not a conftest.py: the suite's tests import helpers with ``from conftest
import ...``, which a second conftest module would shadow.)
"""

from __future__ import annotations

import os
import random
import threading
import time

import pytest

try:
    import rclpy  # noqa: F401
except ImportError:
    if os.environ.get("CI", "").lower() == "true":
        raise RuntimeError('CI: the ROS 2 tests need the ros2 extra (pip install ".[ros2]")') from None
    pytest.skip("rclpy is not installed (pip install \".[ros2]\")", allow_module_level=True)

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_STATIC_PEERS"] = ""
os.environ.pop("RMW_IMPLEMENTATION", None)
os.environ.setdefault("ROS_DOMAIN_ID", str(random.Random(os.getpid()).randint(1, 100)))


def reap(*procs) -> None:
    """Kill whichever of the subprocesses ``procs`` still runs (a failed test leaves none behind)."""
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


class Diagnostics(list):
    """A reporter that keeps every diagnostic."""

    def __call__(self, diag):
        self.append(diag)

    def messages(self):
        return [d.message for d in self]


def wait_until(predicate, seconds: float = 10.0, step: float = 0.01) -> bool:
    """Poll ``predicate`` until it holds or ``seconds`` pass (a generous "it happens at all" bound)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


class Running:
    """An engine running on a background thread until :meth:`finish`."""

    def __init__(self, engine, wall_timeout: float = 30.0):
        self.engine = engine
        self.result = None
        self.thread = threading.Thread(target=self._run, args=(wall_timeout,), daemon=True)
        self.thread.start()

    def _run(self, wall_timeout):
        self.result = self.engine.run(wall_timeout=wall_timeout)

    def finish(self):
        self.engine.stop()
        self.thread.join(10)
        self.engine.shutdown()
        return self.result




def fibonacci_server(node, name: str, log: list, step: float = 0.05, max_order: int = 40):
    """A ``test_msgs/action/Fibonacci`` server: feedback every ``step`` s, honours cancel, rejects big orders.

    ``log`` gets ``("goal", order)``, ``("cancel", order)``, ``("canceled", order)`` and ``("done", order)``.
    """
    from rclpy.action import ActionServer, CancelResponse, GoalResponse
    from rclpy.callback_groups import ReentrantCallbackGroup
    from test_msgs.action import Fibonacci

    def on_goal(goal):
        log.append(("goal", goal.order))
        return GoalResponse.ACCEPT if goal.order <= max_order else GoalResponse.REJECT

    def on_cancel(handle):
        log.append(("cancel", handle.request.order))
        return CancelResponse.ACCEPT

    def execute(handle):
        seq = [0, 1]
        for _ in range(1, handle.request.order):
            if handle.is_cancel_requested:
                handle.canceled()
                log.append(("canceled", handle.request.order))
                return Fibonacci.Result(sequence=seq)
            seq.append(seq[-1] + seq[-2])
            handle.publish_feedback(Fibonacci.Feedback(sequence=seq))
            time.sleep(step)
        handle.succeed()
        log.append(("done", handle.request.order))
        return Fibonacci.Result(sequence=seq)

    return ActionServer(node, Fibonacci, name, execute, goal_callback=on_goal, cancel_callback=on_cancel,
                        callback_group=ReentrantCallbackGroup())


def doubling_service(node, name: str, delay: float = 0.0):
    """A ``test_msgs/srv/BasicTypes`` service answering int32_value * 2 (after ``delay`` s)."""
    from rclpy.callback_groups import ReentrantCallbackGroup
    from test_msgs.srv import BasicTypes

    def serve(request, response):
        if delay:
            time.sleep(delay)
        response.int32_value = request.int32_value * 2
        response.string_value = request.string_value.upper()
        return response

    return node.create_service(BasicTypes, name, serve, callback_group=ReentrantCallbackGroup())


def _fake_robot(threads: int):
    from profeta_lang.ros2.node import NodeRuntime

    runtime = NodeRuntime(f"fake_robot_{os.getpid()}", threads=threads)
    runtime.start()
    yield runtime.node
    runtime.close()


@pytest.fixture
def peer():
    """A second node in this process, on its own context: the fake robot (4 executor threads, for its servers)."""
    yield from _fake_robot(4)


@pytest.fixture
def quick_peer():
    """The fake robot with a single-threaded executor, for tests that time a chain of messages.

    rclpy's multi-threaded executor, spun once at a time, now and then hands a
    message to its callback 0.1-1.8 s late (measured 2026-12-22: 21 hops of
    a plan-to-robot round trip took 1-11 s with it, about 10 ms without).
    """
    yield from _fake_robot(1)


@pytest.fixture
def topic_prefix(request):
    """Topic names of one test, so that tests never hear each other."""
    return "/t_" + request.node.name.replace("[", "_").replace("]", "").replace("-", "_")[:40]
