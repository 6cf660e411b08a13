"""W11: a ROS 2 topic message to the first action of the plan it triggers, and on to a published reply.

Two processes on this machine (the ``ros2`` extra installed). The robot
(``python -m bench.workloads.w11_ros2 robot N RATE``) publishes N
``geometry_msgs/Point`` pings at RATE per second on a reliable topic of
adequate depth, each stamped with CLOCK_MONOTONIC (one clock for every
process on Linux). The program, in this process, reads them as the reactor
``ping(K, T)``; its plan ``+ping(K, T) >> [took(T), pong(K, T)]`` records in
``took`` how long ago the ping was sent, then publishes the reply; the
robot records each reply's round trip and counts what came back.
Measured: median and p99 to the first action and of the round trip, and
how many of the N pings were lost at RATE.
"""

from __future__ import annotations

import json
import os
import random
import statistics
import subprocess
import sys
import time

TOPIC_PING, TOPIC_PONG = "/w11/ping", "/w11/pong"


def _percentiles(samples: list[float]) -> dict:
    us = sorted(s * 1e6 for s in samples)
    if not us:
        return {"median_us": None, "p99_us": None}
    return {"median_us": statistics.median(us), "p99_us": us[min(len(us) - 1, int(len(us) * 0.99))]}


def robot(n: int, rate: int) -> dict:
    """The robot's side: pings out, pongs back; its round trips and losses."""
    from geometry_msgs.msg import Point
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from profeta_lang.ros2.node import NodeRuntime

    qos = QoSProfile(depth=max(100, n), reliability=ReliabilityPolicy.RELIABLE)
    runtime = NodeRuntime("w11_robot")
    node = runtime.start()
    trips: dict[int, float] = {}
    node.create_subscription(Point, TOPIC_PONG, lambda m: m.x >= 0 and trips.setdefault(int(m.x), time.monotonic() - m.y), qos)
    pub = node.create_publisher(Point, TOPIC_PING, qos)
    end = time.monotonic() + 20
    while time.monotonic() < end and (pub.get_subscription_count() < 1 or node.count_publishers(TOPIC_PONG) < 1):
        time.sleep(0.01)
    time.sleep(0.3)  # both directions matched
    start = time.monotonic()
    for k in range(n):
        due = start + k / rate
        left = due - time.monotonic()
        if left > 0:
            time.sleep(left)  # not a busy wait: it would hold the GIL from the thread that takes the replies
        pub.publish(Point(x=float(k), y=time.monotonic(), z=0.0))
    sent_s = time.monotonic() - start
    end = time.monotonic() + 3
    while len(trips) < n and time.monotonic() < end:
        time.sleep(0.01)
    pub.publish(Point(x=-1.0, y=time.monotonic(), z=0.0))  # the end: the program stops
    time.sleep(0.2)
    runtime.close()
    return {"sent": n, "received": len(trips), "send_seconds": sent_s, **_percentiles(list(trips.values()))}


def ours(n: int, rate: int = 1000) -> dict:
    """The program's side, with the robot in a second process."""
    from profeta_lang import Action, defining
    from profeta_lang.engine import Engine
    from profeta_lang.ros2 import RosBridge

    from .common import quiet

    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))  # apart from other runs on the machine
    depth = max(100, n)
    ros = RosBridge("w11_agent")
    ping = ros.topic(TOPIC_PING, "geometry_msgs/msg/Point", "ping", kind="reactor", fields=("x", "y"), depth=depth)
    pong = ros.publisher(TOPIC_PONG, "geometry_msgs/msg/Point", "pong", fields=("x", "y"), depth=depth)
    samples: list[float] = []

    class took(Action):
        def execute(self) -> None:
            if self[0] < 0:
                self.engine.stop()
            else:
                samples.append(time.monotonic() - self[1])

    engine = Engine(reporter=quiet)
    with defining(engine):
        +ping("K", "T") >> [took("K", "T"), pong("K", "T")]
    engine.add_sensor(ros.node())
    engine.start()
    robot_proc = subprocess.Popen([sys.executable, "-m", "bench.workloads.w11_ros2", "robot", str(n), str(rate)],
                                  stdout=subprocess.PIPE, text=True)
    start = time.perf_counter()
    engine.run(wall_timeout=60)
    seconds = time.perf_counter() - start
    engine.shutdown()
    out, _ = robot_proc.communicate(timeout=30)
    far = json.loads(out.strip().splitlines()[-1])
    first = _percentiles(samples)
    return {
        "seconds": seconds,
        "first_median_us": first["median_us"],
        "first_p99_us": first["p99_us"],
        "trip_median_us": far["median_us"],
        "trip_p99_us": far["p99_us"],
        "sent": far["sent"],
        "received": far["received"],
        "rate": rate,
        "send_seconds": far["send_seconds"],
    }


if __name__ == "__main__" and len(sys.argv) == 4 and sys.argv[1] == "robot":
    print(json.dumps(robot(int(sys.argv[2]), int(sys.argv[3]))), flush=True)
