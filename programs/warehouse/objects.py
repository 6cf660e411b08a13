"""What stands on the warehouse floor besides the robot: pallets (each in its station's slot at first), people."""

from __future__ import annotations

from dataclasses import dataclass

from .geometry import Point
from .layout import NODES, SLOT_OFFSET
from .scenario import Scenario

__all__ = ["Pallet", "Person", "make_pallets", "SLOT_APPROACH"]

#: Heading (degrees) a robot must have to fork a pallet standing in a slot.
SLOT_APPROACH = 90.0


@dataclass
class Pallet:
    """A pallet. ``name`` is the station it started at."""

    name: str
    type: str
    position: Point
    heading: float
    """The heading a robot needs to fork it."""
    station: str | None
    """The station whose slot it stands in, or None once it has been picked."""
    on_forks: bool = False

    def describe(self) -> str:
        return f"pallet {self.name} ({self.type})"


@dataclass
class Person:
    """A person standing on a road from ``start_ms`` until ``end_ms``."""

    name: str
    segment: tuple[str, str]
    position: Point
    start_ms: int
    end_ms: int

    def present(self, t_ms: int) -> bool:
        return self.start_ms <= t_ms < self.end_ms


def make_pallets(scenario: Scenario) -> list[Pallet]:
    """The scenario's pallets, each in the slot of its station."""
    out = []
    for station, ptype in scenario.pallets:
        sx, sy = NODES[station]
        out.append(Pallet(station, ptype, Point(sx, sy + SLOT_OFFSET), SLOT_APPROACH, station))
    return out
