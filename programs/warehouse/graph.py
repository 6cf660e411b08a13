"""The warehouse road graph and its shortest-path planner (the paper's Program 2).

The robot may only drive along the dashed edges of Fig. 6. ``Graph.route``
plans from any point (the robot is rarely exactly on a node): that point
joins the graph as a temporary node linked to the ends of the edge it lies
on, or, off the roads, to the nearest node. ``excluded`` removes one node
from the search, which is how ``dijkstra_move_to_excluding`` steers around
an obstacle.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

from .geometry import Point, distance

__all__ = ["Graph", "Route", "NoRoute", "ON_EDGE_TOLERANCE"]

#: A point closer than this (m) to an edge counts as lying on it.
ON_EDGE_TOLERANCE = 0.3

_HERE = "@here"


class NoRoute(Exception):
    """No path exists (unknown node, or every path needs the excluded node)."""


@dataclass(frozen=True, slots=True)
class Route:
    """A planned route: the graph nodes visited and the points to drive through."""

    nodes: tuple[str, ...]
    """Node names from the first node reached to the target (the start point is not a node)."""
    points: tuple[Point, ...]
    """The waypoints, one per node."""
    length: float
    """Metres from the start point to the target along the route."""


@dataclass
class Graph:
    """Named points joined by undirected edges whose length is their Euclidean distance."""

    nodes: dict[str, Point] = field(default_factory=dict)
    _adj: dict[str, list[tuple[str, float]]] = field(default_factory=dict)
    edges: list[tuple[str, str]] = field(default_factory=list)

    def add_node(self, name: str, x: float, y: float) -> None:
        """Add node ``name`` at ``(x, y)``."""
        if name in self.nodes:
            raise ValueError(f"node {name!r} defined twice")
        self.nodes[name] = Point(float(x), float(y))
        self._adj[name] = []

    def add_edge(self, a: str, b: str) -> None:
        """Join ``a`` and ``b`` by a straight road."""
        for n in (a, b):
            if n not in self.nodes:
                raise ValueError(f"edge {a}-{b}: unknown node {n!r}")
        length = distance(self.nodes[a], self.nodes[b])
        self._adj[a].append((b, length))
        self._adj[b].append((a, length))
        self.edges.append((a, b))

    def neighbours(self, name: str) -> list[tuple[str, float]]:
        """``(node, length)`` for each edge at ``name``, in the order the edges were added."""
        return list(self._adj[name])

    def edge_length(self, a: str, b: str) -> float:
        """The length of edge ``a``-``b``."""
        for n, length in self._adj[a]:
            if n == b:
                return length
        raise KeyError(f"no edge {a}-{b}")

    def nearest_node(self, p: tuple[float, float], excluded: str | None = None) -> str:
        """The node nearest to ``p`` (ties: the node defined first)."""
        best: str | None = None
        best_d = 0.0
        for name, q in self.nodes.items():
            if name == excluded:
                continue
            d = distance(p, q)
            if best is None or d < best_d:
                best, best_d = name, d
        if best is None:
            raise NoRoute("the graph has no nodes")
        return best

    def edges_at(self, p: tuple[float, float], tolerance: float = ON_EDGE_TOLERANCE) -> list[tuple[str, str]]:
        """The edges that ``p`` lies on (within ``tolerance`` metres), in definition order."""
        out = []
        for a, b in self.edges:
            if _segment_distance(p, self.nodes[a], self.nodes[b]) <= tolerance:
                out.append((a, b))
        return out

    def route(self, start: tuple[float, float], target: str, excluded: str | None = None) -> Route:
        """The shortest route from point ``start`` to node ``target``, avoiding node ``excluded``.

        Raises:
            NoRoute: ``target`` is unknown or excluded, or cannot be reached.
        """
        if target not in self.nodes:
            raise NoRoute(f"unknown destination {target!r}; known: {', '.join(self.nodes)}")
        if excluded == target:
            raise NoRoute(f"cannot reach {target} while excluding {target} itself")
        entries = self._entries(start, excluded)
        if not entries:
            raise NoRoute(f"no road leaves ({start[0]:.2f}, {start[1]:.2f}) without passing {excluded}")
        dist: dict[str, float] = {_HERE: 0.0}
        prev: dict[str, str] = {}
        seq = 0
        heap: list[tuple[float, int, str]] = [(0.0, seq, _HERE)]
        done: set[str] = set()
        while heap:
            d, _, node = heapq.heappop(heap)
            if node in done:
                continue
            done.add(node)
            if node == target:
                break
            nexts = entries if node == _HERE else self._adj[node]
            for nxt, length in nexts:
                if nxt == excluded or nxt in done:
                    continue
                nd = d + length
                if nxt not in dist or nd < dist[nxt]:
                    dist[nxt] = nd
                    prev[nxt] = node
                    seq += 1
                    heapq.heappush(heap, (nd, seq, nxt))
        if target not in done:
            why = f" avoiding {excluded}" if excluded else ""
            raise NoRoute(f"no route to {target}{why}")
        path = [target]
        while prev[path[-1]] != _HERE:
            path.append(prev[path[-1]])
        path.reverse()
        return Route(tuple(path), tuple(self.nodes[n] for n in path), dist[target])

    def _entries(self, start: tuple[float, float], excluded: str | None) -> list[tuple[str, float]]:
        """How the start point joins the graph: the ends of its edges, else the nearest node."""
        names: list[str] = []
        for a, b in self.edges_at(start):
            for n in (a, b):
                if n != excluded and n not in names:
                    names.append(n)
        if not names:
            names.append(self.nearest_node(start, excluded))
        return [(n, distance(start, self.nodes[n])) for n in names]


def _segment_distance(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    """Distance from ``p`` to segment ``a``-``b``."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    den = dx * dx + dy * dy
    if den == 0.0:
        return distance(p, a)
    t = ((p[0] - ax) * dx + (p[1] - ay) * dy) / den
    t = min(1.0, max(0.0, t))
    return distance(p, (ax + t * dx, ay + t * dy))
