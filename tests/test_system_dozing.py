"""A System leaves idle agents out of its rounds until input comes (agents/dozing.py), and nothing shows it.

Each test runs the same system twice, with dozing and with every agent
stepped in every round (``_dozes = False``, as a lock-step member is), and
compares what can be seen: what the agents did, in which order, at which
cycle, and their cycle counts at the end.
"""

from __future__ import annotations

import threading
import time

from conftest import Diagnostics

from profeta_lang import Action, Engine, Reactor, RunResult, defining, halt, send, source
from profeta_lang.agents.dozing import DOZE_FROM
from profeta_lang.agents.system import System
from profeta_lang.core.clock import RealClock


class job(Reactor):
    pass


class hop(Reactor):
    pass


class seen(Action):
    """Logs who saw what at which cycle of theirs (the count a dozing agent's must be made up to)."""

    def execute(self):
        self.engine.log.append((self.engine.name, self.engine.cycle) + tuple(self.args))


class Counting(Engine):
    """An engine that counts the cycles that really ran (an idle one that dozes runs none)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.ran = 0

    def _cycle(self):
        self.ran += 1
        super()._cycle()


def _relay(n: int, dozes: bool, log: list) -> tuple[System, list]:
    """``n`` agents; a hop goes from each to a peer drawn by a fixed rule, earlier or later in the order."""
    system = System()
    agents = []
    for i in range(n):
        agent = Counting(system.clock, name=f"a{i}", reporter=Diagnostics())
        agent.log = log
        if not dozes:
            agent._dozes = False
        agent.accept("signal", "hop", 1)
        nxt = f"a{(i * 7 + 3) % n}"  # ahead of some agents, behind others
        with defining(agent):
            +job() >> [send(nxt, "signal", "hop", 200)]
            +hop("K") / (lambda: K <= 0) >> [seen("last"), halt()]
            +hop("K") / source("S") >> [seen("from", "S", "K"), "J = K - 1", send(nxt, "signal", "hop", "J")]
        agents.append(system.add(agent))
    return system, agents


def test_r23_idle_agents_left_out_of_the_rounds_do_what_stepped_agents_do_at_the_same_cycles():
    results = []
    for dozes in (True, False):
        log: list = []
        system, agents = _relay(40, dozes, log)
        agents[5].assert_belief(job())
        assert system.run() is RunResult.IDLE
        results.append((log, [a.cycle for a in agents], [a.halted for a in agents], system))
    (dozed, cycles, halted, system), (stepped, cycles2, halted2, _) = results
    assert dozed == stepped and len(dozed) == 201
    assert cycles == cycles2 and halted == halted2
    # And the dozing did happen: most agents ran a few cycles where the rounds were many.
    ran = [a.ran for a in system.agents]
    assert max(cycles) > 100 and sorted(ran)[len(ran) // 2] < DOZE_FROM + 12


def test_a_message_to_a_dozing_agent_later_in_the_order_is_taken_in_the_same_round():
    # a2 sends to a7 (later: its turn in this round is still to come) and to a1 (earlier: the next round),
    # as they would if every agent were stepped.
    for dozes in (True, False):
        system = System()
        log: list = []
        agents = []
        for i in range(10):
            agent = Engine(system.clock, name=f"a{i}", reporter=Diagnostics())
            agent.log = log
            if not dozes:
                agent._dozes = False
            agent.accept("signal", "hop", 1)
            with defining(agent):
                +job() >> [send("a7", "signal", "hop", 1), send("a1", "signal", "hop", 2)]
                +hop("K") / source("S") >> [seen("K", "S")]
            agents.append(system.add(agent))
        agents[9].add_timer(0.1, "tick", every=True)  # rounds go on: the others doze after the run's first
        agents[2].add_timer(3.0, "job")  # when it fires, the others have dozed for many rounds
        assert system.run(until=5.0) is RunResult.TIME_LIMIT
        if dozes:
            first = sorted(log)
        else:
            assert sorted(log) == first
    assert [n for n, _, k, _ in sorted(first)] == ["a1", "a7"]


def test_a_dozing_agent_wakes_for_input_from_another_thread_on_a_real_clock():
    system = System(RealClock())
    done = threading.Event()

    class finish(Action):
        def execute(self):
            done.set()

    agents = []
    for i in range(20):
        agent = Counting(system.clock, name=f"a{i}", reporter=Diagnostics())
        with defining(agent):
            +job() >> [finish()]
        agents.append(system.add(agent))
    runner = threading.Thread(target=system.run, kwargs=dict(stop_when_idle=False), daemon=True)
    runner.start()
    time.sleep(0.3)  # the agents doze: the system waits for input
    assert max(a.ran for a in agents) <= DOZE_FROM + 2  # the run's first rounds step every agent
    agents[13].assert_belief(job())
    assert done.wait(5), "the dozing agent never took the belief asserted from another thread"
    system.stop()
    runner.join(5)
    assert not runner.is_alive()
    # Their counts were made up when run() returned: every agent has cycled in every round.
    assert len({a.cycle for a in agents}) == 1


def test_stopping_a_system_gives_every_agent_its_full_cycle_count():
    system = System()
    agents = [system.add(Counting(system.clock, name=f"a{i}", reporter=Diagnostics())) for i in range(12)]
    agents[3].add_timer(1.0, "tick", every=True)  # keeps the system going (a timer's agent never dozes)
    assert system.run(max_rounds=500) is RunResult.CYCLE_LIMIT
    assert [a.cycle for a in agents] == [500] * 12
    assert sum(a.ran for a in agents) <= 500 + 11 * (DOZE_FROM + 2)
    assert system.run(max_rounds=20) is RunResult.CYCLE_LIMIT  # a second run goes on counting
    assert [a.cycle for a in agents] == [520] * 12


def test_a_system_of_a_few_agents_steps_them_all():
    system = System()
    agents = [system.add(Counting(system.clock, name=f"a{i}", reporter=Diagnostics())) for i in range(4)]
    agents[0].add_timer(1.0, "tick", every=True)
    system.run(max_rounds=50)
    assert [a.ran for a in agents] == [50] * 4  # two agents answering each other (W9) never pay for dozing
