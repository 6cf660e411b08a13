"""``RosBridge``: declare a program's topics, publishers, services and ROS 2 actions in Python.

A bindings module (the one a ``.pfa`` file imports with ``from my_robot
import *``) makes one bridge and declares what the program reads and does::

    from profeta_lang.ros2 import RosBridge

    ros = RosBridge("forklift")
    ros_node = ros.node                              # `sensor ros_node()` opens the node
    pose = ros.topic("/pose", "geometry_msgs/msg/Pose2D", "pose", kind="singleton", qos="sensor_data")
    cmd_vel = ros.publisher("/cmd_vel", "geometry_msgs/msg/Twist", "cmd_vel", fields=("linear.x", "angular.z"))

Each declaration is checked at once (the type imports, the field paths
exist, the QoS is one the bridge knows) and returns the class a program
uses: a belief class for a topic, an action class for the others.

The node opens when the engine starts (the ``start()`` hook, R20, of the
``node`` sensor or of any bridge action the plans use) and closes when it
shuts down (``stop()`` hooks: halt, the end of ``profeta run``, Ctrl-C,
SIGTERM), in the order that cannot abort the process (see :mod:`.node`).
"""

from __future__ import annotations

import re
import threading
import weakref
from typing import Any, Callable

from ..core import ir
from ..core.entities import Action, AsyncSensor, Belief, Reactor, Sensor
from ..core.errors import Diagnostic, Severity
from ..core.faults import describe
from .bindings import (
    BELIEF_KINDS,
    Binding,
    GoalBinding,
    PublishBinding,
    ServiceBinding,
    TopicBinding,
    _checked,
)
from .clock import SimClock
from .closing import linger, wait_for_cancels
from .errors import Ros2DeclarationError, caller_span
from .goals import GoalTracker
from .liveness import GOAL_LOST_AFTER, Watcher, set_lost_after
from .node import NodeRuntime, ros_available
from .replay import attach_replayed, replay_outputs
from .startup import wait_for_subscriber, wait_matched

__all__ = ["RosBridge", "RosAction"]

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
_TOPIC = re.compile(r"~?/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*\Z")


class RosAction(Action):
    """The base of the bridge's action classes: a non-blocking ``execute`` and the node's hooks."""

    _binding: Binding

    def start(self) -> None:
        self._binding.bridge.attach(self.engine)

    def stop(self) -> None:
        self._binding.bridge.detach(self.engine)

    def execute(self) -> None:
        self._binding.execute(self.args)


class _NodeSensor(AsyncSensor):
    """Opens the bridge's node when the engine starts and closes it when it stops; reads nothing.

    An AsyncSensor so that the engine idles waiting for input (a synchronous
    sensor would make it wake every poll period).
    """

    period = 1.0
    _bridge: "RosBridge"

    def start(self) -> None:
        self._bridge.attach(self.engine)

    def stop(self) -> None:
        self._bridge.detach(self.engine)

    def sense(self) -> None:
        return None


class _LockstepNodeSensor(Sensor):
    """The node's sensor of a lockstep bridge: synchronous, as the lock-step sensor next to it is.

    (On a virtual clock an AsyncSensor is polled at its own period, which
    would put cycles of its own among the simulator's steps.)
    """

    _bridge: "RosBridge"
    start = _NodeSensor.start
    stop = _NodeSensor.stop

    def sense(self) -> None:
        return None


class RosBridge:
    """One ROS 2 node for a program, and the declarations that bind it.

    ``node_name`` and ``namespace`` name the node; ``use_sim_time=True``
    drives the engine's clock from ``/clock`` (a simulator's time): the
    engine's clock is replaced by a :class:`~profeta_lang.ros2.clock.SimClock`
    when the node opens, unless the engine was made with ``clock=bridge.clock``.
    ``virtual_time=True`` lets the node run under a virtual clock: only for a
    simulator that follows the program's own time in lock-step (the forklift
    showcase, ``programs/ros2``); a robot lives in real time.
    ``lockstep=True`` (which allows the virtual clock too) holds what the
    topics bring instead of handing it to the engine: a sensor of the
    program's takes it each cycle with :meth:`take`, after asking the
    simulator to step, so that readings count in the cycle they were asked
    for, as an in-process world's sensors do (R01).
    """

    def __init__(self, node_name: str = "profeta", *, namespace: str = "", use_sim_time: bool = False,
                 virtual_time: bool = False, lockstep: bool = False, span: ir.Span | None = None):
        span = span or caller_span()
        self._check_ros(span)
        if not isinstance(node_name, str) or not _NAME.match(node_name):
            raise Ros2DeclarationError(f"a node name is letters, digits and _, starting with a letter: not {node_name!r}",
                                       span, None, "ros2")
        self.node_name = node_name
        self.namespace = namespace
        self.use_sim_time = bool(use_sim_time)
        self.virtual_time = bool(virtual_time or lockstep)
        self.lockstep = bool(lockstep)
        self.replayed: Any = None  # a replay's RecordedOutputs: no node opens (ros2/replay.py)
        self._refused: Any = None  # the engine whose virtual clock was refused (said once)
        self.last_sent: float | None = None  # when a publisher last sent (time.monotonic): close() lingers after it
        self._held: list = []  # (declaration order, reading), with lockstep
        self._held_changed = threading.Condition()
        self.span = span
        self.bindings: list[Binding] = []
        self._names: dict[str, Binding] = {}
        self.engine: Any = None
        self.runtime: NodeRuntime | None = None
        self.tracker: GoalTracker | None = None
        self.watcher: Watcher | None = None
        self.clock = SimClock() if self.use_sim_time else None
        self._users = 0
        self._lock = threading.RLock()
        #: The sensor class whose line, ``sensor <name>()``, opens the node with the program.
        self.node = type(node_name + "_node", (_LockstepNodeSensor if lockstep else _NodeSensor,),
                         {"_bridge": self, "__module__": "profeta_lang.ros2.declared"})

    # ------------------------------------------------------------ declarations

    @staticmethod
    def _check_ros(span: ir.Span | None) -> None:
        missing = ros_available()
        if missing is not None:
            raise Ros2DeclarationError(f"ROS 2 is not installed ({missing})", span,
                                       'install the extra: pip install "profeta_lang[ros2]"', "ros2")

    @staticmethod
    def _named(value: Any, what: str, base: type, span: ir.Span | None) -> tuple[str, type | None]:
        """``(name, class or None)`` of a declaration's name: a string, or a class written in the bindings.

        A class (``class pose(SingletonBelief): pass``) is what ``profeta check``
        sees without running the module; the bridge binds it.
        """
        if isinstance(value, type):
            if not issubclass(value, base):
                raise Ros2DeclarationError(f"the {what} class {value.__name__} must be a subclass of {base.__name__}",
                                           span, None, "ros2")
            return getattr(value, "name", None) if isinstance(getattr(value, "name", None), str) else value.__name__, value
        return value, None

    def _claim(self, name: str, what: str, span: ir.Span | None) -> None:
        if not isinstance(name, str) or not _NAME.match(name):
            raise Ros2DeclarationError(f"the {what} name must be a name like `pose`, not {name!r}", span, None, "ros2")
        old = self._names.get(name)
        if old is not None:
            raise Ros2DeclarationError(f"`{name}` is already declared by this bridge (as a {old.kind_word}"
                                       f"{' at ' + str(old.span) if old.span else ''})", span, None, "ros2")

    @staticmethod
    def _check_topic(topic: str, span: ir.Span | None, what: str = "topic") -> None:
        if not isinstance(topic, str) or not _TOPIC.match(topic):
            raise Ros2DeclarationError(f"{topic!r} is not a ROS {what} name (like '/robot/pose')", span, None, "ros2")

    def _add(self, binding: Binding, *names: str) -> None:
        self.bindings.append(binding)
        for name in names:
            self._names[name] = binding

    def topic(self, topic: str, msg_type: str, belief: Any, *, kind: str | None = None, fields: Any = None,
              qos: Any = "reliable", depth: int | None = None, convert: Callable | None = None,
              lost_after: float | None = None, span: ir.Span | None = None) -> type:
        """Messages on ``topic`` become the belief ``belief(values...)``; returns its class.

        ``kind``: ``"singleton"`` for state (the latest pose; under R04 only
        the first message raises ``+belief``, later ones replace it
        silently: pair it with a ``"reactor"`` topic or a sensor for
        changes), ``"reactor"`` for an event per message, ``"belief"`` for a
        fact per distinct value (they stay in the KB). ``fields``: a field
        path per argument (``("x", "y")``, ``"pose.position.x"``); by default
        every leaf field, in order. ``convert(msg)`` instead returns the
        arguments itself (or raises, reported once). ``qos``: ``"sensor_data"``,
        ``"reliable"`` or ``"latched"``, or a dict (see :mod:`.qos`).
        ``convert(msg)`` may also return what a sensor's ``sense()`` does:
        None, a belief, ``+b``, ``-b`` (a retraction) or a list of those.
        ``lost_after``: no message for that many seconds makes the topic lost
        (R36, :mod:`.liveness`), as its last publisher leaving does.
        ``span``, for every declaration: where it is written (by default the
        caller's line; the ``.pfa`` compiler gives its ``ros2`` line).
        """
        span = span or caller_span()
        belief, cls = self._named(belief, "belief", Belief, span)
        if cls is not None:
            own = {v: k for k, v in BELIEF_KINDS.items()}[cls.kind]
            if kind is not None and kind != own:
                raise Ros2DeclarationError(f"{belief} is a {own} class; kind={kind!r} says otherwise", span, None, "ros2")
            kind = own
        self._claim(belief, "belief", span)
        self._check_topic(topic, span)
        binding = TopicBinding(self, belief, topic, msg_type, kind or "singleton", fields, qos, depth, convert, span,
                               cls)
        _checked(set_lost_after, binding, lost_after, span=span)
        self._add(binding, belief)
        if binding.arity is not None:
            binding.belief_class.arity = binding.arity  # for the compiler's argument counts, as an action's
        return binding.belief_class

    def publisher(self, topic: str, msg_type: str, action: Any, *, fields: Any = None, qos: Any = "reliable",
                  depth: int | None = None, wait_match: float | None = None, span: ir.Span | None = None) -> type:
        """The action ``action(args...)`` publishes a message on ``topic``, an argument per field path.

        ``wait_match``: at start-up, hold messages until a subscriber matched, up to that many seconds (2; 0: none).

        ``action`` is a name, or a :class:`RosAction` subclass written in the
        bindings module (as for every declaration here: what ``profeta check``
        sees without running the module).
        """
        span = span or caller_span()
        action, cls = self._named(action, "action", RosAction, span)
        self._claim(action, "action", span)
        self._check_topic(topic, span)
        binding = PublishBinding(self, action, topic, msg_type, fields, qos, depth, span)
        _checked(wait_for_subscriber, binding, wait_match, span=span)
        self._add(binding, action)
        return self._action_class(binding, cls)

    def service(self, service: str, srv_type: str, action: Any, *, fields: Any = None, reply: Any = None,
                reply_fields: Any = None, timeout: float = 5.0, span: ir.Span | None = None) -> type:
        """The action ``action(args...)`` calls ``service``.

        The reply raises the reactor ``reply(args..., reply values...)``
        (``reply`` defaults to ``<action>_reply``); no reply within
        ``timeout`` seconds, or an error, raises ``action_failed(action,
        Args, Error)`` as an AsyncAction's failure does (R19).
        """
        span = span or caller_span()
        action, cls = self._named(action, "action", RosAction, span)
        self._claim(action, "action", span)
        reply_name, reply_cls = self._named(reply or f"{action}_reply", "reply", Reactor, span)
        reply = reply_cls or reply_name
        self._claim(reply_name, "reply", span)
        self._check_topic(service, span, "service")
        binding = ServiceBinding(self, action, service, srv_type, fields, reply, reply_fields, timeout, span)
        self._add(binding, action, reply_name)
        return self._action_class(binding, cls)

    def action(self, server: str, action_type: str, action: Any, *, fields: Any = None, feedback_fields: Any = None,
               result_fields: Any = None, accepted: Any = None, rejected: Any = None,
               feedback: Any = None, result: Any = None, accept_timeout: float = 5.0,
               lost_after: float | None = None, span: ir.Span | None = None) -> type:
        """The action ``action(args...)`` sends a goal to the ROS 2 action ``server``.

        Its answers are reactors, each starting with the goal's arguments:
        ``<action>_accepted(args...)``, ``<action>_rejected(args...)``,
        ``<action>_feedback(args..., feedback values...)`` and
        ``<action>_result(args..., Status, result values...)`` with Status
        ``"succeeded"``, ``"canceled"`` or ``"aborted"``. No answer to the goal
        within ``accept_timeout`` seconds raises ``action_failed``. The goal
        is cancelled when the intention it serves is dropped (R09, R11, R12)
        or the program stops. A goal that waits for its server's result fails
        (``action_failed``) when the server leaves or answers no probe for
        ``lost_after`` seconds (2 by default; R36, :mod:`.liveness`).
        """
        span = span or caller_span()
        action, cls = self._named(action, "action", RosAction, span)
        self._claim(action, "action", span)
        given = {"accepted": accepted, "rejected": rejected, "feedback": feedback, "result": result}
        events, classes = {}, {}
        for word, value in given.items():
            name, event_cls = self._named(value or f"{action}_{word}", word, Reactor, span)
            self._claim(name, word, span)
            events[word] = name
            if event_cls is not None:
                classes[word] = event_cls
        self._check_topic(server, span, "action")
        binding = GoalBinding(self, action, server, action_type, fields, feedback_fields, result_fields, events,
                              accept_timeout, span)
        binding.event_classes.update(classes)
        _checked(set_lost_after, binding, lost_after, GOAL_LOST_AFTER, span=span)
        self._add(binding, action, *events.values())
        return self._action_class(binding, cls)

    def _action_class(self, binding: Binding, cls: type | None = None) -> type:
        if cls is None:
            cls = type(binding.name, (RosAction,), {"__module__": "profeta_lang.ros2.declared",
                                                    "__doc__": f"ROS 2 {binding.kind_word} binding declared at {binding.span}"})
        cls._binding = binding
        for word, event_cls in binding.event_classes.items():  # double.reply, fib.result ...: the answers' classes
            setattr(cls, word, event_cls)
        cls.arity = binding.arity
        binding.action_class = cls
        return cls

    def classes(self) -> dict[str, type]:
        """Every class the declarations made, by name: beliefs, actions, answers, and the node sensor."""
        out: dict[str, type] = {self.node.__name__: self.node}
        for binding in self.bindings:
            if isinstance(binding, TopicBinding):
                out[binding.name] = binding.belief_class
            else:
                out[binding.name] = binding.action_class
                for cls in binding.event_classes.values():
                    out[cls.__name__] = cls
        return out

    def export(self, namespace: dict) -> list[str]:
        """Put :meth:`classes` into ``namespace`` (a bindings module's ``globals()``); their names.

        Add the names to the module's ``__all__`` if it has one, so that
        ``from my_robot import *`` in a ``.pfa`` file sees them.
        """
        classes = self.classes()
        namespace.update(classes)
        if isinstance(namespace.get("__all__"), list):
            namespace["__all__"].extend(n for n in classes if n not in namespace["__all__"])
        return list(classes)

    # ------------------------------------------------------------ running

    @staticmethod
    def of(engine: Any) -> "RosBridge":
        """The bridge whose node runs for ``engine`` (for Python code of a program whose bridge a ``.pfa`` file made).

        Raises ``LookupError`` before the node opens (the engine's start).
        """
        bridge = _ATTACHED.get(engine)
        if bridge is None:
            raise LookupError("no ROS 2 node runs for this engine (yet): it opens when the engine starts")
        return bridge

    def hold(self, order: int, reading: Any) -> None:
        """Keep a topic's reading for :meth:`take` (lockstep; called on the executor thread)."""
        with self._held_changed:
            self._held.append((order, reading))
            self._held_changed.notify_all()

    def wait_held(self, count: int, seconds: float) -> bool:
        """Wait until at least ``count`` readings are held (lockstep); False when ``seconds`` pass first."""
        with self._held_changed:
            return self._held_changed.wait_for(lambda: len(self._held) >= count, timeout=seconds)

    def take(self) -> list:
        """The readings held since the last call, in the order their topics are declared (a topic's own in order).

        What a sensor's ``sense()`` returns: beliefs, ``+b`` and ``-b``.
        """
        with self._held_changed:
            held, self._held = self._held, []
        return [reading for _, reading in sorted(held, key=lambda item: item[0])]  # sorted() is stable

    def send(self, action: str, *args: Any) -> None:
        """Run the declared action ``action`` with ``args`` from Python (an action of your own, on the engine thread)."""
        binding = self._names.get(action)
        if binding is None or not hasattr(binding, "execute"):
            raise KeyError(f"no action `{action}` is declared by the bridge {self.node_name}")
        binding.execute(tuple(args))

    def wait_matched(self, names: tuple[str, ...], seconds: float) -> bool:
        """Wait until each named topic or publisher has a peer (a publisher its subscriber and so on)."""
        return wait_matched(self, [self._names[n] for n in names], seconds)

    def not_open_message(self) -> str:
        return (f"the ROS 2 node {self.node_name} is not open: add `sensor {self.node.__name__}()` to the program "
                f"(or run the engine: the node opens when it starts)")

    def attach(self, engine: Any) -> None:
        """Open the node for ``engine`` (once; every hook that attaches also detaches)."""
        with self._lock:
            if self.engine is not None and self.engine is not engine:
                raise RuntimeError(f"the ROS 2 node {self.node_name} already runs for another engine")
            self._users += 1
            if self.runtime is not None or self.replayed is not None:
                return
            outputs = replay_outputs(engine)
            if outputs is not None:  # a replay: no node, no graph; the recording answers (ros2/replay.py)
                attach_replayed(self, engine, outputs)
                _ATTACHED[engine] = self  # RosBridge.of(engine) finds it, as in the recorded run
                return
            if engine.clock.virtual and not self.virtual_time:
                self._users -= 1
                if self._refused is engine:
                    return  # said once, at the line (each hook of the node's would say it again)
                self._refused = engine
                raise Ros2DeclarationError(
                    "a ROS 2 program runs on real time, but this engine's clock is virtual (option virtual_time)",
                    self.span, "drop it, or follow a simulator's /clock (`option use_sim_time = True`); "
                    "`--replay` runs a recorded ROS 2 run on virtual time without a node", "ros2")
            self.engine = engine
            runtime = NodeRuntime(self.node_name, self.namespace, use_sim_time=self.use_sim_time)
            runtime.on_spin_error = self._spin_error

            def prepare(node: Any) -> None:  # before the executor spins (NodeRuntime.start says why)
                # (attached first: once a binding is made, a peer may see the node in the graph, and a program's
                # code that saw it there finds the bridge: RosBridge.of)
                self.runtime = runtime
                _ATTACHED[engine] = self
                if any(isinstance(b, GoalBinding) for b in self.bindings):
                    self.tracker = GoalTracker(engine)
                    self.tracker.observe()
                for binding in self.bindings:
                    binding.open(node, engine)
                if self.clock is not None:  # after the topics: the executor takes a tick's readings before its time
                    self._follow_clock(node, engine)

            try:
                node = runtime.start(prepare)
            except BaseException:
                if _ATTACHED.get(engine) is self:
                    del _ATTACHED[engine]
                if self.tracker is not None:
                    self.tracker.unobserve()
                self.engine, self._users, self.runtime, self.tracker = None, 0, None, None
                raise
            if not self.lockstep:  # a simulator in lock-step has no graph to watch (R36)
                self.watcher = Watcher(self, node, engine)
                self.watcher.start()

    def _follow_clock(self, node: Any, engine: Any) -> None:
        from rclpy.qos import qos_profile_sensor_data
        from rosgraph_msgs.msg import Clock as ClockMsg

        clock = self.clock
        node.create_subscription(ClockMsg, "/clock", lambda m: clock.feed(m.clock.sec + m.clock.nanosec * 1e-9),
                                 qos_profile_sensor_data)
        if engine.clock is not clock:
            engine.clock = clock  # before the first cycle: nothing has read the old clock's time yet
        if not clock.started.wait(min(1.0, engine.hook_timeout / 2)):
            self._report(Severity.WARNING, "use_sim_time: no /clock message yet; the program's time stands at 0 "
                         "until the simulator publishes one")

    def _spin_error(self, exc: BaseException) -> None:
        self._report(Severity.ERROR, f"a ROS 2 callback raised {describe(exc)}; the node goes on")

    def _report(self, severity: Severity, message: str) -> None:
        engine = self.engine
        if engine is not None:
            try:
                engine.reporter(Diagnostic(severity, message, self.span, None, "ros2"))
            except Exception:  # noqa: BLE001
                pass

    def detach(self, engine: Any) -> None:
        """One user fewer; the last one closes the node (cancelling active goals first)."""
        with self._lock:
            if self.engine is not engine or self._users == 0:
                return
            self._users -= 1
            if self._users == 0:
                self.close()

    def close(self, cancel_wait: float = 0.4) -> None:
        """Cancel active goals (waiting briefly for the servers to hear it), linger past the last message, close the node."""
        with self._lock:
            runtime, tracker, watcher = self.runtime, self.tracker, self.watcher
            self.runtime = self.tracker = self.watcher = self.replayed = None
            if watcher is not None:
                watcher.stop()
            if tracker is not None:
                tracker.unobserve()
                records = tracker.cancel_all("the program stops")
                wait_for_cancels(records, cancel_wait)
            linger(self)  # the last messages reach the robot before the node goes (closing.py)
            for binding in self.bindings:
                binding.close()
            if runtime is not None:
                runtime.close()
            if self.engine is not None and _ATTACHED.get(self.engine) is self:
                del _ATTACHED[self.engine]
            self.engine, self._users = None, 0


#: engine -> the bridge whose node runs for it (:meth:`RosBridge.of`).
_ATTACHED: "weakref.WeakKeyDictionary[Any, RosBridge]" = weakref.WeakKeyDictionary()
