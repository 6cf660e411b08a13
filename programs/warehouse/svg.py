"""A picture of a run: the warehouse, its roads, the pallets and the path driven (SVG)."""

from __future__ import annotations

from typing import Protocol
from xml.sax.saxutils import escape

from .geometry import fmt_num
from .graph import Graph
from .layout import DEPOT_RADIUS, DEPOTS, NODES, PARKING, SLOT_OFFSET, STATIONS
from .objects import Pallet, Person
from .robot import MotionController
from .scenario import Scenario

__all__ = ["render_svg", "Run"]


class Run(Protocol):
    """What the picture reads of a :class:`~warehouse.world.World`: the scenario, the roads, who and what is where."""

    scenario: Scenario
    graph: Graph
    persons: list[Person]
    pallets: list[Pallet]
    motion: MotionController

_SCALE = 20.0  # pixels per metre
_MARGIN = 2.0  # metres around the map


def render_svg(world: Run) -> str:
    """The SVG text for ``world`` as it is now (deterministic: same run, same bytes)."""
    xs = [p[0] for p in NODES.values()]
    ys = [p[1] for p in NODES.values()] + [NODES[s][1] + SLOT_OFFSET for s in STATIONS]
    x0, x1 = min(xs) - _MARGIN, max(xs) + _MARGIN + DEPOT_RADIUS
    y0, y1 = min(ys) - _MARGIN, max(ys) + _MARGIN
    width, height = (x1 - x0) * _SCALE, (y1 - y0) * _SCALE

    def px(x: float, y: float) -> str:
        return f"{fmt_num((x - x0) * _SCALE, 1)},{fmt_num((y1 - y) * _SCALE, 1)}"

    def X(x: float) -> str:
        return fmt_num((x - x0) * _SCALE, 1)

    def Y(y: float) -> str:
        return fmt_num((y1 - y) * _SCALE, 1)

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{fmt_num(width, 0)}" height="{fmt_num(height, 0)}" '
        f'viewBox="0 0 {fmt_num(width, 0)} {fmt_num(height, 0)}" font-family="sans-serif" font-size="11">',
        f"<title>{escape('warehouse run: scenario ' + world.scenario.name)}</title>",
        '<rect width="100%" height="100%" fill="#fbfaf6"/>',
    ]
    for d in DEPOTS:
        x, y = NODES[d]
        out.append(f'<circle cx="{X(x)}" cy="{Y(y)}" r="{fmt_num(DEPOT_RADIUS * _SCALE, 1)}" fill="#e3eefa" stroke="#7aa6d6"/>')
    px_, py_ = NODES[PARKING]
    out.append(f'<rect x="{X(px_ - 1.5)}" y="{Y(py_ + 1.5)}" width="{fmt_num(3 * _SCALE, 1)}" height="{fmt_num(3 * _SCALE, 1)}" fill="#eee" stroke="#999"/>')
    for s in STATIONS:
        x, y = NODES[s]
        out.append(
            f'<rect x="{X(x - 0.6)}" y="{Y(y + SLOT_OFFSET + 0.6)}" width="{fmt_num(1.2 * _SCALE, 1)}" '
            f'height="{fmt_num(1.2 * _SCALE, 1)}" fill="none" stroke="#bbb" stroke-dasharray="3,2"/>'
        )
    for a, b in world.graph.edges:
        (ax, ay), (bx, by) = world.graph.nodes[a], world.graph.nodes[b]
        out.append(f'<line x1="{X(ax)}" y1="{Y(ay)}" x2="{X(bx)}" y2="{Y(by)}" stroke="#888" stroke-dasharray="6,4"/>')
    for person in world.persons:
        p = person.position
        out.append(f'<circle cx="{X(p.x)}" cy="{Y(p.y)}" r="6" fill="#e5533d"><title>{escape(person.name)}</title></circle>')
        out.append(f'<text x="{X(p.x + 0.4)}" y="{Y(p.y + 0.4)}" fill="#c0392b">{escape(person.name)}</text>')
    if len(world.motion.trail) > 1:
        pts = " ".join(px(p.x, p.y) for p in world.motion.trail + [world.motion.pose.point])
        out.append(f'<polyline points="{pts}" fill="none" stroke="#2e7d32" stroke-width="2" stroke-opacity="0.7"/>')
    for pallet in world.pallets:
        p = pallet.position
        colour = "#d35400" if pallet.station is not None else "#8e44ad"
        out.append(
            f'<rect x="{X(p.x - 0.5)}" y="{Y(p.y + 0.5)}" width="{fmt_num(_SCALE, 1)}" height="{fmt_num(_SCALE, 1)}" '
            f'fill="{colour}" fill-opacity="0.8"><title>{escape(pallet.describe())}</title></rect>'
        )
    for name, (x, y) in world.graph.nodes.items():
        out.append(f'<circle cx="{X(x)}" cy="{Y(y)}" r="3" fill="#333"/>')
        out.append(f'<text x="{X(x + 0.3)}" y="{Y(y - 0.9)}">{escape(name)}</text>')
    pose = world.motion.pose
    out.append(f'<circle cx="{X(pose.x)}" cy="{Y(pose.y)}" r="7" fill="none" stroke="#2e7d32" stroke-width="3"><title>robot</title></circle>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
