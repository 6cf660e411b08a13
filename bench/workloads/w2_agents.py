"""W2: N agents each counting to 5 (python-agentspeak's own benchmark), build + run.

W2-system (:func:`system`) puts the same agents in one
:class:`~profeta_lang.agents.system.System` (one clock, one bus) and runs
them in rounds: ``System.add`` must stay linear (issue 30: it scanned every
agent's name and the bus walked every engine, 106 s at 20,000 agents).

python-agentspeak parses the source once and copies a prototype agent N
times; ours builds the plans once (DSL into a collector) and loads them
into N engines (which then share one plan library), with the cyclic GC
paused while building, as docs/engine-api.md advises. Running: python-agentspeak's ``Environment.run`` steps the
agents round robin until none has work; ours runs each engine until idle.
"""

from __future__ import annotations

from typing import Any

from profeta_lang import PlanCollector
from profeta_lang.agents.system import System
from profeta_lang.core.clock import VirtualClock
from profeta_lang.core.gcpause import gc_paused
from profeta_lang.engine import Engine, RunResult

from . import w1_counting as counting
from .common import asl_source, clocked, quiet

LIMIT = 5


def _build(n: int, clock: VirtualClock | None = None, program: Any = None) -> list[Engine]:
    """``n`` counting agents (``program``: another program than counting's)."""
    if program is None:
        collector = PlanCollector()
        counting.define(collector)
        program = collector.program()
    engines = []
    # As docs/engine-api.md ("Many agents of one program") says to: without
    # the pause, CPython's full collections walk every engine built so far
    # again and again (13 of them at 100,000 agents, two thirds of the build).
    with gc_paused():
        for _ in range(n):
            engine = Engine(clock, reporter=quiet, name=f"a{len(engines)}")
            engine.load(program)
            engine.assert_belief(counting.init_count(0))
            engine.assert_belief(counting.max_count(LIMIT))
            engine.achieve(counting.startcount())
            engines.append(engine)
    return engines


def _run(engines: list[Engine]) -> None:
    for engine in engines:
        if engine.run(stop_when_idle=True) is not RunResult.IDLE or engine.kb.singleton("actual_count") != (LIMIT,):
            raise AssertionError("an agent did not count to 5")


def ours(n: int) -> dict:
    """Build ``n`` counting engines, then run them all."""
    build_s, engines = clocked(lambda: _build(n))
    run_s, _ = clocked(lambda: _run(engines))
    return {"seconds": build_s + run_s, "build_s": build_s, "run_s": run_s}


def system(n: int) -> dict:
    """Make ``n`` counting engines on one clock, add them to a System (timed on its own), run it."""
    clock = VirtualClock()
    make_s, engines = clocked(lambda: _build(n, clock))
    world = System(clock)

    def add() -> None:
        with gc_paused():
            for engine in engines:
                world.add(engine)

    add_s, _ = clocked(add)
    run_s, result = clocked(world.run)
    if result is not RunResult.IDLE or any(e.kb.singleton("actual_count") != (LIMIT,) for e in engines):
        raise AssertionError("an agent of the system did not count to 5")
    return {"seconds": make_s + add_s + run_s, "build_s": make_s, "add_s": add_s, "run_s": run_s}


def peer(n: int) -> dict:
    """python-agentspeak's benchmark: ``build_agents`` from ``peers/counting_agents.asl``, then ``run``."""
    import agentspeak.runtime
    import agentspeak.stdlib

    env = agentspeak.runtime.Environment()
    build_s, agents = clocked(lambda: env.build_agents(asl_source("counting_agents.asl"), n, agentspeak.stdlib.actions))
    run_s, _ = clocked(env.run)
    if any([b.args[0] for b in a.beliefs[("actual_count", 1)]] != [LIMIT] for a in agents):
        raise AssertionError("a python-agentspeak agent did not count to 5")
    return {"seconds": build_s + run_s, "build_s": build_s, "run_s": run_s}




def ours_reporting(n: int) -> dict:
    """W2 as Jason's peer program does it: each agent reports ``achieve counted(5)`` to a monitor agent by message,
    then halts; the run is done when the monitor has counted ``n`` reports (one System, one clock, the in-process bus).
    The work of W2 plus a message an agent, as on Jason's side (bench/peers/jason/monitor.asl)."""
    from profeta_lang import Goal, SingletonBelief, defining, halt, send
    from profeta_lang.agents.system import System

    class counted(Goal):
        pass

    class done(SingletonBelief):
        pass

    collector = PlanCollector()
    with defining(collector):
        counting.startcount() / (counting.init_count("X") & counting.max_count("Y")) >> [
            +counting.actual_count("X"), counting.count()]
        counting.count() / (counting.actual_count("X") & counting.max_count("Y") & (lambda: X < Y)) >> [  # noqa: F821
            "NewCount = X + 1", +counting.actual_count("NewCount"), counting.count()]
        counting.count() / (counting.actual_count("X") & counting.max_count("Y") & (lambda: X >= Y)) >> [  # noqa: F821
            send("monitor", "achieve", "counted", "X"), halt()]  # (a halted agent leaves the system's rounds)
    program = collector.program()

    def build() -> System:
        system = System()
        monitor = Engine(name="monitor", clock=system.clock, reporter=quiet)
        monitor.accept("achieve", "counted", 1)
        with defining(monitor):
            counted("C") / (done("D") & (lambda: C == LIMIT)) >> ["E = D + 1", +done("E")]  # noqa: F821
        monitor.assert_belief(done(0))
        system.add(monitor)
        for engine in _build(n, system.clock, program):
            system.add(engine)
        return system

    build_s, system = clocked(build)
    run_s, _ = clocked(system.run)
    got = system.agent("monitor").kb.singleton("done")
    if got != (n,):
        raise AssertionError(f"the monitor counted {got} reports of {n}")
    return {"seconds": build_s + run_s, "build_s": build_s, "run_s": run_s}
