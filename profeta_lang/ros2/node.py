"""The bridge's ROS 2 node: its own rclpy context, an executor on its own thread, a safe close.

Threads: the executor thread runs every ROS callback; callbacks hand data
to the engine only through its thread-safe input (R15). Publishing, goal
and service requests are made from the engine thread.

Closing order matters: ``rclpy.shutdown()`` while an executor thread still
spins aborts the whole process. :meth:`NodeRuntime.close` stops the spin
loop, shuts the executor down, joins its thread, destroys the node and only
then shuts the context down.
"""

from __future__ import annotations

import atexit
import os
import threading
import weakref
from typing import Any, Callable

__all__ = ["NodeRuntime", "keep_discovery_local", "ros_available"]


def ros_available() -> str | None:
    """None when rclpy can be imported, otherwise why not (for messages)."""
    try:
        import rclpy  # noqa: F401
    except ImportError as exc:
        return f"{exc}"
    return None


def keep_discovery_local(environ: dict | None = None) -> None:
    """Keep DDS discovery on this machine unless the user chose otherwise.

    ``ROS_AUTOMATIC_DISCOVERY_RANGE`` defaults to ``LOCALHOST`` here (ROS's
    own default reaches the whole subnet); a robot on a network sets it to
    ``SUBNET`` itself. ``RMW_IMPLEMENTATION`` naming a middleware that is not
    installed ends the process with status 102 and no Python error, so a
    value other than Fast DDS is refused with a message first.
    """
    env = os.environ if environ is None else environ
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rmw = env.get("RMW_IMPLEMENTATION")
    if rmw and rmw != "rmw_fastrtps_cpp":
        raise RuntimeError(f"RMW_IMPLEMENTATION={rmw}: only Fast DDS (rmw_fastrtps_cpp) is installed with the ros2 "
                           f"extra; unset RMW_IMPLEMENTATION")


_OPEN: "weakref.WeakSet[NodeRuntime]" = weakref.WeakSet()


@atexit.register
def _close_left_open() -> None:
    """A node still open when the interpreter exits is closed in order (an open one aborts the exit)."""
    for runtime in list(_OPEN):
        runtime.close()


class NodeRuntime:
    """One rclpy context, one node and one executor thread."""

    def __init__(self, name: str, namespace: str = "", *, use_sim_time: bool = False, threads: int = 1):
        self.threads = threads  # more than 1: callbacks of a reentrant group may run side by side (servers)
        self.name = name
        self.namespace = namespace
        self.use_sim_time = use_sim_time
        self.node: Any = None
        self._context: Any = None
        self._executor: Any = None
        self._thread: threading.Thread | None = None
        self._closing = threading.Event()
        self.on_spin_error: Callable[[BaseException], None] | None = None

    @property
    def open(self) -> bool:
        """True between :meth:`start` and :meth:`close`."""
        return self.node is not None

    def start(self, prepare: Callable[[Any], None] | None = None) -> Any:
        """Create the context, the node and the executor thread; returns the node.

        ``prepare(node)``, when given, makes the node's publishers, subscriptions and clients before
        the executor thread spins. rclpy's ``ActionClient`` joins the node's waitables before it has
        made its own lock, so one made while the executor spins can be asked for its entities half
        built (``'ActionClient' object has no attribute '_lock'``, many times over, under load).
        """
        keep_discovery_local()
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions

        context = Context()
        # No rclpy signal handlers: profeta run owns SIGINT/SIGTERM (R21) and closes the node itself.
        rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
        try:
            overrides = [Parameter("use_sim_time", Parameter.Type.BOOL, True)] if self.use_sim_time else []
            node = Node(self.name, namespace=self.namespace or None, context=context, parameter_overrides=overrides,
                        start_parameter_services=False, enable_rosout=False)
            executor = (SingleThreadedExecutor(context=context) if self.threads <= 1
                        else MultiThreadedExecutor(num_threads=self.threads, context=context))
            executor.add_node(node)
        except BaseException:
            context.try_shutdown()
            raise
        self._context, self.node, self._executor = context, node, executor
        self._closing.clear()
        if prepare is not None:
            try:
                prepare(node)
            except BaseException:
                self.close()
                raise
        self._thread = threading.Thread(target=self._spin, name=f"ros2-{self.name}", daemon=True)
        self._thread.start()
        _OPEN.add(self)
        return node

    def _spin(self) -> None:
        executor, context = self._executor, self._context
        while not self._closing.is_set() and context.ok():
            try:
                executor.spin_once(timeout_sec=0.1)
            except BaseException as exc:  # noqa: BLE001 - shutdown races end the loop; anything else is told
                if self._closing.is_set() or not context.ok():
                    return
                if self.on_spin_error is not None:
                    self.on_spin_error(exc)

    def close(self, timeout: float = 1.5) -> None:
        """Executor down, thread joined, node destroyed, context shut down: in this order. Idempotent."""
        if self.node is None:
            return
        self._closing.set()
        _OPEN.discard(self)
        executor, thread, node, context = self._executor, self._thread, self.node, self._context
        self.node = self._executor = self._thread = self._context = None
        try:
            executor.shutdown(timeout_sec=timeout / 2)
        except Exception:  # noqa: BLE001 - a failing shutdown must not keep the rest from closing
            pass
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout / 2)
        try:
            node.destroy_node()
        except Exception:  # noqa: BLE001
            pass
        if thread is None or not thread.is_alive():
            context.try_shutdown()
        # else: the spin thread is stuck in a callback; shutting the context down under it would
        # abort the process. It is a daemon: it ends with the process.
