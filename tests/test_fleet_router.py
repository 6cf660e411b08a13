"""A fleet through its router: senders that cannot be forged, logins, mutual TLS (docs/messages.md, R23).

Real Zenoh sessions on 127.0.0.1 with ports chosen here; multicast scouting is
off everywhere. Run the suite inside a private network namespace (``unshare
-rn``) as the other Zenoh tests; the end-to-end test starts its processes in
one itself when the machine allows. In CI (CI=true) the Zenoh tests must run.
"""

from __future__ import annotations

import os
import queue
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from profeta_lang.agents.fleet import (
    Fleet,
    FleetAgent,
    FleetError,
    FleetTls,
    access_control,
    client_settings,
    load_fleet,
)
from profeta_lang.agents.keys import inbox, message_key, shelf
from profeta_lang.agents.zenoh import zenoh_available
from profeta_lang.core.messages import Message

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "zenoh"


def _key(to: str, sender: str) -> str:
    """The key of a message to ``to`` from ``sender`` in the fleet ``f`` (agents/keys.py)."""
    return message_key("f", to, sender)


@pytest.fixture
def zenoh():
    if not zenoh_available():
        if os.environ.get("CI"):
            raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
        pytest.skip('the zenoh extra is not installed (pip install ".[zenoh]")')
    import zenoh

    return zenoh


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _open(zenoh, settings: dict):
    from profeta_lang.agents.router import configure

    return zenoh.open(configure(zenoh, settings))


class _Inbox:
    """An engine as a transport sees it: a name and a thread-safe receive()."""

    def __init__(self, name: str):
        self.name = name
        self.got: queue.Queue = queue.Queue()

    def receive(self, msg) -> None:
        self.got.put(msg)


def _drain(got: queue.Queue, until, timeout: float = 20) -> list:
    """What arrived in ``got`` until ``until(items)`` holds (or the timeout: the test then fails on its asserts)."""
    items: list = []
    deadline = time.monotonic() + timeout
    while not until(items) and time.monotonic() < deadline:
        try:
            items.append(got.get(timeout=0.05))
        except queue.Empty:
            pass
    return items


#: The payload of a probe: put until heard, so that a test waits for a subscription to be routed rather than
#: sleeping a fixed time (too short on a loaded host: the puts after it found nobody).
PROBE = b"probe"


def _keys_into(got: queue.Queue, heard: "threading.Event"):
    """A raw subscriber's callback: each key into ``got``, except a probe's, which sets ``heard``."""
    def callback(sample) -> None:
        if sample.payload.to_bytes() == PROBE:
            heard.set()
        else:
            got.put(str(sample.key_expr))
    return callback


def _until_heard(put_probe, heard, timeout: float = 20) -> None:
    """Call ``put_probe()`` every 50 ms until ``heard()`` holds: the subscription it is for reached the sender."""
    deadline = time.monotonic() + timeout
    while not heard() and time.monotonic() < deadline:
        put_probe()
        time.sleep(0.05)
    assert heard(), "the subscription never reached the sender"


def _probe_message(sender: str, to: str) -> bytes:
    return Message(f"{sender}:probe", sender, to, "tell", "probe", (), None).encode()


def _not_probes(messages: list) -> list:
    return [m for m in messages if m.name != "probe"]


def _fleet(port: int) -> Fleet:
    return Fleet("f", (f"tcp/127.0.0.1:{port}",), (FleetAgent("a", ("a",), "pa"), FleetAgent("b", ("b",), "pb")))


@pytest.mark.parametrize("acl", [True, False], ids=["access-control", "no-access-control"])
def test_a_forged_sender_is_refused_by_the_router_and_delivered_without_access_control(zenoh, monkeypatch, acl):
    import profeta_lang.agents.router as router_module
    from profeta_lang.agents.router import Router

    if not acl:  # the same router with its access control off: the forged put gets through, so the test can fail
        settings = router_module.router_settings
        monkeypatch.setattr(router_module, "router_settings",
                            lambda fleet, dictionary: {**settings(fleet, dictionary), "access_control": {"enabled": False}})
    port = _port()
    got: queue.Queue = queue.Queue()
    with Router(_fleet(port)):
        endpoint = f"tcp/127.0.0.1:{port}"
        b = _open(zenoh, client_settings(endpoint, "b", "pb"))
        a = _open(zenoh, client_settings(endpoint, "a", "pa"))
        try:
            to_inbox, to_clock = threading.Event(), threading.Event()
            b.declare_subscriber(inbox("f", "b"), _keys_into(got, to_inbox))
            b.declare_subscriber("f/clock/**", _keys_into(got, to_clock))
            _until_heard(lambda: (a.put(_key("b", "a"), PROBE), a.put("f/clock/from/a", PROBE)),
                         lambda: to_inbox.is_set() and to_clock.is_set())  # both subscriptions reached the router
            for key in (_key("b", "c"), "f/clock/from/c", _key("b", "a"), "f/clock/from/a"):
                a.put(key, b"{}")
            keys = _drain(got, lambda items: len(items) >= (2 if acl else 4), timeout=10)
            time.sleep(0.2)
            while not got.empty():
                keys.append(got.get())
        finally:
            a.close()
            b.close()
    if acl:
        assert sorted(keys) == [_key("b", "a"), "f/clock/from/a"]  # a speaks as a, never as c
    else:
        assert sorted(keys) == [_key("b", "a"), _key("b", "c"), "f/clock/from/a", "f/clock/from/c"]


def test_through_the_router_two_transports_talk_and_see_each_other(zenoh):
    from profeta_lang.agents.router import Router
    from profeta_lang.agents.zenoh import ZenohTransport

    port = _port()
    endpoint = f"tcp/127.0.0.1:{port}"
    a_end, b_end = _Inbox("a"), _Inbox("b")
    with Router(_fleet(port)):
        a = ZenohTransport(fleet="f", client=client_settings(endpoint, "a", "pa"))
        b = ZenohTransport(fleet="f", client=client_settings(endpoint, "b", "pb"))
        a.attach(a_end)
        b.attach(b_end)
        try:
            joined = _drain(a_end.got, lambda items: any(m.performative == "join" for m in items))
            assert [(m.performative, m.sender) for m in joined] == [("join", "b")]
            # More than one: access control that hid the subscribers from a publisher let its first put through only.
            for n in range(3):
                assert a.send(Message(f"a:{n}", "a", "b", "tell", "hits", (n,), None))
            assert a.send(Message("a:3", "a", None, "signal", "hello", (), None))
            got = _drain(b_end.got, lambda items: len([m for m in items if m.performative != "join"]) >= 4)
            assert sorted((m.performative, m.args) for m in got if m.performative != "join") == [
                ("signal", ()), ("tell", (0,)), ("tell", (1,)), ("tell", (2,))]
        finally:
            a.detach(a_end)
            b.detach(b_end)


def test_a_payload_naming_another_sender_than_its_key_is_dropped_in_peer_mode(zenoh):
    from profeta_lang.agents.zenoh import ZenohTransport

    port = _port()
    warnings: list[str] = []
    b_end = _Inbox("b")
    b = ZenohTransport(listen=[f"tcp/127.0.0.1:{port}"], fleet="f", warn=warnings.append)
    b.attach(b_end)
    raw = _open(zenoh, {"mode": "peer", "scouting/multicast/enabled": False, "scouting/gossip/enabled": False,
                        "connect/endpoints": [f"tcp/127.0.0.1:{port}"], "listen/endpoints": []})
    try:
        _until_heard(lambda: raw.put(_key("b", "a"), _probe_message("a", "b")),
                     lambda: not b_end.got.empty())  # b's subscription reached the raw peer
        forged = Message("c:1", "c", "b", "tell", "order", (1,), None).encode()
        for _ in range(5):
            raw.put(_key("b", "a"), forged)  # says it is from c, under a's key
        raw.put("f/all/from/a", Message("c:2", "c", None, "tell", "order", (2,), None).encode())
        raw.put(_key("b", "no body"), Message("no body:1", "no body", "b", "tell", "order", (3,), None).encode())
        raw.put(_key("b", "a"), Message("a:0", "a", "c", "tell", "order", (5,), None).encode())  # c's, in b's inbox
        raw.put("f/all/from/a", Message("a:0", "a", "b", "tell", "order", (6,), None).encode())  # b's, as a broadcast
        raw.liveliness().declare_token("f/alive/no body")  # a token no agent can hold: no presence news
        raw.put(_key("b", "a"), Message("a:1", "a", "b", "tell", "order", (4,), None).encode())
        got = _drain(b_end.got, lambda items: any(m.args == (4,) for m in items))
        time.sleep(0.2)
    finally:
        raw.close()
        b.detach(b_end)
    assert [(m.sender, m.args) for m in _not_probes(got)] == [("a", (4,))]  # only the honest one, and no +peer("no body")
    assert b.admission.dropped == 9
    # Summed up: the first forged one says who the key names and who the payload claims (under the inbox's
    # key or the broadcasts'), the five after it are one line when b closes; the key with no agent's name, one.
    assert len(warnings) == 5, warnings
    assert "dropped a message from a: it is addressed to 'c', but it came under b's inbox" in warnings
    assert "dropped a message from a: it is addressed to 'b', but it came under the broadcasts' key" in warnings
    assert warnings[0] == "dropped a message from a: it says it is from 'c', but a sender is the one its key names"
    assert f"dropped a message from an unnamed sender: the key {_key('b', 'no body')} names no agent" in warnings
    assert warnings[-1].startswith("dropped 5 more messages from a in ")


def test_the_asl_gateway_drops_a_forged_sender_and_keeps_jasons_part(zenoh):
    from profeta_lang.agents.zenoh import ZenohNodes

    class Node(_Inbox):
        def decode_message(self, data: bytes) -> Message:  # a Jason node reads its own wire (the "asl" part)
            import json

            obj = json.loads(data)
            assert obj.get("asl") == {"performative": "tell", "content": "hi"}
            return Message.from_json(obj)

    port = _port()
    warnings: list[str] = []
    till, clerk = Node("till"), Node("clerk")
    nodes = ZenohNodes(listen=[f"tcp/127.0.0.1:{port}"], fleet="f", warn=warnings.append)
    nodes.attach(till)
    nodes.attach(clerk)
    raw = _open(zenoh, {"mode": "peer", "scouting/multicast/enabled": False, "scouting/gossip/enabled": False,
                        "connect/endpoints": [f"tcp/127.0.0.1:{port}"], "listen/endpoints": []})
    import json

    def probe() -> bytes:
        return json.dumps({"id": "shopper:probe", "from": "shopper", "to": "till", "performative": "tell",
                           "name": "probe", "args": [], "asl": {"performative": "tell", "content": "hi"}}).encode()

    try:
        _until_heard(lambda: raw.put(_key("till", "shopper"), probe()), lambda: not till.got.empty())
        wire = {"id": "shopper:1", "from": "shopper", "to": "till", "performative": "tell", "name": "hi", "args": [],
                "asl": {"performative": "tell", "content": "hi"}}

        raw.put(_key("till", "mallory"), json.dumps(wire).encode())
        raw.put(_key("till", "shopper"), json.dumps(wire).encode())
        got = _drain(till.got, lambda items: len(_not_probes(items)) >= 1)
        time.sleep(0.2)
    finally:
        raw.close()
        nodes.detach(till)
        nodes.detach(clerk)
    assert [(m.sender, m.receiver) for m in _not_probes(got)] == [("shopper", "till")]
    assert clerk.got.empty()
    assert len(warnings) == 1 and "from mallory: it says it is from 'shopper'" in warnings[0]


def test_a_wrong_password_cannot_join(zenoh):
    from profeta_lang.agents.router import Router

    port = _port()
    with Router(_fleet(port)):
        with pytest.raises(Exception, match="Unable to connect"):
            _open(zenoh, client_settings(f"tcp/127.0.0.1:{port}", "a", "pb"))  # b's password
        with pytest.raises(Exception, match="Unable to connect"):
            _open(zenoh, client_settings(f"tcp/127.0.0.1:{port}", "c", "pa"))  # no such login
        _open(zenoh, client_settings(f"tcp/127.0.0.1:{port}", "a", "pa")).close()  # the right one joins


def test_mutual_tls_lets_in_an_agent_with_its_certificate_only(zenoh, tmp_path):
    pytest.importorskip("cryptography")
    from profeta_lang.agents.certs import make_certificates
    from profeta_lang.agents.router import Router

    certs, other = tmp_path / "certs", tmp_path / "other"
    make_certificates(certs, ["a", "b"])
    make_certificates(other, ["a"])  # another CA's certificate for the name a
    assert (certs / "a.key").stat().st_mode & 0o777 == 0o600
    port = _port()
    endpoint = f"tls/127.0.0.1:{port}"
    fleet = Fleet("f", (endpoint,), (FleetAgent("a", ("a",)), FleetAgent("b", ("b",))),
                  FleetTls(str(certs / "ca.pem"), str(certs / "router.pem"), str(certs / "router.key"), True))

    def tls(name, ca=certs, own=certs):
        return client_settings(endpoint, None, None, str(ca / "ca.pem"), str(own / f"{name}.pem") if name else None,
                               str(own / f"{name}.key") if name else None)

    got: queue.Queue = queue.Queue()
    with Router(fleet):
        b = _open(zenoh, tls("b"))
        a = _open(zenoh, tls("a"))
        try:
            heard = threading.Event()
            b.declare_subscriber(inbox("f", "b"), _keys_into(got, heard))
            _until_heard(lambda: a.put(_key("b", "a"), PROBE), heard.is_set)
            a.put(_key("b", "b"), b"{}")  # a's certificate does not make it b
            a.put(_key("b", "a"), b"{}")
            keys = _drain(got, lambda items: len(items) >= 1)
            time.sleep(0.2)
        finally:
            a.close()
            b.close()
        assert keys == [_key("b", "a")]
        with pytest.raises(Exception, match="Unable to connect"):
            _open(zenoh, tls(None))  # no certificate
        with pytest.raises(Exception, match="Unable to connect"):
            _open(zenoh, tls("a", own=other))  # a certificate of another CA
        with pytest.raises(Exception, match="Unable to connect"):
            _open(zenoh, tls("a", ca=other, own=other))  # does not trust the router either


def test_the_access_rules_let_each_login_speak_only_as_its_names():
    fleet = Fleet("w", ("tcp/127.0.0.1:7447",), (FleetAgent("r1", ("r1",), "x"), FleetAgent("shop", ("till", "clerk"), "y")))
    acl = access_control(fleet)
    assert acl["default_permission"] == "deny"
    rules = {r["id"]: r for r in acl["rules"]}
    assert rules["in1"]["key_exprs"] == ["w/agent/*/*/*/from/till", "w/all/from/till", "w/clock/from/till",
                                         "w/agent/*/*/*/from/clerk", "w/all/from/clerk", "w/clock/from/clerk"]
    assert rules["in0"]["flows"] == ["ingress"] and rules["in0"]["messages"] == ["put"]
    assert rules["token0"]["key_exprs"] == ["w/alive/r1"]
    assert rules["sub0"]["key_exprs"] == [f"w/agent/{shelf('r1')}/r1/from/*", "w/all/from/*", "w/clock/**"]
    assert [s["usernames"] for s in acl["subjects"]] == [["r1"], ["shop"]]
    assert [p["subjects"] for p in acl["policies"]] == [["login0"], ["login1"]]
    # Publishers learn of the subscribers they match (else a declared publisher's later puts are dropped).
    assert rules["hears0"] == {"id": "hears0", "permission": "allow", "flows": ["egress"],
                               "messages": ["declare_subscriber"],
                               "key_exprs": ["w/agent/*/*/*/from/*", "w/all/from/*", "w/clock/**"]}
    # A stopping agent's flush (issue 30): each answers under its own names, and may ask all.
    assert rules["confirm1"]["key_exprs"] == ["w/flush/till", "w/flush/clerk"]
    assert rules["confirm1"]["messages"] == ["declare_queryable", "reply"] and rules["confirm1"]["flows"] == ["ingress"]
    assert rules["flush0"]["messages"] == ["query"] and rules["flush0"]["key_exprs"] == ["w/flush/*"]


@pytest.mark.parametrize("text, where, message", [
    ('fleet = "w"\nlisten = ["tcp/127.0.0.1:7447"]\n[agents.a]\npasword = "x"\n', ":4:1:", "has no key 'pasword'"),
    ('fleet = "w"\nlisten = [tcp]\n', ":2:11:", "not TOML"),
    ('fleet = "w"\nlisten = ["tcp/127.0.0.1:7447"]\n[agents.a]\n', ":3:1:", "needs password, password_file or"),
    ('fleet = "w"\nlisten = ["tcp/127.0.0.1:7447"]\n[agents.a]\npassword_env = "NO_SUCH_VAR_X"\n', ":3:1:",
     "the environment has no NO_SUCH_VAR_X"),
    ('fleet = "w/x"\nlisten = ["tcp/127.0.0.1:7447"]\n', ":1:1:", "fleet must be a name"),
    ('listen = ["tls/127.0.0.1:7447"]\n[agents.a]\npassword = "x"\n', ":1:1:", "needs a [tls] table"),
    ('listen = ["tcp/127.0.0.1:7447"]\n[agents.a]\npassword = "x"\nnames = ["b"]\n[agents.b]\npassword = "y"\n',
     ":5:1:", "spoken for by both 'a' and 'b'"),
])
def test_a_bad_fleet_file_is_reported_at_its_line(tmp_path, capsys, text, where, message):
    from profeta_lang.cli import main

    path = tmp_path / "fleet.toml"
    path.write_text(text)
    with pytest.raises(FleetError, match=message.replace("[", r"\[")):
        load_fleet(path, environ={})
    assert main(["router", str(path)]) == 3
    out, err = capsys.readouterr()
    assert err.startswith(f"{path}{where} error: ") and message in err and "Traceback" not in err
    assert "^" in err  # the line and a caret under it


def test_a_fleet_file_reads_passwords_from_a_file_and_the_environment(tmp_path):
    (tmp_path / "r1.password").write_text("secret one\n")
    path = tmp_path / "fleet.toml"
    path.write_text('fleet = "w"\nlisten = ["tcp/0.0.0.0:7447"]\n[agents.r1]\npassword_file = "r1.password"\n'
                    '[agents.r2]\npassword_env = "R2_PW"\n')
    fleet = load_fleet(path, environ={"R2_PW": "secret two"})
    assert [(a.user, a.names, a.password) for a in fleet.agents] == [
        ("r1", ("r1",), "secret one"), ("r2", ("r2",), "secret two")]
    assert "secret" not in repr(fleet)  # a password never shows in a repr (a log, a traceback)


def _namespaced(command: list[str]) -> list[str]:
    from test_zenoh import PRIVATE

    return ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"] + command if PRIVATE else command


def test_two_profeta_run_agents_talk_through_profeta_router(zenoh, tmp_path):
    port = _port()
    (tmp_path / "pinger.password").write_text("ping secret\n")
    fleet = tmp_path / "fleet.toml"
    fleet.write_text(f'fleet = "lab"\nlisten = ["tcp/127.0.0.1:{port}"]\n'
                     '[agents.pinger]\npassword_file = "pinger.password"\n[agents.ponger]\npassword_env = "PONGER_PW"\n')
    script = tmp_path / "run.sh"
    # One shell in one namespace: the router, then the two agents; a wrong password last.
    script.write_text(f"""
PONGER_PW=pong-secret {sys.executable} -m profeta_lang.cli router {fleet} > {tmp_path}/router.out 2>&1 & R=$!
for i in $(seq 100); do grep -q "profeta: router" {tmp_path}/router.out && break; sleep 0.1; done
run="{sys.executable} -m profeta_lang.cli run --router tcp/127.0.0.1:{port} --fleet lab --timeout 60"
$run --password-file {tmp_path}/pinger.password {DATA}/pinger.pfa > {tmp_path}/pinger.out 2>&1 & P=$!
PROFETA_PASSWORD=pong-secret $run {DATA}/ponger.pfa > {tmp_path}/ponger.out 2>&1; echo "ponger $?"
wait $P; echo "pinger $?"
PROFETA_PASSWORD=wrong $run {DATA}/ponger.pfa > {tmp_path}/wrong.out 2>&1; echo "wrong $?"
kill -TERM $R; wait $R; echo "router $?"
""")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run(_namespaced(["sh", str(script)]), capture_output=True, text=True, timeout=180, env=env,
                          cwd=str(DATA))
    read = {name: (tmp_path / f"{name}.out").read_text() for name in ("router", "pinger", "ponger", "wrong")}
    assert done.stdout.split("\n") == ["ponger 0", "pinger 0", "wrong 2", "router 143", ""], (done.stderr, read)
    assert read["pinger"] == "done with ponger after 200\nall done\n"
    assert read["ponger"] == "finished, asked by pinger\n"
    assert read["router"] == f"profeta: router for fleet lab on tcp/127.0.0.1:{port} (2 agents)\nprofeta: terminated\n"
    assert read["wrong"] == (f"profeta: the router at tcp/127.0.0.1:{port} refused this agent: wrong user or password, "
                             "or a certificate it does not accept (or no router listens there)\n")


def test_jason_agents_join_a_mutual_tls_router_with_certificates_it_made(zenoh, tmp_path):
    pytest.importorskip("cryptography")
    port = _port()
    fleet = tmp_path / "fleet.toml"
    # No passwords: each process's certificate is its login; the shop's login speaks as till and clerk.
    fleet.write_text(f'fleet = "mall"\nlisten = ["tls/127.0.0.1:{port}"]\n'
                     '[tls]\nca = "certs/ca.pem"\ncertificate = "certs/router.pem"\nkey = "certs/router.key"\n'
                     '[agents.shop]\nnames = ["till", "clerk"]\n[agents.shopper]\n')
    certs = tmp_path / "certs"
    script = tmp_path / "run.sh"
    script.write_text(f"""
{sys.executable} -m profeta_lang.cli router --certs {certs} {fleet} > {tmp_path}/certs.out 2>&1; echo "certs $?"
{sys.executable} -m profeta_lang.cli router {fleet} > {tmp_path}/router.out 2>&1 & R=$!
for i in $(seq 100); do grep -q "profeta: router" {tmp_path}/router.out && break; sleep 0.1; done
run="{sys.executable} -m profeta_lang.cli run --router tls/127.0.0.1:{port} --fleet mall --timeout 60 --tls-ca {certs}/ca.pem"
$run --user shop --tls-cert {certs}/shop.pem --tls-key {certs}/shop.key {DATA}/shop.mas2j > {tmp_path}/shop.out 2>&1 & S=$!
sleep 0.3
$run --tls-cert {certs}/shopper.pem --tls-key {certs}/shopper.key {DATA}/shopper.asl > {tmp_path}/shopper.out 2>&1
echo "shopper $?"
wait $S; echo "shop $?"
PROFETA_PASSWORD=guess $run {DATA}/shopper.asl > {tmp_path}/nocert.out 2>&1; echo "nocert $?"
kill -INT $R; wait $R; echo "router $?"
""")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run(_namespaced(["sh", str(script)]), capture_output=True, text=True, timeout=180, env=env,
                          cwd=str(DATA))
    read = {p.stem: p.read_text() for p in tmp_path.glob("*.out")}
    assert done.stdout.split("\n") == ["certs 0", "shopper 0", "shop 0", "nocert 2", "router 130", ""], (
        done.stderr, read)
    assert read["shop"] == "[clerk] hello from shopper\n[till] thanked by shopper\n[clerk] closing, said till\n"
    assert read["shopper"] == "[shopper] apple costs 10 at till\n[shopper] welcomed by clerk\n"
    assert read["nocert"] == (f"profeta: the router at tls/127.0.0.1:{port} refused this agent: wrong user or "
                              "password, or a certificate it does not accept (or no router listens there)\n")
    assert read["router"].endswith("profeta: interrupted\n") and "Traceback" not in read["router"]


def test_r34_a_lockstep_fleet_runs_through_the_router_as_in_one_process(zenoh, tmp_path):
    # The lock-step clock's messages pass the router's access control (each agent puts under its own
    # <fleet>/clock/from/<name>); the dispatcher says what it says in one process, line for line.
    lockstep = ROOT / "tests" / "data" / "lockstep"
    port = _port()
    fleet = tmp_path / "fleet.toml"
    fleet.write_text(f'fleet = "ls"\nlisten = ["tcp/127.0.0.1:{port}"]\n'
                     '[agents.dispatcher]\npassword = "pd"\n[agents.w1]\npassword = "p1"\n[agents.w2]\npassword = "p2"\n')
    script = tmp_path / "run.sh"
    script.write_text(f"""
{sys.executable} -m profeta_lang.cli router {fleet} > {tmp_path}/router.out 2>&1 & R=$!
for i in $(seq 100); do grep -q "profeta: router" {tmp_path}/router.out && break; sleep 0.1; done
run="{sys.executable} -m profeta_lang.cli run -q --router tcp/127.0.0.1:{port} --fleet ls --lockstep dispatcher,w1,w2 --timeout 90"
PROFETA_PASSWORD=pd $run dispatcher.pfa > {tmp_path}/dispatcher.out 2>&1 & D=$!
PROFETA_PASSWORD=p1 $run --name w1 worker.pfa > {tmp_path}/w1.out 2>&1 & A=$!
PROFETA_PASSWORD=p2 $run --name w2 worker.pfa > {tmp_path}/w2.out 2>&1
echo "w2 $?"; wait $A; echo "w1 $?"; wait $D; echo "dispatcher $?"
kill -TERM $R; wait $R
""")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(lockstep), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run(_namespaced(["sh", str(script)]), capture_output=True, text=True, timeout=240, env=env,
                          cwd=str(lockstep))
    read = {p.stem: p.read_text() for p in tmp_path.glob("*.out")}
    assert done.stdout.split("\n") == ["w2 0", "w1 0", "dispatcher 0", ""], (done.stderr, read)
    alone = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", "dispatcher=dispatcher.pfa",
                            "w1=worker.pfa", "w2=worker.pfa"], capture_output=True, text=True, timeout=120, env=env,
                           cwd=str(lockstep))
    assert alone.returncode == 0, alone.stderr
    theirs = [line.replace("[dispatcher] ", "") for line in alone.stdout.splitlines() if "[dispatcher] " in line]
    assert read["dispatcher"].splitlines() == theirs
    assert "all six in" in read["dispatcher"]


@pytest.mark.parametrize("argv, said", [
    (["--user", "a"], "profeta: --user goes with --router ENDPOINT\n"),
    (["--router", "tcp/127.0.0.1:9", "--connect", "tcp/127.0.0.1:9"],
     "profeta: --router joins through the fleet's router: no --listen/--connect with it\n"),
    (["--router", "127.0.0.1:9"], "profeta: --router 127.0.0.1:9: an endpoint is tcp/HOST:PORT or tls/HOST:PORT\n"),
    (["--router", "tcp/127.0.0.1:9", "--tls-cert", "a.pem"],
     "profeta: --tls-cert and --tls-key go together (the agent's certificate and its key)\n"),
    (["--router", "tls/127.0.0.1:9", "--password-env", "NO_SUCH_VAR_X"],
     "profeta: a tls/ router needs --tls-ca FILE (the fleet's CA certificate)\n"),
    (["--router", "tcp/127.0.0.1:9", "--password-env", "NO_SUCH_VAR_X"],
     "profeta: --router needs a login: --password-file FILE or $NO_SUCH_VAR_X (or, with mutual TLS, --tls-cert and "
     "--tls-key)\n"),
    (["--router", "tcp/127.0.0.1:9", "--password-file", "/no/such/file"],
     "profeta: --password-file /no/such/file: cannot read a password from it (No such file or directory)\n"),
    (["--listen", "tcp/127.0.0.1:9", "--name", "r*"],
     "profeta: 'r*' cannot be an agent's name over Zenoh: letters, digits, _ . - (one part of a key); name it with "
     "--name\n"),
])
def test_a_mistake_in_the_router_options_is_one_line_and_the_usage_code(zenoh, capsys, argv, said):
    # idler.pfa never halts: a mistake let through would hang here, so each run also has a time limit
    argv = [*argv, "--timeout", "20"]
    from profeta_lang.cli import main

    assert main(["run", *argv, str(DATA / "idler.pfa")]) == 2
    out, err = capsys.readouterr()
    assert err == said
