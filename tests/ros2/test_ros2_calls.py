"""Service calls (reply, timeout) and ROS 2 action goals (feedback, result, rejection, cancel on drop and stop)."""

from __future__ import annotations

import time

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import (  # noqa: F401 - fixtures
    Diagnostics,
    Running,
    doubling_service,
    fibonacci_server,
    peer,
    topic_prefix,
    wait_until,
)

from profeta_lang import Engine, Reactor, defining
from profeta_lang.ros2 import RosBridge


class go(Reactor):
    pass


def _engine(ros, plans, diags=None):
    """An engine with ``plans`` (a function that states them), ``got`` in their namespace, the node sensor."""
    got = []
    eng = Engine(reporter=diags if diags is not None else Diagnostics())
    with defining(eng):
        plans()
    for plan in eng.plans:
        plan.namespace["got"] = got
    eng.add_sensor(ros.node())
    return eng, got


def test_a_service_call_answers_with_a_reactor_and_a_timeout_is_action_failed(peer, topic_prefix):
    doubling_service(peer, topic_prefix + "/double")
    doubling_service(peer, topic_prefix + "/slow", delay=1.5)
    ros = RosBridge("agent_srv")
    double = ros.service(topic_prefix + "/double", "test_msgs/srv/BasicTypes", "double",
                         fields=("int32_value", "string_value"), reply="doubled", reply_fields=("int32_value", "string_value"))
    slow = ros.service(topic_prefix + "/slow", "test_msgs/srv/BasicTypes", "slow", fields="int32_value",
                       reply_fields="int32_value", timeout=0.3)
    nobody = ros.service(topic_prefix + "/nobody", "test_msgs/srv/BasicTypes", "nobody", fields="int32_value",
                         timeout=0.3)
    doubled, slow_reply = double.reply, slow.reply  # the replies' reactor classes
    from profeta_lang.engine.builtins import action_failed

    def plans():
        +go("N") >> [double("N", "abc"), slow("N"), nobody("N")]
        +doubled("N", "abc", "D", "S") >> ["got.append(('doubled', N, D, S))"]
        +slow_reply("N", "D") >> ["got.append(('late', N, D))"]
        +action_failed("Name", "Args", "Error") >> ["got.append(('failed', Name, Args, Error))"]

    diags = Diagnostics()
    eng, got = _engine(ros, plans, diags)
    run = Running(eng)
    assert wait_until(lambda: ros.bindings[0].client is not None and ros.bindings[0].client.service_is_ready())
    eng.assert_belief(go(21))
    assert wait_until(lambda: len(got) >= 3, 10)
    time.sleep(1.6)  # the slow server answers after its caller gave up: the late reply is ignored
    run.finish()
    assert ("doubled", 21, 42, "ABC") in got
    failed = sorted(g for g in got if g[0] == "failed")
    assert [(g[1], g[2]) for g in failed] == [("nobody", (21,)), ("slow", (21,))]
    assert "no reply from service" in failed[0][3] and "no server for it was seen" in failed[0][3]
    assert "within 0.3 s" in failed[1][3]
    assert not [g for g in got if g[0] == "late"]
    assert len(got) == 3
    assert all(d.handled for d in diags if "failed" in d.message)  # a plan handles action_failed (R19)


def _fib_classes(ros):
    """The answers of the fib action by their names (as a bindings module exports them)."""
    return {name: cls for name, cls in ros.classes().items() if name.startswith("fib_")}


def _fib(peer, topic_prefix, node_name, step, **fields):
    """A Fibonacci server on the fake robot and a bridge declaring ``fib(Order)`` for it."""
    log = []
    fibonacci_server(peer, topic_prefix + "/fib", log, step=step)
    ros = RosBridge(node_name)
    fib = ros.action(topic_prefix + "/fib", "test_msgs/action/Fibonacci", "fib", fields="order", **fields)
    return log, ros, fib, _fib_classes(ros)


def _start(ros, plans):
    """The engine running ``plans``, once its action client sees the server."""
    eng, got = _engine(ros, plans)
    run = Running(eng)
    assert wait_until(lambda: ros.bindings[0].client is not None and ros.bindings[0].client.server_is_ready())
    return eng, got, run


def test_a_fibonacci_goal_gives_accepted_feedback_and_result_and_a_big_one_is_rejected(peer, topic_prefix):
    log, ros, fib, c = _fib(peer, topic_prefix, "agent_fib", 0.01, feedback_fields="sequence", result_fields="sequence")

    def plans():
        +go("N") >> [fib("N")]
        +c["fib_accepted"]("N") >> ["got.append(('accepted', N))"]
        +c["fib_rejected"]("N") >> ["got.append(('rejected', N))"]
        +c["fib_feedback"]("N", "S") >> ["got.append(('feedback', N, len(S)))"]
        +c["fib_result"]("N", "Status", "S") >> ["got.append(('result', N, Status, S))"]

    eng, got, run = _start(ros, plans)
    eng.assert_belief(go(6))
    eng.assert_belief(go(99))
    assert wait_until(lambda: any(g[0] == "result" for g in got) and any(g[0] == "rejected" for g in got))
    run.finish()
    assert ("accepted", 6) in got and ("rejected", 99) in got
    assert [g for g in got if g[0] == "result"] == [("result", 6, "succeeded", (0, 1, 1, 2, 3, 5, 8))]
    feedback = [g[2] for g in got if g[0] == "feedback"]
    assert feedback and feedback == sorted(feedback) and feedback[-1] == 7
    assert got.index(("accepted", 6)) < got.index(next(g for g in got if g[0] == "feedback"))


def test_dropping_the_goal_that_sent_a_ros_action_cancels_it_r11(peer, topic_prefix):
    from profeta_lang import Goal

    class compute(Goal):
        pass

    log, ros, fib, c = _fib(peer, topic_prefix, "agent_cancel", 0.05, feedback_fields="sequence", result_fields="sequence")

    def plans():
        +go("N") >> [compute("N")]
        compute("N") >> [fib("N")]
        # enough: the goal is dropped, and with it the ROS 2 goal it started
        +c["fib_feedback"]("N", "S") / (lambda: len(S) == 4) >> ["got.append(('enough', N))", -compute("N")]
        +c["fib_result"]("N", "Status", "S") >> ["got.append(('result', N, Status, len(S)))"]

    eng, got, run = _start(ros, plans)
    eng.assert_belief(go(30))
    assert wait_until(lambda: any(g[0] == "result" for g in got))
    run.finish()
    assert ("enough", 30) in got
    assert ("cancel", 30) in log and ("canceled", 30) in log and ("done", 30) not in log
    result = next(g for g in got if g[0] == "result")
    assert result[2] == "canceled" and result[3] < 30


def test_retracting_the_belief_a_ros_action_serves_cancels_it_r09_and_stopping_cancels_the_rest(peer, topic_prefix):
    from profeta_lang import Belief

    class moving(Belief):
        pass

    log, ros, fib, c = _fib(peer, topic_prefix, "agent_cancel2", 0.05, result_fields=())

    def plans():
        +moving("N") >> [fib("N")]
        +c["fib_accepted"]("N") >> ["got.append(('accepted', N))"]
        +c["fib_result"]("N", "Status") >> ["got.append(('result', N, Status))"]

    eng, got, run = _start(ros, plans)
    eng.assert_belief(moving(30))
    eng.assert_belief(moving(31))
    assert wait_until(lambda: ("accepted", 30) in got and ("accepted", 31) in got)
    eng.retract_belief(moving(30))  # its reason is gone: goal 30 is cancelled, 31 goes on
    assert wait_until(lambda: ("result", 30, "canceled") in got)
    assert ("cancel", 31) not in log
    run.finish()  # the program stops: goal 31 is cancelled on the way out
    assert wait_until(lambda: ("canceled", 31) in log, 5), log
    assert ("done", 30) not in log and ("done", 31) not in log


def test_a_failure_of_the_goal_that_sent_a_ros_action_cancels_it_r12(peer, topic_prefix):
    from profeta_lang import Goal, fail

    class compute(Goal):
        pass

    log, ros, fib, c = _fib(peer, topic_prefix, "agent_cancel3", 0.05, result_fields=())

    def plans():
        +go("N") >> [compute("N")]
        compute("N") >> [fib("N"), fail("the goal gives up after sending")]
        -compute("N") >> ["got.append(('failed', N))"]
        +c["fib_result"]("N", "Status") >> ["got.append(('result', N, Status))"]

    eng, got, run = _start(ros, plans)
    eng.assert_belief(go(30))
    assert wait_until(lambda: any(g[0] == "result" for g in got))
    run.finish()
    assert ("failed", 30) in got
    assert ("result", 30, "canceled") in got
    assert ("cancel", 30) in log and ("done", 30) not in log
