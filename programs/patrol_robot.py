"""The world of programs/patrol.pfa: a rover that visits waypoints, with a battery, a dock and a closed door.

Everything the ``.pfa`` program imports with ``from patrol_robot import *``:
beliefs, sensors, actions. Each engine gets a fresh :class:`Rover`
(:func:`rover_of`), brought up to the engine's clock before each sensor
reading and action, so on a virtual clock a run is the same every time.

The floor (metres): dock (0, 0), a1 (4, 0), c8 (8, 3), b2 (4, 6) behind a
door that stays closed (the rover does not move towards it). The rover
drives at 1 m/s using 2 % of its battery a metre, and charges 10 % a second
at the dock. Someone crosses its way from t=2 to t=3 s.
"""

from __future__ import annotations

import math
import sys
import weakref
from typing import Any

from profeta_lang import Action, AsyncAction, Belief, Reactor, Sensor, SingletonBelief

__all__ = [
    "Rover", "rover_of",
    "arrived", "charged", "obstacle", "battery", "visited", "unreachable",
    "Odometry", "Battery", "People",
    "go_to", "stop", "pause", "resume", "charge", "take_photo", "say", "report",
]

WAYPOINTS = {"dock": (0.0, 0.0), "a1": (4.0, 0.0), "c8": (8.0, 3.0), "b2": (4.0, 6.0)}
CLOSED = {"b2"}  # behind a door that does not open
SPEED = 1.0  # m/s
DRAIN = 2.0  # % of the battery per metre
CHARGE_RATE = 10.0  # % per second at the dock
CROSSING = (2.0, 3.0)  # someone in the way, seconds


class Rover:
    """The rover and its battery, moved on lazily to the engine's clock."""

    def __init__(self, battery: float = 45.0, out: Any = None) -> None:
        self.x, self.y = WAYPOINTS["dock"]
        self.battery = battery
        self.out = out
        self.t = 0.0
        self.target: str | None = None
        self.paused = False
        self.charging = False
        self.arrived: str | None = None  # not yet reported
        self.full = False  # charged, not yet reported
        self.seen_person = False
        self.driven = 0.0
        self.photos: list[str] = []

    def sync(self, now: float) -> None:
        """Integrate from the rover's time to ``now``."""
        dt, self.t = now - self.t, now
        if dt <= 0:
            return
        if self.target is not None and not self.paused and self.target not in CLOSED:
            gx, gy = WAYPOINTS[self.target]
            left = math.hypot(gx - self.x, gy - self.y)
            step = min(left, dt * SPEED)
            if left > 0:
                self.x += (gx - self.x) * step / left
                self.y += (gy - self.y) * step / left
            self.driven += step
            self.battery = max(0.0, self.battery - step * DRAIN)
            if step >= left - 1e-9:
                self.x, self.y = gx, gy
                self.arrived, self.target = self.target, None
        if self.charging:
            self.battery = min(100.0, self.battery + dt * CHARGE_RATE)
            if self.battery >= 100.0:
                self.charging, self.full = False, True

    def log(self, message: str) -> None:
        """One line of the run's log, with the time: ``[   6.000] ...``."""
        (self.out if self.out is not None else sys.stdout).write(f"[{self.t:8.3f}] {message}\n")


_rovers: "weakref.WeakKeyDictionary[Any, Rover]" = weakref.WeakKeyDictionary()


def rover_of(engine: Any) -> Rover:
    """The rover of ``engine`` (made on first use, brought up to its clock)."""
    rover = _rovers.get(engine)
    if rover is None:
        rover = _rovers[engine] = Rover()
    rover.sync(engine.clock.now())
    return rover


# ---------------------------------------------------------------- beliefs


class arrived(Reactor):
    """arrived(W): the rover has reached waypoint W."""


class charged(Reactor):
    """charged(): the battery is full again."""


class obstacle(Reactor):
    """obstacle(): someone is in the rover's way."""


class battery(SingletonBelief):
    """battery(L): the battery's level, in whole per cent."""


class visited(Belief):
    """visited(W): the rover took its photo at W."""


class unreachable(Belief):
    """unreachable(W): the rover gave up on W."""


# ---------------------------------------------------------------- sensors


class Odometry(Sensor):
    """Says when the rover reaches its target: ``+arrived(W)``."""

    def sense(self) -> Any:
        rover = rover_of(self.engine)
        if rover.arrived is None:
            return None
        where, rover.arrived = rover.arrived, None
        return arrived(where)


class Battery(Sensor):
    """The battery's level when it changes (``battery(L)``), and ``charged()`` once it is full."""

    def __init__(self) -> None:
        self.last: int | None = None

    def sense(self) -> Any:
        rover = rover_of(self.engine)
        out = []
        level = int(rover.battery)
        if level != self.last:
            self.last = level
            out.append(battery(level))
        if rover.full:
            rover.full = False
            out.append(charged())
        return out or None


class People(Sensor):
    """Someone crossing the rover's way, once: ``obstacle()``."""

    def sense(self) -> Any:
        rover = rover_of(self.engine)
        if not rover.seen_person and rover.target is not None and CROSSING[0] <= rover.t < CROSSING[1]:
            rover.seen_person = True
            return obstacle()
        return None


# ---------------------------------------------------------------- actions


class go_to(Action):
    """go_to(W): drive towards waypoint W (returns at once; the Odometry says when it is there)."""

    def execute(self) -> None:
        rover = rover_of(self.engine)
        rover.target, rover.paused, rover.charging = self[0], False, False
        rover.log(f"driving to {self[0]}")


class stop(Action):
    """stop(): stop where the rover is; it forgets its target."""

    def execute(self) -> None:
        rover = rover_of(self.engine)
        rover.target = None
        rover.log(f"stopped at ({rover.x:.1f}, {rover.y:.1f})")


class resume(Action):
    """resume(): after a pause, drive on towards the target."""

    def execute(self) -> None:
        rover = rover_of(self.engine)
        rover.paused = False
        rover.log("driving on")


class pause(Action):
    """pause(): stand still, keeping the target."""

    def execute(self) -> None:
        rover_of(self.engine).paused = True


class charge(Action):
    """charge(): start charging (at the dock)."""

    def execute(self) -> None:
        rover = rover_of(self.engine)
        rover.charging = True
        rover.log(f"charging from {rover.battery:.0f} %")


class take_photo(AsyncAction):
    """take_photo(W): take the waypoint's photo, a long action (on a virtual clock it takes no time)."""

    def execute(self) -> None:
        rover = rover_of(self.engine)
        rover.photos.append(self[0])
        rover.log(f"photo of {self[0]} taken")


class say(Action):
    """say(...): one line of the log, with the time (the arguments joined by spaces)."""

    def execute(self) -> None:
        rover_of(self.engine).log(" ".join(str(a) for a in self))


class report(Action):
    """report(): what the patrol did."""

    def execute(self) -> None:
        rover = rover_of(self.engine)
        kb = self.engine.kb
        seen = [args[0] for args in kb.candidates("visited", 1)]
        missed = [args[0] for args in kb.candidates("unreachable", 1)]
        rover.log(f"patrol done: photographed {', '.join(seen) or 'nothing'}, could not reach {', '.join(missed) or 'nothing'}; "
                  f"{rover.driven:.1f} m driven, battery {rover.battery:.0f} %")

