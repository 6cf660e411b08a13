"""The stage diagram of a program: stages as nodes, ``set_stage`` steps as edges.

Each edge goes from the stage of the plan holding the ``set_stage`` step
(global plans start from the node ``(any stage)``) to the stage it enters,
and is labelled by that plan's trigger. A stage given by a variable goes to
the node ``?``. :func:`to_mermaid` and :func:`to_dot` write it out.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core import ir
from ..core.terms import Var

__all__ = ["Edge", "StageGraph", "stage_graph", "to_mermaid", "to_dot", "ANY", "UNKNOWN"]

#: The source node of transitions made by global plans (plans outside any stage).
ANY = "(any stage)"
#: The target node of ``set_stage`` with a variable argument.
UNKNOWN = "?"


@dataclass(frozen=True, slots=True)
class Edge:
    """One transition: ``source`` stage -> ``target`` stage, by the plan triggered by ``label``."""

    source: str
    target: str
    label: str
    at: str | None = None
    """``file:line`` of the plan."""


@dataclass(frozen=True, slots=True)
class StageGraph:
    """Nodes (stage names, in order of first appearance) and edges (in program order)."""

    nodes: tuple[str, ...]
    edges: tuple[Edge, ...]


def stage_graph(program: ir.Program) -> StageGraph:
    """The stage graph of ``program``; identical edges (same ends and label) appear once."""
    nodes: dict[str, None] = {}
    edges: dict[tuple, Edge] = {}
    for stage in program.stages:
        nodes.setdefault(stage, None)
    for plan in program.plans:
        for step in plan.body:
            if not isinstance(step, ir.SetStage):
                continue
            source = plan.stage if plan.stage is not None else ANY
            target = UNKNOWN if type(step.stage) is Var else str(step.stage)
            label = str(plan.trigger)
            at = f"{plan.span.file}:{plan.span.line}" if plan.span else None
            nodes.setdefault(source, None)
            nodes.setdefault(target, None)
            edges.setdefault((source, target, label), Edge(source, target, label, at))
    ordered = [n for n in nodes if n == ANY] + [n for n in nodes if n != ANY]
    return StageGraph(tuple(ordered), tuple(edges.values()))


def _ids(graph: StageGraph) -> dict[str, str]:
    return {name: f"s{i}" for i, name in enumerate(graph.nodes)}


def _mermaid_text(text: str) -> str:
    return text.replace('"', "#quot;")


def to_mermaid(graph: StageGraph) -> str:
    """The graph as a Mermaid flowchart (paste into Markdown inside a ``mermaid`` block)."""
    ids = _ids(graph)
    out = ["flowchart LR"]
    for name in graph.nodes:
        shape = f'(["{_mermaid_text(name)}"])' if name == ANY else f'["{_mermaid_text(name)}"]'
        out.append(f"    {ids[name]}{shape}")
    for e in graph.edges:
        out.append(f'    {ids[e.source]} -->|"{_mermaid_text(e.label)}"| {ids[e.target]}')
    return "\n".join(out) + "\n"


def _dot_text(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def to_dot(graph: StageGraph, name: str = "stages") -> str:
    """The graph in Graphviz DOT (``dot -Tsvg``)."""
    out = [f'digraph "{_dot_text(name)}" {{', "    rankdir=LR;", '    node [shape=box, style=rounded];']
    for node in graph.nodes:
        extra = ", shape=ellipse, style=dashed" if node == ANY else ""
        out.append(f'    "{_dot_text(node)}" [label="{_dot_text(node)}"{extra}];')
    for e in graph.edges:
        out.append(f'    "{_dot_text(e.source)}" -> "{_dot_text(e.target)}" [label="{_dot_text(e.label)}"];')
    out.append("}")
    return "\n".join(out) + "\n"
