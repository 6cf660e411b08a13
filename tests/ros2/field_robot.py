"""A robot node of its own process for the field tests (liveness, types, start-up): run, not imported by pytest.

    python field_robot.py PREFIX [BATTERY_TYPE]

Publishes ``PREFIX/battery`` (``std_msgs/msg/Float32`` 0.5 every 0.05 s, or
``Int32`` 7 with ``Int32``), serves ``test_msgs/action/Fibonacci`` on
``PREFIX/fib`` (a step every 0.1 s), serves ``test_msgs/srv/BasicTypes`` on
``PREFIX/double`` (int32_value doubled) and subscribes ``PREFIX/cmd_vel``.
Prints ``up`` when all of it exists, then ``goal N``, ``done N`` and
``cmd X`` lines (flushed) as they happen. SIGINT and SIGTERM end it cleanly
(its node leaves the graph at once); SIGKILL is a robot that dies.
"""

from __future__ import annotations

import sys
import threading
import time

import rclpy
from geometry_msgs.msg import Twist
from rclpy.action import ActionServer
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Float32, Int32
from test_msgs.action import Fibonacci
from test_msgs.srv import BasicTypes


_SAY = threading.Lock()


def say(*words) -> None:
    """One whole line on stdout: the executor's threads print at once, and print() writes word by word."""
    with _SAY:
        sys.stdout.write(" ".join(map(str, words)) + "\n")
        sys.stdout.flush()


def main() -> None:
    prefix = sys.argv[1]
    int_battery = len(sys.argv) > 2 and sys.argv[2] == "Int32"
    rclpy.init()
    node = Node("field_robot")
    group = ReentrantCallbackGroup()
    battery = node.create_publisher(Int32 if int_battery else Float32, prefix + "/battery", 10)
    node.create_timer(0.05, lambda: battery.publish(Int32(data=7) if int_battery else Float32(data=0.5)))
    node.create_subscription(Twist, prefix + "/cmd_vel", lambda m: say("cmd", m.linear.x), 10)

    def execute(handle):
        order = handle.request.order
        say("goal", order)
        seq = [0, 1]
        for _ in range(1, order):
            if handle.is_cancel_requested:
                handle.canceled()
                return Fibonacci.Result(sequence=seq)
            seq.append(seq[-1] + seq[-2])
            handle.publish_feedback(Fibonacci.Feedback(sequence=seq))
            time.sleep(0.1)
        handle.succeed()
        say("done", order)
        return Fibonacci.Result(sequence=seq)

    ActionServer(node, Fibonacci, prefix + "/fib", execute, callback_group=group)

    def double(request, response):
        response.int32_value = request.int32_value * 2
        return response

    node.create_service(BasicTypes, prefix + "/double", double, callback_group=group)
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    say("up")
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
