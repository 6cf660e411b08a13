"""The simulated warehouse: robot, pallets, people, on the engine's clock.

The world integrates lazily. It never runs by itself: every sensor poll and
every action first calls :meth:`World.sync`, which advances the simulation
from its own time to ``clock.now()`` in fixed 10 ms substeps. So a fork
touching a pallet or a person stepping into the robot's way happens at the
right simulated moment however far the clock jumped (``wait_seconds(30)``
jumps 30 s at once on a virtual clock). Nothing here reads the wall clock
(except to pace ``real_time`` demonstrations and to report wall time on
stderr), iterates an unordered collection, or draws random numbers: the
same scenario gives the same log, byte for byte.

The world prints its log to ``out`` (stdout by default), one line per
event, stamped with simulated seconds: ``[  12.340] move_to("c8") ...``.
The log and the end of a run (check, summary, picture) are mixed in from
:mod:`.report`; the pallets and people are :mod:`.objects`.
"""

from __future__ import annotations

import math
from typing import Any, TextIO

from profeta_lang.core.clock import RealClock

from .floor import ROBOT_CLEARANCE
from .geometry import Point, distance, fmt_num, heading_delta, unit
from .graph import Graph, NoRoute, Route
from .layout import DEPOT_RADIUS, DEPOTS, NODES, PARKING, build_graph
from .objects import Pallet, Person, make_pallets
from .report import Outcome, RunReport
from .robot import Command, CommandKind, Lift, MotionController, Pose
from .scenario import Scenario

__all__ = ["DT_MS", "World"]

#: The integration substep (ms).
DT_MS = 10

#: Half the depth of a pallet (m): the forks' base touches its face this far from its centre.
PALLET_HALF_DEPTH = 0.6
#: How far (m) the forks may be off the pallet's centre line and still enter it.
FORK_LATERAL_TOL = 0.15
#: How far (degrees) the robot's heading may be off the pallet's axis and still fork it.
FORK_HEADING_TOL = 10.0
#: Forks below this height (mm) slide into a pallet; a pallet is off the floor above it.
PALLET_REST_MM = 80
#: The side scanner's reach (m) and how well the beam must be centred on a pallet (m).
SCAN_RANGE = 4.0
SCAN_WINDOW = 0.03
SCAN_HEADING_TOL = 5.0
#: The front scanner reports people this far ahead (m), within this half-width (m).
OBSTACLE_RANGE = 2.5
CORRIDOR = 0.6
#: The motion layer's own safety field (m): it will not drive closer to a person.
SAFETY_RANGE = 0.8
#: A gap between two polls this long (ms) is logged: the program was blocked.
SILENCE_MS = 500


def _ms(seconds: float) -> int:
    return int(math.floor(seconds * 1000.0 + 1e-3))


class World(RunReport):
    """The warehouse of one run.

    Args:
        scenario: what stands where, and who walks where when.
        out: where the log goes (stdout by default).
        real_time: on a virtual clock, sleep so simulated time keeps pace
            with the wall clock (for demonstrations; the log is unchanged).
        svg_path: when set, :meth:`finish` draws the run there.
        floor: a fleet's shared :class:`~warehouse.floor.Floor` (its pallets,
            the other robots); None: this robot is alone in its warehouse.
    """

    def __init__(
        self,
        scenario: Scenario,
        out: TextIO | None = None,
        real_time: bool = False,
        svg_path: str | None = None,
        floor: Any = None,
    ) -> None:
        self.scenario = scenario
        self.graph: Graph = build_graph()
        px, py = NODES[PARKING]
        self.motion = MotionController(Pose(px, py, 90.0))
        self.lift = Lift()
        self.floor = floor
        self.pallets: list[Pallet] = floor.pallets if floor is not None else make_pallets(scenario)
        self.persons: list[Person] = []
        for o in scenario.obstacles:
            a, b = self.graph.nodes[o.segment[0]], self.graph.nodes[o.segment[1]]
            pos = Point(a.x + (b.x - a.x) * o.at, a.y + (b.y - a.y) * o.at)
            start = _ms(o.time)
            self.persons.append(Person(o.name, o.segment, pos, start, start + _ms(o.duration)))
        self.out = out
        self.real_time = real_time
        self.svg_path = svg_path
        self.t_ms = 0
        self.scanner_on = False
        self.bumpers_on = False
        self.pressed_by: Pallet | None = None
        self.carried: Pallet | None = None
        self.outcome: Outcome | None = None
        self.alarm_reason: str | None = None
        self.deliveries: list[tuple[Pallet, str | None]] = []
        self.obstacles_met = 0
        self._engine: Any = None
        self._clock: Any = None
        self._origin = 0.0
        self._wall = RealClock()
        self._bump_pending = False
        self._identify_pending = False
        self._obstacle_pending = 0
        self._reported: set[tuple[int, str]] = set()
        self._completed_seen = 0
        self._lift_last: int | None = None
        self._scan_last: tuple[float, float] | None = None
        self._stage: Any = None
        self._present: list[bool] = [False] * len(self.persons)
        self._held_by: str | None = None
        self.prefix = ""  # a fleet's agent name, before every log line ("[r1] ")
        self.robot_name = "robot"  # how other robots of a shared floor name this one
        self.assigned: set[str] | None = None
        """The stations whose pallets are this robot's (a fleet's dispatcher says); None: every pallet."""
        if floor is not None:
            floor.join(self)

    # ------------------------------------------------------------ time

    def bind(self, engine: Any) -> None:
        """Run on ``engine``'s clock from now on (done by the first sensor poll or action)."""
        self._engine = engine
        self._clock = engine.clock
        self._origin = self._clock.now() - self.t_ms / 1000.0
        self._wall = RealClock()

    @property
    def engine(self) -> Any:
        return self._engine

    @property
    def now(self) -> float:
        """Simulated seconds since the run began."""
        return self.t_ms / 1000.0

    def sync(self, engine: Any = None) -> None:
        """Advance the world to the clock's present; note stage changes; enforce the time limit."""
        if engine is not None and self._engine is None:
            self.bind(engine)
        if self._clock is not None:
            t_ms = _ms(self._clock.now() - self._origin)
            if t_ms - self.t_ms >= SILENCE_MS and self.outcome is None:
                # Only a blocking action (wait_seconds) keeps sensors unpolled this long.
                gap = t_ms - t_ms % DT_MS - self.t_ms
                self.log(f"program blocked for {gap // 1000}.{gap % 1000:03d} s (no sensor polled)")
            self.advance_to_ms(t_ms)
            if self.real_time and getattr(self._clock, "virtual", False):
                lag = self.now - self._wall.now()
                if lag > 0:
                    self._wall.sleep(lag)
        if self._engine is not None and self.outcome is None:
            stage = getattr(self._engine, "stage", None)
            if stage != self._stage:
                self._stage = stage
                self.log(f"stage {stage}")
            if self.now >= self.scenario.time_limit:
                self.finish(failure=f"time limit of {fmt_num(self.scenario.time_limit, 0)} s reached in stage {stage}")

    def advance_to_ms(self, t_ms: int) -> None:
        """Integrate in substeps up to ``t_ms`` (rounded down to a substep)."""
        target = t_ms - t_ms % DT_MS
        while self.t_ms < target and self.outcome is None:
            self._substep()

    def advance(self, seconds: float) -> None:
        """Integrate ``seconds`` more (for tests that drive the world without an engine)."""
        self.advance_to_ms(self.t_ms + _ms(seconds))

    def _substep(self) -> None:
        self.t_ms += DT_MS
        for i, person in enumerate(self.persons):
            here = person.present(self.t_ms)
            if here != self._present[i]:
                self._present[i] = here
                a, b = person.segment
                if here:
                    self.log(f"{person.name} steps onto road {a}-{b} at {self._xy(person.position)}")
                else:
                    self.log(f"{person.name} leaves road {a}-{b}")
        completed = self.motion.completed
        self.motion.step(DT_MS / 1000.0, self._limit)
        if self.motion.completed != completed:
            self.log(f"path completed at {self._where()}")
        self._lift_step()
        if self.carried is not None:
            self.carried.position = self._fork_point()
            self.carried.heading = self.motion.pose.heading
        elif self.pressed_by is not None and self._ahead_of(self.pressed_by) > PALLET_HALF_DEPTH + 0.01:
            self.pressed_by = None
        self._watch_front()

    # ------------------------------------------------------------ physics

    def _fork_point(self) -> Point:
        ux, uy = unit(self.motion.pose.heading)
        p = self.motion.pose
        return Point(p.x + ux * PALLET_HALF_DEPTH, p.y + uy * PALLET_HALF_DEPTH)

    def _ahead_of(self, pallet: Pallet, at: Point | None = None) -> float:
        """How far the pallet's centre is ahead of ``at`` along the pallet's axis."""
        at = at or self.motion.pose.point
        ux, uy = unit(pallet.heading)
        return (pallet.position.x - at.x) * ux + (pallet.position.y - at.y) * uy

    @staticmethod
    def _relative(origin: Point, heading: float, p: Point) -> tuple[float, float]:
        """``p`` in the frame of a robot at ``origin`` facing ``heading``: (ahead, to the left)."""
        ux, uy = unit(heading)
        dx, dy = p.x - origin.x, p.y - origin.y
        return dx * ux + dy * uy, -dx * uy + dy * ux

    def _limit(self, active: Any, old: Point, new: Point) -> Point:
        """Where the robot may really go this substep: people and pallets stop it."""
        heading = self.motion.pose.heading
        if active.sign > 0:
            for person in self.persons:
                if not person.present(self.t_ms):
                    continue
                ahead, left = self._relative(new, heading, person.position)
                if abs(left) <= CORRIDOR and 0.0 < ahead <= SAFETY_RANGE:
                    if self._held_by != person.name:
                        self._held_by = person.name
                        self.log(f"safety field: holding {fmt_num(ahead)} m short of {person.name}")
                    return old
            for name, where in self._robots():
                ahead, left = self._relative(new, heading, where)
                if abs(left) <= CORRIDOR and 0.0 < ahead <= ROBOT_CLEARANCE:
                    if self._held_by != name:
                        self._held_by = name
                        self.log(f"safety field: holding {fmt_num(ahead)} m short of {name}")
                    return old
            self._held_by = None
            if self.carried is None and self.lift.height_mm < PALLET_REST_MM:
                for pallet in self.pallets:
                    if pallet.station is None or abs(heading_delta(heading, pallet.heading)) > FORK_HEADING_TOL:
                        continue
                    a_old, a_new = self._ahead_of(pallet, old), self._ahead_of(pallet, new)
                    ux, uy = unit(pallet.heading)
                    dx, dy = pallet.position.x - new.x, pallet.position.y - new.y
                    lateral = -dx * uy + dy * ux
                    if abs(lateral) <= FORK_LATERAL_TOL and a_new < PALLET_HALF_DEPTH <= a_old + 1e-9:
                        f = (a_old - PALLET_HALF_DEPTH) / (a_old - a_new) if a_old > a_new else 0.0
                        stop = Point(old.x + (new.x - old.x) * f, old.y + (new.y - old.y) * f)
                        if self.pressed_by is not pallet:
                            self.pressed_by = pallet
                            self._bump_pending = self.bumpers_on
                            self.log(f"forks in {pallet.describe()}: bumpers pressed")
                        return stop
        return new

    def _lift_step(self) -> None:
        before = self.lift.height_mm
        self.lift.step(DT_MS)
        after = self.lift.height_mm
        if before < PALLET_REST_MM <= after and self.carried is None and self.pressed_by is not None:
            pallet = self.pressed_by
            self.carried = pallet
            pallet.on_forks = True
            self.log(f"picked {pallet.describe()} from {pallet.station}")
            pallet.station = None
        elif after < PALLET_REST_MM <= before and self.carried is not None:
            pallet = self.carried
            self.carried = None
            pallet.on_forks = False
            pallet.position = self._fork_point()
            depot = self.depot_at(pallet.position)
            self.deliveries.append((pallet, depot))
            if depot is not None:
                self.log(f"delivered {pallet.describe()} to {depot}")
            else:
                self.log(f"put down {pallet.describe()} at {self._xy(pallet.position)}, outside any depot")

    def _watch_front(self) -> None:
        """The front scanner: a person ahead while driving straight on is reported once per command."""
        m = self.motion
        if not m.driving_forward or m.active is None or m.active.drive_steps < 1:
            return
        pose = m.pose
        for person in self.persons:
            if not person.present(self.t_ms):
                continue
            key = (m.command_serial, person.name)
            if key in self._reported:
                continue
            ahead, left = self._relative(pose.point, pose.heading, person.position)
            if 0.0 < ahead <= OBSTACLE_RANGE and abs(left) <= CORRIDOR:
                self._reported.add(key)
                self._obstacle_pending += 1
                self.obstacles_met += 1
                a, b = person.segment
                self.log(f"obstacle: {person.name} {fmt_num(ahead)} m ahead on road {a}-{b}, robot at {self._where()}")
        for name, where in self._robots():
            key = (m.command_serial, name)
            if key in self._reported:
                continue
            ahead, left = self._relative(pose.point, pose.heading, where)
            if 0.0 < ahead <= OBSTACLE_RANGE and abs(left) <= CORRIDOR:
                self._reported.add(key)
                self._obstacle_pending += 1
                self.obstacles_met += 1
                self.log(f"obstacle: forklift {name} {fmt_num(ahead)} m ahead, robot at {self._where()}")

    def _robots(self) -> list[tuple[str, Point]]:
        """The other robots on a shared floor (none when alone), out of the parking yard."""
        return self.floor.others(self) if self.floor is not None else []

    def depot_at(self, p: Point) -> str | None:
        """The depot whose area holds ``p``, if any."""
        for d in DEPOTS:
            if distance(p, NODES[d]) <= DEPOT_RADIUS:
                return d
        return None

    # ------------------------------------------------------------ what sensors read

    def pose(self) -> tuple[float, float, float]:
        """The localisation system's reading: x, y (mm precision), heading (0.1 degree)."""
        p = self.motion.pose
        return (round(p.x, 3) + 0.0, round(p.y, 3) + 0.0, round(p.heading, 1) % 360.0 + 0.0)

    def take_path_completed(self) -> bool:
        """True once for each path the motion layer completed."""
        if self.motion.completed != self._completed_seen:
            self._completed_seen = self.motion.completed
            return True
        return False

    def take_obstacle(self) -> bool:
        """True once for each obstacle the front scanner met (several at once count as one)."""
        if self._obstacle_pending:
            self._obstacle_pending = 0
            return True
        return False

    def take_bump(self) -> bool:
        """True once when the active bumpers are pressed."""
        if self._bump_pending:
            self._bump_pending = False
            return True
        return False

    def take_lift(self) -> int | None:
        """The lift height in cm when it moved to a new cm since the last reading, else None."""
        if self.lift.direction == 0:
            self._lift_last = None
            return None
        h = self.lift.height_cm
        if h == self._lift_last:
            return None
        self._lift_last = h
        return h

    def take_identification(self) -> str | None:
        """The type read by the pallet identifier after ``identify_pallet_type()``, once."""
        if not self._identify_pending:
            return None
        self._identify_pending = False
        if self.carried is None:
            self.log("pallet identifier: no pallet on the forks")
            return None
        self.log(f"pallet identifier reads {self.carried.type}")
        return self.carried.type

    def scan(self) -> tuple[str, float, float] | None:
        """What the side scanner sees: (station, range along the beam, offset ahead), or None."""
        if not self.scanner_on:
            return None
        pose = self.motion.pose
        beam = pose.heading + 90.0
        for pallet in self.pallets:
            if pallet.station is None or abs(heading_delta(beam, pallet.heading)) > SCAN_HEADING_TOL:
                continue
            if not self.mine(pallet):
                continue  # another forklift's: the scanner is told to look past it
            ahead, left = self._relative(pose.point, pose.heading, pallet.position)
            if 0.0 < left <= SCAN_RANGE and abs(ahead) <= SCAN_WINDOW:
                return pallet.station, round(left, 3) + 0.0, round(ahead, 3) + 0.0
        return None

    # ------------------------------------------------------------ what actions do

    def drive_route(self, target: str, excluded_near: tuple[float, float] | None = None) -> Route:
        """Plan on the graph from where the queued motion ends and queue the route."""
        start = self.motion.planned_end().point
        excluded = None
        if excluded_near is not None:
            excluded = self.graph.nearest_node(excluded_near)
        route = self.graph.route(start, target, excluded)
        for name, point in zip(route.nodes, route.points):
            self.motion.push(Command(CommandKind.GOTO, point=point, label=name))
        return route

    def drive_straight(self, target: str) -> float:
        """Queue a rotate-and-go-straight motion to node ``target``; the length."""
        if target not in self.graph.nodes:
            raise NoRoute(f"unknown destination {target!r}; known: {', '.join(self.graph.nodes)}")
        point = self.graph.nodes[target]
        start = self.motion.planned_end().point
        self.motion.push(Command(CommandKind.GOTO, point=point, label=target))
        return distance(start, point)

    def rotate_to(self, heading: float) -> None:
        self.motion.push(Command(CommandKind.ROTATE, heading=float(heading)))

    def forward_slow(self, metres: float) -> None:
        self.motion.push(Command(CommandKind.FORWARD, distance=float(metres)))

    def stop_robot(self) -> None:
        self.motion.stop()

    def activate_scanner(self) -> None:
        self.scanner_on = True

    def stop_scanner(self) -> None:
        self.scanner_on = False

    def identify_pallet_type(self) -> None:
        self._identify_pending = True

    def activate_bumpers(self) -> None:
        self.bumpers_on = True
        self._bump_pending = False

    # ------------------------------------------------------------ which pallets are this robot's

    def mine(self, pallet: Pallet) -> bool:
        """Whether ``pallet`` is this robot's to move (every pallet, unless a dispatcher assigned some)."""
        return self.assigned is None or pallet.name in self.assigned

    def assign(self, stations: Any) -> None:
        """The dispatcher's word: this robot moves the pallets of these stations, and no other."""
        self.assigned = set(stations)
        self.log(f"assigned: {', '.join(sorted(self.assigned)) or 'nothing'}")

    def take_delivery(self) -> tuple[str, str] | None:
        """(station, depot) of a pallet set down at its depot since the last look, once each."""
        for pallet, depot in self.deliveries:
            key = (id(pallet), "delivered")
            if depot is not None and key not in self._reported and not pallet.on_forks:
                self._reported.add(key)
                return pallet.name, depot
        return None
