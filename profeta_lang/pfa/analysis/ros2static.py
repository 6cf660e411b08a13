"""``RosBridge`` declarations in a Python bindings module, checked from its source without running it.

``profeta check`` reads a module a ``.pfa`` file imports with :mod:`ast`
(:mod:`.pystatic`). When the module makes a bridge at its top level
(``ros = RosBridge("forklift")``) and declares on it with literal arguments
(``ros.topic("/pose", "geometry_msgs/msg/Pose2D", pose, fields=("x", "yaw"))``),
this module checks those arguments with the checks the bridge makes when
the module runs (:mod:`profeta_lang.ros2.messages`, ``.qos``): the type,
each field path, the QoS, the depth, a timeout, a topic's name. A finding
is reported at the argument that holds it, in the ``.py`` file. An argument
that is not a literal (a variable, a call) is not checked: only running the
module knows it; neither is a call inside a function or a loop.
"""

from __future__ import annotations

import ast
import inspect
from typing import Any

from ...core.entities import AsyncSensor
from ...core.errors import Diagnostic, Severity
from ...core.ir import Span
from .ros2hints import _ros_missing, field_hint, qos_hint, type_hint

__all__ = ["check_bindings"]

_UNKNOWN = object()

#: method -> (its endpoint and type arguments, interface kind, [(fields argument, part of the interface it reads)]).
_METHODS = {
    "topic": ("topic", "msg_type", "msg", [("fields", None)]),
    "publisher": ("topic", "msg_type", "msg", [("fields", None)]),
    "service": ("service", "srv_type", "srv", [("fields", "Request"), ("reply_fields", "Response")]),
    "action": ("server", "action_type", "action",
               [("fields", "Goal"), ("feedback_fields", "Feedback"), ("result_fields", "Result")]),
}
_TIMEOUTS = {"service": "timeout", "action": "accept_timeout"}


def check_bindings(tree: ast.Module, file: str, names: dict) -> list[Diagnostic]:
    """Findings on the literal bridge declarations at the top level of ``tree`` (the module at ``file``).

    ``names`` is what the module's names stand for as :mod:`.pystatic` read
    them (``RosBridge`` is the real class: ``profeta_lang`` is imported).
    Empty when ROS 2 is not installed: nothing could be checked. A bridge's
    node sensor given a name (``robot_node = ros.node``) becomes a stand-in
    sensor class in ``names``, so that ``sensor robot_node()`` is known.
    """
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only bridge declarations need it
    from ...ros2 import RosBridge

    bridges: set[str] = set()
    calls = []
    for node in tree.body:
        value = node.value if isinstance(node, (ast.Assign, ast.Expr, ast.AnnAssign)) else None
        if (isinstance(node, ast.Assign) and isinstance(value, ast.Attribute) and value.attr == "node"
                and isinstance(value.value, ast.Name) and value.value.id in bridges):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    names[target.id] = _node_sensor(target.id, file, node.lineno)
        if not isinstance(value, ast.Call):
            continue
        func = value.func
        if isinstance(node, ast.Assign) and _resolve(func, names) is RosBridge:
            bridges.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif (isinstance(func, ast.Attribute) and func.attr in _METHODS and isinstance(func.value, ast.Name)
              and func.value.id in bridges):
            calls.append(value)
    if not calls or _ros_missing():
        return []
    out: list[Diagnostic] = []
    for call in calls:
        _check_call(call, file, out, names)
    return out


def _node_sensor(name: str, file: str, line: int) -> type:
    """The stand-in of a bridge's node sensor: opens the node with the program (R20), reads nothing."""
    return type(name, (AsyncSensor,), {"__module__": "profeta_lang.ros2.declared", "_pfa_source": (file, line),
                                       "_pfa_static": True, "__doc__": "the ROS 2 node of a bridge: `sensor "
                                       f"{name}()` opens it with the program"})


def _resolve(expr: ast.expr, names: dict) -> Any:
    if isinstance(expr, ast.Name):
        return names.get(expr.id)
    if isinstance(expr, ast.Attribute):
        owner = _resolve(expr.value, names)
        return getattr(owner, expr.attr, None) if owner is not None and not isinstance(owner, str) else None
    return None


def _span(file: str, node: ast.AST) -> Span:
    return Span(file, node.lineno, node.col_offset + 1, node.end_lineno, (node.end_col_offset or 0) + 1)


def _literal(node: ast.AST) -> Any:
    try:
        return ast.literal_eval(node)
    except (ValueError, TypeError, SyntaxError, RecursionError):
        return _UNKNOWN


def _arguments(call: ast.Call, method: str) -> dict | None:
    """Argument name -> its node, as the bridge's method would bind them; None for ``*args``/``**kwargs``."""
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only bridge declarations need it
    from ...ros2 import RosBridge

    if any(isinstance(a, ast.Starred) for a in call.args) or any(k.arg is None for k in call.keywords):
        return None
    try:
        bound = inspect.signature(getattr(RosBridge, method)).bind(None, *call.args,
                                                                   **{k.arg: k.value for k in call.keywords})
    except TypeError:
        return None  # the call itself is wrong: Python says so when the module runs
    return dict(bound.arguments)


def _check_call(call: ast.Call, file: str, out: list, names: dict) -> None:
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only bridge declarations need it
    from ...ros2 import Ros2DeclarationError, RosBridge, messages
    from ...ros2.qos import check_qos

    method = call.func.attr
    args = _arguments(call, method)
    if args is None:
        return

    def error(message: str, node: ast.AST, hint: str | None = None) -> None:
        out.append(Diagnostic(Severity.ERROR, message, _span(file, node), hint, "ros2"))

    endpoint_arg, type_arg, kind, parts = _METHODS[method]
    endpoint = args.get(endpoint_arg)
    if endpoint is not None and isinstance(_literal(endpoint), str):
        try:
            RosBridge._check_topic(_literal(endpoint), None, "topic" if method in ("topic", "publisher") else method)
        except Ros2DeclarationError as exc:
            error(exc.message, endpoint)
    type_node = args.get(type_arg)
    type_name = _literal(type_node) if type_node is not None else _UNKNOWN
    if not isinstance(type_name, str):
        return
    try:
        interface = messages.resolve_type(type_name, kind)
    except messages.TypeLookupError as exc:
        error(str(exc), type_node, type_hint(type_name, kind))
        _note_arity(args, method, None, None, names)  # literal fields still tell
        return
    for arg, part in parts:
        node = args.get(arg)
        value = _literal(node) if node is not None else None
        if value is _UNKNOWN or value is None:
            continue
        cls = getattr(interface, part) if part else interface
        items = [(value, node)] if isinstance(value, str) else list(zip(value, getattr(node, "elts", ())))
        for path, path_node in items:
            try:
                messages.check_path(cls, path)
            except messages.TypeLookupError as exc:
                error(str(exc), path_node, field_hint(path, cls))
    _note_arity(args, method, interface, parts[0][1], names)
    if method in ("topic", "publisher"):
        qos, depth = args.get("qos"), args.get("depth")
        qos_value = _literal(qos) if qos is not None else "reliable"
        depth_value = _literal(depth) if depth is not None else None
        if qos_value is not _UNKNOWN and depth_value is not _UNKNOWN:
            try:
                check_qos(qos_value, depth_value)
            except ValueError as exc:
                on_depth = "depth" in str(exc) and depth is not None
                error(str(exc), depth if on_depth else (qos or call),
                      None if on_depth or not isinstance(qos_value, str) else qos_hint(qos_value))
        kind_node = args.get("kind")
        if method == "topic" and kind_node is not None:
            # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only bridge declarations need it
            from ...ros2.bindings import BELIEF_KINDS

            belief_kind = _literal(kind_node)
            if isinstance(belief_kind, str) and belief_kind not in BELIEF_KINDS:
                error(f"kind is one of {', '.join(BELIEF_KINDS)}, not {belief_kind!r}", kind_node)
    timeout = args.get(_TIMEOUTS.get(method, ""))
    seconds = _literal(timeout) if timeout is not None else _UNKNOWN
    if seconds is not _UNKNOWN:
        # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only bridge declarations need it
        from ...ros2.bindings import check_seconds

        try:
            check_seconds(seconds, _TIMEOUTS[method])
        except ValueError as exc:
            error(str(exc), timeout)


def _note_arity(args: dict, method: str, interface: type | None, part: str | None, names: dict) -> None:
    """Give the class a declaration binds its number of arguments, as the bridge does when it runs.

    Only for a class written in the module (``class drive(RosAction)``), and
    fields that are a literal or left out (every leaf field); with it the
    compiler checks the plans' argument counts (``arity``, :mod:`..compile.declare`).
    """
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only bridge declarations need it
    from ...ros2 import messages

    node = args.get("fields")
    fields = _literal(node) if node is not None else None
    if fields is _UNKNOWN or (fields is None and method == "topic" and args.get("convert") is not None):
        return
    target = args.get("belief" if method == "topic" else "action")
    cls = names.get(target.id) if isinstance(target, ast.Name) else None
    if not isinstance(cls, type) or not getattr(cls, "_pfa_static", False):
        return
    if fields is None:
        if interface is not None:
            cls.arity = len(messages.leaf_paths(getattr(interface, part) if part else interface))
    else:
        cls.arity = 1 if isinstance(fields, str) else len(fields)
