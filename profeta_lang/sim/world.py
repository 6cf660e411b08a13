"""One simulated world shared by the engines of one clock: stepping it, its rewards, its end.

A :class:`World` wraps one environment made by a :class:`~profeta_lang.sim.Sim`:
a single-agent Gymnasium ``Env`` (``reset(seed=)`` gives ``(obs, info)``,
``step(action)`` gives ``(obs, reward, terminated, truncated, info)``) or a
PettingZoo ``ParallelEnv`` (the same with a dict keyed by agent). The world
keeps the commands the program's actions gave since the last step and
applies them all in the next ``step()``; it steps when the engine's clock
reaches the next multiple of the world's step time, so that the world's time
and the engine's are one (R39). Times are counted in the virtual clock's whole
ticks: a thousand steps of 0.1 s end at exactly 100.0 s, never 99.9999.
"""

from __future__ import annotations

from typing import Any

from ..core.clock import TICKS_PER_SECOND
from .quiet import quiet

__all__ = ["Reading", "World"]


class Reading:
    """What a sensor's mapping sees of the world after a step (or after ``reset``).

    ``obs``, ``info`` and ``reward`` are the agent's own in a multi-agent
    world (``agent`` names it; None for an engine that drives no agent of the
    environment, such as a dispatcher, which sees ``obs`` and ``info`` as the
    whole dicts). ``total`` is the agent's reward so far, ``steps`` the steps
    taken, ``time`` the world's time in seconds, ``env`` the environment
    itself (its ``unwrapped`` state is there to read, never to change).
    """

    __slots__ = ("obs", "info", "reward", "total", "steps", "time", "agent", "env", "world")

    def __init__(self, world: "World", agent: Any) -> None:
        self.world, self.agent, self.env = world, agent, world.env
        self.steps, self.time = world.steps, world.time
        if world.parallel and agent is not None:
            self.obs = world.obs.get(agent)
            self.info = world.info.get(agent, {})
        else:
            self.obs, self.info = world.obs, world.info
        self.reward = world.last_reward.get(agent, 0.0) if agent is not None or not world.parallel else 0.0
        self.total = world.total_reward.get(agent, 0.0) if agent is not None or not world.parallel else sum(world.total_reward.values())


class World:
    """An environment stepped on an engine clock (made by :meth:`Sim.world_for`, not directly)."""

    def __init__(self, sim: Any, clock: Any) -> None:
        self.sim = sim
        self.clock = clock
        with quiet():
            env = sim.make()
        self.env = env
        self.parallel = hasattr(env, "possible_agents")  # PettingZoo's parallel API
        with quiet():
            obs, info = env.reset(seed=sim.seed)
        self.obs, self.info = obs, info if info is not None else {}
        dt = sim.dt if sim.dt is not None else getattr(getattr(env, "unwrapped", env), "dt", None)  # after reset: made there
        if dt is None or not dt > 0:
            raise ValueError(f"the world's step time is unknown: give Sim(dt=...) (the environment {type(env).__name__} has no dt)")
        self.dt = float(dt)
        self.dt_ticks = round(self.dt * TICKS_PER_SECOND)
        self.steps = 0
        self.start_ticks = round(clock.now() * TICKS_PER_SECOND)  # a world made late starts at its engine's now
        self.commands: dict[Any, Any] = {}
        self.last_reward: dict[Any, float] = {}
        self.total_reward: dict[Any, float] = {}
        self.over: str | None = None  # "terminated" or "truncated" once the episode ended
        self.users = 0
        self.frames: list[Any] = []
        self.render_to: str | None = None

    @property
    def time(self) -> float:
        """The world's time: its steps times its step time, on the clock's grid."""
        return (self.start_ticks + self.steps * self.dt_ticks) / TICKS_PER_SECOND

    def command(self, agent: Any, value: Any) -> None:
        """Keep ``value`` as ``agent``'s command for the next step (a later one in the same step replaces it).

        A callable ``value`` is a policy: at every step it is called with the
        agent's :class:`Reading` and gives the environment's action.
        """
        self.commands[agent] = value

    def sync(self) -> int:
        """Step the world up to the clock's time; the number of steps taken.

        On a virtual clock the world takes every step whose time has come
        (its steps land on the clock's grid); on a real clock at most one a
        call, so that a slow simulator falls behind instead of racing.
        """
        if self.over is not None:
            return 0
        now = round(self.clock.now() * TICKS_PER_SECOND)
        taken = 0
        while self.over is None and now >= self.start_ticks + (self.steps + 1) * self.dt_ticks:
            self._step()
            taken += 1
            if not self.clock.virtual:
                self.start_ticks = now - self.steps * self.dt_ticks
                break
        return taken

    def _action(self) -> Any:
        if self.parallel:
            return {a: self._command_of(a) for a in self.env.agents}
        return self._command_of(None)

    def _command_of(self, agent: Any) -> Any:
        """An agent's action for the next step: its command, a policy's answer, or the no-op."""
        command = self.commands[agent] if agent in self.commands else self.sim.noop_for(agent)
        if callable(command):  # a policy: low-level control at the world's rate, until replaced
            return command(Reading(self, agent))
        return command

    def _step(self) -> None:
        action = self._action()
        if not self.sim.hold:
            self.commands = {}
        with quiet():
            obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        self.obs, self.info = obs, info if info is not None else {}
        if self.parallel:
            self.last_reward = {a: float(r) for a, r in reward.items()}
            ended = not self.env.agents or all(terminated.get(a) or truncated.get(a) for a in reward)
            terminated = any(terminated.values())
        else:
            self.last_reward = {None: float(reward)}
            ended = bool(terminated or truncated)
        for agent, r in self.last_reward.items():
            self.total_reward[agent] = self.total_reward.get(agent, 0.0) + r
        if ended:
            self.over = "terminated" if terminated else "truncated"
        elif self.sim.max_steps is not None and self.steps >= self.sim.max_steps:
            self.over = "truncated"
        if self.render_to is not None and self.steps % self.sim.render_every == 0:
            self.capture()

    def capture(self) -> None:
        """Keep a picture of the world now (for ``--render``)."""
        with quiet():
            frame = self.sim.frame(self.env) if self.sim.frame is not None else self.env.render()
        if frame is not None:
            self.frames.append(frame)

    def reading(self, agent: Any) -> Reading:
        """What ``agent`` sees now."""
        return Reading(self, agent)

    def close(self) -> None:
        """Write the pictures asked for, and close the environment."""
        if self.render_to is not None and self.frames:
            from .render import write_frames

            write_frames(self.frames, self.render_to, self.dt * self.sim.render_every)
        close = getattr(self.env, "close", None)
        if close is not None:
            with quiet():
                close()
