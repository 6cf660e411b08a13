"""A flood of messages neither fills memory nor starves the agent (R38; issue 30, item 2).

A cycle takes one event; a flood of messages used to become as many events
in EQ at once (a million messages: an EQ of 986,029, 282 MB, and the
agent's own 0.1 s heartbeat first fired after 9.6 s). Here a peer's
messages wait, per sender, once EQ holds ``MESSAGE_ROOM`` events: the
agent's own sensor and timer events are taken after at most that many, a
peer that sends one message is not kept behind another's flood, nothing is
lost and each sender's order is kept. Counted in cycles, never timed.
"""

from __future__ import annotations

from conftest import Diagnostics, ScriptedSensor

from profeta_lang import Action, Engine, Reactor, VirtualClock, defining, source
from profeta_lang.core.messages import Message
from profeta_lang.engine.backlog import MESSAGE_ROOM, held_count

FLOOD = 30_000
SEEN: list = []


class ping(Reactor):
    pass


class hello(Reactor):
    pass


class seen_sensor(Reactor):
    pass


class beat(Reactor):
    pass


class note(Action):
    def execute(self):
        SEEN.append((self.engine.cycle, *self.args))


def _engine(diags):
    engine = Engine(VirtualClock(), reporter=diags, name="b")
    engine.accept("signal", "ping", 1)
    engine.accept("signal", "hello", 0)
    with defining(engine):
        +ping("N") / source("S") >> [note("S", "N")]
        +hello() / source("S") >> [note("S", "hello")]
        +seen_sensor() >> [note("me", "sensor")]
        +beat() >> [note("me", "beat")]
    return engine


def _flood(engine, sender="m", n=FLOOD):
    for i in range(n):
        engine.receive(Message(f"{sender}:{i + 1}", sender, "b", "signal", "ping", (i,)))


def _run(engine, cycles, until=lambda: False):
    """Step ``engine`` (its clock still: every event of the flood in these cycles); the largest EQ seen."""
    most = 0
    for _ in range(cycles):
        engine.step(advance_time=False)
        most = max(most, len(engine._eq))
        if until():
            break
    return most


def setup_function():
    SEEN.clear()


def test_r38_a_flood_keeps_the_event_queue_bounded_and_the_agents_own_sensor_served():
    diags = Diagnostics()
    engine = _engine(diags)
    engine.add_sensor(ScriptedSensor([None] * 5 + [seen_sensor()]))  # the agent's own reading, at its 6th cycle
    _flood(engine)
    most = _run(engine, FLOOD + 50)
    assert most <= MESSAGE_ROOM + 2  # before: 30,000 events in EQ at once
    sensor = next(c for c, who, what in SEEN if what == "sensor")
    assert sensor <= 6 + MESSAGE_ROOM + 2  # taken behind at most MESSAGE_ROOM messages (before: behind 30,000)
    pings = [what for _, who, what in SEEN if who == "m"]
    assert pings == list(range(FLOOD))  # none lost, in the order sent
    assert held_count(engine) == 0
    warned = [m for m in diags.messages() if "holding back messages from m" in m]
    assert len(warned) == 1 and "events wait already" in warned[0]


def test_r38_a_peer_with_one_message_is_not_kept_behind_anothers_flood():
    engine = _engine(Diagnostics())
    _flood(engine, "m")
    engine.receive(Message("k:1", "k", "b", "signal", "hello", ()))
    _flood(engine, "m2", 10)
    _run(engine, FLOOD, until=lambda: any(who == "k" for _, who, _ in SEEN))
    when = next(c for c, who, _ in SEEN if who == "k")
    assert when <= 2 * MESSAGE_ROOM + 5  # its turn came among the held senders (before: after 30,000 of m's)
    _run(engine, FLOOD + 50)
    assert [what for _, who, what in SEEN if who == "m"] == list(range(FLOOD))
    assert [what for _, who, what in SEEN if who == "m2"] == list(range(10))


def test_r38_the_agents_own_timer_beats_through_a_flood():
    engine = _engine(Diagnostics())
    engine.add_timer(1.0, "beat", every=True)
    _flood(engine)
    fired = []
    for cycle in range(1, FLOOD + 50):
        if cycle % 2_000 == 0:  # a second of the agent's clock every 2,000 cycles: its timer falls due
            engine.clock.advance_to(engine.clock.now() + 1.0)
            fired.append(engine.cycle + 1)
        engine.step(advance_time=False)
    beats = [c for c, who, what in SEEN if what == "beat"]
    assert len(beats) == len(fired) >= 10
    assert all(0 <= b - f <= MESSAGE_ROOM + 2 for f, b in zip(fired, beats))  # before: none until the flood was done
    assert [what for _, who, what in SEEN if who == "m"] == list(range(FLOOD))
