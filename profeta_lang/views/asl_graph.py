"""The goal graph of Jason agents (``profeta graph x.asl``): which plan posts which goal.

Jason has no stages: what shapes an agent is which goals its plans post.
Each node is a trigger, by name and arity (``+!play/1``, ``-!play/1``,
``+rolled/1``); an edge goes from a plan's trigger to each goal a step of
its body posts (``!g``, in its ``if``/``while``/``for`` bodies too), labelled
``!`` (a subgoal of the same intention) or ``!!`` (a new intention); to a
``+?g`` plan a test goal may call (``?``); to a belief plan a ``+b``/``-b``
step raises the event of (``+b``, ``-b``); from ``+!g`` to ``-!g`` when a
failure plan handles its failure (``fails``). Initial goals come from the
node ``(start)``. A goal no plan takes is drawn dashed. With several
sources (a ``.mas2j``), each is a subgraph. :func:`to_mermaid` and
:func:`to_dot` write it out.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..engine.asl import program as P
from ..engine.asl.terms import Struct

__all__ = ["GoalGraph", "goal_graph", "to_mermaid", "to_dot", "START"]

#: The node initial goals come from.
START = "(start)"
_MARK = {"belief": "", "achieve": "!", "test": "?"}


@dataclass
class GoalGraph:
    """One source's graph: nodes (trigger texts, in order of first appearance), edges ``(source, target, label)``."""

    name: str
    nodes: dict[str, bool] = field(default_factory=dict)  # text -> some plan takes it
    edges: dict[tuple[str, str, str], None] = field(default_factory=dict)


def _key(op: str, kind: str, lit: Any) -> str:
    if type(lit) is not Struct:
        return f"{op}{_MARK[kind]}_"  # a goal given by a variable: any
    name = ("~" if lit.neg else "") + lit.functor
    return f"{op}{_MARK[kind]}{name}" + (f"/{len(lit.args)}" if lit.args else "")


def _steps(body: tuple):
    """Every step of a body, inside ``if``, ``while`` and ``for`` too."""
    for s in body:
        yield s
        t = type(s)
        if t is P.If:
            for _, branch in s.branches:
                yield from _steps(branch)
            yield from _steps(s.otherwise)
        elif t is P.While or t is P.For:
            yield from _steps(s.body)


def goal_graph(name: str, program: P.AslProgram, goals: tuple = ()) -> GoalGraph:
    """The goal graph of ``program`` (and of ``goals``, initial goals a ``.mas2j`` adds)."""
    g = GoalGraph(name)
    handled = {_key(p.trigger.op, p.trigger.kind, p.trigger.literal) for p in program.plans}

    def node(text: str) -> str:
        g.nodes.setdefault(text, text in handled or text == START)
        return text

    initial = [lit for lit, _ in program.goals] + list(goals)
    if initial:
        node(START)
    for lit in initial:
        g.edges.setdefault((START, node(_key("+", "achieve", lit)), "!"), None)
    for plan in program.plans:
        src = node(_key(plan.trigger.op, plan.trigger.kind, plan.trigger.literal))
        for s in _steps(plan.body):
            t = type(s)
            if t is P.Achieve:
                g.edges.setdefault((src, node(_key("+", "achieve", s.literal)), "!!" if s.new else "!"), None)
            elif t is P.Test:
                target = _key("+", "test", s.literal)
                if target in handled:
                    g.edges.setdefault((src, node(target), "?"), None)
            elif t in (P.AddBelief, P.DelBelief, P.Replace) and type(s.literal) is Struct:
                ops = {P.AddBelief: ("+",), P.DelBelief: ("-",), P.Replace: ("-", "+")}[t]
                for op in ops:
                    target = _key(op, "belief", s.literal)
                    if target in handled:
                        g.edges.setdefault((src, node(target), op + "b"), None)
    for text in list(g.nodes):
        if text.startswith("+!"):
            failure = "-" + text[1:]
            if failure in handled:
                g.edges.setdefault((text, node(failure), "fails"), None)
    return g


def _mermaid_text(text: str) -> str:
    return text.replace('"', "#quot;")


def to_mermaid(graphs: list[GoalGraph]) -> str:
    """The graphs as one Mermaid flowchart (several: a subgraph each)."""
    out = ["flowchart LR"]
    many = len(graphs) > 1
    for k, g in enumerate(graphs):
        ids = {text: (f"g{k}n{i}" if many else f"n{i}") for i, text in enumerate(g.nodes)}
        pad = "        " if many else "    "
        if many:
            out.append(f'    subgraph g{k} ["{_mermaid_text(g.name)}"]')
        for text, taken in g.nodes.items():
            shape = f'(["{_mermaid_text(text)}"])' if text == START else f'["{_mermaid_text(text)}"]'
            out.append(f"{pad}{ids[text]}{shape}")
        for src, dst, label in g.edges:
            arrow = "-.->" if label == "fails" else "==>" if label == "!!" else "-->"
            out.append(f'{pad}{ids[src]} {arrow}|"{_mermaid_text(label)}"| {ids[dst]}')
        for text, taken in g.nodes.items():
            if not taken:  # no plan takes this goal (in the file: .add_plan or a message may bring one)
                out.append(f"{pad}style {ids[text]} stroke-dasharray: 5 5")
        if many:
            out.append("    end")
    return "\n".join(out) + "\n"


def _dot_text(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def to_dot(graphs: list[GoalGraph], name: str = "goals") -> str:
    """The graphs in Graphviz DOT (several: a cluster each)."""
    out = [f'digraph "{_dot_text(name)}" {{', "    rankdir=LR;", "    node [shape=box, style=rounded];"]
    many = len(graphs) > 1
    for k, g in enumerate(graphs):
        prefix = f"{k}:" if many else ""
        pad = "        " if many else "    "
        if many:
            out.append(f'    subgraph "cluster_{k}" {{')
            out.append(f'{pad}label="{_dot_text(g.name)}";')
        for text, taken in g.nodes.items():
            extra = ", shape=ellipse" if text == START else "" if taken else ", style=\"rounded,dashed\""
            out.append(f'{pad}"{_dot_text(prefix + text)}" [label="{_dot_text(text)}"{extra}];')
        for src, dst, label in g.edges:
            style = ", style=dashed" if label == "fails" else ", style=bold" if label == "!!" else ""
            out.append(f'{pad}"{_dot_text(prefix + src)}" -> "{_dot_text(prefix + dst)}" '
                       f'[label="{_dot_text(label)}"{style}];')
        if many:
            out.append("    }")
    out.append("}")
    return "\n".join(out) + "\n"
