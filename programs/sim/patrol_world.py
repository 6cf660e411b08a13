"""The world of programs/sim/patrol.pfa: an ir-sim rover with a lidar, bound with profeta_lang.sim.

ir-sim steps a differential-drive rover (0.1 s a step) on the floor of
``patrol_world.yaml``; :class:`RoverEnv` puts it behind Gymnasium's
``reset(seed)``/``step(action)``. What the program sees (:func:`observe`): its
pose, ``arrived(W)`` at a waypoint, ``near_obstacle()`` while the lidar sees
something closer than 0.8 m, ``battery(L)``, ``charged()``. What it commands:
``go_to(W)`` (a steering policy run every step: towards ``W``, pushed away
from what the lidar sees), ``halt_motors()`` and ``charge()`` at the dock.
The battery is this module's: 3 % a metre driven, 20 % a second on the dock.
"""

from __future__ import annotations

import math
from pathlib import Path

from profeta_lang import Action, Reactor, SingletonBelief
from profeta_lang.sim import Sim, episode_over, need

__all__ = ["World", "go_to", "halt_motors", "charge", "say", "report",
           "arrived", "near_obstacle", "battery", "charged", "episode_over", "WAYPOINTS"]

irsim = need("irsim", "ir-sim")
import gymnasium  # noqa: E402 - after need(): the same extra, and its missing line is the one above

WORLD = str(Path(__file__).with_name("patrol_world.yaml"))
WAYPOINTS = {"dock": (1.0, 1.0), "a1": (7.5, 1.5), "c8": (3.5, 6.5), "b2": (8.0, 8.0)}
REACHED = 0.25  # metres from a waypoint that count as there
DRAIN, CHARGE_RATE = 3.0, 20.0  # % a metre, % a second on the dock


class RoverEnv(gymnasium.Env):
    """ir-sim's rover as a Gymnasium env: observation (pose, lidar ranges), action [v, w]."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, render: bool = False) -> None:
        self.render_mode = "rgb_array" if render else None
        self.sim = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if self.sim is not None:
            self.sim.end(0)
        self.sim = irsim.make(WORLD, display=False, headless=self.render_mode is None, seed=seed, log_level="ERROR")
        if self.render_mode is not None:
            self.sim._env_plot.fig.set_dpi(50)  # 500 x 400 pixels: a GIF of the run stays small
        return self._obs(), {}

    @property
    def dt(self) -> float:
        return self.sim.step_time

    def _obs(self):
        x, y, th = (float(v) for v in self.sim.get_robot_state().ravel()[:3])
        scan = self.sim.get_lidar_scan()
        return {"pose": (x, y, th), "ranges": [float(r) for r in scan["ranges"]],
                "angle_min": float(scan["angle_min"]), "step": float(scan["angle_increment"])}

    def step(self, action):
        self.sim.step(list(action))
        return self._obs(), 0.0, bool(self.sim.robot.collision_flag), False, {}

    def render(self):
        import numpy as np

        self.sim.render()
        canvas = self.sim._env_plot.fig.canvas
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def close(self):
        if self.sim is not None:
            self.sim.end(0)


class Rover:
    """What the binding keeps of one run besides ir-sim: the battery, the target, the charger."""

    def __init__(self) -> None:
        self.battery, self.target, self.charging, self.full = 45.0, None, False, False
        self.last = None
        self.driven = 0.0

    def update(self, reading) -> None:
        x, y, _ = reading.obs["pose"]
        if self.last is not None:
            d = math.hypot(x - self.last[0], y - self.last[1])
            self.driven += d
            self.battery = max(0.0, self.battery - d * DRAIN)
        self.last = (x, y)
        if self.charging:
            self.battery = min(100.0, self.battery + CHARGE_RATE * reading.world.dt)
            if self.battery >= 100.0:
                self.charging, self.full = False, True


def steer(target):
    """A policy run every step: drive towards ``target``, away from what the lidar sees (a potential field)."""

    def policy(reading):
        x, y, th = reading.obs["pose"]
        gx, gy = WAYPOINTS[target]
        dist = math.hypot(gx - x, gy - y)
        if dist < REACHED:
            return [0.0, 0.0]
        fx, fy = (gx - x) / dist, (gy - y) / dist
        angle = reading.obs["angle_min"]
        for r in reading.obs["ranges"]:
            if r < 1.2:  # a push away from each close return, stronger the closer
                push = (1.2 - r) / max(r, 0.05) * 0.6
                fx -= push * math.cos(th + angle)
                fy -= push * math.sin(th + angle)
            angle += reading.obs["step"]
        heading = math.atan2(fy, fx)
        turn = math.atan2(math.sin(heading - th), math.cos(heading - th))
        speed = min(1.0, dist) * max(0.0, math.cos(turn))
        return [round(speed, 6), round(max(-2.0, min(2.0, 2.5 * turn)), 6)]

    return policy


def _rover(world) -> Rover:
    """The run's rover (a world's, made with it: each run, on its own clock, has its own)."""
    if not hasattr(world, "rover"):
        world.rover = Rover()
    return world.rover


class arrived(Reactor):
    """``+arrived(W)``: the rover is at waypoint ``W``."""


class near_obstacle(SingletonBelief):
    """``near_obstacle(D)``: the closest lidar return, when under 0.8 m."""


class battery(SingletonBelief):
    """``battery(L)``: the battery's charge, whole per cent."""


class charged(Reactor):
    """``+charged()``: the battery is full."""


def observe(reading):
    """Pose and lidar to beliefs: arrival at the target, something close, the battery."""
    rover = _rover(reading.world)
    rover.update(reading)
    x, y, _ = reading.obs["pose"]
    out = [battery(int(rover.battery))]
    if rover.target is not None:
        gx, gy = WAYPOINTS[rover.target]
        if math.hypot(gx - x, gy - y) < REACHED:
            out.append(arrived(rover.target))
            rover.target = None
    closest = min(reading.obs["ranges"])
    if closest < 0.8:
        out.append(near_obstacle(round(closest, 1)))
    if rover.full:
        rover.full = False
        out.append(charged())
    return out


sim = Sim(lambda: RoverEnv(render=_rendering()), seed=7, noop=[0.0, 0.0], hold=True, max_steps=3000,
          frame=lambda env: env.render(), render_every=10)
World = sim.sensor("World", observe)


def _rendering() -> bool:
    from profeta_lang.sim.render import render_target

    return render_target() is not None


class go_to(sim.Command):
    """``go_to(W)``: steer towards waypoint ``W`` every step until told otherwise."""

    def command(self, w):
        _rover(sim.world_for(self.engine)).target = w
        return steer(w)


class halt_motors(sim.Command):
    """``halt_motors()``: stand still."""

    def command(self):
        _rover(sim.world_for(self.engine)).target = None
        return [0.0, 0.0]


class charge(Action):
    """``charge()``: start charging (on the dock: the program goes there first)."""

    def execute(self):
        _rover(sim.world_for(self.engine)).charging = True


class say(Action):
    """``say(Text)``: one line of the log, with the world's time."""

    def execute(self):
        print(f"[{self.engine.clock.now():7.1f}] {self[0]}")


class report(Action):
    """``report()``: the run's summary."""

    def execute(self):
        world = sim.world_for(self.engine)
        rover = _rover(world)
        print(f"---- patrol summary ----\nsteps: {world.steps}  time: {world.time:.1f} s  "
              f"driven: {rover.driven:.2f} m  battery: {int(rover.battery)} %")
