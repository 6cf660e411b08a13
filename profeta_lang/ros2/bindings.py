"""The four kinds of binding between a program and ROS 2, each checked when declared.

* :class:`TopicBinding`: messages on a topic become beliefs (singleton,
  reactor or belief), one argument per field path.
* :class:`PublishBinding`: an action of the plan language publishes a message,
  one field per argument.
* :class:`ServiceBinding`: an action calls a service; the reply comes back as
  a reactor, a failure or a timeout as ``action_failed`` (as R19 for an
  AsyncAction).
* :class:`GoalBinding`: an action sends a ROS 2 action goal; accepted,
  rejected, feedback and result come back as reactors, and the goal is
  cancelled when the intention it serves is dropped (see :mod:`.goals`).

The actions run on the engine thread and never block: publishing, sending a
request or a goal only queues it. Their answers arrive on the executor
thread and enter the engine through its thread-safe input (R15).
"""

from __future__ import annotations

import threading
from typing import Any, Callable

from ..core import ir
from ..core.entities import Belief, BeliefChange, BeliefKind, make_belief_class
from ..core.errors import Diagnostic, Severity
from ..core.faults import describe
from . import messages
from .errors import Ros2DeclarationError
from .goals import GoalRecord
from .qos import check_qos, incompatible_qos_events, make_profile
from .replay import replayed
from .replay import sent as note_output  # (`sent` names the futures below)
from .startup import publish, when_ready

__all__ = ["TopicBinding", "PublishBinding", "ServiceBinding", "GoalBinding", "BELIEF_KINDS", "check_seconds"]

BELIEF_KINDS = {"singleton": BeliefKind.SINGLETON, "reactor": BeliefKind.REACTOR, "belief": BeliefKind.BELIEF}
_STATUS_WORDS = {4: "succeeded", 5: "canceled", 6: "aborted"}


def _fail_decl(message: str, span: ir.Span | None, hint: str | None = None) -> None:
    raise Ros2DeclarationError(message, span, hint, "ros2")


def _resolve(type_name: str, kind: str, span: ir.Span | None) -> type:
    try:
        return messages.resolve_type(type_name, kind)
    except messages.TypeLookupError as exc:
        _fail_decl(str(exc), span)
    raise AssertionError  # unreachable


def _paths(cls: type, fields: Any, span: ir.Span | None, what: str) -> tuple[tuple[tuple[str, ...], str], ...]:
    """``((path parts, leaf type), ...)`` for ``fields`` (None: every leaf field), checked."""
    if fields is None:
        fields = messages.leaf_paths(cls)
    elif isinstance(fields, str):
        fields = (fields,)
    out = []
    for path in fields:
        try:
            leaf = messages.check_path(cls, path)
        except messages.TypeLookupError as exc:
            _fail_decl(f"{what}: {exc}", span)
        out.append((tuple(path.split(".")), leaf))
    return tuple(out)


def check_seconds(value: Any, what: str) -> float:
    """A timeout in seconds; raises ``ValueError`` saying what is wrong (every front end checks with this)."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value <= 0:
        raise ValueError(f"{what} is a number of seconds above 0, not {value!r}")
    return float(value)


def _checked(check: Callable, *args: Any, span: ir.Span | None) -> Any:
    """``check(*args)``, its ``ValueError`` made a declaration error at ``span``."""
    try:
        return check(*args)
    except ValueError as exc:
        _fail_decl(str(exc), span)
    raise AssertionError


def _arg_count(name: str, paths: tuple, args: tuple) -> None:
    """An action called with the wrong number of arguments fails its plan (R12) saying which."""
    if len(args) != len(paths):
        names = ", ".join(".".join(p) for p, _ in paths) or "none"
        raise TypeError(f"{name} takes {len(paths)} argument{'s' if len(paths) != 1 else ''} ({names}), "
                        f"{len(args)} given")


def _fill(cls: type, paths: tuple, args: tuple) -> Any:
    msg = cls()
    for (path, leaf), value in zip(paths, args):
        messages.write_field(msg, path, leaf, value)
    return msg


def _values(msg: Any, paths: tuple) -> tuple:
    return tuple(messages.read_field(msg, path) for path, _ in paths)


class Binding:
    """What every binding has: a name in the program, where it was declared, the bridge it belongs to."""

    kind_word = "binding"
    event_classes: dict = {}

    def __init__(self, bridge: Any, name: str, span: ir.Span | None):
        self.bridge = bridge
        self.name = name
        self.span = span

    def open(self, node: Any, engine: Any) -> None:
        """Create the ROS entities on ``node`` for ``engine``."""

    def close(self) -> None:
        """Forget the ROS entities (the node destroys them)."""

    def matched(self, node: Any) -> bool:
        """True when a peer is there: a publisher for a topic, a subscriber for a publisher."""
        topic = getattr(self, "topic", None)
        if topic is None:
            return True
        if isinstance(self, PublishBinding):
            return node.count_subscribers(topic) > 0
        return node.count_publishers(topic) > 0

    def report(self, severity: Severity, message: str, hint: str | None = None, handled: bool = False) -> None:
        """Tell the user, through the engine's reporter, at this declaration."""
        engine = self.bridge.engine
        if engine is None:
            return
        try:
            engine.reporter(Diagnostic(severity, message, self.span, hint, "ros2", handled=handled))
        except Exception:  # noqa: BLE001 - a broken reporter must not break the executor thread
            pass

    def qos_events(self, role: str, topic: str, settings: dict) -> Any:
        """Event callbacks that turn an incompatible-QoS notice into a user warning (once)."""
        return incompatible_qos_events(role, topic, settings, lambda text, hint: self.report(Severity.WARNING, text, hint))

    def fail_async(self, args: tuple, error: str) -> None:
        """The outcome of a request failed: ``action_failed(Name, Args, Error)``, as R19 has it."""
        engine = self.bridge.engine
        if engine is None:
            return
        handled = any(p.trigger.kind is ir.TriggerKind.ADD and p.trigger.atom.name == "action_failed"
                      for p in engine.plans)
        self.report(Severity.ERROR, f"{self.name}{_show(args)} failed: {error}", handled=handled)
        engine.assert_belief(ir.Atom("action_failed", (self.name, args, error)), kind=BeliefKind.REACTOR)

    def event(self, name: str, args: tuple) -> None:
        engine = self.bridge.engine
        if engine is not None:
            engine.assert_belief(ir.Atom(name, args), kind=BeliefKind.REACTOR)


def _reactor(name: Any) -> type:
    """The reactor class of an answer (a reply, a goal's result): plans name it like any belief.

    ``name`` may be the class already (written in the bindings module, so that
    ``profeta check``, which runs no code, sees it).
    """
    if isinstance(name, type):
        return name
    cls = make_belief_class(name, BeliefKind.REACTOR)
    cls.__module__ = "profeta_lang.ros2.declared"
    return cls


def _show(args: tuple) -> str:
    return "(" + ", ".join(repr(a) for a in args) + ")"


class TopicBinding(Binding):
    """Messages on ``topic`` become beliefs ``name(field values...)``."""

    kind_word = "topic"

    def __init__(self, bridge: Any, name: str, topic: str, msg_type: str, kind: str, fields: Any, qos: Any,
                 depth: Any, convert: Callable | None, span: ir.Span | None, cls: type | None = None):
        super().__init__(bridge, name, span)
        if kind not in BELIEF_KINDS:
            _fail_decl(f"kind is one of {', '.join(BELIEF_KINDS)}, not {kind!r}", span,
                       "singleton: the latest state (a pose); reactor: an event per message; belief: a fact per value")
        self.topic = topic
        self.cls = _resolve(msg_type, "msg", span)
        self.belief_kind = BELIEF_KINDS[kind]
        if convert is not None and not callable(convert):
            _fail_decl(f"convert is a function of the message returning the belief's arguments, not {convert!r}", span)
        self.convert = convert
        self.paths = () if convert is not None and fields is None else _paths(self.cls, fields, span, topic)
        self.qos = _checked(check_qos, qos, depth, span=span)
        if cls is None:
            cls = make_belief_class(name, self.belief_kind)
            cls.__module__ = "profeta_lang.ros2.declared"
        self.belief_class = cls
        self.arity = None if convert is not None else len(self.paths)
        self.last_msg: Any = None  # the latest message, for the watcher (liveness.py: R36)

    def open(self, node: Any, engine: Any) -> None:
        atom_kind = self.belief_kind
        name = self.name
        paths = self.paths
        convert = self.convert
        assert_belief = engine.assert_belief
        told: list = []
        bridge = self.bridge
        order = bridge.bindings.index(self)

        def on_message(msg: Any) -> None:
            self.last_msg = msg
            try:
                if bridge.lockstep:
                    for reading in self._readings(msg):
                        bridge.hold(order, reading)
                    return
                if convert is None:
                    assert_belief(ir.Atom(name, _values(msg, paths)), kind=atom_kind)
                    return
                result = convert(msg)
                for change in result if isinstance(result, list) else (result,):
                    self._apply(engine, name, atom_kind, change)
            except Exception as exc:  # noqa: BLE001 - a bad converter is reported once, the topic goes on
                if not told:
                    told.append(True)
                    self.report(Severity.ERROR, f"topic {self.topic}: cannot turn a message into {name}(...): "
                                f"{describe(exc)} (reported once)")

        node.create_subscription(self.cls, self.topic, on_message, make_profile(self.qos),
                                 event_callbacks=self.qos_events("subscriber", self.topic, self.qos))


    def _readings(self, msg: Any) -> list:
        """A message as what a sensor's ``sense()`` returns (lockstep: a sensor of the program takes them)."""
        if self.convert is None:
            return [self.belief_class(*_values(msg, self.paths))]
        result = self.convert(msg)
        out = []
        for change in result if isinstance(result, list) else (result,):
            if isinstance(change, tuple):
                change = self.belief_class(*change)
            elif change is not None and not isinstance(change, (Belief, BeliefChange)):
                raise TypeError(f"convert returned {change!r}: return the arguments (a tuple), a belief, +b, -b, "
                                f"None or a list of those")
            if change is not None:
                out.append(change)
        return out

    @staticmethod
    def _apply(engine: Any, name: str, kind: BeliefKind, change: Any) -> None:
        """What ``convert`` returned: None (nothing), the arguments, a belief, ``+b`` or ``-b``."""
        if change is None:
            return
        if isinstance(change, tuple):
            engine.assert_belief(ir.Atom(name, change), kind=kind)
        elif isinstance(change, BeliefChange):
            if change.kind is ir.TriggerKind.DEL:
                engine.retract_belief(change.belief)
            else:
                engine.assert_belief(change.belief)
        elif isinstance(change, Belief):
            engine.assert_belief(change)
        else:
            raise TypeError(f"convert returned {change!r}: return the arguments (a tuple), a belief, +b, -b, "
                            f"None or a list of those")


class PublishBinding(Binding):
    """The action ``name(args...)`` publishes one message on ``topic``."""

    kind_word = "publisher"

    def __init__(self, bridge: Any, name: str, topic: str, msg_type: str, fields: Any, qos: Any, depth: Any,
                 span: ir.Span | None):
        super().__init__(bridge, name, span)
        self.topic = topic
        self.cls = _resolve(msg_type, "msg", span)
        self.paths = _paths(self.cls, fields, span, topic)
        self.qos = _checked(check_qos, qos, depth, span=span)
        self.arity = len(self.paths)
        self.publisher: Any = None

    def open(self, node: Any, engine: Any) -> None:
        self.publisher = node.create_publisher(self.cls, self.topic, make_profile(self.qos),
                                               event_callbacks=self.qos_events("publisher", self.topic, self.qos))

    def close(self) -> None:
        self.publisher = None

    def execute(self, args: tuple) -> None:
        _arg_count(self.name, self.paths, args)
        publisher = self.publisher
        if publisher is None:
            if self.bridge.replayed is not None:  # a replay (ros2/replay.py): built and checked, not sent
                _fill(self.cls, self.paths, args)
                return replayed(self, "publish", self.topic, args)
            raise RuntimeError(self.bridge.not_open_message())
        publish(self, publisher, _fill(self.cls, self.paths, args))  # held until matched, at start-up
        note_output(self, "publish", self.topic, args)


class ServiceBinding(Binding):
    """The action ``name(args...)`` calls ``service``; the reply is the reactor ``reply(args..., values...)``."""

    kind_word = "service"

    def __init__(self, bridge: Any, name: str, service: str, srv_type: str, fields: Any, reply: str,
                 reply_fields: Any, timeout: Any, span: ir.Span | None):
        super().__init__(bridge, name, span)
        self.service = service
        self.srv = _resolve(srv_type, "srv", span)
        self.paths = _paths(self.srv.Request, fields, span, f"{service} request")
        self.reply = reply if isinstance(reply, str) else reply.name  # a name, or a class written in the bindings
        self.reply_paths = _paths(self.srv.Response, reply_fields, span, f"{service} response")
        self.timeout = _checked(check_seconds, timeout, "timeout", span=span)
        self.arity = len(self.paths)
        self.client: Any = None
        self.event_classes = {"reply": _reactor(reply)}

    def open(self, node: Any, engine: Any) -> None:
        self.client = node.create_client(self.srv, self.service)

    def close(self) -> None:
        self.client = None

    def execute(self, args: tuple) -> None:
        _arg_count(self.name, self.paths, args)
        client = self.client
        if client is None:
            if self.bridge.replayed is not None:  # a replay: the reply is the recording's input
                _fill(self.srv.Request, self.paths, args)
                return replayed(self, "call", self.service, args)
            raise RuntimeError(self.bridge.not_open_message())
        request = _fill(self.srv.Request, self.paths, args)
        note_output(self, "call", self.service, args)
        sent: list = []  # the request's future, once the server is there (startup.py)
        settled = threading.Lock()  # the reply and the timeout race: the first one wins

        def on_timeout() -> None:
            if settled.acquire(blocking=False):
                try:
                    for future in sent:
                        client.remove_pending_request(future)
                except Exception:  # noqa: BLE001
                    pass
                why = "" if sent else " (no server for it was seen)"
                self.fail_async(args, f"no reply from service {self.service} within {self.timeout:g} s{why}")

        timer = threading.Timer(self.timeout, on_timeout)
        timer.daemon = True

        def on_done(done: Any) -> None:
            if not settled.acquire(blocking=False):
                return
            timer.cancel()
            try:
                response = done.result()
                values = _values(response, self.reply_paths)
            except Exception as exc:  # noqa: BLE001
                self.fail_async(args, describe(exc))
                return
            self.event(self.reply, args + values)

        def send() -> None:
            sent.append(client.call_async(request))
            sent[0].add_done_callback(on_done)

        timer.start()
        when_ready(client.service_is_ready, send, self.timeout, settled.locked)


class GoalBinding(Binding):
    """The action ``name(args...)`` sends a goal to a ROS 2 action server; its answers are reactors."""

    kind_word = "action"

    def __init__(self, bridge: Any, name: str, server: str, action_type: str, fields: Any, feedback_fields: Any,
                 result_fields: Any, events: dict, accept_timeout: Any, span: ir.Span | None):
        super().__init__(bridge, name, span)
        self.server = server
        self.type = _resolve(action_type, "action", span)
        self.paths = _paths(self.type.Goal, fields, span, f"{server} goal")
        self.feedback_paths = _paths(self.type.Feedback, feedback_fields, span, f"{server} feedback")
        self.result_paths = _paths(self.type.Result, result_fields, span, f"{server} result")
        self.events = events
        self.accept_timeout = _checked(check_seconds, accept_timeout, "accept_timeout", span=span)
        self.arity = len(self.paths)
        self.client: Any = None
        self.event_classes = {word: _reactor(name) for word, name in events.items()}

    def open(self, node: Any, engine: Any) -> None:
        from rclpy.action import ActionClient

        self.client = ActionClient(node, self.type, self.server)

    def close(self) -> None:
        if self.client is not None:
            try:
                self.client.destroy()
            except Exception:  # noqa: BLE001
                pass
        self.client = None

    def execute(self, args: tuple) -> None:
        _arg_count(self.name, self.paths, args)
        client, tracker = self.client, self.bridge.tracker
        if client is None or tracker is None:
            if self.bridge.replayed is not None:  # a replay: its answers are the recording's input
                _fill(self.type.Goal, self.paths, args)
                return replayed(self, "goal", self.server, args)
            raise RuntimeError(self.bridge.not_open_message())
        note_output(self, "goal", self.server, args)
        record = GoalRecord(self.name, args, tracker.owners_now())
        tracker.add(record)
        events = self.events
        settled = threading.Lock()
        sent: list = []  # True once the goal went out (its server was seen: startup.py)

        early: list = []  # feedback can overtake the server's answer to the goal: it waits for `accepted`
        answered = [False]

        def on_feedback(msg: Any) -> None:
            values = _values(msg.feedback, self.feedback_paths)
            with record.lock:
                if not answered[0]:
                    early.append(values)
                    return
            self.event(events["feedback"], args + values)

        def answer(accepted: bool) -> None:
            """The goal's answer first, then the feedback that came before it (dropped if rejected)."""
            self.event(events["accepted" if accepted else "rejected"], args)
            with record.lock:
                answered[0] = True
                waiting, early[:] = list(early), []
            for values in waiting if accepted else ():
                self.event(events["feedback"], args + values)

        def on_result(done: Any) -> None:
            if getattr(record, "lost", False):
                return  # failed already: its server went away (liveness.py)
            tracker.finished(record)
            try:
                answer = done.result()
                status = _STATUS_WORDS.get(answer.status, f"status {answer.status}")
                values = _values(answer.result, self.result_paths)
            except Exception as exc:  # noqa: BLE001
                self.fail_async(args, describe(exc))
                return
            self.event(events["result"], args + (status,) + values)

        def on_goal_response(done: Any) -> None:
            if not settled.acquire(blocking=False):
                return
            timer.cancel()
            try:
                handle = done.result()
            except Exception as exc:  # noqa: BLE001
                tracker.finished(record)
                self.fail_async(args, describe(exc))
                return
            if not handle.accepted:
                tracker.finished(record)
                answer(False)
                return
            record.accepted(handle)
            answer(True)
            handle.get_result_async().add_done_callback(on_result)

        def on_timeout() -> None:
            if settled.acquire(blocking=False):
                tracker.finished(record)
                why = "" if sent else " (no server for it was seen)"
                self.fail_async(args, f"action server {self.server} did not answer the goal within "
                                f"{self.accept_timeout:g} s{why}")

        timer = threading.Timer(self.accept_timeout, on_timeout)
        timer.daemon = True
        timer.start()
        goal = _fill(self.type.Goal, self.paths, args)
        when_ready(client.server_is_ready, lambda: client.send_goal_async(goal, feedback_callback=on_feedback)
                   .add_done_callback(on_goal_response), self.accept_timeout, settled.locked, sent)
