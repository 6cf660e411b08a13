"""Agents in separate `profeta run` processes talking over Zenoh (R23), on loopback only.

Each scenario runs tests/data/zenoh/driver.py, which starts the agents; the
driver runs inside a private network namespace where the machine allows it
(`unshare -n`, loopback brought up), so nothing can leave the machine. Every
endpoint is 127.0.0.1 and multicast scouting is off in any case. In CI (CI=true)
these tests must run: the zenoh extra is installed there.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang.agents.zenoh import zenoh_available

if not zenoh_available():
    if os.environ.get("CI"):
        raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
    pytest.skip('the zenoh extra is not installed (pip install ".[zenoh]")', allow_module_level=True)

DRIVER = Path(__file__).parent / "data" / "zenoh" / "driver.py"
ROOT = Path(__file__).resolve().parent.parent


def _namespace_works() -> bool:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    probe = subprocess.run(["unshare", "-n", "sh", "-c", "ip link set lo up"], capture_output=True, timeout=30)
    return probe.returncode == 0


PRIVATE = _namespace_works()


def _scenario(name: str, *extra: str, env: dict | None = None) -> dict:
    command = [sys.executable, str(DRIVER), name, *extra]
    if PRIVATE:
        command = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"] + command
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), **(env or {}))
    done = subprocess.run(command, capture_output=True, text=True, timeout=180, env=env, cwd=str(ROOT))
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def _clean(result: dict) -> None:
    for agent in result.values():
        if isinstance(agent, dict):
            assert "Traceback" not in agent["err"], agent["err"]


def test_two_processes_play_200_round_trips():
    result = _scenario("two")
    _clean(result)
    assert result["pinger"] == {"rc": 0, "out": "done with ponger after 200\nall done\n", "err": ""}
    assert result["ponger"] == {"rc": 0, "out": "finished, asked by pinger\n", "err": ""}


@pytest.mark.parametrize("count, size, extra", [(2000, 10_000, ()), (100, 500_000, ()),
                                               (3, 20_000_000, ("--message-limit", "0"))])
def test_a_burst_of_large_messages_arrives_whole_and_in_order_even_when_the_sender_halts_at_once(count, size, extra):
    # Issue 30: with Zenoh's default congestion control (drop) 0-856 of 2,000 signals of 10 KB were lost,
    # silently, and 3 of 3 of 60 MB; the burster halts right after its last send (its flush must hold the close).
    result = _scenario("burst", *extra, env={"BURST_N": str(count), "BURST_BYTES": str(size)})
    _clean(result)
    assert result["burster"]["rc"] == 0, result["burster"]["err"]
    assert result["burster"]["out"] == f"sent {count}\n"
    assert result["sink"]["rc"] == 0, result["sink"]["err"]
    assert result["sink"]["out"] == f"took {count} from burster\n"  # none lost, none out of order
    assert result["burster"]["err"] == result["sink"]["err"] == ""  # nothing to warn about


def test_three_processes():
    result = _scenario("three")
    _clean(result)
    assert result["pinger"]["rc"] == 0
    assert sorted(result["pinger"]["out"].splitlines()) == [
        "all done", "done with ponger1 after 200", "done with ponger2 after 200"]
    for ponger in ("ponger1", "ponger2"):
        assert result[ponger] == {"rc": 0, "out": "finished, asked by pinger\n", "err": ""}


def test_minus_peer_fires_when_a_peer_process_is_killed():
    result = _scenario("lost")
    _clean(result)
    assert result["watcher"]["rc"] == 0
    assert result["watcher"]["out"] == "sees victim\nlost victim\n"
    assert result["watcher"]["noticed_after"] < 20  # generous: it takes milliseconds


def test_sigint_stops_each_agent_cleanly_and_closes_its_session():
    result = _scenario("sigint")
    for name in ("a", "b"):
        assert result[name]["rc"] == 130
        assert result[name]["err"] == "profeta: interrupted\n"
    assert result["took"] < 10  # it stopped at all (about 0.1 s); an open session used to hang the exit


class _Inbox:
    """An engine as a transport sees it: a name and a thread-safe receive()."""

    def __init__(self, name: str):
        import queue

        self.name = name
        self.got: "queue.Queue" = queue.Queue()

    def receive(self, msg) -> None:
        self.got.put(msg)


def test_a_sender_declares_one_publisher_per_receiver_and_undeclares_them_on_detach():
    import socket
    import time

    from profeta_lang.agents.zenoh import ZenohTransport
    from profeta_lang.core.messages import Message

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    a_end, b_end = _Inbox("a"), _Inbox("b")
    a = ZenohTransport(listen=[f"tcp/127.0.0.1:{port}"], fleet="pubtest")
    b = ZenohTransport(connect=[f"tcp/127.0.0.1:{port}"], fleet="pubtest")
    a.attach(a_end)
    b.attach(b_end)
    try:
        deadline = time.monotonic() + 20
        while "b" not in a.peers(a_end) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert a.peers(a_end) == ["b"]
        for n in range(3):
            assert a.send(Message(f"a:{n}", "a", "b", "tell", "hits", (n,), None))
        assert a.send(Message("a:3", "a", None, "signal", "hello", (), None))  # a broadcast
        got = []
        while len(got) < 4:
            msg = b_end.got.get(timeout=20)
            if msg.performative in ("tell", "signal"):
                got.append((msg.performative, msg.name, msg.args, msg.receiver))
        # In order per sender and key: the three tells in order; the broadcast travels under
        # another key and may come before or between them (docs/messages.md, "Delivery guarantees").
        assert [m for m in got if m[0] == "tell"] == [("tell", "hits", (n,), "b") for n in range(3)]
        assert ("signal", "hello", (), None) in got
        assert sorted(a._publishers, key=str) == [None, "b"]  # one each, made at the first send
    finally:
        a.detach(a_end)
        b.detach(b_end)
    assert a._session is None


def test_r32_two_asl_agents_in_two_processes_use_every_performative():
    result = _scenario("asl")
    _clean(result)
    assert result["seller"] == {"rc": 0, "err": "", "out": (
        "[seller] hello from buyer\n[seller] hi\n[seller] hi\n[seller] done, said buyer\n")}
    assert result["buyer"] == {"rc": 0, "err": "", "out": (
        "[buyer] price 10\n[buyer] plum false\n"
        "[buyer] all [price(apple,10)[source(seller)],price(pear,4)[source(seller)]]\n[buyer] plans 1\n")}


def test_r32_an_asl_agent_and_a_pfa_agent_in_two_processes():
    result = _scenario("asl_pfa")
    _clean(result)
    assert result["seller"] == {"rc": 0, "err": "", "out": (
        "[seller] offer 7 from customer\n[seller] budget of customer: 42\n")}
    assert result["customer"] == {"rc": 0, "err": "", "out": "finished, asked by seller\n"}


def test_a_mas2j_runs_all_its_agents_in_one_process_over_zenoh_and_replays_without_it(tmp_path, capsys):
    from profeta_lang.cli import main

    rec = tmp_path / "shop.rec"
    result = _scenario("asl_mas2j", str(rec))
    _clean(result)
    # till and clerk are two nodes of the fleet in one process: the shopper of another process
    # talks to each by name, and they talk to each other in-process (the till's askOne to the clerk).
    assert result["shop"] == {"rc": 0, "err": "", "out": (
        "[clerk] hello from shopper\n[till] thanked by shopper\n[clerk] closing, said till\n")}
    assert result["shopper"] == {"rc": 0, "err": "", "out": (
        "[shopper] apple costs 10 at till\n[shopper] welcomed by clerk\n")}
    lines = [json.loads(line) for line in rec.read_text().splitlines()]
    assert lines[0]["gateway"] == "zenoh"
    # What came from the other process is in the recording, at the round it was delivered.
    assert [(l["deliver"]["to"], l["deliver"]["content"]) for l in lines if "deliver" in l] == [
        ("till", "quote(apple)"), ("clerk", "hello"), ("till", "thanks")]
    # The replay opens no session (an endpoint nobody listens on) and prints what the live run printed.
    code = main(["run", "--connect", "tcp/127.0.0.1:9", str(DRIVER.parent / "shop.mas2j"), "--replay", str(rec)])
    out, err = capsys.readouterr()
    assert (code, out, err) == (0, result["shop"]["out"], "")


def test_r35_an_ask_over_zenoh_is_answered_refused_or_times_out():
    """R35 across sessions: one answer, one refusal, one peer that never answers (real clock, short timeout)."""
    import queue
    import socket
    import threading
    import time

    from profeta_lang.agents.zenoh import ZenohTransport

    from profeta_lang import Action, Belief, Engine, Goal, ask_failed, defining, send, source

    outcomes: "queue.Queue" = queue.Queue()

    class note(Action):
        def execute(self):
            outcomes.put(tuple(self.args))

    class go(Goal):
        pass

    class pallet(Belief):
        pass

    ports = []
    for _ in range(2):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            ports.append(s.getsockname()[1])
    b_at, a_at = (f"tcp/127.0.0.1:{p}" for p in ports)
    a = Engine(name="a")
    b = Engine(name="b")
    a.ask_timeout = 0.5
    a.accept("tell", "pallet", 2)
    b.accept("ask", "pallet", 2)  # not stock/1: that ask is refused
    b.kb.add("pallet", (1, 2))
    with defining(a):
        go() >> [send("b", "ask", "pallet", "X", "_"), send("b", "ask", "stock", "_"), send("c", "ask", "pallet", "_", "_")]
        +pallet("X", "Y") / source("S") >> [note("answer", "X", "Y", "S")]
        +ask_failed("P", "N", "R") >> [note("failed", "P", "N", "R")]
    # Gossip is off: each session finds only the endpoints it is given, so c connects to both.
    silent, c_end = ZenohTransport(connect=[b_at, a_at], fleet="asktest"), _Inbox("c")
    b.connect(ZenohTransport(listen=[b_at], fleet="asktest"))
    a.connect(ZenohTransport(listen=[a_at], connect=[b_at], fleet="asktest"))
    silent.attach(c_end)  # a peer that takes messages and never answers
    threads = [threading.Thread(target=e.run, daemon=True) for e in (a, b)]
    for t in threads:
        t.start()
    try:
        deadline = time.monotonic() + 20
        while sorted(a.peers()) != ["b", "c"] and time.monotonic() < deadline:
            time.sleep(0.02)
        assert sorted(a.peers()) == ["b", "c"]
        a.achieve(go())
        got = {outcomes.get(timeout=20) for _ in range(3)}
        assert got == {("answer", 1, 2, "b"), ("failed", "b", "stock", "refused"), ("failed", "c", "pallet", "timeout")}
        asked = c_end.got.get(timeout=20)
        while asked.performative != "ask":
            asked = c_end.got.get(timeout=20)
        assert asked.describe() == "ask pallet(_, _)"  # the ask reached c: its failure is the timeout
    finally:
        for e in (a, b):
            e.stop()
        for t in threads:
            t.join(timeout=20)
        for e in (a, b):
            e.shutdown()
        silent.detach(c_end)
