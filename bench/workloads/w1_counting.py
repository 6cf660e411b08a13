"""W1: one agent counts to N through a recursive goal (python-agentspeak's ``counting.asl``).

Ours is the same program plan for plan: ``init_count``/``max_count`` beliefs,
``actual_count`` a singleton belief (the ``-+`` of AgentSpeak), the goal
``count`` achieved as the last step of its own plan.
"""

from __future__ import annotations

from typing import Any

from profeta_lang import Belief, Goal, SingletonBelief, defining
from profeta_lang.engine import Engine, RunResult

from .common import HERE, asl_source, clocked, quiet, with_number


class init_count(Belief):
    pass


class max_count(Belief):
    pass


class actual_count(SingletonBelief):
    pass


class startcount(Goal):
    pass


class count(Goal):
    pass


def define(engine: Any) -> None:
    """The counting plans (counting.asl in the DSL), defined on ``engine``."""
    with defining(engine):
        startcount() / (init_count("X") & max_count("Y")) >> [+actual_count("X"), count()]
        count() / (actual_count("X") & max_count("Y") & (lambda: X < Y)) >> [  # noqa: F821
            "NewCount = X + 1",
            +actual_count("NewCount"),
            count(),
        ]
        count() / (actual_count("X") & max_count("Y") & (lambda: X >= Y)) >> []  # noqa: F821


def _finish(engine: Engine, n: int, outcome: RunResult) -> None:
    got = engine.kb.singleton("actual_count")
    if outcome is not RunResult.IDLE or got != (n,):
        raise AssertionError(f"counting to {n} ended {outcome} with actual_count{got}")


def ours(n: int) -> dict:
    """Count to ``n`` with the DSL program."""
    engine = Engine(reporter=quiet)
    define(engine)
    engine.assert_belief(init_count(0))
    engine.assert_belief(max_count(n))
    engine.achieve(startcount())
    seconds, outcome = clocked(lambda: engine.run(stop_when_idle=True))
    _finish(engine, n, outcome)
    return {"seconds": seconds, "cycles": engine.cycle}


def ours_pfa(n: int) -> dict:
    """Count to ``n`` with ``counting.pfa`` (compiling it is not timed)."""
    from profeta_lang.pfa import load_program

    path = HERE / "counting.pfa"
    program = load_program(str(path), with_number(path.read_text(), "max_count", n))
    engine = Engine(reporter=quiet)
    engine.load(program)
    seconds, outcome = clocked(lambda: engine.run(stop_when_idle=True))
    _finish(engine, n, outcome)
    return {"seconds": seconds, "cycles": engine.cycle}


def peer(n: int) -> dict:
    """Count to ``n`` with python-agentspeak running ``peers/counting.asl``."""
    import agentspeak.runtime
    import agentspeak.stdlib

    text = with_number((asl_source("counting.asl").getvalue()), "max_count", n)
    env = agentspeak.runtime.Environment()
    agent = env.build_agent(asl_source("counting.asl", text), agentspeak.stdlib.actions)
    seconds, _ = clocked(env.run)
    got = [b.args[0] for b in agent.beliefs[("actual_count", 1)]]
    if got != [n]:
        raise AssertionError(f"python-agentspeak counted to {got}")
    return {"seconds": seconds}
