"""Topics as beliefs (singleton, reactor, belief), actions that publish, QoS: against real ROS 2 nodes."""

from __future__ import annotations

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import peer, quick_peer, topic_prefix  # noqa: F401 - fixtures

import statistics
import time

import pytest
from std_msgs.msg import Int32, String
from geometry_msgs.msg import Pose2D

from profeta_lang import Engine, defining, show_line
from profeta_lang.ros2 import RosBridge

from rosutil import Diagnostics, Running, wait_until


def _connected(pub, n=1):
    return wait_until(lambda: pub.get_subscription_count() >= n, 10)


def _publish(pub, value, cls=Int32):
    msg = cls()
    msg.data = value
    pub.publish(msg)


def test_topic_to_singleton_reactor_and_belief_with_the_first_message_rule(peer, topic_prefix):
    ros = RosBridge("agent_kinds")
    pose = ros.topic(topic_prefix + "/pose", "geometry_msgs/msg/Pose2D", "pose", kind="singleton")
    tick = ros.topic(topic_prefix + "/tick", "std_msgs/msg/Int32", "tick", kind="reactor", fields="data")
    seen = ros.topic(topic_prefix + "/seen", "std_msgs/msg/String", "seen", kind="belief")
    events = []
    diags = Diagnostics()
    eng = Engine(reporter=diags)
    with defining(eng):
        +pose("X", "Y", "T") >> ["events.append(('pose', X, Y, T))"]
        +tick("N") >> ["events.append(('tick', N))"]
        +seen("S") >> ["events.append(('seen', S))"]
    for plan in eng.plans:
        plan.namespace["events"] = events
    eng.add_sensor(ros.node())
    run = Running(eng)
    pose_pub = peer.create_publisher(Pose2D, topic_prefix + "/pose", 10)
    tick_pub = peer.create_publisher(Int32, topic_prefix + "/tick", 10)
    seen_pub = peer.create_publisher(String, topic_prefix + "/seen", 10)
    assert _connected(pose_pub) and _connected(tick_pub) and _connected(seen_pub)
    for x in (1.0, 2.0, 3.0):
        pose_pub.publish(Pose2D(x=x, y=0.5, theta=90.0))
    for n in (7, 9, 8):
        _publish(tick_pub, n)
    for s in ("a", "b", "a"):
        _publish(seen_pub, s, String)
    ok = wait_until(lambda: len(events) >= 6 and any(f.name == "pose" and f.args[0] == 3.0 for f in eng.kb))
    assert ok, (events, list(eng.kb), diags.messages())
    time.sleep(0.2)  # nothing more is coming: the assertions below also check what did not happen
    run.finish()
    poses = [e for e in events if e[0] == "pose"]
    assert poses == [("pose", 1.0, 0.5, 90.0)]  # R04: only the first message of a singleton raises +pose
    assert [e for e in events if e[0] == "tick"] == [("tick", 7), ("tick", 9), ("tick", 8)]  # an event per message
    assert [e for e in events if e[0] == "seen"] == [("seen", "a"), ("seen", "b")]  # a fact per distinct value
    assert diags.messages() == []


def test_action_publishes_and_the_round_trip_through_a_robot_node_reaches_a_plan(quick_peer, topic_prefix):
    peer = quick_peer
    ros = RosBridge("agent_rt")
    ros.topic(topic_prefix + "/odom", "std_msgs/msg/Int32", "odom", kind="reactor", fields="data")
    cmd = ros.publisher(topic_prefix + "/cmd", "std_msgs/msg/Int32", "cmd", fields="data")
    odom = ros._names["odom"].belief_class
    arrived = {}
    eng = Engine(reporter=Diagnostics())
    with defining(eng):
        +odom("N") >> ["arrived[N] = now()", cmd("N")]
    for plan in eng.plans:
        plan.namespace.update(arrived=arrived, now=time.perf_counter)
    eng.add_sensor(ros.node())
    # The fake robot: answers a command N with odometry N + 1 (until 20).
    back = {}
    odom_pub = peer.create_publisher(Int32, topic_prefix + "/odom", 10)

    def on_cmd(msg):
        back[msg.data] = time.perf_counter()
        if msg.data < 20:
            _publish(odom_pub, msg.data + 1)

    peer.create_subscription(Int32, topic_prefix + "/cmd", on_cmd, 10)
    run = Running(eng)
    assert _connected(odom_pub)
    assert wait_until(lambda: ros.bindings[1].publisher is not None
                      and ros.bindings[1].publisher.get_subscription_count() >= 1)
    sent = time.perf_counter()
    _publish(odom_pub, 0)
    assert wait_until(lambda: 20 in back)  # about 10 ms with the single-threaded robot (quick_peer)
    run.finish()
    assert sorted(back) == list(range(21))  # every command reached the robot, each answer reached the plan
    trips = [back[n] - arrived[n] for n in range(1, 21)]
    assert all(t >= 0 for t in trips)
    print(f"\nround trip (belief -> plan -> publish -> robot): median {statistics.median(trips) * 1e3:.2f} ms; "
          f"21 hops in {(back[20] - sent) * 1e3:.1f} ms")


def test_a_latched_topic_is_seen_by_a_late_subscriber(peer, topic_prefix):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = peer.create_publisher(String, topic_prefix + "/map", latched)
    _publish(pub, "warehouse-v2", String)  # published before the program's node exists
    time.sleep(0.2)
    ros = RosBridge("agent_latched")
    mode = ros.topic(topic_prefix + "/map", "std_msgs/msg/String", "map_name", kind="singleton", qos="latched")
    eng = Engine(reporter=Diagnostics())
    eng.add_sensor(ros.node())
    run = Running(eng)
    ok = wait_until(lambda: any(f.name == "map_name" for f in eng.kb), 10)
    run.finish()
    assert ok
    assert [f.args for f in eng.kb if f.name == "map_name"] == [("warehouse-v2",)]


def test_an_incompatible_qos_is_a_warning_the_user_sees(peer, topic_prefix):
    from rclpy.qos import qos_profile_sensor_data

    fine = peer.create_publisher(Int32, topic_prefix + "/scan", 10)  # reliable feeds best effort: fine
    volatile = peer.create_publisher(Int32, topic_prefix + "/map2", 10)  # cannot feed a transient-local subscriber
    lossy = peer.create_publisher(Int32, topic_prefix + "/cmd3", qos_profile_sensor_data)  # best effort: nor a reliable one
    ros = RosBridge("agent_qos")
    ros.topic(topic_prefix + "/scan", "std_msgs/msg/Int32", "scan", kind="reactor", qos="sensor_data")
    ros.topic(topic_prefix + "/map2", "std_msgs/msg/Int32", "map2", kind="singleton", qos="latched")
    ros.topic(topic_prefix + "/cmd3", "std_msgs/msg/Int32", "cmd3", kind="reactor", qos="reliable")
    diags = Diagnostics()
    eng = Engine(reporter=diags)
    eng.add_sensor(ros.node())
    run = Running(eng)
    ok = wait_until(lambda: sum("incompatible QoS" in m for m in diags.messages()) >= 2, 10)
    time.sleep(0.3)
    run.finish()
    assert ok, diags.messages()
    del fine, volatile, lossy
    warned = sorted((d for d in diags if "incompatible QoS" in d.message), key=lambda d: d.message)
    assert len(warned) == 2  # once each, and only for the topics that cannot work
    assert topic_prefix + "/cmd3" in warned[0].message and "RELIABILITY" in warned[0].message
    assert topic_prefix + "/map2" in warned[1].message and "DURABILITY" in warned[1].message
    assert all(d.span is not None and d.span.file == __file__ for d in warned)


def test_use_sim_time_drives_the_engines_clock_and_timers_from_clock(peer, topic_prefix):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock

    from profeta_lang import Reactor, after
    from profeta_lang.ros2 import SimClock

    class go(Reactor):
        pass

    class rang(Reactor):
        pass

    clock_pub = peer.create_publisher(Clock, "/clock", 10)
    ros = RosBridge("agent_sim", use_sim_time=True)
    fired = []
    eng = Engine(reporter=Diagnostics())
    with defining(eng):
        +go() >> [after(5.0, "rang")]
        +rang() >> ["fired.append(now())"]
    for plan in eng.plans:
        plan.namespace.update(fired=fired, now=lambda: eng.clock.now())
    eng.add_sensor(ros.node())
    run = Running(eng)

    def at_100():
        clock_pub.publish(Clock(clock=Time(sec=100, nanosec=0)))
        return isinstance(eng.clock, SimClock) and eng.clock.now() >= 100.0

    assert wait_until(at_100, step=0.05)
    eng.assert_belief(go())
    time.sleep(0.5)
    assert fired == []  # real time passes, the simulator's does not: the timer waits
    for sec in range(101, 108):
        clock_pub.publish(Clock(clock=Time(sec=sec, nanosec=0)))
        time.sleep(0.05)
    assert wait_until(lambda: fired)
    run.finish()
    assert 105.0 <= fired[0] <= 107.0
