"""Building a System is linear in its agents (issue 30, item 4): adding one looks at no other agent."""

from __future__ import annotations

import pytest

from profeta_lang.agents.bus import LocalBus
from profeta_lang.agents.system import System
from profeta_lang.core.clock import VirtualClock
from profeta_lang.engine import Engine


class _Counted:
    """Just enough of an engine for System.add and LocalBus.attach, counting how often its name is read."""

    reads = 0

    def __init__(self, name: str, clock):
        self._name = name
        self.clock = clock
        self.received = []

    @property
    def name(self) -> str:
        _Counted.reads += 1
        return self._name

    def connect(self, bus) -> None:
        bus.attach(self)

    def receive(self, msg) -> None:
        self.received.append(msg)

    def wants_presence(self) -> bool:
        return self._name.startswith("l")


def test_adding_an_agent_reads_no_other_agents_name():
    system = System()
    _Counted.reads = 0
    n = 400
    for i in range(n):
        system.add(_Counted(f"a{i}", system.clock))
    # Quadratic was n*(n-1)/2 reads for the name scan alone (79,800 here); linear is a few per agent.
    assert _Counted.reads <= 5 * n
    assert system.agent("a399").clock is system.clock


def test_a_duplicate_name_is_still_refused_and_the_first_agent_kept():
    system = System()
    first = system.add(Engine(name="r1", clock=system.clock))
    with pytest.raises(ValueError, match="two agents are named 'r1'"):
        system.add(Engine(name="r1", clock=system.clock))
    assert system.agent("r1") is first and system.agents == [first]
    with pytest.raises(KeyError):
        system.agent("r2")


def test_the_bus_tells_only_listening_agents_of_a_join():
    bus = LocalBus()
    clock = VirtualClock()
    listeners = [_Counted(f"l{i}", clock) for i in range(3)]
    for one in reversed(listeners):  # attached l2, l1, l0; started (listening) l0, l1, l2
        bus.attach(one)
    for one in listeners:
        bus.presence_for(one)  # as Engine.start does for an agent whose plans read peer(...)
    quiet = [_Counted(f"q{i}", clock) for i in range(50)]
    for q in quiet:
        bus.attach(q)
    order = []
    real = _Counted.receive
    _Counted.receive = lambda self, msg: (order.append(self._name), real(self, msg))
    try:
        bus.detach(quiet[0])
    finally:
        _Counted.receive = real
    assert order == ["l2", "l1", "l0"]  # in the order they attached, as before
    assert [m.sender for m in listeners[0].received if m.performative == "join"] == ["l2", "l1"] + [f"q{i}" for i in range(50)]
    assert listeners[0].received[-1].performative == "leave"
    assert all(not q.received for q in quiet)
