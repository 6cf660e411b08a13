"""The simulated forklift: pose, motion controller, lift.

The motion controller executes commands asynchronously, as the paper's
motion layer does: an action *queues* a command and returns; the world
advances the robot substep by substep. Commands run one after another
(``rotate_to(90), forward_slow(2)`` rotates, then drives), ``stop()`` drops
them all, and when the queue drains by itself the path is *completed*.

Everything here is mechanics; what the robot bumps into (pallets, people)
is decided by the world through :meth:`MotionController.step`'s ``limit``.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from enum import Enum
from typing import Callable

from .geometry import Point, distance, heading_delta, heading_of, norm_heading, unit

__all__ = [
    "CRUISE_SPEED",
    "SLOW_SPEED",
    "TURN_RATE",
    "LIFT_SPEED",
    "LIFT_MAX_MM",
    "CommandKind",
    "Command",
    "Pose",
    "MotionController",
    "Lift",
]

#: m/s for rotate-and-go-straight motion (move_to, dijkstra_move_to).
CRUISE_SPEED = 1.0
#: m/s for forward_slow.
SLOW_SPEED = 0.2
#: degrees/s when rotating in place.
TURN_RATE = 90.0
#: mm/s of the lift, up or down.
LIFT_SPEED = 100
#: The lift's top (mm).
LIFT_MAX_MM = 1500


class CommandKind(Enum):
    """What a motion command does."""

    GOTO = "goto"
    """Rotate towards a point, then go straight to it at cruise speed."""
    ROTATE = "rotate"
    """Rotate in place to an absolute heading."""
    FORWARD = "forward"
    """Go straight on (or back, for a negative distance) at slow speed."""


@dataclass(frozen=True, slots=True)
class Command:
    """One queued motion command."""

    kind: CommandKind
    point: Point | None = None
    heading: float = 0.0
    distance: float = 0.0
    label: str = ""
    """The node name of a GOTO target, for the log."""


@dataclass(slots=True)
class Pose:
    """Where the robot is: metres and degrees."""

    x: float
    y: float
    heading: float

    @property
    def point(self) -> Point:
        return Point(self.x, self.y)


@dataclass
class _Active:
    """The command being executed and its progress."""

    cmd: Command
    rotating: bool = True
    target_heading: float = 0.0
    start: Point = Point(0.0, 0.0)
    end: Point = Point(0.0, 0.0)
    length: float = 0.0
    travelled: float = 0.0
    sign: float = 1.0
    speed: float = CRUISE_SPEED
    drive_steps: int = 0
    """Substeps spent going straight (moving, or held where it is)."""


#: limit(active, old_point, new_point) -> the point the robot may reach (may equal old_point).
Limit = Callable[["_Active", Point, Point], Point]


@dataclass
class MotionController:
    """Executes queued motion commands, one substep at a time."""

    pose: Pose
    queue: deque[Command] = field(default_factory=deque)
    active: _Active | None = None
    odometer: float = 0.0
    """Metres driven in total (forward and backward)."""
    command_serial: int = 0
    """Increases with every command started: lets sensors report once per command."""
    completed: int = 0
    """Increases each time the queue drains by itself (a completed path)."""
    trail: list[Point] = field(default_factory=list)
    """Corners of the driven path, for the picture."""

    def __post_init__(self) -> None:
        self.trail.append(self.pose.point)

    # -- commands -------------------------------------------------------

    def push(self, cmd: Command) -> None:
        """Queue ``cmd`` after the commands already queued."""
        self.queue.append(cmd)

    def stop(self) -> None:
        """Drop every command at once; the robot halts where it is (no completion)."""
        self.queue.clear()
        if self.active is not None:
            self._mark()
        self.active = None

    @property
    def idle(self) -> bool:
        """No command running or queued."""
        return self.active is None and not self.queue

    def planned_end(self) -> Pose:
        """The pose the robot will have when the queued commands are done (where to plan from)."""
        x, y, h = self.pose.x, self.pose.y, self.pose.heading
        cmds = ([self.active.cmd] if self.active else []) + list(self.queue)
        for i, c in enumerate(cmds):
            if c.kind is CommandKind.GOTO:
                assert c.point is not None
                if distance((x, y), c.point) > 1e-9:
                    h = heading_of((x, y), c.point)
                x, y = c.point
            elif c.kind is CommandKind.ROTATE:
                h = norm_heading(c.heading)
            else:
                if i == 0 and self.active is not None and not self.active.rotating:
                    x, y = self.active.end
                else:
                    ux, uy = unit(h)
                    x, y = x + ux * c.distance, y + uy * c.distance
        return Pose(x, y, h)

    # -- integration ------------------------------------------------------

    def step(self, dt: float, limit: Limit) -> None:
        """Advance ``dt`` seconds: rotate or drive the active command, start the next."""
        if self.active is None:
            if not self.queue:
                return
            self._start(self.queue.popleft())
        a = self.active
        assert a is not None
        if a.rotating:
            delta = heading_delta(self.pose.heading, a.target_heading)
            turn = TURN_RATE * dt
            if abs(delta) <= turn:
                self.pose.heading = a.target_heading
                self._begin_drive(a)
            else:
                self.pose.heading = norm_heading(self.pose.heading + (turn if delta > 0 else -turn))
            return
        if a.travelled >= a.length:
            self._finish()
            return
        ds = min(a.speed * dt, a.length - a.travelled)
        old = self.pose.point
        s = a.travelled + ds
        f = s / a.length
        new = Point(a.start.x + (a.end.x - a.start.x) * f, a.start.y + (a.end.y - a.start.y) * f)
        if s >= a.length:
            new = a.end
        allowed = limit(a, old, new)
        if allowed == new:
            a.travelled = s
        else:
            a.travelled += distance(old, allowed)
        a.drive_steps += 1
        self.odometer += distance(old, allowed)
        self.pose.x, self.pose.y = allowed
        if a.travelled >= a.length:
            self._finish()

    def _start(self, cmd: Command) -> None:
        self.command_serial += 1
        a = _Active(cmd)
        p = self.pose.point
        if cmd.kind is CommandKind.GOTO:
            assert cmd.point is not None
            a.start, a.end = p, cmd.point
            a.length = distance(p, cmd.point)
            a.target_heading = heading_of(p, cmd.point) if a.length > 1e-9 else self.pose.heading
            a.speed = CRUISE_SPEED
        elif cmd.kind is CommandKind.ROTATE:
            a.target_heading = norm_heading(cmd.heading)
            a.start = a.end = p
        else:
            a.target_heading = self.pose.heading
            ux, uy = unit(self.pose.heading)
            a.start = p
            a.end = Point(p.x + ux * cmd.distance, p.y + uy * cmd.distance)
            a.length = abs(cmd.distance)
            a.sign = 1.0 if cmd.distance >= 0 else -1.0
            a.speed = SLOW_SPEED
        self.active = a
        if abs(heading_delta(self.pose.heading, a.target_heading)) < 1e-9:
            self.pose.heading = a.target_heading
            self._begin_drive(a)

    def _begin_drive(self, a: _Active) -> None:
        a.rotating = False
        if a.length > 0.0:
            self._mark()

    def _finish(self) -> None:
        self._mark()
        self.active = None
        if not self.queue:
            self.completed += 1

    def _mark(self) -> None:
        p = self.pose.point
        if not self.trail or self.trail[-1] != p:
            self.trail.append(p)

    @property
    def driving_forward(self) -> bool:
        """Whether the robot is going straight ahead (not rotating, not backing)."""
        a = self.active
        return a is not None and not a.rotating and a.sign > 0 and a.length > 0.0


@dataclass
class Lift:
    """The fork lift: a height (mm) that moves while ``up()``/``down()`` run."""

    height_mm: int = 0
    direction: int = 0
    """+1 going up, -1 going down, 0 still."""

    def up(self) -> None:
        self.direction = 1

    def down(self) -> None:
        self.direction = -1

    def stop(self) -> None:
        self.direction = 0

    def step(self, dt_ms: int) -> None:
        """Move ``dt_ms`` worth of lift travel; stop at the ends."""
        if self.direction == 0:
            return
        h = self.height_mm + self.direction * LIFT_SPEED * dt_ms // 1000
        if h >= LIFT_MAX_MM:
            h, self.direction = LIFT_MAX_MM, 0
        elif h <= 0:
            h, self.direction = 0, 0
        self.height_mm = h

    @property
    def height_cm(self) -> int:
        """The height the lift sensor reads, in whole cm (rounded towards where it came from)."""
        if self.direction < 0:
            return -(-self.height_mm // 10)
        return self.height_mm // 10
