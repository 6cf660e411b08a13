"""The PROFETA side of the warehouse: Table 2's beliefs and sensors, Table 3's actions.

A program plugs the world in like this (the DSL spelling; a ``.pfa`` program
writes ``from warehouse import *`` and one ``sensor`` line per sensor, in the
same order)::

    from warehouse import *
    for s in sensors(): PROFETA.add_sensor(s)   # DepotMap (bring_to), then Table 2
    ...
    PROFETA.run()
    sys.exit(exit_status())

Actions and sensors find the world of the run through :func:`current_world`
(a module-level object, like the paper's ``dijkstra`` planner). It is made
on first use from the scenario :func:`~warehouse.scenario.select_scenario`
picks (``$PROFETA_SCENARIO``), and binds itself to the clock of the engine
that first polls or calls it.

Motion actions only *queue* a command and return at once, so they are
plain :class:`Action` s that never block the plan (the paper's asynchronous
driving actions); what happened is reported later by the sensors.
``wait_seconds`` is the engine's built-in; the world notices the silence
it causes (see :meth:`World.sync`).
"""

from __future__ import annotations

import os
from typing import Any

from profeta_lang.core.entities import Action, Belief, Reactor, Sensor, SingletonBelief

from .floor import Floor
from .geometry import fmt_num
from .graph import NoRoute
from .objects import make_pallets
from .report import format_args
from .scenario import load_scenario
from .world import World

__all__ = [
    # beliefs (Table 2, and bring_to)
    "pose", "pallet", "pallet_type", "path_completed", "obstacle", "bump", "lift", "bring_to",
    # sensors (Table 2)
    "PathSensor", "PoseSensor", "PalletScanner", "PalletIdentifier", "ObstacleScanner",
    "ForkBumpers", "LiftSensor", "DepotMap",
    # actions (Table 3, plus alarm and the end of the run)
    "dijkstra_move_to", "dijkstra_move_to_excluding", "move_to", "rotate_to", "forward_slow",
    "stop_robot", "activate_scanner", "stop_scanner", "identify_pallet_type", "activate_bumpers",
    "lift_up", "lift_down", "lift_stop", "alarm", "report_and_halt",
    # plugging in
    "current_world", "set_world", "reset_world", "sensors", "bring_to_beliefs", "exit_status",
    "SVG_ENV", "REAL_TIME_ENV",
]

#: Environment variable: write the picture of the run to this file.
SVG_ENV = "PROFETA_SVG"
#: Environment variable: when "1", pace a virtual-clock run at wall-clock speed.
REAL_TIME_ENV = "PROFETA_REAL_TIME"

_world: World | None = None
#: Agent name -> its world, for the forklifts of a fleet in one process (programs/fleet).
_fleet_worlds: dict[str, World] = {}
#: The floor those forklifts share (programs/warehouse/floor.py), made with the first of them.
_fleet_floor: Floor | None = None


def current_world(engine: Any = None) -> World:
    """The world of this run, made from the selected scenario on first use.

    In a fleet (several agents of one process, whose engines carry an
    ``output_prefix``), each forklift has a world of its own (its robot,
    its log lines carry the agent's name), and they all share one
    :class:`~warehouse.floor.Floor`: the pallets, and sight of each other.
    """
    global _world, _fleet_floor
    prefix = getattr(engine, "output_prefix", "") if engine is not None else ""
    if prefix:
        world = _fleet_worlds.get(engine.name)
        if world is None:
            if _fleet_floor is None:
                _fleet_floor = Floor(make_pallets(load_scenario()))
            world = _fleet_worlds[engine.name] = _new_world(_fleet_floor)
            world.prefix = prefix
            world.robot_name = engine.name
        return world
    if _world is None:
        _world = _new_world()
    return _world


def _new_world(floor: Floor | None = None) -> World:
    return World(
        load_scenario(),
        real_time=os.environ.get(REAL_TIME_ENV, "") not in ("", "0"),
        svg_path=os.environ.get(SVG_ENV) or None,
        floor=floor,
    )


def set_world(world: World) -> World:
    """Make ``world`` the world of this run (tests, or a program with its own options)."""
    global _world
    _world = world
    return world


def reset_world() -> None:
    """Forget the current world (and a fleet's); the next use makes a fresh one."""
    global _world, _fleet_floor
    _world = None
    _fleet_worlds.clear()
    _fleet_floor = None


def exit_status() -> int:
    """0 when the run ended with every pallet at its depot and the robot parked, else 1."""
    w = _world
    if w is None or w.outcome is None:
        return 2
    return w.outcome.exit_status


# ---------------------------------------------------------------- beliefs


class pose(SingletonBelief):
    """pose(X, Y, Theta): where the robot is (m, m, degrees). Asserted by PoseSensor."""


class pallet(SingletonBelief):
    """pallet(X, Y): a pallet seen by the side scanner, X metres along the beam, Y ahead."""


class pallet_type(SingletonBelief):
    """pallet_type(P): the type read by the identifier from the pallet on the forks."""


class path_completed(Reactor):
    """path_completed(): the motion layer finished every queued command."""


class obstacle(Reactor):
    """obstacle(): the front scanner saw a person ahead while driving."""


class bump(Reactor):
    """bump(): the (activated) fork bumpers were pressed."""


class lift(Reactor):
    """lift(L): the lift, while moving, reached a new height L (whole cm)."""


class bring_to(Belief):
    """bring_to(T, D): pallets of type T belong to depot D."""


def bring_to_beliefs() -> list[bring_to]:
    """The scenario's ``bring_to`` map as beliefs, in file order."""
    return [bring_to(t, d) for t, d in current_world().scenario.bring_to]


# ---------------------------------------------------------------- sensors


class _WorldSensor(Sensor):
    """A sensor of the simulated warehouse: each poll first brings the world up to date."""

    def sense(self) -> Any:
        w = current_world(self.engine)
        w.sync(self.engine)
        if w.outcome is not None:
            return None
        return self.read(w)

    def read(self, world: World) -> Any:  # pragma: no cover - overridden
        return None


class PathSensor(_WorldSensor):
    """Asserts path_completed() when the robot reaches the end of its queued motion."""

    def read(self, world: World) -> Any:
        return path_completed() if world.take_path_completed() else None


class PoseSensor(_WorldSensor):
    """Asserts pose(X, Y, Theta) whenever the pose changed (a singleton: no event after the first)."""

    def __init__(self) -> None:
        self._last: tuple | None = None

    def read(self, world: World) -> Any:
        p = world.pose()
        if p == self._last:
            return None
        self._last = p
        return pose(*p)


class PalletScanner(_WorldSensor):
    """While active, asserts pallet(X, Y) for the pallet in the side beam; retracts it once gone.

    The retraction matters: ``pallet`` is a singleton, so a second sighting
    asserted over a stale first one would raise no event (R04).
    """

    def __init__(self) -> None:
        self._last: tuple[float, float] | None = None

    def read(self, world: World) -> Any:
        seen = world.scan()
        if seen is None:
            if self._last is None:
                return None
            old, self._last = self._last, None
            return -pallet(*old)
        station, x, y = seen
        if (x, y) == self._last:
            return None
        if self._last is None:
            world.log(f"scanner: pallet at {station}, pallet({format_args((x, y))})")
        self._last = (x, y)
        return pallet(x, y)


class PalletIdentifier(_WorldSensor):
    """After identify_pallet_type(), asserts pallet_type(P) for the pallet on the forks."""

    def read(self, world: World) -> Any:
        t = world.take_identification()
        return pallet_type(t) if t is not None else None


class ObstacleScanner(_WorldSensor):
    """Asserts obstacle() when a person is within range ahead of the driving robot."""

    def read(self, world: World) -> Any:
        return obstacle() if world.take_obstacle() else None


class ForkBumpers(_WorldSensor):
    """Once activated, asserts bump() when the forks' bumpers are pressed."""

    def read(self, world: World) -> Any:
        return bump() if world.take_bump() else None


class LiftSensor(_WorldSensor):
    """While the lift moves, asserts lift(L) at each new whole cm."""

    def read(self, world: World) -> Any:
        h = world.take_lift()
        return lift(h) if h is not None else None


class DepotMap(_WorldSensor):
    """Asserts the warehouse's bring_to(T, D) map once, at the first poll.

    The paper makes the type-to-depot association "dynamic ... established
    at run-time through suitable beliefs": here the warehouse system
    announces it, from the scenario, so .pfa and DSL programs get it alike.
    """

    def __init__(self) -> None:
        self._done = False

    def read(self, world: World) -> Any:
        if self._done:
            return None
        self._done = True
        return [bring_to(t, d) for t, d in world.scenario.bring_to]


def sensors() -> list[Sensor]:
    """Fresh instances of the Table 2 sensors, in the order a program adds them."""
    return [DepotMap(), PathSensor(), PoseSensor(), PalletScanner(), PalletIdentifier(), ObstacleScanner(), ForkBumpers(), LiftSensor()]


# ---------------------------------------------------------------- actions


class _WorldAction(Action):
    """An action on the simulated warehouse: syncs the world, logs itself, acts."""

    def execute(self) -> None:
        w = current_world(self.engine)
        w.sync(self.engine)
        if w.outcome is not None:
            return
        call = f"{self.name}({format_args(tuple(self))})"
        try:
            detail = self.act(w)
        except NoRoute as exc:
            w.log(f"{call}: no route: {exc}")
            raise  # the action fails: the engine reports it (R12)
        w.log(f"{call}: {detail}" if detail else call)

    def act(self, world: World) -> str | None:  # pragma: no cover - overridden
        """Do it; return a note for the log line, if any."""
        return None


def _route_note(route: Any, extra: str = "") -> str:
    return f"{extra}route {' > '.join(route.nodes)} ({fmt_num(route.length)} m)"


class dijkstra_move_to(_WorldAction):
    """dijkstra_move_to(T): drive to node T along the shortest route of the graph."""

    def act(self, world: World) -> str:
        return _route_note(world.drive_route(str(self[0])))


class dijkstra_move_to_excluding(_WorldAction):
    """dijkstra_move_to_excluding(T, X, Y): the same, avoiding the graph node nearest (X, Y)."""

    def act(self, world: World) -> str:
        near = (float(self[1]), float(self[2]))
        excluded = world.graph.nearest_node(near)
        return _route_note(world.drive_route(str(self[0]), near), f"avoiding {excluded}, ")


class move_to(_WorldAction):
    """move_to(T): rotate towards node T and go straight to it (no graph)."""

    def act(self, world: World) -> str:
        return f"straight, {fmt_num(world.drive_straight(str(self[0])))} m"


class rotate_to(_WorldAction):
    """rotate_to(A): turn in place to absolute heading A (degrees)."""

    def act(self, world: World) -> None:
        world.rotate_to(float(self[0]))


class forward_slow(_WorldAction):
    """forward_slow(D): go D metres straight on at slow speed (negative: backwards)."""

    def act(self, world: World) -> None:
        world.forward_slow(float(self[0]))


class stop_robot(_WorldAction):
    """stop_robot(): halt at once, dropping every queued motion."""

    def act(self, world: World) -> str:
        world.stop_robot()
        return f"stopped at {world._where()}"


class activate_scanner(_WorldAction):
    """activate_scanner(): turn the side pallet scanner on."""

    def act(self, world: World) -> None:
        world.activate_scanner()


class stop_scanner(_WorldAction):
    """stop_scanner(): turn the side pallet scanner off."""

    def act(self, world: World) -> None:
        world.stop_scanner()


class identify_pallet_type(_WorldAction):
    """identify_pallet_type(): read the tag of the pallet on the forks (PalletIdentifier reports)."""

    def act(self, world: World) -> None:
        world.identify_pallet_type()


class activate_bumpers(_WorldAction):
    """activate_bumpers(): turn the fork bumpers' sensor on."""

    def act(self, world: World) -> None:
        world.activate_bumpers()


class lift_up(_WorldAction):
    """lift_up(): start the lift going up."""

    def act(self, world: World) -> None:
        world.lift.up()


class lift_down(_WorldAction):
    """lift_down(): start the lift going down."""

    def act(self, world: World) -> None:
        world.lift.down()


class lift_stop(_WorldAction):
    """lift_stop(): stop the lift where it is."""

    def act(self, world: World) -> str:
        world.lift.stop()
        return f"lift at {world.lift.height_mm / 10:.1f} cm"


class alarm(_WorldAction):
    """alarm(): the program gave up; stop the robot, call for an operator and end the run."""

    def execute(self) -> None:
        w = current_world(self.engine)
        w.sync(self.engine)
        if w.outcome is not None:
            return
        w.stop_robot()
        w.lift.stop()
        stage = getattr(self.engine, "stage", None)
        reason = f"alarm raised in stage {stage}"
        if w.carried is not None and w.scenario.depot_for(w.carried.type) is None:
            reason += f": no depot for {w.carried.describe()}"
        elif stage == "pick" and w.carried is None:
            reason += ": the forks found no pallet"
        w.log(f"ALARM: {reason}")
        w.finish(failure=reason)


class report_and_halt(_WorldAction):
    """report_and_halt(): end the run; print the summary; the exit status tells if all went well."""

    def execute(self) -> None:
        w = current_world(self.engine)
        w.sync(self.engine)
        if w.outcome is not None:
            return
        w.log("report_and_halt()")
        w.finish()
