"""W9 and W10: messages between agents (docs/messages.md).

W9, in one process: two agents on one virtual clock play ``n`` round trips
(``signal ping`` / ``signal pong``, the sender read with ``source("S")``).
W9 over Zenoh: two ``profeta run`` processes on 127.0.0.1 (scouting off): the
round-trip time agent to agent, measured by the pinger's clock, median and
p99; and a burst of messages one way, in messages per second.
W10: ``agents`` agents on the in-process bus, each sending ``per_agent``
messages to peers chosen by a seeded generator and handling what it gets.
"""

from __future__ import annotations

import json
import os
import random
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from profeta_lang import Action, Engine, Reactor, defining, halt, peer, send, source
from profeta_lang.agents.system import System

from .common import quiet


class ping(Reactor):
    pass


class pong(Reactor):
    pass


class note(Reactor):
    pass


def _pair(n: int) -> System:
    system = System()
    a = system.add(Engine(system.clock, name="a", reporter=quiet))
    b = system.add(Engine(system.clock, name="b", reporter=quiet))
    a.accept("signal", "pong", 1)
    b.accept("signal", "ping", 1)
    with defining(a):
        +peer("P") >> [send("P", "signal", "ping", 1)]
        +pong("N") / (lambda: N >= n) >> [halt()]
        +pong("N") / source("S") >> ["M = N + 1", send("S", "signal", "ping", "M")]
    with defining(b):
        +ping("N") / source("S") >> [send("S", "signal", "pong", "N")]
    return system


def in_process(n: int) -> dict:
    """``n`` round trips between two agents in one process."""
    system = _pair(n)
    start = time.perf_counter()
    system.run()
    seconds = time.perf_counter() - start
    return {"seconds": seconds, "round_trips_per_s": n / seconds, "n": n}


_PINGER = """
reactor ping/2, pong/2, burst/1
goal finish/0
accept signal pong/2
+peer("P") / (lambda: P == "ponger") >> [ "T = stamp()", send("P", "signal", "ping", 1, "T") ]
+pong("N", "T") / (lambda: N >= {n}) >> [ took("T"), fire({burst}) ]
+pong("N", "T") >> [ took("T"), "M = N + 1", "U = stamp()", send("ponger", "signal", "ping", "M", "U") ]
goal fire/1
fire("K") / (lambda: K > 0) >> [ send("ponger", "signal", "burst", "K"), "J = K - 1", fire("J") ]
fire("K") >> [ report(), send("ponger", "achieve", "finish"), halt() ]
"""

_PONGER = """
reactor ping/2, pong/2, burst/1
goal finish/0
accept signal ping/2, signal burst/1
accept achieve finish/0
+ping("N", "T") / source("S") >> [ send("S", "signal", "pong", "N", "T") ]
+burst("K") >> [ got("K") ]
finish() >> [ report_burst(), halt() ]
"""

_ACTIONS = '''
import json, os, time
from profeta_lang import Action
SAMPLES = []
def stamp():
    return time.perf_counter()
class took(Action):
    def execute(self):
        SAMPLES.append(time.perf_counter() - self[0])
class report(Action):
    def execute(self):
        with open(os.environ["W9_OUT"] + ".rtt", "w") as f:
            json.dump(SAMPLES[10:], f)   # the first round trips warm the connection up
GOT = []
class got(Action):
    def execute(self):
        GOT.append(time.perf_counter())
class report_burst(Action):
    def execute(self):
        with open(os.environ["W9_OUT"] + ".burst", "w") as f:
            json.dump(GOT, f)
'''


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def zenoh(n: int, burst: int = 20_000) -> dict:
    """Two processes over Zenoh: ``n`` round trips (median, p99), then ``burst`` messages one way."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "w9_actions.py").write_text(_ACTIONS)
        (d / "pinger.pfa").write_text("from w9_actions import *\n" + _PINGER.replace("{n}", str(n)).replace("{burst}", str(burst)))
        (d / "ponger.pfa").write_text("from w9_actions import *\n" + _PONGER)
        port = _free_port()
        env = dict(os.environ, W9_OUT=str(d / "out"))
        cmd = [sys.executable, "-m", "profeta_lang.cli", "run", "--cycle-time-limit", "0"]
        pinger = subprocess.Popen(cmd + ["--name", "pinger", f"--listen=tcp/127.0.0.1:{port}", str(d / "pinger.pfa")],
                                  env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        time.sleep(0.3)
        start = time.perf_counter()
        # The ponger takes the whole burst (--message-rate 0): its gate would drop what passes 2,000 a second
        # after 5,000 at once, and the finish with it, now that Zenoh delivers all of a burst (issue 30).
        ponger = subprocess.run(cmd + ["--name", "ponger", "--message-rate", "0", f"--connect=tcp/127.0.0.1:{port}",
                                       str(d / "ponger.pfa")],
                                env=env, capture_output=True, text=True, timeout=300)
        pinger.wait(timeout=60)
        seconds = time.perf_counter() - start
        if ponger.returncode != 0 or pinger.returncode != 0:
            raise RuntimeError(f"W9 over Zenoh failed: {ponger.stderr[-2000:]} {pinger.stderr.read()[-2000:]}")
        rtt = sorted(s * 1e6 for s in json.loads((d / "out.rtt").read_text()))
        got = json.loads((d / "out.burst").read_text())
    spread = got[-1] - got[0] if len(got) > 1 else float("inf")
    return {
        "seconds": seconds,
        "median_us": statistics.median(rtt),
        "p99_us": rtt[min(len(rtt) - 1, int(len(rtt) * 0.99))],
        "burst": len(got),
        "burst_per_s": (len(got) - 1) / spread,
    }


def fleet(agents: int, per_agent: int = 100) -> dict:
    """W10: ``agents`` agents, each sending ``per_agent`` messages to seeded random peers."""
    rng = random.Random(10)
    names = [f"a{i}" for i in range(agents)]
    build_start = time.perf_counter()
    system = System()
    received = [0]

    class count(Action):
        def execute(self):
            received[0] += 1

    class burst(Action):
        """Send this agent's messages (the targets are drawn in advance, so the run is reproducible)."""

        def execute(self):
            engine = self.engine
            for target in TARGETS[engine.name]:
                engine.send_message(target, "signal", "note", (engine.name,))

    TARGETS = {n: [rng.choice([m for m in names if m != n] or [n]) for _ in range(per_agent)] for n in names}
    from profeta_lang import Goal

    class go(Goal):
        pass

    for name in names:
        engine = system.add(Engine(system.clock, name=name, reporter=quiet))
        engine.accept("signal", "note", 1)
        with defining(engine):
            go() >> [burst()]
            +note("From") >> [count()]
        engine.achieve(go())
    build = time.perf_counter() - build_start
    start = time.perf_counter()
    system.run()
    run = time.perf_counter() - start
    if received[0] != agents * per_agent:
        raise AssertionError(f"{received[0]} of {agents * per_agent} messages handled")
    return {"seconds": build + run, "build_s": build, "run_s": run, "messages": received[0]}
