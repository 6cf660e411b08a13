"""W3: N belief events, each handled by a plan that retracts its belief.

(a) the beliefs are fed one at a time, the agent running until idle after
each; (b) all N are queued first, then the agent runs. The handler is
``+e(N) >> [-e(N)]`` (``+e(N) <- -e(N).`` in AgentSpeak).
"""

from __future__ import annotations

from profeta_lang import Belief, Goal, defining
from profeta_lang.engine import Engine

from .common import asl_source, clocked, quiet


class e(Belief):
    pass


def _engine() -> Engine:
    engine = Engine(reporter=quiet)
    with defining(engine):
        +e("N") >> [-e("N")]
    return engine


def _check(engine: Engine) -> None:
    if len(engine.kb) or engine.idle() is False:
        raise AssertionError(f"events left unhandled: {len(engine.kb)} beliefs")


def ours(n: int, queued: int) -> dict:
    """Feed ``n`` events one at a time (``queued`` = 0) or all first (1)."""
    engine = _engine()
    beliefs = [e(i) for i in range(n)]

    def one_at_a_time() -> None:
        for belief in beliefs:
            engine.assert_belief(belief)
            engine.run(stop_when_idle=True)

    def all_first() -> None:
        for belief in beliefs:
            engine.assert_belief(belief)
        engine.run(stop_when_idle=True)

    seconds, _ = clocked(all_first if queued else one_at_a_time)
    _check(engine)
    return {"seconds": seconds, "events_per_s": n / seconds}


class feed(Goal):
    pass


def ours_inside(n: int) -> dict:
    """W3a fed from inside the agent language, as Jason's peer program feeds itself: a goal asserts ``e(I)`` and
    goes on to ``I + 1`` only once ``+e(I)``'s plan has run (the next step of the loop is a new cycle's)."""
    engine = _engine()
    with defining(engine):
        feed("I") / (lambda: I < n) >> [+e("I"), "J = I + 1", feed("J")]  # noqa: F821
        feed("I") >> []
    engine.achieve(feed(0))
    seconds, _ = clocked(lambda: engine.run(stop_when_idle=True))
    _check(engine)
    return {"seconds": seconds, "events_per_s": n / seconds}


def peer(n: int, queued: int) -> dict:
    """The same with python-agentspeak (``peers/events.asl``); beliefs added with ``Agent.call``."""
    import agentspeak
    import agentspeak.runtime
    import agentspeak.stdlib

    env = agentspeak.runtime.Environment()
    agent = env.build_agent(asl_source("events.asl"), agentspeak.stdlib.actions)
    terms = [agentspeak.Literal("e", (i,)) for i in range(n)]
    add, belief = agentspeak.Trigger.addition, agentspeak.GoalType.belief

    def one_at_a_time() -> None:
        for term in terms:
            agent.call(add, belief, term, agentspeak.runtime.Intention(), delayed=True)
            agent.run()

    def all_first() -> None:
        for term in terms:
            agent.call(add, belief, term, agentspeak.runtime.Intention(), delayed=True)
        agent.run()

    seconds, _ = clocked(all_first if queued else one_at_a_time)
    if any(agent.beliefs.values()):
        raise AssertionError("python-agentspeak left beliefs")
    return {"seconds": seconds, "events_per_s": n / seconds}
