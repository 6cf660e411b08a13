"""What a Zenoh transport says when it cannot be sure a message arrived (issue 30, item 1), on fakes.

The real traffic is tests/test_zenoh.py's (bursts of large messages between
two processes); here the session is a fake, so that a peer that never
confirms the stopping agent's flush, and a put Zenoh refuses, can be made.
"""

from __future__ import annotations

import os

import pytest

from profeta_lang.agents.keys import message_key
from profeta_lang.agents.zenoh import FLUSH_SECONDS, zenoh_available
from profeta_lang.core.messages import Message

if not zenoh_available():
    if os.environ.get("CI"):
        raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
    pytest.skip('the zenoh extra is not installed (pip install ".[zenoh]")', allow_module_level=True)

from profeta_lang.agents.zenoh import ZenohTransport  # noqa: E402


class _Reply:
    def __init__(self, key):
        self.ok = type("Sample", (), {"key_expr": key})()


class _Publisher:
    def __init__(self, fail):
        self.fail, self.puts = fail, []

    def put(self, data):
        if self.fail:
            raise RuntimeError("session closed")
        self.puts.append(data)

    def undeclare(self):
        pass


class _Session:
    def __init__(self, confirming, fail=False):
        self.confirming, self.fail, self.asked, self.publishers = confirming, fail, [], []

    def declare_publisher(self, key, **qos):
        self.publishers.append((key, qos))
        return _Publisher(self.fail)

    def get(self, selector, **kw):
        self.asked.append((selector, kw))
        return [_Reply(f"fleet/flush/{name}") for name in self.confirming]

    def close(self):
        pass


class _Engine:
    name = "a"

    def __init__(self):
        self.said = []

    def warn(self, text):
        self.said.append(text)


def _transport(session, peers):
    transport = ZenohTransport(fleet="fleet")
    transport._session, transport._engine = session, _Engine()
    transport._peers = set(peers)
    return transport


def test_publishers_block_rather_than_drop_and_a_stopping_agent_flushes():
    import zenoh

    session = _Session(confirming=["b"])
    transport = _transport(session, ["b", "c"])
    engine = transport._engine
    assert transport.send(Message("a:1", "a", "b", "tell", "x", (1,)))
    key, qos = session.publishers[0]
    assert key == message_key("fleet", "b", "a")
    assert qos == {"congestion_control": zenoh.CongestionControl.BLOCK, "reliability": zenoh.Reliability.RELIABLE}
    transport.detach(engine)
    assert [s for s, _ in session.asked] == ["fleet/flush/*"]  # asked once, before the session closed
    assert session.asked[0][1]["timeout"] == FLUSH_SECONDS
    assert engine.said == []  # b confirmed; c was sent nothing


def test_a_peer_that_does_not_confirm_is_warned_about():
    session = _Session(confirming=["b"])
    transport = _transport(session, ["b", "c"])
    engine = transport._engine
    transport.send(Message("a:1", "a", None, "tell", "x", (1,)))  # a broadcast: every peer must confirm
    transport.detach(engine)
    assert engine.said == [f"messages sent to c may be lost: it did not confirm it took them within "
                           f"{FLUSH_SECONDS:g} s before this agent closed its session"]


def test_nothing_sent_nothing_to_flush():
    session = _Session(confirming=[])
    transport = _transport(session, ["b"])
    transport.detach(transport._engine)
    assert session.asked == []


def test_a_put_zenoh_refuses_is_a_warning_and_not_delivered():
    session = _Session(confirming=[], fail=True)
    transport = _transport(session, ["b"])
    engine = transport._engine
    assert transport.send(Message("a:1", "a", "b", "tell", "x", (1,))) is False
    assert engine.said == ["could not send tell x(1) to b: session closed"]


class _SlowSession(_Session):
    """A flush query that b confirms at once and c, stopping itself, never answers (its queryable gone)."""

    def __init__(self):
        super().__init__(confirming=["b"])
        self.release = __import__("threading").Event()

    def get(self, selector, **kw):
        self.asked.append((selector, kw))

        def replies():
            yield _Reply("fleet/flush/b")
            self.release.wait(60)  # c's reply never comes; the real query would end at its timeout

        return replies()


def test_a_peer_that_leaves_during_the_flush_is_not_waited_for():
    import threading

    session = _SlowSession()
    transport = _transport(session, ["b", "c"])
    engine = transport._engine
    transport.send(Message("a:1", "a", None, "tell", "x", (1,)))  # b and c must confirm
    stopping = threading.Thread(target=transport.detach, args=(engine,))
    stopping.start()
    try:
        with transport._lock:
            transport._peers.discard("c")  # c's liveliness token goes, as when it stops (what _on_presence does)
        stopping.join(FLUSH_SECONDS / 2)
        assert not stopping.is_alive(), "the flush waited for a peer that had left"
        assert engine.said == []  # b confirmed; c left: nothing to warn of
    finally:
        session.release.set()
        stopping.join()


class _Payload:
    def __init__(self, data):
        self.data = data

    def __len__(self):
        return len(self.data)

    def to_bytes(self):
        return self.data


class _Sample:
    def __init__(self, key, msg):
        self.key_expr, self.payload = key, _Payload(msg.encode())


class _Receiving(_Engine):
    def __init__(self):
        super().__init__()
        self.got = []

    def receive(self, msg):
        self.got.append(msg)


def test_an_answer_to_a_peer_whose_token_is_not_heard_yet_is_sent_as_reachable():
    # Under load a peer's first message can come before its liveliness token: the answer to it is not
    # "to no agent" (the sender's warning), since a message just came from it.
    session = _Session(confirming=["far"])
    transport = _transport(session, [])
    engine = transport._engine = _Receiving()
    assert transport.send(Message("a:1", "a", "far", "signal", "pong", ("hi",))) is False  # nobody heard of far
    transport._on_message(_Sample(message_key("fleet", "a", "far"), Message("far:1", "far", "a", "signal", "ping", ("hi",))))
    assert [m.name for m in engine.got] == ["ping"]
    assert transport.send(Message("a:2", "a", "far", "signal", "pong", ("hi",))) is True
    assert transport.send(Message("a:3", "a", "elsewhere", "signal", "pong", ("hi",))) is False
