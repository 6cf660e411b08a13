"""``ros2`` lines: ROS 2 topics, publishers, services and actions declared in a ``.pfa`` file.

    ros2 topic "/pose" geometry_msgs/msg/Pose2D -> singleton pose(x, y, theta) qos sensor_data
    ros2 publish "/cmd_vel" geometry_msgs/msg/Twist <- drive(linear.x, angular.z)

The ``.pfa`` syntax is a front end to :class:`~profeta_lang.ros2.RosBridge`,
the one implementation of binding. Pass 1 (*load*) checks each line with
the bridge's own checks (:mod:`profeta_lang.ros2.messages`, ``.qos``): the
interface type imports, every field path exists and ends at a field, the
QoS preset, depth and timeout are valid, each answer word fits the line.
Importing the installed ROS message packages runs library code only
(generated classes that describe the interface), never the program's, so
``profeta check`` does it too and reports a mistake at the token that
holds it. Pass 1 also declares the entities the line names, with their
arity, so that plans are checked against them. Pass 2 (*emit*, only when
the program is to run) makes one bridge for the program, binds the
entities' classes to it, and adds its node sensor to the set-up, so that
the node opens and closes with the engine.

Without ROS 2 installed, ``profeta check`` warns that it cannot check the
types (the entities are still declared, with the arities the lines write),
and building the program to run is an error that says how to install it.
"""

from __future__ import annotations

import inspect
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...core import ir
from ...core.entities import AsyncSensor, make_belief_class
from ...core.errors import Severity
from ...core.ir import BeliefKind, DeclKind, Span
from ..analysis.ros2hints import _ros_missing, field_hint, qos_hint, type_hint
from ..syntax import tree as S
from .model import KIND_WORDS, Entity, PlanError, Unit

__all__ = ["Ros2Lines"]

#: What each kind of line binds: the interface kind, and the options it takes.
_INTERFACE = {"topic": "msg", "publish": "msg", "service": "srv", "action": "action"}
_OPTIONS = {
    "node": ("namespace", "lockstep"),
    "topic": ("qos", "depth", "convert", "lost_after"),
    "publish": ("qos", "depth", "wait_match"),
    "service": ("timeout",),
    "action": ("timeout", "lost_after"),
}
_ANSWERS = {"service": ("reply",), "action": ("accepted", "rejected", "feedback", "result")}
_BELIEF_DECL = {"singleton": DeclKind.SINGLETON, "reactor": DeclKind.REACTOR, "belief": DeclKind.BELIEF}
_NOT_A_NAME = re.compile(r"[^A-Za-z0-9_]")
_INSTALL = 'install the extra: pip install ".[ros2]" (or "profeta_lang[ros2]")'


@dataclass(slots=True)
class _Line:
    """One checked ``ros2`` line: what pass 2 hands to the bridge."""

    st: S.Ros2
    unit: Unit
    cls: type | None
    fields: tuple | None
    options: dict
    answers: dict = field(default_factory=dict)
    """word -> (class, fields or None)."""


@dataclass(slots=True)
class _Program:
    """The ROS 2 side of one program: its node, its checked lines, its bridge."""

    missing: bool
    node: tuple | None = None
    """(name, span, namespace, lockstep) from a ``ros2 node`` line."""
    lines: dict = field(default_factory=dict)
    """id(statement) -> :class:`_Line`."""
    told: bool = False
    bridge: Any = None
    failed: bool = False
    spec_added: bool = False


class Ros2Lines:
    """Part of :class:`~.compiler.Compiler`: the ``ros2`` lines of both passes."""

    _ros2_program: _Program | None = None

    def _ros2(self) -> _Program:
        if self._ros2_program is None:
            self._ros2_program = _Program(_ros_missing())
        return self._ros2_program

    # ------------------------------------------------------------ pass 1

    def _ros2_load(self, st: S.Ros2, unit: Unit) -> None:
        """Check a ``ros2`` line and declare what it names."""
        ros = self._ros2()
        options = self._ros2_options(st)
        if st.kind == "node":
            if ros.node is not None:
                self.fail(f"the ROS 2 node is named twice (first at {ros.node[1]})", st.endpoint.span, None, "ros2")
            name = st.endpoint.value
            if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
                self.fail(f"a ROS 2 node name is letters, digits and _, starting with a letter: not {name!r}",
                          st.endpoint.span, None, "ros2")
            namespace = options.get("namespace", ("", None))[0]
            ros.node = (name, st.endpoint.span, namespace, "lockstep" in options)
            return
        errors = len(self.diagnostics)
        if ros.missing and not ros.told:
            ros.told = True
            if self.run_imports:
                self.error("this program declares ROS 2 bindings, but ROS 2 is not installed", st.span, _INSTALL,
                           "ros2")
            else:
                self.warning("ROS 2 is not installed here: the ROS types, fields and QoS of the `ros2` lines are "
                             "not checked", st.span, _INSTALL, "ros2")
        self._ros2_endpoint(st)
        if "ros2_lost" not in self.entities:  # the watcher's belief (R36): plans may name it
            self._ros2_entity("ros2_lost", DeclKind.BELIEF, 1, st.span, None,
                              "ros2_lost(Topic): the topic lost its source (docs/ros2.md, R36)")
        interface = None if ros.missing else self._ros2_type(st)
        kind = st.kind
        parts = _parts(kind, interface)
        convert = options.get("convert")
        target = st.target
        if target.arity is not None and target.arity < 0:
            self.fail(f"`{target.name}/N`: N is a whole number of arguments", target.span, None, "ros2")
        if target.arity is not None and convert is None:
            self.fail(f"`{target.name}/{target.arity}` goes with `convert`: without it, write the fields the "
                      f"arguments come from, `{target.name}(a, b.c)`", target.span, None, "ros2")
        if convert is not None and target.fields is not None:
            self.fail(f"with `convert`, the function makes the arguments: write `{target.name}/N` (or just "
                      f"`{target.name}`), not fields", target.span, None, "ros2")
        if convert is not None:
            fields, arity = None, target.arity
            self._ros2_convert(convert, unit)
        else:
            fields, arity = self._ros2_fields(target, parts[0], f"{st.type_name}{_PART_WORDS[kind][0]}")
        line = _Line(st, unit, None, fields, options)
        about = _about(st, fields, convert)
        if kind == "topic":
            line.cls = self._ros2_entity(target.name, _BELIEF_DECL[st.belief], arity, target.span, None, about)
        else:
            line.cls = self._ros2_entity(target.name, DeclKind.ACTION, arity, target.span, None, about)
            if fields is not None:  # what the language server shows: drive(linear_x, angular_z)
                line.cls.__signature__ = inspect.Signature(
                    [inspect.Parameter(f.replace(".", "_"), inspect.Parameter.POSITIONAL_OR_KEYWORD) for f in fields])
            self._ros2_answers(st, line, parts, arity)
        if not any(d.severity is Severity.ERROR for d in self.diagnostics[errors:]):
            ros.lines[id(st)] = line  # pass 2 binds only a line without mistakes

    def _ros2_options(self, st: S.Ros2) -> dict:
        """``word -> (value, span)`` of a line's options, each checked (a bad one is reported and left out)."""
        out: dict = {}
        allowed = _OPTIONS[st.kind]
        for word, value, span in st.options:
            if word not in allowed:
                self.error(f"`{word}` does not go on a `ros2 {st.kind}` line", span,
                           f"a `ros2 {st.kind}` line takes: {', '.join(allowed)}", "ros2")
                continue
            if word in out:
                self.error(f"`{word}` is given twice", span, None, "ros2")
                continue
            if isinstance(value, S.Num):
                value = value.value
            elif isinstance(value, S.Str):
                value = value.value
            try:  # the bridge's own checks
                _check_option(word, value)
            except ValueError as exc:
                self.error(str(exc), span, qos_hint(value) if word == "qos" else None, "ros2")
                continue
            out[word] = (value, span)
        return out

    def _ros2_endpoint(self, st: S.Ros2) -> None:
        """The topic, service or action server name, spelt as ROS allows (the bridge's own check)."""
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
        from ...ros2 import Ros2DeclarationError, RosBridge

        try:
            RosBridge._check_topic(st.endpoint.value, None, "topic" if st.kind in ("topic", "publish") else st.kind)
        except Ros2DeclarationError as exc:
            self.error(exc.message, st.endpoint.span, "a name is parts of letters, digits and _ between `/`", "ros2")

    def _ros2_type(self, st: S.Ros2) -> type | None:
        """The interface class the line names, or None (reported) when it names none."""
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
        from ...ros2 import messages

        kind = _INTERFACE[st.kind]
        try:
            return messages.resolve_type(st.type_name, kind)
        except messages.TypeLookupError as exc:
            self.error(str(exc), st.type_span, type_hint(st.type_name, kind), "ros2")
            return None

    def _ros2_fields(self, target: S.RosTarget, cls: type | None, what: str) -> tuple[tuple | None, int | None]:
        """(field paths or None for every leaf field, the arity or None when unknown), each path checked."""
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
        from ...ros2 import messages

        if target.fields is None:
            return None, (len(messages.leaf_paths(cls)) if cls is not None else None)
        paths = tuple(path for path, _ in target.fields)
        if cls is not None:
            label = messages.type_label(cls)
            for path, span in target.fields:
                try:
                    messages.check_path(cls, path)
                except messages.TypeLookupError as exc:
                    self.error(str(exc) if what == label else f"{what}: {exc}", span, field_hint(path, cls), "ros2")
        return paths, len(paths)

    def _ros2_convert(self, convert: tuple, unit: Unit) -> None:
        name, span = convert
        if name not in unit.namespace:
            self.error(f"`convert {name}`: `{name}` is not defined in this file", span,
                       f"import the Python function that turns a message into beliefs: `from module import {name}`",
                       "ros2")
        elif self.run_imports and not callable(unit.namespace[name]):
            self.error(f"`convert {name}`: `{name}` is not a function", span, "convert takes a function of the message",
                       "ros2")

    def _ros2_answers(self, st: S.Ros2, line: _Line, parts: tuple, arity: int | None) -> None:
        """The reactors a service or an action answers with: named on the line, or ``<action>_<word>``."""
        words = _ANSWERS.get(st.kind, ())
        given: dict = {}
        for word, target, span in st.answers:
            if word not in words:
                self.error(f"a `ros2 {st.kind}` line answers with {' or '.join(f'`{w}`' for w in words)}, not `{word}`",
                           span, None, "ros2")
            elif word in given:
                self.error(f"`{word}` is given twice", span, None, "ros2")
            elif target.arity is not None:
                self.error(f"`{target.name}/{target.arity}`: an answer's arguments are fields of the "
                           f"{word}: `{target.name}(a, b)`", target.span, None, "ros2")
            else:
                given[word] = target
        name = st.target.name
        for k, word in enumerate(words):
            target = given.get(word) or S.RosTarget(f"{name}_{word}", None, None, st.target.span)
            if word in ("accepted", "rejected"):
                if target.fields:
                    self.error(f"`{word}` carries the goal's arguments only: write `{target.name}`", target.span, None,
                               "ros2")
                fields, extra = None, 0
            else:
                cls = parts[1] if word in ("reply", "feedback") else parts[2]
                part = 2 if word == "result" else 1
                fields, extra = self._ros2_fields(target, cls, f"{st.type_name}{_PART_WORDS[st.kind][part]}")
                if word == "result" and extra is not None:
                    extra += 1  # the status comes first: "succeeded", "canceled", "aborted"
            total = None if arity is None or extra is None else arity + extra
            made = self._ros2_entity(target.name, DeclKind.REACTOR, total, target.span, word,
                                     f"the {word} of `{name}`: the call's arguments, "
                                     + ("the status, " if word == "result" else "")
                                     + ("then " + (", ".join(fields) if fields is not None else "every field")
                                        if word in ("reply", "feedback", "result") else "only"))
            line.answers[word] = (made, fields)

    def _ros2_entity(self, name: str, kind: DeclKind, arity: int | None, span: Span | None, answer: str | None,
                     about: str) -> type:
        """Declare ``name``, or take the class of that name already imported (the bridge binds it).

        ``about`` becomes the docstring of a class made here (the language server's hover shows it).
        """
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
        from ...ros2.bridge import RosAction

        old = self.entities.get(name)
        if old is not None:
            fits = old.origin == "python" and old.kind == kind and (kind != DeclKind.ACTION or issubclass(old.cls, RosAction))
            if not fits:
                where = f" at {old.span}" if old.span else ""
                self.error(f"`{name}` is already {KIND_WORDS[old.kind]}{where}; this `ros2` line declares it "
                           f"again as {KIND_WORDS[kind]}", span,
                           "give the binding another name" + (f" (`-> {answer} other_name(...)`)" if answer else ""),
                           "decl-conflict")
                raise PlanError
            old.arity, old.span = arity, span
            return old.cls
        if kind == DeclKind.ACTION:
            cls = type(name, (RosAction,), {"__module__": "profeta_lang.ros2.declared"})
        else:
            cls = make_belief_class(name, _BELIEFS[kind])
            cls.__module__ = "profeta_lang.ros2.declared"
        cls.__doc__ = f"ROS 2: {about}"
        self.entities[name] = Entity(name, kind, arity, cls, span, "pfa")
        return cls

    # ------------------------------------------------------------ pass 2

    def _ros2_emit(self, st: S.Ros2, unit: Unit) -> None:
        """Bind a checked line to the program's bridge (only for a program that runs)."""
        ros = self._ros2()
        line = ros.lines.get(id(st))
        if line is None:
            return
        if not self.run_imports:
            self._ros2_node_spec(ros, None, st.span)  # for the checks: the topics are input
            return
        if ros.missing or ros.failed:
            return
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
        from ...ros2 import Ros2DeclarationError

        try:
            bridge = self._ros2_bridge(ros, st)
            if bridge is None:
                return
            _bind(bridge, line)
        except Ros2DeclarationError as exc:
            self.error(exc.message, exc.span or st.span, exc.hint, "ros2")
            return
        self._ros2_node_spec(ros, bridge, st.span)

    def _ros2_bridge(self, ros: _Program, st: S.Ros2) -> Any:
        if ros.bridge is not None:
            return ros.bridge
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
        from ...ros2 import RosBridge

        name = self._ros2_node_name(ros)
        if ros.node is not None:
            _, span, namespace, lockstep = ros.node
        else:
            span, namespace, lockstep = st.span, "", False
        ros.bridge = RosBridge(name, namespace=namespace, use_sim_time=bool(self.options.get("use_sim_time")),
                               lockstep=lockstep, span=span)
        return ros.bridge

    def _ros2_node_name(self, ros: _Program) -> str:
        """The ``ros2 node`` line's name, else the program's ``option name``, else its file's, as a node name."""
        if ros.node is not None:
            return ros.node[0]
        name = _NOT_A_NAME.sub("_", str(self.options.get("name") or Path(self.order[0].path).stem))
        return name if name[:1].isalpha() else "profeta_" + name

    def _ros2_node_spec(self, ros: _Program, bridge: Any, span: Span | None) -> None:
        """The node's sensor in the set-up, once: it opens the node when the engine starts."""
        if ros.spec_added:
            return
        ros.spec_added = True
        node = bridge.node if bridge is not None else type(self._ros2_node_name(ros) + "_node", (AsyncSensor,),
                                                           {"__module__": "profeta_lang.ros2.declared"})
        self.setup.append(ir.SensorSpec(node.__name__, node, (), span))


_BELIEFS = {DeclKind.SINGLETON: BeliefKind.SINGLETON, DeclKind.REACTOR: BeliefKind.REACTOR,
            DeclKind.BELIEF: BeliefKind.BELIEF}

#: How an error names the part of the interface a target's fields are read from.
_PART_WORDS = {
    "topic": ("", "", ""),
    "publish": ("", "", ""),
    "service": (" request", " response", " response"),
    "action": (" goal", " feedback", " result"),
}


def _about(st: S.Ros2, fields: tuple | None, convert: tuple | None) -> str:
    """What a line binds, in words: ``topic /pose (geometry_msgs/msg/Pose2D), fields x, y, theta``."""
    if convert is not None:
        how = f"made by `{convert[0]}(message)`"
    else:
        how = "fields " + (", ".join(fields) if fields else "none") if fields is not None else "every field"
    what = {"publish": "publishes on topic", "service": "calls service", "action": "sends goals to action"}
    return f"{what.get(st.kind, 'topic')} {st.endpoint.value} ({st.type_name}), {how}"


def _check_option(word: str, value: Any) -> None:
    """Raise ``ValueError`` for a QoS preset, depth or timeout the bridge would refuse."""
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 lines need it
    from ...ros2.bindings import check_seconds
    from ...ros2.qos import check_qos

    if word == "qos":
        check_qos(value)
    elif word == "depth":
        check_qos("reliable", value)
    elif word in ("timeout", "lost_after"):
        check_seconds(value, word)
    elif word == "wait_match" and (not isinstance(value, (int, float)) or isinstance(value, bool) or value < 0):
        raise ValueError(f"wait_match is a number of seconds, 0 or more, not {value!r}")


def _parts(kind: str, interface: type | None) -> tuple:
    """(the class the line's own fields are in, the reply or feedback's, the result's)."""
    if interface is None:
        return (None, None, None)
    if kind == "service":
        return (interface.Request, interface.Response, interface.Response)
    if kind == "action":
        return (interface.Goal, interface.Feedback, interface.Result)
    return (interface, None, None)


def _bind(bridge: Any, line: _Line) -> None:
    """Declare the checked line on the bridge, with the classes pass 1 made (one implementation of binding)."""
    st, opts = line.st, line.options

    def opt(word: str, default: Any = None) -> Any:
        return opts[word][0] if word in opts else default

    span = st.span
    if st.kind == "topic":
        convert = opt("convert")
        bridge.topic(st.endpoint.value, st.type_name, line.cls, fields=line.fields, qos=opt("qos", "reliable"),
                     depth=opt("depth"), convert=line.unit.namespace[convert] if convert else None,
                     lost_after=opt("lost_after"), span=span)
    elif st.kind == "publish":
        bridge.publisher(st.endpoint.value, st.type_name, line.cls, fields=line.fields, qos=opt("qos", "reliable"),
                         depth=opt("depth"), wait_match=opt("wait_match"), span=span)
    elif st.kind == "service":
        reply, reply_fields = line.answers["reply"]
        bridge.service(st.endpoint.value, st.type_name, line.cls, fields=line.fields, reply=reply,
                       reply_fields=reply_fields, timeout=opt("timeout", 5.0), span=span)
    else:
        a = line.answers
        bridge.action(st.endpoint.value, st.type_name, line.cls, fields=line.fields,
                      feedback_fields=a["feedback"][1], result_fields=a["result"][1], accepted=a["accepted"][0],
                      rejected=a["rejected"][0], feedback=a["feedback"][0], result=a["result"][0],
                      accept_timeout=opt("timeout", 5.0), lost_after=opt("lost_after"), span=span)
    bridge.bindings[-1].type_span = st.type_span  # a type the graph contradicts is an error at its token (R36)
