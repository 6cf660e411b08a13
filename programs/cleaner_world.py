"""The world of programs/cleaner.pfa: a flat with rooms on one corridor, a robot vacuum, its battery and dock.

Everything a ``.pfa`` program needs to ``from cleaner_world import *``:
beliefs, sensors, actions. Each engine gets a fresh :class:`World`
(:func:`world_of`), made on first use, so every run starts from the same
flat. Time is the engine's clock: sensors and actions first bring the world
up to ``engine.clock.now()`` (:meth:`World.sync`), so on a virtual clock a
run is deterministic and its log the same every time.

The flat (metres along the corridor): dock 0, hall 4, kitchen 10,
bedroom 16, office 22. The robot drives at 1 m/s using 1 % of battery a
second, vacuums a room in 5 s using 2 % a second, charges 10 % a second at
the dock. The office door is closed (``drive_to("office")`` raises).
Someone stands in the corridor from t=11 to t=13 s.
"""

from __future__ import annotations

import sys
import weakref
from typing import Any

from profeta_lang import Action, Belief, Reactor, Sensor, SingletonBelief

__all__ = [
    "World", "world_of",
    "dirty", "battery", "arrived", "room_done", "obstacle", "battery_low", "battery_full",
    "DirtMap", "MotionSensor", "BrushSensor", "BatteryMonitor", "ObstacleScanner",
    "drive_to", "stop", "resume", "vacuum", "charge", "report_and_halt",
]

ROOMS = {"dock": 0.0, "hall": 4.0, "kitchen": 10.0, "bedroom": 16.0, "office": 22.0}
SPEED = 1.0  # m/s
DRIVE_DRAIN = 1.0  # % per second while driving
VACUUM_DRAIN = 2.0  # % per second while vacuuming
VACUUM_TIME = 5.0  # seconds per room
CHARGE_RATE = 10.0  # % per second at the dock
LOW = 25.0  # battery_low() below this


class World:
    """The flat, the robot and its battery, moved on lazily to the engine's clock."""

    def __init__(self, *, dirty: tuple = ("hall", "kitchen", "bedroom", "office"), locked: tuple = ("office",),
                 battery: float = 60.0, people: tuple = ((11.0, 13.0),), out: Any = None):
        self.dirty = list(dirty)
        self.locked = set(locked)
        self.battery = float(battery)
        self.people = list(people)
        self.out = out
        self.t = 0.0
        self.x = ROOMS["dock"]
        self.target: str | None = None  # driving to
        self.paused = False
        self.vacuuming: str | None = None
        self.vacuum_left = 0.0
        self.charging = False
        self.arrived: str | None = None  # not yet reported
        self.done: str | None = None  # not yet reported
        self.cleaned: list[str] = []
        self.driven = 0.0
        self.engine: Any = None

    # ------------------------------------------------------------ time

    def sync(self, engine: Any) -> None:
        """Integrate from the world's time to the engine clock's ``now()``."""
        self.engine = engine
        now = engine.clock.now()
        dt, self.t = now - self.t, now
        if dt <= 0:
            return
        if self.target is not None and not self.paused:
            goal = ROOMS[self.target]
            reach = abs(goal - self.x) / SPEED
            moved = min(dt, reach, self.battery / DRIVE_DRAIN)
            self.x += (1 if goal > self.x else -1) * moved * SPEED
            self.driven += moved * SPEED
            self._drain(moved * DRIVE_DRAIN)
            if moved >= reach:
                self.x = goal
                self.arrived, self.target = self.target, None
                self.log(f"arrived at {self.arrived}")
        elif self.vacuuming is not None:
            worked = min(dt, self.vacuum_left)
            self.vacuum_left -= worked
            self._drain(worked * VACUUM_DRAIN)
            if self.vacuum_left <= 1e-9:
                room, self.vacuuming = self.vacuuming, None
                if room in self.dirty:
                    self.dirty.remove(room)
                self.cleaned.append(room)
                self.done = room
                self.log(f"{room} is clean")
        elif self.charging:
            self.battery = min(100.0, self.battery + dt * CHARGE_RATE)

    def _drain(self, amount: float) -> None:
        self.battery = max(0.0, self.battery - amount)
        if self.battery <= 0.0 and self.engine is not None and not self.engine.halted:
            self.log("battery empty: the robot stops where it is")
            self.target, self.vacuuming = None, None
            self.engine.halt(2)

    def person_ahead(self) -> bool:
        """Someone is in the corridor while the robot drives."""
        return self.target is not None and not self.paused and any(a <= self.t < b for a, b in self.people)

    def log(self, message: str) -> None:
        """One line of the run's log, with the time: ``[  12.500] ...``."""
        stream = self.out if self.out is not None else sys.stdout
        stream.write(f"[{self.t:8.3f}] {message}\n")

    def where(self) -> str:
        """The room the robot is in, or its position in metres."""
        return next((r for r, x in ROOMS.items() if abs(x - self.x) < 1e-6), f"{self.x:.1f} m")


_worlds: "weakref.WeakKeyDictionary[Any, World]" = weakref.WeakKeyDictionary()


def world_of(engine: Any) -> World:
    """The world of ``engine`` (made on first use, brought up to its clock)."""
    world = _worlds.get(engine)
    if world is None:
        world = _worlds[engine] = World()
    world.sync(engine)
    return world


# ---------------------------------------------------------------- beliefs


class dirty(Belief):
    """dirty(R): room R needs cleaning (from DirtMap)."""


class battery(SingletonBelief):
    """battery(L): the charge in whole percent."""


class arrived(Reactor):
    """arrived(R): the robot reached R."""


class room_done(Reactor):
    """room_done(R): R has been vacuumed."""


class obstacle(Reactor):
    """obstacle(): someone in the way while driving."""


class battery_low(Reactor):
    """battery_low(): the charge fell below 25 % (once per discharge)."""


class battery_full(Reactor):
    """battery_full(): charging reached 100 %."""


# ---------------------------------------------------------------- sensors


class DirtMap(Sensor):
    """The rooms to clean, as dirty(R) beliefs, once at the first poll."""

    def __init__(self) -> None:
        self.told = False

    def sense(self) -> Any:
        if self.told:
            return None
        self.told = True
        return [dirty(room) for room in world_of(self.engine).dirty]


class _Noted(Sensor):
    """Reports once, as ``reading(room)``, the room the world noted in its attribute ``noted``."""

    noted = ""
    reading: type = Belief

    def sense(self) -> Any:
        world = world_of(self.engine)
        room = getattr(world, self.noted)
        if room is None:
            return None
        setattr(world, self.noted, None)
        return self.reading(room)


class MotionSensor(_Noted):
    """arrived(R) when a drive ends."""

    noted, reading = "arrived", arrived


class BrushSensor(_Noted):
    """room_done(R) when vacuuming R ends."""

    noted, reading = "done", room_done


class BatteryMonitor(Sensor):
    """battery(L) when the whole percent changes; battery_low() and battery_full() when crossed."""

    def __init__(self) -> None:
        self.level: int | None = None
        self.armed = True

    def sense(self) -> Any:
        world = world_of(self.engine)
        level = int(world.battery)
        out: list = []
        if level != self.level:
            self.level = level
            out.append(battery(level))
        if self.armed and world.battery < LOW:
            self.armed = False
            out.append(battery_low())
        elif world.charging and world.battery >= 100.0:
            world.charging = False
            self.armed = True
            world.log("charged")
            out.append(battery_full())
        return out or None


class ObstacleScanner(Sensor):
    """obstacle() while someone is ahead of the driving robot."""

    def sense(self) -> Any:
        return obstacle() if world_of(self.engine).person_ahead() else None


# ---------------------------------------------------------------- actions


class drive_to(Action):
    """drive_to(R): start driving to room R (returns at once; arrived(R) follows)."""

    def execute(self) -> None:
        world = world_of(self.engine)
        room = self[0]
        if room not in ROOMS:
            raise ValueError(f"there is no room {room!r} (rooms: {', '.join(ROOMS)})")
        if room in world.locked:
            raise RuntimeError(f"the {room} door is closed")
        world.charging = False
        world.vacuuming = None
        world.target, world.paused = room, False
        world.log(f"drive_to {room}: {abs(ROOMS[room] - world.x):.1f} m (battery {world.battery:.0f}%)")


class stop(Action):
    """stop(): hold still (driving pauses, vacuuming ends unfinished)."""

    def execute(self) -> None:
        world = world_of(self.engine)
        world.paused = world.target is not None
        if world.vacuuming is not None:
            world.log(f"vacuuming {world.vacuuming} stopped")
            world.vacuuming = None
        world.log(f"stop at {world.where()}")


class resume(Action):
    """resume(): go on driving after stop()."""

    def execute(self) -> None:
        world = world_of(self.engine)
        if world.target is not None and world.paused:
            world.paused = False
            world.log(f"resume to {world.target}")


class vacuum(Action):
    """vacuum(R): start vacuuming room R, where the robot must be (room_done(R) follows)."""

    def execute(self) -> None:
        world = world_of(self.engine)
        room = self[0]
        if world.where() != room:
            raise RuntimeError(f"the robot is at {world.where()}, not in the {room}")
        world.vacuuming, world.vacuum_left = room, VACUUM_TIME
        world.log(f"vacuum {room}")


class charge(Action):
    """charge(): start charging (at the dock); battery_full() follows."""

    def execute(self) -> None:
        world = world_of(self.engine)
        if world.where() != "dock":
            raise RuntimeError(f"the dock is not here ({world.where()})")
        world.charging = True
        world.log(f"charging from {world.battery:.0f}%")


class report_and_halt(Action):
    """report_and_halt(): print the summary and end the run (status 0: every reachable room clean)."""

    def execute(self) -> None:
        world = world_of(self.engine)
        left = [r for r in world.dirty if r not in world.locked]
        world.log("done")
        world.out_line(f"cleaned: {', '.join(world.cleaned) or 'nothing'}")
        world.out_line(f"still dirty: {', '.join(world.dirty) or 'nothing'}")
        world.out_line(f"driven: {world.driven:.1f} m, battery {world.battery:.0f}%, time {world.t:.3f} s")
        self.engine.halt(1 if left else 0)


def _out_line(self: World, text: str) -> None:
    (self.out if self.out is not None else sys.stdout).write(text + "\n")


World.out_line = _out_line  # type: ignore[attr-defined]
