"""A world for tests/test_sim.py with no simulator installed: a cart on a line, Gymnasium's shape.

``LineEnv`` has Gymnasium's ``reset(seed=)``/``step(action)`` without
importing Gymnasium; it prints at import, at reset and at every step, from
Python and straight to file descriptors 1 and 2 (as C code does), so that a
test sees that none of it reaches the program's output. Its readings carry
noise from its seed. ``pair`` is a PettingZoo-shaped world of two agents.
"""

from __future__ import annotations

import os
import random

from profeta_lang import Action, Reactor, SingletonBelief
from profeta_lang.sim import Sim, episode_over, need

__all__ = ["Line", "move", "report", "seen", "mark", "episode_over", "Pair", "push", "pair_report", "LOG"]

need("noisy_sim")  # a simulator that prints when imported: need() drops it
LOG: list = []  # (step, action) the environments were given, for the tests


class LineEnv:
    """A cart at x: each step adds the action (-1, 0, 1) times 0.5 m; the episode ends at x >= 5."""

    def __init__(self) -> None:
        print("LineEnv: made")
        os.write(1, b"LineEnv: made (fd 1)\n")

    def reset(self, seed=None, options=None):
        self.rng = random.Random(seed)
        self.x, self.steps = 0.0, 0
        os.write(2, b"LineEnv: reset (fd 2)\n")
        return self._obs(), {}

    def _obs(self):
        return {"x": self.x, "seen": round(self.x + self.rng.gauss(0, 0.01), 3)}

    def step(self, action):
        print(f"LineEnv: step {self.steps} {action}")
        os.write(1, b"LineEnv: step (fd 1)\n")
        self.steps += 1
        LOG.append((self.steps, action))
        self.x += 0.5 * action
        return self._obs(), float(action), self.x >= 5, False, {}

    def render(self):
        import numpy as np

        img = np.zeros((8, 24, 3), dtype=np.uint8)
        img[:, min(23, int(self.x * 4))] = 255
        return img


class seen(SingletonBelief):
    """``seen(X)``: where the cart looks to be (with the noise of the seed)."""


class mark(Reactor):
    """``+mark(N)``: the cart passed the whole metre ``N``."""


def observe(reading):
    """The cart's reading, and a mark at each whole metre."""
    out = [seen(reading.obs["seen"])]
    if reading.obs["x"] == int(reading.obs["x"]) and reading.obs["x"] > 0:
        out.append(mark(int(reading.obs["x"])))
    return out


sim = Sim(LineEnv, seed=1, dt=0.25, noop=0, hold=True)
Line = sim.sensor("Line", observe)


class move(sim.Command):
    """``move(D)``: the next step's action."""

    def command(self, d):
        return d


class report(Action):
    """``report()``: the world's steps, time, reward, and the engine's time, exactly."""

    def execute(self):
        world = sim.world_for(self.engine)
        print(f"steps {world.steps} world {world.time!r} clock {self.engine.clock.now()!r} "
              f"reward {world.total_reward[None]!r}")


class PairEnv:
    """Two agents, ``a`` and ``b``, PettingZoo's parallel shape: each counts its pushes; over after 4 steps."""

    possible_agents = ["a", "b"]

    def reset(self, seed=None, options=None):
        self.agents = list(self.possible_agents)
        self.n = {"a": 0, "b": 0}
        self.steps = 0
        return dict(self.n), {a: {} for a in self.agents}

    def step(self, actions):
        print("PairEnv: step")
        self.steps += 1
        LOG.append((self.steps, dict(actions)))
        for agent, push in actions.items():
            self.n[agent] += push
        over = self.steps >= 4
        if over:
            self.agents = []
        names = self.possible_agents
        return (dict(self.n), {a: float(actions[a]) for a in names}, {a: over for a in names},
                {a: False for a in names}, {a: {} for a in names})


class pushes(SingletonBelief):
    """``pushes(N)``: this agent's pushes so far."""


pair_sim = Sim(PairEnv, seed=0, dt=0.5, noop=0)
Pair = pair_sim.sensor("Pair", lambda r: [pushes(r.obs)] if r.agent is not None else [])


class push(pair_sim.Command):
    """``push()``: this agent pushes in the next step."""

    def command(self):
        return 1


class pair_report(Action):
    """``pair_report()``: the actions each step was given, and the rewards."""

    def execute(self):
        world = pair_sim.world_for(self.engine)
        print(f"{self.engine.name}: steps {world.steps} time {world.time!r} rewards {sorted(world.total_reward.items())}")
        print(f"{self.engine.name}: actions {[a for _, a in LOG]}")
