"""Several .pfa agents of one process on one Zenoh session (agents/zenoh_bus.py, docs/messages.md).

Real Zenoh on 127.0.0.1 with ports chosen here, multicast scouting off; run
the suite in a private network namespace as the other Zenoh tests (the
end-to-end test starts its processes in one itself when the machine allows).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from profeta_lang.agents.fleet import Fleet, FleetAgent, client_settings
from profeta_lang.core.messages import Message
from test_fleet_router import _drain, _Inbox, _namespaced, _port, zenoh  # noqa: F401  (zenoh: the fixture)

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "zenoh"


class _Agent(_Inbox):
    """An engine as a ZenohBus sees it: a name, receive(), and plans that read presence."""

    def wants_presence(self) -> bool:
        return True


def _said(items: list) -> list:
    return [(m.performative, m.sender, m.args) for m in items]


def test_a_zenoh_bus_delivers_here_by_a_call_and_elsewhere_over_its_one_session(zenoh):
    from profeta_lang.agents.router import Router
    from profeta_lang.agents.zenoh import ZenohTransport
    from profeta_lang.agents.zenoh_bus import ZenohBus

    port = _port()
    endpoint = f"tcp/127.0.0.1:{port}"
    fleet = Fleet("s", (endpoint,), (FleetAgent("site", ("n1", "n2"), "ps"), FleetAgent("far", ("far",), "pf")))
    woken: list = []
    n1, n2, far_end = _Agent("n1"), _Agent("n2"), _Inbox("far")
    with Router(fleet):
        bus = ZenohBus(fleet="s", client=client_settings(endpoint, "site", "ps"), wake=lambda: woken.append(1))
        far = ZenohTransport(fleet="s", client=client_settings(endpoint, "far", "pf"))
        bus.attach(n1)
        bus.attach(n2)
        bus.presence_for(n1)
        far.attach(far_end)
        try:
            # n1 hears of n2 (here) and of far (elsewhere); far sees both agents of the site join.
            joined = _drain(n1.got, lambda items: len(items) >= 2)
            assert sorted(_said(joined)) == [("join", "far", ("far",)), ("join", "n2", ("n2",))]
            seen = _drain(far_end.got, lambda items: len(items) >= 2)
            assert sorted(m.sender for m in seen) == ["n1", "n2"]
            assert bus.peers(n1) == ["far", "n2"] and far.peers(far_end) == ["n1", "n2"]
            # Here: a call, at once, nothing on the network; elsewhere: under from/<sender>, which the router lets
            # the site's login put under for each of its names.
            assert bus.send(Message("n1:0", "n1", "n2", "tell", "near", (0,), None))
            assert _said([n2.got.get_nowait()]) == [("tell", "n1", (0,))]
            assert bus.send(Message("n2:1", "n2", "far", "tell", "hits", (1,), None))
            assert bus.send(Message("n1:2", "n1", "far", "tell", "hits", (2,), None))
            got = _drain(far_end.got, lambda items: len(items) >= 2)
            assert sorted(_said(got)) == [("tell", "n1", (2,)), ("tell", "n2", (1,))]
            # From elsewhere: to one agent, and a broadcast to both (decoded once), each waking the system.
            before = len(woken)
            assert far.send(Message("far:3", "far", "n2", "achieve", "go", (), None))
            assert far.send(Message("far:4", "far", None, "signal", "hello", (), None))
            to_n2 = _drain(n2.got, lambda items: len(items) >= 2)
            assert sorted(_said(to_n2)) == [("achieve", "far", ()), ("signal", "far", ())]
            assert _said(_drain(n1.got, lambda items: len(items) >= 1)) == [("signal", "far", ())]
            assert len(woken) >= before + 2
            # A broadcast of the site's own reaches the other agent here and far, not its sender.
            assert bus.send(Message("n2:5", "n2", None, "signal", "all", (), None))
            assert _said([n1.got.get_nowait()]) == [("signal", "n2", ())]
            assert _said(_drain(far_end.got, lambda items: len(items) >= 1)) == [("signal", "n2", ())]
            # n2 leaves: n1 is told at once, far when the token goes.
            bus.detach(n2)
            assert _said([n1.got.get_nowait()]) == [("leave", "n2", ("n2",))]
            left = _drain(far_end.got, lambda items: len(items) >= 1)
            assert _said(left) == [("leave", "n2", ("n2",))]
            time.sleep(0.2)
            assert n2.got.empty()
        finally:
            far.detach(far_end)
            bus.detach(n1)
            bus.detach(n2)


def test_two_agents_of_one_process_talk_through_the_router_under_one_login(zenoh, tmp_path):
    port = _port()
    fleet = tmp_path / "fleet.toml"
    fleet.write_text(f'fleet = "sites"\nlisten = ["tcp/127.0.0.1:{port}"]\n'
                     '[agents.site]\npassword_env = "SITE_PW"\nnames = ["near1", "near2"]\n'
                     '[agents.far]\npassword_env = "FAR_PW"\n')
    script = tmp_path / "run.sh"
    # near1 pings far (elsewhere), passes the word to near2 (here, by a call), which tells far it was the last.
    script.write_text(f"""
SITE_PW=s1 FAR_PW=f1 {sys.executable} -m profeta_lang.cli router {fleet} > {tmp_path}/router.out 2>&1 & R=$!
for i in $(seq 100); do grep -q "profeta: router" {tmp_path}/router.out && break; sleep 0.1; done
run="{sys.executable} -m profeta_lang.cli run --router tcp/127.0.0.1:{port} --fleet sites --timeout 60"
PROFETA_PASSWORD=f1 $run --name far {DATA}/site_far.pfa > {tmp_path}/far.out 2>&1 & F=$!
PROFETA_PASSWORD=s1 $run --user site near1={DATA}/site_near.pfa near2={DATA}/site_near2.pfa > {tmp_path}/site.out 2>&1
echo "site $?"
wait $F; echo "far $?"
PROFETA_PASSWORD=s1 $run near1={DATA}/site_near.pfa near2={DATA}/site_near2.pfa > {tmp_path}/nouser.out 2>&1
echo "nouser $?"
kill -TERM $R; wait $R; echo "router $?"
""")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run(_namespaced(["sh", str(script)]), capture_output=True, text=True, timeout=180, env=env,
                          cwd=str(DATA))
    read = {p.stem: p.read_text() for p in tmp_path.glob("*.out")}
    assert done.stdout.split("\n") == ["site 0", "far 0", "nouser 2", "router 143", ""], (done.stderr, read)
    assert read["site"] == "[near1] pong from far to hello\n[near2] ping from near1 to near\n"
    assert read["far"] == "ping from near1\nlast ping from near2\n"
    assert read["nouser"] == "profeta: 2 agents share this process's login: name it with --user NAME\n"


@pytest.mark.parametrize("extra, said", [
    (["--lockstep", "near1,near2"], "profeta: --lockstep takes one program: run each agent of the fleet as its own "
                                    "profeta run\n"),
    (["--virtual-time"], "profeta: virtual time over the network needs one clock for the whole fleet: give every "
                         "agent --lockstep a,b,c,d (the fleet's agents, in the order they run), or run with "
                         "--real-time\n"),
    (["--name", "x"], "profeta: --name takes one program; with several, name each NAME=file.pfa\n"),
], ids=["lockstep", "virtual-time", "name"])
def test_several_agents_over_the_network_refuse_what_needs_one_agent_a_process(capsys, extra, said):
    from profeta_lang.cli import main

    code = main(["run", "--connect", "tcp/127.0.0.1:9", *extra, f"near1={DATA}/site_near.pfa",
                 f"near2={DATA}/site_near2.pfa"])
    assert (code, capsys.readouterr().err) == (2, said)


def test_a_system_waits_for_what_comes_from_elsewhere_rather_than_ending_idle(zenoh):
    # Over the network an agent with nothing to do is not done: a peer can still speak (stop_when_idle=False).
    import threading

    from profeta_lang import Action, Engine, Reactor, RunResult, defining, halt
    from profeta_lang.agents.system import System
    from profeta_lang.agents.zenoh import ZenohTransport
    from profeta_lang.agents.zenoh_bus import ZenohBus
    from profeta_lang.core.clock import RealClock

    class hello(Reactor):
        pass

    heard: list = []

    class note(Action):
        def execute(self):
            heard.append(self.engine.name)

    port = _port()
    system = System(RealClock())
    system.bus = ZenohBus(listen=[f"tcp/127.0.0.1:{port}"], fleet="w", wake=system.wake)
    engine = Engine(name="waiter", clock=system.clock, reporter=lambda d: None)
    engine.accept("signal", "hello", 0)
    with defining(engine):
        +hello() >> [note(), halt()]
    system.add(engine)
    other = ZenohTransport(connect=[f"tcp/127.0.0.1:{port}"], fleet="w")
    peer = _Inbox("other")
    other.attach(peer)
    outcome: list = []
    ran = threading.Thread(target=lambda: outcome.append(system.run(wall_timeout=20, stop_when_idle=False)))
    try:
        ran.start()
        _drain(peer.got, lambda items: any(m.performative == "join" for m in items))
        time.sleep(0.3)  # idle rounds pass: the system waits rather than ending
        assert ran.is_alive()
        assert other.send(Message("other:0", "other", "waiter", "signal", "hello", (), None))
        ran.join(timeout=25)
    finally:
        other.detach(peer)
        system.stop()
        ran.join(timeout=5)
        system.shutdown()
    assert (outcome, heard) == ([RunResult.HALTED], ["waiter"])
