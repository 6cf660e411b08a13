"""A program's binding to a simulated world: :class:`Sim`, its sensors and its commands.

A binding module (the Python a ``.pfa`` file imports) makes one :class:`Sim`
naming how to make the environment, its seed and step time; then a sensor
class whose mapping turns what the world shows into beliefs, and one action
class per command. Every engine on one clock shares one :class:`World` of the
Sim (a fleet in one process drives one warehouse); a new run, on a new clock,
gets a new world, reset with the same seed.
"""

from __future__ import annotations

import weakref
from typing import Any, Callable, Iterable

from ..core.entities import Action, Attitude, Reactor, Sensor, SingletonBelief
from .render import render_target
from .world import Reading, World

__all__ = ["Sim", "episode_over"]


class episode_over(Reactor):
    """``+episode_over(Why)``: the environment ended its episode, ``"terminated"`` or ``"truncated"``."""


class Sim:
    """How to make an environment and step it from a program (R39).

    Args:
        make: makes the environment (called once per run, its prints dropped).
        seed: passed to ``reset(seed=...)``: the same seed gives the same run.
        dt: the world's step time in seconds (default: the environment's ``dt``).
        noop: the command of an agent that gave none since the last step
            (a value, or a function of the agent's name).
        hold: keep an agent's last command for the following steps (a
            velocity) instead of going back to ``noop`` (a discrete move).
        agent_of: the environment's agent an engine drives, from the engine's
            name (a dict or a function; default: the name itself in a
            multi-agent world, None in a single-agent one); None for an
            engine that drives none (a dispatcher).
        max_steps: end the episode (truncated) after this many steps.
        frame: a picture of the world, ``frame(env) -> RGB array`` (default:
            ``env.render()``), kept every ``render_every`` steps for ``--render``.
    """

    def __init__(self, make: Callable[[], Any], *, seed: int | None = 0, dt: float | None = None, noop: Any = None,
                 hold: bool = False, agent_of: Any = None, max_steps: int | None = None,
                 frame: Callable[[Any], Any] | None = None, render_every: int = 1) -> None:
        self.make, self.seed, self.dt, self.noop, self.hold = make, seed, dt, noop, hold
        self.agent_of, self.max_steps, self.frame, self.render_every = agent_of, max_steps, frame, max(1, int(render_every))
        self._worlds: Any = weakref.WeakKeyDictionary()
        self._strong: dict[int, tuple[Any, World]] = {}  # clocks that take no weak reference (RealClock)
        sim = self

        class Command(Action):
            """An action that gives its agent's command for the next step: override :meth:`command`."""

            def command(self, *args: Any) -> Any:
                """The environment's action for this call's arguments."""
                raise NotImplementedError(f"command {type(self).__name__} does not define command()")

            def execute(self) -> None:
                engine = self.engine
                world = sim.world_for(engine)
                world.command(sim.agent_for(engine, world), self.command(*self.args))

        self.Command = Command

    def noop_for(self, agent: Any) -> Any:
        """The command of ``agent`` when it gave none."""
        return self.noop(agent) if callable(self.noop) else self.noop

    def agent_for(self, engine: Any, world: World) -> Any:
        """The environment's agent ``engine`` drives (None: none, or the one agent of a single-agent world)."""
        if not world.parallel:
            return None
        name = engine.name
        if self.agent_of is None:
            return name if name in world.env.possible_agents else None
        return self.agent_of.get(name) if isinstance(self.agent_of, dict) else self.agent_of(name)

    def world_for(self, engine: Any) -> World:
        """The world of ``engine``'s clock, made (and reset) by the first engine that asks."""
        clock = engine.clock
        try:
            world = self._worlds.get(clock)
        except TypeError:
            entry = self._strong.get(id(clock))
            world = entry[1] if entry is not None else None
        if world is None:
            world = World(self, clock)
            world.render_to = render_target()
            if world.render_to is not None:
                world.capture()  # the first picture: the world as reset
            try:
                self._worlds[clock] = world
            except TypeError:
                self._strong[id(clock)] = (clock, world)
        return world

    def release(self, world: World) -> None:
        """An engine that used ``world`` stopped; the last one closes it."""
        world.users -= 1
        if world.users > 0:
            return
        self._worlds.pop(world.clock, None) if _weak(world.clock) else self._strong.pop(id(world.clock), None)
        world.close()

    def sensor(self, name: str, observe: Callable[[Reading], Iterable[Any] | Any]) -> type[Sensor]:
        """A sensor class named ``name`` (``sensor Name()`` in the program) reading the world through ``observe``.

        Each poll steps the world up to the engine's clock; after a step (and
        at the first poll, after ``reset``) ``observe(reading)`` gives the
        beliefs that hold now. The sensor asserts what is new, retracts the
        beliefs of the last reading that are gone, replaces singletons, and
        raises reactors as given; when the episode ends, ``+episode_over(Why)``.
        """
        sim = self

        def stop(self: Any) -> None:
            if self._world is not None:  # the world is made at the first poll, on the engine's thread
                world, self._world = self._world, None
                sim.release(world)

        def sense(self: Any) -> Any:
            world = self._world
            if world is None:
                world = self._world = sim.world_for(self.engine)
                world.users += 1
            world.sync()
            if world.steps == self._seen and (world.over is None or self._told):
                return None
            self._seen = world.steps
            changes = _changes(self._held, observe(world.reading(sim.agent_for(self.engine, world))))
            if world.over is not None and not self._told:
                self._told = True
                changes.append(episode_over(world.over))
            return changes or None

        def init(self: Any) -> None:
            self._seen, self._told, self._held, self._world = -1, False, {}, None

        doc = f"The sensor of a simulated world: {getattr(observe, '__doc__', None) or observe.__name__}"
        return type(name, (Sensor,), {"__init__": init, "stop": stop, "sense": sense, "__doc__": doc,
                                      "__module__": getattr(observe, "__module__", __name__)})


def _weak(clock: Any) -> bool:
    try:
        weakref.ref(clock)
    except TypeError:
        return False
    return True


def _changes(held: dict, beliefs: Any) -> list:
    """What to apply for a reading ``beliefs``, given the beliefs ``held`` from the last one (updated in place)."""
    if beliefs is None:
        beliefs = ()
    elif isinstance(beliefs, Attitude):
        beliefs = (beliefs,)
    out: list = []
    now: dict = {}
    for b in beliefs:
        if isinstance(b, Reactor):
            out.append(b)
            continue
        key = b.name if isinstance(b, SingletonBelief) else (b.name, b.args)
        now[key] = b
        if held.get(key) != b or key not in held:
            out.append(b)
    for key, b in held.items():
        if key not in now:  # what the last reading held and this one does not: no longer true
            out.append(-b)
    held.clear()
    held.update(now)
    return out
