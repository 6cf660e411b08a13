"""When the robot goes away (R36): the bridge's watch over the ROS graph while the program runs.

A thread of the bridge looks every :data:`TICK` seconds at the peers of
each declaration:

* **Topics.** A topic that had a source (a publisher of the declared type
  in the graph, or a message heard) loses it when its last publisher
  leaves the graph, or, with ``lost_after S``, when no message came for S
  seconds. A source known only by its messages (it came and went between
  two looks, or the graph has not shown it yet) is lost by the graph once
  the graph shows none and no message came for :data:`GRAPH_LAG` seconds.
  Then the belief ``ros2_lost(Topic)`` is asserted
  (``+ros2_lost("/battery")`` is the event to react to), and a
  ``singleton`` topic's belief is retracted (``-battery(...)``): a reading
  that is no longer true is not kept as if it were. A ``belief`` topic's
  facts stay (each was true when said; a plan may retract them on
  ``+ros2_lost``); a reactor has nothing to retract. The topic is back
  when a message arrives again (or, without ``lost_after``, when a
  publisher reappears): ``ros2_lost(Topic)`` is retracted
  (``-ros2_lost``), and the next message asserts the singleton again
  (``+battery``).
* **Goals.** While a goal of an action runs (accepted, no result yet), the
  bridge asks its server every ``lost_after / 4`` seconds whether it is
  there: a cancel request for a goal id nobody has, which a live server
  answers "unknown goal" without touching its goals. No answer for
  ``lost_after`` seconds (2 by default), or the server gone from the graph,
  fails the goal: ``action_failed(Name, Args, Error)`` (R19), within
  ``lost_after`` + 2 ticks of the server's death. A result arriving after
  that is ignored.
* **Types.** When a peer appears, its advertised type is compared with the
  declared one (:mod:`.graph`); a mismatch is an error at the declaration.

The graph alone learns of a killed process only when its DDS lease ends
(20 s with Fast DDS's defaults); a node that exits cleanly leaves at once.
``lost_after`` bounds the wait whatever the peer's lease.
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any

from ..core import ir
from ..core.entities import Belief, BeliefKind
from ..core.errors import Diagnostic, Severity
from . import graph, messages

__all__ = ["Watcher", "LOST", "TICK", "GRAPH_LAG", "GOAL_LOST_AFTER", "set_lost_after", "ros2_lost"]

#: The belief that says a topic lost its source: ``ros2_lost(Topic)``.
LOST = "ros2_lost"


class ros2_lost(Belief):  # noqa: N801 - named as plans name it
    """``ros2_lost(Topic)``: the topic lost its source (R36); a bindings module imports it for its plans."""

    arity = 1


#: How often the watcher looks at the graph, seconds.
TICK = 0.1
#: How long a source heard but never seen in the graph may stay out of it before it is lost, seconds.
#: The graph learns of a publisher a little after its first message may arrive; a source known
#: only by its messages is not declared lost inside that lag.
GRAPH_LAG = 0.5
#: How long a running goal's server may stay silent before the goal fails, seconds, by default.
GOAL_LOST_AFTER = 2.0


def set_lost_after(binding: Any, seconds: Any, default: float | None = None) -> None:
    """Give a topic or goal binding its ``lost_after`` (None: ``default``); checked."""
    if seconds is None:
        binding.lost_after = default
        return
    if not isinstance(seconds, (int, float)) or isinstance(seconds, bool) or seconds <= 0:
        raise ValueError(f"lost_after is a number of seconds above 0, not {seconds!r}")
    binding.lost_after = float(seconds)


class _TopicState:
    __slots__ = ("count", "ours", "msg", "heard", "lost", "by_graph", "had_ours", "had_msg", "told")

    def __init__(self) -> None:
        self.count = 0  # publishers on the topic's name, any type
        self.ours = 0  # of them, those of the declared type
        self.msg: Any = None  # the last message seen (the binding's ``last_msg``)
        self.heard = 0.0  # when it was seen
        self.lost = False
        self.by_graph = False  # lost because the publishers left (not by silence)
        self.had_ours = False  # a publisher of the declared type was seen (since the last loss)
        self.had_msg = False  # a message was heard (since the last loss): a publisher was there
        self.told: set = set()  # mismatched types reported already


class _GoalState:
    __slots__ = ("client", "probe", "sent", "answered", "active")

    def __init__(self, client: Any) -> None:
        self.client = client  # the cancel service of the action, for probes
        self.probe: Any = None  # the probe's future while it is out
        self.sent = 0.0
        self.answered = 0.0
        self.active = False


class Watcher:
    """The bridge's watch over the graph: lost and returning sources, vanished servers, wrong types."""

    def __init__(self, bridge: Any, node: Any, engine: Any):
        from action_msgs.srv import CancelGoal

        from .bindings import GoalBinding, PublishBinding, TopicBinding

        self.bridge, self.node, self.engine = bridge, node, engine
        self.topics = {b: _TopicState() for b in bridge.bindings if isinstance(b, TopicBinding)}
        self.publishers = {b: _TopicState() for b in bridge.bindings if isinstance(b, PublishBinding)}
        self.goals = {b: _GoalState(node.create_client(CancelGoal, b.server.rstrip("/") + "/_action/cancel_goal"))
                      for b in bridge.bindings if isinstance(b, GoalBinding)}
        self._cancel_type = CancelGoal
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"ros2-watch-{bridge.node_name}")

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        """End the watch (before the node closes); waits for the thread's current look to end."""
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(1.0)

    def _run(self) -> None:
        while True:  # the first look at once: what the graph holds when the program starts
            try:
                self.look(time.monotonic())
            except Exception as exc:  # noqa: BLE001 - the node closing under a look ends nothing else
                if self._stop.is_set():
                    return
                self.bridge._spin_error(exc)
            if self._stop.wait(TICK):
                return

    # ------------------------------------------------------------ one look

    def look(self, now: float) -> None:
        """Compare the graph with what was seen at the last look, and say what changed."""
        for binding, state in self.topics.items():
            self._topic(binding, state, now)
        for binding, state in self.publishers.items():
            self._types(binding, state, "publish", self.node.count_subscribers, self.node.get_subscriptions_info_by_topic)
        for binding, state in self.goals.items():
            self._goal(binding, state, now)

    def _types(self, binding: Any, state: _TopicState, kind: str, count: Any, infos: Any) -> None:
        """Recount a topic's peers; when their number changed, check the types of those there now."""
        n = count(binding.topic)
        if n == state.count:
            return
        state.count = n
        declared = messages.type_label(binding.cls)
        types = [info.topic_type for info in infos(binding.topic)]
        state.ours = sum(1 for t in types if t == declared)
        wrong = tuple(sorted({t for t in types if t != declared} - state.told))
        if wrong:
            state.told.update(wrong)
            error = graph.mismatch(kind, binding.topic, declared, wrong)
            _report_at(binding, getattr(binding, "type_span", None) or binding.span, error, f"declare it as {wrong[0]}")

    def _topic(self, binding: Any, state: _TopicState, now: float) -> None:
        self._types(binding, state, "topic", self.node.count_publishers, self.node.get_publishers_info_by_topic)
        msg = binding.last_msg
        if msg is not state.msg:
            state.msg, state.heard, state.had_msg = msg, now, True
            if state.lost:
                self._back(binding, state, "a message arrived")
        if state.ours and not state.had_ours:
            state.had_ours = True
            if state.msg is None:
                state.heard = now  # lost_after counts from the publisher's arrival until its first message
            if state.lost and state.by_graph and binding.lost_after is None:
                self._back(binding, state, "a publisher is back")
        if state.lost:
            return
        if state.ours == 0 and (state.had_ours or (state.had_msg and now - state.heard >= GRAPH_LAG)):
            # had_msg alone: a publisher the looks never saw (it came and went between two of them,
            # or under load before the first), gone from the graph with no message for GRAPH_LAG
            state.had_ours = state.had_msg = False
            self._lose(binding, state, "its last publisher left the ROS graph", True)
        elif (binding.lost_after is not None and (state.had_ours or state.msg is not None)
              and now - state.heard > binding.lost_after):
            self._lose(binding, state, f"no message for {binding.lost_after:g} s (lost_after)", False)

    def _lose(self, binding: Any, state: _TopicState, why: str, by_graph: bool) -> None:
        state.lost, state.by_graph = True, by_graph
        engine = self.engine
        engine.assert_belief(ir.Atom(LOST, (binding.topic,)), kind=BeliefKind.BELIEF)
        retracted = ""
        if binding.belief_kind is BeliefKind.SINGLETON and binding.convert is None and state.msg is not None:
            values = tuple(messages.read_field(state.msg, path) for path, _ in binding.paths)
            engine.retract_belief(ir.Atom(binding.name, values), kind=BeliefKind.SINGLETON)
            retracted = f"; {binding.name}(...) is retracted"
        binding.report(Severity.WARNING, f"topic {binding.topic} lost its source: {why}{retracted}; "
                       f"{LOST}({binding.topic!r}) holds until it is back")

    def _back(self, binding: Any, state: _TopicState, why: str) -> None:
        state.lost = False
        self.engine.retract_belief(ir.Atom(LOST, (binding.topic,)), kind=BeliefKind.BELIEF)
        binding.report(Severity.WARNING, f"topic {binding.topic} is back: {why}", handled=True)

    # ------------------------------------------------------------ goals

    def _goal(self, binding: Any, state: _GoalState, now: float) -> None:
        tracker = self.bridge.tracker
        running = [r for r in (tracker.active if tracker is not None else ())
                   if r.name == binding.name and r.handle is not None and not r.done]
        if not running:
            state.active, state.probe = False, None
            return
        if not state.active:  # the first look with a goal running: the server answered it just now
            state.active, state.answered, state.sent = True, now, 0.0
        probe = state.probe
        if probe is not None and probe.done():
            state.probe, state.answered = None, now
        limit = binding.lost_after
        if binding.client is not None and not binding.client.server_is_ready():
            why = "its server left the ROS graph"
        elif now - state.answered > limit:
            why = f"its server did not answer for {limit:g} s (lost_after)"
        else:
            if state.probe is None and now - state.sent >= limit / 4:
                state.sent, state.probe = now, state.client.call_async(self._probe_request())
            return
        state.active, state.probe = False, None
        for record in running:
            record.lost = True  # a late result is ignored (bindings.GoalBinding)
            tracker.finished(record)
            binding.fail_async(record.args, f"the goal was running on action server {binding.server}, but {why}")

    def _probe_request(self) -> Any:
        """A cancel request for a goal id nobody has: a live server answers it and changes nothing."""
        request = self._cancel_type.Request()
        request.goal_info.goal_id.uuid = list(os.urandom(16))  # stamp 0 and an unknown id: that goal only
        return request


def _report_at(binding: Any, span: Any, message: str, hint: str) -> None:
    """An error at ``span`` (a .pfa line's type token), through the engine's reporter, as ``binding.report``."""
    engine = binding.bridge.engine
    if engine is not None:
        try:
            engine.reporter(Diagnostic(Severity.ERROR, message, span, hint, "ros2"))
        except Exception:  # noqa: BLE001 - a broken reporter must not end the watch
            pass
