"""The ROS graph's advertised types, compared with what a program declares.

DDS matches a reader and a writer only when their type names agree, so a
``std_msgs/msg/Int32`` subscription on a topic whose publisher sends
``std_msgs/msg/Float32`` receives nothing, and says nothing. The bridge's
watcher (:mod:`.liveness`) compares each declaration with the types the
graph advertises when a peer appears; ``profeta check --ros-graph`` does
the same for the ``ros2`` lines of ``.pfa`` files against a running graph,
without running plans (:func:`check_lines`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from ..core.errors import Diagnostic, Severity
from ..core.ir import Span

__all__ = ["Declared", "check_lines", "mismatch", "peer_word"]

#: What the graph is asked, for each kind of line: the words of a message.
_PEERS = {"topic": "publisher", "publish": "subscriber", "service": "server", "action": "server"}
_WHAT = {"topic": "topic", "publish": "topic", "service": "service", "action": "action"}


@dataclass(frozen=True, slots=True)
class Declared:
    """One declaration to check: its kind (``topic``, ``publish``, ``service``, ``action``), name, type, place."""

    kind: str
    name: str
    type_name: str
    span: Span | None


def peer_word(kind: str) -> str:
    """Who advertises the type a declaration of ``kind`` must agree with (``publisher`` for a topic ...)."""
    return _PEERS[kind]


def mismatch(kind: str, name: str, declared: str, advertised: list[str] | tuple[str, ...]) -> str | None:
    """The error when none of the ``advertised`` types is the ``declared`` one; None when they agree.

    An empty ``advertised`` agrees: nobody is there to disagree yet.
    """
    if not advertised or declared in advertised:
        return None
    theirs = " and ".join(sorted(set(advertised)))
    return (f"{_WHAT[kind]} {name}: declared as {declared}, but its {peer_word(kind)} on the ROS graph has "
            f"{theirs}; the two exchange nothing")


def _advertised(node: Any, kinds: set[str]) -> dict[tuple[str, str], list[str]]:
    """``(what, name) -> types`` on the graph now, ``what`` being ``topic``, ``service`` or ``action``."""
    out: dict[tuple[str, str], list[str]] = {}
    if kinds & {"topic", "publish"}:
        for name, types in node.get_topic_names_and_types():
            out[("topic", name)] = list(types)
    if "service" in kinds:
        for name, types in node.get_service_names_and_types():
            out[("service", name)] = list(types)
    if "action" in kinds:
        from rclpy.action import get_action_names_and_types

        for name, types in get_action_names_and_types(node):
            out[("action", name)] = list(types)
    return out


def check_lines(lines: list[Declared], wait: float = 3.0) -> list[Diagnostic]:
    """Findings of ``lines`` against the running graph: a wrong type is an error, one not seen a warning.

    Opens a node of its own for up to ``wait`` seconds (discovery takes a
    moment; it stops early once every line's name is seen), and closes it.
    """
    from .node import NodeRuntime

    if not lines:
        return []
    runtime = NodeRuntime("profeta_check_graph")
    node = runtime.start()
    try:
        kinds = {d.kind for d in lines}
        end = time.monotonic() + wait
        while True:
            seen = _advertised(node, kinds)
            if all((_WHAT[d.kind], d.name if d.name.startswith("/") else "/" + d.name) in seen for d in lines) or time.monotonic() >= end:
                break
            time.sleep(0.05)
    finally:
        runtime.close()
    out = []
    for d in lines:
        types = seen.get((_WHAT[d.kind], d.name if d.name.startswith("/") else "/" + d.name))
        if not types:
            out.append(Diagnostic(Severity.WARNING, f"{_WHAT[d.kind]} {d.name} is not on the ROS graph (waited "
                                  f"{wait:g} s): its type is not checked", d.span,
                                  "start the robot first, or give --ros-graph-wait more seconds", "ros2"))
            continue
        error = mismatch(d.kind, d.name, d.type_name, types)
        if error is not None:
            out.append(Diagnostic(Severity.ERROR, error, d.span, f"declare it as {types[0]}", "ros2"))
    return out
