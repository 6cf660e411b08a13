"""W15: what profeta_lang.sim costs over stepping the environment directly with the same actions.

The issue that asked for the adapter named this bench W14; W14 is the fleet
through a router, so this one is W15. Two worlds, ``patrol``
(``programs/sim/patrol.pfa`` on ir-sim, 787 steps) and ``rware`` (the rware
fleet: two robots and a dispatcher in one System, 300 steps), each run:

* **through the adapter**: the showcase program(s) on one virtual clock,
  ``System.run`` timed (the engines are built before; the world is made,
  reset, stepped and closed inside the run, as the adapter does it);
* **directly**: a fresh environment made, reset with the same seed, stepped
  with the very actions the adapter gave it (checked: the same list, the same
  number of steps), and closed, in a plain loop.

Overhead = (adapter - direct) / direct, target at most 20 %. What counts as
the adapter's: the engines' cycles and the System's rounds, the plans, the
mapping of observations to beliefs (the bindings' ``observe`` functions), the
:class:`~profeta_lang.sim.Reading` each policy gets, the silencing of the
simulator's output around every call into it. What does not: the programs'
own controllers, the policies ``go_to``, ``pick``... give, run every step (a
potential field for the rover, a breadth-first route for each rware robot):
stepping directly with the actions they computed does not compute them. They
are taken out by construction, not by a timer per call (a timer costs as
much as what it would time): a first run through the adapter keeps every
answer the policies give, in order; the timed adapter runs give those answers
back instead of computing them (the run is deterministic, so the same answers
come in the same order; the actions are checked to be the same). The
controllers' own cost (a run computing them less one replaying them) is said
beside the figure. Rendering is off on both sides (``--render`` and
``PROFETA_RENDER`` cleared).

How it is timed, on a host shared by other jobs:

* **CPU time** (``time.process_time``: the time the process ran, not the
  time it waited for a CPU while other jobs ran), ``--runs`` pairs (default
  15) after a warm-up, adapter then direct, then direct then adapter, in
  turn, so that drift hits both sides alike; the figure is the median of the
  pairs' overheads, with their spread; beside it the overhead of the fastest
  run of each side (what other jobs add is never negative) and wall time.
  On a loaded host CPU time still varies by tens of per cent (caches and
  cores shared): the instructions are the figure to trust there.
* **Instructions** (``--callgrind``): each world in a process under
  valgrind's callgrind, which counts the same work the same way whatever
  else the host does; the counters are zeroed before and dumped after each
  timed part (``os.getppid()`` and ``os.getpgrp()`` mark them, a call nothing
  else in the run makes), PYTHONHASHSEED=0.

Needs the ``sim`` extra. Run it on its own::

    python -m bench.workloads.w15_sim [--runs N] [--callgrind] [patrol|rware ...]
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Iterator

ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "programs" / "sim"
WORLDS = {
    "patrol": ("patrol_world", [("patrol", "patrol.pfa")]),
    "rware": ("rware_world", [("r0", "rware_fleet.pfa"), ("r1", "rware_fleet.pfa"),
                              ("dispatcher", "rware_dispatcher.pfa")]),
}


class Workload:
    """One world's runs: through the adapter (controllers computed or replayed) and directly."""

    def __init__(self, world: str) -> None:
        import importlib

        from profeta_lang.pfa import load_program
        from profeta_lang.sim import quiet, request_render

        os.environ.pop("PROFETA_RENDER", None)
        request_render(None)  # no pictures on either side
        if str(SIM) not in sys.path:
            sys.path.insert(0, str(SIM))
        module_name, programs = WORLDS[world]
        with quiet():  # the bindings' imports print
            self.module = importlib.import_module(module_name)
            self.programs = [(name, load_program(str(SIM / path))) for name, path in programs]
        self.world = world
        self.actions: list = []
        self.answers: list = []
        self.answers = self._answers_kept()

    def _answers_kept(self) -> list:
        """A first run through the adapter, computing the controllers: the actions and their answers, in order."""
        answers: list = []
        self.actions = self.through_adapter(answers, keep=True)
        return answers

    @contextlib.contextmanager
    def _patched(self, actions: list, answers: list, keep: bool) -> Iterator[None]:
        """The world's actions kept in ``actions``; every policy's answer kept in (or given from) ``answers``."""
        from profeta_lang.sim.world import World

        sim, command = self.module.sim, World.command
        make = sim.make
        given = iter(answers)

        def kept_make() -> Any:
            env = make()
            step = env.step

            def kept_step(action: Any) -> Any:
                actions.append(action)  # a new dict or list each step: kept as given
                return step(action)

            env.step = kept_step
            return env

        def keeping(policy: Any) -> Any:
            def kept(reading: Any) -> Any:
                answer = policy(reading)
                answers.append(answer)
                return answer
            return kept

        def replayed(reading: Any) -> Any:
            return next(given)

        def patched_command(world: World, agent: Any, value: Any) -> None:
            if callable(value):
                value = keeping(value) if keep else replayed
            command(world, agent, value)

        sim.make, World.command = kept_make, patched_command
        try:
            yield
        finally:
            sim.make, World.command = make, command

    def through_adapter(self, answers: list | None = None, keep: bool = False, clock: Any = None) -> list:
        """One run of the programs as one System; the actions the world was given.

        ``keep``: the controllers are computed and their answers appended to
        ``answers``; else their answers are given from ``answers`` (default:
        the first run's). ``clock(fn)`` times ``System.run``.
        """
        from profeta_lang.agents.system import System
        from profeta_lang.launch.build import build_engine
        from profeta_lang.sim import quiet

        actions: list = []
        with quiet(), self._patched(actions, self.answers if answers is None else answers, keep):
            system = System()
            for name, program in self.programs:
                system.add(build_engine(program, clock=system.clock, load=True, default=False, name=name,
                                        reporter=lambda d: None))
            run = lambda: system.run(wall_timeout=600)  # noqa: E731
            (clock or _untimed)(run)
        if self.actions and actions != self.actions:
            raise AssertionError(f"W15 {self.world}: the adapter gave other actions than the first run")
        return actions

    def directly(self, clock: Any = None) -> None:
        """A fresh environment made, reset with the Sim's seed, stepped with the adapter's actions, closed."""
        sim, actions = self.module.sim, self.actions

        def run() -> None:
            env = sim.make()
            env.reset(seed=sim.seed)
            step = env.step
            for action in actions:
                step(action)
            env.close()

        (clock or _untimed)(run)


def _untimed(fn: Any) -> None:
    fn()


class _Clock:
    """Times the calls it is given: CPU and wall seconds of the last one."""

    cpu = wall = 0.0

    def __call__(self, fn: Any) -> None:
        gc.collect()  # each timed part starts from a collected heap: no full collection left over from the last
        wall, cpu = time.perf_counter(), time.process_time()
        fn()
        self.cpu, self.wall = time.process_time() - cpu, time.perf_counter() - wall


DEFAULT_RUNS = 15


def measure(world: str, runs: int = DEFAULT_RUNS) -> dict:
    """W15 for ``world`` by time: the median over ``runs`` pairs of adapter and direct, alternated."""
    work = Workload(world)
    clock = _Clock()
    work.through_adapter()  # warm-up, both sides
    work.directly()
    adapter, direct, control = [], [], []
    for i in range(runs):
        sides = ("adapter", "direct") if i % 2 == 0 else ("direct", "adapter")
        for side in sides:
            if side == "adapter":
                work.through_adapter(clock=clock)
                adapter.append((clock.cpu, clock.wall))
            else:
                work.directly(clock=clock)
                direct.append((clock.cpu, clock.wall))
        work.through_adapter([], keep=True, clock=clock)  # computing the controllers: their cost, said apart
        control.append(clock.cpu)
    over = [(a[0] - d[0]) / d[0] for a, d in zip(adapter, direct)]
    over_wall = [(a[1] - d[1]) / d[1] for a, d in zip(adapter, direct)]
    a_cpu, d_cpu = statistics.median(a for a, _ in adapter), statistics.median(d for d, _ in direct)
    a_min, d_min = min(a for a, _ in adapter), min(d for d, _ in direct)
    overhead = statistics.median(over)
    return {"world": world, "steps": len(work.actions), "pairs": runs, "adapter_s": a_cpu, "direct_s": d_cpu,
            "overhead": overhead, "low": min(over), "high": max(over), "overhead_fastest": (a_min - d_min) / d_min,
            "overhead_wall": statistics.median(over_wall), "control_s": min(control) - a_min,
            "per_step_us": overhead * d_cpu / len(work.actions) * 1e6}


def _inner_callgrind(world: str, rounds: int) -> None:
    """Under callgrind: each counted part between os.getppid() (counters zeroed) and os.getpgrp() (dumped)."""
    work = Workload(world)
    work.through_adapter()
    work.directly()

    def region(fn: Any) -> None:
        gc.collect()
        os.getppid()
        fn()
        os.getpgrp()

    for _ in range(rounds):
        work.through_adapter(clock=region)  # the adapter, the controllers' answers given back
        work.directly(clock=region)
        work.through_adapter([], keep=True, clock=region)  # the adapter computing the controllers
    print(len(work.actions))


def measure_callgrind(world: str, rounds: int = 2) -> dict:
    """W15 for ``world`` in instructions (valgrind's callgrind): ``rounds`` rounds of three counted parts, one process.

    The figure is the last round's (the first run of a process still grows
    its heap and warms the interpreter's caches, about 1 % more); the rounds
    are said beside it.
    """
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
        env = dict(os.environ, PYTHONHASHSEED="0", PYTHONPATH=path)
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
               "--zero-before=os_getppid", "--dump-before=os_getpgrp",
               sys.executable, "-m", "bench.workloads.w15_sim", "--inner-callgrind", world, "--runs", str(rounds)]
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"callgrind run failed ({proc.returncode}): {proc.stderr[-2000:]}")
        parts = []
        for n in range(1, 3 * rounds + 1):
            dump = Path(f"{out}.{n}")
            if not dump.exists():
                raise RuntimeError(f"no callgrind dump {dump.name}: is this Python built with its symbols (os_getpgrp)?")
            parts.append(next(int(line.split()[1]) for line in dump.read_text().splitlines() if line.startswith("summary:")))
        if Path(f"{out}.{3 * rounds + 1}").exists():  # something else called os.getpgrp(): the parts are not the regions
            raise RuntimeError("more callgrind dumps than counted parts: the markers are called outside the regions")
        steps = int(proc.stdout.split()[-1])
    overheads = [(parts[i] - parts[i + 1]) / parts[i + 1] for i in range(0, len(parts), 3)]
    adapter, direct, with_control = parts[-3:]
    return {"world": world, "steps": steps, "adapter_ir": adapter, "direct_ir": direct,
            "control_ir": with_control - adapter, "overhead": overheads[-1], "rounds": overheads,
            "per_step_ir": (adapter - direct) / steps}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.workloads.w15_sim", description=__doc__.split("\n")[0])
    parser.add_argument("worlds", nargs="*", metavar="WORLD", help="patrol, rware (default both)")
    parser.add_argument("--runs", type=int, default=None,
                        help=f"pairs of runs, adapter and direct (default {DEFAULT_RUNS}; with --callgrind: rounds, default 2)")
    parser.add_argument("--callgrind", action="store_true", help="count instructions under valgrind instead")
    parser.add_argument("--inner-callgrind", metavar="WORLD", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    unknown = [w for w in args.worlds if w not in WORLDS]
    if unknown:
        parser.error(f"no world {unknown[0]!r}: give patrol or rware")
    if args.inner_callgrind:
        _inner_callgrind(args.inner_callgrind, args.runs or 2)
        return 0
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    for world in args.worlds or WORLDS:
        if args.callgrind:
            r = measure_callgrind(world, args.runs or 2)
            rounds = " / ".join(f"{o * 100:.1f}" for o in r["rounds"])
            print(f"W15 {world:7s} {r['steps']:5d} steps: adapter {r['adapter_ir'] / 1e6:,.1f} M instructions, "
                  f"direct {r['direct_ir'] / 1e6:,.1f} M: overhead {r['overhead'] * 100:5.1f} % (rounds {rounds}) "
                  f"({r['per_step_ir']:,.0f} a step; the controllers {r['control_ir'] / 1e6:,.1f} M apart; target <= 20 %)")
            continue
        r = measure(world, args.runs or DEFAULT_RUNS)
        print(f"W15 {world:7s} {r['steps']:5d} steps: adapter {r['adapter_s']:.3f} s, direct {r['direct_s']:.3f} s "
              f"(CPU, medians of {r['pairs']} pairs): overhead {r['overhead'] * 100:5.1f} % "
              f"(pairs {r['low'] * 100:.1f}..{r['high'] * 100:.1f}; fastest of each {r['overhead_fastest'] * 100:.1f}; "
              f"wall {r['overhead_wall'] * 100:.1f}), "
              f"{r['per_step_us']:.0f} us a step; the controllers {r['control_s']:.3f} s apart; target <= 20 %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
