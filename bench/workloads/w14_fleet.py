"""W14: a fleet of agents in several processes through one local router (docs/messages.md, "Running a fleet").

``agents`` agents in ``processes`` worker processes, logged in to one
``profeta router`` on 127.0.0.1 (with access control, and with mutual TLS
when ``tls``). Each worker process runs its agents as ``profeta run`` runs
several programs over the network: one System (one thread, one clock) on a
ZenohBus, one session and one login for all its agents (``--sessions
agent``: each agent an Engine on its own thread with its own session and
login, as one ``profeta run`` an agent). Each agent pings a peer drawn at
random (seeded) and the peer answers at once (``signal ping`` / ``signal
pong``, the sender read from ``source``); the pinger measures the round trip
on its own clock. ``--sessions floor`` is the transport's floor: the same
processes, sessions, logins and keys with no engine, a ping answered in the
Zenoh callback that brought it (what the engines add is the distance to
it). Pings are paced: in each phase the fleet sends ``rate``
pings a second in all, spread over its agents; a phase's result is the
messages a second that were carried (pings and pongs), the round trip's
p50 and p99, and the CPU the worker processes spent in the phase (every
thread: engines, Zenoh) for each round trip answered. Time to start the fleet (sessions opened, every agent seeing
every other) is reported apart.

    python -m bench.workloads.w14_fleet [--agents 1000] [--processes 8] [--tls] [--sessions process|agent|floor]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

__all__ = ["fleet_through_router", "main"]

#: Pings a second, fleet-wide, in each phase, and how long each lasts.
PHASES = (500, 2_000, 8_000)
PHASE_S = 4.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _names(agents: int) -> list[str]:
    return [f"a{i}" for i in range(agents)]


def _fleet_file(d: Path, agents: int, port: int, tls: bool, logins: list[list[str]]) -> Path:
    """The fleet file: one login for each list of ``logins`` (its first name is the login), carrying those names."""
    lines = ['fleet = "w14"', f'listen = ["{"tls" if tls else "tcp"}/127.0.0.1:{port}"]', ""]
    if tls:
        lines += ["[tls]", 'ca = "certs/ca.pem"', 'certificate = "certs/router.pem"', 'key = "certs/router.key"',
                  "mutual = true", ""]
    for names in logins:
        lines += [f"[agents.{names[0]}]", f'password = "pw-{names[0]}"']
        if len(names) > 1:
            lines.append("names = [" + ", ".join(f'"{n}"' for n in names) + "]")
    path = d / "fleet.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def worker(first: int, count: int, agents: int, port: int, tls: bool, certs: str, out: str, go_file: str,
           shared: bool = True) -> None:
    """One worker process: agents ``first .. first+count-1``; with ``shared``, one System on one ZenohBus (one
    session, one login: the first agent's name), else each agent its own engine thread, session and login."""
    from profeta_lang import Action, Engine, Reactor, defining, send, source
    from profeta_lang.agents.fleet import client_settings
    from profeta_lang.agents.system import System
    from profeta_lang.agents.zenoh import ZenohTransport
    from profeta_lang.agents.zenoh_bus import ZenohBus
    from profeta_lang.core.clock import RealClock

    class ping(Reactor):
        pass

    class pong(Reactor):
        pass

    class tick(Reactor):
        pass

    names = _names(agents)
    samples: list[tuple[int, float]] = []  # (phase, round trip in seconds)
    phase = [0]

    class ping_someone(Action):
        def execute(self):
            engine = self.engine
            peer = engine.name
            while peer == engine.name:
                peer = RNG[engine.name].choice(names)
            engine.send_message(peer, "signal", "ping", (time.perf_counter(),))

    class took(Action):
        def execute(self):
            samples.append((phase[0], time.perf_counter() - self[0]))

    def settings(login: str) -> dict:
        endpoint = f"{'tls' if tls else 'tcp'}/127.0.0.1:{port}"
        return client_settings(endpoint, user=login, password=f"pw-{login}",
                               tls_ca=f"{certs}/ca.pem" if tls else None,
                               tls_cert=f"{certs}/{login}.pem" if tls else None,
                               tls_key=f"{certs}/{login}.key" if tls else None)

    RNG = {}
    system = System(RealClock()) if shared else None
    if shared:
        system.bus = ZenohBus(fleet="w14", client=settings(names[first]), rate=None, wake=system.wake)
    engines = []
    for i in range(first, first + count):
        name = names[i]
        RNG[name] = random.Random(i)
        engine = Engine(name=name, reporter=lambda d: None, clock=system.clock if shared else None)
        engine.accept("signal", "ping", 1)
        engine.accept("signal", "pong", 1)
        with defining(engine):
            +tick() >> [ping_someone()]
            +ping("T") / source("S") >> [send("S", "signal", "pong", "T")]
            +pong("T") >> [took("T")]
        if shared:
            system.add(engine)
            engines.append((engine, system.bus))
        else:
            transport = ZenohTransport(fleet="w14", client=settings(name), rate=None)
            engine.connect(transport)
            engines.append((engine, transport))
    opened = time.perf_counter()
    if shared:
        threads = [threading.Thread(target=system.run, kwargs=dict(stop_when_idle=False), daemon=True)]
        wake = system.wake
    else:
        threads = [threading.Thread(target=e.run, kwargs=dict(stop_when_idle=False), daemon=True) for e, _ in engines]
        wake = lambda: None  # noqa: E731  (each engine's own input wakes it)
    for t in threads:
        t.start()
    waited = time.perf_counter()
    while any(len(t.peers(e)) < agents - 1 for e, t in engines):  # every agent sees every other
        time.sleep(0.05)
        if time.perf_counter() - waited > 10:  # (say how far the fleet has come together)
            waited = time.perf_counter()
            seen = sorted(len(t.peers(e)) for e, t in engines)
            print(f"w14 worker {first}: peers seen {seen[0]}..{seen[-1]} of {agents - 1}", file=sys.stderr, flush=True)
    ready = time.perf_counter() - opened
    Path(out + ".ready").write_text(json.dumps({"ready_s": ready}))
    while not os.path.exists(go_file):
        time.sleep(0.01)
    cpu = []  # this process's CPU seconds in each phase (every thread: the engines', Zenoh's)
    for n, rate in enumerate(PHASES, start=1):  # this process's share of the fleet's pings, evenly spaced
        phase[0] = n
        cpu_start = time.process_time()
        gap = agents / rate / count  # seconds between two ticks of this process
        end = time.perf_counter() + PHASE_S
        k = 0
        nxt = time.perf_counter()
        while nxt < end:
            engines[k % count][0].assert_belief(tick())
            wake()
            k += 1
            nxt += gap
            left = nxt - time.perf_counter()
            if left > 0:
                time.sleep(left)
        time.sleep(0.5)  # the last answers come in
        cpu.append(time.process_time() - cpu_start)
    Path(out).write_text(json.dumps({"samples": samples, "cpu": cpu}))
    if shared:
        system.stop()
    for e, _ in engines:
        e.stop()
    for t in threads:
        t.join(timeout=10)
    if shared:
        system.shutdown()
    for e, _ in engines:
        e.shutdown()


def floor_worker(first: int, count: int, agents: int, port: int, out: str, go_file: str) -> None:
    """The floor: one plain Zenoh session a process, logged in as the fleet's worker is, each of its names
    subscribed to its inbox (agents/keys.py); a ping is answered in the callback that brought it, a pong timed
    in its own. No engine, no System, no message encoding: what Zenoh, the router and Python's callbacks cost."""
    import struct

    import zenoh

    from profeta_lang.agents.fleet import client_settings
    from profeta_lang.agents.keys import inbox, message_key

    names = _names(agents)
    mine = names[first:first + count]
    samples: list[tuple[int, float]] = []
    phase = [0]
    config = zenoh.Config()
    config.insert_json5("scouting/multicast/enabled", "false")  # (as every agent's session: never multicast)
    config.insert_json5("scouting/gossip/enabled", "false")
    for key, value in client_settings(f"tcp/127.0.0.1:{port}", user=mine[0], password=f"pw-{mine[0]}").items():
        config.insert_json5(key, json.dumps(value))
    session = zenoh.open(config)
    keep = []
    for name in mine:
        def answer(sample, me=name):
            kind, sent = struct.unpack("<Bd", sample.payload.to_bytes())
            if kind == 0:  # a ping: answered from here, under our own name, to its sender
                session.put(message_key("w14", str(sample.key_expr).rsplit("/", 1)[-1], me),
                            struct.pack("<Bd", 1, sent))
            else:
                samples.append((phase[0], time.perf_counter() - sent))
        keep.append(session.declare_subscriber(inbox("w14", name), answer))
    time.sleep(1.0)  # the subscriptions reach the router
    Path(out + ".ready").write_text(json.dumps({"ready_s": 1.0}))
    while not os.path.exists(go_file):
        time.sleep(0.01)
    rng = random.Random(first)
    cpu = []
    for n, rate in enumerate(PHASES, start=1):
        phase[0] = n
        cpu_start = time.process_time()
        gap = agents / rate / count
        end = time.perf_counter() + PHASE_S
        k = 0
        nxt = time.perf_counter()
        while nxt < end:
            me = mine[k % count]
            peer = me
            while peer == me:
                peer = rng.choice(names)
            session.put(message_key("w14", peer, me), struct.pack("<Bd", 0, time.perf_counter()))
            k += 1
            nxt += gap
            left = nxt - time.perf_counter()
            if left > 0:
                time.sleep(left)
        time.sleep(0.5)
        cpu.append(time.process_time() - cpu_start)
    Path(out).write_text(json.dumps({"samples": samples, "cpu": cpu}))
    session.close()


def fleet_through_router(agents: int = 1000, processes: int = 8, tls: bool = False, sessions: str = "process") -> dict:
    """Run the fleet; per phase: messages a second carried, round trip p50 and p99 (microseconds)."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="w14-") as tmp:
        d = Path(tmp)
        port = _free_port()
        per = -(-agents // processes)
        names = _names(agents)
        shared = sessions != "agent"
        logins = [names[i:i + per] for i in range(0, agents, per)] if shared else [[n] for n in names]
        fleet = _fleet_file(d, agents, port, tls, logins)
        cli = [sys.executable, "-m", "profeta_lang.cli"]
        if tls:
            subprocess.run(cli + ["router", "--certs", str(d / "certs"), str(fleet)], check=True,
                           capture_output=True, env=env)
        router = subprocess.Popen(cli + ["router", str(fleet)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True, env=env)
        try:
            line = router.stdout.readline()
            if "router for fleet" not in line:
                raise RuntimeError(f"the router did not start: {line}{router.stderr.read()[-2000:]}")
            go = d / "go"
            started = time.perf_counter()
            workers = []
            for p in range(processes):
                first = p * per
                count = min(per, agents - first)
                if count <= 0:
                    break
                out = str(d / f"w{p}.json")
                cmd = [sys.executable, "-m", "bench.workloads.w14_fleet", "--worker", str(first), str(count),
                       "--agents", str(agents), "--port", str(port), "--certs", str(d / "certs"), "--out", out,
                       "--go", str(go), "--sessions", sessions] + (["--tls"] if tls else [])
                workers.append((out, subprocess.Popen(cmd, env=env, stderr=None)))  # (its notes on our stderr)
            for out, proc in workers:
                while not os.path.exists(out + ".ready"):
                    if proc.poll() is not None:
                        raise RuntimeError(f"a worker failed (exit status {proc.returncode})")
                    time.sleep(0.05)
            ready_s = time.perf_counter() - started
            go.write_text("go")
            samples: list[tuple[int, float]] = []
            cpu: list[float] = []  # the workers' CPU seconds in each phase, summed
            for out, proc in workers:
                proc.wait(timeout=PHASE_S * len(PHASES) + 120)
                if proc.returncode != 0:
                    raise RuntimeError(f"a worker failed (exit status {proc.returncode})")
                got = json.loads(Path(out).read_text())
                samples += [tuple(s) for s in got["samples"]]
                cpu = [a + b for a, b in zip(cpu, got["cpu"])] if cpu else got["cpu"]
        finally:
            router.terminate()
            router.wait(timeout=30)
    phases = []
    for n, rate in enumerate(PHASES, start=1):
        rtt = sorted(s * 1e6 for p, s in samples if p == n)
        sent = rate * PHASE_S
        phases.append({"pings_per_s": rate, "answered": len(rtt), "sent": int(sent),
                       "messages_per_s": 2 * len(rtt) / PHASE_S,
                       "workers_cpu_us_a_round_trip": 1e6 * cpu[n - 1] / len(rtt) if rtt else None,
                       "p50_us": statistics.median(rtt) if rtt else None,
                       "p99_us": rtt[min(len(rtt) - 1, int(len(rtt) * 0.99))] if rtt else None})
    return {"agents": agents, "processes": processes, "tls": tls, "sessions": sessions, "start_s": ready_s,
            "phases": phases}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.workloads.w14_fleet", description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=1000)
    parser.add_argument("--processes", type=int, default=8)
    parser.add_argument("--tls", action="store_true")
    parser.add_argument("--worker", nargs=2, type=int, default=None, metavar=("FIRST", "COUNT"))
    parser.add_argument("--port", type=int, default=0)
    parser.add_argument("--certs", default="")
    parser.add_argument("--out", default="")
    parser.add_argument("--go", default="")
    parser.add_argument("--sessions", choices=("process", "agent", "floor"), default="process",
                        help="one Zenoh session (and login) a process, as profeta run with several programs, or one "
                             "an agent; floor: a session a process and no engine (the transport's floor)")
    args = parser.parse_args(argv)
    if args.worker is not None and args.sessions == "floor":
        floor_worker(args.worker[0], args.worker[1], args.agents, args.port, args.out, args.go)
        return 0
    if args.worker is not None:
        worker(args.worker[0], args.worker[1], args.agents, args.port, args.tls, args.certs, args.out, args.go,
               shared=args.sessions == "process")
        return 0
    print(json.dumps(fleet_through_router(args.agents, args.processes, args.tls, args.sessions), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
