"""The receive path of R23 on the in-process bus: source(S), repeated signals, system rounds."""

from __future__ import annotations

from profeta_lang import Action, Belief, Engine, Reactor, RunResult, defining, halt, send, source
from profeta_lang.agents.system import System

SEEN: list = []


class seen(Action):
    def execute(self):
        SEEN.append((self.engine.name,) + tuple(self.args))


class stop_other(Action):
    """Halts another agent of the system from inside a plan."""

    def execute(self):
        self.engine.system.agent(self[0]).halt()


class hello(Reactor):
    pass


class noted(Belief):
    pass


def _quiet(diagnostic):
    pass


def _system(*names: str) -> System:
    system = System()
    for name in names:
        engine = system.add(Engine(system.clock, name=name, reporter=_quiet))
        engine.system = system  # for stop_other
    return system


def _hello_pair() -> tuple[Engine, Engine, System]:
    """Agents a and b; b takes ``signal hello/0``."""
    SEEN.clear()
    system = _system("a", "b")
    a, b = system.agents
    b.accept("signal", "hello", 0)
    return a, b, system


def test_a_source_the_program_asserted_stays_after_a_message():
    # While plans are chosen for a message, source(Sender) holds; a source(...)
    # the program asserted itself is neither doubled nor taken away by that.
    a, b, system = _hello_pair()
    b.assert_belief(source("a"))
    with defining(b):
        +hello() / source("S") >> [seen("S")]
    b.assert_belief(hello())  # an event no message raised: only the program's source("a") holds
    system.run(max_rounds=2)
    a.send_message("b", "signal", "hello")
    system.run(max_rounds=2)
    assert SEEN == [("b", "a"), ("b", "a")]
    assert b.kb.contains("source", ("a",))
    assert len(b.kb) == 1


def test_source_holds_only_while_plans_are_chosen():
    a, b, system = _hello_pair()
    with defining(b):
        +hello() / source("S") >> [seen("S")]
        +hello() >> [seen("no sender")]
    b.assert_belief(hello())
    system.run(max_rounds=2)
    a.send_message("b", "signal", "hello")
    system.run(max_rounds=2)
    assert SEEN == [("b", "no sender"), ("b", "a")]
    assert not b.kb.contains("source", ("a",)) and len(b.kb) == 0


def test_every_signal_is_an_event_even_while_one_waits():
    a, b, system = _hello_pair()
    with defining(b):
        +hello() / source("S") >> [seen("S")]
    for _ in range(3):
        a.send_message("b", "signal", "hello")
    system.run(max_rounds=10)
    assert SEEN == [("b", "a")] * 3
    assert len(b.kb) == 0


def test_a_received_message_is_not_noted_as_an_action_input():
    # On the bus a message arrives while the sender's send action runs; for the
    # receiver it is a peer's input (recorded as a message), never an action's.
    a, b, system = _hello_pair()
    for engine in (a, b):
        engine.add_observer(lambda event: None)
    with defining(a):
        +noted() >> [send("b", "signal", "hello")]
    with defining(b):
        +hello() >> []
    a.assert_belief(noted())
    system.run(max_rounds=5)
    assert not b._from_actions


def test_an_agent_halted_by_another_one_ends_the_system():
    SEEN.clear()
    system = _system("a", "b")
    a, b = system.agents
    with defining(a):
        +noted() >> [stop_other("b"), seen("stopped b"), halt()]
    with defining(b):
        +noted() >> [seen("b ran")]
    a.assert_belief(noted())
    b.assert_belief(noted())
    assert system.run(max_rounds=10) is RunResult.HALTED
    assert SEEN == [("a", "stopped b")]
