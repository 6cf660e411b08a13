"""The floor that the forklifts of one fleet share, in one process.

Each forklift of a fleet has a :class:`~warehouse.world.World` of its own
(its robot, lift, scanners, log prefix), as it would in its own process.
In one process they also share a :class:`Floor`: the same pallets (a pallet
one forklift picks is gone for the other), and sight of each other (a
forklift ahead on the road stops the other's motion layer at its safety
distance and is reported by the front scanner, as a person would be). So two
forklifts of one process can get in each other's way, which is what the
fleet's corridor reservation (programs/fleet_aisle.pfa) prevents.

The parking yard is the exception: the simulation does not model where in
the yard each robot stands, so robots in the yard (within
:data:`YARD_RADIUS` of ``p``) neither block nor see each other.

Over Zenoh each forklift is its own process with its own floor: robots
never meet there, and the reservation protocol is what keeps them apart.
"""

from __future__ import annotations

from typing import Protocol

from .geometry import Point, distance
from .layout import NODES, PARKING
from .objects import Pallet
from .robot import MotionController

__all__ = ["Floor", "Robot", "in_yard", "YARD_RADIUS", "ROBOT_CLEARANCE"]

#: Robots within this distance (m) of the parking node are in the yard: they do not block each other.
YARD_RADIUS = 2.0
#: The motion layer keeps this far (m, centre to centre) behind another robot ahead on its road.
ROBOT_CLEARANCE = 1.5


class Robot(Protocol):
    """What the floor reads of a forklift's :class:`~warehouse.world.World`: the name others know it by, its motion."""

    robot_name: str
    motion: MotionController


class Floor:
    """What the worlds of one fleet share: the pallets, and the robots on the roads."""

    def __init__(self, pallets: list[Pallet]) -> None:
        self.pallets = pallets
        self.robots: list[Robot] = []

    def join(self, world: Robot) -> None:
        """``world``'s robot is on this floor from now on."""
        self.robots.append(world)

    def others(self, world: Robot) -> list[tuple[str, Point]]:
        """(name, position) of every other robot that is out of the yard, in the order they joined."""
        out = []
        for other in self.robots:
            if other is world:
                continue
            p = other.motion.pose.point
            if not in_yard(p.x, p.y):
                out.append((other.robot_name, p))
        return out


def in_yard(x: float, y: float) -> bool:
    """Whether the point (x, y) is in the parking yard, where robots do not block each other."""
    return distance((x, y), NODES[PARKING]) <= YARD_RADIUS

