"""W15: what profeta_lang.sim costs over stepping the environment directly with the same actions.

The issue that asked for the adapter named this bench W14; W14 is the fleet
through a router, so this one is W15. Two worlds, each run twice:

* **through the adapter**: the showcase program itself (``programs/sim/patrol.pfa``
  on ir-sim; the rware fleet, two robots and a dispatcher in one System),
  its engine(s) on the virtual clock, every action the environment was given
  kept;
* **directly**: a fresh environment reset with the same seed and stepped with
  those actions in a plain loop, nothing else.

The overhead is (adapter - direct - control) / direct, fastest of ``runs``
each (target at most 20 %): the engines' cycles, the plans, the mapping of
observations to beliefs, the silencing of the simulator's output count as the
adapter's; the program's own controllers (the policies ``go_to``, ``pick``...
give, run every step: a potential field for the rover, a breadth-first route
for each rware robot) are timed apart, as ``control``, and said beside it:
stepping directly with the actions they computed does not compute them.
Needs the ``sim`` extra. Run it on its own::

    python -m bench.workloads.w15_sim [--runs N]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "programs" / "sim"


class _Kept:
    """An environment that keeps the actions it is given."""

    def __init__(self, env: Any, actions: list) -> None:
        self._env, self._actions = env, actions
        self.possible_agents = getattr(env, "possible_agents", None)
        if self.possible_agents is None:
            del self.possible_agents

    def __getattr__(self, name: str) -> Any:
        return getattr(self._env, name)

    def step(self, action: Any) -> Any:
        self._actions.append(dict(action) if isinstance(action, dict) else list(action))
        return self._env.step(action)


def _through_adapter(module: Any, programs: list[tuple[str, str]]) -> tuple[float, float, list]:
    """Run ``programs`` (name, path) as one system on one virtual clock; (seconds, control seconds, actions)."""
    from profeta_lang.agents.system import System
    from profeta_lang.launch.build import build_engine
    from profeta_lang.pfa import load_program
    from profeta_lang.sim.world import Reading, World

    actions: list = []
    control = [0.0]
    make, command_of = module.sim.make, World._command_of

    def timed_command_of(world: World, agent: Any) -> Any:
        command = world.commands[agent] if agent in world.commands else world.sim.noop_for(agent)
        if not callable(command):
            return command
        reading = Reading(world, agent)
        start = time.perf_counter()
        action = command(reading)
        control[0] += time.perf_counter() - start
        return action

    module.sim.make = lambda: _Kept(make(), actions)
    World._command_of = timed_command_of
    try:
        system = System()
        loaded = [(name, load_program(path)) for name, path in programs]
        for name, program in loaded:
            system.add(build_engine(program, clock=system.clock, load=True, default=False, name=name,
                                    reporter=lambda d: None))
        start = time.perf_counter()
        system.run(wall_timeout=600)
        seconds = time.perf_counter() - start
    finally:
        module.sim.make, World._command_of = make, command_of
    return seconds, control[0], actions


def _directly(module: Any, actions: list) -> float:
    """A fresh environment of ``module``'s Sim, reset with its seed, stepped with ``actions``.

    Made and reset inside the timing, as the adapter makes and resets its
    world inside the run.
    """
    start = time.perf_counter()
    env = module.sim.make()
    env.reset(seed=module.sim.seed)
    step = env.step
    for action in actions:
        step(action)
    return time.perf_counter() - start


def measure(world: str, runs: int = 5) -> dict:
    """W15 for ``world`` ("patrol" or "rware"): adapter and direct seconds, steps, overhead."""
    from profeta_lang.sim import quiet

    sys.path.insert(0, str(SIM))
    with quiet():  # the programs' own logs: the bench prints its table only
        if world == "patrol":
            import patrol_world as module

            programs = [("patrol", str(SIM / "patrol.pfa"))]
        else:
            import rware_world as module

            programs = [("r0", str(SIM / "rware_fleet.pfa")), ("r1", str(SIM / "rware_fleet.pfa")),
                        ("dispatcher", str(SIM / "rware_dispatcher.pfa"))]
        adapter, direct, steps = [], [], 0
        for _ in range(runs):
            seconds, control, actions = _through_adapter(module, programs)
            adapter.append((seconds - control, control))
            direct.append(_directly(module, actions))
            steps = len(actions)
    (a, c), d = min(adapter), min(direct)
    return {"world": world, "steps": steps, "adapter_s": a, "control_s": c, "direct_s": d, "overhead": (a - d) / d,
            "per_step_us": (a - d) / steps * 1e6}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.workloads.w15_sim", description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="runs of each, the fastest kept (default 5)")
    args = parser.parse_args(argv)
    for world in ("patrol", "rware"):
        r = measure(world, args.runs)
        print(f"W15 {r['world']:7s} {r['steps']:5d} steps: adapter {r['adapter_s']:.3f} s (+ the program's control "
              f"{r['control_s']:.3f} s), direct {r['direct_s']:.3f} s: overhead {r['overhead'] * 100:5.1f} % "
              f"({r['per_step_us']:.0f} us a step; target <= 20 %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
