"""The warehouse of the paper's Fig. 6, in metres (x east, y north).

The paper's figure gives the places and the dashed roads but no numbers;
these are ours, chosen so that Program 1 works as the paper describes it:

* ``start`` is the west end of the pallet aisle (y = 22); the stations
  ``c1``..``c8`` are aisle points 3 m apart, each facing a pallet slot 2 m to
  the north. Driving east (heading 0) from ``start`` to ``c8``, the side
  scanner looks north (left) into the slots.
* Two more east-west corridors (y = 12 and y = 3) and four north-south links
  give every drive an alternative route, so excluding a node re-routes.
* Parking ``p`` is in the south-west corner, the depots in the east.

Every road the robot uses to come back to ``start`` runs west or south, so
the (still active) side scanner never faces a slot except during the scan.
"""

from __future__ import annotations

from .graph import Graph

__all__ = ["NODES", "EDGES", "STATIONS", "DEPOTS", "PARKING", "SLOT_OFFSET", "DEPOT_RADIUS", "build_graph"]

#: Station nodes in scanning order.
STATIONS = tuple(f"c{i}" for i in range(1, 9))
DEPOTS = ("dep1", "dep2")
PARKING = "p"

#: Metres from a station node to the centre of its pallet slot (north of it).
SLOT_OFFSET = 2.0
#: A pallet put down within this distance (m) of a depot node is in that depot.
DEPOT_RADIUS = 3.0

NODES: dict[str, tuple[float, float]] = {
    "p": (3.0, 3.0),
    "start": (3.0, 22.0),
    **{f"c{i}": (3.0 + 3.0 * i, 22.0) for i in range(1, 9)},  # c1 (6, 22) .. c8 (27, 22)
    "n1": (33.0, 22.0),
    "w2": (3.0, 12.0),
    "m1": (12.0, 12.0),
    "m2": (21.0, 12.0),
    "n2": (33.0, 12.0),
    "s1": (12.0, 3.0),
    "s2": (21.0, 3.0),
    "n3": (33.0, 3.0),
    "dep1": (38.0, 17.0),
    "dep2": (38.0, 7.0),
}

EDGES: tuple[tuple[str, str], ...] = (
    # the pallet aisle
    ("start", "c1"), ("c1", "c2"), ("c2", "c3"), ("c3", "c4"),
    ("c4", "c5"), ("c5", "c6"), ("c6", "c7"), ("c7", "c8"), ("c8", "n1"),
    # middle and south corridors
    ("w2", "m1"), ("m1", "m2"), ("m2", "n2"),
    ("p", "s1"), ("s1", "s2"), ("s2", "n3"),
    # north-south links
    ("p", "w2"), ("w2", "start"),
    ("c3", "m1"), ("m1", "s1"),
    ("c6", "m2"), ("m2", "s2"),
    ("n1", "n2"), ("n2", "n3"),
    # depots
    ("n1", "dep1"), ("n2", "dep1"), ("n2", "dep2"), ("n3", "dep2"),
)


def build_graph() -> Graph:
    """A fresh graph of the warehouse."""
    g = Graph()
    for name, (x, y) in NODES.items():
        g.add_node(name, x, y)
    for a, b in EDGES:
        g.add_edge(a, b)
    return g
